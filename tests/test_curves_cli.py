import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from glyph2vec import __version__
from glyph2vec.cli import main
from glyph2vec.shapes.curves import Curves, CurvesError, load_curves, save_curves

from glyph2vec.learning.metrics import iou

from conftest import assert_valid_font


@pytest.fixture
def curves_file(shapes, tmp_path):
    path = tmp_path / "shapes.json"
    save_curves(Curves({c: shapes[c] for c in "HO"}), path)
    return path


def run(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def test_curves_round_trip(shapes, curves_file):
    back = load_curves(curves_file)
    assert sorted(back.glyphs) == ["H", "O"] and back.v == 16 and back.p == 6
    np.testing.assert_allclose(back.glyphs["O"], shapes["O"], atol=1e-6)
    doc = json.loads(curves_file.read_text())
    assert doc["format_version"] == 1 and doc["convention"]["baseline_y"] == 0.5 and doc["features"][0] == "x^2"


@pytest.mark.parametrize("mutate,message", [
    (lambda d: d.update(format="other"), "not a glyph2vec curves file"),
    (lambda d: d.update(format_version=7), "format version 7"),
    (lambda d: d["glyphs"].update(A=[[1, 2]]), "glyph 'A' has shape"),
    (lambda d: d["glyphs"].update({"A B": d["glyphs"]["H"]}), "is not a character"),
    (lambda d: d["glyphs"].update({"A 0": d["glyphs"]["H"]}), "is not a character"),
    (lambda d: d["convention"].update(version=0), "convention version 0"),
])
def test_curves_errors(curves_file, mutate, message):
    doc = json.loads(curves_file.read_text())
    mutate(doc)
    curves_file.write_text(json.dumps(doc))
    with pytest.raises(CurvesError, match=message):
        load_curves(curves_file)


def test_version_and_help():
    r = run("--version")
    assert r.exit_code == 0 and __version__ in r.output
    for cmd in (["render"], ["export"], ["dataset", "build"], ["dataset", "show"], ["train", "recon"],
                ["vectorize"], ["reconstruct"], ["interpolate"], ["explain"], ["evaluate", "recon"]):
        r = run(*cmd, "--help")
        assert r.exit_code == 0 and r.output.startswith(f"Usage: main {' '.join(cmd)} [OPTIONS]"), cmd
    r = run("render", "--help")  # the defaults shown are the ones used
    assert "[default: 2048" in r.output and "--char TEXT" in r.output


def test_render(curves_file, tmp_path):
    out = tmp_path / "o.png"
    r = run("render", curves_file, "--size", 300, "--char", "O", "-o", out)
    assert r.exit_code == 0, r.output
    im = np.asarray(Image.open(out))
    assert im.shape == (300, 300) and im[150, 150] == 255 and im.min() == 0  # the hole is paper


def test_export_formats_and_force(curves_file, tmp_path):
    for name in ("f.ttf", "f.otf", "f.woff2"):
        r = run("-q", "export", curves_file, "-o", tmp_path / name, "--family", "My Font")
        assert r.exit_code == 0 and r.output == "", r.output
        assert_valid_font(tmp_path / name)
    before = (tmp_path / "f.ttf").read_bytes()
    r = run("export", curves_file, "-o", tmp_path / "f.ttf")
    assert r.exit_code != 0 and "already exists" in r.output and "--force" in r.output
    assert (tmp_path / "f.ttf").read_bytes() == before
    r = run("export", curves_file, "-o", tmp_path / "f.ttf", "--force", "--style", "Bold")
    assert r.exit_code == 0
    from fontTools.ttLib import TTFont
    from glyph2vec.fonts.build import FIXED_TIMESTAMP
    assert TTFont(str(tmp_path / "f.ttf"))["head"].modified == FIXED_TIMESTAMP
    r = run("export", curves_file, "-o", tmp_path / "f.ttf", "--force", "--now")
    assert r.exit_code == 0 and TTFont(str(tmp_path / "f.ttf"))["head"].modified > FIXED_TIMESTAMP
    r = run("export", curves_file, "-o", tmp_path / "svgs")
    assert r.exit_code == 0 and sorted(p.name for p in (tmp_path / "svgs").iterdir()) == ["H_.svg", "O_.svg"]


def test_export_tolerance_trades_points_for_accuracy(curves_file, tmp_path):
    from fontTools.ttLib import TTFont
    from glyph2vec.outlines.coverage import font_coverage

    points, cover = {}, {}
    for tol in ("1", "6"):
        out = tmp_path / f"t{tol}.ttf"
        r = run("-q", "export", curves_file, "-o", out, "--tolerance", tol)
        assert r.exit_code == 0, r.output
        assert_valid_font(out)
        font = TTFont(str(out))
        points[tol] = len(font["glyf"]["O"].getCoordinates(font["glyf"])[0])
        cover[tol] = font_coverage(out, "O", 256, (0, -250, 1000, 800)) >= 0.5
    # a looser fit needs fewer points ... (the extrema keep theirs: on the ring, 8 of them)
    assert points["6"] < 0.8 * points["1"]
    assert iou(cover["6"], cover["1"]) > 0.97  # ... for the same shape
    from glyph2vec.outlines.policy import CURVES
    assert f"[default: {CURVES['tolerance']:g} from a model's curves" in " ".join(run("export", "--help").output.split())
    r = run("export", curves_file, "-o", tmp_path / "t0.ttf", "--tolerance", "0")
    assert r.exit_code == 2 and "--tolerance" in r.output and not (tmp_path / "t0.ttf").exists()


@pytest.mark.parametrize("content,message", [
    (None, "no such file"),
    ("{not json", "not a JSON file"),
    ('{"format": "x"}', "not a glyph2vec curves file"),
])
def test_bad_curves_file_one_line_error(tmp_path, content, message):
    path = tmp_path / "bad.json"
    if content is not None:
        path.write_text(content)
    out = tmp_path / "o.png"
    r = run("render", path, "-o", out)
    assert r.exit_code == 1 and message in r.output and str(path) in r.output
    assert "Traceback" not in r.output and len(r.output.strip().splitlines()) == 1
    assert not out.exists()


def test_render_unknown_char_and_bad_suffix(curves_file, tmp_path):
    r = run("render", curves_file, "--char", "Z", "-o", tmp_path / "z.png")
    assert r.exit_code == 1 and "no glyph for 'Z'" in r.output
    r = run("export", curves_file, "-o", tmp_path / "f.pdf")
    assert r.exit_code == 1 and "unknown output type" in r.output and not (tmp_path / "f.pdf").exists()


def test_specimen_png_and_html(curves_file, tmp_path):
    r = run("-q", "export", curves_file, "-o", tmp_path / "s.ttf")
    assert r.exit_code == 0, r.output
    r = run("-q", "specimen", tmp_path / "s.ttf", "-o", tmp_path / "s.png", "--compare", tmp_path / "s.ttf")
    assert r.exit_code == 0, r.output
    from PIL import Image
    im = np.asarray(Image.open(tmp_path / "s.png"))
    assert im.shape[1] == 2400 and (im < 128).mean() > 0.01  # text was set
    r = run("-q", "specimen", tmp_path / "s.ttf", "-o", tmp_path / "s.html")
    html = (tmp_path / "s.html").read_text()
    # set in the font's own characters: of "Hamburgefonstiv 0123456789" an H-and-O font has "Ho"
    assert r.exit_code == 0 and "@font-face" in html and '<span class="g">Ho</span>' in html
    r = run("specimen", tmp_path / "missing.ttf", "-o", tmp_path / "m.png")
    assert r.exit_code == 1 and "no such font file" in r.output and not (tmp_path / "m.png").exists()


def test_quiet_verbose_and_debug(tmp_path):
    """-q: errors only; default: what was written; -v: the stages too; --debug: a traceback."""
    folder = Path(__file__).parent.parent / "examples" / "abeezee"
    args = ["vectorize", str(folder / "H.png"), "-o", str(tmp_path / "v"), "--force"]
    quiet, normal, verbose = (CliRunner().invoke(main, flags + args) for flags in (["-q"], [], ["-v"]))
    assert quiet.exit_code == normal.exit_code == verbose.exit_code == 0
    assert quiet.output == "" and "vectorized 1 glyph from 1 image" in normal.output and "stages:" not in normal.output
    assert "vectorized 1 glyph from 1 image" in verbose.output and "stages: read" in verbose.output
    bad = tmp_path / "missing.json"
    plain = CliRunner().invoke(main, ["render", str(bad), "-o", str(tmp_path / "x.png")])
    assert plain.exit_code == 1 and "missing.json" in plain.output and "Traceback" not in plain.output
    from glyph2vec.shapes.curves import CurvesError
    debug = CliRunner().invoke(main, ["--debug", "export", str(bad), "-o", str(tmp_path / "x.ttf")])
    assert debug.exit_code == 1 and isinstance(debug.exception, CurvesError)


def test_interpolate_writes_a_strip_and_clean_svgs_and_overwrites_nothing(tmp_path):
    from PIL import Image as PILImage


    folder = Path(__file__).parent.parent / "examples" / "abeezee"
    args = ["interpolate", str(folder / "O.png"), str(folder / "D.png"), "--steps", "3", "--size", "32",
            "-o", str(tmp_path / "strip.png"), "--svg-dir", str(tmp_path / "svg")]
    r = run(*args)
    assert r.exit_code == 0, r.output
    assert PILImage.open(tmp_path / "strip.png").size == (96, 32)
    assert sorted(p.name for p in (tmp_path / "svg").iterdir()) == ["frame00.svg", "frame01.svg", "frame02.svg"]
    # an existing frame is refused before anything is written (the strip keeps its old bytes)
    (tmp_path / "strip.png").unlink()
    r = run(*args)
    assert r.exit_code == 1 and "frame00.svg: already exists" in r.output and not (tmp_path / "strip.png").exists()
    assert run(*args, "--force").exit_code == 0
