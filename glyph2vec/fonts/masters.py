"""Point-compatible masters for a variable font: one fitted outline, the default master's, moved onto
each other master's zero level point by point, so that every master has the same contours, points and
point order (what gvar interpolates between), then written as UFO masters, a designspace and the
variable TTF ufo2ft compiles from them.

A point moves along the outline's normal to the nearest zero crossing of the other master's field
(within :data:`MOVE_REACH`). An on-curve point moves itself; an off-curve point is placed so that its
segment passes through its old midpoint moved the same way (the segment's ends moved too), so that the
curve follows the other field between its points as well as at them.
"""

from __future__ import annotations

import numpy as np

from ..shapes.convention import DEFAULT, Convention
from .outline import GlyphOutline, side_bearings

#: Font units searched along the normal, either way, for the other master's edge; and the search step.
MOVE_REACH = 160.0
MOVE_STEP = 2.0


def _sampler(ramp, convention: Convention, x_shift: float):
    """A function of font-unit points (N, 2) -> the ramp's values there (1 inside, 0 outside)."""
    from scipy.ndimage import map_coordinates

    a, _, _, d, _, f = convention.field_to_font()
    x0, y0, _, _ = ramp.window

    def sample(pts: np.ndarray) -> np.ndarray:
        xf = (pts[:, 0] - x_shift) / a
        yf = (pts[:, 1] - f) / d
        cols = (xf - x0) / ramp.pitch - 0.5
        rows = (yf - y0) / ramp.pitch - 0.5
        return map_coordinates(ramp.values, [rows, cols], order=1, cval=0.0)

    return sample


#: An on-curve point where the outline turns more than this (degrees) is a corner; its sides are probed
#: this share of the way along them.
CORNER_TURN = 25.0
SIDE_PROBE = 0.3
#: A corner moves at most this many times as far as its sides do (an acute apex's sides meet far out).
CORNER_REACH = 1.5


def _unit_normal(t: np.ndarray) -> np.ndarray:
    return np.array([-t[1], t[0]]) / max(float(np.linalg.norm(t)), 1e-9)


def _moves(sample, pts: np.ndarray, tangents: np.ndarray) -> np.ndarray:
    """Displacements (N, 2) of edge points along their outward normals to the nearest edge of the other
    field that faces the same way (ink behind, paper ahead). ``tangents`` follow the contour's direction,
    TrueType's: ink on the right (outer contours clockwise), so the left normal points to the paper."""
    if not len(pts):
        return np.zeros((0, 2))
    t = np.linalg.norm(tangents, axis=1, keepdims=True)
    normals = np.stack([-tangents[:, 1], tangents[:, 0]], axis=1) / np.maximum(t, 1e-9)
    steps = np.arange(-MOVE_REACH, MOVE_REACH + MOVE_STEP / 2, MOVE_STEP)  # (T,)
    probe = pts[:, None, :] + steps[None, :, None] * normals[:, None, :]  # (N, T, 2)
    v = sample(probe.reshape(-1, 2)).reshape(len(pts), len(steps)) - 0.5
    cross = (v[:, :-1] > 0) & (v[:, 1:] < 0)  # from ink to paper going outward, as the edge does
    with np.errstate(divide="ignore", invalid="ignore"):
        roots = np.where(cross, steps[:-1] + MOVE_STEP * v[:, :-1] / (v[:, :-1] - v[:, 1:]), np.inf)
    nearest = roots[np.arange(len(pts)), np.argmin(np.abs(roots), axis=1)]
    return np.where(np.isfinite(nearest)[:, None], normals * np.where(np.isfinite(nearest), nearest, 0.0)[:, None], 0.0)


def moved_outline(outline: GlyphOutline, ramp, char: str | None = None,
                  convention: Convention = DEFAULT) -> GlyphOutline:
    """The outline's points moved onto another master's field (its ramp, field units); the same contours
    and points, spaced by the character's side bearings."""
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.pens.recordingPen import replayRecording

    from .tidy import contours_of, recording_of

    contours = contours_of(outline.recording) if outline.recording else None
    if not contours or ramp is None:
        return outline
    sample = _sampler(ramp, convention, outline.x_shift)
    moved = []
    for c in contours:
        P = np.array([[p[0], p[1]] for p in c])
        on = np.array([p[2] == "on" for p in c])
        n = len(c)
        prev_, next_ = np.roll(P, 1, axis=0), np.roll(P, -1, axis=0)
        # the curve's anchor either side of each point: an on-curve point, or the midpoint of two off-curves
        left = np.where(np.roll(on, 1)[:, None], prev_, (prev_ + P) / 2)
        right = np.where(np.roll(on, -1)[:, None], next_, (next_ + P) / 2)
        d_on = _moves(sample, P[on], (next_ - prev_)[on])
        # a corner moves where its two sides, each moved along its own normal, meet
        t_in, t_out = (P - prev_)[on], (next_ - P)[on]
        cos = (t_in * t_out).sum(1) / np.maximum(np.linalg.norm(t_in, axis=1) * np.linalg.norm(t_out, axis=1), 1e-9)
        corner = cos < np.cos(np.radians(CORNER_TURN))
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
        moved.append((P, new, c))

    def placed(share: float) -> list:
        return [[[float(x), float(y), p[2]] for (x, y), p in zip(P + share * (new - P), c)] for P, new, c in moved]

    for _ in range(LOCAL_TRIES):  # where contours would cross (a deep crotch), the points there move less
        where = crossings(recording_of(placed(1.0)))
        if not len(where):
            break
        for P, new, c in moved:
            near = np.min(np.linalg.norm(new[:, None, :] - where[None, :, :], axis=2), axis=1) < LOCAL_REACH
            new[near] = P[near] + 0.5 * (new[near] - P[near])
    for share in MOVE_SHARES:  # and if they still do, the whole glyph moves less
        trial = placed(share)
        if not crossing(recording_of(trial)):
            break
    moved = trial
    rec = recording_of(moved)
    bp = BoundsPen(None)
    replayRecording(rec, bp)
    if bp.bounds is None:
        return outline
    lsb, rsb = side_bearings(char, convention)
    dx = lsb - bp.bounds[0]
    shifted = recording_of([[[x + dx, y, k] for x, y, k in c] for c in moved])
    b = (bp.bounds[0] + dx, bp.bounds[1], bp.bounds[2] + dx, bp.bounds[3])
    return GlyphOutline(shifted, b, int(round(b[2] + rsb)), outline.x_shift + dx)


#: Shares of a glyph's move tried in turn until its contours do not cross (0: the default's shape kept).
MOVE_SHARES = (1.0, 0.75, 0.5, 0.25, 0.0)


#: Rounds of halving the moves of the points within LOCAL_REACH font units of a crossing.
LOCAL_TRIES, LOCAL_REACH = 4, 60.0


def crossing(recording, flatness: float = 4.0) -> bool:
    """Whether an outline's contours cross themselves or each other (segments of its flattened
    polylines that properly intersect, adjacent ones apart)."""
    return bool(len(crossings(recording, flatness)))


def crossings(recording, flatness: float = 4.0) -> np.ndarray:
    """Where an outline's contours cross themselves or each other: (K, 2) points, font units."""
    from ..shapes.bezier import flatten_recording

    polys = flatten_recording(recording, flatness)
    if not polys:
        return np.zeros((0, 2))
    a = np.concatenate([p for p in polys])
    b = np.concatenate([np.roll(p, -1, axis=0) for p in polys])
    owner = np.concatenate([np.full(len(p), k) for k, p in enumerate(polys)])
    index = np.concatenate([np.arange(len(p)) for p in polys])
    sizes = np.concatenate([np.full(len(p), len(p)) for p in polys])

    def orient(p, q, r):
        return (q[..., 0] - p[..., 0]) * (r[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (r[..., 0] - p[..., 0])

    A, B = a[:, None], b[:, None]
    C, D = a[None, :], b[None, :]
    d1, d2 = orient(A, B, C), orient(A, B, D)
    d3, d4 = orient(C, D, A), orient(C, D, B)
    hit = (d1 * d2 < 0) & (d3 * d4 < 0)
    same = owner[:, None] == owner[None, :]
    gap = np.abs(index[:, None] - index[None, :])
    adjacent = same & ((gap <= 1) | (gap == sizes[:, None] - 1))
    i, j = np.nonzero(hit & ~adjacent)
    if not len(i):
        return np.zeros((0, 2))
    t = d3[i, j] / (d3[i, j] - d4[i, j])  # where along segment i the crossing is
    return a[i] + t[:, None] * (b[i] - a[i])


def master_outlines(default: dict, params: dict, resolution: int, convention: Convention = DEFAULT) -> dict:
    """{key: GlyphOutline} of the default master and {key: curve parameters} of another -> that master's
    outlines, point-compatible with the default's."""
    from ..charsets import key_char
    from ..shapes.contours import glyph_ramp

    pitch = 2.0 / resolution
    return {k: moved_outline(o, glyph_ramp(np.asarray(params[k]), pitch) if k in params else None, key_char(k),
                             convention) for k, o in default.items()}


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


#: STAT's flag for the axis value a style name leaves out (a Regular's).
ELIDABLE = 0x2


def _finish_variable(vf, tag: str, name: str, values: list, style_of, default) -> None:
    """What release checks ask of a variable font beyond what ufo2ft writes: a STAT table naming every
    instance's axis value (the default's elidable), and the smart-dropout 'prep' every written TrueType
    font carries."""
    from fontTools.otlLib.builder import buildStatTable

    from .build import _smart_dropout_prep

    buildStatTable(vf, [{"tag": tag, "name": name, "values": [
        {"value": v, "name": style_of(v), "flags": ELIDABLE if v == default else 0} for v in values]}], macNames=False)
    vf["prep"] = _smart_dropout_prep()


def write_variable(masters: dict, default_weight: float, folder, family: str, style_of, kern: bool = True,
                   axis: tuple = ("wght", "Weight"), instances: list | None = None) -> dict:
    """Masters {weight: {key: GlyphOutline}} -> in ``folder`` (which exists): one UFO a master, the
    designspace (axis ``wght`` over the masters' weights, the default at ``default_weight``, an instance a
    master) and the variable TTF ufo2ft compiles from it. -> {"designspace": path, "variable": path,
    "masters": [paths]}."""
    from pathlib import Path

    import ufo2ft
    from fontTools.designspaceLib import AxisDescriptor, DesignSpaceDocument, InstanceDescriptor, SourceDescriptor

    from .build import kerning_pairs
    from .metadata import postscript_name
    from .ufo import build_ufo

    folder = Path(folder)
    pairs = kerning_pairs(masters[default_weight]) if kern else {}
    doc = DesignSpaceDocument()
    tag, name = axis
    axis = AxisDescriptor()
    axis.tag, axis.name = tag, name
    axis.minimum, axis.default, axis.maximum = min(masters), default_weight, max(masters)
    doc.addAxis(axis)
    paths = []
    fonts = {}
    for w, outs in sorted(masters.items()):
        ufo = build_ufo(outs, family=family, style=style_of(w), kern=kern, pairs=pairs)
        path = folder / f"{postscript_name(family, style_of(w))}.ufo"
        ufo.save(path, overwrite=True)
        fonts[w] = ufo
        src = SourceDescriptor()
        src.path, src.filename, src.font = str(path), path.name, ufo
        src.familyName, src.styleName, src.location = family, style_of(w), {name: w}
        doc.addSource(src)
        paths.append(path)
    for w in (sorted(masters) if instances is None else instances):
        inst = InstanceDescriptor()
        inst.familyName, inst.styleName, inst.location = family, style_of(w), {name: w}
        inst.postScriptFontName = postscript_name(family, style_of(w))
        doc.addInstance(inst)
    ds_path = folder / f"{postscript_name(family, 'Variable')}.designspace"
    doc.write(str(ds_path))
    vf = ufo2ft.compileVariableTTF(doc)
    _finish_variable(vf, tag, name, [i.location[name] for i in doc.instances], style_of, default_weight)
    vf_path = folder / f"{postscript_name(family, 'VF')}.ttf"
    vf.save(str(vf_path))
    return {"designspace": ds_path, "variable": vf_path, "masters": paths}

