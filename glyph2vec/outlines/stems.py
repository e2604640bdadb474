"""Generated glyphs' stems made one width by the level of their field, before they are fitted (the tidy
step's exact tool for a model's curves).

A model draws each glyph of a font on its own, and its stems come out a few percent apart (an ``H``
84 units, an ``E`` 90, an ``n`` 79). Moving a glyph's zero level to ``level`` thickens or thins the
whole glyph by the same amount everywhere, so its shape is kept and its stem meets the font's. The
stems are read from the field itself (:func:`glyph2vec.shapes.raster.left_runs`), on lines across the
stem letters' lower half, so a stem that is no straight line (a brush face, an italic) is evened too;
the straight ones are evened again on the outline by :func:`glyph2vec.outlines.tidy.even_stems`.
"""

from __future__ import annotations

import numpy as np

from ..shapes.convention import Convention, DEFAULT
from .policy import OutlineSettings, TidySettings

#: The letters whose left stem is read and evened, capitals and lowercase apart: the stem letters a
#: designer sets first (their left stem stands straight from the baseline up).
STEM_LETTERS = ("HEFILPBDRK", "lihnmrbkp")
#: The lines a stem is read on: this many, evenly from the first to the second share of the cap height
#: above the baseline (below a lowercase bowl's top and an arm's junction of most faces).
STEM_LINES = 16
STEM_SPAN = (0.15, 0.45)
#: The stem: this percentile of the widths read on the lines (a line through a junction reads wide),
#: read where at least half the lines cross a stem.
STEM_PERCENTILE = 25.0
#: Runs narrower than this (font units) are specks or seams, not stems.
STEM_LEAST = 16.0
#: Sampling pitch along a line, field units (about 0.6 font units).
STEM_PITCH = 2.0 / 2048


def glyph_stem(params, convention: Convention = DEFAULT) -> float | None:
    """The left stem of a glyph's curve parameters, font units: the :data:`STEM_PERCENTILE` of its
    first run's width along :data:`STEM_LINES` lines across :data:`STEM_SPAN` of the cap height."""
    from ..shapes.raster import left_runs

    s = convention.units_per_field
    ys = convention.baseline_y - convention.cap_height * np.linspace(*STEM_SPAN, STEM_LINES)
    runs = [w * s for w in left_runs(params, ys, STEM_PITCH, STEM_LEAST / s) if w is not None]
    if len(runs) < STEM_LINES // 2:
        return None
    return float(np.percentile(runs, STEM_PERCENTILE))


def stem_levels(items: list, settings: TidySettings, convention: Convention = DEFAULT) -> list[float]:
    """[(curve parameters, char)] of one font -> each glyph's level (font units; 0: as it is). Each
    group of :data:`STEM_LETTERS` with at least three stems read takes their median; a stem within
    ``settings.level_tolerance`` of it is brought to it (half the difference on each edge), one further
    off is the design's and kept."""
    levels = [0.0] * len(items)
    tol = settings.level_tolerance
    if not tol:
        return levels
    for letters in STEM_LETTERS:
        read = {k: glyph_stem(P, convention) for k, (P, c) in enumerate(items) if c is not None and c in letters}
        read = {k: w for k, w in read.items() if w is not None}
        if len(read) < 3:
            continue
        target = float(np.median(list(read.values())))
        for k, w in read.items():
            if abs(target - w) <= tol * target:
                levels[k] = (target - w) / 2
    return levels


def _topology(ramp, settings: OutlineSettings, convention: Convention):
    """Pieces and counters of a ramp as it will be outlined (:mod:`glyph2vec.outlines.mend`): closed and
    opened as :func:`glyph2vec.shapes.contours.clean_contours` does, specks and holes under the settings'
    areas not counted (a level that opens a seam inside the ink opens a crack the closing fills again)."""
    from .topology import ink_topology
    from .mend import ink_as_outlined, least_areas

    ink = ink_as_outlined(settings, ramp.pitch, convention)(ramp.values)
    return ink_topology(ink, *least_areas(settings, ramp.pitch, convention))


def levelled_ramp(params, level: float, settings: OutlineSettings, convention: Convention = DEFAULT):
    """(ramp, its level) of curve parameters at ``level`` font units (:func:`glyph2vec.shapes.raster.curve_ramp`),
    or at half of it, or at 0, the first that keeps the glyph's pieces and counters as they will be
    outlined (``settings``, resolved): thinning a glyph must not cut a hairline, thickening it must not
    close a counter."""
    from ..shapes.raster import curve_ramp

    pitch = settings.pitch
    plain = curve_ramp(params, pitch)
    if plain is None or level == 0.0:
        return plain, 0.0
    before = _topology(plain, settings, convention)
    for share in (1.0, 0.5):
        ramp = curve_ramp(params, pitch, share * level / convention.units_per_field)
        if ramp is not None and _topology(ramp, settings, convention) == before:
            return ramp, share * level
    return plain, 0.0
