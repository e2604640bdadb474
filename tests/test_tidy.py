"""The tidy step (glyph2vec.outlines.tidy): what a designer fixes first is fixed, what a design means is kept.
Glyphs are drawn here as a fitter's outlines are (pathops, TrueType orientation), a few units off."""

import math
from pathlib import Path

import numpy as np
import pathops
import pytest
from fontTools.pens.cu2quPen import Cu2QuPen
from fontTools.pens.recordingPen import RecordingPen
from fontTools.ttLib import TTFont

from glyph2vec.outlines.outline import GlyphOutline
from glyph2vec.outlines.policy import TidySettings
from glyph2vec.outlines.tidy import contours_of, font_structure, lean_of, measure_zones, stems_of, tidy_outlines
from glyph2vec.fonts.write import write_outlines

from conftest import assert_valid_font


def _outline(polys=(), ellipses=()) -> GlyphOutline:
    """A glyph: the union of polygons [(x, y), ...] and ellipses (cx, cy, rx, ry, inner rx, inner ry),
    as a fitter's outline (overlaps removed, outer contours clockwise)."""
    path = pathops.Path()
    pen = path.getPen()
    for poly in polys:
        pen.moveTo(poly[0])
        for p in poly[1:]:
            pen.lineTo(p)
        pen.closePath()
    for cx, cy, rx, ry, irx, iry in ellipses:
        _ellipse(pen, cx, cy, rx, ry, False)
        if irx:
            _ellipse(pen, cx, cy, irx, iry, True)  # the counter, the other way round
    path = pathops.simplify(path, fix_winding=True, clockwise=True)
    rec = RecordingPen()
    path.draw(Cu2QuPen(rec, max_err=0.5, reverse_direction=False))  # quadratic, as the fitter's
    bp = path.bounds
    return GlyphOutline(tuple(rec.value), bp, int(bp[2] + 60))


def _ellipse(pen, cx, cy, a, b, reverse):
    """An ellipse as four cubics (a quarter each), counter-clockwise, or clockwise when ``reverse``."""
    k = 0.5523
    quarters = [((cx + a, cy), (cx + a, cy + k * b), (cx + k * a, cy + b), (cx, cy + b)),
                ((cx, cy + b), (cx - k * a, cy + b), (cx - a, cy + k * b), (cx - a, cy)),
                ((cx - a, cy), (cx - a, cy - k * b), (cx - k * a, cy - b), (cx, cy - b)),
                ((cx, cy - b), (cx + k * a, cy - b), (cx + a, cy - k * b), (cx + a, cy))]
    if reverse:
        quarters = [tuple(reversed(q)) for q in reversed(quarters)]
    pen.moveTo(quarters[0][0])
    for q in quarters:
        pen.curveTo(*q[1:])
    pen.closePath()


def _box(x0, y0, x1, y1, slope_deg=0.0, lean_deg=0.0):
    """A rectangle whose top and bottom slope by ``slope_deg`` and whose sides lean by ``lean_deg``."""
    t, u = math.tan(math.radians(slope_deg)), math.tan(math.radians(lean_deg))
    pts = [(x0, y0), (x0, y1), (x1, y1), (x1, y0)]
    return [(x + (y - y0) * u, y + (x - x0) * t) for x, y in pts]


def _flat_letters(dy=None, shear=0.0):
    """Stem letters standing a few units off the baseline and cap height (``dy``: {char: shift}),
    sheared by ``shear`` degrees for an italic."""
    dy = dy or {}
    out = {}
    for k, c in enumerate("EFIKLMNTZ"):
        d = dy.get(c, (-1) ** k * (k % 4 + 1))  # within 4 units of the lines
        out[c] = _outline([_box(60, d, 150, 700 + d, lean_deg=shear), _box(60 + 700 * math.tan(math.radians(shear)),
                                                                          620 + d, 420 + 700 * math.tan(math.radians(shear)),
                                                                          700 + d)])
    return out


def _points(o: GlyphOutline):
    return [p for c in contours_of(o.recording) for p in c]


def _lines(o: GlyphOutline):
    out = []
    for c in contours_of(o.recording):
        for i in range(len(c)):
            p, q = c[i], c[(i + 1) % len(c)]
            if p[2] == q[2] == "on":
                out.append(((p[0], p[1]), (q[0], q[1])))
    return out


def _tidy(glyphs: dict, settings=TidySettings()) -> dict:
    chars = list(glyphs)
    return dict(zip(chars, tidy_outlines([glyphs[c] for c in chars], chars, settings)))


def test_an_h_with_a_sloping_bar_and_a_leaning_stem_comes_out_level_upright_and_on_its_lines():
    glyphs = _flat_letters()
    glyphs["H"] = _outline([_box(60, 3, 150, 706, lean_deg=1.0), _box(400, -2, 490, 697),
                            _box(100, 320, 440, 400, slope_deg=1.0)])
    out = _tidy(glyphs)["H"]
    for (x0, y0), (x1, y1) in _lines(out):
        assert x0 == x1 or y0 == y1, ((x0, y0), (x1, y1))  # every line level or upright
    ys = [p[1] for p in _points(out)]
    assert min(ys) == 0 and max(ys) == 700
    assert all(float(v).is_integer() for p in _points(out) for v in p[:2])
    bar = sorted({p[1] for p in _points(out) if 250 < p[1] < 450})
    assert len(bar) == 2  # the bar's top and bottom, each one line


def test_an_italic_keeps_its_angle_and_the_font_says_it(tmp_path):
    glyphs = _flat_letters(shear=12.0)
    assert lean_of({c: contours_of(o.recording) for c, o in glyphs.items()}) == 12.0
    out = _tidy(glyphs)
    for o in out.values():
        for (x0, y0), (x1, y1) in _lines(o):
            if abs(y1 - y0) > 300:  # the stems: still at 12 degrees, not made upright
                assert math.degrees(math.atan((x1 - x0) / (y1 - y0))) == pytest.approx(12.0, abs=0.2)
    path = tmp_path / "italic.ttf"
    write_outlines(out, path, "ttf")
    f = TTFont(str(path))
    assert f["post"].italicAngle == -12.0
    assert f["hhea"].caretSlopeRun / f["hhea"].caretSlopeRise == pytest.approx(math.tan(math.radians(12)), abs=1e-3)
    assert_valid_font(path)


def test_a_bouncing_hand_keeps_its_bounce():
    rng = np.random.default_rng(3)
    bounce = {c: float(rng.uniform(-40, 40)) for c in "EFIKLMNTZ"}
    glyphs = _flat_letters(bounce)
    out = _tidy(glyphs)
    for c, o in out.items():
        assert min(p[1] for p in _points(o)) == pytest.approx(bounce[c], abs=0.5), c


def test_round_letters_overshoot_to_one_value_per_zone():
    glyphs = _flat_letters()
    for c, below, above in (("O", -11, 713), ("C", -8, 709), ("G", -10, 711), ("S", -9, 710)):
        glyphs[c] = _outline(ellipses=[(300, (above + below) / 2, 250, (above - below) / 2, 160, (above - below) / 2 - 80)])
    for c, below, above in (("o", -9, 509), ("e", -7, 506), ("s", -10, 510), ("c", -8, 508)):
        glyphs[c] = _outline(ellipses=[(250, (above + below) / 2, 200, (above - below) / 2, 120, (above - below) / 2 - 80)])
    glyphs["x"] = _outline([_box(40, 2, 420, 503)])
    out = _tidy(glyphs)
    bottoms = {c: min(p[1] for p in _points(out[c])) for c in "OCGSoesc"}
    tops = {c: max(p[1] for p in _points(out[c])) for c in "OCGSoesc"}
    assert len(set(bottoms.values())) == 1 and -11 <= bottoms["O"] <= -8
    assert len({tops[c] for c in "OCGS"}) == 1 and len({tops[c] for c in "oesc"}) == 1
    zones = {z.name: z for z in measure_zones({c: contours_of(o.recording) for c, o in out.items()})}
    assert zones["baseline"].flat == 0 and zones["baseline"].overshoot == bottoms["O"]
    assert zones["cap"].overshoot == tops["O"] and zones["x"].overshoot == tops["o"]


def test_a_stem_a_little_off_its_cluster_is_evened_and_one_far_off_is_kept():
    widths = {"E": 100, "F": 100, "I": 100, "K": 100, "L": 103, "T": 120}
    glyphs = {c: _outline([_box(60, 0, 60 + w, 700)]) for c, w in widths.items()}
    out = _tidy(glyphs)
    got = {c: [round(w) for w, *_ in stems_of(contours_of(o.recording), "v")] for c, o in out.items()}
    assert got == {"E": [100], "F": [100], "I": [100], "K": [100], "L": [100], "T": [120]}


def test_the_otf_carries_the_measured_zones_and_stems_and_the_hinted_ttf_passes_ots(tmp_path):
    glyphs = _flat_letters()
    glyphs["O"] = _outline(ellipses=[(300, 350, 250, 361, 160, 280)])
    glyphs["C"] = _outline(ellipses=[(300, 351, 250, 360, 160, 280)])
    glyphs["x"] = _outline([_box(40, 0, 420, 500)])
    glyphs["o"] = _outline(ellipses=[(250, 250, 200, 258, 120, 180)])
    out = _tidy(glyphs)
    structure = font_structure(out)
    write_outlines(out, tmp_path / "f.otf", "otf")
    private = TTFont(str(tmp_path / "f.otf"))["CFF "].cff.topDictIndex[0].Private
    expected = sorted(tuple(sorted((z.flat, z.overshoot if z.overshoot is not None else z.flat)))
                      for z in structure.zones if z.name != "descender")
    assert [tuple(private.BlueValues[i:i + 2]) for i in range(0, len(private.BlueValues), 2)] == expected
    assert (0, 0) not in expected and expected[0][1] == 0 and expected[0][0] < 0  # the baseline and its overshoot
    assert private.StdVW == structure.std_vw == 90
    write_outlines(out, tmp_path / "f.ufo", "ufo")  # the source a designer opens shows the same zones
    import ufoLib2

    info = ufoLib2.Font.open(tmp_path / "f.ufo").info
    assert info.postscriptBlueValues == list(private.BlueValues) and info.postscriptStemSnapV == [90]
    write_outlines(out, tmp_path / "f.ttf", "ttf")
    assert "fpgm" in TTFont(str(tmp_path / "f.ttf"))
    assert_valid_font(tmp_path / "f.ttf")
    write_outlines(out, tmp_path / "plain.ttf", "ttf", hint=False)
    assert "fpgm" not in TTFont(str(tmp_path / "plain.ttf"))
    assert_valid_font(tmp_path / "plain.ttf")


def test_no_tidy_writes_the_outlines_as_fitted_and_no_hint_leaves_the_hints_out(tmp_path):
    from click.testing import CliRunner

    from glyph2vec.cli import main

    shapes = str(Path(__file__).parent.parent / "examples" / "shapes.json")
    for name, extra in (("tidy", []), ("fitted", ["--no-tidy", "--no-hint"])):
        r = CliRunner().invoke(main, ["export", shapes, "-o", str(tmp_path / f"{name}.ttf"), *extra])
        assert r.exit_code == 0, r.output
        assert_valid_font(tmp_path / f"{name}.ttf")
    tidy, fitted = TTFont(str(tmp_path / "tidy.ttf")), TTFont(str(tmp_path / "fitted.ttf"))
    assert "fpgm" in tidy and "fpgm" not in fitted
    glyph = tidy.getBestCmap()[ord("O")]
    coords = tidy["glyf"][glyph].getCoordinates(tidy["glyf"])
    assert list(coords[0]) != list(fitted["glyf"][glyph].getCoordinates(fitted["glyf"])[0])


def test_a_coarse_follow_is_tidied_within_its_own_pixel_and_a_fine_one_within_a_few_units():
    from glyph2vec.outlines.policy import (FOLLOWED_PITCH,
        TIDY_COARSE,
        TIDY_FOLLOWED,
        TIDY_FOLLOWED_PITCH,
        followed_tidy)

    assert followed_tidy(FOLLOWED_PITCH) == TIDY_COARSE and followed_tidy(TIDY_FOLLOWED_PITCH / 2) == TIDY_FOLLOWED
    half = followed_tidy((FOLLOWED_PITCH + TIDY_FOLLOWED_PITCH) / 2)
    assert TIDY_FOLLOWED.group_spread < half.group_spread < TIDY_COARSE.group_spread
    # a bottom 5 units off level along 100 units: levelled from a 64x64 follow, kept from a fine drawing
    sloped = {"L": _outline([[(60, 0), (60, 700), (160, 700), (160, 5)]])}
    assert {p[1] for p in _points(_tidy(sloped, TIDY_COARSE)["L"]) if p[1] < 50} == {0}
    assert {p[1] for p in _points(_tidy(sloped, TIDY_FOLLOWED)["L"]) if p[1] < 50} == {0, 5}
