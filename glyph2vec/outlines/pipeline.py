"""The outline pipeline: one font's glyphs, from a model's curves or a followed image to the outlines every
writer takes (fonts, UFOs, SVGs), in one chain under one :class:`~glyph2vec.outlines.policy.OutlineSettings`.

The chain:

1. **stems** (:mod:`glyph2vec.outlines.stems`): a model's stem letters brought to one stem width by the level
   their field is outlined at;
2. **fit** (:func:`glyph2vec.outlines.fit.fit_glyphs`, in the outline workers where started): each glyph's
   zero level traced, cleaned and fitted with quadratic splines (:func:`glyph2vec.outlines.fit.glyph_outline`);
3. **mend** (:mod:`glyph2vec.outlines.mend`): a glyph that came out in more pieces or with fewer counters than
   its letter has is made whole where its field shows the way, and fitted again;
4. **tidy** (:mod:`glyph2vec.outlines.tidy`): zones, straight lines and stems of the font put right;
5. **topology check**: a glyph the tidy step would break keeps its fitted outline.

The corners (:mod:`glyph2vec.outlines.corners`) are drawn after it by the style-transfer job. To change how
stems are evened, open :mod:`glyph2vec.outlines.stems`; how a glyph is traced and fitted,
:mod:`glyph2vec.outlines.fit`; what a tidy font looks like, :mod:`glyph2vec.outlines.tidy`.
"""

from __future__ import annotations

import numpy as np

from ..progress import Progress, SILENT
from ..shapes.convention import DEFAULT
from .fit import OutlineWorkers, fit_glyphs, map_shared
from .policy import OutlineSettings


def fit_outlines(params: dict, settings: OutlineSettings = OutlineSettings(), jobs: int | None = None,
                 workers: "OutlineWorkers | None" = None, progress: Progress = SILENT) -> dict:
    """{glyph key: P} -> {glyph key: outline} (:func:`fit_outline_list`; an alternate is spaced and tidied
    as its letter, a ligature as a glyph of no known letter)."""
    from ..charsets import key_char

    keys = list(params)
    return dict(zip(keys, fit_outline_list([(params[k], key_char(k)) for k in keys], settings, jobs, workers, progress=progress)))


def fit_outline_list(items: list, settings: OutlineSettings = OutlineSettings(), jobs: int | None = None,
                     workers: OutlineWorkers | None = None, one_font: bool = True,
                     progress: Progress = SILENT) -> list:
    """[(P, a sampled field or a ramp, char or None)] of one font -> its outlines: a model's stem letters
    brought to one stem by their fields' level (:mod:`glyph2vec.outlines.stems`), fitted
    (:func:`fit_glyphs`), then tidied as one font (:func:`glyph2vec.outlines.tidy.tidy_outlines`: zones,
    straight lines, stems, clean points) unless ``settings.tidy`` is None; ``one_font`` False: glyphs
    of no common font (the frames of a walk), each tidied alone. The one outline path of every
    writer: fonts, UFOs and SVGs. ``progress`` is told the glyphs fitted (:class:`glyph2vec.progress.Progress`)."""
    from ..shapes.contours import Ramp, SampledField

    tidy = settings.tidy
    if tidy is True:  # by source: a drawing's outline is put right by a few units only
        from .policy import TIDY_CURVES, followed_tidy

        followed = all(isinstance(P, SampledField) or (isinstance(P, Ramp) and not P.from_curves) for P, _ in items)
        # the followed fields' tolerances by their median pitch (a font's glyphs are followed alike)
        tidy = followed_tidy(float(np.median([P.pitch for P, _ in items]))) if followed and items else TIDY_CURVES
    progress.stage("outlines", len(items))
    if not tidy:
        return fit_glyphs(items, settings, jobs, workers, progress)
    curves = [k for k, (P, _) in enumerate(items) if P is not None and not isinstance(P, (SampledField, Ramp))]
    params = {k: items[k][0] for k in curves}
    levels = {}
    if tidy.level_tolerance and curves and one_font:  # a model's stems evened by their fields' level (outlines.stems)
        from .stems import levelled_ramp, stem_levels

        items, resolved = list(items), settings.resolved(from_curves=True)
        for k, level in zip(curves, stem_levels([items[k] for k in curves], tidy)):
            if level:
                ramp, levels[k] = levelled_ramp(items[k][0], level, resolved)
                items[k] = (ramp, items[k][1])
    fitted = fit_glyphs(items, settings, jobs, workers, progress)
    progress.stage("tidying")
    if curves and (tidy.join_depth or tidy.open_depth):
        fitted = _made_whole(fitted, items, params, levels, tidy, settings, workers)
    from .tidy import tidy_outlines

    if not one_font:
        tidied = [tidy_outlines([o], [c], tidy)[0] for o, (_, c) in zip(fitted, items)]
    else:
        tidied = tidy_outlines(fitted, [c for _, c in items], tidy)
    return _topology_kept(fitted, tidied, settings)


def _topology_kept(fitted: list, tidied: list, settings: OutlineSettings) -> list:
    """The tidied outlines, but a glyph's fitted one where tidying changed its pieces or counters (points
    moved onto a zone or an italic stem line can make a thin stroke's two sides cross: the tidy step
    puts a glyph right, it must not break it)."""
    from .topology import recording_topology
    from .mend import least_units

    least = least_units(settings)
    return [t if t is f or t.recording == f.recording
            or recording_topology(t.recording, *least) == recording_topology(f.recording, *least) else f
            for f, t in zip(fitted, tidied)]


def _made_whole(fitted: list, items: list, params: dict, levels: dict, tidy, settings: OutlineSettings,
                workers: "OutlineWorkers | None" = None) -> list:
    """The fitted outlines of a model's glyphs (``params``: item index -> curve parameters, ``levels``: the
    level each was outlined at) that came out in more pieces or with fewer counters than their letters
    have in most training fonts, made whole where their fields show the way and fitted again
    (:mod:`glyph2vec.outlines.mend`; shared with the outline workers when they are started); the others as
    they are. Counted on the outline itself, so only the few glyphs that need it pay for the field."""
    from ..charsets import key_char
    from ..shapes.contours import Ramp
    from ..shapes.raster import curve_ramp
    from .topology import field_on, recording_topology
    from .mend import least_units, letter_topology, whole_outline_job

    resolved = settings.resolved(from_curves=True)
    least = least_units(settings)
    jobs, where = [], []
    for k, P in params.items():
        c = items[k][1]
        letter = key_char(c) if c is not None else None  # an alternate is its letter
        want = letter_topology(letter) if letter is not None else None
        if want is None or not fitted[k].recording:  # no ink: nothing to make whole
            continue
        got = recording_topology(fitted[k].recording, *least)
        if got.pieces <= want.pieces and got.counters >= want.counters:
            continue
        ramp = items[k][0] if isinstance(items[k][0], Ramp) else curve_ramp(P, resolved.pitch)
        if ramp is None:
            continue
        field = field_on(P, ramp) - levels.get(k, 0.0) / DEFAULT.units_per_field
        jobs.append((field, ramp, letter, c, tidy, settings))
        where.append(k)
    done = map_shared(workers, whole_outline_job, jobs)
    fitted = list(fitted)
    for k, o in zip(where, done):
        if o is not None:
            fitted[k] = o
    return fitted
