"""The reference's corners: a fitted outline's convex corners rounded to a radius (what a font editor's
"round corners" filter does), and that radius read from a reference letter's own image, so that a
round-ended face's generated glyphs keep round ends where the model's fields draw square ones (issue:
whole letters, corner style). Pure functions of recordings and images; numpy and FreeType only."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .outline import GlyphOutline
from .tidy import contours_of, recording_of

#: Degrees the outline must turn at an on-curve point for the point to be a corner (the tidy step's
#: ``corner_turn``: a smooth point's handles are in line within a few degrees).
CORNER_TURN = 30.0
#: A corner's rounding takes at most this share of each segment it cuts into (two rounded corners at the
#: ends of a stroke's end meet in the middle of it: a round end).
SEGMENT_SHARE = 0.5
#: Points along a quadratic segment where its arc length is tabulated.
ARC_SAMPLES = 32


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
    """The piece of a segment between parameters u0 < u1 (a quadratic's by its blossom)."""
    if len(seg) == 2:
        return np.stack([_at(seg, u0), _at(seg, u1)])
    a, c, b = seg
    mid = (1 - u0) * (1 - u1) * a + ((1 - u0) * u1 + u0 * (1 - u1)) * c + u0 * u1 * b
    return np.stack([_at(seg, u0), mid, _at(seg, u1)])


def _tangent(seg: np.ndarray, end: bool) -> np.ndarray:
    """The unit direction of travel at a segment's start (or end)."""
    d = (seg[-1] - seg[-2]) if end else (seg[1] - seg[0])
    if not np.any(d):
        d = seg[-1] - seg[0]
    n = np.linalg.norm(d)
    return d / n if n else d


def _meet(p: np.ndarray, dp: np.ndarray, q: np.ndarray, dq: np.ndarray) -> np.ndarray | None:
    """Where the line through p along dp meets the line through q along dq (None when parallel)."""
    den = dp[0] * dq[1] - dp[1] * dq[0]
    if abs(den) < 1e-9:
        return None
    t = ((q[0] - p[0]) * dq[1] - (q[1] - p[1]) * dq[0]) / den
    return p + t * dp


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
    out, prev = [], 0.0
    for t in sorted(ts) + [1.0]:
        part = _sub(seg, prev, t)
        out += [[float(part[1][0]), float(part[1][1]), "q"], [float(part[2][0]), float(part[2][1]), "on"]]
        prev = t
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
    for k in range(n):
        din, dout = _tangent(segs[k - 1], True), _tangent(segs[k], False)
        cross, dot = din[0] * dout[1] - din[1] * dout[0], float(np.dot(din, dout))
        turn = np.degrees(np.arctan2(abs(cross), dot))
        if cross < 0 and turn >= CORNER_TURN:  # a right turn: convex with the ink on the right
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
            c = _meet(p1, t1, piece[0], t2)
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
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.pens.recordingPen import replayRecording

    rec = recording_of([[[round(x, 2), round(y, 2), k] for x, y, k in rounded_contour(c, radius)] for c in contours])
    pen = BoundsPen(None)
    replayRecording(rec, pen)
    return replace(outline, recording=rec, bounds=pen.bounds)


#: The radii (font units) a reference's corners are read at: 0 (as the model draws them, square) up to a
#: round-ended stroke's half width. Chosen on the generated-outline bench's 12 val fonts (BENCHMARKS.md,
#: "Generated outlines"): every face with square corners read 0, the round-ended faces 20-45.
RADII = (0.0, 10.0, 15.0, 20.0, 25.0, 30.0, 40.0, 50.0, 60.0, 80.0)
#: A radius is taken only where it draws the references nearer than square corners by this share of the
#: square corners' L1: the round-ended faces of the bench gained 2-4%; the README's square-cornered ABeeZee
#: 0.01% at 10 units, two textured faces 0.9% (their bumps' roundness is beyond one letter's few corners).
LEAST_GAIN = 0.015


def reference_radius(outlines: list, images: list, radii=RADII) -> float:
    """The corner radius of a face read from its references: the radius (of ``radii``) whose rounding of the
    references' own generated outlines (font units, :class:`GlyphOutline`) draws their images (S x S canvases
    in the dataset convention, 1 = paper) nearest, by the L1 of FreeType's coverage summed over the
    references; the smallest radius of the nearest, and 0 unless it gains :data:`LEAST_GAIN`. A round end and a square one differ by a few of a
    64 x 64 canvas's pixels at each corner, which is what the sum reads."""
    from .coverage import outline_coverage

    if not outlines:
        return 0.0
    errors = []
    for r in radii:
        errors.append(sum(float(np.abs(1.0 - outline_coverage(rounded(o, r), im.shape[-1]) - im).sum())
                          for o, im in zip(outlines, images) if o.recording))
    best = int(np.argmin(errors))
    square = errors[radii.index(0.0)] if 0.0 in radii else errors[0]
    return float(radii[best]) if errors[best] < (1.0 - LEAST_GAIN) * square else 0.0
