"""A glyph as an image over its ink, and the morphology on it: the value types the contouring
(:mod:`glyph2vec.shapes.contours`) and the rasterisation (:mod:`glyph2vec.shapes.raster`) share, a
:class:`SampledField` (signed distances at pixel centres) and a :class:`Ramp` (1 inside, 0 outside, linear
across one pixel at the boundary), and closing and opening by disks. numpy only: the outline workers run
this without torch."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

Window = tuple  # (x0, y0, x1, y1) in field units; row 0 at y0

#: Grid pitch of the clean contours, field units (2/512: ~2.4 font units at the written scale).
DEFAULT_PITCH = 2.0 / 512


@dataclass(frozen=True, eq=False)
class SampledField:
    """A glyph's field sampled at the pixel centres of a grid over ``window``: signed distance in
    field units, <= 0 inside (e.g. :func:`glyph2vec.images.follow.follow_fields`). Contoured like curve
    parameters by :func:`glyph2vec.shapes.contours.clean_contours`."""

    values: np.ndarray  # (H, W) float32, row 0 at the window's y0
    window: Window  # (x0, y0, x1, y1), field units

    @property
    def pitch(self) -> float:
        return (self.window[2] - self.window[0]) / self.values.shape[1]


@dataclass(frozen=True, eq=False)
class Ramp:
    """A glyph as a ramp image over its ink: 1 inside, 0 outside, linear across one pixel at the
    boundary (its sub-pixel position kept); what :func:`glyph2vec.shapes.contours.clean_contours` contours."""

    values: np.ndarray  # (H, W) float32, row 0 at the window's y0
    window: Window  # (x0, y0, x1, y1), field units
    pitch: float  # field units a pixel
    from_curves: bool  # made of a model's curve parameters (else of a sampled field)


def disk(radius: float) -> np.ndarray:
    """The pixels within ``radius`` of the centre pixel (centre to centre), a boolean square."""
    r = int(np.floor(radius))
    dy, dx = np.mgrid[-r:r + 1, -r:r + 1]
    return dy * dy + dx * dx <= radius * radius


def dilate(mask: np.ndarray, radius: float) -> np.ndarray:
    """Pixels within ``radius`` pixels (centre to centre) of a pixel of ``mask`` (pixels beyond the
    image count as outside)."""
    from scipy.ndimage import binary_dilation

    if radius < 1:
        return mask.copy()
    return binary_dilation(mask, structure=disk(radius))


def erode(mask: np.ndarray, radius: float) -> np.ndarray:
    """Pixels whose every pixel within ``radius`` lies in ``mask`` (pixels beyond the image count
    as inside)."""
    return ~dilate(~mask, radius)


def close_open(ramp: np.ndarray, close: float, open_: float) -> np.ndarray:
    """Morphological closing by a disk of ``close`` pixels, then opening by one of ``open_`` pixels,
    of the shape of a ramp image (inside > 0.5) (:func:`dilate`, :func:`erode`). Where the shape is
    unchanged the ramp (and its sub-pixel boundary) is kept; elsewhere the new shape's pixels are 0 or 1."""
    mask = ramp > 0.5
    closed = erode(dilate(mask, close), close) if close > 0 else mask
    opened = dilate(erode(closed, open_), open_) if open_ > 0 else closed
    return np.where(opened == mask, ramp, opened.astype(ramp.dtype))
