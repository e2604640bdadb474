"""The reference's corners: a fitted outline's convex corners rounded to a radius (what a font editor's
"round corners" filter does), that radius read from a reference letter's own image, and a pixel face's
grid read from its reference, every glyph then drawn on it; so that a round-ended face's generated glyphs
keep round ends and a pixel face's its steps where the model's fields draw square corners and smooth
curves. Pure functions of recordings and images; numpy, FreeType
and skia-pathops."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from fontTools.misc.bezierTools import splitQuadraticAtT

from .bezier import intersect
from .coverage import grid_coverage
from .outline import GlyphOutline, recording_bounds
from .policy import CORNER_TURN, CURVES, DEFAULT_SPECK_AREA
from .tidy import contours_of, recording_of

#: A corner's rounding takes at most this share of each segment it cuts into (two rounded corners at the
#: ends of a stroke's end meet in the middle of it: a round end).
SEGMENT_SHARE = 0.5
#: Points along a quadratic segment where its arc length is tabulated.
ARC_SAMPLES = 32
#: A rounded corner's sides, unit directions, whose cross product is under this are parallel (no meeting
#: point: the arc's handle is the corner itself).
PARALLEL_SINE = 1e-9


def _segments(contour: list) -> list[np.ndarray]:
    """A closed contour of points ``[x, y, kind]`` -> its segments: (2, 2) lines and (3, 2) quadratics,
    end to end (several off-curve points in a row split at their implied on-curve midpoints)."""
    start = next(i for i, p in enumerate(contour) if p[2] == "on")
    pts = contour[start:] + contour[:start] + [contour[start]]
    out, last, offs = [], np.array(pts[0][:2], float), []
    for p in pts[1:]:
        xy = np.array(p[:2], float)
        if p[2] != "on":
            offs.append(xy)
            continue
        for a, b in zip(offs, offs[1:]):  # implied on-curve points between off-curve ones
            mid = (a + b) / 2
            out.append(np.stack([last, a, mid]))
            last = mid
        out.append(np.stack([last, offs[-1], xy]) if offs else np.stack([last, xy]))
        last, offs = xy, []
    return out


def _at(seg: np.ndarray, u: np.ndarray) -> np.ndarray:
    u = np.asarray(u, float)[..., None]
    if len(seg) == 2:
        return (1 - u) * seg[0] + u * seg[1]
    return (1 - u) ** 2 * seg[0] + 2 * u * (1 - u) * seg[1] + u * u * seg[2]


def _arc_table(seg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    u = np.linspace(0.0, 1.0, ARC_SAMPLES + 1 if len(seg) == 3 else 2)
    p = _at(seg, u)
    return u, np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])


def _sub(seg: np.ndarray, u0: float, u1: float) -> np.ndarray:
    """The piece of a segment between parameters u0 < u1 (a quadratic's by fontTools' ``splitQuadraticAtT``)."""
    if len(seg) == 2:
        return np.stack([_at(seg, u0), _at(seg, u1)])
    pieces = splitQuadraticAtT(*map(tuple, seg), *[u for u in (u0, u1) if 0.0 < u < 1.0])
    return np.asarray(pieces[1 if u0 > 0.0 else 0], dtype=float)


def _tangent(seg: np.ndarray, end: bool) -> np.ndarray:
    """The unit direction of travel at a segment's start (or end)."""
    d = (seg[-1] - seg[-2]) if end else (seg[1] - seg[0])
    if not np.any(d):
        d = seg[-1] - seg[0]
    n = np.linalg.norm(d)
    return d / n if n else d


#: An arc's extremum nearer its end than this (font units) is moved onto the end (the handle made level or
#: upright, as a designer would) rather than split off as a piece too short to survive the rounding to units.
SHORTEST_PIECE = 4.0


def _split_at_extrema(seg: np.ndarray) -> list:
    """A quadratic (3, 2) -> its points after its start, split at its horizontal and vertical extrema
    (where a font editor expects on-curve points): [off, on, off, ..., on]."""
    seg = seg.copy()
    ts = []
    for axis in (0, 1):
        den = seg[0][axis] - 2 * seg[1][axis] + seg[2][axis]
        t = (seg[0][axis] - seg[1][axis]) / den if den else -1.0
        if not 0.0 < t < 1.0:
            continue
        near = min(np.linalg.norm(_at(seg, t) - seg[0]), np.linalg.norm(_at(seg, t) - seg[2]))
        if near < SHORTEST_PIECE:  # the handle on that end's axis instead: the extremum is the end
            seg[1][axis] = seg[0][axis] if t < 0.5 else seg[2][axis]
        else:
            ts.append(float(t))
    out = []
    for part in splitQuadraticAtT(*map(tuple, seg), *sorted(ts)):
        out += [[float(part[1][0]), float(part[1][1]), "q"], [float(part[2][0]), float(part[2][1]), "on"]]
    return out


def _convex_turns(segs: list) -> list[float]:
    """For each segment, the degrees the contour turns at its start where that is a convex corner (a right
    turn, the ink on the right) of :data:`CORNER_TURN` or more; else 0."""
    out = []
    for k in range(len(segs)):
        din, dout = _tangent(segs[k - 1], True), _tangent(segs[k], False)
        cross = din[0] * dout[1] - din[1] * dout[0]
        turn = float(np.degrees(np.arctan2(abs(cross), float(np.dot(din, dout)))))
        out.append(turn if cross < 0 and turn >= CORNER_TURN else 0.0)
    return out


def rounded_contour(contour: list, radius: float) -> list:
    """A closed contour (points ``[x, y, kind]``, TrueType orientation: the ink on the right) with each
    convex corner turning at least :data:`CORNER_TURN` replaced by a quadratic arc tangent to both sides
    (``radius`` font units: its legs are radius x tan(turn / 2), as a circle's, at most
    :data:`SEGMENT_SHARE` of each side); concave corners and smooth points as they are."""
    segs = _segments(contour)
    n = len(segs)
    if n < 2:
        return contour
    tables = [_arc_table(s) for s in segs]
    lengths = [t[1][-1] for t in tables]
    legs = np.zeros(n)  # the leg at the start of segment k (the corner between k-1 and k)
    for k, turn in enumerate(_convex_turns(segs)):
        if turn:
            legs[k] = min(radius * np.tan(np.radians(min(turn, 170.0)) / 2),
                          SEGMENT_SHARE * lengths[k - 1], SEGMENT_SHARE * lengths[k])
    if not legs.any():
        return contour
    out = []
    for k in range(n):
        u, arc = tables[k]
        total = arc[-1]
        u0 = float(np.interp(legs[k], arc, u)) if legs[k] else 0.0
        end_leg = legs[(k + 1) % n]
        u1 = float(np.interp(total - end_leg, arc, u)) if end_leg else 1.0
        piece = _sub(segs[k], u0, u1) if (u0 > 0 or u1 < 1) else segs[k]
        if legs[k]:  # the arc from the end of the previous (trimmed) segment to this one's new start
            prev = segs[k - 1]
            pu, parc = tables[k - 1]
            pend = float(np.interp(parc[-1] - legs[k], parc, pu))
            p1 = _at(prev, pend)
            t1 = _tangent(_sub(prev, 0.0, pend) if pend > 0 else prev, True)
            t2 = _tangent(piece, False)
            corner = segs[k][0]
            c = intersect((p1, t1), (piece[0], t2), PARALLEL_SINE)
            if c is None or np.linalg.norm(c - corner) > 2 * legs[k]:
                c = corner
            for q in _split_at_extrema(np.stack([p1, c, piece[0]]))[:-1]:  # no extremum inside an arc
                out.append(q)
        out.append([float(piece[0][0]), float(piece[0][1]), "on"])
        if len(piece) == 3:
            out.append([float(piece[1][0]), float(piece[1][1]), "q"])
        if end_leg:  # this segment ends short of the next corner: its new end is an on-curve point
            out.append([float(piece[-1][0]), float(piece[-1][1]), "on"])
    # drop on-curve points repeated back to back (a segment trimmed to nothing)
    kept = [p for i, p in enumerate(out) if not (p[2] == "on" and out[i - 1][2] == "on" and
                                                  abs(p[0] - out[i - 1][0]) < 1e-6 and abs(p[1] - out[i - 1][1]) < 1e-6)]
    return kept


def rounded(outline: GlyphOutline, radius: float) -> GlyphOutline:
    """An outline with its convex corners rounded to ``radius`` font units (:func:`rounded_contour`);
    as it is for a radius of 0, no ink or a recording the tidy step's reader does not take."""
    if radius <= 0 or not outline.recording:
        return outline
    contours = contours_of(outline.recording)
    if contours is None:
        return outline
    rec = recording_of([[[round(x, 2), round(y, 2), k] for x, y, k in rounded_contour(c, radius)] for c in contours])
    return replace(outline, recording=rec, bounds=recording_bounds(rec))


#: The radii (font units) a reference's corners are read at: 0 (as the model draws them, square) up to a
#: round-ended stroke's half width (BENCHMARKS.md, "Measured choices").
RADII = (0.0, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0, 50.0, 60.0, 80.0)
#: A radius is taken only where it draws the references nearer than square corners by this share of the
#: square corners' L1 near the corners (:data:`CORNER_REACH`; BENCHMARKS.md, "Measured choices").
LEAST_GAIN = 0.04


#: The references are compared with their rounded outlines within this many font units of the convex
#: corners only (the largest radius's reach): elsewhere the rounding changes nothing, and the model's own
#: misfit there would drown the corners' few pixels.
CORNER_REACH = 80.0


def convex_corners(outline: GlyphOutline) -> list[tuple[float, float]]:
    """The on-curve points where an outline turns convexly by :data:`CORNER_TURN` or more (what
    :func:`rounded` rounds)."""
    out = []
    for contour in contours_of(outline.recording) or []:
        segs = _segments(contour)
        out += [(float(seg[0][0]), float(seg[0][1])) for seg, turn in zip(segs, _convex_turns(segs)) if turn]
    return out


def _near_corners(outline: GlyphOutline, size: int, reach: float, convention=None) -> np.ndarray:
    """The pixels of a ``size`` canvas (the field square, as :func:`glyph2vec.outlines.coverage.outline_coverage`
    draws the outline on it) within ``reach`` font units of the outline's convex corners."""
    from ..shapes.convention import DEFAULT

    convention = convention or DEFAULT
    s = convention.units_per_field
    k = size / 2.0 / s  # canvas pixels a font unit
    rows, cols = np.mgrid[0:size, 0:size] + 0.5
    mask = np.zeros((size, size), bool)
    a, _, _, d, e, f = convention.font_to_field(s, outline.x_shift)
    for x, y in convex_corners(outline):
        col, row = (a * x + e + 1.0) * size / 2.0, (d * y + f + 1.0) * size / 2.0
        mask |= (cols - col) ** 2 + (rows - row) ** 2 <= (reach * k) ** 2
    return mask


def reference_radius(outlines: list, images: list, radii=RADII, least_gain: float = LEAST_GAIN) -> float:
    """The corner radius of a face read from its references: the radius (of ``radii``) whose rounding of the
    references' own generated outlines (font units, :class:`GlyphOutline`) draws their images (S x S canvases
    in the dataset convention, 1 = paper) nearest, by the L1 of FreeType's coverage within
    :data:`CORNER_REACH` of the corners, summed over the references; the smallest radius of the nearest, and
    0 unless it gains ``least_gain`` (:data:`LEAST_GAIN`) of the square corners' L1 there."""
    from .coverage import outline_coverage

    pairs = [(o, im, _near_corners(o, im.shape[-1], CORNER_REACH)) for o, im in zip(outlines, images) if o.recording]
    pairs = [(o, im, m) for o, im, m in pairs if m.any()]
    if not pairs:
        return 0.0
    errors = [sum(float(np.abs(1.0 - outline_coverage(rounded(o, r), im.shape[-1]) - im)[m].sum()) for o, im, m in pairs)
              for r in radii]
    best = int(np.argmin(errors))
    square = errors[radii.index(0.0)] if 0.0 in radii else errors[0]
    return float(radii[best]) if errors[best] < (1.0 - least_gain) * square else 0.0


# --------------------------------------------------------------------------- pixel faces

@dataclass(frozen=True)
class PixelGrid:
    """The square pixels a pixel face is drawn on, in font units (y up)."""

    pitch: float  # a pixel's side
    y0: float  # a horizontal grid line (the grid's phase; the x phase is each glyph's own)


#: Pixel sides (canvas pixels of the 64 x 64 reference) a pixel face's grid is looked for at.
GRID_PITCHES = np.arange(2.0, 8.0001, 0.05)
#: Sub-pixel edge positions are told apart to this share of a canvas pixel.
SITE_STEP = 0.25
#: A reference is read as drawn on a grid when, on both axes, its edges' distinct positions (at least
#: LEAST_SITES of them) lie on one lattice with a circular mean resultant of at least PIXEL_SCORE. Measured
#: on the 207 val fonts' capitals with curves or diagonals (those with enough sites): the two pixel faces'
#: letters 0.62-0.97, every other face's at most 0.59 (a J of a square sans).
PIXEL_SCORE = 0.6
LEAST_SITES = 10
#: Pitches scoring within this of the best fit it as well (a lattice of pitch g is also one of g / 2): the
#: largest is the grid's.
PITCH_TIE = 0.02
#: Letters of straight upright and level strokes only: any grid that holds their few edges fits them, so
#: a slab serif's H reads like a pixel face's; they say nothing of a grid.
STRAIGHT_LETTERS = "EFHILT"


def _edge_sites(ink: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct sub-pixel positions (canvas pixels from the left, and from the top) where rows, and
    columns, of an ink image (1 = ink) cross half ink."""
    out = []
    for a in (ink, ink.T):
        left, right = a[:, :-1], a[:, 1:]
        rows, cols = np.nonzero((left - 0.5) * (right - 0.5) < 0)
        pos = cols + 0.5 + (left[rows, cols] - 0.5) / (left[rows, cols] - right[rows, cols])
        out.append(np.unique(np.round(pos / SITE_STEP) * SITE_STEP))
    return out[0], out[1]


def read_grid(image: np.ndarray, char: str | None, convention=None) -> PixelGrid | None:
    """A pixel face's grid read from one reference canvas (S x S, 1 = paper), or None when the reference
    is not drawn on one (or is a letter of straight strokes only, :data:`STRAIGHT_LETTERS`). The pitch
    is the largest of the best-fitting lattices (a lattice of pitch g is also one of g / 2)."""
    from ..shapes.convention import DEFAULT

    convention = convention or DEFAULT
    if char is None or char in STRAIGHT_LETTERS:
        return None
    sx, sy = _edge_sites(1.0 - np.asarray(image, np.float64))
    if len(sx) < LEAST_SITES or len(sy) < LEAST_SITES:
        return None
    score = np.array([min(abs(np.exp(2j * np.pi * sx / g).mean()), abs(np.exp(2j * np.pi * sy / g).mean()))
                      for g in GRID_PITCHES])
    if score.max() < PIXEL_SCORE:
        return None
    g = float(GRID_PITCHES[max(np.nonzero(score >= score.max() - PITCH_TIE)[0])])
    phase = float(np.angle(np.exp(2j * np.pi * sy / g).mean())) / (2 * np.pi) * g  # a grid row, canvas pixels
    field_per_px = 2.0 / image.shape[-1]
    s = convention.units_per_field
    return PixelGrid(g * field_per_px * s, s * (convention.baseline_y - (-1.0 + phase * field_per_px)))


#: Each glyph's cells are read from FreeType's coverage this many samples a cell side, and the glyph's own
#: x phase chosen of this many.
CELL_SAMPLES = 4
X_PHASES = 8
#: (least piece, least counter) in square font units that a glyph's topology counts (the outline policy's
#: speck and hole areas, :data:`glyph2vec.outlines.policy.CURVES`).
LEAST_AREAS = (DEFAULT_SPECK_AREA, CURVES["hole_area"])


def _cells(recording, grid: PixelGrid, x0: float, cols: int, y_bottom: float, rows: int) -> np.ndarray:
    """The coverage of each grid cell (rows from the top) of a recording over cols x rows cells from
    (x0, y_bottom)."""
    fine = grid_coverage(recording, x0, y_bottom, cols * CELL_SAMPLES, rows * CELL_SAMPLES, grid.pitch / CELL_SAMPLES)
    return fine.reshape(rows, CELL_SAMPLES, cols, CELL_SAMPLES).mean(axis=(1, 3))


#: Coverage levels a cell is taken as ink at, highest first: a stroke thinner than half a cell is kept by a
#: lower level where the highest would break the glyph in pieces (a pixel face's hairline is one cell wide).
CELL_LEVELS = (0.5, 0.4, 0.3, 0.2, 0.1)


def _cell_topology(ink: np.ndarray) -> tuple[int, int]:
    """(pieces, counters) of a cell mask as its outline has them: ink cells meeting at a corner only are two
    pieces, paper cells meeting at a corner only two counters."""
    from scipy import ndimage

    padded = np.pad(ink, 1)
    pieces = ndimage.label(padded)[1]
    paper, n = ndimage.label(~padded)
    return pieces, n - 1  # the paper round the glyph is no counter


def on_grid(outline: GlyphOutline, grid: PixelGrid) -> GlyphOutline:
    """An outline drawn on a pixel face's grid: each cell ink where the outline covers half of it or more
    (less where that would break the glyph or lose a piece: :data:`CELL_LEVELS`), at the glyph's own x phase
    (of :data:`X_PHASES`) that keeps its pieces, at the highest level, then its counters, with the fewest
    half-covered cells; the cells' union as lines only, TrueType orientation."""
    import pathops
    from fontTools.pens.recordingPen import RecordingPen

    from .topology import recording_topology

    if not outline.recording or outline.bounds is None:
        return outline
    want = recording_topology(outline.recording, *LEAST_AREAS)
    p = grid.pitch
    xmin, ymin, xmax, ymax = outline.bounds
    j0 = int(np.floor((ymin - grid.y0) / p)) - 1
    rows = int(np.ceil((ymax - grid.y0) / p)) + 1 - j0
    y_bottom = grid.y0 + j0 * p
    best = None
    for k in range(X_PHASES):
        x0 = np.floor(xmin / p) * p - p + k * p / X_PHASES
        cols = int(np.ceil((xmax - x0) / p)) + 1
        cov = _cells(outline.recording, grid, x0, cols, y_bottom, rows)
        for i, level in enumerate(CELL_LEVELS):  # the highest level with the glyph's own pieces (else nearest)
            ink = cov >= level
            pieces, counters = _cell_topology(ink)
            score = (abs(pieces - want.pieces), i, abs(want.counters - counters), float(np.minimum(cov, 1 - cov).sum()))
            if best is None or score < best[0]:
                best = (score, x0, ink)
            if pieces == want.pieces:
                break
    _, x0, ink = best
    path = pathops.Path()
    pen = path.getPen()
    for r, c in zip(*np.nonzero(ink)):
        left, top = x0 + c * p, y_bottom + (rows - r) * p
        pen.moveTo((left, top - p))
        pen.lineTo((left, top))
        pen.lineTo((left + p, top))
        pen.lineTo((left + p, top - p))
        pen.closePath()
    if not ink.any():
        return outline
    path = pathops.simplify(path, fix_winding=True, clockwise=True)
    rec = RecordingPen()
    path.draw(rec)
    contours = [_without_collinear(c) for c in contours_of(rec.value) or []]  # (skia keeps a few, off by rounding)
    recording = recording_of([[[round(x, 2), round(y, 2), kind] for x, y, kind in c] for c in contours])
    return replace(outline, recording=recording, bounds=recording_bounds(recording))


def _without_collinear(contour: list) -> list:
    """A polygon's points less those on the straight line between their neighbours."""
    out = list(contour)
    changed = True
    while changed and len(out) > 3:
        changed = False
        for i in range(len(out)):
            a, b, c = out[i - 1], out[i], out[(i + 1) % len(out)]
            if abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])) < 1e-6:
                del out[i]
                changed = True
                break
    return out


# --------------------------------------------------------------------------- a face's corners

@dataclass(frozen=True)
class CornerStyle:
    """How a font's corners are drawn, as its references have them: convex corners rounded to ``radius``,
    or every glyph drawn on a pixel face's ``grid``; called on an outline, the outline so drawn."""

    radius: float = 0.0  # font units (0: the corners as the model draws them)
    grid: PixelGrid | None = None  # a pixel face's grid (the radius then unused)

    def __call__(self, outline: GlyphOutline) -> GlyphOutline:
        return on_grid(outline, self.grid) if self.grid is not None else rounded(outline, self.radius)

    def describe(self) -> str | None:
        """What the style does to a font, for the job's log; None when it leaves the outlines as they are."""
        if self.grid is not None:
            return f"a pixel face: every glyph is drawn on its grid of {self.grid.pitch:.0f}-unit pixels"
        return f"round corners: the font's convex corners are rounded to {self.radius:g} units" if self.radius else None


def reference_style(outlines: list, images: list, chars: list, fines: list | None = None) -> CornerStyle:
    """A face's corners read from its references (their own generated outlines, their canvases, letters and,
    where their sources have the pixels, finer canvases of the same placement, ``normalize.normalise_fine``):
    a pixel face's grid when every reference that can tell (:data:`STRAIGHT_LETTERS` cannot) is drawn on
    one (:func:`read_grid`; the median pitch, the first one's rows), else the round corners' radius
    (:func:`fine_radius` when every reference has a fine canvas, else :func:`reference_radius`)."""
    telling = [(im, c) for im, c in zip(images, chars) if c is not None and c not in STRAIGHT_LETTERS]
    grids = [read_grid(im, c) for im, c in telling]
    if grids and all(g is not None for g in grids):
        return CornerStyle(grid=PixelGrid(float(np.median([g.pitch for g in grids])), grids[0].y0))
    if fines and all(f is not None for f in fines):
        return CornerStyle(radius=fine_radius(outlines, fines))
    return CornerStyle(radius=reference_radius(outlines, images))


#: A fine reference's corners are round when its own traced corners' median radius is at least ROUNDEST_SQUARE
#: font units and a radius draws it FINE_GAIN nearer than square corners near the corners. Measured on the
#: generated-outline bench's 12 references drawn at a cap height of 200 px (canvases 4x finer): square faces'
#: corners trace at 8-10 units (andika's S and gyneric's T, whose cuts are oblique, at 35 and 30) and gain
#: 0-0.5% from rounding; the round-ended faces trace at 34-69 units and gain 2-17%.
ROUNDEST_SQUARE = 20.0
FINE_GAIN = 0.015
#: A traced corner is where the outline turns convexly by CORNER_SWEEP degrees or more within CORNER_WINDOW
#: font units of arc.
CORNER_WINDOW = 80.0
CORNER_SWEEP = 60.0


def traced_radii(canvas: np.ndarray, convention=None) -> list[float]:
    """The radius (font units) of each convex corner of a reference's own ink (a canvas of any size, 1 =
    paper, the dataset's placement): where its traced edge turns by :data:`CORNER_SWEEP` within
    :data:`CORNER_WINDOW`, the arc over which the middle half of that turn happens, over the turn (a circle's
    radius for an arc, a few units for a square corner's anti-aliasing)."""
    from skimage.measure import find_contours

    from .bezier import polygon_area, resampled_turns
    from ..shapes.convention import DEFAULT

    convention = convention or DEFAULT
    unit = 2.0 * convention.units_per_field / canvas.shape[-1]  # font units a pixel
    step = 2.0
    polys = [np.stack([c[:-1, 1] * unit, -c[:-1, 0] * unit], axis=1)  # y up; a closed contour's end repeats its start
             for c in find_contours(1.0 - np.asarray(canvas, np.float64), 0.5, positive_orientation="high")]
    # every contour has the ink on the same side: the outer ones' area, the largest, says which
    side = 1.0 if sum(polygon_area(p) for p in polys) > 0 else -1.0  # counter-clockwise outside: the ink on the left
    out = []
    for poly in polys:
        turn = resampled_turns(poly, step, 4 * CORNER_WINDOW)
        if turn is None:
            continue
        turn = side * turn  # convex > 0
        n, k = len(turn), int(CORNER_WINDOW / step / 2)
        total = np.concatenate([[0.0], np.cumsum(np.concatenate([turn, turn, turn]))])
        sweep = total[np.arange(n) + n + k + 1] - total[np.arange(n) + n - k]
        used = np.zeros(n, bool)
        for i in np.argsort(-sweep):
            if sweep[i] < np.radians(CORNER_SWEEP):
                break
            ids = np.arange(i - k, i + k + 1) % n
            if used[ids].any():
                continue
            used[ids] = True
            run = np.cumsum(np.clip(turn[ids], 0.0, None))
            middle = (np.searchsorted(run, 0.75 * run[-1]) - np.searchsorted(run, 0.25 * run[-1]) + 1) * step
            out.append(2.0 * middle / sweep[i])
    return out


def fine_radius(outlines: list, fines: list, radii=RADII) -> float:
    """The corner radius of a face read from fine canvases of its references: the radius of ``radii`` whose
    rounding of the references' generated outlines draws them nearest near the corners (as
    :func:`reference_radius`, at the fine canvases' size), taken when it gains :data:`FINE_GAIN` and the
    references' own traced corners (:func:`traced_radii`) have a median radius of :data:`ROUNDEST_SQUARE`
    or more; else 0. With the pixels a round end has, the reference's own edge says round or square, and
    the generated letter says by how much."""
    traced = [r for f in fines for r in traced_radii(f)]
    if not traced or float(np.median(traced)) < ROUNDEST_SQUARE:
        return 0.0
    return reference_radius(outlines, fines, radii, FINE_GAIN)
