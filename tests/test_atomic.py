"""Killing a writer mid-run leaves the old file or the complete new one, never a half-written one."""

import os
import signal
import subprocess
import sys
import time

import ots
from fontTools.ttLib import TTFont

from glyph2vec.curves import Curves, example_shapes, load_curves, save_curves
from glyph2vec.fontio import glyph_outline, write_font

#: The child writes a font, a curves file and an SVG over and over; every fsync (the moment
#: between writing the temporary file and renaming it) is slowed so that kills land mid-write.
CHILD = r"""
import os, sys, time
import glyph2vec.files as files
real = os.fsync
def slow_fsync(fd):
    real(fd)
    time.sleep(0.05)
files.os.fsync = slow_fsync
from glyph2vec.curves import Curves, example_shapes, save_curves
from glyph2vec.fontio import glyph_outline, svg_document, write_font
from glyph2vec.files import write_atomic
shapes = example_shapes()
outs = {c: glyph_outline(P) for c, P in shapes.items()}
d = sys.argv[1]
for i in range(10**6):
    write_font(outs, os.path.join(d, "f.ttf"), family=f"Run{i}")
    save_curves(Curves(shapes), os.path.join(d, "c.json"))
    write_atomic(os.path.join(d, "O.svg"), svg_document(outs["O"]))
    print(i, flush=True)
"""


def test_a_killed_writer_leaves_whole_files(tmp_path):
    shapes = example_shapes()
    write_font({c: glyph_outline(P) for c, P in shapes.items()}, tmp_path / "f.ttf", family="Old")
    save_curves(Curves(shapes), tmp_path / "c.json")
    (tmp_path / "O.svg").write_text("<svg xmlns='http://www.w3.org/2000/svg'/>")
    for k in range(4):
        child = subprocess.Popen([sys.executable, "-c", CHILD, str(tmp_path)], stdout=subprocess.PIPE, text=True)
        assert child.stdout.readline()  # at least one whole round written
        time.sleep(0.013 * (k + 1))  # somewhere inside a later round
        os.kill(child.pid, signal.SIGKILL)
        child.wait()
        font = TTFont(str(tmp_path / "f.ttf"))
        family = font["name"].getDebugName(1)
        assert family == "Old" or family.startswith("Run")
        assert ots.sanitize(str(tmp_path / "f.ttf"), str(tmp_path / "out.ttf"), capture_output=True).returncode == 0
        assert set(load_curves(tmp_path / "c.json").glyphs) == set(shapes)
        assert (tmp_path / "O.svg").read_text().rstrip().endswith("</svg>")
    # a kill can leave a temporary file behind (hidden, never under the output's own name)
    stray = [p.name for p in tmp_path.iterdir() if p.name not in ("f.ttf", "c.json", "O.svg", "out.ttf")]
    assert all(n.startswith(".") and n.endswith(".tmp") for n in stray), stray
