"""Point-compatible masters for a variable font: one fitted outline, the default master's, moved onto
each other master's own outline (fitted and tidied as that weight's static font is), so that every
master has the same contours, points and point order (what gvar interpolates between) and each instance
at a master's weight is that weight's static font as near as the default's points can draw it (written
as UFO masters, a designspace and the variable TTF by :mod:`glyph2vec.fonts.variable`).

The points are fitted to the other outline's edge (least squares, both ways: the curve onto the edge,
the edge onto the curve, the moves even along a contour); where the fit crosses itself, each point moved
along its normal to the nearest edge (within :data:`MOVE_REACH`) is the other candidate. Contours that
would cross move less near the crossing, and a glyph that still crosses, less as a whole.
"""

from __future__ import annotations

import numpy as np

from .coverage import grid_coverage
from .outline import GlyphOutline, recording_bounds
from .policy import CORNER_TURN

#: Font units searched along the normal, either way, for the other master's edge; and the search step.
MOVE_REACH = 160.0
MOVE_STEP = 2.0


#: Font units a pixel of the raster a target master's outline is sampled on (its edges sub-pixel, from
#: FreeType's coverage read linearly).
TARGET_PITCH = 2.0


def _outline_sampler(target: GlyphOutline, x_shift: float):
    """A function of font-unit points (N, 2) of a glyph placed at ``x_shift`` (the font x of the field's
    x = 0) -> the coverage of ``target``, the same glyph of another master as it is written (1 ink, 0 paper)."""
    from scipy.ndimage import map_coordinates

    pad = MOVE_REACH + 4 * TARGET_PITCH
    x0, y0, x1, y1 = (target.bounds[0] - pad, target.bounds[1] - pad, target.bounds[2] + pad, target.bounds[3] + pad)
    w, h = int(np.ceil((x1 - x0) / TARGET_PITCH)), int(np.ceil((y1 - y0) / TARGET_PITCH))
    cover = grid_coverage(target.recording, x0, y0, w, h, TARGET_PITCH)  # row 0 at the top (y1)
    dx = target.x_shift - x_shift  # the same field point in the target's placing

    def sample(pts: np.ndarray) -> np.ndarray:
        cols = (pts[:, 0] + dx - x0) / TARGET_PITCH - 0.5
        rows = h - 0.5 - (pts[:, 1] - y0) / TARGET_PITCH
        return map_coordinates(cover, [rows, cols], order=1, cval=0.0)

    return sample


#: The fit of the moved points to the target outline (:func:`_fitted`): Gauss-Newton rounds; font units
#: a pixel of the target's distance field; font units between samples along either outline; how far an
#: edge point of the target looks for the moved curve (facing its way) to pull it out; the weight of
#: neighbouring points moving alike (the move from the default is an offset, smooth along a contour);
#: the damping of each round and the most a point moves in one.
FIT_ROUNDS = 6
FIT_PITCH = 4.0
FIT_SPACING = 5.0
FIT_MATCH = 100.0
FIT_NEAREST = 8  # the curve's points an edge point looks through for one facing its way
FIT_SMOOTH = 0.2
FIT_DAMP = 1e-2
FIT_STEP = 40.0
#: Font units the target outline is flattened within before its edge points are spaced out.
FIT_FLATNESS = 2.0
#: The share of the target's area a fit may miss before the point moves are tried beside it.
FIT_CHECK = 0.03


class _Edge:
    """The target outline's edge, in the moving outline's placing: its signed distance field (font units,
    + outside), bilinear, and its points with their outward normals, every FIT_SPACING units."""

    def __init__(self, target: GlyphOutline, x_shift: float):
        from scipy.ndimage import distance_transform_edt

        from .bezier import flatten_recording

        dx = target.x_shift - x_shift  # the target's placing less the moving outline's
        pad = FIT_MATCH + 4 * FIT_PITCH  # beyond it no point is matched
        bx0, by0, bx1, by1 = target.bounds
        self.x0, self.y0 = bx0 - dx - pad, by0 - pad
        w, self.h = int(np.ceil((bx1 - bx0 + 2 * pad) / FIT_PITCH)), int(np.ceil((by1 - by0 + 2 * pad) / FIT_PITCH))
        c = grid_coverage(target.recording, bx0 - pad, self.y0, w, self.h, FIT_PITCH)
        self.cover, self.width = c, w
        self.area = float(c.sum()) * FIT_PITCH ** 2  # square font units
        ink = c >= 0.5
        # pixels the edge crosses: their coverage says where (a straight edge: distance 0.5 - coverage)
        d = np.where(ink, 0.5 - distance_transform_edt(ink), distance_transform_edt(~ink) - 0.5)
        d = np.where((c > 0) & (c < 1), 0.5 - c, d) * FIT_PITCH
        self.d = d
        self.gy, self.gx = np.gradient(d, FIT_PITCH)
        self.gy = -self.gy  # rows run down
        pts, normals = [], []
        for poly in flatten_recording(target.recording, FIT_FLATNESS):
            q = _resampled(np.asarray(poly, float))
            t = np.roll(q, -1, axis=0) - np.roll(q, 1, axis=0)
            pts.append(q - [dx, 0.0])
            normals.append(np.stack([-t[:, 1], t[:, 0]], 1) / np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-9))
        self.points = np.concatenate(pts) if pts else np.zeros((0, 2))
        self.normals = np.concatenate(normals) if normals else np.zeros((0, 2))

    def mismatch(self, recording) -> float:
        """The area (square font units) where an outline in the moving placing and the target differ."""
        c = grid_coverage(recording, self.x0, self.y0, self.width, self.h, FIT_PITCH)
        return float(np.abs(c - self.cover).sum()) * FIT_PITCH ** 2

    def at(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """-> (distance (K,), gradient (K, 2)) at font-unit points."""
        from scipy.ndimage import map_coordinates

        cols = (pts[:, 0] - self.x0) / FIT_PITCH - 0.5
        rows = self.h - 0.5 - (pts[:, 1] - self.y0) / FIT_PITCH
        far = 2 * FIT_MATCH
        grid = [rows, cols]
        return (map_coordinates(self.d, grid, order=1, cval=far),
                np.stack([map_coordinates(g, grid, order=1, cval=0.0) for g in (self.gx, self.gy)], 1))


def _resampled(poly: np.ndarray) -> np.ndarray:
    """A closed polyline resampled every FIT_SPACING units or so (at least 3 points)."""
    closed = np.vstack([poly, poly[:1]])
    seg = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    n = max(3, int(np.ceil(s[-1] / FIT_SPACING)))
    at = np.linspace(0, s[-1], n, endpoint=False)
    return np.stack([np.interp(at, s, closed[:, 0]), np.interp(at, s, closed[:, 1])], 1)


def _sampling(P: np.ndarray, on: np.ndarray, first: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Points every FIT_SPACING units or so along a closed TrueType contour (on-curve and quadratic
    off-curve points, implied on-curves between two off-curves), each as a weighted sum of three of its
    points (the outline is linear in its control points): (indices (K, 3), counted from ``first``;
    weights (K, 3))."""
    n = len(P)
    idx, wt = [], []
    for j in range(n):
        i, l = (j - 1) % n, (j + 1) % n
        if on[j] and on[l]:  # a line from j to l
            m = max(2, int(np.ceil(np.linalg.norm(P[l] - P[j]) / FIT_SPACING)))
            t = np.arange(m) / m
            idx.append(np.tile([j, l, l], (m, 1)))
            wt.append(np.stack([1 - t, t, 0 * t], 1))
        elif not on[j]:  # the quadratic from its anchor before to its anchor after
            a = P[i] if on[i] else (P[i] + P[j]) / 2
            b = P[l] if on[l] else (P[j] + P[l]) / 2
            m = max(3, int(np.ceil((np.linalg.norm(a - P[j]) + np.linalg.norm(P[j] - b)) / FIT_SPACING)))
            t = np.arange(m) / m
            ta, tb, tc = (1 - t) ** 2, t ** 2, 2 * t * (1 - t)  # the anchors' and the off-curve point's shares
            # an implied anchor is half its off-curve neighbour and half this point
            wi = ta if on[i] else ta / 2
            wl = tb if on[l] else tb / 2
            wj = tc + (0 if on[i] else ta / 2) + (0 if on[l] else tb / 2)
            idx.append(np.tile([i, j, l], (m, 1)))
            wt.append(np.stack([wi, wj, wl], 1))
    if not idx:
        return np.zeros((0, 3), int), np.zeros((0, 3))
    return np.vstack(idx) + first, np.vstack(wt)


def _normal_equations(cols: np.ndarray, vals: np.ndarray, r: np.ndarray, size: int):
    """Rows of a least-squares problem, each a few entries (``cols``, ``vals``: (R, E)) and its residual
    (R,) -> (JᵀJ (size, size), Jᵀr (size,))."""
    pair = (cols[:, :, None] * size + cols[:, None, :]).ravel()
    A = np.bincount(pair, (vals[:, :, None] * vals[:, None, :]).ravel(), size * size).reshape(size, size)
    return A, np.bincount(cols.ravel(), (vals * r[:, None]).ravel(), size)


def _fitted(start: list, edge: _Edge) -> list:
    """A glyph's contours (``start``: [(points (n, 2), which are on-curve)]) fitted to the target's edge,
    from where they are: Gauss-Newton on the distance of the curve's points to the edge (where the edge
    faces the curve's way and lies within FIT_MATCH) and of the edge's points to the curve, the moves
    kept even along each contour (an offset's are). -> the fitted points, contour by contour."""
    from scipy.spatial import cKDTree

    ns = [len(P) for P, _ in start]
    firsts = np.cumsum([0] + ns[:-1])
    parts = [_sampling(P, on, f) for (P, on), f in zip(start, firsts)]
    idx = np.vstack([i for i, _ in parts])  # (K, 3) every contour's samples from the glyph's points
    wt = np.vstack([w for _, w in parts])
    owner = np.concatenate([np.full(len(i), k) for k, (i, _) in enumerate(parts)])
    ahead = np.concatenate([np.roll(np.nonzero(owner == k)[0], -1) for k in range(len(parts))])
    behind = np.concatenate([np.roll(np.nonzero(owner == k)[0], 1) for k in range(len(parts))])
    n = sum(ns)
    P0 = np.vstack([P for P, _ in start])
    X = P0.astype(float)
    # neighbours along each contour, for the evenness of the moves: rows of +1 and -1 on x, then on y
    nb = np.concatenate([np.stack([np.arange(m) + f, (np.arange(m) + 1) % m + f], 1) for m, f in zip(ns, firsts)])
    smooth = np.sqrt(FIT_SMOOTH)
    even_cols = np.vstack([nb, nb + n])
    even_vals = np.tile([smooth, -smooth], (len(even_cols), 1))
    for _ in range(FIT_ROUNDS):
        S = (wt[:, :, None] * X[idx]).sum(1)  # (K, 2) the curve's points
        t = S[ahead] - S[behind]
        normal = np.stack([-t[:, 1], t[:, 0]], 1) / np.maximum(np.linalg.norm(t, axis=1, keepdims=True), 1e-9)
        dist, grad = edge.at(S)
        # the curve onto the edge, where the nearest edge faces the curve's way and lies within reach
        use = np.nonzero((np.abs(dist) < FIT_MATCH) & ((grad * normal).sum(1) > 0.5))[0]
        ks, dirs, res = [use], [grad[use]], [dist[use]]
        # the edge's points onto the curve: each to the curve's nearest point facing its way
        if len(edge.points) and len(S):
            gap, k = cKDTree(S).query(edge.points, k=min(FIT_NEAREST, len(S)), distance_upper_bound=FIT_MATCH)
            gap, k = gap.reshape(len(k), -1), k.reshape(len(k), -1)
            found = np.isfinite(gap)
            k = np.where(found, k, 0)
            facing = found & ((normal[k] * edge.normals[:, None, :]).sum(2) > 0.5)
            first = np.argmax(facing, axis=1)
            near = facing[np.arange(len(k)), first]
            q, nq, k = edge.points[near], edge.normals[near], k[near, first[near]]
            ks, dirs, res = ks + [k], dirs + [nq], res + [((S[k] - q) * nq).sum(1)]
        k, g, r = np.concatenate(ks), np.vstack(dirs), np.concatenate(res)
        cols = np.hstack([idx[k], idx[k] + n])  # (R, 6): x then y of each sample's three points
        vals = np.hstack([wt[k] * g[:, :1], wt[k] * g[:, 1:]])
        move = X - P0
        even_r = smooth * np.concatenate([move[nb[:, 0], 0] - move[nb[:, 1], 0], move[nb[:, 0], 1] - move[nb[:, 1], 1]])
        A, b = _normal_equations(cols, vals, r, 2 * n)
        A2, b2 = _normal_equations(even_cols, even_vals, even_r, 2 * n)
        A += A2
        A[np.diag_indices_from(A)] += FIT_DAMP * (1.0 + np.diag(A).mean())
        step = np.linalg.solve(A, -(b + b2))
        step = np.stack([step[:n], step[n:]], 1)
        big = np.linalg.norm(step, axis=1, keepdims=True)
        X = X + step * np.minimum(1.0, FIT_STEP / np.maximum(big, 1e-9))
    return [X[f:f + m] for f, m in zip(firsts, ns)]


#: An on-curve point where the outline turns more than the outline's own corner turn
#: (:data:`glyph2vec.outlines.policy.CORNER_TURN`) less this many degrees is matched between masters as a
#: corner (a corner of one master may be a little rounder in another); its sides are probed SIDE_PROBE of
#: the way along them.
MATCHED_CORNER_SLACK = 5.0
MATCHED_CORNER_TURN = CORNER_TURN - MATCHED_CORNER_SLACK
SIDE_PROBE = 0.3
#: A corner moves at most this many times as far as its sides do (an acute apex's sides meet far out).
CORNER_REACH = 1.5


def _unit_normal(t: np.ndarray) -> np.ndarray:
    return np.array([-t[1], t[0]]) / max(float(np.linalg.norm(t)), 1e-9)


def _moves(sample, pts: np.ndarray, tangents: np.ndarray) -> np.ndarray:
    """Displacements (N, 2) of edge points along their outward normals to the nearest edge of the other
    outline that faces the same way (ink behind, paper ahead). ``tangents`` follow the contour's direction,
    TrueType's: ink on the right (outer contours clockwise), so the left normal points to the paper."""
    if not len(pts):
        return np.zeros((0, 2))
    t = np.linalg.norm(tangents, axis=1, keepdims=True)
    normals = np.stack([-tangents[:, 1], tangents[:, 0]], axis=1) / np.maximum(t, 1e-9)
    steps = np.arange(-MOVE_REACH, MOVE_REACH + MOVE_STEP / 2, MOVE_STEP)  # (T,)
    probe = pts[:, None, :] + steps[None, :, None] * normals[:, None, :]  # (N, T, 2)
    v = sample(probe.reshape(-1, 2)).reshape(len(pts), len(steps)) - 0.5
    cross = (v[:, :-1] >= 0) & (v[:, 1:] < 0)  # from ink to paper going outward (an edge on a probe counts)
    with np.errstate(divide="ignore", invalid="ignore"):
        roots = np.where(cross, steps[:-1] + MOVE_STEP * v[:, :-1] / (v[:, :-1] - v[:, 1:]), np.inf)
    nearest = roots[np.arange(len(pts)), np.argmin(np.abs(roots), axis=1)]
    return np.where(np.isfinite(nearest)[:, None], normals * np.where(np.isfinite(nearest), nearest, 0.0)[:, None], 0.0)


def moved_outline(outline: GlyphOutline, target: GlyphOutline | None) -> GlyphOutline:
    """The outline's points moved onto another master's outline of the glyph (``target``, fitted and
    tidied as that weight's static font is); the same contours and points, placed and spaced as the
    target is. The points are fitted to the target's edge from where they are (:func:`_fitted`); where
    that crosses itself beyond what :func:`_uncrossed` undoes, or misses the target by more than
    FIT_CHECK of its area, each point moved along its normal onto the edge (:func:`_point_moves`) is
    tried too, and the nearer to the target kept."""
    from .tidy import contours_of, recording_of

    contours = contours_of(outline.recording) if outline.recording else None
    if not contours or target is None or not target.recording:
        return outline
    start = [(np.array([[p[0], p[1]] for p in c]), np.array([p[2] == "on" for p in c]), c) for c in contours]

    def point_moved() -> list:
        sample = _outline_sampler(target, outline.x_shift)
        return _uncrossed([(P, _point_moves(sample, P, on), c) for P, on, c in start])[0]

    if FIT_ROUNDS and all(p[2] in ("on", "q") for c in contours for p in c):  # TrueType's quadratics
        edge = _Edge(target, outline.x_shift)
        fit = _fitted([(P, on) for P, on, _ in start], edge)
        moved, whole = _uncrossed([(P, f, c) for (P, _, c), f in zip(start, fit)])
        if not whole or edge.mismatch(recording_of(moved)) > FIT_CHECK * edge.area:
            moved = min((moved, point_moved()), key=lambda m: edge.mismatch(recording_of(m)))
    else:
        moved = point_moved()
    dx = target.x_shift - outline.x_shift  # placed and spaced as the target master's glyph is
    snapped = _snapped(moved, [(P, on) for P, on, _ in start], target, dx)
    if not crossing(recording_of(snapped)):
        moved = snapped
    bounds = recording_bounds(recording_of(moved))
    if bounds is None:
        return outline
    shifted = recording_of([[[x + dx, y, k] for x, y, k in c] for c in moved])
    b = (bounds[0] + dx, bounds[1], bounds[2] + dx, bounds[3])
    return GlyphOutline(shifted, b, target.advance, target.x_shift)


#: Font units within which a moved on-curve point takes the target's own coordinate (the tidied target's
#: zones, stems and lines lie on whole units, as the default's do).
SNAP = 2.0
#: Font units within which the two ends of a line the default has level (upright) are made level again.
LEVEL_REACH = 4.0


def _snapped(moved: list, start: list, target: GlyphOutline, dx: float) -> list:
    """A glyph's moved contours ([[x, y, kind]], in the moving placing; ``start``: [(the default's points,
    which are on-curve)]) with each on-curve point's x and y taken from the target's on-curve points where
    one is within SNAP, and the default's level and upright lines level and upright again where their ends
    are within LEVEL_REACH: the fit leaves
    a point a fraction of a unit off the target's zone or line, which a font editor shows as a sloping
    crossbar or a leaning stem."""
    from .tidy import contours_of

    ons = np.array([[p[0] - dx, p[1]] for c in (contours_of(target.recording) or []) for p in c if p[2] == "on"])
    if not len(ons):
        return moved
    out = []
    for c, (P, on) in zip(moved, start):
        Q = np.array([[p[0], p[1]] for p in c])
        for axis in (0, 1):
            values = np.unique(ons[:, axis])
            j = np.clip(np.searchsorted(values, Q[:, axis]), 1, max(len(values) - 1, 1))
            nearest = np.where(np.abs(values[j - 1] - Q[:, axis]) <= np.abs(values[j % len(values)] - Q[:, axis]),
                               values[j - 1], values[j % len(values)])
            near = on & (np.abs(nearest - Q[:, axis]) <= SNAP)
            Q[near, axis] = nearest[near]
            ahead = np.roll(np.arange(len(P)), -1)
            taken = set(values.tolist())
            for _ in range(2):  # a run of level (upright) lines ends at one height (x)
                for i in np.nonzero(on & on[ahead] & (P[:, axis] == P[ahead, axis]))[0]:
                    a, b = Q[i, axis], Q[ahead[i], axis]
                    if a != b and abs(a - b) <= LEVEL_REACH:  # the target's own value if one end has it
                        Q[i, axis] = Q[ahead[i], axis] = a if a in taken else b if b in taken else np.round((a + b) / 2)
        out.append([[float(x), float(y), p[2]] for (x, y), p in zip(Q, c)])
    return out


def _point_moves(sample, P: np.ndarray, on: np.ndarray) -> np.ndarray:
    """A contour's points (n, 2; ``on``: which are on-curve) each moved along its normal onto the edge
    ``sample`` reads: an on-curve point itself (a corner where its two sides, each moved, meet); an
    off-curve point so that its segment passes through its old midpoint moved the same way."""
    n = len(P)
    prev_, next_ = np.roll(P, 1, axis=0), np.roll(P, -1, axis=0)
    # the curve's anchor either side of each point: an on-curve point, or the midpoint of two off-curves
    left = np.where(np.roll(on, 1)[:, None], prev_, (prev_ + P) / 2)
    right = np.where(np.roll(on, -1)[:, None], next_, (next_ + P) / 2)
    d_on = _moves(sample, P[on], (next_ - prev_)[on])
    t_in, t_out = (P - prev_)[on], (next_ - P)[on]
    cos = (t_in * t_out).sum(1) / np.maximum(np.linalg.norm(t_in, axis=1) * np.linalg.norm(t_out, axis=1), 1e-9)
    corner = cos < np.cos(np.radians(MATCHED_CORNER_TURN))
    if corner.any():
        Pc = P[on][corner]
        m_in = _moves(sample, Pc - SIDE_PROBE * t_in[corner], t_in[corner])
        m_out = _moves(sample, Pc + SIDE_PROBE * t_out[corner], t_out[corner])
        for j, (u, v) in enumerate(zip(m_in, m_out)):
            n1, n2 = _unit_normal(t_in[corner][j]), _unit_normal(t_out[corner][j])
            M = np.array([n1, n2])
            if abs(np.linalg.det(M)) > 1e-6:
                d = np.linalg.solve(M, [u @ n1, v @ n2])
                reach = CORNER_REACH * max(np.linalg.norm(u), np.linalg.norm(v))
                norm = float(np.linalg.norm(d))  # an acute corner's meet runs far: no further than this
                d_on[np.nonzero(corner)[0][j]] = d if norm <= reach else d * (reach / norm)
    new = P.copy()
    new[on] = P[on] + d_on
    off = ~on
    if off.any():
        A, B, C = left[off], right[off], P[off]
        M = (A + 2 * C + B) / 4
        d_m = _moves(sample, M, B - A)
        # an anchor that is an on-curve point moves as that point did; a midpoint of two off-curves, itself
        step = new - P
        before, after = np.nonzero(off)[0] - 1, (np.nonzero(off)[0] + 1) % n
        d_a = np.where(on[before][:, None], step[before], _moves(sample, A, B - A))
        d_b = np.where(on[after][:, None], step[after], _moves(sample, B, B - A))
        new[off] = (4 * (M + d_m) - (A + d_a) - (B + d_b)) / 2
    return new


#: Shares of a glyph's move tried in turn until its contours do not cross (0: the default's shape kept).
MOVE_SHARES = (1.0, 0.75, 0.5, 0.25, 0.0)


def _uncrossed(moved: list) -> tuple[list, bool]:
    """A glyph's moved contours [(points before, after, the contour's points)] -> contours of points that do
    not cross, and whether the whole move was kept: where contours would cross (a deep crotch) the points
    within LOCAL_REACH of the crossing move less, and if they still do, the whole glyph does."""
    from .tidy import recording_of

    moved = [(P, new.copy(), c) for P, new, c in moved]

    def placed(share: float) -> list:
        return [[[float(x), float(y), p[2]] for (x, y), p in zip(P + share * (new - P), c)] for P, new, c in moved]

    for _ in range(LOCAL_TRIES):
        where = crossings(recording_of(placed(1.0)))
        if not len(where):
            break
        for P, new, c in moved:
            near = np.min(np.linalg.norm(new[:, None, :] - where[None, :, :], axis=2), axis=1) < LOCAL_REACH
            new[near] = P[near] + 0.5 * (new[near] - P[near])
    for share in MOVE_SHARES:
        trial = placed(share)
        if not crossing(recording_of(trial)):
            return trial, share == 1.0
    return trial, False


#: Rounds of halving the moves of the points within LOCAL_REACH font units of a crossing.
LOCAL_TRIES, LOCAL_REACH = 4, 60.0


def crossing(recording, flatness: float = 4.0) -> bool:
    """Whether an outline's contours cross themselves or each other (segments of its flattened
    polylines that properly intersect, adjacent ones apart)."""
    return bool(len(crossings(recording, flatness)))


#: Font units a segment of a flattened outline is cut to at most, for the search for crossings (the pairs
#: tested are those whose midpoints lie this near).
CROSSING_PIECE = 24.0


def _densified(poly: np.ndarray) -> np.ndarray:
    """A closed polyline with points put into its segments longer than CROSSING_PIECE, evenly."""
    nxt = np.roll(poly, -1, axis=0)
    cuts = np.maximum(1, np.ceil(np.linalg.norm(nxt - poly, axis=1) / CROSSING_PIECE).astype(int))
    if (cuts == 1).all():
        return poly
    t = np.concatenate([np.arange(c) / c for c in cuts])
    start = np.repeat(np.arange(len(poly)), cuts)
    return poly[start] + t[:, None] * (nxt[start] - poly[start])


def crossings(recording, flatness: float = 4.0) -> np.ndarray:
    """Where an outline's contours cross themselves or each other: (K, 2) points, font units."""
    from scipy.spatial import cKDTree

    from .bezier import flatten_recording

    polys = [_densified(np.asarray(p, float)) for p in flatten_recording(recording, flatness)]
    if not polys:
        return np.zeros((0, 2))
    a = np.concatenate([p for p in polys])
    b = np.concatenate([np.roll(p, -1, axis=0) for p in polys])
    owner = np.concatenate([np.full(len(p), k) for k, p in enumerate(polys)])
    index = np.concatenate([np.arange(len(p)) for p in polys])
    sizes = np.concatenate([np.full(len(p), len(p)) for p in polys])

    def orient(p, q, r):
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])

    # only segments whose midpoints lie within the longest segment's length can meet
    reach = float(np.linalg.norm(b - a, axis=1).max())
    pairs = cKDTree((a + b) / 2).query_pairs(reach, output_type="ndarray")
    if not len(pairs):
        return np.zeros((0, 2))
    i, j = pairs[:, 0], pairs[:, 1]
    d1, d2 = orient(a[i], b[i], a[j]), orient(a[i], b[i], b[j])
    d3, d4 = orient(a[j], b[j], a[i]), orient(a[j], b[j], b[i])
    gap = np.abs(index[i] - index[j])
    adjacent = (owner[i] == owner[j]) & ((gap <= 1) | (gap == sizes[i] - 1))
    hit = (d1 * d2 < 0) & (d3 * d4 < 0) & ~adjacent
    i, d3, d4 = i[hit], d3[hit], d4[hit]
    t = d3 / (d3 - d4)  # where along segment i the crossing is
    return a[i] + t[:, None] * (b[i] - a[i])


def master_outlines(default: dict, targets: dict, workers=None) -> dict:
    """{key: GlyphOutline} of the default master and of another, each fitted on its own -> that master's
    outlines as the default's points moved onto them (point-compatible with the default's); shared with
    the outline workers (:class:`glyph2vec.outlines.fit.OutlineWorkers`) when given."""
    from .fit import map_shared

    return dict(zip(default, map_shared(workers, _moved_pair, [(o, targets.get(k)) for k, o in default.items()])))


def _moved_pair(pair: tuple) -> GlyphOutline:
    """:func:`moved_outline` of (outline, target): a worker's job."""
    return moved_outline(*pair)


def matched(masters: dict, own) -> tuple[dict, list[str]]:
    """Masters ({weight: {glyph key: outline}}) with each glyph whose masters differ in point structure
    (:func:`compatible`) given the ``own`` master's outline in every master, so that the font interpolates
    (that glyph does not change with the axis); and those glyphs."""
    bad = compatible(list(masters.values()))
    if not bad:
        return masters, []
    keep = masters[own]
    return {w: {k: keep[k] if k in bad else o for k, o in m.items()} for w, m in masters.items()}, bad


def compatible(masters: list[dict]) -> list[str]:
    """The glyphs whose masters differ in contours or point structure (empty: all interpolate)."""
    from .tidy import contours_of

    bad = []
    for k in masters[0]:
        shapes = []
        for m in masters:
            c = contours_of(m[k].recording) if m[k].recording else []
            shapes.append([tuple(p[2] for p in cc) for cc in (c or [])])
        if any(s != shapes[0] for s in shapes[1:]):
            bad.append(k)
    return bad
