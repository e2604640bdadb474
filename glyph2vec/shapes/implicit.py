"""Implicit glyph representation: curve parameters ``P`` -> field values.

Pure torch, no I/O. A glyph is ``v`` primitives of ``p`` quadratic curves each.
For a point ``(x, y)`` in the field square ``[-1, 1]^2`` (y pointing *down*, like
image rows; see :mod:`glyph2vec.shapes.convention`)::

    d_ij(x, y) = [x^2, xy, y^2, x, y, 1] . P_ij       # one curve
    D_i        = max_j d_ij                            # primitive: intersection
    SDF        = min_i D_i                             # glyph: union, <= 0 inside

The relaxed training field of the paper (Methodology, Representation Learning)::

    D+_i  = sum_j ReLU(sigma_ij d_ij)
    SDF+  = 1 - clamp(sum_i W_i (1 - D+_i), 0, 1)     # ~0 inside, (0, 1] outside
    L_W   = sum_i |W_i - 1|

and a smooth version of the exact field (log-sum-exp max/min at a temperature
``tau``) which equals the exact field at ``tau = 0``.
"""

from __future__ import annotations

import torch

#: Number of curve features ``[x^2, xy, y^2, x, y, 1]``.
N_FEATURES = 6
#: Index of the first linear feature; features before it are quadratic.
FIRST_LINEAR = 3


def features(points: torch.Tensor) -> torch.Tensor:
    """Curve features of points.

    points: (..., 2) as (x, y)  ->  (..., 6) as [x^2, xy, y^2, x, y, 1]
    """
    x, y = points[..., 0], points[..., 1]
    return torch.stack([x * x, x * y, y * y, x, y, torch.ones_like(x)], dim=-1)


def lines_only(params: torch.Tensor) -> torch.Tensor:
    """Zero the quadratic coefficients (the paper's "w/o curves" ablation).

    params: (B, v, p, 6) -> (B, v, p, 6)
    """
    mask = torch.ones(N_FEATURES, dtype=params.dtype, device=params.device)
    mask[:FIRST_LINEAR] = 0
    return params * mask


def curve_values(params: torch.Tensor, points: torch.Tensor) -> torch.Tensor:
    """Signed values of every curve at every point.

    params: (B, v, p, 6); points: (N, 2) shared by the batch, or (B, N, 2)
    returns d: (B, N, v, p)
    """
    f = features(points)  # (N, 6) or (B, N, 6)
    if f.dim() == 2:
        return torch.einsum("nk,bvpk->bnvp", f, params)
    return torch.einsum("bnk,bvpk->bnvp", f, params)


def primitive_field(params: torch.Tensor, points: torch.Tensor) -> torch.Tensor:
    """Exact primitive fields ``D_i = max_j d_ij``.

    params: (B, v, p, 6); points: (N, 2) or (B, N, 2)  ->  (B, N, v)
    """
    return curve_values(params, points).amax(dim=-1)


def exact_field(params: torch.Tensor, points: torch.Tensor) -> torch.Tensor:
    """Exact glyph field ``SDF = min_i max_j d_ij`` (<= 0 inside).

    params: (B, v, p, 6); points: (N, 2) or (B, N, 2)  ->  (B, N)
    """
    return primitive_field(params, points).amin(dim=-1)


def curve_distances(params: torch.Tensor, points: torch.Tensor, eps: float = 1e-3) -> torch.Tensor:
    """Every curve's value divided by its gradient norm: the first-order signed
    Euclidean distance (field units) to that curve's zero set.

    Dividing by a positive number keeps every sign, so a max/min of these values has
    exactly the zero set and the inside of :func:`exact_field`; only the values near
    the boundary become comparable to pixel sizes. ``eps`` keeps flat curves finite.
    params: (B, v, p, 6); points: (N, 2)  ->  (B, N, v, p)
    """
    x, y = points[..., 0], points[..., 1]
    zero, one = torch.zeros_like(x), torch.ones_like(x)
    fx = torch.stack([2 * x, y, zero, one, zero, zero], dim=-1)  # d/dx of the features, (N, 6)
    fy = torch.stack([zero, x, 2 * y, zero, one, zero], dim=-1)  # d/dy
    d = curve_values(params, points)  # (B, N, v, p)
    gx = torch.einsum("nk,bvpk->bnvp", fx, params)
    gy = torch.einsum("nk,bvpk->bnvp", fy, params)
    return d * torch.rsqrt(gx * gx + gy * gy + eps * eps)


def distance_field(params: torch.Tensor, points: torch.Tensor, tau: float = 0.0) -> torch.Tensor:
    """Approximate signed distance of the glyph (field units), ``<= 0`` inside.

    Max over each primitive's :func:`curve_distances`, min over primitives; with
    ``tau > 0`` (field units) both become log-sum-exp at that temperature, which
    gives every curve and primitive a gradient (training anneals ``tau`` to 0).
    At ``tau == 0`` the inside is exactly that of :func:`exact_field`.
    params: (B, v, p, 6); points: (N, 2)  ->  (B, N)
    """
    d = curve_distances(params, points)  # (B, N, v, p)
    if tau <= 0:
        return d.amax(dim=-1).amin(dim=-1)
    prim = tau * torch.logsumexp(d / tau, dim=-1)  # (B, N, v)  smooth max
    return -tau * torch.logsumexp(-prim / tau, dim=-1)  # (B, N)  smooth min


def active_distance_field(params: torch.Tensor, points: torch.Tensor, eps: float = 1e-3) -> torch.Tensor:
    """:func:`distance_field` at ``tau == 0``, computed through the active curve only.

    The hard max/min passes the gradient to one curve per point anyway (the active one: the
    max within the min primitive), so the normalised curve values are compared without building
    a graph and only the active curve's value is recomputed with gradients: the same values and
    gradients as :func:`distance_field`, for a fraction of the memory and time of its backward.
    params: (B, v, p, 6); points: (N, 2)  ->  (B, N)
    """
    B, v, p, _ = params.shape
    with torch.no_grad():
        vals = curve_distances(params, points, eps)  # (B, N, v, p)
        prim, j = vals.max(dim=-1)  # (B, N, v)
        i = prim.argmin(dim=-1)  # (B, N)
        j = j.gather(-1, i[..., None])[..., 0]  # (B, N)
    flat = params.reshape(B, v * p, N_FEATURES)
    c = flat.gather(1, (i * p + j)[..., None].expand(-1, -1, N_FEATURES))  # (B, N, 6) with gradients
    x, y = points[:, 0], points[:, 1]
    f = features(points)  # (N, 6)
    d = (c * f).sum(-1)
    gx = 2 * c[..., 0] * x + c[..., 1] * y + c[..., 3]
    gy = c[..., 1] * x + 2 * c[..., 2] * y + c[..., 4]
    return d * torch.rsqrt(gx * gx + gy * gy + eps * eps)


def relaxed_field(
    params: torch.Tensor, points: torch.Tensor, sigma: torch.Tensor, weights: torch.Tensor
) -> torch.Tensor:
    """The paper's relaxed occupancy ``SDF+`` in [0, 1] (0 inside, 1 outside).

    params: (B, v, p, 6); points: (N, 2) or (B, N, 2)
    sigma: (v, p); weights: (v,)  ->  (B, N)
    """
    d = curve_values(params, points)  # (B, N, v, p)
    prim = torch.relu(sigma * d).sum(dim=-1)  # (B, N, v)   D+_i
    union = ((1.0 - prim) * weights).sum(dim=-1)  # (B, N)
    return 1.0 - union.clamp(0.0, 1.0)


def weight_loss(weights: torch.Tensor) -> torch.Tensor:
    """``L_W = sum_i |W_i - 1|`` keeping the relaxed union close to a min."""
    return (weights - 1.0).abs().sum()


def pixel_centres(height: int, width: int, window=(-1.0, -1.0, 1.0, 1.0), *, dtype=torch.float32,
                  device=None) -> torch.Tensor:
    """Field coordinates of the centres of a ``height x width`` pixel grid.

    window: (x0, y0, x1, y1) in field units covered by the grid (row 0 at y0).
    returns (height * width, 2) in row-major order.
    """
    x0, y0, x1, y1 = window
    xs = x0 + (torch.arange(width, dtype=dtype, device=device) + 0.5) * ((x1 - x0) / width)
    ys = y0 + (torch.arange(height, dtype=dtype, device=device) + 0.5) * ((y1 - y0) / height)
    gy, gx = torch.meshgrid(ys, xs, indexing="ij")
    return torch.stack([gx.reshape(-1), gy.reshape(-1)], dim=-1)


@torch.no_grad()
def exact_raster(params: torch.Tensor, size: int, supersample: int = 4, chunk: int = 32) -> torch.Tensor:
    """Small batched renders of the exact field, e.g. at the model's 64 x 64.

    Supersampled ``supersample x supersample`` per pixel; ``chunk`` glyphs at a time.
    params: (B, v, p, 6) -> (B, size, size) in [0, 1], 0 = ink, 1 = paper.
    For large single images use :mod:`glyph2vec.shapes.raster`, which bounds memory.
    """
    s = supersample
    pts = pixel_centres(size * s, size * s, device=params.device)  # (size^2 s^2, 2)
    out = []
    for i in range(0, params.shape[0], chunk):
        inside = exact_field(params[i:i + chunk].float(), pts) <= 0  # (b, N)
        out.append(1.0 - inside.float().reshape(-1, size, s, size, s).mean(dim=(2, 4)))
    return torch.cat(out)
