"""Pair kerning from outlines: profiles against analytic shapes, the kerning rule, the written feature."""

import numpy as np
import pytest
import uharfbuzz as hb
from fontTools.pens.recordingPen import RecordingPen
from fontTools.ttLib import TTFont

from glyph2vec.outlines.outline import GlyphOutline
from glyph2vec.fonts.build import write_font
from glyph2vec.fonts.kerning import KernSettings, kern_pairs, outline_profiles, pair_gaps, profile, scan_lines


def _poly(points, advance):
    """A glyph outline of one polygon (font units, clockwise) with its bounds."""
    rec = RecordingPen()
    rec.moveTo(points[0])
    for p in points[1:]:
        rec.lineTo(p)
    rec.closePath()
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    return GlyphOutline(tuple(rec.value), (min(xs), min(ys), max(xs), max(ys)), advance)


def _font_like():
    """Capitals as polygons with 50-unit side bearings: H, I, N, O, E (straight-sided or near),
    A (apex at the top) and V (apex at the bottom), all 700 units high."""
    rect = lambda w: _poly([(50, 0), (50, 700), (50 + w, 700), (50 + w, 0)], 100 + w)  # noqa: E731
    return {"H": rect(500), "I": rect(120), "N": rect(520), "O": rect(560), "E": rect(430), "D": rect(520),
            "A": _poly([(50, 0), (350, 700), (650, 0)], 700),
            "V": _poly([(50, 700), (650, 700), (350, 0)], 700)}


def test_profile_of_a_triangle_is_its_edges():
    tri = _poly([(0, 0), (100, 400), (200, 0)], 200)
    ys = scan_lines(0, 400, 10)
    p = profile(tri.recording, tri.advance, ys)
    np.testing.assert_allclose(p.left, ys / 4, atol=1e-6)  # the left edge x = y / 4
    np.testing.assert_allclose(p.right, 200 - ys / 4, atol=1e-6)
    outside = profile(tri.recording, 200, np.array([-5.0, 405.0]))
    assert np.isnan(outside.left).all() and np.isnan(outside.right).all()


def test_diagonal_pairs_tighten_and_straight_pairs_do_not():
    glyphs = _font_like()
    prof = outline_profiles(glyphs)
    kern = kern_pairs(prof)
    assert kern[("A", "V")] < -50  # parallel diagonals: AV tightens
    assert kern[("V", "A")] == kern[("A", "V")]  # these A and V are mirror images: VA is AV mirrored
    assert kern[("A", "H")] > kern[("A", "V")]  # one diagonal side opens less room than two
    for pair in [("H", "H"), ("H", "I"), ("N", "O"), ("E", "D")]:
        assert pair not in kern
    # never closer than the clearance anywhere
    s = KernSettings()
    pairs, closest, _ = pair_gaps(prof, s)
    for pair, c in zip(pairs, closest):
        assert c + kern.get(pair, 0) >= s.clearance - 0.5
    # no loosening unless asked for
    assert all(v < 0 for v in kern.values())


def test_written_font_kerns_through_a_shaper(tmp_path):
    glyphs = _font_like()
    for fmt in ("ttf", "otf"):
        path = tmp_path / f"k.{fmt}"
        write_font(glyphs, path)
        plain = tmp_path / f"plain.{fmt}"
        write_font(glyphs, plain, kern=False)
        assert "GPOS" in TTFont(str(path)) and "GPOS" not in TTFont(str(plain))

        def width(font_path, text, kern=True):
            font = hb.Font(hb.Face(hb.Blob.from_file_path(str(font_path))))
            buf = hb.Buffer()
            buf.add_str(text)
            buf.guess_segment_properties()
            hb.shape(font, buf, {"kern": kern})
            return sum(p.x_advance for p in buf.glyph_positions)

        expected = kern_pairs(outline_profiles(glyphs))[("A", "V")]
        assert width(path, "AV") - width(path, "AV", kern=False) == expected
        assert width(path, "HH") == width(plain, "HH")
        assert width(plain, "AV") == width(plain, "A") + width(plain, "V")


def test_a_capitals_only_font_types_capitals_for_lowercase(tmp_path):
    path = tmp_path / "caps.ttf"
    write_font(_font_like(), path)
    cmap = TTFont(str(path)).getBestCmap()
    assert cmap[ord("a")] == cmap[ord("A")] == "A" and cmap[ord("v")] == "V"


@pytest.mark.parametrize("flag,has_gpos", [([], True), (["--no-kern"], False)])
def test_export_no_kern_flag(tmp_path, flag, has_gpos):
    from click.testing import CliRunner

    from glyph2vec.cli import main
    from glyph2vec.shapes.curves import Curves, save_curves
    from glyph2vec.shapes.curves import example_shapes

    curves = tmp_path / "c.json"
    save_curves(Curves(example_shapes()), curves)
    out = tmp_path / "f.ttf"
    r = CliRunner().invoke(main, ["export", str(curves), "-o", str(out), *flag])
    assert r.exit_code == 0, r.output
    assert ("GPOS" in TTFont(str(out))) == has_gpos
