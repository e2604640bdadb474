import hashlib

import numpy as np
import ots
import pytest
from fontTools.ttLib import TTFont
from PIL import ImageFont

from glyph2vec.shapes.curves import Curves
from glyph2vec.fonts.metadata import FontWriteError, glyph_name
from glyph2vec.fonts.build import build_font, write_font
from glyph2vec.outlines.fit import glyph_outline
from glyph2vec.fonts.svg import svg_document
from glyph2vec.jobs.export import export

from conftest import assert_valid_font

FORMATS = ["ttf", "otf", "woff2"]


@pytest.fixture(scope="module")
def outlines(shapes):
    return {ch: glyph_outline(P) for ch, P in shapes.items()}


@pytest.mark.parametrize("fmt", FORMATS)
def test_fonts_are_valid_and_reopen(outlines, tmp_path, fmt):
    path = tmp_path / f"f.{fmt}"
    write_font(outlines, path, family="Test Family", style="Bold")
    r = ots.sanitize(str(path), str(tmp_path / "out"), capture_output=True)
    assert r.returncode == 0, r.stderr
    f = TTFont(str(path))
    names = {n.nameID: n.toUnicode() for n in f["name"].names if n.platformID == 3}
    assert names[1] == "Test Family" and names[2] == "Bold" and names[4] == "Test Family Bold"
    assert names[6] == "TestFamily-Bold" and names[5].startswith("Version 1.000")
    os2 = f["OS/2"]
    # capHeight measured from the H (a box up to the cap line), xHeight from the convention (no x)
    assert abs(os2.sCapHeight - 700) <= 1 and os2.sxHeight == 500 and os2.usWeightClass == 700
    # win metrics cover the glyphs (the J descends below the baseline); hhea repeats the typo metrics,
    # measured from the glyphs (no ascender or descender letters here: the caps' top, the default descender)
    assert os2.usWinDescent > 0 and os2.usWinAscent >= 700
    assert (f["hhea"].ascent, f["hhea"].descent) == (os2.sTypoAscender, os2.sTypoDescender)
    assert abs(os2.sTypoAscender - 700) <= 3 and os2.sTypoDescender == -250  # measured from the glyphs' tops
    cmap = f.getBestCmap()
    assert cmap[ord("A") if "A" in outlines else ord("O")] == "O" and cmap[0x20] == "space"
    order = f.getGlyphOrder()
    assert order[:2] == [".notdef", "space"] and set(order[2:]) == {glyph_name(c) for c in outlines}
    # .notdef is a visible box, space is empty with an advance
    gs = f.getGlyphSet()
    from fontTools.pens.recordingPen import RecordingPen
    rec = RecordingPen()
    gs[".notdef"].draw(rec)
    assert sum(op == "closePath" for op, _ in rec.value) == 2
    assert f["hmtx"]["space"][0] > 0
    # advance = ink box + side bearings
    adv, lsb = f["hmtx"]["H"]
    assert adv == pytest.approx(outlines["H"].bounds[2] + 60, abs=1)
    font = ImageFont.truetype(str(path), 100)  # FreeType sets the H where its outline says, at 100 px an em
    from PIL import Image, ImageDraw

    im = Image.new("L", (200, 150), 255)
    ImageDraw.Draw(im).text((0, 0), "H", font=font, fill=0)
    cols = np.nonzero((np.asarray(im) < 128).any(axis=0))[0]
    x0, _, x1, _ = outlines["H"].bounds
    assert abs(cols[0] - x0 / 10) <= 1.5 and abs(cols[-1] + 1 - x1 / 10) <= 1.5
    assert abs(font.getlength("H") - adv / 10) <= 0.5


def test_glyph_names_of_every_kind_of_key_round_trip():
    """A character's AGL name, a ligature's joined names, an alternate's .altN, a code point beyond the BMP:
    each read back as its key."""
    from glyph2vec.fonts.metadata import key_of_glyph_name

    names = {"A": "A", "&": "ampersand", "\u0416": "uni0416", "fi": "f_i", "a 2": "a.alt2", "\U0001F600": "u1F600",
             "f_i": "f_underscore_i"}
    assert {k: glyph_name(k) for k in names} == names
    assert all(key_of_glyph_name(n) == k for k, n in names.items())


@pytest.mark.parametrize("fmt", FORMATS)
def test_reproducible_bytes(outlines, tmp_path, fmt):
    a, b = tmp_path / f"a.{fmt}", tmp_path / f"b.{fmt}"
    write_font(outlines, a)
    write_font(outlines, b)
    assert_valid_font(a)
    assert hashlib.sha256(a.read_bytes()).digest() == hashlib.sha256(b.read_bytes()).digest()
    assert TTFont(str(a))["head"].created == TTFont(str(a))["head"].modified


def test_unknown_format_and_empty_family(outlines):
    with pytest.raises(FontWriteError):
        build_font(outlines, "pdf")
    with pytest.raises(FontWriteError):
        build_font(outlines, "ttf", family=" ")


def test_svg_document(outlines, tmp_path):
    svg = svg_document(outlines["H"])
    assert 'viewBox="0 0 %d 1050"' % outlines["H"].advance in svg and "<path" in svg
    # round trip: rasterise the SVG and check the square lands where the font says
    import io

    import resvg_py
    from PIL import Image
    png = bytes(resvg_py.svg_to_bytes(svg_string=svg))
    img = np.asarray(Image.open(io.BytesIO(png)).convert("LA"))[..., 1] > 127  # alpha = ink
    rows, cols = np.nonzero(img)
    x0, y0, x1, y1 = outlines["H"].bounds
    assert abs(cols.min() - x0) <= 2 and abs(cols.max() + 1 - x1) <= 2
    assert abs(rows.min() - (800 - y1)) <= 2 and abs(rows.max() + 1 - (800 - y0)) <= 2  # y-down, ascender at 0


def test_export_svg_directory(shapes, tmp_path):
    written = export(Curves(shapes), tmp_path / "svgs")
    assert sorted(p.name for p in written) == sorted(f"{c}_.svg" for c in shapes)  # capitals: the UFO rule


@pytest.mark.parametrize("suffix", ["ttf", "otf"])
def test_written_fonts_have_what_release_checks_ask_for(shapes, tmp_path, suffix):
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.ttLib import TTFont

    from glyph2vec.shapes.curves import Curves
    from glyph2vec.jobs.export import export

    path = tmp_path / f"g.{suffix}"
    export(Curves(shapes), path)
    f = TTFont(str(path))
    os2, hhea = f["OS/2"], f["hhea"]
    assert os2.ulCodePageRange1 & 1  # Latin 1 code page
    assert all(n.platformID == 3 for n in f["name"].names)  # no Mac name records
    cmap = f.getBestCmap()
    assert cmap[0xA0] == cmap[0x20] == "space"
    gs = f.getGlyphSet()
    lows, highs = [], []
    for name in f.getGlyphOrder():
        bp = BoundsPen(gs)
        gs[name].draw(bp)
        if bp.bounds:
            lows.append(bp.bounds[1])
            highs.append(bp.bounds[3])
    # the win metrics are the glyphs' extent: nothing clipped, nothing to spare
    assert os2.usWinAscent == pytest.approx(max(highs), abs=1) and os2.usWinDescent == pytest.approx(-min(lows), abs=1)
    assert (hhea.ascent, hhea.descent, hhea.lineGap) == (os2.sTypoAscender, os2.sTypoDescender, os2.sTypoLineGap)
    assert os2.fsSelection & 0x80  # USE_TYPO_METRICS
    if suffix == "ttf":  # hinted by ttfautohint, whose prep turns on dropout control too
        asm = [line.split("\t")[0] for line in f["prep"].program.getAssembly()]
        assert "fpgm" in f and "cvt " in f and "SCANCTRL[ ]" in asm and "SCANTYPE[ ]" in asm


@pytest.mark.workers
def test_outlines_fitted_in_worker_processes_are_the_same(shapes):
    from glyph2vec.outlines.fit import PARALLEL_MIN_GLYPHS
    from glyph2vec.outlines.pipeline import fit_outlines

    params = {ch: shapes["OHDBLJ"[i % 6]] for i, ch in enumerate("ABCDEFGHIJ")}
    params["A"] = np.zeros_like(params["A"])
    params["A"][..., 5] = 1.0  # a generated glyph with no ink at all: an empty outline, in a worker too
    assert len(params) >= PARALLEL_MIN_GLYPHS
    one, two = fit_outlines(params, jobs=1), fit_outlines(params, jobs=2)
    assert list(one) == list(two) and all(one[c] == two[c] for c in one)
    from glyph2vec.outlines.fit import OutlineWorkers

    with OutlineWorkers(3) as workers:  # started ahead: two spawned workers take their shares, this process the rest
        assert workers.pool is not None and workers.jobs == 3
        three = fit_outlines(params, workers=workers)
    assert list(three) == list(one) and all(one[c] == three[c] for c in one)


@pytest.mark.parametrize("radius_units, kept", [(16.0, False), (24.0, True)])
def test_curves_fill_holes_under_the_seam_area(radius_units, kept):
    """A disc pierced by a round hole: under outline.CURVES' hole_area (1000 square units: a hole of
    radius 16 has 804) the hole is filled, above it (radius 24: 1810) kept; both are wider than the
    closing disk (radius 12), so only the area rule tells them apart. (The outline's smoothing over
    16 units shrinks a hole this small: 1518 of its 1810 square units.)"""
    from glyph2vec.outlines.bezier import flatten_recording, polygon_area
    from glyph2vec.shapes.convention import DEFAULT
    from glyph2vec.shapes.curves import disc, glyph

    r = radius_units / DEFAULT.units_per_field
    P = glyph([disc(0.0, -0.06, 0.5) + disc(0.2, -0.06, r, inside=False)])
    holes = [a for a in (polygon_area(p) for p in flatten_recording(glyph_outline(P).recording, 1.0)) if a > 0]
    if kept:
        drawn = np.pi * radius_units ** 2
        assert len(holes) == 1 and 0.7 * drawn < holes[0] <= drawn, (holes, drawn)
    else:
        assert holes == []
