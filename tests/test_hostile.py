"""Hostile files, schedulers and full disks: no write outside the output, nothing overwritten without
--force, atomic writes, SIGTERM handled as Ctrl-C, no worker outliving its parent, one batch at a time
on a folder, bounded work, one-line errors for ordinary faults, inputs read as they are meant."""

import json
import math
import os
import signal
import subprocess
import sys
import time
import unicodedata
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

from glyph2vec import files, limits
from glyph2vec.cli import main
from glyph2vec.errors import Glyph2vecError, InputError
from glyph2vec.jobs import batch
from glyph2vec.shapes.curves import Curves, CurvesError, example_shapes, load_curves, save_curves

ROOT = Path(__file__).parent.parent
ABEEZEE = ROOT / "examples" / "abeezee"
SHAPES = ROOT / "examples" / "shapes.json"
HOSTILE_KEYS = ["/tmp/evil", "../../evil", "..", ".", "Ab", "ÄÖ", "C:\\evil", "a/b", "~root", "\\\\server\\x",
                "con", "A:", "é"]


def _all_files(top: Path) -> set[Path]:
    return {p for p in top.rglob("*") if p.is_file()}


def _hostile_curves(path: Path, keys=HOSTILE_KEYS) -> Path:
    shape = example_shapes()["H"]
    save_curves(Curves({k: shape for k in keys}), path)
    return path


# --------------------------------------------------------------------------- every write stays inside its output


@pytest.mark.parametrize("key", HOSTILE_KEYS + ["A", "a", "1", "fi", "a 1", "U+0041"])
def test_a_glyph_key_names_a_file_inside_its_folder_whatever_it_holds(tmp_path, key):
    path = files.glyph_file(tmp_path, key, ".svg")
    assert path.parent == tmp_path and path.resolve().parent == tmp_path.resolve()
    stem = path.name[:-4]
    assert stem and not stem.startswith(".") and ".." not in stem and "/" not in stem and "\\" not in stem
    assert all(c.isascii() and (c.isalnum() or c in "_+.") for c in stem)


@given(st.text(min_size=1, max_size=40))
@settings(max_examples=300, deadline=None)
def test_fuzzed_glyph_keys_are_refused_or_stay_in_the_folder(key):
    folder = Path("/out/svgs")
    try:
        path = files.glyph_file(folder, key, ".svg")
    except InputError:
        return
    assert path.parent == folder and os.path.normpath(path).startswith(str(folder) + os.sep)


def test_a_glyph_key_too_long_for_a_file_name_is_one_line():
    with pytest.raises(InputError, match="file name would be"):
        files.key_stem("é" * 100)
    with pytest.raises(InputError, match="not one character"):
        files.file_stem("Ab")


def test_a_curves_file_with_hostile_keys_writes_svgs_and_a_ufo_only_inside_the_output(tmp_path):
    victim = tmp_path / "victim"
    victim.mkdir()
    (victim / "evil.svg").write_text("keep")
    curves = _hostile_curves(tmp_path / "hostile.json", HOSTILE_KEYS + ["../victim/evil"])
    before = _all_files(tmp_path)
    r = CliRunner().invoke(main, ["export", str(curves), "-o", str(tmp_path / "svgs")])
    assert r.exit_code == 0, r.output
    new = _all_files(tmp_path) - before
    assert new and all((tmp_path / "svgs") in p.parents for p in new)
    assert len(new) == len(HOSTILE_KEYS) + 1  # every key its own file
    assert (victim / "evil.svg").read_text() == "keep"
    r = CliRunner().invoke(main, ["export", str(curves), "-o", str(tmp_path / "f.ufo"), "--no-kern"])
    assert r.exit_code == 0, r.output
    assert all((tmp_path / "f.ufo") in p.parents for p in _all_files(tmp_path) - before - new)


def test_a_curves_file_saved_with_hostile_keys_is_one_file(tmp_path):
    save_curves(Curves({k: example_shapes()["H"] for k in HOSTILE_KEYS}), tmp_path / "c.json")
    assert [p.name for p in tmp_path.iterdir()] == ["c.json"]
    assert sorted(load_curves(tmp_path / "c.json").glyphs) == sorted(HOSTILE_KEYS)


def _fuzz_doc(draw):
    keys = draw(st.lists(st.text(min_size=1, max_size=12), min_size=1, max_size=3, unique=True))
    v, p = draw(st.sampled_from([(16, 6), (2, 3), (65, 6), (16, 17), (0, 6)]))
    number = st.one_of(st.floats(-2, 2), st.sampled_from([1e9, -1e30, 0.0, 0.5]),
                       st.sampled_from(["nan", None, "1"]))
    fill = draw(number)
    shape = example_shapes()["H"].tolist() if (v, p) == (16, 6) and draw(st.booleans()) else \
        [[[fill] * 6] * p] * v
    return {"format": "glyph2vec-curves", "format_version": draw(st.sampled_from([1, 1, "1", 2])), "v": v, "p": p,
            "convention": {"version": 1}, "glyphs": {k: shape for k in keys}}


@given(st.composite(_fuzz_doc)())
@settings(max_examples=12, deadline=None, suppress_health_check=list(HealthCheck))
def test_fuzzed_curves_files_write_nothing_outside_the_output_or_fail_in_one_line(tmp_path_factory, doc):
    tmp = tmp_path_factory.mktemp("fuzz")
    src = tmp / "in.json"
    src.write_text(json.dumps(doc))
    r = CliRunner().invoke(main, ["export", str(src), "-o", str(tmp / "out")])
    assert r.exit_code in (0, 1), r.output
    assert r.exception is None or isinstance(r.exception, SystemExit), r.output
    assert all((tmp / "out") in p.parents for p in _all_files(tmp) - {src})
    if r.exit_code == 1:
        assert len(r.output.strip().splitlines()) == 1 and r.output.startswith("Error: ")


def _ufo(path: Path, points, name="A", unicode=0x41):
    import ufoLib2

    font = ufoLib2.Font()
    g = font.newGlyph(name)
    g.unicodes = [unicode]
    g.width = 600
    pen = g.getPen()
    pen.moveTo(points[0])
    for pt in points[1:]:
        pen.lineTo(pt)
    pen.closePath()
    font.save(path)
    return path


@pytest.mark.parametrize("points,message", [
    ([(0, 0), (0, math.nan), (500, 700)], "not a number"),
    ([(0, 0), (0, math.inf), (500, 700)], "not a number"),
    ([(0, 0), (0, 1e9), (500, 700)], "units from the origin"),
])
def test_a_ufo_with_points_no_font_can_hold_is_one_line(tmp_path, points, message):
    ufo = _ufo(tmp_path / "bad.ufo", points)
    r = CliRunner().invoke(main, ["export", str(ufo), "-o", str(tmp_path / "f.ttf")])
    assert r.exit_code == 1 and message in r.output and "Traceback" not in r.output
    assert not (tmp_path / "f.ttf").exists()


def test_a_ufo_glyph_of_too_many_points_is_refused(tmp_path, monkeypatch):
    from glyph2vec.fonts import ufo as ufo_module

    monkeypatch.setattr(ufo_module, "MAX_POINTS", 10)
    ufo = _ufo(tmp_path / "big.ufo", [(i, (i * 37) % 700) for i in range(11)])
    with pytest.raises(ufo_module.UFOError, match="11 points; at most 10"):
        ufo_module.read_ufo(ufo)


# --------------------------------------------------------------------------- nothing overwritten without --force


def test_a_summary_or_a_report_is_not_written_over_without_force(tmp_path):
    root = tmp_path / "root"
    (root / "alpha").mkdir(parents=True)
    Image.open(ABEEZEE / "H.png").save(root / "alpha" / "H.png")
    notes = tmp_path / "notes.csv"
    notes.write_text("my own notes")
    out = tmp_path / "out"
    runner = CliRunner()
    r = runner.invoke(main, ["vectorize", "--each", str(root), "-o", str(out), "--summary", str(notes)])
    assert r.exit_code == 1 and "not a batch's summary (use --force" in r.output
    assert notes.read_text() == "my own notes" and not out.exists()
    r = runner.invoke(main, ["vectorize", "--each", str(root), "-o", str(out), "--summary", str(out / "alpha.ttf")])
    assert r.exit_code == 1 and "is the output of the font alpha" in r.output
    report = tmp_path / "report.json"
    report.write_text("{}")
    r = runner.invoke(main, ["style-transfer", str(ABEEZEE / "H.png"), "-o", str(tmp_path / "f.ttf"),
                             "--json", str(report)])
    assert r.exit_code == 1 and "report.json: already exists" in r.output and report.read_text() == "{}"
    r = runner.invoke(main, ["evaluate", "topology", "--data", str(tmp_path / "none.npz"), "--json", str(report)])
    assert r.exit_code == 1 and "report.json: already exists" in r.output


def test_an_output_that_is_holds_or_lies_in_an_input_is_refused(tmp_path):
    glyphs = tmp_path / "glyphs"
    glyphs.mkdir()
    Image.open(ABEEZEE / "H.png").save(glyphs / "H.png")
    runner = CliRunner()
    for args, message in [
        (["vectorize", str(glyphs), "-o", str(glyphs), "--force"], "is the input"),
        (["vectorize", str(glyphs), "-o", str(glyphs / "svgs")], "lies inside the input folder"),
        (["vectorize", str(glyphs / "H.png"), "-o", str(tmp_path)], "holds the input"),
        (["vectorize", str(glyphs / "H.png"), "-o", str(tmp_path / "o"), "--font", str(glyphs / "H.png"),
          "--force"], "is the input"),
        (["vectorize", str(glyphs), "-o", str(tmp_path / "o"), "--font", str(glyphs / "f.ttf")],
         "lies inside the input folder"),
        (["vectorize", "--each", str(tmp_path), "-o", str(tmp_path), "--force"], "is the input"),
        (["vectorize", "--each", str(glyphs), "-o", str(tmp_path), "--force"], "holds the input"),
        (["preprocess", str(glyphs), "-o", str(glyphs), "--force"], "is the input"),
        (["style-transfer", str(glyphs / "H.png"), "-o", str(glyphs / "H.png"), "--format", "ttf", "--force"],
         "is the input"),
    ]:
        r = runner.invoke(main, args)
        assert r.exit_code == 1 and message in r.output, (args, r.output)
    assert sorted(p.name for p in glyphs.iterdir()) == ["H.png"]


# --------------------------------------------------------------------------- atomic writes


def test_a_png_interrupted_while_written_leaves_the_old_one_whole(tmp_path, monkeypatch):
    from glyph2vec.shapes.raster import save_png

    out = tmp_path / "r.png"
    out.write_bytes(b"the old image")

    def stop(fd):
        raise KeyboardInterrupt

    monkeypatch.setattr(files.os, "fsync", stop)
    with pytest.raises(KeyboardInterrupt):
        save_png(np.ones((8, 8), np.float32), out)
    assert out.read_bytes() == b"the old image" and [p.name for p in tmp_path.iterdir()] == ["r.png"]


# --------------------------------------------------------------------------- stops from outside


def _descendants(pid: int) -> set[int]:
    """Every process below ``pid`` (Linux's /proc)."""
    parents = {}
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            parents[int(d.name)] = int(stat.rsplit(")", 1)[1].split()[1])
    found, todo = set(), [pid]
    while todo:
        p = todo.pop()
        kids = {c for c, pp in parents.items() if pp == p}
        found |= kids
        todo += list(kids)
    return found


def _workers(pid: int) -> set[int]:
    """The spawned worker processes below ``pid`` (not multiprocessing's resource tracker)."""
    found = set()
    for p in _descendants(pid):
        try:
            cmd = Path(f"/proc/{p}/cmdline").read_bytes()
        except OSError:
            continue
        if b"spawn_main" in cmd:
            found.add(p)
    return found


def _alive(pids) -> set[int]:
    return {p for p in pids if Path(f"/proc/{p}").exists() and "zombie" not in _state(p)}


def _state(pid: int) -> str:
    try:
        return (Path(f"/proc/{pid}/status").read_text().split("State:")[1].splitlines()[0]).lower()
    except (OSError, IndexError):
        return "zombie"


def _wait_for(cond, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.1)
    return False


def _start(args, cwd) -> subprocess.Popen:
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    return subprocess.Popen([sys.executable, "-m", "glyph2vec", *args], cwd=cwd, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _archive(root: Path, n: int) -> Path:
    for i in range(n):
        (root / f"f{i}").mkdir(parents=True)
        for c in "HON":
            Image.open(ABEEZEE / f"{c}.png").save(root / f"f{i}" / f"{c}.png")
    return root


linux_only = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads processes from /proc (Linux)")


def _stopped(args, cwd: Path, sig: int, workers: int, ready=lambda: True) -> tuple:
    """Run a command, and once ``workers`` spawned workers are up and ``ready()`` holds, send it ``sig``:
    (its exit status, its stderr, the processes that were below it)."""
    proc = _start(args, cwd)
    try:
        assert _wait_for(lambda: len(_workers(proc.pid)) >= workers, 60), "the workers never started"
        kids = _descendants(proc.pid)
        assert _wait_for(ready, 120), "what was waited for never came"
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    return proc.returncode, err, kids


@linux_only
@pytest.mark.workers
def test_sigterm_of_a_two_worker_batch_stops_it_like_ctrl_c(tmp_path):
    """Exit 143 with a message, the fonts done so far whole and in the summary, no staging, no process left."""
    root, out = _archive(tmp_path / "root", 8), tmp_path / "out"
    rc, err, kids = _stopped(["vectorize", "--each", str(root), "-o", str(out), "--jobs", "2"], tmp_path,
                             signal.SIGTERM, 2, lambda: any(out.glob("*.ttf")))
    assert rc == 143 and "stopped (SIGTERM)" in err and "Traceback" not in err, err
    rows = [r.split(",") for r in (out / "summary.csv").read_text().splitlines()[1:]]
    statuses = [r[3] for r in rows]
    assert len(rows) == 8 and "written" in statuses and set(statuses) <= {"written", "not done"}, rows
    assert all((out / f"{r[0]}.ttf").stat().st_size > 0 for r in rows if r[3] == "written")
    assert not [p for p in out.rglob("*") if p.name.endswith((".stage", ".partial", ".tmp"))]
    assert _wait_for(lambda: not _alive(kids), 5), f"workers left: {_alive(kids)}"


@linux_only
@pytest.mark.workers
def test_workers_end_within_seconds_when_their_parent_is_killed(tmp_path):
    root, out = _archive(tmp_path / "root", 3), tmp_path / "out"
    _, _, kids = _stopped(["vectorize", "--each", str(root), "-o", str(out), "--jobs", "2"], tmp_path,
                          signal.SIGKILL, 2, lambda: time.sleep(1.0) or True)  # at work
    assert _wait_for(lambda: not _alive(kids), 5), f"workers outlived their parent: {_alive(kids)}"


@linux_only
@pytest.mark.workers
def test_sigterm_of_a_style_transfer_leaves_no_staging_and_no_worker(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    rc, err, kids = _stopped(["style-transfer", str(ABEEZEE / "H.png"), "-o", str(out / "f.ttf"), "--svg-dir",
                              str(out / "svgs"), "--jobs", "2"], tmp_path, signal.SIGTERM, 1)
    assert rc in (143, 0), err  # 0: it had finished before the stop came
    if rc == 143:
        assert "stopped (SIGTERM)" in err and "Traceback" not in err
        assert (out / "f.ttf").exists() == (out / "svgs").exists()  # written together, or neither
    assert not [p for p in out.rglob("*") if p.name.startswith(".")]
    assert _wait_for(lambda: not _alive(kids), 5), f"workers left: {_alive(kids)}"


def test_a_stop_while_outputs_are_written_comes_after_them():
    from glyph2vec.interrupts import Interrupted, stops_deferred

    written = []
    with pytest.raises(Interrupted) as stop:
        with stops_deferred():
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.05)
            written.append("everything")
    assert written == ["everything"] and stop.value.exit_status == 143


# --------------------------------------------------------------------------- one batch at a time


def test_a_second_batch_on_a_folder_is_refused_and_a_dead_ones_lock_taken_over(tmp_path):
    from glyph2vec.files import LockedError

    out = tmp_path / "out"
    (out / batch.STATE_DIR).mkdir(parents=True)
    holder = subprocess.Popen([sys.executable, "-c", (
        "import sys, time; from glyph2vec.jobs.batch import batch_lock\n"
        f"with batch_lock({str(out)!r}):\n    print('held', flush=True); time.sleep(60)")],
        stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(LockedError, match=rf"another batch \(pid {holder.pid}\) is writing here"):
            with batch.batch_lock(out):
                pass
        with pytest.raises(LockedError, match="a batch of the whole folder"):
            with batch.batch_lock(out, (1, 2)):
                pass
    finally:
        holder.kill()
        holder.wait()
    with batch.batch_lock(out):  # its process is gone: the lock is free
        pass
    with batch.batch_lock(out, (1, 2)), batch.batch_lock(out, (2, 2)):  # shares run side by side
        with pytest.raises(LockedError, match="share 1/2"):
            with batch.batch_lock(out, (1, 2)):
                pass
        with pytest.raises(LockedError):
            with batch.batch_lock(out):
                pass


# --------------------------------------------------------------------------- bounds on work


def test_bounds_on_work_are_one_line_each(tmp_path, monkeypatch):
    doc = json.loads(Path(SHAPES).read_text())
    doc.update(v=limits.MAX_PRIMITIVES + 1)
    (tmp_path / "many.json").write_text(json.dumps(doc))
    with pytest.raises(CurvesError, match=f"at most {limits.MAX_PRIMITIVES} shapes"):
        load_curves(tmp_path / "many.json")
    with pytest.raises(CurvesError, match="parameters over"):
        Curves({"A": np.full((16, 6, 6), 2 * limits.MAX_COEFFICIENT, np.float32)})
    from glyph2vec.shapes import curves as curves_module

    monkeypatch.setattr(curves_module, "MAX_CURVES_FILE_BYTES", 100)
    with pytest.raises(CurvesError, match="too large a curves file"):
        load_curves(SHAPES)
    runner = CliRunner()
    r = runner.invoke(main, ["render", str(SHAPES), "--size", str(limits.MAX_IMAGE_SIDE + 1), "-o",
                             str(tmp_path / "r.png")])
    assert r.exit_code == 2 and f"{limits.MAX_IMAGE_SIDE}" in r.output
    r = runner.invoke(main, ["interpolate", str(ABEEZEE / "H.png"), str(ABEEZEE / "O.png"), "--steps", "256",
                             "--size", "1024", "-o", str(tmp_path / "s.png")])
    assert r.exit_code == 2 and "million pixels" in r.output
    assert not list(tmp_path.glob("*.png"))


def test_a_poster_sized_render_is_drawn_in_bands_the_same_as_whole():
    from glyph2vec.shapes import raster

    P = example_shapes()["O"]
    whole = raster.coverage(P, 256)
    before = raster.BAND_PIXELS
    try:
        raster.BAND_PIXELS = 256 * 40  # bands of 40 rows (a multiple of the cell)
        banded = raster.coverage(P, 256)
    finally:
        raster.BAND_PIXELS = before
    assert np.array_equal(whole, banded)


# --------------------------------------------------------------------------- ordinary faults: one line


def _one_line_error(r) -> None:
    assert r.exit_code == 1, r.output
    assert r.exception is None or isinstance(r.exception, SystemExit), r.output
    assert "Traceback" not in r.output and r.output.startswith("Error: ") and len(r.output.strip().splitlines()) == 1


@pytest.fixture
def small_disk(tmp_path):
    """A 256 KB tmpfs (a full disk after a few files), unmounted after the test."""
    mnt = tmp_path / "disk"
    mnt.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(mnt)],
                      capture_output=True).returncode != 0:
        pytest.skip("cannot mount a small tmpfs here (needs root on Linux)")
    yield mnt
    subprocess.run(["umount", "-l", str(mnt)], capture_output=True)


def test_a_full_disk_is_one_line_and_leaves_no_partial_file(small_disk, tmp_path):
    (small_disk / "filler").write_bytes(b"\0" * (256 * 1024 - 3000))
    r = CliRunner().invoke(main, ["export", str(SHAPES), "-o", str(small_disk / "f.ttf")])
    _one_line_error(r)
    assert "No space left on device" in r.output
    assert sorted(p.name for p in small_disk.iterdir()) == ["filler"]


def test_a_full_disk_fails_the_font_and_the_batch_goes_on(small_disk, tmp_path):
    from test_batch import Copy, _fake_root

    root = _fake_root(tmp_path, ["a", "b"])
    (root / "a" / "x.png").write_bytes(b"\0" * 400_000)  # a's copy does not fit on the disk
    results = batch.run_batch(batch.find_fonts(root), small_disk / "out", Copy())
    assert [r.status for r in results] == ["failed", "written"]
    assert "No space left on device" in results[0].message
    assert not list((small_disk / "out" / batch.STATE_DIR).glob("*.stage"))


def test_ordinary_faults_are_one_line(tmp_path):
    runner = CliRunner()
    (tmp_path / "a_file").write_text("x")
    _one_line_error(runner.invoke(main, ["render", str(SHAPES), "-o", str(tmp_path / "a_file" / "r.png")]))
    _one_line_error(runner.invoke(main, ["export", str(SHAPES), "-o", str(tmp_path / "a_file" / "svgs")]))
    r = runner.invoke(main, ["render", str(SHAPES), "-o", str(tmp_path / "noext")])
    assert r.exit_code == 2 and "ending in .png" in r.output and not (tmp_path / "noext").exists()
    runner.invoke(main, ["export", str(SHAPES), "-o", str(tmp_path / "f.ttf")])
    data = (tmp_path / "f.ttf").read_bytes()
    (tmp_path / "cut.ttf").write_bytes(data[:len(data) // 2])
    r = runner.invoke(main, ["specimen", str(tmp_path / "cut.ttf"), "-o", str(tmp_path / "s.png")])
    _one_line_error(r)
    assert "truncated or corrupt" in r.output
    rng = np.random.default_rng(0)
    for k in range(5):
        bad = bytearray(data)
        for i in rng.integers(0, len(bad), 40):
            bad[i] = int(rng.integers(0, 256))
        (tmp_path / "bad.ttf").write_bytes(bytes(bad))
        r = runner.invoke(main, ["specimen", str(tmp_path / "bad.ttf"), "-o", str(tmp_path / f"s{k}.png")])
        assert r.exit_code in (0, 1) and (r.exception is None or isinstance(r.exception, SystemExit)), r.output
    r = runner.invoke(main, ["specimen", str(tmp_path / "f.ttf"), "-o", str(tmp_path / "own.png")])
    assert r.exit_code == 0, r.output


def test_names_no_format_can_hold(tmp_path):
    from fontTools.ttLib import TTFont

    runner = CliRunner()
    r = runner.invoke(main, ["export", str(SHAPES), "-o", str(tmp_path / "e.otf"), "--family", "Fun 😀 Face"])
    assert r.exit_code == 0, r.output
    font = TTFont(tmp_path / "e.otf")
    assert font["name"].getDebugName(1) == "Fun 😀 Face" and font["name"].getDebugName(6) == "FunFace-Regular"
    assert font["CFF "].cff.topDictIndex[0].FullName.isascii()
    r = runner.invoke(main, ["export", str(SHAPES), "-o", str(tmp_path / "c.ufo"), "--family", "A\tB"])
    assert r.exit_code == 2 and "control character U+0009" in r.output and not (tmp_path / "c.ufo").exists()
    r = runner.invoke(main, ["export", str(SHAPES), "-o", str(tmp_path / "l.ttf"), "--family", "x" * 300])
    assert r.exit_code == 0 and "cut to 63" in r.output
    assert len(TTFont(tmp_path / "l.ttf")["name"].getDebugName(6)) == 63
    r = runner.invoke(main, ["export", str(SHAPES), "-o", str(tmp_path / "n.ttf"), "--family", ""])
    assert r.exit_code == 2 and "empty" in r.output


# --------------------------------------------------------------------------- inputs read right


def test_a_photo_is_turned_upright_by_its_exif_orientation(tmp_path):
    from glyph2vec.images.normalize import read_image

    im = Image.new("L", (200, 100), 255)  # stored sideways: 200 wide, 100 tall
    exif = Image.Exif()
    exif[0x0112] = 6  # "rotate 90 CW to view"
    im.save(tmp_path / "photo.jpg", exif=exif.tobytes())
    assert read_image(tmp_path / "photo.jpg").shape == (200, 100)


def test_an_animated_image_is_refused(tmp_path):
    from glyph2vec.images.normalize import read_image

    frames = [Image.new("L", (50, 50), 255), Image.new("L", (50, 50), 0)]
    frames[0].save(tmp_path / "a.gif", save_all=True, append_images=frames[1:])
    with pytest.raises(InputError, match="holds 2 frames"):
        read_image(tmp_path / "a.gif")


def test_a_decomposed_file_name_reads_as_its_letter():
    assert files.char_from_stem(unicodedata.normalize("NFD", "é")) == "é"


def test_links_are_not_followed_out_of_a_folder_and_a_file_is_read_once(tmp_path):
    from glyph2vec.images.normalize import collect_images

    outside = tmp_path / "outside.png"
    Image.new("L", (8, 8)).save(outside)
    glyphs = tmp_path / "glyphs"
    glyphs.mkdir()
    Image.new("L", (8, 8)).save(glyphs / "A.png")
    (glyphs / "B.png").symlink_to(outside)
    (glyphs / "C.png").symlink_to(glyphs / "A.png")
    (glyphs / "loop").symlink_to(glyphs)
    assert collect_images([glyphs]) == [glyphs / "A.png"]
    assert collect_images([glyphs / "A.png", glyphs / "A.png", glyphs]) == [glyphs / "A.png"]
    root = tmp_path / "root"
    (root / "f").mkdir(parents=True)
    Image.new("L", (8, 8)).save(root / "f" / "A.png")
    (root / "loop").symlink_to(root)
    (root / "out").symlink_to(tmp_path)
    (root / "g").symlink_to(root / "f")  # inside the root: followed
    assert [f.name for f in batch.find_fonts(root)] == ["f", "g"]


def test_a_small_letter_on_a_large_page_is_read(tmp_path):
    from glyph2vec.images.normalize import load_glyph_image

    page = Image.new("L", (3000, 3000), 255)
    page.paste(Image.open(ABEEZEE / "H.png").convert("L").resize((40, 60)), (1500, 1500))
    page.save(tmp_path / "H.png")
    glyph = load_glyph_image(tmp_path / "H.png")
    assert glyph.min() < 0.5


# --------------------------------------------------------------------------- messages


def test_the_messages_say_what_is_wrong(tmp_path):
    runner = CliRunner()
    r = runner.invoke(main, ["style-transfer", str(ABEEZEE / "H.png"), "-o", str(tmp_path / "f.ttf"), "--chars",
                             "nosuchset"])
    assert r.exit_code == 2 and "not a set name" in r.output
    r = runner.invoke(main, ["template", "-o", str(tmp_path / "t.pdf"), "--chars", "nosuchset"])
    assert r.exit_code == 2 and "not a set name" in r.output
    r = runner.invoke(main, ["template", "-o", str(tmp_path / "t.pdf"), "--cell", "1000"])
    assert r.exit_code == 2 and "--cell 1000" in r.output
    doc = json.loads(SHAPES.read_text())
    doc["format_version"] = "1"
    (tmp_path / "s.json").write_text(json.dumps(doc))
    with pytest.raises(CurvesError, match=r'version "1" \(a string\), expected the number 1'):
        load_curves(tmp_path / "s.json")
    assert not list(tmp_path.glob("*.ttf")) and not list(tmp_path.glob("*.pdf"))


def test_sighup_and_sigterm_raise_the_stop_with_their_exit_status():
    from glyph2vec.interrupts import Interrupted, stops_raised

    for name, status in (("SIGHUP", 129), ("SIGTERM", 143), ("SIGINT", 130)):
        if not hasattr(signal, name):
            continue
        before = signal.getsignal(getattr(signal, name))
        with pytest.raises(Interrupted) as stop:
            with stops_raised():
                os.kill(os.getpid(), getattr(signal, name))
                time.sleep(1.0)
        assert stop.value.exit_status == status and stop.value.name == name
        assert signal.getsignal(getattr(signal, name)) == before  # put back afterwards


def test_a_sheet_with_hostile_letters_writes_only_inside_its_output(tmp_path):
    """A sheet's letters name its SVGs (and label its preview) through the same safe names."""
    sheet = ROOT / "examples" / "sheet" / "abeezee-sheet.jpg"
    from glyph2vec.images.sheet import split_sheet
    from glyph2vec.images.normalize import read_image

    n = len(split_sheet(read_image(sheet), str(sheet)).glyphs)
    hostile = ["/", ".", "\\", "~", ":", "*", "?", '"', "<", ">", "|", "{..}"]
    chars = " ".join((hostile * (n // len(hostile) + 1))[:n - 1]) + " ." if n > 1 else "/"
    before = _all_files(tmp_path)
    r = CliRunner().invoke(main, ["vectorize", str(sheet), "-o", str(tmp_path / "out"), "--chars", chars,
                                  "--preview", str(tmp_path / "preview.png")])
    assert r.exit_code in (0, 1), r.output
    new = _all_files(tmp_path) - before
    assert new and all((tmp_path / "out") in p.parents or p == tmp_path / "preview.png" for p in new), new


@linux_only
def test_staging_left_by_a_killed_process_is_swept_by_the_next_write(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True).stdout.strip()
    (tmp_path / f".f.ttf.{dead}.abc.tmp").write_bytes(b"half a font")
    (tmp_path / f".svgs.{dead}.abc.partial").mkdir()
    mine = tmp_path / f".f.ttf.{os.getpid()}.xyz.tmp"  # a live process's (this one's) is kept
    mine.write_bytes(b"in use")
    files.write_atomic(tmp_path / "f.ttf", b"font")
    with files.staged_folder(tmp_path / "svgs") as stage:
        (stage / "a.svg").write_text("<svg/>")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["f.ttf", "svgs", mine.name])


_NAME = st.text(st.characters(blacklist_categories=("Cs",)), min_size=1, max_size=12)
_COORD = st.one_of(*[st.floats(-100, 800)] * 8, st.sampled_from([math.nan, math.inf, -math.inf, 1e12, 0.0]))
_CODE = st.one_of(st.integers(0x21, 0x7E), st.integers(0xA0, 0x17F), st.integers(0, 0x10FFFF))


@given(st.lists(st.tuples(_NAME, _CODE, st.lists(st.tuples(_COORD, _COORD), min_size=3,
                                                                     max_size=6)), min_size=1, max_size=3),
       st.sampled_from(["svgs", "f.ufo", "f.ttf"]))
@settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))
def test_fuzzed_ufos_write_nothing_outside_the_output_or_fail_in_one_line(tmp_path_factory, glyphs, target):
    import ufoLib2

    tmp = tmp_path_factory.mktemp("ufo")
    font = ufoLib2.Font()
    for name, cp, points in glyphs:
        if name in font or name in (".notdef",):
            continue
        g = font.newGlyph(name)
        g.unicodes, g.width = [cp], 600
        pen = g.getPen()
        pen.moveTo(points[0])
        for pt in points[1:]:
            pen.lineTo(pt)
        pen.closePath()
    try:
        font.save(tmp / "in.ufo")
    except Exception:  # noqa: BLE001 - a UFO that ufoLib2 itself will not write is no input
        return
    before = _all_files(tmp)
    r = CliRunner().invoke(main, ["export", str(tmp / "in.ufo"), "-o", str(tmp / target), "--no-hint"])
    assert r.exception is None or isinstance(r.exception, SystemExit), r.output
    assert r.exit_code in (0, 1), r.output
    if r.exit_code == 1:
        assert r.output.startswith("Error: ") and len(r.output.strip().splitlines()) == 1, r.output
    assert all(tmp / target in p.parents or p == tmp / target for p in _all_files(tmp) - before)


def test_export_into_a_folder_keeps_other_files_and_refuses_its_own_names_without_force(tmp_path):
    out = tmp_path / "svgs"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    r = CliRunner().invoke(main, ["export", str(SHAPES), "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert (out / "notes.txt").read_text() == "mine" and (out / "O_.svg").exists()
    (out / "O_.svg").write_text("edited by hand")
    r = CliRunner().invoke(main, ["export", str(SHAPES), "-o", str(out)])
    assert r.exit_code == 1 and ".svg: already exists (use --force" in r.output
    assert (out / "O_.svg").read_text() == "edited by hand"
    r = CliRunner().invoke(main, ["export", str(SHAPES), "-o", str(out), "--force"])
    assert r.exit_code == 0 and (out / "O_.svg").read_text().startswith("<svg")
