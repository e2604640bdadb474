"""Zero-level contours of a glyph's ramp image (marching squares, scikit-image), cleaned of notches
and spurs (scipy.ndimage morphology). numpy only: the outline workers run this without torch.

A glyph reaches this module as a :class:`~glyph2vec.shapes.ramp.Ramp` (1 inside, 0 outside, linear across one pixel at the
boundary): of curve parameters it is made by :func:`glyph2vec.shapes.raster.curve_ramp`, of a
:class:`SampledField` by :func:`sampled_ramp`. Contours are closed polylines in field coordinates
(y down); scikit-image winds every contour the same way around the inside, so outer contours and
holes come out opposite to each other.
"""

from __future__ import annotations

import numpy as np
from skimage.measure import find_contours

from .ramp import DEFAULT_PITCH, Ramp, SampledField, Window, close_open, dilate, disk, erode  # noqa: F401 - here too

#: Sampled pixels kept around the ink when a sampled field is cropped to it.
CROP_MARGIN = 4


def sampled_ramp(field: SampledField) -> Ramp | None:
    """The ramp of a sampled field, on its own grid cropped to the ink; None when empty."""
    ramp = np.clip(0.5 - field.values / field.pitch, 0.0, 1.0).astype(np.float32)
    rows, cols = np.nonzero(ramp > 0)
    if rows.size == 0:
        return None
    h, w = ramp.shape
    r0, r1 = max(0, rows.min() - CROP_MARGIN), min(h, rows.max() + 1 + CROP_MARGIN)
    c0, c1 = max(0, cols.min() - CROP_MARGIN), min(w, cols.max() + 1 + CROP_MARGIN)
    x0, y0, _, _ = field.window
    p = field.pitch
    return Ramp(ramp[r0:r1, c0:c1], (x0 + c0 * p, y0 + r0 * p, x0 + c1 * p, y0 + r1 * p), p, from_curves=False)


def glyph_ramp(shape, pitch: float = DEFAULT_PITCH) -> Ramp | None:
    """Any glyph shape as its ramp: a :class:`Ramp` as it is, a :class:`SampledField` on its own
    grid, curve parameters (v, p, 6) on a grid of ``pitch`` over their ink (this imports torch); None
    (no ink: what a shape without ink gives here) as it is."""
    if shape is None or isinstance(shape, Ramp):
        return shape
    if isinstance(shape, SampledField):
        return sampled_ramp(shape)
    from .raster import curve_ramp

    return curve_ramp(shape, pitch)


def clean_contours(shape, pitch: float = DEFAULT_PITCH, clean_radius: float = 0.0,
                   spur_radius: float | None = None) -> list[np.ndarray]:
    """Closed outline polylines of a glyph (curve parameters, a sampled field or a ramp:
    :func:`glyph_ramp`) in field coordinates (y down), sub-pixel accurate.

    With ``clean_radius`` (field units) > 0 the shape is closed by a disk of that radius and
    then opened by one of ``spur_radius`` (default: the same) (:func:`close_open`): notches
    narrower than the first disk are filled and spurs thinner than the second removed, where
    primitives meet; features wider than them stay. The inside is on the same side of every contour."""
    got = glyph_ramp(shape, pitch)
    if got is None:
        return []
    ramp, (x0, y0, _, _), pitch = got.values, got.window, got.pitch
    spur_radius = clean_radius if spur_radius is None else spur_radius
    pad = 1 + int(np.ceil(max(clean_radius, spur_radius) / pitch))
    ramp = np.pad(ramp, pad, constant_values=0.0)
    if clean_radius > 0 or spur_radius > 0:
        ramp = close_open(ramp, clean_radius / pitch, spur_radius / pitch)
    x0, y0 = x0 - (pad - 1) * pitch, y0 - (pad - 1) * pitch
    return _closed(find_contours(ramp, 0.5, positive_orientation="high"), x0, y0, pitch, pitch)


def _closed(found: list, x0: float, y0: float, cw: float, ch: float) -> list[np.ndarray]:
    """scikit-image's contours of a padded grid (one pixel each side) -> field (x, y) polylines,
    no repeated end, at least 3 points."""
    out = []
    for c in found:
        rows, cols = c[:, 0] - 1, c[:, 1] - 1  # undo the padding; pixel centre = index + 0.5
        xy = np.stack([x0 + (cols + 0.5) * cw, y0 + (rows + 0.5) * ch], axis=1)
        if len(xy) > 1 and np.allclose(xy[0], xy[-1]):
            xy = xy[:-1]
        if len(xy) >= 3:
            out.append(xy)
    return out


def field_contours(params, resolution: int = 512, window: Window = (-1.0, -1.0, 1.0, 1.0)) -> list[np.ndarray]:
    """Closed zero-level contours of the exact field of curve parameters on a plain grid over
    ``window`` (a reference for the tests): list of (N, 2) arrays of field (x, y), no repeated end."""
    from .raster import field_image

    if resolution < 4:
        raise ValueError(f"contour resolution must be at least 4, got {resolution}")
    f = field_image(params, resolution, resolution, window).astype(np.float64)
    pad = max(float(np.abs(f).max()), 1.0)
    f = np.pad(f, 1, constant_values=pad)
    x0, y0, x1, y1 = window
    return _closed(find_contours(f, 0.0, positive_orientation="low"), x0, y0,
                   (x1 - x0) / resolution, (y1 - y0) / resolution)
