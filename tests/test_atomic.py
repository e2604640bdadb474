"""A writer interrupted mid-write leaves the old file or the complete new one, never a half-written one."""

import os
import signal
import subprocess
import sys

import ots
import pytest
from fontTools.ttLib import TTFont

import glyph2vec.files as files
from glyph2vec.shapes.curves import Curves, example_shapes, load_curves, save_curves
from glyph2vec.outlines.fit import glyph_outline
from glyph2vec.fonts.build import write_font

#: The child writes the new font's bytes through write_atomic and says when it is inside fsync (the
#: temporary file written, not yet renamed), where it waits to be killed.
CHILD = r"""
import os, sys, time
import glyph2vec.files as files
def fsync_then_wait(fd):
    print("in fsync", flush=True)
    time.sleep(60)
files.os.fsync = fsync_then_wait
data = open(sys.argv[2], "rb").read()
files.write_atomic(sys.argv[1], data)
"""


@pytest.fixture
def old_and_new(tmp_path):
    shapes = example_shapes()
    outs = {c: glyph_outline(P) for c, P in shapes.items()}
    write_font(outs, tmp_path / "f.ttf", family="Old")
    write_font(outs, tmp_path / "new.bin", "ttf", family="New")
    return tmp_path / "f.ttf", tmp_path / "new.bin"


def _old_font_is_whole(path):
    assert TTFont(str(path))["name"].getDebugName(1) == "Old"
    assert ots.sanitize(str(path), str(path.with_name("out.ttf")), capture_output=True).returncode == 0


def test_a_writer_killed_mid_write_leaves_the_old_file(old_and_new):
    target, new = old_and_new
    child = subprocess.Popen([sys.executable, "-c", CHILD, str(target), str(new)], stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "in fsync"  # the kill lands between the write and the rename
    tmp = [p for p in target.parent.iterdir() if p.name.startswith(".f.ttf.")]
    assert len(tmp) == 1 and tmp[0].stat().st_size == new.stat().st_size  # the new bytes are on disk ...
    os.kill(child.pid, signal.SIGKILL)
    child.wait()
    _old_font_is_whole(target)  # ... but not under the output's name
    assert tmp[0].exists() and tmp[0].name.endswith(".tmp")  # a kill leaves only a hidden temporary file


@pytest.mark.parametrize("stage", ["fsync", "replace"])
def test_an_interrupted_write_leaves_the_old_file_and_no_temporary(old_and_new, monkeypatch, stage):
    target, new = old_and_new

    def interrupt(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(files.os, stage, interrupt)
    with pytest.raises(KeyboardInterrupt):
        files.write_atomic(target, new.read_bytes())
    monkeypatch.undo()
    _old_font_is_whole(target)
    assert not [p for p in target.parent.iterdir() if p.name.startswith(".")]
    files.write_atomic(target, new.read_bytes())  # uninterrupted: the complete new file
    assert TTFont(str(target))["name"].getDebugName(1) == "New"


def test_curves_are_written_whole(tmp_path, monkeypatch):
    shapes = example_shapes()
    save_curves(Curves(shapes), tmp_path / "c.json")
    monkeypatch.setattr(files.os, "replace", lambda *a: (_ for _ in ()).throw(KeyboardInterrupt()))
    with pytest.raises(KeyboardInterrupt):
        save_curves(Curves({"O": shapes["O"]}), tmp_path / "c.json")
    monkeypatch.undo()
    assert set(load_curves(tmp_path / "c.json").glyphs) == set(shapes)
