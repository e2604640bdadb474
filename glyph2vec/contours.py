"""Zero-level contours of the exact field (marching squares, scikit-image).

Contours are closed polylines in field coordinates (y down). The field is padded
with a positive (outside) border so that shapes touching the window edge close.
Orientation follows the inside: with ``positive_orientation="low"`` scikit-image
winds every contour the same way around the inside (<= 0), so outer contours and
holes come out opposite to each other.
"""

from __future__ import annotations

import numpy as np
from skimage.measure import find_contours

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
