"""Ordinary mistakes and interruptions: each is one line (``Error: <file>: <problem>``), a stated exit
status, nothing half-written, names kept."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from fontTools.pens.boundsPen import BoundsPen
from fontTools.ttLib import TTFont
from PIL import Image

from glyph2vec.cli import main

ROOT = Path(__file__).parent.parent
EXAMPLES = ROOT / "examples"


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def one_line(r) -> str:
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.output, r.output
    return lines[0]


# --------------------------------------------------------------------------- broken UFOs


@pytest.fixture(scope="module")
def good_ufo(tmp_path_factory):
    path = tmp_path_factory.mktemp("ufo") / "x.ufo"
    r = invoke("export", EXAMPLES / "shapes.json", "-o", path, "--family", "Test Sans", "--style", "Bold")
    assert r.exit_code == 0, r.output
    return path


def _broken(src: Path, dst: Path, how: str) -> Path:
    import shutil

    shutil.copytree(src, dst)
    if how == "glif":
        (dst / "glyphs" / "H_.glif").write_text("<glyph name='H' format='2'><outline>")
    elif how == "plist":
        (dst / "fontinfo.plist").write_text("garbage <")
    elif how == "missing-glif":
        (dst / "glyphs" / "H_.glif").unlink()
    elif how == "metainfo":
        (dst / "metainfo.plist").unlink()
    return dst


@pytest.mark.parametrize("how,message", [
    ("glif", "x.ufo: glyph H (glyphs/H_.glif) is not valid XML"),
    ("plist", "x.ufo: fontinfo.plist is not a valid property list"),
    ("missing-glif", "x.ufo: glyph H (glyphs/H_.glif) is missing"),
    ("metainfo", "x.ufo: metainfo.plist is missing"),
])
def test_a_broken_ufo_is_one_line_and_writes_nothing(good_ufo, tmp_path, how, message):
    bad = _broken(good_ufo, tmp_path / "x.ufo", how)
    r = invoke("export", bad, "-o", tmp_path / "y.ttf")
    assert r.exit_code == 1
    line = one_line(r)
    assert line.startswith("Error: ") and message in line
    assert not (tmp_path / "y.ttf").exists()


def test_a_ufo_keeps_its_names_unless_told(good_ufo, tmp_path):
    r = invoke("export", good_ufo, "-o", tmp_path / "y.ttf")
    assert r.exit_code == 0, r.output
    names = TTFont(str(tmp_path / "y.ttf"))["name"]
    assert (names.getDebugName(1), names.getDebugName(2)) == ("Test Sans", "Bold")
    r = invoke("export", good_ufo, "-o", tmp_path / "z.ttf", "--family", "Other")
    assert TTFont(str(tmp_path / "z.ttf"))["name"].getDebugName(1) == "Other"


# --------------------------------------------------------------------------- images


@pytest.mark.parametrize("shape,fill,message", [
    ((1, 1), 0, "all ink"), ((1, 1), 255, "no ink"), ((1, 40), 0, "all ink"), ((40, 1), 255, "no ink")])
def test_a_tiny_image_is_one_line_and_leaves_no_folder(tmp_path, shape, fill, message):
    Image.fromarray(np.full(shape, fill, np.uint8)).save(tmp_path / "one.png")
    r = invoke("vectorize", tmp_path / "one.png", "-o", tmp_path / "out")
    assert r.exit_code == 1 and one_line(r).startswith(f"Error: {tmp_path / 'one.png'}: ") and message in r.output
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("chars", ["", "   ", "AA", "upper+A\x07"])
def test_empty_or_malformed_chars_are_usage_errors(tmp_path, chars):
    for args in (["style-transfer", EXAMPLES / "abeezee" / "R.png", "-o", tmp_path / "f.ttf"],
                 ["dataset", "build", tmp_path, "-o", tmp_path / "d.npz"],
                 ["vectorize", EXAMPLES / "sheet" / "abeezee-sheet.jpg", "-o", tmp_path / "s"]):
        if chars == "AA" and args[0] == "vectorize":
            continue  # a sheet's letter named twice is its second sample (an alternate), not an error
        r = invoke(*args, "--chars", chars)
        assert r.exit_code == 2 and "Invalid value for '--chars'" in r.output, (args, chars, r.output)
    assert list(tmp_path.iterdir()) == []


def test_references_of_one_style_at_different_sizes_are_each_placed_by_their_letter(tmp_path):
    """A crop carries no shared scale: an R 64 px high and an A 300 px high both give capitals at cap height."""
    for ch, height in (("R", 64), ("A", 300)):
        im = Image.open(EXAMPLES / "abeezee" / f"{ch}.png").convert("L")
        ys, xs = np.nonzero(np.asarray(im) < 128)
        crop = im.crop((xs.min() - 2, ys.min() - 2, xs.max() + 3, ys.max() + 3))
        crop.resize((round(crop.size[0] * height / crop.size[1]), height), Image.LANCZOS).save(tmp_path / f"{ch}.png")
    r = invoke("style-transfer", tmp_path / "R.png", tmp_path / "A.png", "-o", tmp_path / "f.ttf", "--chars", "AHR")
    assert r.exit_code == 0, r.output
    font = TTFont(str(tmp_path / "f.ttf"))
    gs = font.getGlyphSet()
    tops = {}
    for g in "AHR":
        bp = BoundsPen(gs)
        gs[g].draw(bp)
        tops[g] = bp.bounds[3] - bp.bounds[1]
    assert abs(tops["A"] / tops["H"] - 1) < 0.04 and abs(tops["R"] / tops["H"] - 1) < 0.04, tops


def test_a_capitals_only_font_is_set_in_its_own_characters(tmp_path):
    from glyph2vec.fonts.specimen import _lines

    r = invoke("export", EXAMPLES / "shapes.json", "-o", tmp_path / "caps.ttf")
    assert r.exit_code == 0
    cmap = set(TTFont(str(tmp_path / "caps.ttf")).getBestCmap())
    lines = _lines(tmp_path / "caps.ttf")
    assert lines and all(ord(c) in cmap for text, _ in lines for c in text if c != " ")
    assert not any(c.isdigit() for text, _ in lines for c in text)
    r = invoke("specimen", tmp_path / "caps.ttf", "-o", tmp_path / "s.png")
    assert r.exit_code == 0, r.output


def test_counts_are_plain():
    from glyph2vec.errors import plural

    assert (plural(1, "image"), plural(2, "image"), plural(0, "file")) == ("1 image", "2 images", "0 files")


# --------------------------------------------------------------------------- interruptions

#: Runs the command line in a fresh interpreter with a Ctrl-C (a real SIGINT to itself) at one stage.
DRIVER = textwrap.dedent("""
    import os, signal, sys
    stage, args = sys.argv[1], sys.argv[2:]

    def interrupt(*a, **k):
        os.kill(os.getpid(), signal.SIGINT)

    if stage == "start-up":  # while torch is being imported
        class Finder:
            def find_spec(self, name, path=None, target=None):
                if name == "torch":
                    interrupt()
                return None
        sys.meta_path.insert(0, Finder())
    if stage == "model":
        from glyph2vec.models import inference
        real = inference.encode
        def encode(*a, **k):
            interrupt()
            return real(*a, **k)
        inference.encode = encode
        import glyph2vec.jobs.vectorize as v
        v.encode = encode
    if stage == "writing":  # at the fifth file written
        from glyph2vec import files
        real_write, calls = files.write_atomic, []
        def write_atomic(path, data):
            calls.append(path)
            if len(calls) == 5:
                interrupt()
            return real_write(path, data)
        files.write_atomic = write_atomic
        import glyph2vec.jobs.vectorize as v
        v.write_atomic = write_atomic
    sys.argv = ["glyph2vec"] + args
    from glyph2vec.__main__ import run
    run()
""")


@pytest.mark.parametrize("stage", ["start-up", "model", "writing"])
def test_ctrl_c_at_any_stage_says_interrupted_and_leaves_the_old_state(tmp_path, stage):
    import shutil

    src = tmp_path / "src"
    src.mkdir()
    for ch in "ABCDEFG":  # seven letters: five SVGs, then curves.json and the font, to write
        shutil.copy(EXAMPLES / "abeezee" / f"{ch}.png", src / f"{ch}.png")
    out = tmp_path / "out"
    out.mkdir()
    (out / "A_.svg").write_text("old")  # a previous run's file: kept as it was
    args = ["vectorize", str(src), "-o", str(out), "--font", str(tmp_path / "f.ttf"), "--force"]
    r = subprocess.run([sys.executable, "-c", DRIVER, stage, *args], capture_output=True, text=True, cwd=ROOT,
                       env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=120)
    assert r.returncode == 130 and r.stderr.strip() == "interrupted", (r.returncode, r.stderr)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out", "src"]  # no font, no staging folder
    assert sorted(p.name for p in out.iterdir()) == ["A_.svg"] and (out / "A_.svg").read_text() == "old"


def test_an_interrupted_folder_output_is_the_old_folder_or_the_complete_new_one(tmp_path, monkeypatch):
    """A folder's files are staged beside it and moved in together (files.staged_folder)."""
    from glyph2vec import files

    target = tmp_path / "svgs"
    with pytest.raises(KeyboardInterrupt):
        with files.staged_folder(target) as stage:
            for k in range(10):
                files.write_atomic(stage / f"{k}.svg", "new")
                if k == 4:
                    raise KeyboardInterrupt
    assert list(tmp_path.iterdir()) == []  # no folder, no staging left
    with files.staged_folder(target) as stage:
        for k in range(3):
            files.write_atomic(stage / f"{k}.svg", "new")
    assert sorted(p.name for p in target.iterdir()) == ["0.svg", "1.svg", "2.svg"]
    (target / "keep.txt").write_text("mine")
    with files.staged_folder(target) as stage:
        files.write_atomic(stage / "0.svg", "newer")
    assert (target / "0.svg").read_text() == "newer" and (target / "keep.txt").read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["svgs"]
