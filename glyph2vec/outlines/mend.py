"""Whole letters: a model's glyph whose fitted outline has more pieces, or fewer counters, than its
letter has in most training fonts is made whole where its own field shows the way, and fitted again
(:func:`glyph2vec.outlines.pipeline.fit_outline_list`). An ``e`` whose bar the field
draws as a valley just short of zero gets that bar; an ``e`` whose eye the field leaves as a hill just
short of zero gets its eye; a gap or a filled bowl the field does not show stays as drawn
(:func:`glyph2vec.outlines.topology.whole_ramp`). An outline face's solid letters are made whole before
each is drawn as its contour (:func:`whole_curve_ramp`).

The letters' topology is counted on the training fonts' outlines (``char_metrics.json`` key
``topology``, written by ``tools/topology_prior.py``): a letter is held to a count of pieces, or of
counters, only where at least :data:`PRIOR_SHARE` of those fonts agree (an ``i`` in at most two pieces,
a ``g`` with at least one counter; a ``4`` with or without its counter is the design's).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ..shapes.convention import Convention, DEFAULT
from .policy import OutlineSettings, TidySettings

#: A letter is held to its pieces (at most) or its counters (at least) where this share of the
#: training fonts agree.
PRIOR_SHARE = 0.85


def _bound(counts: dict, at_most: bool) -> int:
    """The least count (``at_most``) or the greatest one that :data:`PRIOR_SHARE` of the fonts keep to."""
    total = sum(counts.values())
    run = 0
    for n in sorted((int(k) for k in counts), reverse=not at_most):
        run += counts[str(n)]
        if run >= PRIOR_SHARE * total:
            return n
    return n


@lru_cache(maxsize=None)
def letter_topology(char: str):
    """The pieces a letter has at most and the counters it has at least in :data:`PRIOR_SHARE` of the
    training fonts (:class:`~glyph2vec.outlines.topology.Topology`), or None for a character not counted."""
    from ..shapes.convention import char_metrics_document
    from .topology import Topology

    counts = char_metrics_document().get("topology", {}).get(char)
    if counts is None:
        return None
    return Topology(_bound(counts["pieces"], True), _bound(counts["counters"], False))


def ink_as_outlined(settings: OutlineSettings, pitch: float, convention: Convention = DEFAULT):
    """``values -> bool mask``: a ramp's ink as it will be outlined, closed and opened as
    :func:`glyph2vec.shapes.contours.clean_contours` does (``settings`` resolved)."""
    from ..shapes.contours import close_open

    px = convention.units_per_field * pitch  # font units a pixel
    close, open_ = settings.clean_radius / px, settings.spur_radius / px
    pad = 2 + int(np.ceil(max(close, open_)))

    def ink_of(values: np.ndarray) -> np.ndarray:
        return (close_open(np.pad(values, pad), close, open_) > 0.5)[pad:-pad, pad:-pad]

    return ink_of


def least_units(settings: OutlineSettings) -> tuple[float, float]:
    """(least piece, least counter) in square font units: what a model's outline keeps."""
    resolved = settings.resolved(from_curves=True)
    return resolved.speck_area, resolved.hole_area or resolved.speck_area


def least_areas(settings: OutlineSettings, pitch: float, convention: Convention = DEFAULT) -> tuple[float, float]:
    """(least piece, least counter) in pixels of ``pitch``: what the outline keeps (``settings`` resolved)."""
    px = convention.units_per_field * pitch
    return settings.speck_area / px ** 2, (settings.hole_area or settings.speck_area) / px ** 2


def _whole_settings(tidy: TidySettings, convention: Convention):
    from .topology import WholeSettings

    s = convention.units_per_field
    return WholeSettings(join_depth=tidy.join_depth / s, open_depth=tidy.open_depth / s,
                         least_width=tidy.join_width / s, counter_depth=tidy.open_width / s)


def made_whole(field: np.ndarray, ramp, char: str | None, tidy: TidySettings, settings: OutlineSettings,
               convention: Convention = DEFAULT):
    """A model's glyph (its ramp and its field at the ramp's pixel centres and level,
    :func:`glyph2vec.outlines.topology.field_on`) made whole towards its letter's topology
    (:func:`letter_topology`; ``settings`` resolved): (the ramp, pieces joined, counters opened).
    numpy only: the outline workers run it."""
    from .topology import whole_ramp

    want = letter_topology(char) if char else None
    if ramp is None or want is None or not (tidy.join_depth or tidy.open_depth):
        return ramp, 0, 0
    least_piece, least_hole = least_areas(settings, ramp.pitch, convention)
    return whole_ramp(field, ramp, want, ink_as_outlined(settings, ramp.pitch, convention), least_piece,
                      least_hole, _whole_settings(tidy, convention))


def whole_outline_job(job: tuple):
    """An outline worker's share of the whole-letters step: (field, ramp, letter, key, tidy, settings) ->
    the glyph's outline made whole, or None when nothing could be done."""
    from .fit import glyph_outline

    field, ramp, letter, key, tidy, settings = job
    ramp, joined, opened = made_whole(field, ramp, letter, tidy, settings.resolved(from_curves=True))
    return glyph_outline(ramp, DEFAULT, settings, key) if joined or opened else None


def whole_curve_ramp(params, char: str | None, settings: OutlineSettings, convention: Convention = DEFAULT):
    """A model's glyph as its ramp on the settings' grid (:func:`glyph2vec.shapes.raster.curve_ramp`),
    made whole towards its letter's topology (:func:`made_whole`) unless the settings tidy nothing:
    what an outline face's glyph is drawn from (its contour, :func:`glyph2vec.shapes.raster.contour_ramp`)."""
    from ..charsets import key_char
    from ..shapes.raster import curve_ramp
    from .topology import field_on
    from .policy import TIDY_CURVES

    resolved = settings.resolved(from_curves=True)
    ramp = curve_ramp(params, resolved.pitch)
    tidy = TIDY_CURVES if settings.tidy is True else settings.tidy  # a model's curves by source
    letter = key_char(char) if char is not None else None
    if not tidy or ramp is None or letter is None or letter_topology(letter) is None:
        return ramp
    return made_whole(field_on(params, ramp), ramp, letter, tidy, resolved, convention)[0]
