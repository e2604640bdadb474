"""Whole letters (glyph2vec.outlines.topology, glyph2vec.outlines.mend) on analytic curve parameters: a
stroke broken where its field runs as a valley just short of zero is joined, a gap the field does not
bridge is kept, a counter left open by such a valley is sealed, a filled counter whose field rises to
a hill just short of zero is opened; the letters' own topology (an i in two pieces) is kept."""

import pytest
from fontTools.pens.recordingPen import RecordingPen

from glyph2vec.outlines.pipeline import fit_outline_list
from glyph2vec.outlines.policy import OutlineSettings, TIDY_CURVES
from glyph2vec.outlines.mend import letter_topology
from glyph2vec.shapes.convention import DEFAULT
from glyph2vec.outlines.topology import Topology, recording_topology

from boxes import box_glyph

S = DEFAULT.units_per_field  # font units a field unit
glyph = box_glyph


def topology_of(params, char, whole=True):
    from dataclasses import replace

    tidy = TIDY_CURVES if whole else replace(TIDY_CURVES, join_depth=0.0, open_depth=0.0)
    out = fit_outline_list([(params, char)], OutlineSettings(tidy=tidy), jobs=1, one_font=False)[0]
    return recording_topology(out.recording, 100, 1000)


# a stem cut at 300-340 units by a 40-unit gap; in the gap, a 20-unit hairline whose field is lifted
STEM = [(0, 100, 0, 300), (0, 100, 340, 700)]


def test_a_stroke_broken_on_a_shallow_valley_is_joined():
    valley = glyph(*STEM, (40, 60, 290, 350, 15))  # its floor 5 units above zero
    assert topology_of(valley, "l", whole=False) == Topology(2, 0)
    assert topology_of(valley, "l") == Topology(1, 0)


def test_a_gap_the_field_does_not_bridge_stays():
    # a 100-unit gap: its middle 50 units from either piece, beyond the join depth (29)
    far = [(0, 100, 0, 300), (0, 100, 400, 700)]
    assert topology_of(glyph(*far), "l") == Topology(2, 0)
    deep = glyph(*far, (40, 60, 290, 410, 45))  # a valley 35 units above zero
    assert topology_of(deep, "l") == Topology(2, 0)
    assert topology_of(glyph(*far, (40, 60, 290, 410, 20)), "l") == Topology(1, 0)  # 10 above: joined


def test_a_letter_in_two_pieces_keeps_them():
    valley = glyph(*STEM, (40, 60, 290, 350, 15))
    assert letter_topology("i").pieces == 2
    assert topology_of(valley, "i") == Topology(2, 0)


def _ring(gap_lift=None, gap=40):
    """An o of four bars (100 units wide) round a 300-unit counter; with ``gap_lift`` the top bar is cut
    by a ``gap`` that a lifted bar of the field spans."""
    bars = [(0, 100, 0, 500), (400, 500, 0, 500), (0, 500, 0, 100)]
    if gap_lift is None:
        return bars + [(0, 500, 400, 500)]
    a, b = 250 - gap / 2, 250 + gap / 2
    return bars + [(0, a, 400, 500), (b, 500, 400, 500), (a - 10, b + 10, 430, 470, gap_lift)]


def test_a_counter_left_open_by_a_valley_is_sealed():
    sealed = glyph(*_ring(gap_lift=25))  # a 40-unit high bar lifted 25: its floor 5 above zero
    assert topology_of(sealed, "o", whole=False) == Topology(1, 0)
    assert topology_of(sealed, "o") == Topology(1, 1)
    # a 100-unit gap (its middle 50 units from the bar) and a valley 50 above zero: a c it stays
    assert topology_of(glyph(*_ring(gap_lift=70, gap=100)), "o") == Topology(1, 0)


def test_a_filled_counter_whose_field_rises_near_zero_is_opened():
    # the counter filled by two boxes that overlap by 6 units: their seam is a ridge of the field 3 units
    # under zero
    filled = glyph(*_ring(), (60, 253, 60, 440), (247, 440, 60, 440))
    assert topology_of(filled, "o", whole=False) == Topology(1, 0)
    assert topology_of(filled, "o") == Topology(1, 1)
    # filled deep (a 40-unit overlap: the ridge 20 under zero, and opening it would leave a slit under the
    # outline's least counter) and a letter without counters are left
    assert topology_of(glyph(*_ring(), (60, 270, 60, 440), (230, 440, 60, 440)), "o") == Topology(1, 0)
    assert letter_topology("l").counters == 0


def test_topology_counts_overlaps_as_one_piece_and_skips_pinholes():
    pen = RecordingPen()
    for x0, y0, x1, y1 in ((0, 0, 100, 700), (0, 300, 400, 400)):  # an overlapping cross: one piece
        pen.moveTo((x0, y0)), pen.lineTo((x0, y1)), pen.lineTo((x1, y1)), pen.lineTo((x1, y0)), pen.closePath()
    pen.moveTo((500, 0)), pen.lineTo((500, 700)), pen.lineTo((900, 700)), pen.lineTo((900, 0)), pen.closePath()
    for x0, x1 in ((600, 800), (850, 860)):  # a counter and a 10x10 pinhole, wound the other way
        pen.moveTo((x0, 100)), pen.lineTo((x1, 100)), pen.lineTo((x1, 100 + (x1 - x0))), pen.lineTo((x0, 100 + (x1 - x0))), pen.closePath()
    assert recording_topology(pen.value) == Topology(2, 2)
    assert recording_topology(pen.value, 100, 1000) == Topology(2, 1)


@pytest.mark.parametrize("char, pieces, counters", [("e", 1, 1), ("o", 1, 1), ("B", 1, 2), ("i", 2, 0), ("4", 1, 0)])
def test_the_letters_topology_is_the_training_fonts(char, pieces, counters):
    assert letter_topology(char) == Topology(pieces, counters)


def test_a_model_font_already_whole_is_written_as_without_the_step():
    # the shipped model's glyphs of tests/data/generated.json are whole: the step leaves every one alone
    from pathlib import Path

    from glyph2vec.shapes.curves import load_curves

    glyphs = load_curves(Path(__file__).parent / "data" / "generated.json").glyphs
    items = [(P, c) for c, P in glyphs.items()]
    # and one broken glyph beside them, so that the step is seen to run in the same call: only it changes
    items.append((glyph(*STEM, (40, 60, 290, 350, 15)), "l"))
    with_step, without = topology_outlines(items, True), topology_outlines(items, False)
    for (_, c), a, b in zip(items[:-1], with_step, without):
        assert a.recording == b.recording, c
    assert recording_topology(without[-1].recording, 100, 1000) == Topology(2, 0)
    assert recording_topology(with_step[-1].recording, 100, 1000) == Topology(1, 0)


def topology_outlines(items, whole):
    from dataclasses import replace

    tidy = TIDY_CURVES if whole else replace(TIDY_CURVES, join_depth=0.0, open_depth=0.0)
    return fit_outline_list(items, OutlineSettings(tidy=tidy), jobs=1)


def test_a_fonts_topologies_are_read_glyph_by_glyph(box_font_factory):
    from glyph2vec.learning.evaluate import font_topologies

    path, _ = box_font_factory(chars="HIO")
    got = font_topologies(str(path), "HIOx")
    assert got == {c: Topology(1, 0) for c in "HIO"}  # boxes, and no x in the font


def test_an_outline_faces_letter_is_made_whole_before_its_contour_is_drawn():
    # an outline face draws each solid letter as its contour: a broken l would give two rings
    from glyph2vec.outlines.mend import ink_as_outlined, whole_curve_ramp
    from glyph2vec.shapes.raster import contour_ramp
    from glyph2vec.outlines.topology import ink_topology

    settings = OutlineSettings()
    resolved = settings.resolved(from_curves=True)
    valley = glyph(*STEM, (40, 60, 290, 350, 15))
    pitch = 2.0 / resolved.resolution
    ink_of = ink_as_outlined(resolved, pitch)
    rings = [contour_ramp(valley, pitch, 20 / S, ramp=r) for r in (None, whole_curve_ramp(valley, "l", settings))]
    # (the joining stroke is narrower than two lines: drawn solid, it parts the l's inside in two)
    assert [ink_topology(ink_of(r.values)).pieces for r in rings] == [2, 1]
    untidied = whole_curve_ramp(valley, "l", OutlineSettings(tidy=None))  # --no-tidy: the letter as drawn
    assert ink_topology(ink_of(untidied.values)).pieces == 2


@pytest.mark.parametrize("gap, rings", [(30, 1), (100, 2)])
def test_an_outline_faces_hole_too_narrow_to_draw_round_is_filled(gap, rings):
    # a slab with a slit: a slit narrower than two lines (inscribed radius 15 < the line's 20) would be drawn
    # as a blob or a ring round a pinhole, a piece of its own; a counter 100 wide is drawn round as it is
    from glyph2vec.outlines.mend import ink_as_outlined
    from glyph2vec.shapes.raster import contour_ramp
    from glyph2vec.outlines.topology import ink_topology

    resolved = OutlineSettings().resolved(from_curves=True)
    pitch = 2.0 / resolved.resolution
    x = 150 + gap / 2
    slab = glyph((0, 150 - gap / 2, 0, 700), (x, 400, 0, 700), (0, 400, 0, 100), (0, 400, 600, 700))
    got = ink_topology(ink_as_outlined(resolved, pitch)(contour_ramp(slab, pitch, 20 / S).values))
    assert got == Topology(rings, rings)


def test_evaluate_topology_scores_a_font_glyph_by_glyph(box_font_factory, tmp_path):
    # a font of boxes (every glyph one piece, no counter) through `evaluate topology`: the JSON names the
    # letters whose true glyphs are off their letters' usual topology (the boxes of letters with counters)
    import json

    from click.testing import CliRunner

    from glyph2vec.cli import main
    from glyph2vec.models.checkpoint import read_blob
    from glyph2vec.models.config import ALNUM
    from glyph2vec.models.inference import default_transfer_checkpoint

    chars = read_blob(default_transfer_checkpoint())["config"]["chars"]  # the shipped model's characters
    (tmp_path / "fonts").mkdir()
    box_font_factory("fonts/boxes.ttf", chars=chars)
    data, out = tmp_path / "d.npz", tmp_path / "t.json"
    r = CliRunner().invoke(main, ["dataset", "build", str(tmp_path / "fonts"), "--chars", chars, "--jobs", "1",
                                  "-o", str(data)])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(main, ["evaluate", "topology", "--data", str(data), "--fonts", "1", "--json", str(out)])
    assert r.exit_code == 0, r.output
    row = json.loads(out.read_text())["rows"][0]
    assert row["font"] == "boxes.ttf" and row["glyphs"] == len(chars) and len(row["reference"]) == 1
    # boxes where most fonts have a counter (o, B, 8 ...) are off; a box i (at most two pieces) is not
    assert {"o", "B", "8", "e"} <= set(row["true_off_letter"]) and "i" not in row["true_off_letter"]
    # a glyph is broken only when it has more pieces than the box, closed never (a box has no counter)
    assert row["written"]["closed"] == "" and set(row["written"]["broken"]) <= set(chars)
