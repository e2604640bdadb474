"""UFO sources from every writer: they open in ufoLib2, ufo2ft builds them into the font glyph2vec
writes directly (OTS-valid, the same glyphs, outlines and kerning), and export reads them back."""

from pathlib import Path

import pytest
from click.testing import CliRunner
from fontTools.ttLib import TTFont

from glyph2vec.cli import main
from glyph2vec.shapes.curves import Curves, save_curves
from glyph2vec.outlines.coverage import font_coverage

from glyph2vec.learning.metrics import iou

from conftest import assert_valid_font

ufoLib2 = pytest.importorskip("ufoLib2")
ufo2ft = pytest.importorskip("ufo2ft")

WINDOW = (-100, -300, 1100, 900)  # font units rendered at 256 for the IoU
PAIRS = [a + b for a in "AFLPTVWYaoer" for b in "AOTVYaeoy.,"]


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def _advances(path: Path, text: str) -> list[int]:
    import uharfbuzz as hb

    face = hb.Face(Path(path).read_bytes())
    buf = hb.Buffer()
    buf.add_str(text)
    buf.guess_segment_properties()
    hb.shape(hb.Font(face), buf, {"kern": True})
    return [p.x_advance for p in buf.glyph_positions]


def _area(path: Path, name: str) -> float:
    from fontTools.pens.areaPen import AreaPen

    gs = TTFont(str(path)).getGlyphSet()
    pen = AreaPen(gs)
    gs[name].draw(pen)
    return pen.value


def assert_ufo_builds_the_ttf(ufo_path: Path, ttf_path: Path, tmp_path: Path, cubic: bool = False) -> None:
    ufo = ufoLib2.Font.open(ufo_path)
    built = tmp_path / f"{ufo_path.stem}-built.ttf"
    ufo2ft.compileTTF(ufo).save(str(built))
    assert_valid_font(built)
    ours, theirs = TTFont(str(ttf_path)), TTFont(str(built))
    assert ours.getBestCmap() == theirs.getBestCmap()  # the same glyphs, names and Unicode mapping
    assert ufo.lib["public.glyphOrder"] == ours.getGlyphOrder()
    for key in ("unitsPerEm",):
        assert getattr(ufo.info, key) == ours["head"].unitsPerEm
    assert ufo.info.capHeight == ours["OS/2"].sCapHeight and ufo.info.xHeight == ours["OS/2"].sxHeight
    assert (ufo.info.ascender, ufo.info.descender) == (ours["hhea"].ascent, ours["hhea"].descent)
    for code, name in ours.getBestCmap().items():
        ch = chr(code)
        if name == "space":
            continue
        assert theirs["hmtx"][name][0] == ours["hmtx"][name][0], ch  # the same advances
        a = font_coverage(ttf_path, ch, 256, WINDOW) >= 0.5
        b = font_coverage(built, ch, 256, WINDOW) >= 0.5
        # cubic: ufo2ft turns the curves back into quadratics within its own 1/1000 em (0.2 px here)
        assert iou(a, b) >= (0.997 if cubic else 0.999), (ch, iou(a, b))
        if ch in "OHA" and name in theirs.getGlyphSet():  # TrueType winding (outer clockwise) after the build
            assert _area(ttf_path, name) < 0 and _area(built, name) < 0
    chars = set(map(chr, ours.getBestCmap()))
    text = " ".join(p for p in PAIRS if set(p) <= chars)
    assert _advances(ttf_path, text) == _advances(built, text)  # kerning pairs match
    if cubic:
        ops = {op for g in ufo for op in [c.points[-1].type for c in g.contours]}
        assert "curve" in ops and "qcurve" not in ops


@pytest.fixture(scope="module")
def shapes_curves(shapes, tmp_path_factory):
    path = tmp_path_factory.mktemp("ufo") / "shapes.json"
    save_curves(Curves(shapes), path)
    return path


@pytest.mark.parametrize("curves", ["quadratic", "cubic"])
def test_export_writes_a_ufo_that_builds_the_same_font(shapes_curves, tmp_path, curves):
    assert run("export", shapes_curves, "-o", tmp_path / "s.ttf").exit_code == 0
    r = run("export", shapes_curves, "-o", tmp_path / "s.ufo", "--ufo-curves", curves)
    assert r.exit_code == 0, r.output
    assert_ufo_builds_the_ttf(tmp_path / "s.ufo", tmp_path / "s.ttf", tmp_path, cubic=curves == "cubic")
    ufo = ufoLib2.Font.open(tmp_path / "s.ufo")
    assert ufo.info.familyName == "Glyph2vec" and ufo.lib["org.glyph2vec"]["version"]
    assert "languagesystem latn dflt;" in ufo.features.text
    # nothing is overwritten without --force; with it the UFO is replaced whole
    r = run("export", shapes_curves, "-o", tmp_path / "s.ufo")
    assert r.exit_code == 1 and "already exists" in r.output
    assert run("export", shapes_curves, "-o", tmp_path / "s.ufo", "--force").exit_code == 0
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".s.ufo")]  # no temporary folder left


def test_export_reads_an_edited_ufo_and_keeps_its_kerning(shapes_curves, tmp_path):
    assert run("export", shapes_curves, "-o", tmp_path / "s.ufo").exit_code == 0
    ufo = ufoLib2.Font.open(tmp_path / "s.ufo")
    ufo.kerning.clear()
    ufo.groups.clear()
    ufo.kerning[("H", "O")] = -123  # a designer's own pair
    g = ufo["O"]
    g.width += 50  # ... and a wider O
    ufo.save(tmp_path / "s.ufo", overwrite=True)
    r = run("export", tmp_path / "s.ufo", "-o", tmp_path / "edited.ttf")
    assert r.exit_code == 0, r.output
    assert_valid_font(tmp_path / "edited.ttf")
    f = TTFont(str(tmp_path / "edited.ttf"))
    assert f["hmtx"]["O"][0] == g.width
    plain = _advances(tmp_path / "edited.ttf", "O")[0]
    assert _advances(tmp_path / "edited.ttf", "HO")[0] == f["hmtx"]["H"][0] - 123 and plain == g.width


def test_export_refuses_a_broken_ufo(tmp_path):
    (tmp_path / "bad.ufo").mkdir()
    r = run("export", tmp_path / "bad.ufo", "-o", tmp_path / "x.ttf")
    assert r.exit_code == 1 and "bad.ufo" in r.output and "UFO" in r.output and not (tmp_path / "x.ttf").exists()


def test_style_transfer_and_vectorize_write_ufos(tmp_path):
    ref = Path(__file__).parent.parent / "examples" / "abeezee" / "R.png"
    for out in ("t.ttf", "t.ufo"):
        r = run("style-transfer", ref, "--chars", "AHOVTaeo", "-o", tmp_path / out)
        assert r.exit_code == 0, r.output
    assert_ufo_builds_the_ttf(tmp_path / "t.ufo", tmp_path / "t.ttf", tmp_path)
    assert ufoLib2.Font.open(tmp_path / "t.ufo").lib["org.glyph2vec"]["references"].endswith("R.png")
    folder = Path(__file__).parent.parent / "examples" / "abeezee"
    for out in ("v.ttf", "v.ufo"):
        r = run("vectorize", *[folder / f"{c}.png" for c in "AHOTV"], "-o", tmp_path / out.replace(".", "-"),
                "--font", tmp_path / out)
        assert r.exit_code == 0, r.output
    assert_ufo_builds_the_ttf(tmp_path / "v.ufo", tmp_path / "v.ttf", tmp_path)
