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

import math
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from . import implicit
from .ramp import Ramp, Window, close_open

#: Points evaluated at once (x v x p x 4 bytes: 131072 x 96 x 4 = 50 MB).
DEFAULT_TILE_POINTS = 1 << 17
#: Images with at most this many pixels are supersampled everywhere.
FULL_SUPERSAMPLE_MAX = 256 * 256
#: Sub-samples per pixel side at the boundary.
DEFAULT_SUPERSAMPLE = 4
#: Block side (pixels) for skipping regions far from the boundary in large renders.
CELL = 8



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


#: Above this many pixels an image's coverage is computed in bands of rows (memory bounded by a band;
#: images up to 4096 x 4096 are computed whole, as before).
BAND_PIXELS = 4096 * 4096


@torch.no_grad()
def coverage(params, height: int, width: int | None = None, window: Window = (-1.0, -1.0, 1.0, 1.0),
             supersample: int = DEFAULT_SUPERSAMPLE, tile_points: int = DEFAULT_TILE_POINTS) -> np.ndarray:
    """Ink coverage in [0, 1] per pixel: float32 (H, W), 1 = fully inside."""
    width = height if width is None else width
    if height < 1 or width < 1:
        raise ValueError(f"image size must be positive, got {height}x{width}")
    if supersample < 1:
        raise ValueError(f"supersample must be >= 1, got {supersample}")
    x0, y0, x1, y1 = window
    pw, ph = (x1 - x0) / width, (y1 - y0) / height
    if height * width > BAND_PIXELS and height > CELL:  # a poster-sized image: band by band, in bounded memory
        rows = max(CELL, BAND_PIXELS // width // CELL * CELL)
        out = np.empty((height, width), np.float32)
        for r in range(0, height, rows):
            n = min(rows, height - r)
            out[r:r + n] = coverage(params, n, width, (x0, y0 + r * ph, x1, y0 + (r + n) * ph), supersample,
                                    tile_points)
        return out
    p = _as_params(params)
    s = supersample
    if height * width <= FULL_SUPERSAMPLE_MAX or s == 1:
        if s == 1:
            return (field_image(params, height, width, window, tile_points) <= 0).astype(np.float32)
        inside = field_image(params, height * s, width * s, window, tile_points) <= 0
        return inside.reshape(height, s, width, s).mean(axis=(1, 3), dtype=np.float32)
    centre = _inside_at_centres(p, height, width, window, tile_points)  # (H, W) bool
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


def lipschitz_bound(params: torch.Tensor, window: Window) -> float:
    """An upper bound of |grad SDF| over ``window`` for params (1, v, p, 6).

    For d = a x^2 + b xy + c y^2 + d x + e y + f, |dd/dx| <= 2|a|X + |b|Y + |d| and
    |dd/dy| <= |b|X + 2|c|Y + |e| with X, Y the largest |x|, |y| in the window;
    max and min of L-Lipschitz functions are L-Lipschitz.
    """
    x0, y0, x1, y1 = window
    X, Y = max(abs(x0), abs(x1)), max(abs(y0), abs(y1))
    a, b, c, d, e = (params[..., k].abs() for k in range(5))
    gx = 2 * a * X + b * Y + d
    gy = b * X + 2 * c * Y + e
    return float(torch.sqrt(gx * gx + gy * gy).max())


def _inside_at_centres(p: torch.Tensor, height: int, width: int, window: Window, tile: int) -> torch.Tensor:
    """Sign of the exact field at pixel centres, (H, W) bool, skipping blocks far from the boundary.

    The image is cut into CELL x CELL blocks; a block whose centre value exceeds the
    Lipschitz bound times its radius (grown by one pixel, so neighbours agree too)
    has one sign throughout and is filled without evaluating its pixels.
    """
    x0, y0, x1, y1 = window
    pw, ph = (x1 - x0) / width, (y1 - y0) / height
    k = CELL
    hc, wc = -(-height // k), -(-width // k)
    cells = implicit.pixel_centres(hc, wc, (x0, y0, x0 + wc * k * pw, y0 + hc * k * ph))
    fc = _field_at(p, cells, tile).reshape(hc, wc)
    grown = (x0 - pw, y0 - ph, x0 + (wc * k + 1) * pw, y0 + (hc * k + 1) * ph)
    radius = 0.5 * math.hypot((k + 2) * pw, (k + 2) * ph)
    unsure = fc.abs() <= lipschitz_bound(p, grown) * radius  # (hc, wc)
    inside = (fc <= 0).repeat_interleave(k, 0).repeat_interleave(k, 1)[:height, :width].clone()
    cr, cc = torch.nonzero(unsure, as_tuple=True)
    if cr.numel():
        offs = torch.arange(k)
        rows = (cr[:, None, None] * k + offs[None, :, None]).expand(-1, k, k).reshape(-1)
        cols = (cc[:, None, None] * k + offs[None, None, :]).expand(-1, k, k).reshape(-1)
        keep = (rows < height) & (cols < width)
        rows, cols = rows[keep], cols[keep]
        pts = torch.stack([x0 + (cols + 0.5) * pw, y0 + (rows + 0.5) * ph], -1).to(torch.float32)
        inside[rows, cols] = _field_at(p, pts, tile) <= 0
    return inside


def render(params, height: int, width: int | None = None, window: Window = (-1.0, -1.0, 1.0, 1.0),
           supersample: int = DEFAULT_SUPERSAMPLE, tile_points: int = DEFAULT_TILE_POINTS) -> np.ndarray:
    """Glyph image in the dataset convention: float32 (H, W), 0 = ink, 1 = paper."""
    return 1.0 - coverage(params, height, width, window, supersample, tile_points)


#: Pixels converted to 8 bits at a time (the float temporaries of a poster-sized image stay small).
UINT8_CHUNK = 1 << 22


def to_uint8(image: np.ndarray) -> np.ndarray:
    """A float image in [0, 1] as 8-bit gray, converted a band of rows at a time."""
    image = np.asarray(image)
    if image.ndim < 2:
        return np.round(np.clip(image, 0.0, 1.0) * 255.0).astype(np.uint8)
    out = np.empty(image.shape, np.uint8)
    rows = max(1, UINT8_CHUNK // max(1, image[0].size))
    for r in range(0, image.shape[0], rows):
        out[r:r + rows] = np.round(np.clip(image[r:r + rows], 0.0, 1.0) * 255.0)
    return out


def save_png(image: np.ndarray, path: Path) -> None:
    """A float image (0 ink .. 1 paper) as an 8-bit gray PNG, written atomically (the old file or the
    whole new one, whatever stops the write)."""
    from ..files import png_bytes, write_atomic

    write_atomic(path, png_bytes(to_uint8(image)))


# --------------------------------------------------------------------------- the ramp of the outline


#: Side of the coarse grid that finds the ink's bounding box before the fine grid is laid.
BOX_GRID = 64
#: Coarse-to-fine: the coarse grid's pitch in fine pixels; fine pixels are evaluated only within
#: BAND coarse pitches of the boundary (elsewhere the coarse sign decides).
COARSE = 4
BAND = 1.5


def ink_window(params, pitch: float, margin_px: int = 4) -> Window | None:
    """The field window that holds the ink (from a coarse grid), padded by ``margin_px`` fine pixels
    and one coarse cell, snapped to the fine grid. None when the glyph is empty."""
    f = field_image(params, BOX_GRID, BOX_GRID)
    inside = f <= 0
    if not inside.any():
        return None
    rows, cols = np.nonzero(inside)
    cell = 2.0 / BOX_GRID
    pad = cell + margin_px * pitch
    x0, x1 = -1.0 + cols.min() * cell - pad, -1.0 + (cols.max() + 1) * cell + pad
    y0, y1 = -1.0 + rows.min() * cell - pad, -1.0 + (rows.max() + 1) * cell + pad
    snap = lambda v, up: (np.ceil if up else np.floor)((v + 1.0) / pitch) * pitch - 1.0  # noqa: E731
    return (max(-1.0 - pad, snap(x0, False)), max(-1.0 - pad, snap(y0, False)),
            min(1.0 + pad, snap(x1, True)), min(1.0 + pad, snap(y1, True)))


def active_distance(P: torch.Tensor, pts: torch.Tensor) -> torch.Tensor:
    """Signed distance-like field: the exact field's active curve (the max within the min primitive)
    divided by that curve's gradient norm -- the exact field's sign and zero set, values in field
    units near the boundary. One matrix product and one gather, so fast.
    P (v, p, 6), pts (N, 2) -> (N,)."""
    v, p, _ = P.shape
    f = implicit.features(pts)  # (N, 6)
    vals = (f @ P.reshape(-1, 6).T).view(-1, v, p)  # (N, v, p)
    prim, j = vals.max(dim=2)  # (N, v)
    d, i = prim.min(dim=1)  # (N,)
    c = P[i, j.gather(1, i[:, None])[:, 0]]  # (N, 6): the active curve's coefficients
    x, y = pts[:, 0], pts[:, 1]
    gx = 2 * c[:, 0] * x + c[:, 1] * y + c[:, 3]
    gy = c[:, 1] * x + 2 * c[:, 2] * y + c[:, 4]
    return d * torch.rsqrt(gx * gx + gy * gy + 1e-6)


@torch.no_grad()
def curve_ramp(params, pitch: float, level: float = 0.0, window: Window | None = None):
    """Curve parameters (v, p, 6) as a :class:`~glyph2vec.shapes.ramp.Ramp` over their ink
    window: 1 inside, 0 outside, linear across one pixel at the boundary (:func:`active_distance`,
    sub-pixel position kept). Evaluated coarse-to-fine: only pixels near the boundary see the fine
    grid. ``level`` (field units): the glyph is where the field is at most ``level`` instead of 0, so
    every edge moves out by it (> 0: bolder, < 0: lighter) and the shape is kept. ``window``: the grid's
    window (on the pitch's grid; default: the ink's, :func:`ink_window`). None when the glyph is empty."""
    P = torch.as_tensor(params, dtype=torch.float32)
    if window is None:
        window = ink_window(P, pitch, LEVEL_MARGIN + int(math.ceil(max(level, 0.0) / pitch)))
    if window is None:
        return None
    x0, y0, x1, y1 = window
    nx, ny = int(round((x1 - x0) / pitch)), int(round((y1 - y0) / pitch))
    cx, cy = -(-nx // COARSE), -(-ny // COARSE)
    big = pitch * COARSE
    coarse = active_distance(P, implicit.pixel_centres(cy, cx, (x0, y0, x0 + cx * big, y0 + cy * big))) - level
    coarse = coarse.view(cy, cx).numpy()
    up = np.repeat(np.repeat(coarse, COARSE, 0), COARSE, 1)[:ny, :nx]  # (ny, nx)
    ramp = (up <= 0).astype(np.float32)
    band = np.abs(up) < BAND * big
    rr, cc = np.nonzero(band)
    if rr.size:
        pts = torch.from_numpy(np.stack([x0 + (cc + 0.5) * pitch, y0 + (rr + 0.5) * pitch], 1).astype(np.float32))
        d = active_distance(P, pts).numpy() - level
        ramp[rr, cc] = np.clip(0.5 - d / pitch, 0.0, 1.0)
    return Ramp(ramp, window, pitch, from_curves=True)


#: Fine pixels kept around the ink of a ramp (beyond its level, when bolder).
LEVEL_MARGIN = 4


#: A hole of a glyph drawn as its contour is filled when its inscribed radius is under this many line widths.
NARROWEST_HOLE = 1.0


def contour_ramp(params, pitch: float, width: float, clean: float = 0.0, spur: float = 0.0,
                 least_hole: float = 0.0, smooth: float = 0.0, ramp=None):
    """Curve parameters drawn as their contour, an outline face's glyph: a line ``width`` field units
    wide centred on the glyph's edge, as a :class:`~glyph2vec.shapes.ramp.Ramp`. The glyph is first
    cleaned as its outline would be (closed by ``clean``, opened by ``spur``, holes under ``least_hole``
    square field units filled: :func:`~glyph2vec.shapes.ramp.close_open`, and holes too narrow to draw
    round, :data:`NARROWEST_HOLE`) and its edge smoothed (a
    Gaussian of ``smooth`` field units over the ramp), so that no seam gets a line of its own and the line
    does not wobble; the line is measured from it by its distance transform (the field's own values deep
    inside a glyph are no distance where primitives meet). ``ramp``: the glyph's own ramp on ``pitch``
    (default :func:`curve_ramp`'s; e.g. made whole, :mod:`glyph2vec.outlines.mend`). None when the glyph is
    empty."""
    from scipy import ndimage

    plain = curve_ramp(params, pitch) if ramp is None else ramp
    if plain is None:
        return None
    pad = int(math.ceil((width / 2 + max(clean, spur)) / pitch)) + LEVEL_MARGIN
    values = close_open(np.pad(plain.values, pad), clean / pitch, spur / pitch)
    x0, y0, x1, y1 = plain.window
    holes, n = ndimage.label(values <= 0.5)
    small = np.bincount(holes.ravel()) * pitch * pitch < least_hole
    # a hole no wider than two lines is no counter to draw round: the line would fill it (a blob, or a ring
    # round a pinhole, a piece of its own inside the letter: a slit at a crotch, a seam's pinhole)
    inradius = ndimage.maximum(ndimage.distance_transform_edt(holes > 0), holes, np.arange(n + 1))
    small |= np.asarray(inradius) * pitch < NARROWEST_HOLE * width
    small[0] = False
    small[holes[0, 0]] = False  # the paper outside the glyph
    values = np.where(small[holes], 1.0, values)
    if smooth > 0:  # blurred, then steepened back to a ramp one pixel across (a Gaussian's slope at its edge)
        sigma = smooth / pitch
        values = np.clip(0.5 + (ndimage.gaussian_filter(values, sigma) - 0.5) * math.sqrt(2 * math.pi) * sigma, 0.0, 1.0)
    inside = values > 0.5
    # signed distance to the edge in pixels, from the pixel centres (the ramp's sub-pixel edge kept
    # for the pixels the edge crosses)
    edge = (values > 0.0) & (values < 1.0)
    d = np.where(inside, -ndimage.distance_transform_edt(inside), ndimage.distance_transform_edt(~inside))
    d = np.where(edge, 0.5 - values, d + np.where(inside, 0.5, -0.5))
    line = np.clip(0.5 - (np.abs(d) - width / 2 / pitch), 0.0, 1.0).astype(np.float32)
    window = (x0 - pad * pitch, y0 - pad * pitch, x1 + pad * pitch, y1 + pad * pitch)
    return type(plain)(line, window, pitch, from_curves=True)


@torch.no_grad()
def left_runs(params, ys, pitch: float, least: float = 0.0) -> list:
    """The width (field units) of the first ink run from the left that is at least ``least`` wide, along
    each horizontal line y in ``ys`` (field units) across the glyph's ink window (:func:`ink_window`), sampled
    every ``pitch`` with the edges placed where the field crosses zero between samples; None on a line with
    no such run."""
    P = torch.as_tensor(params, dtype=torch.float32)
    window = ink_window(P, pitch)  # the lines are sampled across the ink only
    ys = np.asarray(ys, np.float64)
    if window is None:
        return [None] * len(ys)
    n = int(round((window[2] - window[0]) / pitch))
    xs = window[0] + (np.arange(n) + 0.5) * pitch
    pts = np.stack(np.broadcast_arrays(xs[None, :], ys[:, None]), -1).reshape(-1, 2)
    d = active_distance(P, torch.from_numpy(pts.astype(np.float32))).numpy().reshape(len(ys), n)

    def edge(r, i):  # where the field crosses zero between samples i - 1 and i
        return xs[i - 1] + pitch * r[i - 1] / (r[i - 1] - r[i])

    out = []
    for r in d:
        inside = np.concatenate([[False], r <= 0, [False]])
        starts = np.nonzero(inside[1:-1] & ~inside[:-2])[0]
        ends = np.nonzero(inside[1:-1] & ~inside[2:])[0] + 1  # first sample outside after each run
        width = None
        for i, j in zip(starts, ends):
            if i == 0 or j >= n:  # a run cut by the window's edge is no stem
                continue
            w = edge(r, j) - edge(r, i)
            if w >= least:
                width = float(w)
                break
        out.append(width)
    return out
