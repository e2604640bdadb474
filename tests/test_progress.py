"""Progress on a terminal: a single run, a family run and a batch show their stage and glyphs done on
stderr while they run (a pseudo-terminal here), and nothing of it goes to a log or under -q."""

import os
import select
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

ROOT = Path(__file__).parent.parent
ABEEZEE = ROOT / "examples" / "abeezee"
pytestmark = pytest.mark.skipif(not hasattr(os, "openpty"), reason="needs a pseudo-terminal (POSIX)")


def _on_a_terminal(args, cwd) -> tuple[int, str]:
    """Run the command with its stderr on a pseudo-terminal: (exit status, what the terminal showed)."""
    master, slave = os.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "glyph2vec", *map(str, args)], cwd=cwd, stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    shown = b""
    while True:
        ready, _, _ = select.select([master], [], [], 0.2)
        if ready:
            try:
                chunk = os.read(master, 65536)
            except OSError:  # the other end closed
                break
            if not chunk:
                break
            shown += chunk
        elif proc.poll() is not None:
            break
    proc.wait(timeout=120)
    os.close(master)
    return proc.returncode, shown.decode("utf-8", "replace")


def test_a_single_run_shows_its_stages_and_glyphs_on_a_terminal(tmp_path):
    rc, shown = _on_a_terminal(["style-transfer", ABEEZEE / "H.png", "-o", tmp_path / "f.ttf", "--chars", "HOnadbc"],
                               tmp_path)
    assert rc == 0, shown
    for stage in ("reading 1 reference", "loading the model", "the model draws 7 glyphs", "outlines", "writing f.ttf"):
        assert f"\r\x1b[K{stage}" in shown, shown
    assert "outlines 7/7" in shown and "the model draws 7 glyphs" in shown
    assert shown.rstrip().splitlines()[-1].startswith("leans on")  # the line is cleared before the last words
    rc, quiet = _on_a_terminal(["-q", "style-transfer", ABEEZEE / "H.png", "-o", tmp_path / "g.ttf", "--chars", "HO"],
                               tmp_path)
    assert rc == 0 and quiet == "", quiet


def test_a_family_run_shows_the_weight_being_made(tmp_path):
    rc, shown = _on_a_terminal(["style-transfer", ABEEZEE / "H.png", "-o", tmp_path / "fam", "--chars", "HO",
                                "--weights", "400,700"], tmp_path)
    assert rc == 0, shown
    assert "weight 400 (Regular): outlines" in shown and "weight 700 (Bold): outlines" in shown
    assert "writing 2 fonts" in shown


def test_a_batch_shows_its_bar_from_the_start(tmp_path):
    root = tmp_path / "root"
    for name in ("alpha", "beta"):
        (root / name).mkdir(parents=True)
        for c in "HO":
            Image.open(ABEEZEE / f"{c}.png").save(root / name / f"{c}.png")
    rc, shown = _on_a_terminal(["vectorize", "--each", root, "-o", tmp_path / "out", "--jobs", "1"], tmp_path)
    assert rc == 0, shown
    assert "] 0/2  ETA --:--" in shown and "0/2  making alpha" in shown and "1/2  making beta" in shown
