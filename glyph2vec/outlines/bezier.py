"""Fit closed polylines with TrueType quadratic splines, drawn onto a pen.

Pure functions with explicit tolerances, in the style of fontTools' cu2qu
(:func:`fit_closed_spline`):

1. corners are found on the polyline (turning angle over a span above
   ``corner_angle``) and the contour is cut there (each corner optionally rebuilt
   where its neighbouring pieces' tangents cross);
2. each piece is smoothed along its length and cut at its horizontal and vertical
   extrema, as a type designer puts on-curve points (:func:`fit_piece`);
3. each part between cuts is fitted by least-squares cubics with fixed end tangents,
   split where they miss the tolerance (:func:`fit_cubics`, after Schneider 1990), and
   each cubic becomes quadratics through fontTools' cu2qu; straight runs become lines.

The result leaves this module only by being drawn onto a pen
(``moveTo``/``lineTo``/``qCurveTo``/``closePath``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Turning angle (degrees) above which a polyline vertex is a corner.
DEFAULT_CORNER_ANGLE = 40.0


class FitError(ValueError):
    """The polyline cannot be fitted (too few points, bad tolerance)."""


@dataclass(frozen=True)
class FitSettings:
    tolerance: float = 2.0  # max distance of the fitted curve from the polyline, in point units
    corner_angle: float = DEFAULT_CORNER_ANGLE  # degrees of turning that make a corner
    corner_span: float = 4.0  # arc length on each side used to measure turning, in point units


def _near(a, b, atol: float = 1e-8, rtol: float = 1e-5) -> bool:
    """``np.allclose`` of two finite points (2,), without its array machinery (called some 10^4 times a
    font): |a - b| <= atol + rtol * |b| on both axes, in the same float64 arithmetic."""
    return all(abs(x - y) <= atol + rtol * abs(y) for x, y in zip(a.tolist(), b.tolist()))


def _dedupe(points: np.ndarray) -> np.ndarray:
    """Drop repeated consecutive points and a closing duplicate: (N, 2) -> (M, 2)."""
    keep = np.ones(len(points), dtype=bool)
    keep[1:] = np.any(np.abs(np.diff(points, axis=0)) > 1e-9, axis=1)
    pts = points[keep]
    if len(pts) > 1 and _near(pts[0], pts[-1]):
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


def polygon_area(points: np.ndarray) -> float:
    """Signed area (shoelace): positive when counter-clockwise in a y-up frame."""
    x, y = points[:, 0], points[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


#: Extrema closer than this (in the segment's parameter) to an end are not split off.
EXTREMUM_MARGIN = 0.03


def _chord_params(pts: np.ndarray) -> np.ndarray:
    """Chord-length parameters in [0, 1] of an open polyline's points (N, 2): (N,)."""
    arc = _arc(pts)
    return arc / (arc[-1] if arc[-1] > 0 else 1.0)


# --------------------------------------------------------------------------- cubic pieces between extrema
#
# A type designer puts on-curve points at a curve's extrema and draws one cubic between two of
# them. :func:`fit_piece` does the same: a piece is cut at its horizontal and vertical extrema
# (the tangent there is axis-aligned, shared by both sides, so the join is smooth), each part is
# fitted by least-squares cubics with fixed end tangents, split where it misses by more than the
# tolerance (Schneider, "An algorithm for automatically fitting digitized curves", Graphics
# Gems, 1990), and each cubic becomes TrueType quadratics through fontTools' cu2qu.

#: Newton reparameterisation rounds of a cubic fit before it is split.
CUBIC_NEWTON_ROUNDS = 4
#: The cubic-to-quadratic step's share of the tolerance, and at most this many point units: the
#: cubic fit takes the rest (a loose tolerance is there to smooth, which the cubics do).
QUADRATIC_SHARE, QUADRATIC_ERROR = 0.7, 1.0


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.hypot(*v))
    return v / n if n > 1e-12 else np.zeros(2)


def _basis(u: np.ndarray) -> tuple:
    """The cubic Bernstein weights at parameters ``u`` (N,), with ``1 - u``: (m, m^3, 3m^2u, 3mu^2, u^3),
    computed once a parameterisation and shared by the fit, its error and its Newton step."""
    m = 1 - u
    return m, m ** 3, 3 * m * m * u, 3 * m * u * u, u ** 3


def _cubic_at(c: np.ndarray, basis: tuple) -> np.ndarray:
    _, w0, w1, w2, w3 = basis
    return w0[:, None] * c[0] + w1[:, None] * c[1] + w2[:, None] * c[2] + w3[:, None] * c[3]


def _cubic_ls(pts: np.ndarray, basis: tuple, t0: np.ndarray, t1: np.ndarray) -> np.ndarray:
    """The cubic (4, 2) from pts[0] to pts[-1] leaving along ``t0`` and arriving against ``t1`` whose
    two handle lengths fit the points at the parameters of ``basis`` (:func:`_basis`) in least squares."""
    p0, p3 = pts[0], pts[-1]
    _, w0, b1, b2, w3 = basis
    a1, a2 = b1[:, None] * t0, b2[:, None] * t1
    rest = pts - ((w0 + b1)[:, None] * p0 + (b2 + w3)[:, None] * p3)
    total = np.add.reduce  # ndarray.sum's own reduction, without its wrapper (called some 10^5 times a font)
    c00, c01, c11 = total(a1 * a1, None), total(a1 * a2, None), total(a2 * a2, None)
    x0, x1 = total(a1 * rest, None), total(a2 * rest, None)
    det = c00 * c11 - c01 * c01
    chord = float(np.hypot(*(p3 - p0)))
    h0 = h1 = chord / 3
    if abs(det) > 1e-12 * max(1.0, c00 * c11):
        h0, h1 = (x0 * c11 - x1 * c01) / det, (c00 * x1 - c01 * x0) / det
    if not (1e-6 * chord < h0 < 2 * chord and 1e-6 * chord < h1 < 2 * chord):  # degenerate: the Gems' rule
        h0 = h1 = chord / 3
    c = np.empty((4, 2))
    c[0], c[1], c[2], c[3] = p0, p0 + h0 * t0, p3 + h1 * t1, p3
    return c


def _newton(c: np.ndarray, pts: np.ndarray, u: np.ndarray, basis: tuple, q: np.ndarray) -> np.ndarray:
    """One Newton step of each point's parameter toward its nearest point on the cubic ``c``; ``q`` is
    the cubic at ``u`` (:func:`_cubic_at` of ``basis``)."""
    m = basis[0]
    d1 = 3 * ((m * m)[:, None] * (c[1] - c[0]) + (2 * m * u)[:, None] * (c[2] - c[1]) + (u * u)[:, None] * (c[3] - c[2]))
    d2 = 6 * (m[:, None] * (c[2] - 2 * c[1] + c[0]) + u[:, None] * (c[3] - 2 * c[2] + c[1]))
    r = q - pts
    total = np.add.reduce
    den = total(d1 * d1, 1) + total(r * d2, 1)
    live = np.abs(den) > 1e-12
    step = np.where(live, total(r * d1, 1) / np.where(live, den, 1.0), 0.0)
    out = np.minimum(np.maximum(u - step, 0.0), 1.0)
    out[0], out[-1] = 0.0, 1.0
    return np.maximum.accumulate(out)


def fit_cubics(pts: np.ndarray, t0: np.ndarray, t1: np.ndarray, tol: float, depth: int = 0) -> list[np.ndarray]:
    """Cubics (4, 2) within ``tol`` of a polyline (N, 2) from its first to its last point, leaving
    along the unit tangent ``t0`` and arriving against ``t1`` (pointing back into the curve); split
    at the worst point, with a shared tangent there, until they fit."""
    u = _chord_params(pts)
    basis = _basis(u)
    c = _cubic_ls(pts, basis, t0, t1)
    for _ in range(CUBIC_NEWTON_ROUNDS + 1):
        q = _cubic_at(c, basis)
        err = np.hypot(*(q - pts).T)
        if err.max() <= tol:
            return [c]
        u = _newton(c, pts, u, basis, q)
        basis = _basis(u)
        c = _cubic_ls(pts, basis, t0, t1)
    err = np.hypot(*(_cubic_at(c, basis) - pts).T)
    if err.max() <= tol or len(pts) < 4 or depth > 12:
        return [c]
    k = int(np.clip(np.argmax(err[1:-1]) + 1, 1, len(pts) - 2))
    tc = _unit(pts[k - 1] - pts[k + 1])  # the tangent at the split, pointing back
    if not tc.any():
        tc = _unit(pts[k - 1] - pts[k])
    return fit_cubics(pts[:k + 1], t0, tc, tol, depth + 1) + fit_cubics(pts[k:], -tc, t1, tol, depth + 1)


def _end_tangent(pts: np.ndarray, reach: float) -> np.ndarray:
    """The unit direction leaving pts[0] along the polyline: to its first point ``reach`` away."""
    d = np.hypot(*(pts - pts[0]).T)
    far = np.nonzero(d >= reach)[0]
    return _unit(pts[far[0]] - pts[0]) if len(far) else _unit(pts[-1] - pts[0])


def _zigzag(v: np.ndarray, prominence: float) -> list[int]:
    """Indices of the alternating maxima and minima of a sequence, each confirmed once the sequence
    has moved ``prominence`` away from it (the start sets the first direction; the last, unconfirmed
    candidate is left out)."""
    out, trend, ext = [], 0, 0
    for i in range(1, len(v)):
        if trend == 0:
            if abs(v[i] - v[0]) >= prominence:
                trend, ext = (1 if v[i] > v[0] else -1), i
        elif trend * (v[i] - v[ext]) >= 0:  # still rising to a maximum / falling to a minimum
            ext = i
        elif trend * (v[ext] - v[i]) >= prominence:
            out.append(ext)
            trend, ext = -trend, i
    return out


def extrema(pts: np.ndarray, prominence: float) -> list[tuple[int, int]]:
    """Horizontal and vertical extrema inside an open polyline (N, 2): [(index, axis)] sorted by
    index, each standing out from the points between it and the next by at least ``prominence``
    along its axis (axis 0: an x extremum, where the curve runs vertically)."""
    out = [(i, axis) for axis in (0, 1) for i in _zigzag(pts[:, axis], prominence)]
    return sorted((i, a) for i, a in out if 0 < i < len(pts) - 1)


def fit_piece(pts: np.ndarray, tol: float, t0: np.ndarray | None = None, t1: np.ndarray | None = None) -> list[np.ndarray]:
    """A polyline piece (N, 2) -> quadratic segments (S, 3, 2) within ``tol``: a line when it is
    straight, else cut at its extrema (axis-aligned tangents) and fitted by cubics
    (:func:`fit_cubics`, end tangents ``t0``/``t1`` or estimated), each turned into quadratics by
    cu2qu. The ends are kept."""
    from fontTools.cu2qu import curve_to_quadratic

    a, b = pts[0], pts[-1]
    chord = b - a
    length = np.hypot(*chord)
    if len(pts) <= 2 or (length > 0 and (np.abs((pts[:, 0] - a[0]) * chord[1] - (pts[:, 1] - a[1]) * chord[0])
                                         / length).max() <= tol):
        return [np.array([a, (a + b) / 2, b])]
    reach = max(2.0 * tol, 0.02 * float(_arc(pts)[-1]))
    t0 = _end_tangent(pts, reach) if t0 is None else t0
    t1 = _end_tangent(pts[::-1], reach) if t1 is None else t1
    quad_tol = min(QUADRATIC_SHARE * tol, QUADRATIC_ERROR)
    found = extrema(pts, tol)
    cuts = [0] + [i for i, _ in found] + [len(pts) - 1]
    axes = dict(found)
    tangents = [t0]
    for i in cuts[1:-1]:  # at an x extremum the curve runs vertically, at a y extremum horizontally
        d = pts[min(i + 1, len(pts) - 1)] - pts[max(i - 1, 0)]
        tangents.append(np.array([0.0, np.sign(d[1]) or 1.0]) if axes[i] == 0 else np.array([np.sign(d[0]) or 1.0, 0.0]))
    segs = []
    for k, (i, j) in enumerate(zip(cuts, cuts[1:])):
        start = tangents[k]
        end = -tangents[k + 1] if k + 1 < len(cuts) - 1 else t1
        for c in fit_cubics(pts[i:j + 1], start, end, tol - quad_tol):
            q = np.asarray(curve_to_quadratic([tuple(p) for p in c], quad_tol), dtype=float)
            offs = q[1:-1]
            ons = [q[0]] + [(offs[m] + offs[m + 1]) / 2 for m in range(len(offs) - 1)] + [q[-1]]
            segs += [np.array([ons[m], offs[m], ons[m + 1]]) for m in range(len(offs))]
    return segs


def split_at_extrema(seg: np.ndarray) -> list[np.ndarray]:
    """A quadratic (3, 2) -> one or more whose interiors have no horizontal or vertical extremum.

    An extremum within EXTREMUM_MARGIN of an end is moved onto that end instead (the control
    point takes the end's coordinate, so the curve is flat there; it moves by at most
    EXTREMUM_MARGIN / 2 of |A - 2B + E|): a split there would leave a sliver that rounding to
    integer units can turn into a self-intersection, and no split leaves an extremum a font
    editor flags (FontForge's validate: 0.20 missing extrema per glyph without the snap)."""
    A, B, E = seg
    B = B.copy()
    ts = []
    for k in (0, 1):
        den = A[k] - 2 * B[k] + E[k]
        if abs(den) > 1e-12:
            t = (A[k] - B[k]) / den
            if EXTREMUM_MARGIN < t < 1 - EXTREMUM_MARGIN:
                ts.append(t)
            elif 0 < t <= EXTREMUM_MARGIN:
                B[k] = A[k]
            elif 1 - EXTREMUM_MARGIN <= t < 1:
                B[k] = E[k]
    from fontTools.misc.bezierTools import splitQuadraticAtT

    ts = sorted(ts)
    if len(ts) == 2 and ts[1] - ts[0] < EXTREMUM_MARGIN:  # two extrema together: one split
        ts = ts[:1]
    if not ts:
        return [np.array([A, B, E])]
    return [np.asarray(s, dtype=float) for s in splitQuadraticAtT(tuple(A), tuple(B), tuple(E), *ts)]


def _is_line(seg: np.ndarray, tol: float) -> bool:
    A, B, E = seg
    d = E - A
    n = np.hypot(*d)
    return n > 0 and abs((B[0] - A[0]) * d[1] - (B[1] - A[1]) * d[0]) / n <= tol


def _merge_lines(segs: list[np.ndarray], tol: float) -> list[tuple]:
    """Segments -> ops ("line", A, E) / ("quad", A, B, E); runs of nearly straight segments become
    one line when every joint they drop lies within ``tol / 2`` of it."""
    ops = []
    for seg in segs:
        if _is_line(seg, tol / 4):
            if ops and ops[-1][0] == "line":
                a, joints = ops[-1][1], ops[-1][3] + [seg[0]]
                d = seg[2] - a
                n = np.hypot(*d)
                if n > 0 and all(abs((j[0] - a[0]) * d[1] - (j[1] - a[1]) * d[0]) / n <= tol / 2 for j in joints):
                    ops[-1] = ("line", a, seg[2], joints)
                    continue
            ops.append(("line", seg[0], seg[2], []))
        else:
            ops.append(("quad", seg[0], seg[1], seg[2]))
    return ops


def draw_segments(segs: list[np.ndarray], pen, tol: float) -> None:
    """Quadratic segments of one closed contour -> pen: straight runs as lines, implied on-curve
    points wherever an on-curve point is the midpoint of its two off-curve neighbours."""
    ops = _merge_lines(segs, tol)
    def pt(p):
        return (float(p[0]), float(p[1]))

    pen.moveTo(pt(ops[0][1]))
    offs = []
    for k, op in enumerate(ops):
        if op[0] == "line":
            pen.lineTo(pt(op[2]))
            continue
        offs.append(pt(op[2]))
        nxt = ops[k + 1] if k + 1 < len(ops) else None
        implied = nxt is not None and nxt[0] == "quad" and _near(op[3], (op[2] + nxt[2]) / 2, atol=1e-6)
        if not implied:
            pen.qCurveTo(*offs, pt(op[3]))
            offs = []
    pen.closePath()


#: Most polyline points handed to one least-squares fit (denser pieces are subsampled).
MAX_FIT_POINTS = 100


def _tangent_line(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """Least-squares line through points (M, 2): (a point on it, unit direction), or None."""
    if len(pts) < 2:
        return None
    c = pts.mean(axis=0)
    _, sv, vt = np.linalg.svd(pts - c, full_matrices=False)
    if sv[0] <= 1e-9:
        return None
    return c, vt[0]


#: Unit directions whose cross product is smaller than this (lines within ~10 degrees of parallel) meet in
#: no sharp corner to rebuild (:func:`sharpen_corner`).
SHARP_SINE = 0.17


def intersect(l1, l2, least_sine: float = SHARP_SINE) -> np.ndarray | None:
    """Where the line through p along d meets the line through q along e (``l1 = (p, d)``, ``l2 = (q, e)``;
    d and e unit directions); None when the sine between them is under ``least_sine`` (near parallel)."""
    (p, d), (q, e) = l1, l2
    den = d[0] * e[1] - d[1] * e[0]
    if abs(den) < least_sine:
        return None
    t = ((q[0] - p[0]) * e[1] - (q[1] - p[1]) * e[0]) / den
    return p + t * d


def _arc(pts: np.ndarray) -> np.ndarray:
    """Arc length at each point of an open polyline (N, 2) from its first: (N,)."""
    d = pts[1:] - pts[:-1]
    out = np.zeros(len(pts))
    np.cumsum(np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]), out=out[1:])  # np.linalg.norm's sum, unchecked
    return out


#: A corner's tangent on each side is fitted over this many trims beyond the corner's rounding, or over
#: what the side has of its own between the roundings at its two ends (the top of a stem, a serif's
#: foot), when that is at least CORNER_ARM_LEAST trims long.
CORNER_ARM = 3.0
CORNER_ARM_LEAST = 1.0


def sharpen_corner(before: np.ndarray, after: np.ndarray, vertex: np.ndarray, trim: float) -> np.ndarray:
    """The corner point where the piece ``before`` (ending at the corner) and ``after`` (starting
    there) would meet if the rounding within ``trim`` of the corner were not there: the crossing
    of their tangent lines, each fitted from one trim beyond the corner over the next
    :data:`CORNER_ARM` trims of its side (less on a short side, which is rounded at both ends);
    ``vertex`` when a side is too short to tell its tangent or the lines do not cross nearby."""
    ab, aa = _arc(before[::-1]), _arc(after)
    reach_b = min((1.0 + CORNER_ARM) * trim, ab[-1] - trim)
    reach_a = min((1.0 + CORNER_ARM) * trim, aa[-1] - trim)
    if min(reach_b, reach_a) < (1.0 + CORNER_ARM_LEAST) * trim:  # too short a side to tell its tangent
        return vertex
    lb = _tangent_line(before[::-1][(ab >= trim) & (ab <= reach_b)])
    la = _tangent_line(after[(aa >= trim) & (aa <= reach_a)])
    if lb is None or la is None:
        return vertex
    x = intersect(lb, la)
    if x is None or np.hypot(*(x - vertex)) > 1.5 * trim:
        return vertex
    return x


def gaussian_along(pts: np.ndarray, sigma: float, wrap: bool) -> np.ndarray:
    """Gaussian filter of points (N, 2) along the first axis, sigma in samples, truncated at 4 sigma,
    wrapping round (closed) or repeating the end points (scipy.ndimage's ``gaussian_filter1d``)."""
    from scipy.ndimage import gaussian_filter1d

    return gaussian_filter1d(pts, sigma, axis=0, mode="wrap" if wrap else "nearest", truncate=4.0)


def smooth_polyline(pts: np.ndarray, sigma: float, closed: bool) -> np.ndarray:
    """Gaussian smoothing along a polyline (sigma in point units of arc length); an open piece keeps
    its two ends. Wiggles shorter than about sigma go; corners are not in a piece, so they stay."""
    if sigma <= 0 or len(pts) < 5:
        return pts
    seg = np.linalg.norm(np.diff(np.vstack([pts, pts[:1]]) if closed else pts, axis=0), axis=1)
    spacing = float(np.mean(seg)) if len(seg) else 1.0
    s_idx = sigma / max(spacing, 1e-9)
    out = gaussian_along(pts, s_idx, wrap=closed)
    if not closed:
        # pin the ends, fading the correction in over the filter's reach
        n = len(pts)
        w = np.clip(np.minimum(np.arange(n), np.arange(n)[::-1]) / max(3 * s_idx, 1.0), 0.0, 1.0)[:, None]
        out = w * out + (1 - w) * pts
    return out


def fit_closed_spline(points, pen, settings: FitSettings = FitSettings(), trim: float = 0.0,
                      smooth: float = 0.0) -> None:
    """Fit a closed polyline (N, 2) as a designer draws it and draw it on ``pen`` as one closed
    contour, in the polyline's direction: cut at its corners and extrema (on-curve points there),
    each piece fitted by least-squares cubics (Schneider) turned into TrueType quadratics by cu2qu.

    ``trim`` (point units): the polyline is rounded within this distance of its corners (by the
    contour cleaning); those points are left out of the fits and each corner is rebuilt where the
    neighbouring pieces' tangents cross, so corners stay sharp. ``smooth``: the sigma (point units)
    of a Gaussian smoothing of each piece before it is fitted (:func:`smooth_polyline`)."""
    if settings.tolerance <= 0:
        raise FitError(f"tolerance must be positive, got {settings.tolerance}")
    pts = _dedupe(np.asarray(points, dtype=np.float64))
    if len(pts) < 3:
        raise FitError(f"a closed contour needs at least 3 distinct points, got {len(pts)}")
    corners = find_corners(pts, settings.corner_angle, max(settings.corner_span, 2 * trim))
    tol = settings.tolerance
    segs = []
    if not corners:
        step = max(1, len(pts) // MAX_FIT_POINTS)
        ring = smooth_polyline(pts, smooth, True)[::step]
        # a contour without corners is cut at its leftmost point, an x extremum (vertical tangent)
        k = int(np.argmin(ring[:, 0]))
        ring = np.roll(ring, -k, axis=0)
        down = np.array([0.0, np.sign(ring[1, 1] - ring[-1, 1]) or 1.0])
        segs = fit_piece(np.vstack([ring, ring[:1]]), tol, down, -down)
    else:
        n = len(pts)
        pts = np.roll(pts, -corners[0], axis=0)
        cuts = [(c - corners[0]) % n for c in corners] + [n]
        closed = np.vstack([pts, pts[:1]])
        pieces = [closed[a:b + 1] for a, b in zip(cuts, cuts[1:])]
        corner_pts = [p[0] for p in pieces]
        if trim > 0:
            corner_pts = [sharpen_corner(pieces[k - 1], pieces[k], pieces[k][0], trim) for k in range(len(pieces))]
        for k, piece in enumerate(pieces):
            start, end = corner_pts[k], corner_pts[(k + 1) % len(pieces)]
            inner = piece[1:-1]
            if trim > 0 and len(inner):
                arc = _arc(piece)[1:-1]
                inner = inner[(arc > trim) & (arc < arc[-1] + (arc[-1] - arc[-2] if len(arc) > 1 else 0) - trim)] \
                    if len(arc) > 1 else inner
            if len(inner):
                inner = smooth_polyline(np.vstack([start, inner, end]), smooth, False)[1:-1]
            step = max(1, len(inner) // MAX_FIT_POINTS)
            data = np.vstack([start, inner[::step], end]) if len(inner) else np.stack([start, end])
            if _near(start, end) and len(data) <= 2:
                continue
            segs += fit_piece(data, tol)
    out = []
    for seg in segs:
        out += split_at_extrema(seg)
    draw_segments(out, pen, tol)


def resampled_turns(poly: np.ndarray, step: float, min_length: float = 0.0) -> np.ndarray | None:
    """A closed polyline (N, 2, its start not repeated at its end) resampled at a uniform arc-length ``step``:
    the signed direction change at each sample (radians, counter-clockwise > 0); None when the polyline is
    shorter than ``min_length``."""
    closed = np.vstack([poly, poly[:1]])
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(closed, axis=0), axis=1))])
    if arc[-1] < min_length:
        return None
    s = np.arange(0.0, arc[-1], step)
    res = np.stack([np.interp(s, arc, closed[:, 0]), np.interp(s, arc, closed[:, 1])], axis=1)
    d = np.diff(np.vstack([res, res[:1]]), axis=0)
    ang = np.arctan2(d[:, 1], d[:, 0])
    return (np.diff(np.concatenate([ang, ang[:1]])) + np.pi) % (2 * np.pi) - np.pi


def flatten_recording(recording, flatness: float) -> list[np.ndarray]:
    """A pen recording -> closed polylines (N, 2), curves sampled with chords about ``flatness`` long."""
    from fontTools.pens.basePen import decomposeQuadraticSegment

    contours, cur, last = [], [], None

    def bez(pts):
        n = max(2, int(np.ceil(sum(np.hypot(*(np.subtract(b, a))) for a, b in zip(pts, pts[1:])) / flatness)))
        t = np.linspace(0, 1, n + 1)[1:, None]
        p = np.asarray(pts, dtype=float)
        if len(p) == 3:
            return (1 - t) ** 2 * p[0] + 2 * t * (1 - t) * p[1] + t * t * p[2]
        return (1 - t) ** 3 * p[0] + 3 * t * (1 - t) ** 2 * p[1] + 3 * t * t * (1 - t) * p[2] + t ** 3 * p[3]

    for op, args in recording:
        if op == "moveTo":
            cur, last = [np.asarray(args[0], float)[None]], args[0]
        elif op == "lineTo":
            cur.append(np.asarray(args[0], float)[None])
            last = args[0]
        elif op == "qCurveTo":
            if args[-1] is None:  # an all-off-curve contour
                continue
            for b, c in decomposeQuadraticSegment(args):
                cur.append(bez([last, b, c]))
                last = c
        elif op == "curveTo":
            cur.append(bez([last, *args]))
            last = args[-1]
        elif op in ("closePath", "endPath"):
            if cur:
                pts = np.vstack(cur)
                if len(pts) > 2:
                    contours.append(pts)
            cur = []
    return contours
