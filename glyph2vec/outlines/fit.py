"""A glyph's field becomes a font outline here (:func:`glyph_outline`, under the policy of
:mod:`glyph2vec.outlines.policy`; the value it makes: :mod:`glyph2vec.outlines.outline`), and the pool
that fits many glyphs in worker processes started safely on every platform (torch never enters a worker).

The field -> font-units mapping, with its single y-flip, is :meth:`Convention.field_to_font`; this
module only composes with it.
"""

from __future__ import annotations

import numpy as np
from fontTools.pens.recordingPen import RecordingPen

from ..errors import Glyph2vecError
from ..progress import Progress, SILENT
from ..shapes.convention import Convention, DEFAULT, glyph_metrics
from .outline import GlyphOutline, recording_bounds
from .policy import OutlineSettings


def side_bearings(char: str | None, convention: Convention = DEFAULT) -> tuple[float, float]:
    """(left, right) side bearings in font units for a character: the training fonts' medians
    (``char_metrics.json``, in cap heights) at the written cap height; the convention's default
    for characters it does not list."""
    m = glyph_metrics().get(char) if char else None
    if m is None or "lsb" not in m:
        return float(convention.side_bearing_units), float(convention.side_bearing_units)
    return m["lsb"] * convention.cap_height_units, m["rsb"] * convention.cap_height_units


def glyph_outline(params, convention: Convention = DEFAULT, settings: OutlineSettings = OutlineSettings(),
                  char: str | None = None) -> GlyphOutline:
    """Curve parameters (v, p, 6), a sampled field or their ramp (:class:`~glyph2vec.shapes.contours.Ramp`)
    -> fitted, overlap-free outline in font units.
    Settings left None take the source's defaults (:meth:`OutlineSettings.resolved`).

    The zero level of the field, on a grid laid over the ink (sub-pixel accurate, notches and
    spurs under ``clean_radius`` removed: :func:`glyph2vec.shapes.contours.clean_contours`), is mapped
    to font units by :meth:`Convention.field_to_font` (the y-flip), shifted so the ink starts at
    the left side bearing, fitted by least-squares cubics turned quadratic by cu2qu (corners kept sharp,
    on-curve points at the extrema: :func:`glyph2vec.outlines.bezier.fit_closed_spline`) and cleaned by
    skia-pathops (TrueType winding: outer contours clockwise). ``char`` spaces the glyph with
    that character's side bearings (:func:`side_bearings`).
    """
    import pathops

    from .bezier import FitSettings, fit_closed_spline, polygon_area
    from ..shapes.contours import Ramp, SampledField, clean_contours

    sampled = isinstance(params, SampledField) or (isinstance(params, Ramp) and not params.from_curves)
    settings = settings.resolved(from_curves=not sampled, pitch=params.pitch if sampled else None)
    s = convention.units_per_field
    polys = clean_contours(params, settings.pitch, settings.clean_radius / s, settings.spur_radius / s)
    a, _, _, d, _, f = convention.field_to_font()
    # half the tolerance for the fit, half left for the grid and the rounding to integer units
    fit = FitSettings(tolerance=settings.tolerance / 2, corner_angle=settings.corner_angle,
                      corner_span=settings.corner_span)
    font_polys = []
    for poly in polys:
        q = np.stack([a * poly[:, 0], d * poly[:, 1] + f], axis=1)
        area = polygon_area(q)  # counter-clockwise (> 0) outside, clockwise inside a hole
        if abs(area) >= settings.speck_area and (area > 0 or -area >= (settings.hole_area or 0.0)):
            font_polys.append(q)
    left, right = side_bearings(char, convention)
    if not font_polys:
        return GlyphOutline((), None, int(round(left + right)))
    x_shift = left - min(float(q[:, 0].min()) for q in font_polys)
    path = pathops.Path()
    pen = path.getPen()
    trim = 1.5 * max(settings.clean_radius, settings.spur_radius)
    for q in font_polys:
        fit_closed_spline(q + np.array([x_shift, 0.0]), pen, fit, trim=trim, smooth=settings.smooth)
    path = pathops.simplify(path, fix_winding=True, clockwise=True)
    rec = RecordingPen()
    path.draw(rec)
    bounds = recording_bounds(rec.value) if rec.value else None
    if bounds is None:
        return GlyphOutline((), None, int(round(left + right)))
    advance = int(round(bounds[2] + right))
    return GlyphOutline(tuple(rec.value), bounds, advance, x_shift)


# --------------------------------------------------------------------------- many glyphs


#: Fewer glyphs than this are fitted in this process (starting workers would cost more than it saves).
PARALLEL_MIN_GLYPHS = 8


def _outline_job(job: tuple) -> GlyphOutline:
    shape, settings, char = job
    return glyph_outline(shape, DEFAULT, settings, char)


def _warm() -> list[str]:
    """What a worker imports before its first glyph (the back end: numpy, scipy, scikit-image, fontTools)."""
    import pathops
    from scipy import ndimage

    from . import bezier
    from ..shapes import contours

    return [m.__name__ for m in (pathops, ndimage, bezier, contours)]


class OutlineWorkers:
    """Outline workers started ahead of the work, for ``jobs`` CPUs: ``jobs - 1`` spawned processes (this
    process fits its own share beside them). Spawned now, they import the back end while the caller
    imports torch and runs its model, so the fit does not wait for them. A context manager; with ``jobs``
    1 (or one CPU) there are none and the fit runs here."""

    def __init__(self, jobs: int | None = None):
        from ..parallel import process_pool, usable_cpus

        self.jobs = jobs or usable_cpus()
        self.pool = process_pool(self.jobs - 1) if self.jobs > 1 else None
        if self.pool is not None:
            for _ in range(self.jobs - 1):
                self.pool.submit(_warm)

    def __enter__(self) -> "OutlineWorkers":
        return self

    def __exit__(self, kind, exc, tb) -> None:
        from ..parallel import stop_pool

        if self.pool is None:
            return
        if kind is None:
            self.pool.shutdown(wait=True)
        else:  # an error or a stop from outside: the workers are ended now, not waited for
            stop_pool(self.pool)


def fit_glyphs(items: list, settings: OutlineSettings = OutlineSettings(), jobs: int | None = None,
             workers: OutlineWorkers | None = None, progress: Progress = SILENT) -> list:
    """[(P, a sampled field or a ramp, char or None)] -> outlines, fitted on ``jobs`` CPUs (default: the
    CPUs this process may use; 1: here alone), or with ``workers`` started ahead: the glyphs are shared
    out as the workers come free (:func:`_shared`). The outlines are the same as fitted one by one.

    Curve parameters become their ramps here (:func:`glyph2vec.shapes.contours.glyph_ramp`, the only
    step that needs torch), so the workers, started by :func:`glyph2vec.parallel.process_pool` (spawn,
    safe on every platform), import numpy, scipy and fontTools only."""

    from ..shapes.contours import Ramp, SampledField, glyph_ramp

    own = workers is None and len(items) >= PARALLEL_MIN_GLYPHS
    if own:
        workers = OutlineWorkers(min(jobs, len(items)) if jobs else None)
    if len(items) < PARALLEL_MIN_GLYPHS or workers is None or workers.pool is None:
        return _here(_outline_job, [(P, settings, c) for P, c in items], progress)
    pitch = settings.pitch

    def sent(item):
        P, c = item
        return P if isinstance(P, (SampledField, Ramp)) else glyph_ramp(np.asarray(P), pitch), settings, c

    try:
        return _shared(workers, _outline_job, items, progress, prepare=sent)
    finally:
        if own:
            workers.pool.shutdown(wait=True)


def map_shared(workers: OutlineWorkers | None, job, items: list) -> list:
    """``[job(item) for item in items]``, shared with the outline workers when there are any (``job`` a
    function of a module that does not import torch)."""
    if workers is None or workers.pool is None or len(items) < 2:
        return [job(i) for i in items]
    return _shared(workers, job, items)


def _here(job, items: list, progress: Progress = SILENT) -> list:
    out = []
    for item in items:
        out.append(job(item))
        progress.advance()
    return out


def _shared(workers: OutlineWorkers, job, items: list, progress: Progress = SILENT, prepare=None) -> list:
    """``[job(prepare(item)) for item in items]``, shared as the work goes: every item is queued for the
    workers, which take them from the front, while this process takes them from the back for as long as
    no worker has taken them (a queued item not yet started is withdrawn, ``Future.cancel``), so that
    neither side waits on the other for more than an item. Each of the workers' results is counted to
    ``progress`` as it is collected. ``prepare``: what a worker is sent for an item (default: the item)."""
    from concurrent.futures.process import BrokenProcessPool

    sent, futures = [], []
    try:
        for item in items:
            sent.append(prepare(item) if prepare is not None else item)
            futures.append(workers.pool.submit(job, sent[-1]))
        results: list = [None] * len(items)
        mine = [False] * len(items)
        for k in range(len(items) - 1, -1, -1):
            if not futures[k].cancel():  # a worker has it: the rest, in front of it, are theirs too
                break
            results[k], mine[k] = job(sent[k]), True
            progress.advance()
        for k, future in enumerate(futures):
            if not mine[k]:
                results[k] = future.result()
                progress.advance()
        return results
    except BrokenProcessPool:  # a worker was killed (out of memory, by the system): say so in one line
        raise Glyph2vecError("an outline worker process stopped before it finished (out of memory?); "
                             "nothing was written") from None
    except BaseException:  # Ctrl-C (the workers ignore it) or a worker's error: stop what has not started
        for future in futures:
            future.cancel()
        workers.pool.shutdown(wait=False, cancel_futures=True)
        raise
