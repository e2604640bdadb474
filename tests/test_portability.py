"""Where type designers work: no Linux-only call on the README's paths, workers spawned (never forked),
and a command line that answers ``--version`` and ``--help`` without importing torch."""

import os
import subprocess
import sys
from pathlib import Path

import click
import pytest
from click.testing import CliRunner
from fontTools.ttLib import TTFont

from glyph2vec import parallel
from glyph2vec.cli import main

from conftest import assert_valid_font

ROOT = Path(__file__).parent.parent
EXAMPLES = ROOT / "examples"


def _commands(group: click.Group, prefix=()):
    for name, cmd in group.commands.items():
        yield prefix + (name,)
        if isinstance(cmd, click.Group):
            yield from _commands(cmd, prefix + (name,))


def test_version_and_every_help_answer_without_importing_torch():
    """In a fresh interpreter: every command's --help (and --version) runs, and torch is never imported."""
    commands = [list(c) for c in _commands(main)]
    assert ["style-transfer"] in commands and ["train", "latent"] in commands and len(commands) >= 18
    script = (
        "import sys\n"
        "from click.testing import CliRunner\n"
        "from glyph2vec.cli import main\n"
        f"for args in [['--version'], ['--help']] + [c + ['--help'] for c in {commands!r}]:\n"
        "    r = CliRunner().invoke(main, args)\n"
        "    assert r.exit_code == 0 and ('Usage:' in r.output or 'version' in r.output), (args, r.output)\n"
        "    assert 'torch' not in sys.modules, args\n"
        "print('ok', len(sys.modules))\n")
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0 and r.stdout.startswith("ok"), r.stderr


def test_help_shows_defaults_read_from_the_configs():
    """The defaults come from the config dataclasses (one place), read without torch."""
    from glyph2vec.outlines.policy import CURVES
    from glyph2vec.learning.config import TrainConfig
    from glyph2vec.models.config import LatentTransferConfig

    r = CliRunner().invoke(main, ["train", "latent", "--help"], terminal_width=200)
    assert f"[default: {TrainConfig().steps}]" in r.output and f"[default: {TrainConfig().batch}; x>=1]" in r.output
    assert f"[default: {LatentTransferConfig().neighbours}; x>=1]" in r.output
    r = CliRunner().invoke(main, ["export", "--help"], terminal_width=200)
    assert f"[default: {CURVES['tolerance']:g} from a model's curves" in r.output


@pytest.fixture
def no_linux_calls(monkeypatch):
    """As on macOS or Windows with Python 3.11: no os.sched_getaffinity, no os.process_cpu_count."""
    monkeypatch.delattr(os, "sched_getaffinity", raising=False)
    monkeypatch.delattr(os, "process_cpu_count", raising=False)


@pytest.mark.workers
def test_usable_cpus_on_every_platform(monkeypatch, no_linux_calls):
    assert parallel.usable_cpus() == (os.cpu_count() or 1)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0}, raising=False)
    assert parallel.usable_cpus() == 1
    monkeypatch.setattr(os, "process_cpu_count", lambda: 3, raising=False)
    assert parallel.usable_cpus() == 3


@pytest.mark.workers
def test_workers_are_spawned_and_never_import_torch():
    with parallel.process_pool(1) as pool:
        method, has_torch = pool.submit(_worker_facts).result()
    assert method == "spawn" and not has_torch


def _worker_facts():
    import multiprocessing

    import glyph2vec.outlines.fit  # what an outline worker imports

    assert glyph2vec.outlines.fit.glyph_outline

    return multiprocessing.get_start_method(), "torch" in sys.modules


@pytest.fixture
def as_on_a_mac(no_linux_calls, monkeypatch):
    """No Linux-only calls, two CPUs, and a record of the spawned pools the commands start (the start
    method may not be changed by anything)."""
    import multiprocessing

    started = []
    real = parallel.process_pool
    monkeypatch.setattr(parallel, "process_pool", lambda n: started.append(n) or real(n))
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    monkeypatch.setattr(multiprocessing, "set_start_method", None)
    return started


@pytest.mark.workers
def test_readme_main_command_runs_as_on_a_mac(as_on_a_mac, tmp_path):
    """The README's main command (every character of the model: over PARALLEL_MIN_GLYPHS), its outlines fitted beside one
    spawned worker."""
    font = tmp_path / "font.ttf"
    r = CliRunner().invoke(main, ["style-transfer", str(EXAMPLES / "reference" / "R.png"), "-o", str(font),
                                  "--preview", str(tmp_path / "font.png")])
    assert r.exit_code == 0, r.output
    assert_valid_font(font)
    from glyph2vec.models.checkpoint import read_blob
    from glyph2vec.models.inference import default_transfer_checkpoint

    chars = read_blob(default_transfer_checkpoint())["config"]["chars"]  # every character the model draws
    assert len(TTFont(str(font)).getGlyphOrder()) == len(chars) + 2 and (tmp_path / "font.png").exists()
    assert as_on_a_mac == [1]


@pytest.mark.workers
def test_vectorize_runs_as_on_a_mac(as_on_a_mac, tmp_path):
    """vectorize's path (a sheet of 62 glyphs, read, followed and fitted beside one spawned worker, and a
    CFF font); a folder of images takes the same outline path after reading."""
    r = CliRunner().invoke(main, ["vectorize", str(EXAMPLES / "sheet" / "abeezee-sheet.jpg"), "-o", str(tmp_path / "s"),
                                  "--chars", "ABCDEFGHIJKLM NOPQRSTUVWXYZ abcdefghijklm nopqrstuvwxyz 0123456789",
                                  "--font", str(tmp_path / "s.otf")])
    assert r.exit_code == 0, r.output
    assert len(list((tmp_path / "s").glob("*.svg"))) == 62
    assert_valid_font(tmp_path / "s.otf")
    assert as_on_a_mac == [1]


@pytest.mark.workers
def test_export_runs_as_on_a_mac(as_on_a_mac, tmp_path):
    r = CliRunner().invoke(main, ["export", str(EXAMPLES / "shapes.json"), "-o", str(tmp_path / "shapes.ttf")])
    assert r.exit_code == 0, r.output
    assert_valid_font(tmp_path / "shapes.ttf")
    assert as_on_a_mac == []  # its 6 example shapes are fitted here: fewer than PARALLEL_MIN_GLYPHS


def test_the_entry_point_ends_with_the_commands_status_and_everything_it_printed(tmp_path):
    """The installed command ends the process itself once the command is over (no interpreter teardown):
    its status is the command's (0, 1 for a bad input, 2 for a usage error) and its output all there, even
    into a pipe closed early."""
    import subprocess
    import sys

    def run(*args, **kw):
        return subprocess.run([sys.executable, "-m", "glyph2vec", *args], capture_output=True, text=True,
                              cwd=tmp_path, **kw)

    ok = run("--version")
    assert ok.returncode == 0 and ok.stdout.strip().startswith("glyph2vec, version")
    bad = run("render", "missing.json", "-o", "out.png")
    assert bad.returncode == 1 and bad.stderr.strip() == "Error: missing.json: no such file"
    usage = run("render", "missing.json", "-o", "out.jpg")
    assert usage.returncode == 2 and "writes a PNG image; give a name ending in .png" in usage.stderr
    helped = run("vectorize", "--help")
    assert helped.returncode == 0 and helped.stdout.rstrip().endswith("Show this message and exit.")
    reader = subprocess.Popen([sys.executable, "-m", "glyph2vec", "--help"], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, cwd=tmp_path)
    first = reader.stdout.read(10)
    reader.stdout.close()  # a reader that stops early (| head)
    assert first == b"Usage: pyt" and reader.wait(timeout=30) in (0, 1) and b"Traceback" not in reader.stderr.read()
    from glyph2vec.__main__ import _status

    assert [_status(None), _status(3)] == [0, 3]
