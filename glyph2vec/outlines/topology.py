"""A glyph's topology (its pieces and counters) counted, and a field's broken strokes and closed
counters put right where the field itself shows where they belong .

A model's field draws a hairline as a valley that stops short of zero, and a counter it closed as a
hill that stops short of zero: the field knows where the stroke and the hole are, the zero level
misses them. :func:`whole_ramp` joins a glyph's extra pieces along the field's lowest path between
them (a stroke at least :attr:`WholeSettings.least_width` wide, following the valley's floor) and opens
a missing counter as the field's own level set around its highest hill, each only within
:attr:`WholeSettings.join_depth` / :attr:`WholeSettings.open_depth` of zero: a gap the field does
not bridge stays a gap, a bowl it does not hollow stays filled.

Counting: :func:`recording_topology` of an outline (overlaps removed, as after removing overlaps: a
piece is an outer contour, a counter an inner one) and :func:`ink_topology` of a pixel mask.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Topology:
    """A glyph's pieces of ink and counters (enclosed holes)."""

    pieces: int
    counters: int


def recording_topology(recording, least_piece: float = 0.0, least_hole: float = 0.0) -> Topology:
    """Pieces and counters of an outline (a fontTools recording), its overlaps removed by skia-pathops:
    overlapping contours are one piece, a piece an outer contour, a counter an inner one; contours
    enclosing less than ``least_piece`` / ``least_hole`` square units not counted (a speck, a texture's
    pinhole)."""
    import pathops
    from fontTools.pens.areaPen import AreaPen
    from fontTools.pens.recordingPen import replayRecording

    if not recording:
        return Topology(0, 0)
    path = pathops.Path()
    replayRecording(recording, path.getPen())
    path = pathops.simplify(path, fix_winding=True, clockwise=True)
    pieces = counters = 0
    for c in path.contours:
        pen = AreaPen()
        c.draw(pen)
        area = abs(pen.value)
        if c.clockwise:
            pieces += area >= least_piece
        else:
            counters += area >= least_hole
    return Topology(int(pieces), int(counters))


def _labels(mask: np.ndarray, eight: bool):
    from scipy import ndimage

    return ndimage.label(mask, structure=np.ones((3, 3)) if eight else None)


def ink_topology(ink: np.ndarray, least_piece: float = 0.0, least_hole: float = 0.0) -> Topology:
    """Pieces (8-connected ink) and counters (4-connected paper not reaching the border) of a pixel
    mask, those under ``least_piece`` / ``least_hole`` pixels not counted."""
    ink = np.pad(ink, 1)
    pieces, _ = _labels(ink, True)
    sizes = np.bincount(pieces.ravel())[1:]
    paper, _ = _labels(~ink, False)
    holes = np.bincount(paper.ravel())
    holes[0] = 0
    holes[paper[0, 0]] = 0
    return Topology(int((sizes >= max(least_piece, 1)).sum()), int((holes >= max(least_hole, 1)).sum()))


@dataclass(frozen=True)
class WholeSettings:
    """How far :func:`whole_ramp` may go to make a glyph whole, field units (the written fonts' policy:
    :class:`glyph2vec.outlines.policy.TidySettings`, through :mod:`glyph2vec.outlines.mend`)."""

    join_depth: float  # a valley at most this far above zero along its lowest way is joined (0: never)
    open_depth: float  # a hill at most this far below zero is opened as a counter (0: never)
    least_width: float  # a joining stroke is at least this wide
    counter_depth: float  # an opened counter is the level set this far below its hill's top


def field_on(params, ramp) -> np.ndarray:
    """The field (:func:`glyph2vec.shapes.raster.active_distance`, field units, <= 0 inside) at the
    pixel centres of a ramp's grid, (H, W)."""
    import torch

    from ..shapes import implicit
    from ..shapes.raster import active_distance

    h, w = ramp.values.shape
    pts = implicit.pixel_centres(h, w, ramp.window)
    with torch.no_grad():
        return active_distance(torch.as_tensor(params, dtype=torch.float32), pts).view(h, w).numpy()


def _stroke(path: np.ndarray, widths: np.ndarray, shape: tuple, pitch: float) -> np.ndarray:
    """Coverage (0..1, one pixel of ramp at its edge) of a stroke along a pixel path, ``widths``
    (field units) at its pixels, round at its ends."""
    from scipy import ndimage

    seed = np.ones(shape, bool)
    seed[path[:, 0], path[:, 1]] = False
    dist, (ri, ci) = ndimage.distance_transform_edt(seed, return_indices=True)
    half = np.zeros(shape, np.float32)
    half[path[:, 0], path[:, 1]] = widths / 2 / pitch
    return np.clip(0.5 - (dist - half[ri, ci]), 0.0, 1.0).astype(np.float32)


def _join_one(field: np.ndarray, ink: np.ndarray, pieces: np.ndarray, k: int, settings: WholeSettings,
              pitch: float):
    """The stroke (a path of pixels, its widths) that joins piece ``k`` to the other pieces along the
    field's lowest way, or None when that way rises above the join depth."""
    path = _descent(field, ink, pieces == k, (pieces > 0) & (pieces != k), pitch, settings.join_depth)
    return None if path is None else _stroke_on(path, ink, settings, pitch)


#: The highest hills tried as a counter, at most.
MOST_HILLS = 8


def _open_one(field: np.ndarray, ink: np.ndarray, settings: WholeSettings, least_hole: float):
    """The highest hill of the field inside the ink within the open depth, as the level set that
    becomes a counter: (a mask of the hill's region, the level its edge takes), or None."""
    from scipy import ndimage

    inside = ndimage.binary_erosion(ink, iterations=2)  # a hill, not the ink's edge
    vals = np.where(inside, field, -np.inf)
    if not np.isfinite(vals).any():
        return None
    # highest local maxima first
    peaks = (vals == ndimage.maximum_filter(vals, size=5)) & np.isfinite(vals) & (vals >= -settings.open_depth)
    for r, c in sorted(zip(*np.nonzero(peaks)), key=lambda rc: -vals[rc])[:MOST_HILLS]:
        top = float(field[r, c])
        level = top - settings.counter_depth
        region, _ = _labels(field > level, False)
        hole = region == region[r, c]
        border = hole[0].any() or hole[-1].any() or hole[:, 0].any() or hole[:, -1].any()
        if border or (hole & ~ink).any():  # it must be enclosed by the ink: a new hole
            continue
        if hole.sum() >= least_hole:
            return hole, level
    return None


def _descent(field: np.ndarray, ink: np.ndarray, seeds: np.ndarray, targets: np.ndarray, pitch: float,
             depth: float, through_ink: bool = True):
    """The field's lowest way (pixels) from ``seeds`` to the nearest of ``targets`` (masks) that stays
    within ``depth`` of zero, or None; ``through_ink`` False: across the paper only (the ink that is no
    target cannot be crossed)."""
    from skimage.graph import MCP_Geometric

    if not targets.any():
        return None
    height = np.maximum(field, 0.0) / pitch  # pixels above zero
    cost = 0.05 + height * height  # the valley's floor, cheap on ink
    cost[field > depth] = np.inf  # no way over a ridge higher than the depth (and none searched there)
    cost[ink] = 0.01 if through_ink else np.inf
    cost[targets] = 0.01
    mcp = MCP_Geometric(cost)
    costs, _ = mcp.find_costs(np.argwhere(seeds))
    reached = costs[targets]
    if not np.isfinite(reached).any():
        return None
    end = np.argwhere(targets)[int(np.argmin(reached))]
    return np.array(mcp.traceback(tuple(end)))


#: Pixels a joining stroke reaches into the ink at either end of its way across the paper.
INTO_INK = 2


def _stroke_on(path: np.ndarray, ink: np.ndarray, settings: WholeSettings, pitch: float):
    """A joining stroke along the part of a way that crosses the paper (and :data:`INTO_INK` pixels into
    the ink at either end): (its pixels, its widths), as wide as the ink it leaves and meets (twice the
    ink's depth there), at least the least width, eased linearly between its two ends."""
    from scipy import ndimage

    outside = np.nonzero(~ink[path[:, 0], path[:, 1]])[0]
    if not outside.size:
        return None
    a, b = max(outside[0] - INTO_INK, 0), min(outside[-1] + INTO_INK, len(path) - 1)
    path = path[a:b + 1]
    depth = ndimage.distance_transform_edt(ink) * pitch
    near = lambda p: float(depth[max(p[0] - 3, 0):p[0] + 4, max(p[1] - 3, 0):p[1] + 4].max())  # noqa: E731
    wa, wb = (max(2 * near(path[i]), settings.least_width) for i in (0, -1))
    return path, wa + (wb - wa) * np.linspace(0.0, 1.0, len(path))


#: Gaps sealed at most for one counter.
MOST_SEALS = 4
#: Pixels from both the new counter and the outside within which a seal's saddle is looked for.
SADDLE_REACH = 24
#: The pixels of the new counter and of the outside nearest the saddle that tell which way is across.
SIDE_PIXELS = 64


def _nearest_pixels(mask: np.ndarray, point: np.ndarray, n: int) -> np.ndarray:
    """The ``n`` pixels (row, col) of a mask nearest a point."""
    pts = np.argwhere(mask)
    d = ((pts - point) ** 2).sum(axis=1)
    return pts[np.argsort(d)[:n]]


def _seal_one(field: np.ndarray, ramp_values: np.ndarray, ink_of, got: Topology, least_piece: float,
              least_hole: float, settings: WholeSettings, pitch: float):
    """The stroke that seals a counter left open by a gap (an ``e`` whose bar stops short of its bowl):
    the lowest level of the field, within the join depth, at which the glyph gains a counter; the
    saddle where that level first parts the new counter from the paper outside; the field's lowest ways
    from the saddle down to the ink on either side of it. None when no level within the depth seals one."""
    from scipy import ndimage

    def at(t):
        return np.maximum(ramp_values, np.clip(0.5 - (field - t) / pitch, 0.0, 1.0))

    def state(t):  # the ink at level t, and whether it has the new counter
        ink = ink_of(at(t))
        return ink, ink_topology(ink, least_piece, least_hole).counters > got.counters

    lo, hi = 0.0, settings.join_depth
    ink_t, sealed = state(hi)
    if not sealed:
        return None
    ink0 = ink_of(ramp_values)
    was = ink0
    while hi - lo > pitch / 2:  # the sealing level, to half a pixel
        mid = (lo + hi) / 2
        ink, sealed = state(mid)
        if sealed:
            hi, ink_t = mid, ink
        else:
            lo, was = mid, ink
    paper, _ = _labels(~np.pad(ink_t, 1), False)  # the border's ring of paper: the outside
    outside = (paper == paper[0, 0])[1:-1, 1:-1]
    paper = paper[1:-1, 1:-1]
    before, _ = _labels(~np.pad(was, 1), False)
    outside_before = (before == before[0, 0])[1:-1, 1:-1]
    eight = np.ones((3, 3), bool)
    for k in np.unique(paper[(paper > 0) & ~outside]):
        hole = paper == k
        if hole.sum() < least_hole or not (hole & outside_before).any():
            continue  # a counter the glyph had
        # the saddle: where the new ink is nearest both the new counter and the outside (the outline's
        # closing may have filled the last of the gap as a block)
        new, near_hole, near_out = ink_t & ~was, hole, outside
        for _ in range(SADDLE_REACH):
            near_hole = ndimage.binary_dilation(near_hole, eight)
            near_out = ndimage.binary_dilation(near_out, eight)
            saddle = new & near_hole & near_out
            if saddle.any():
                break
        else:
            continue
        first = _descent(field, ink0, saddle, ink0, pitch, settings.join_depth, through_ink=False)
        if first is None:
            continue
        # the other side: the ink beyond the line from the new counter to the outside through the saddle
        s = np.argwhere(saddle).mean(axis=0)
        rows, cols = np.nonzero(ink0)
        h, o = (_nearest_pixels(mask, s, SIDE_PIXELS).mean(axis=0) for mask in (hole, outside))
        n = o - h
        side = lambda r, c: np.sign(n[0] * (c - s[1]) - n[1] * (r - s[0]))  # noqa: E731
        other = np.zeros_like(ink0)
        mine = side(*first[-1])
        keep = side(rows, cols) == -mine
        other[rows[keep], cols[keep]] = True
        second = _descent(field, ink0, saddle, other, pitch, settings.join_depth, through_ink=False)
        if second is None:
            continue
        return _stroke_on(np.concatenate([first[::-1], second]), ink0, settings, pitch)
    return None


def whole_ramp(field: np.ndarray, ramp, want: Topology, ink_of, least_piece: float, least_hole: float,
               settings: WholeSettings):
    """A glyph's ramp whose glyph has more pieces or fewer counters than ``want`` made whole where its
    ``field`` (field units, <= 0 inside, at the ramp's pixel centres and at the ramp's level:
    :func:`field_on`) shows the way (module doc): extra pieces joined to the others, the smallest first;
    missing counters sealed or opened, the highest hill first. ``ink_of(values) -> bool mask``: the ink as
    it will be outlined (closed and opened); pieces and holes under ``least_piece`` / ``least_hole`` pixels
    do not count. numpy, scipy and scikit-image only (the outline workers run it). Returns (ramp, pieces
    joined and gaps sealed, counters opened); the ramp as it came when nothing was done."""
    from scipy import ndimage

    values, pitch = ramp.values, ramp.pitch
    joined = opened = 0
    ink = ink_of(values)
    got = ink_topology(ink, least_piece, least_hole)
    while got.pieces > want.pieces and settings.join_depth > 0:
        pieces, _ = _labels(ink, True)
        sizes = np.bincount(pieces.ravel())
        sizes[0] = 0
        big = [int(k) for k in np.argsort(sizes)[::-1] if sizes[k] >= max(least_piece, 1)]
        for k in reversed(big[1:]):  # the smallest piece first, to the others
            stroke = _join_one(field, ink, np.where(np.isin(pieces, big), pieces, 0), k, settings, pitch)
            if stroke is None:
                continue
            trial = np.maximum(values, _stroke(*stroke, values.shape, pitch))
            trial_ink = ink_of(trial)
            after = ink_topology(trial_ink, least_piece, least_hole)
            if after.pieces < got.pieces and after.counters >= got.counters - 1:
                values, ink, got = trial, trial_ink, after
                joined += 1
                break
        else:
            break  # no piece can be joined
    while got.counters < want.counters and settings.join_depth > 0:  # a counter left open by a gap
        # the gap that closes last is sealed first; where a counter has more than one gap, the next
        # is sealed on what that gives, until the counter is there
        trial, trial_ink, seals, after = values, ink, 0, got
        while seals < MOST_SEALS:
            seal = _seal_one(field, trial, ink_of, got, least_piece, least_hole, settings, pitch)
            if seal is None:
                break
            trial = np.maximum(trial, _stroke(*seal, values.shape, pitch))
            trial_ink = ink_of(trial)
            seals += 1
            after = ink_topology(trial_ink, least_piece, least_hole)
            if after.counters > got.counters:
                break
        if not (after.counters > got.counters and after.pieces <= got.pieces):
            break
        values, ink, got = trial, trial_ink, after
        joined += seals
    spent = np.zeros(values.shape, bool)
    while got.counters < want.counters and settings.open_depth > 0:
        hill = _open_one(np.where(spent, -np.inf, field), ink, settings, least_hole)
        if hill is None:
            break
        region, top = hill
        spent |= ndimage.binary_dilation(region, iterations=3)
        near = ndimage.binary_dilation(region, iterations=2)
        trial = np.where(near, np.minimum(values, np.clip(0.5 - (field - top) / pitch, 0.0, 1.0)), values)
        trial_ink = ink_of(trial)
        after = ink_topology(trial_ink, least_piece, least_hole)
        if after.counters > got.counters and after.pieces <= got.pieces:
            values, ink, got = trial.astype(np.float32), trial_ink, after
            opened += 1
    if not (joined or opened):
        return ramp, 0, 0
    return type(ramp)(values.astype(np.float32), ramp.window, pitch, ramp.from_curves), joined, opened


__all__ = ["Topology", "WholeSettings", "field_on", "ink_topology", "recording_topology", "whole_ramp"]
