"""Render curve parameters on any grid, anti-aliased, in bounded memory.

Coverage is supersampled from the exact field (:func:`implicit.exact_field`):
the field is evaluated at pixel centres tile by tile; pixels whose 3x3
neighbourhood changes sign (the boundary) are then re-sampled on an
``s x s`` sub-grid and get the fraction of inside samples. Small images
(up to ``FULL_SUPERSAMPLE_MAX`` pixels) are supersampled everywhere, so thin
strokes narrower than a pixel still show. Memory per step is bounded by
``tile_points x v x p`` floats, never ``H x W x v x p``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from . import implicit

#: Points evaluated at once (x v x p x 4 bytes: 131072 x 96 x 4 = 50 MB).
DEFAULT_TILE_POINTS = 1 << 17
#: Images with at most this many pixels are supersampled everywhere.
FULL_SUPERSAMPLE_MAX = 256 * 256
#: Sub-samples per pixel side at the boundary.
DEFAULT_SUPERSAMPLE = 4

Window = tuple  # (x0, y0, x1, y1) in field units; row 0 at y0


def _as_params(params) -> torch.Tensor:
    p = torch.as_tensor(params, dtype=torch.float32)
    if p.dim() != 3 or p.shape[-1] != implicit.N_FEATURES:
        raise ValueError(f"params must have shape (v, p, 6), got {tuple(p.shape)}")
    return p.unsqueeze(0)  # (1, v, p, 6)


def _field_at(params: torch.Tensor, pts: torch.Tensor, tile: int) -> torch.Tensor:
    """params (1, v, p, 6), pts (N, 2) -> (N,) exact field, tile by tile."""
    out = torch.empty(pts.shape[0], dtype=torch.float32)
    for i in range(0, pts.shape[0], tile):
        out[i:i + tile] = implicit.exact_field(params, pts[i:i + tile])[0]
    return out


@torch.no_grad()
def field_image(params, height: int, width: int | None = None, window: Window = (-1.0, -1.0, 1.0, 1.0),
                tile_points: int = DEFAULT_TILE_POINTS) -> np.ndarray:
    """Exact field at pixel centres: float32 (H, W), <= 0 inside."""
    width = height if width is None else width
    p = _as_params(params)
    out = np.empty((height, width), dtype=np.float32)
    rows = max(1, tile_points // width)
    x0, y0, x1, y1 = window
    dy = (y1 - y0) / height
    for r in range(0, height, rows):
        n = min(rows, height - r)
        pts = implicit.pixel_centres(n, width, (x0, y0 + r * dy, x1, y0 + (r + n) * dy))
        out[r:r + n] = _field_at(p, pts, tile_points).reshape(n, width).numpy()
    return out


@torch.no_grad()
def coverage(params, height: int, width: int | None = None, window: Window = (-1.0, -1.0, 1.0, 1.0),
             supersample: int = DEFAULT_SUPERSAMPLE, tile_points: int = DEFAULT_TILE_POINTS) -> np.ndarray:
    """Ink coverage in [0, 1] per pixel: float32 (H, W), 1 = fully inside."""
    width = height if width is None else width
    if height < 1 or width < 1:
        raise ValueError(f"image size must be positive, got {height}x{width}")
    if supersample < 1:
        raise ValueError(f"supersample must be >= 1, got {supersample}")
    p = _as_params(params)
    x0, y0, x1, y1 = window
    pw, ph = (x1 - x0) / width, (y1 - y0) / height
    s = supersample
    if height * width <= FULL_SUPERSAMPLE_MAX or s == 1:
        if s == 1:
            return (field_image(params, height, width, window, tile_points) <= 0).astype(np.float32)
        inside = field_image(params, height * s, width * s, window, tile_points) <= 0
        return inside.reshape(height, s, width, s).mean(axis=(1, 3), dtype=np.float32)
    centre = torch.from_numpy(field_image(params, height, width, window, tile_points) <= 0)
    cov = centre.to(torch.float32)
    # boundary: the 3x3 neighbourhood holds both signs
    c = cov[None, None]
    hi = F.max_pool2d(c, 3, stride=1, padding=1)[0, 0]
    lo = -F.max_pool2d(-c, 3, stride=1, padding=1)[0, 0]
    rows, cols = torch.nonzero(hi != lo, as_tuple=True)
    if rows.numel():
        offs = (torch.arange(s, dtype=torch.float32) + 0.5) / s  # (s,)
        oy, ox = torch.meshgrid(offs, offs, indexing="ij")
        sub = torch.stack([ox.reshape(-1), oy.reshape(-1)], -1)  # (s*s, 2) in pixel units
        per = max(1, tile_points // (s * s))
        for i in range(0, rows.numel(), per):
            r, q = rows[i:i + per], cols[i:i + per]
            base = torch.stack([x0 + q * pw, y0 + r * ph], -1).to(torch.float32)  # (n, 2)
            pts = (base[:, None, :] + sub[None] * torch.tensor([pw, ph])).reshape(-1, 2)
            vals = _field_at(p, pts, tile_points).reshape(-1, s * s)
            cov[r, q] = (vals <= 0).to(torch.float32).mean(dim=1)
    return cov.numpy()


def render(params, height: int, width: int | None = None, window: Window = (-1.0, -1.0, 1.0, 1.0),
           supersample: int = DEFAULT_SUPERSAMPLE, tile_points: int = DEFAULT_TILE_POINTS) -> np.ndarray:
    """Glyph image in the dataset convention: float32 (H, W), 0 = ink, 1 = paper."""
    return 1.0 - coverage(params, height, width, window, supersample, tile_points)


def to_uint8(image: np.ndarray) -> np.ndarray:
    return np.round(np.clip(image, 0.0, 1.0) * 255.0).astype(np.uint8)


def save_png(image: np.ndarray, path: Path) -> None:
    from PIL import Image

    Image.fromarray(to_uint8(image), mode="L").save(path)


@torch.no_grad()
def render_batch(params: torch.Tensor, size: int, supersample: int = DEFAULT_SUPERSAMPLE) -> torch.Tensor:
    """Small batched renders for evaluation: params (B, v, p, 6) -> (B, size, size) in [0, 1].

    Full supersampling; meant for model-sized images (e.g. 64 x 64).
    """
    s = supersample
    pts = implicit.pixel_centres(size * s, size * s, device=params.device)
    out = []
    per = max(1, DEFAULT_TILE_POINTS // pts.shape[0] * 8)
    for i in range(0, params.shape[0], per):
        inside = implicit.exact_field(params[i:i + per].float(), pts) <= 0  # (b, N)
        img = inside.float().reshape(-1, size, s, size, s).mean(dim=(2, 4))
        out.append(1.0 - img)
    return torch.cat(out)
