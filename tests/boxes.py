"""Analytic curve parameters for tests: glyphs made of boxes in font units (the written convention),
whose widths, gaps and field levels are known exactly."""

import numpy as np

from glyph2vec.shapes.convention import DEFAULT

S = DEFAULT.units_per_field  # font units a field unit
V, P = 16, 6


def field_x(units: float) -> float:
    """A font x (ink starting near the left of the square) as a field x."""
    return -0.6 + units / S


def field_y(units: float) -> float:
    """A font y (above the baseline) as a field y (down)."""
    return DEFAULT.baseline_y - units / S


def box_glyph(*boxes):
    """Curve parameters (16, 6, 6) of the union of boxes (x0, x1, y0, y1[, lift]) in font units (y up),
    each one primitive's curves: the max of four half-planes (the two spare curves repeat one); the unused
    primitives are never inside. A box with ``lift`` has its field raised by that many units: its ink is
    that much thinner on every side, and a box thinner than twice its lift is a valley of the field that
    stops ``lift - half its width`` short of zero."""
    params = np.zeros((V, P, 6), np.float32)
    params[:, :, 5] = 1.0
    for k, (x0, x1, y0, y1, *lift) in enumerate(boxes):
        d = (lift[0] if lift else 0.0) / S
        X0, X1, Y0, Y1 = field_x(x0), field_x(x1), field_y(y1), field_y(y0)
        half = [[0, 0, 0, 1, 0, -X1 + d], [0, 0, 0, -1, 0, X0 + d], [0, 0, 0, 0, 1, -Y1 + d], [0, 0, 0, 0, -1, Y0 + d]]
        params[k] = half + half[:2]
    return params
