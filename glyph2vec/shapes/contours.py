"""Zero-level contours of the exact field (marching squares, scikit-image).

Contours are closed polylines in field coordinates (y down). The field is padded
with a positive (outside) border so that shapes touching the window edge close.
Orientation follows the inside: with ``positive_orientation="low"`` scikit-image
winds every contour the same way around the inside (<= 0), so outer contours and
holes come out opposite to each other.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from skimage.measure import find_contours

from . import implicit
from .raster import Window, field_image

#: Default marching-squares grid over the window (cells per side).
DEFAULT_RESOLUTION = 512


def field_contours(params, resolution: int = DEFAULT_RESOLUTION,
                   window: Window = (-1.0, -1.0, 1.0, 1.0)) -> list[np.ndarray]:
    """Closed zero-level contours: list of (N, 2) arrays of field (x, y), no repeated end."""
    if resolution < 4:
        raise ValueError(f"contour resolution must be at least 4, got {resolution}")
    f = field_image(params, resolution, resolution, window).astype(np.float64)
    pad = max(float(np.abs(f).max()), 1.0)
    f = np.pad(f, 1, constant_values=pad)
    x0, y0, x1, y1 = window
    cw, ch = (x1 - x0) / resolution, (y1 - y0) / resolution
    out = []
    for c in find_contours(f, 0.0, positive_orientation="low"):
        rows, cols = c[:, 0] - 1, c[:, 1] - 1  # undo the padding; pixel centre = index + 0.5
        pts = np.stack([x0 + (cols + 0.5) * cw, y0 + (rows + 0.5) * ch], axis=1)
        if len(pts) > 1 and np.allclose(pts[0], pts[-1]):
            pts = pts[:-1]
        if len(pts) >= 3:
            out.append(pts)
    return out


#: Grid pitch of the clean contours, field units (2/512: ~2.4 font units at the written scale).
DEFAULT_PITCH = 2.0 / 512
#: Side of the coarse grid that finds the ink's bounding box before the fine grid is laid.
BOX_GRID = 64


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


def close_open(ramp: np.ndarray, close: float, open_: float) -> np.ndarray:
    """Morphological closing by a disk of ``close`` pixels, then opening by one of ``open_`` pixels,
    of the shape of a ramp image (inside > 0.5) (:func:`dilate`, :func:`erode`). Where the shape is unchanged the ramp (and its sub-pixel boundary) is kept;
    elsewhere the new shape's pixels are 0 or 1."""
    mask = ramp > 0.5
    closed = erode(dilate(mask, close), close) if close > 0 else mask
    opened = dilate(erode(closed, open_), open_) if open_ > 0 else closed
    return np.where(opened == mask, ramp, opened.astype(ramp.dtype))


def dilate(mask: np.ndarray, radius: float) -> np.ndarray:
    """Pixels within ``radius`` pixels (centre to centre) of a pixel of ``mask``: the Euclidean
    distance transform's ``edt(~mask) <= radius``, as a convolution with the disk of that radius
    (no scipy.ndimage, whose import costs 0.3 s a run)."""
    r = int(np.floor(radius))
    if r < 1:
        return mask.copy()
    dy, dx = np.mgrid[-r:r + 1, -r:r + 1]
    disk = torch.from_numpy((dy * dy + dx * dx <= radius * radius).astype(np.float32))[None, None]
    m = torch.from_numpy(mask.astype(np.float32))[None, None]
    return (torch.nn.functional.conv2d(m, disk, padding=r)[0, 0] > 0.5).numpy()


def erode(mask: np.ndarray, radius: float) -> np.ndarray:
    """Pixels whose every pixel within ``radius`` lies in ``mask`` (pixels beyond the image count
    as inside, as for ``edt(mask) > radius``)."""
    return ~dilate(~mask, radius)


#: Coarse-to-fine: the coarse grid's pitch in fine pixels; fine pixels are evaluated only within
#: BAND coarse pitches of the boundary (elsewhere the coarse sign decides).
COARSE = 4
BAND = 1.5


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


@dataclass(frozen=True, eq=False)
class SampledField:
    """A glyph's field sampled at the pixel centres of a grid over ``window``: signed distance in
    field units, <= 0 inside (e.g. :func:`glyph2vec.images.follow.follow_fields`). Contoured like curve
    parameters by :func:`clean_contours`."""

    values: np.ndarray  # (H, W) float32, row 0 at the window's y0
    window: Window  # (x0, y0, x1, y1), field units

    @property
    def pitch(self) -> float:
        return (self.window[2] - self.window[0]) / self.values.shape[1]


#: Sampled pixels kept around the ink when a sampled field is cropped to it.
CROP_MARGIN = 4


def sampled_ramp(field: SampledField) -> tuple[np.ndarray, Window] | None:
    """:func:`boundary_ramp` of a sampled field, on its own grid cropped to the ink."""
    ramp = np.clip(0.5 - field.values / field.pitch, 0.0, 1.0).astype(np.float32)
    rows, cols = np.nonzero(ramp > 0)
    if rows.size == 0:
        return None
    h, w = ramp.shape
    r0, r1 = max(0, rows.min() - CROP_MARGIN), min(h, rows.max() + 1 + CROP_MARGIN)
    c0, c1 = max(0, cols.min() - CROP_MARGIN), min(w, cols.max() + 1 + CROP_MARGIN)
    x0, y0, _, _ = field.window
    p = field.pitch
    return ramp[r0:r1, c0:c1], (x0 + c0 * p, y0 + r0 * p, x0 + c1 * p, y0 + r1 * p)


@torch.no_grad()
def boundary_ramp(params, pitch: float) -> tuple[np.ndarray, Window] | None:
    """The glyph as a ramp image over its ink window: 1 inside, 0 outside, linear across one
    pixel at the boundary (sub-pixel position kept). Evaluated coarse-to-fine: only pixels near
    the boundary see the fine grid. -> (ramp (H, W) float32, window) or None when empty.
    A :class:`SampledField` is read on its own grid instead (``pitch`` unused)."""
    if isinstance(params, SampledField):
        return sampled_ramp(params)
    P = torch.as_tensor(params, dtype=torch.float32)
    window = ink_window(P, pitch)
    if window is None:
        return None
    x0, y0, x1, y1 = window
    nx, ny = int(round((x1 - x0) / pitch)), int(round((y1 - y0) / pitch))
    cx, cy = -(-nx // COARSE), -(-ny // COARSE)
    big = pitch * COARSE
    coarse = active_distance(P, implicit.pixel_centres(cy, cx, (x0, y0, x0 + cx * big, y0 + cy * big)))
    coarse = coarse.view(cy, cx).numpy()
    up = np.repeat(np.repeat(coarse, COARSE, 0), COARSE, 1)[:ny, :nx]  # (ny, nx)
    ramp = (up <= 0).astype(np.float32)
    band = np.abs(up) < BAND * big
    rr, cc = np.nonzero(band)
    if rr.size:
        pts = torch.from_numpy(np.stack([x0 + (cc + 0.5) * pitch, y0 + (rr + 0.5) * pitch], 1).astype(np.float32))
        d = active_distance(P, pts).numpy()
        ramp[rr, cc] = np.clip(0.5 - d / pitch, 0.0, 1.0)
    return ramp, window


def clean_contours(params, pitch: float = DEFAULT_PITCH, clean_radius: float = 0.0,
                   spur_radius: float | None = None) -> list[np.ndarray]:
    """Closed outline polylines of a glyph in field coordinates (y down), on a grid of ``pitch``
    laid over the ink only (:func:`boundary_ramp`: sub-pixel accurate).

    With ``clean_radius`` (field units) > 0 the shape is closed by a disk of that radius and
    then opened by one of ``spur_radius`` (default: the same) (:func:`close_open`): notches
    narrower than the first disk are filled and spurs thinner than the second removed, where
    primitives meet; features wider than them stay.
    Orientation as :func:`field_contours` (the inside on the same side)."""
    got = boundary_ramp(params, pitch)
    if got is None:
        return []
    ramp, (x0, y0, _, _) = got
    pitch = params.pitch if isinstance(params, SampledField) else pitch
    spur_radius = clean_radius if spur_radius is None else spur_radius
    pad = 1 + int(np.ceil(max(clean_radius, spur_radius) / pitch))
    ramp = np.pad(ramp, pad, constant_values=0.0)
    if clean_radius > 0 or spur_radius > 0:
        ramp = close_open(ramp, clean_radius / pitch, spur_radius / pitch)
    x0, y0 = x0 - (pad - 1) * pitch, y0 - (pad - 1) * pitch
    out = []
    for c in find_contours(ramp, 0.5, positive_orientation="high"):
        rows, cols = c[:, 0] - 1, c[:, 1] - 1
        xy = np.stack([x0 + (cols + 0.5) * pitch, y0 + (rows + 0.5) * pitch], axis=1)
        if len(xy) > 1 and np.allclose(xy[0], xy[-1]):
            xy = xy[:-1]
        if len(xy) >= 3:
            out.append(xy)
    return out
