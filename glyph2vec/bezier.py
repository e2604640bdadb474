"""Fit closed polylines with quadratic Bézier splines, drawn onto a pen.

Pure functions with explicit tolerances, in the style of fontTools' cu2qu:

1. corners are found on the polyline (turning angle over a span above
   ``corner_angle``) and the contour is cut there;
2. each piece is fitted with cubic Béziers by Schneider's algorithm (the
   ``beziers`` package, Inkscape's fitter) within ``tolerance / 2``;
3. each cubic becomes a quadratic spline with ``fontTools.cu2qu`` within
   ``tolerance / 2``.

So every fitted point lies within ``tolerance`` of the polyline (in the units of
the points). The result leaves this module only by being drawn onto a pen
(``moveTo``/``lineTo``/``qCurveTo``/``closePath``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from beziers.path import BezierPath
from beziers.point import Point
from fontTools.cu2qu import curve_to_quadratic

#: Turning angle (degrees) above which a polyline vertex is a corner.
DEFAULT_CORNER_ANGLE = 40.0
#: Max segments per piece handed to the fitter (``beziers`` silently stops at its default of 20).
MAX_SEGMENTS = 10_000


class FitError(ValueError):
    """The polyline cannot be fitted (too few points, bad tolerance)."""


@dataclass(frozen=True)
class FitSettings:
    tolerance: float = 2.0  # max distance of the fitted curve from the polyline, in point units
    corner_angle: float = DEFAULT_CORNER_ANGLE  # degrees of turning that make a corner
    corner_span: float = 4.0  # arc length on each side used to measure turning, in point units


def _dedupe(points: np.ndarray) -> np.ndarray:
    """Drop repeated consecutive points and a closing duplicate: (N, 2) -> (M, 2)."""
    keep = np.ones(len(points), dtype=bool)
    keep[1:] = np.any(np.abs(np.diff(points, axis=0)) > 1e-9, axis=1)
    pts = points[keep]
    if len(pts) > 1 and np.allclose(pts[0], pts[-1]):
        pts = pts[:-1]
    return pts


def find_corners(points: np.ndarray, angle: float, span: float) -> list[int]:
    """Indices of corner vertices of a closed polyline (N, 2).

    The turning at vertex i is measured between the chords to the vertices an arc
    length ``span`` before and after it; local maxima above ``angle`` degrees count.
    """
    n = len(points)
    if n < 5:
        return list(range(n))
    seg = np.linalg.norm(np.roll(points, -1, axis=0) - points, axis=1)  # (N,) edge i -> i+1
    total = seg.sum()
    span = min(span, total / 6)
    arc = np.concatenate([[0.0], np.cumsum(seg)])  # arc[i] = length from 0 to i
    ext = np.concatenate([arc[:-1] - total, arc[:-1], arc[:-1] + total])  # 3N positions
    idx = np.arange(n)
    fwd = np.searchsorted(ext, arc[:-1] + total + span) % n
    back = (np.searchsorted(ext, arc[:-1] + total - span, side="right") - 1) % n
    a = points - points[back]
    b = points[fwd] - points
    cos = (a * b).sum(1) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1) + 1e-12)
    turn = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))  # (N,)
    corners = []
    for i in idx[turn > angle]:
        # local maximum within the span on both sides (ties: first index wins)
        lo, hi = back[i], fwd[i]
        window = np.arange(lo, lo + ((hi - lo) % n) + 1) % n
        best = window[np.argmax(turn[window])]
        if best == i:
            corners.append(int(i))
    return corners


def _fit_piece(pts: np.ndarray, tol: float) -> list[tuple]:
    """Cubic fit of an open piece (M, 2): list of ((x0,y0),(x1,y1),(x2,y2),(x3,y3))."""
    if len(pts) == 2:
        return [("line", tuple(pts[0]), tuple(pts[1]))]
    path = BezierPath.fromPoints([Point(float(x), float(y)) for x, y in pts], error=(tol / 2) ** 2,
                                 cornerTolerance=180.0, maxSegments=MAX_SEGMENTS)
    segs = path.asSegments() if path is not None else []
    out = []
    for s in segs:
        p = [(q.x, q.y) for q in s.points]
        out.append(("cubic", *p) if len(p) == 4 else ("line", p[0], p[-1]))
    # the fitter can silently give up; then fall back to the polyline itself
    ok = bool(out) and np.allclose(out[0][1], pts[0], atol=1e-6) and np.allclose(out[-1][-1], pts[-1], atol=1e-6)
    ok = ok and all(np.allclose(a[-1], b[1], atol=1e-6) for a, b in zip(out, out[1:]))
    if not ok:
        return [("line", tuple(pts[i]), tuple(pts[i + 1])) for i in range(len(pts) - 1)]
    return out


def fit_closed(points, pen, settings: FitSettings = FitSettings()) -> None:
    """Fit a closed polyline (N, 2) and draw it on ``pen`` as one closed contour.

    The contour keeps the polyline's direction. Raises :class:`FitError`.
    """
    if settings.tolerance <= 0:
        raise FitError(f"tolerance must be positive, got {settings.tolerance}")
    pts = _dedupe(np.asarray(points, dtype=np.float64))
    if len(pts) < 3:
        raise FitError(f"a closed contour needs at least 3 distinct points, got {len(pts)}")
    corners = find_corners(pts, settings.corner_angle, settings.corner_span)
    if len(corners) < 2:
        # smooth loop: cut at the start (or the corner) and at the farthest point
        start = corners[0] if corners else 0
        far = int(np.argmax(np.linalg.norm(pts - pts[start], axis=1)))
        corners = sorted({start, far})
    n = len(pts)
    pts = np.roll(pts, -corners[0], axis=0)
    cuts = [(c - corners[0]) % n for c in corners] + [n]
    closed = np.vstack([pts, pts[:1]])
    pen.moveTo(tuple(map(float, closed[0])))
    half = settings.tolerance / 2
    for a, b in zip(cuts, cuts[1:]):
        for seg in _fit_piece(closed[a:b + 1], settings.tolerance):
            if seg[0] == "line":
                pen.lineTo(tuple(map(float, seg[2])))
            else:
                quad = curve_to_quadratic(seg[1:], half)
                if len(quad) == 2 or _is_straight(quad, half):
                    pen.lineTo(tuple(map(float, quad[-1])))
                else:
                    pen.qCurveTo(*[tuple(map(float, q)) for q in quad[1:]])
    pen.closePath()


def _is_straight(quad, tol) -> bool:
    """True when every off-curve point lies within ``tol`` of the chord."""
    (x0, y0), (x1, y1) = quad[0], quad[-1]
    dx, dy = x1 - x0, y1 - y0
    length = math.hypot(dx, dy)
    if length == 0:
        return False
    return all(abs((qx - x0) * dy - (qy - y0) * dx) / length <= tol for qx, qy in quad[1:-1])


def polygon_area(points: np.ndarray) -> float:
    """Signed area (shoelace): positive when counter-clockwise in a y-up frame."""
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
