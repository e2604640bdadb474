"""The tidy step: what a type designer does first to a traced or generated font, done on every fitted
outline before any writer (:func:`glyph2vec.outlines.pipeline.fit_outline_list`), under
:class:`~glyph2vec.outlines.policy.TidySettings`.

- **Zones.** The font's own baseline, x-height, cap height, ascender and descender are measured from
  the letters flat there (:func:`measure_zones`), with the overshoot of the round letters. A flat
  edge within the tolerance of a zone is put on it, a round extremum onto the zone's one overshoot.
  A zone whose letters sit off the line by more than the tolerance on purpose (handwriting that
  bounces) is left as drawn.
- **Straight lines.** Lines and extremum handles within a few degrees of horizontal become horizontal;
  those near vertical become vertical in an upright face, or take the font's measured italic angle in
  a slanted one (:func:`lean_of`).
- **Clean points.** Integer coordinates, no zero-length segments, no collinear points left over.

A glyph is a list of contours; a contour a cyclic list of points ``[x, y, kind]`` (kind ``on``, ``q``
for a quadratic off-curve point, ``c`` for a cubic one), read from and written back to a recording.
Pure functions; :func:`font_structure` measures what the writers store (CFF blues and stems, the
italic angle)."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .outline import recording_bounds
from .policy import TidySettings

#: Letters whose bottom, or top, is flat on a zone in nearly every face: (zone, edge, letters).
FLAT = (("baseline", "bottom", "EFHIKLMNTZxz"), ("cap", "top", "EFHIT"), ("x", "top", "xzvwy"),
        ("ascender", "top", "bdhkl"), ("descender", "bottom", "pq"))
#: Round letters, whose extremum overshoots a zone: (zone, edge, letters).
ROUND = (("baseline", "bottom", "OCGQSUJocesu"), ("cap", "top", "OCGQS"), ("x", "top", "oces"))
#: Where a zone lies in a written font when its letters are missing (the convention's lines).
CONVENTION_ZONES = {"baseline": 0.0, "cap": 700.0}


@dataclass(frozen=True)
class Zone:
    """A horizontal alignment zone: the line flat letters stand on (or reach), and where round ones
    overshoot it (None: no round letter measured)."""

    name: str
    flat: float
    overshoot: float | None = None
    bottom: bool = True  # a zone at the bottom of letters (baseline, descender) or at their top


@dataclass(frozen=True)
class Structure:
    """A font's measured structure, as its writers store it."""

    zones: tuple  # Zone, sorted by height
    italic_angle: float  # degrees, positive leaning right (post.italicAngle is its negative)
    std_vw: float | None  # the dominant vertical stem width, font units
    std_hw: float | None  # the dominant horizontal stem (crossbar) thickness, font units


# --------------------------------------------------------------------------- recordings <-> points


def contours_of(recording) -> list[list[list]] | None:
    """A recording -> contours of points ``[x, y, kind]`` (closed, the start point not repeated); None
    when it holds what the tidy step does not handle (open paths, all-off-curve contours)."""
    out, cur = [], None
    for op, pts in recording:
        if op == "moveTo":
            cur = [[float(pts[0][0]), float(pts[0][1]), "on"]]
        elif op == "lineTo":
            cur.append([float(pts[0][0]), float(pts[0][1]), "on"])
        elif op in ("qCurveTo", "curveTo"):
            if pts[-1] is None or cur is None:
                return None
            kind = "q" if op == "qCurveTo" else "c"
            cur += [[float(x), float(y), kind] for x, y in pts[:-1]]
            cur.append([float(pts[-1][0]), float(pts[-1][1]), "on"])
        elif op == "closePath":
            if len(cur) > 1 and cur[-1][2] == "on" and cur[-1][:2] == cur[0][:2]:
                cur.pop()
            out.append(cur)
            cur = None
        else:
            return None
    return None if cur is not None else out


def recording_of(contours) -> tuple:
    """Contours of points -> a recording (moveTo, lineTo, qCurveTo, curveTo, closePath)."""
    rec = []
    for c in contours:
        start = next((i for i, p in enumerate(c) if p[2] == "on"), None)
        if start is None or len(c) < 2:
            continue
        pts = c[start:] + c[:start]
        rec.append(("moveTo", ((pts[0][0], pts[0][1]),)))
        offs = []
        for p in pts[1:] + [pts[0]]:
            if p[2] == "on":
                if offs:
                    op = "qCurveTo" if offs[0][2] == "q" else "curveTo"
                    rec.append((op, tuple((q[0], q[1]) for q in offs) + ((p[0], p[1]),)))
                    offs = []
                elif p is not pts[0]:
                    rec.append(("lineTo", ((p[0], p[1]),)))
            else:
                offs.append(p)
        rec.append(("closePath", ()))
    return tuple(rec)


def _lines(c):
    """The straight segments of a contour: (i, j) of consecutive on-curve points."""
    n = len(c)
    return [(i, (i + 1) % n) for i in range(n) if c[i][2] == "on" and c[(i + 1) % n][2] == "on" and n > 1]


def _angle_off(dx: float, dy: float, axis: str) -> float:
    """Degrees between a direction and the horizontal (axis "h") or the vertical ("v")."""
    a = math.degrees(math.atan2(abs(dy), abs(dx)))
    return a if axis == "h" else 90.0 - a


# --------------------------------------------------------------------------- measuring a font


def _bounds(contours):
    pts = [p for c in contours for p in c]
    if not pts:
        return None
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    return min(xs), min(ys), max(xs), max(ys)


def lean_of(glyphs: dict, settings: TidySettings = TidySettings()) -> float:
    """The font's italic angle, degrees (positive: leaning right), from its near-vertical lines (the
    length-weighted median of their lean); 0 when it is under ``settings.upright_angle``."""
    leans, weights = [], []
    for contours in glyphs.values():
        for c in contours:
            for i, j in _lines(c):
                dx, dy = c[j][0] - c[i][0], c[j][1] - c[i][1]
                length = math.hypot(dx, dy)
                if length < settings.stem_line or abs(dy) < 1e-9:
                    continue
                lean = math.degrees(math.atan(dx / dy))
                if abs(lean) <= settings.lean_most:
                    leans.append(lean)
                    weights.append(length)
    if not leans:
        return 0.0
    order = np.argsort(leans)
    cum = np.cumsum(np.asarray(weights)[order])
    median = float(np.asarray(leans)[order][np.searchsorted(cum, cum[-1] / 2)])
    return 0.0 if abs(median) < settings.upright_angle else round(median * 2) / 2


def measure_zones(glyphs: dict, settings: TidySettings = TidySettings()) -> list[Zone]:
    """The font's zones from its flat letters (the median of their bottoms, or tops) and the round
    letters' overshoot (the median of how far they pass the zone, when they do). A zone whose flat
    letters spread more than ``settings.bounce`` x the tolerance (median deviation) is a design that
    bounces: it is not returned, and nothing is snapped to it. A baseline or cap height within the
    tolerance of the convention's line takes that line."""
    tol = settings.zone_tolerance
    boxes = {ch: _bounds(c) for ch, c in glyphs.items() if ch}
    zones = []
    for name, edge, letters in FLAT:
        side = 1 if edge == "bottom" else 3
        values = [boxes[ch][side] for ch in letters if boxes.get(ch)]
        if not values:
            continue
        flat = float(np.median(values))
        if float(np.median([abs(v - flat) for v in values])) > settings.bounce * tol:
            continue
        conv = CONVENTION_ZONES.get(name)
        flat = conv if conv is not None and abs(flat - conv) <= tol else float(round(flat))
        over = None
        for rname, redge, rletters in ROUND:
            if rname == name:
                sign = -1 if redge == "bottom" else 1
                rvalues = [boxes[ch][side] for ch in rletters if boxes.get(ch)]
                passes = [v for v in rvalues if 0 < sign * (v - flat) <= settings.overshoot_most]
                if len(passes) >= max(1, len(rvalues) // 2):
                    over = float(round(float(np.median(passes))))
        zones.append(Zone(name, flat, over, edge == "bottom"))
    return sorted(zones, key=lambda z: z.flat)


# --------------------------------------------------------------------------- tidying a glyph


class _Groups:
    """Points joined into groups that share one coordinate (union-find over point keys)."""

    def __init__(self):
        self.parent = {}

    def find(self, a):
        self.parent.setdefault(a, a)
        while self.parent[a] != a:
            self.parent[a] = self.parent[self.parent[a]]
            a = self.parent[a]
        return a

    def join(self, a, b):
        self.parent[self.find(a)] = self.find(b)

    def groups(self) -> list[list]:
        out = {}
        for a in self.parent:
            out.setdefault(self.find(a), []).append(a)
        return list(out.values())


def _aligned(contours, axis: str, settings: TidySettings) -> tuple[list, set]:
    """Groups of points that should share their y (axis "h") or x ("v"): the ends of lines within
    ``straight_angle`` of the axis, and extrema with the handles beside them that are (a bowl's arc
    is never flattened); and the keys of points that lie on such a line (a flat edge, not a round
    extremum)."""
    g, on_line = _Groups(), set()
    for k, c in enumerate(contours):
        n = len(c)
        for i in range(n):
            p = c[i]
            if p[2] != "on":
                continue
            sides = [(i - 1) % n, (i + 1) % n]
            near = {j: _near_axis(p, c[j], axis, settings) for j in sides}
            (a, b) = (c[sides[0]], c[sides[1]])
            smooth = _turn(a, p, b) < settings.corner_turn
            m = 1 if axis == "h" else 0  # the coordinate the group shares
            extremum = (a[m] - p[m]) * (b[m] - p[m]) >= 0  # neither side goes on past p along it
            for j in sides:
                q = c[j]
                if not near[j]:
                    continue
                other = sides[1] if j == sides[0] else sides[0]
                if q[2] != "on" and (not extremum or (smooth and not near[other])):
                    continue  # a handle is levelled only at an extremum, and never on one side of a smooth point
                g.join((k, i), (k, j))
                if q[2] == "on" and math.dist(p[:2], q[:2]) >= settings.flat_line:
                    on_line |= {(k, i), (k, j)}
    return g.groups(), on_line


def _near_axis(p, q, axis: str, settings: TidySettings) -> bool:
    """Whether the way from p to q lies within ``straight_angle`` of the axis (a line no shorter than
    ``shortest_line``)."""
    dx, dy = q[0] - p[0], q[1] - p[1]
    if math.hypot(dx, dy) < 1e-9 or _angle_off(dx, dy, axis) > settings.straight_angle:
        return False
    return q[2] != "on" or math.hypot(dx, dy) >= settings.shortest_line


def _turn(a, p, b) -> float:
    """Degrees the outline turns at p, coming from a and going to b."""
    d0, d1 = (p[0] - a[0], p[1] - a[1]), (b[0] - p[0], b[1] - p[1])
    if math.hypot(*d0) < 1e-9 or math.hypot(*d1) < 1e-9:
        return 0.0
    return abs(math.degrees(math.atan2(d0[0] * d1[1] - d0[1] * d1[0], d0[0] * d1[0] + d0[1] * d1[1])))


def _snap_target(values: list[float], flat_edge: bool, zones: list[Zone], tol: float) -> float | None:
    """Where a horizontal group goes: onto a zone (a flat edge onto its line, a round extremum onto the
    line or the overshoot, whichever is nearer, where the font's overshoot is measured), or None (no
    zone within the tolerance)."""
    y = float(np.mean(values))
    best = None
    for z in zones:
        options = [z.flat] if flat_edge else ([] if z.overshoot is None else [z.flat, z.overshoot])
        for v in options:
            if abs(y - v) <= tol and (best is None or abs(y - v) < abs(y - best)):
                best = v
    return best


def tidy_glyph(contours, zones: list[Zone], lean: float, settings: TidySettings = TidySettings()):
    """One glyph's contours tidied (a new list): zones, straight lines, italic angle, integer points
    without leftovers."""
    cs = [_straight_curves([list(p) for p in c], settings.straight_curve, settings.stem_line) for c in contours]
    tol = settings.zone_tolerance
    # horizontal: flat edges and extrema share one y, on a zone where one is near; the points between
    # follow them as a hinted glyph's do (interpolated), so that a moved extremum leaves no kink
    before = _coords(cs, 1)
    groups, on_line = _aligned(cs, "h", settings)
    placed = []
    for grp in groups:
        ys = [cs[k][i][1] for k, i in grp]
        if max(ys) - min(ys) > settings.group_spread:
            continue
        target = _snap_target(ys, any(key in on_line for key in grp), zones, tol)
        placed.append((float(round(np.mean(ys))) if target is None else target, target is not None, grp))
    touched = _place(cs, placed, 1, settings)
    # a glyph's lowest and highest points near a bottom or top zone go onto it (a pointed foot, a
    # cut stroke end), and so does the far end of a nearly flat line from such a point (a flat cut)
    _snap_extrema(cs, zones, on_line, settings)
    interpolate_untouched(cs, before, touched | _changed(cs, before, 1), 1)
    # vertical: upright stems and extrema share one x; a slanted face's stems take its angle
    before = _coords(cs, 0)
    if lean == 0.0:
        groups, _ = _aligned(cs, "v", settings)
        placed = []
        for grp in groups:
            xs = [cs[k][i][0] for k, i in grp]
            if max(xs) - min(xs) <= settings.group_spread:
                placed.append((float(round(np.mean(xs))), False, grp))
        interpolate_untouched(cs, before, _place(cs, placed, 0, settings), 0)
    else:
        t = math.tan(math.radians(lean))
        for c in cs:
            for i, j in _lines(c):
                (x0, y0), (x1, y1) = c[i][:2], c[j][:2]
                if abs(y1 - y0) < settings.shortest_line:
                    continue
                now = math.degrees(math.atan((x1 - x0) / (y1 - y0)))
                if abs(now - lean) <= settings.straight_angle:
                    xm, ym = (x0 + x1) / 2, (y0 + y1) / 2
                    c[i][0], c[j][0] = xm + (y0 - ym) * t, xm + (y1 - ym) * t
        interpolate_untouched(cs, before, {(k, m) for k, c in enumerate(cs) for i, j in _lines(c) for m in (i, j)}, 0)
    return [_clean(c) for c in cs if len(c) >= 2]  # (cleaned again once the stems are even)


def _coords(cs, a: int) -> list[list[float]]:
    return [[p[a] for p in c] for c in cs]


def _changed(cs, before, a: int) -> set:
    return {(k, i) for k, c in enumerate(cs) for i, p in enumerate(c) if p[a] != before[k][i]}


def interpolate_untouched(cs, before, touched: set, a: int) -> None:
    """TrueType's IUP on coordinate ``a`` (0: x, 1: y), by fontTools' ``iup_contour``: every point not
    ``touched`` follows the touched points around it on its contour: one between them in the original
    outline is interpolated between where they went, one beyond them moves with the nearer. A contour
    nothing touched stays."""
    from fontTools.varLib.iup import iup_contour

    for k, c in enumerate(cs):
        t = {i for kk, i in touched if kk == k}
        if not t:
            continue
        old = before[k]
        deltas = [(c[i][a] - old[i], 0.0) if i in t else None for i in range(len(c))]
        for i, (d, _) in enumerate(iup_contour(deltas, [(o, 0.0) for o in old])):
            if i not in t:
                c[i][a] = old[i] + d


def _straight_curves(c: list, within: float, least: float) -> list:
    """A contour whose curves that are straight (every handle within ``within`` of the chord) and at least
    ``least`` long are lines."""
    ons = [i for i, p in enumerate(c) if p[2] == "on"]
    if len(ons) < 2:
        return c
    keep = set(range(len(c)))
    for a, b in zip(ons, ons[1:] + [ons[0] + len(c)]):
        offs = [m % len(c) for m in range(a + 1, b)]
        if not offs:
            continue
        (x0, y0), (x1, y1) = c[a][:2], c[b % len(c)][:2]
        chord = math.hypot(x1 - x0, y1 - y0)
        if chord < least:  # a short piece of a bowl stays a curve (a polygon of lines would be jagged)
            continue
        if all(abs((x1 - x0) * (c[m][1] - y0) - (y1 - y0) * (c[m][0] - x0)) / chord <= within for m in offs):
            keep -= set(offs)
    return [c[i] for i in sorted(keep)]


def _place(cs, placed: list, a: int, settings: TidySettings) -> set:
    """Give each group its coordinate ``a``; groups of one glyph that end within ``align_within`` of
    one another take one value (the two pieces of an H's stem either side of its bar), a zone's if one
    of them is on a zone, else their mean. The points placed."""
    placed = sorted(placed, key=lambda t: t[0])
    run, keys = [], set()
    for item in placed + [None]:
        if item is not None and run and item[0] - run[-1][0] <= settings.align_within:
            run.append(item)
            continue
        if run:
            fixed = [v for v, on_zone, _ in run if on_zone]
            value = fixed[0] if fixed else float(round(np.mean([v for v, _, _ in run])))
            for _, _, grp in run:
                for k, i in grp:
                    cs[k][i][a] = value
                    keys.add((k, i))
        run = [item] if item is not None else []
    return keys


def _snap_extrema(cs, zones: list[Zone], on_line: set, settings: TidySettings) -> None:
    """On-curve points that are a local minimum (maximum) of their contour within the tolerance of a
    bottom (top) zone are moved onto it (a flat edge's point onto the line, a round one onto the line
    or the overshoot, whichever is nearer), their handles with them; then the other end of a line from
    a moved point, when it lies near the same zone and the line within ``flat_cut_angle``."""
    tol = settings.zone_tolerance
    snapped = {}
    for k, c in enumerate(cs):
        n = len(c)
        for i, p in enumerate(c):
            if p[2] != "on" or n < 3:
                continue
            prev, nxt = c[i - 1], c[(i + 1) % n]
            low, high = prev[1] >= p[1] and nxt[1] >= p[1], prev[1] <= p[1] and nxt[1] <= p[1]
            if not (low or high):
                continue
            smooth = (k, i) not in on_line and _turn(prev, p, nxt) < settings.corner_turn  # round, not a corner
            values = [v for z in zones if z.bottom == low
                      for v in ([z.flat] if ((k, i) in on_line or not smooth) else
                                ([] if z.overshoot is None else [z.flat, z.overshoot]))]
            near = [v for v in values if abs(p[1] - v) <= tol]
            if not near:
                continue
            v = min(near, key=lambda v: abs(p[1] - v))
            dy = v - p[1]
            for j in ((i - 1) % n, (i + 1) % n):
                q = c[j]
                if q[2] != "on" and _angle_off(q[0] - p[0], q[1] - p[1], "h") <= settings.straight_angle:
                    q[1] += dy
            p[1] = v
            snapped[(k, i)] = v
    for (k, i), v in snapped.items():
        c = cs[k]
        n = len(c)
        for j in ((i - 1) % n, (i + 1) % n):
            q = c[j]
            if (q[2] == "on" and (k, j) not in snapped and abs(q[1] - v) <= tol
                    and _angle_off(q[0] - c[i][0], q[1] - v, "h") <= settings.flat_cut_angle):
                q[1] = v


def _clean(c: list) -> list:
    """Integer points; no repeated point (a zero-length line, a handle on its own point), no on-curve
    point between two collinear lines."""
    pts = [[float(round(p[0])), float(round(p[1])), p[2]] for p in c]
    changed = True
    while changed and len(pts) > 2:
        changed = False
        n = len(pts)
        for i in range(n):
            p, q, r = pts[i], pts[(i + 1) % n], pts[(i + 2) % n]
            if p[:2] == q[:2]:
                pts.pop(i if p[2] != "on" and q[2] == "on" else (i + 1) % n)  # keep the on-curve one
                changed = True
                break
            if p[2] == q[2] == r[2] == "on":
                cross = (q[0] - p[0]) * (r[1] - q[1]) - (q[1] - p[1]) * (r[0] - q[0])
                dot = (q[0] - p[0]) * (r[0] - q[0]) + (q[1] - p[1]) * (r[1] - q[1])
                if cross == 0 and dot > 0:
                    pts.pop((i + 1) % n)
                    changed = True
                    break
    return pts


# --------------------------------------------------------------------------- a font


def tidy_outlines(outlines: list, chars: list, settings: TidySettings = TidySettings()) -> list:
    """Fitted outlines of one font (GlyphOutline) and their characters (None: a glyph of no known
    letter) -> the same, tidied as one font: the zones measured over the letters, the lean over all."""
    parsed = [contours_of(o.recording) if o.recording else None for o in outlines]
    named = {ch: c for ch, c in zip(chars, parsed) if c and ch is not None}
    everything = {k: c for k, c in enumerate(parsed) if c}
    if not everything:
        return list(outlines)
    zones = measure_zones(named, settings)
    lean = lean_of(everything, settings)
    tidied = [tidy_glyph(c, zones, lean, settings) if c else None for c in parsed]
    glyphs = [c for c in tidied if c]
    _shear(glyphs, lean, -1)  # a slanted face's stems stand upright while they are measured and evened
    even_stems(glyphs, "v", zones, settings)
    _shear(glyphs, lean, 1)
    even_stems(glyphs, "h", zones, settings)
    out = []
    for o, c in zip(outlines, tidied):
        rec = recording_of([_clean(k) for k in c]) if c else ()
        out.append(replace(o, recording=rec, bounds=recording_bounds(rec)) if rec else o)
    return out


def _shear(glyphs: list, lean: float, sign: int) -> None:
    """Shear glyphs in place by their lean (``sign`` -1 makes a slanted face's stems upright, 1 puts
    them back), x rounded to 1/100 unit so that parallel stem edges line up."""
    if lean == 0.0:
        return
    t = sign * math.tan(math.radians(lean))
    for g in glyphs:
        for c in g:
            for p in c:
                p[0] = round(p[0] + p[1] * t, 2) if sign < 0 else p[0] + p[1] * t


def stems_of(contours, axis: str, settings: TidySettings = TidySettings()) -> list[tuple]:
    """A glyph's straight stems: vertical (axis "v") or horizontal ("h"). An edge is every straight line
    of the glyph at one x (y) that runs the same way: upward lines have the ink on their right,
    downward ones on their left (leftward lines have it above, rightward below: TrueType orientation,
    outer contours clockwise). A stem is a near edge and the nearest far edge beyond it that overlaps
    it. Each is (width, near edge, far edge), an edge a tuple of lines (contour, i, j)."""
    a, b = (0, 1) if axis == "v" else (1, 0)  # a: the coordinate an edge holds, b: the one it runs along
    columns = {}
    for k, c in enumerate(contours):
        for i, j in _lines(c):
            p, q = c[i], c[j]
            if abs(p[a] - q[a]) <= EDGE_SLACK and abs(q[b] - p[b]) >= settings.stem_line:
                run = q[b] - p[b]
                near = run > 0 if axis == "v" else run < 0
                col = columns.setdefault((float(round((p[a] + q[a]) / 2)), near), [])
                col.append((min(p[b], q[b]), max(p[b], q[b]), (k, i, j)))
    out = []
    for (x0, near0), lines0 in columns.items():
        if not near0:
            continue
        beyond = [(x1, lines1) for (x1, near1), lines1 in columns.items() if not near1 and x1 > x0]
        # along the near edge, the far edge first met to its right, and for how long: a stem's other
        # side is the one met most (an n's stem, not the notch where its arch begins)
        cuts = sorted({v for lo, hi, _ in lines0 for v in (lo, hi)} |
                      {v for _, ls in beyond for lo, hi, _ in ls for v in (lo, hi)})
        met = {}
        for lo, hi in zip(cuts, cuts[1:]):
            mid = (lo + hi) / 2
            if not any(l0 <= mid <= h0 for l0, h0, _ in lines0):
                continue
            first = min((x1 for x1, ls in beyond if any(l1 <= mid <= h1 for l1, h1, _ in ls)), default=None)
            if first is not None:
                met[first] = met.get(first, 0.0) + hi - lo
        if not met:
            continue
        x1 = max(met, key=lambda x: (met[x], -x))
        lines1 = columns[(x1, False)]
        span0 = sum(hi - lo for lo, hi, _ in lines0)
        span1 = sum(hi - lo for lo, hi, _ in lines1)
        if x1 - x0 <= settings.stem_most and met[x1] >= 0.5 * min(span0, span1):
            out.append((x1 - x0, tuple(e for *_, e in lines0), tuple(e for *_, e in lines1)))
    return out


def even_stems(glyphs: list, axis: str, zones: list[Zone], settings: TidySettings = TidySettings()) -> None:
    """Stems of one font (in place) brought to the width most of their neighbours share: each stem's
    target is the mode its width climbs to (the median of the widths within ``settings.stem_tolerance``
    of it, taken again until it settles), so that a font's 84-unit stems stay 84 beside a few 90s. The
    two edges move apart or together by half the difference each, or an edge on a zone stays and the
    other moves the whole of it. Stems further off their mode are kept (a thin stroke of a contrasted
    face, a bolder bar on purpose)."""
    a = 0 if axis == "v" else 1
    found = [(w, g, e0, e1) for g in glyphs for w, e0, e1 in stems_of(g, axis, settings)]
    if len(found) < 2:
        return
    widths = np.array([s[0] for s in found])
    tol = settings.stem_tolerance
    before = {id(g): _coords(g, a) for g in glyphs}
    moved_points = {id(g): set() for g in glyphs}
    lines = {z.flat for z in zones} | {z.overshoot for z in zones if z.overshoot is not None}
    moved = set()  # edges already moved: a stem sharing one (an H's stem either side of its bar) moves its other
    modes = _stem_modes(widths, tol)
    for (w0, g, e0, e1), mode in zip(found, modes):
        if mode is None:
            continue
        target = mode
        (k0, i0, _), (k1, i1, _) = e0[0], e1[0]
        w = g[k1][i1][a] - g[k0][i0][a]  # now, after the stems moved before it
        d = target - w
        if d == 0 or abs(d) > tol * target:
            continue
        pinned0 = (id(g), e0) in moved or (axis == "h" and g[k0][i0][a] in lines)
        pinned1 = (id(g), e1) in moved or (axis == "h" and g[k1][i1][a] in lines)
        if pinned0 and pinned1:
            continue
        move0 = 0.0 if pinned0 else (-d if pinned1 else -d / 2)
        move1 = 0.0 if pinned1 else (d if pinned0 else d / 2)
        for edge, move in ((e0, move0), (e1, move1)):
            moved_points[id(g)] |= _move_edge(g, edge, a, move)
        moved |= {(id(g), e0), (id(g), e1)}
    for g in glyphs:  # the curves beside a moved stem follow it; the other straight lines stay
        if moved_points[id(g)]:
            lines = {(k, m) for k, c in enumerate(g) for i, j in _lines(c) for m in (i, j)}
            interpolate_untouched(g, before[id(g)], lines | moved_points[id(g)], a)


#: How far the two ends of a stem's edge may differ across it, font units: a slanted face's edges,
#: sheared upright, are off by their rounding to whole units.
EDGE_SLACK = 1.0


def _stem_modes(widths: np.ndarray, tol: float) -> list:
    """Each stem width's mode: the median of the widths within ``tol`` of it, taken again until it
    settles; modes within MODE_MERGE of one another are one (the most shared). None: a width no
    other shares."""
    climbed = []
    for w in widths:
        mode = float(w)
        for _ in range(MODE_STEPS):
            near = widths[np.abs(widths - mode) <= tol * mode]
            if len(near) < 2:
                break
            mode = float(np.median(near))
        climbed.append(mode if (np.abs(widths - mode) <= tol * mode).sum() >= 2 else None)
    found = sorted({m for m in climbed if m is not None})
    support = {v: int((np.abs(widths - v) <= tol * v).sum()) for v in found}
    merged = {}
    for m in found:  # each mode joins the best-supported mode near it
        near = [v for v in found if abs(v - m) <= MODE_MERGE * m]
        merged[m] = float(round(max(near, key=lambda v: (support[v], -abs(v - m)))))
    return [None if m is None else merged[m] for m in climbed]


#: Modes of stem widths this near (a share of the width) are one mode.
MODE_MERGE = 0.04
#: Rounds of the climb of a stem's width to its mode (:func:`even_stems`).
MODE_STEPS = 8


def _move_edge(glyph: list, edge: tuple, a: int, move: float) -> set:
    """Move a stem's edge (its lines: (contour, i, j)) by ``move`` along coordinate ``a``, each point
    once, with the handles beside it that stand on its line (a stem running into a bowl keeps its
    tangent); the points moved."""
    if move == 0.0:
        return set()
    points = set()
    for k, i, j in edge:
        c = glyph[k]
        n = len(c)
        at = c[i][a]
        points |= {(k, i), (k, j)}
        points |= {(k, m) for m in ((i - 1) % n, (j + 1) % n) if c[m][2] != "on" and c[m][a] == at}
    for k, m in points:
        glyph[k][m][a] += move
    return points


def font_structure(outlines: dict, settings: TidySettings = TidySettings()) -> Structure:
    """What a (tidied) font's writers store: its zones, italic angle and dominant stems."""
    parsed = {k: contours_of(o.recording) for k, o in outlines.items()}
    usable = {k: c for k, c in parsed.items() if c}
    chars = {k: c for k, c in usable.items() if isinstance(k, str)}
    zones = measure_zones(chars, settings) if chars else []
    return Structure(tuple(zones), lean_of(usable, settings) if usable else 0.0,
                     _stem(chars, "IHLEFlhi", "v"), _stem(chars, "HEF", "h"))


def _crossings(contours, coord: float, axis: str) -> list[float]:
    """Where a horizontal (axis "v": the line y = coord, giving x's) or vertical line crosses the glyph's
    on-curve polygon (curves taken as their chords through the off-curve points)."""
    out = []
    a, b = (1, 0) if axis == "v" else (0, 1)  # a: the coordinate held, b: the one read
    for c in contours:
        n = len(c)
        for i in range(n):
            p, q = c[i], c[(i + 1) % n]
            if (p[a] - coord) * (q[a] - coord) < 0:
                t = (coord - p[a]) / (q[a] - p[a])
                out.append(p[b] + t * (q[b] - p[b]))
    return sorted(out)


def _stem(glyphs: dict, letters: str, axis: str) -> float | None:
    """The median width of the stems of ``letters``: vertical stems (axis "v": the first ink run across
    a quarter of the glyph's height), or horizontal ones (the bars a vertical line down the glyph's
    middle crosses, none thicker than a quarter of its height)."""
    widths = []
    for ch in letters:
        c = glyphs.get(ch)
        b = _bounds(c) if c else None
        if not b:
            continue
        coord = b[1] + (b[3] - b[1]) / 4 if axis == "v" else (b[0] + b[2]) / 2
        xs = _crossings(c, coord, axis)
        runs = [hi - lo for lo, hi in zip(xs[0::2], xs[1::2])]
        if axis == "v" and runs:
            widths.append(runs[0])
        elif axis == "h":
            widths += [r for r in runs if r <= (b[3] - b[1]) / 4]
    return float(round(float(np.median(widths)))) if widths else None
