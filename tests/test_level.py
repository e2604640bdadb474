"""A model's glyphs brought to one stem by their field's level (glyph2vec.outlines.stems), on analytic curve
parameters: boxes whose widths are known exactly."""

import pytest

from glyph2vec.outlines.stems import glyph_stem, levelled_ramp, stem_levels
from glyph2vec.outlines.pipeline import fit_outline_list
from glyph2vec.outlines.policy import OutlineSettings, TIDY_CURVES
from glyph2vec.shapes.convention import DEFAULT
from glyph2vec.shapes.raster import curve_ramp, left_runs

from boxes import box_glyph, field_y

S = DEFAULT.units_per_field  # font units a field unit
_y = field_y
glyph = box_glyph


def stem(width):
    return glyph((0, width, 0, 700))


def test_the_left_run_of_a_box_is_its_width_and_a_level_moves_each_edge_by_it():
    got = left_runs(stem(100), [_y(200), _y(800)], 2.0 / 2048)
    assert got[0] * S == pytest.approx(100, abs=0.05) and got[1] is None
    assert glyph_stem(stem(100)) == pytest.approx(100, abs=0.05)
    # a thin box before the stem is passed over when narrower than the least run asked for
    two = glyph((0, 10, 0, 700), (30, 130, 0, 700))
    assert left_runs(two, [_y(200)], 2.0 / 2048, 16 / S)[0] * S == pytest.approx(100, abs=0.05)
    for level in (6.0, -6.0):
        ramp = curve_ramp(stem(100), 2.0 / 512, level / S)
        row = ramp.values[int((_y(200) - ramp.window[1]) / ramp.pitch)]
        assert row.sum() * ramp.pitch * S == pytest.approx(100 + 2 * level, abs=0.5)


def test_stems_a_little_apart_are_levelled_to_their_median_and_one_far_off_is_kept():
    widths = {"H": 100, "E": 104, "F": 96, "I": 100, "L": 130, "O": 90, "n": 80, "h": 84, "l": 82}
    items = [(stem(w), c) for c, w in widths.items()]
    levels = dict(zip(widths, stem_levels(items, TIDY_CURVES)))
    assert levels == pytest.approx({"H": 0, "E": -2, "F": 2, "I": 0, "L": 0, "O": 0, "n": 1, "h": -1, "l": 0},
                                   abs=0.05)
    off = stem_levels(items, TIDY_CURVES.__class__(level_tolerance=0.0))
    assert off == [0.0] * len(items)


def test_the_font_is_written_with_one_stem_and_no_tidy_keeps_them_as_drawn():
    widths = {"H": 100, "E": 104, "F": 96, "I": 100, "K": 100}
    items = [(stem(w), c) for c, w in widths.items()]
    tidied = fit_outline_list(items, OutlineSettings(), jobs=1)
    assert [o.bounds[2] - o.bounds[0] for o in tidied] == pytest.approx([100] * 5, abs=1)
    plain = fit_outline_list(items, OutlineSettings(tidy=None), jobs=1)
    assert [o.bounds[2] - o.bounds[0] for o in plain] == pytest.approx(list(widths.values()), abs=1)


def test_a_level_that_would_cut_a_hairline_is_halved():
    # two stems joined by a 30-unit bar: thinning each edge by 10 leaves a 10-unit bar, which the outline's
    # opening (spurs under 16 units) removes: two pieces, so half the level is taken (a 20-unit bar)
    hairline = glyph((0, 100, 0, 700), (100, 300, 300, 330), (300, 400, 0, 700))
    settings = OutlineSettings().resolved(from_curves=True)
    ramp, level = levelled_ramp(hairline, -10.0, settings)
    assert level == -5.0
    row = ramp.values[int((_y(200) - ramp.window[1]) / ramp.pitch)]
    first = row[: int(round(200 / S / ramp.pitch))]
    assert first.sum() * ramp.pitch * S == pytest.approx(90, abs=0.5)
    # thickening that keeps the pieces and counters is taken whole
    ramp, level = levelled_ramp(stem(100), 10.0, settings)
    assert level == 10.0
    row = ramp.values[int((_y(200) - ramp.window[1]) / ramp.pitch)]
    assert row.sum() * ramp.pitch * S == pytest.approx(120, abs=0.5)
