"""Batches (``vectorize --each``, ``style-transfer --each``): a bad font does not stop the others, an
interrupted batch finishes where it stopped without rewriting what was done, shards share the fonts
out exactly once, the log is one line a font, and the summary says what is on disk."""

import csv
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

import pytest
from click.testing import CliRunner

from glyph2vec.cli import main
from glyph2vec.errors import InputError
from glyph2vec.jobs import batch
from glyph2vec.jobs.report import JobReport

from conftest import assert_valid_font

ROOT = Path(__file__).parent.parent
ABEEZEE = ROOT / "examples" / "abeezee"
LETTERS = ("H", "O", "N")  # stems, a bowl and a diagonal: enough for a font, fast to convert


def _summary(path: Path) -> list[dict]:
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _font_folder(path: Path, letters=LETTERS) -> Path:
    path.mkdir(parents=True)
    for c in letters:
        shutil.copy(ABEEZEE / f"{c}.png", path / f"{c}.png")
    return path


@pytest.fixture
def archive(tmp_path) -> Path:
    """Three fonts of glyph folders, one of them with nothing readable in it."""
    root = tmp_path / "archive"
    _font_folder(root / "alpha")
    _font_folder(root / "beta", ("H", "O"))
    (root / "broken").mkdir()
    (root / "broken" / "A.png").write_bytes(b"this is not a PNG")
    (root / "notes.txt").write_text("not an image, not a font")
    return root


# --------------------------------------------------------------------------- the command


def test_a_bad_font_is_listed_the_others_written_and_the_summary_says_so(archive, tmp_path):
    out = tmp_path / "fonts"
    r = CliRunner().invoke(main, ["vectorize", "--each", str(archive), "-o", str(out), "--jobs", "1"])
    assert r.exit_code == 1, r.output
    log = [line for line in r.output.splitlines() if line.startswith("[")]
    assert len(log) == 3, r.output  # not a terminal: one line a font, in name order
    assert log[0].startswith("[1/3] alpha: 3 glyphs") and log[1].startswith("[2/3] beta: 2 glyphs")
    assert log[2].startswith("[3/3] broken: failed: ") and "broken" in log[2] and "A.png" in log[2]
    assert "3 fonts: 2 written, 0 skipped, 1 failed" in r.output
    for name, n in (("alpha", 3), ("beta", 2)):
        assert_valid_font(out / f"{name}.ttf")
        assert sorted(p.name for p in (out / name).iterdir()) == sorted(
            ["curves.json"] + [f"{c}_.svg" if c.isupper() else f"{c}.svg" for c in LETTERS[:n]])
    assert not (out / "broken").exists() and not (out / "broken.ttf").exists()
    rows = _summary(out / "summary.csv")
    assert [(row["name"], row["status"], row["glyphs"]) for row in rows] == [
        ("alpha", "written", "3"), ("beta", "written", "2"), ("broken", "failed", "0")]
    for row in rows:
        assert Path(row["output"]).exists() == (row["status"] == "written")
        assert Path(row["input"]) == archive / row["name"]
    assert "A.png" in rows[2]["message"]
    assert not list((out / batch.STATE_DIR).glob("*.stage"))


def test_a_batch_font_is_the_font_of_a_single_call_byte_for_byte(archive, tmp_path):
    """--each changes how many fonts a call makes, not what a font is (the family names the font)."""
    runner = CliRunner()
    shutil.rmtree(archive / "broken")
    runner.invoke(main, ["vectorize", "--each", str(archive), "-o", str(tmp_path / "batch"), "--jobs", "1"])
    single = tmp_path / "single"
    single.mkdir()
    r = runner.invoke(main, ["vectorize", str(archive / "alpha"), "-o", str(single / "alpha"), "--font",
                             str(single / "alpha.ttf"), "--family", "Glyph2vec alpha"])
    assert r.exit_code == 0, r.output
    assert (single / "alpha.ttf").read_bytes() == (tmp_path / "batch" / "alpha.ttf").read_bytes()
    for svg in (single / "alpha").iterdir():
        assert svg.read_bytes() == (tmp_path / "batch" / "alpha" / svg.name).read_bytes()


def test_a_second_run_skips_what_is_done_and_refuses_what_it_did_not_write(archive, tmp_path):
    out = tmp_path / "fonts"
    runner = CliRunner()
    runner.invoke(main, ["vectorize", "--each", str(archive), "-o", str(out), "--jobs", "1"])
    stamps = {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in out.glob("*.ttf")}
    (archive / "broken" / "A.png").unlink()
    _font_folder(archive / "gamma")
    shutil.copy(ABEEZEE / "A.png", archive / "broken" / "A.png")  # the broken one mended
    (out / "gamma.ttf").write_bytes(b"a designer's own file")  # in the way of a new font
    r = runner.invoke(main, ["vectorize", "--each", str(archive), "-o", str(out), "--jobs", "1"])
    assert r.exit_code == 1
    statuses = {row["name"]: row["status"] for row in _summary(out / "summary.csv")}
    assert statuses == {"alpha": "skipped", "beta": "skipped", "broken": "written", "gamma": "failed"}
    assert "gamma.ttf: already exists (use --force to overwrite)" in r.output
    assert (out / "gamma.ttf").read_bytes() == b"a designer's own file"
    assert {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in out.glob("*.ttf")
            if p.name in stamps} == stamps
    r = runner.invoke(main, ["vectorize", "--each", str(archive), "-o", str(out), "--jobs", "1", "--no-kern"])
    assert r.exit_code == 1 and "written by an earlier batch with other options (use --force to redo it)" in r.output
    r = runner.invoke(main, ["vectorize", "--each", str(archive), "-o", str(out), "--jobs", "1", "--force"])
    assert r.exit_code == 0, r.output
    assert {row["status"] for row in _summary(out / "summary.csv")} == {"written"}
    assert_valid_font(out / "gamma.ttf")


def test_style_transfer_each_makes_one_font_a_reference_as_single_calls_do(tmp_path):
    refs = tmp_path / "refs"
    refs.mkdir()
    shutil.copy(ROOT / "examples" / "reference" / "R.png", refs / "plain.png")
    _font_folder(refs / "pair", ("H", "O"))  # two references of one style: one font
    r = CliRunner().invoke(main, ["style-transfer", "--each", str(refs), "-o", str(tmp_path / "out"),
                                  "--chars", "HOna", "--jobs", "1", "--char", "R"])
    assert r.exit_code == 1 and "pair: failed: " in r.output and "--char names the letter of a single" in r.output
    r = CliRunner().invoke(main, ["style-transfer", "--each", str(refs), "-o", str(tmp_path / "out"),
                                  "--chars", "HOna", "--jobs", "1", "--force"])
    assert r.exit_code == 0, r.output
    rows = _summary(tmp_path / "out" / "summary.csv")
    assert [(row["name"], row["status"], row["glyphs"]) for row in rows] == [
        ("pair", "written", "4"), ("plain", "written", "4")]
    # what a single run says, a batch says too: the classifier's reading of an unnamed reference, and the
    # training fonts leaned on with their licences, in the log and in the summary
    assert rows[1]["readings"].startswith(f"{refs / 'plain.png'}: read as 'R' (p = ") and rows[0]["readings"] == ""
    assert all(row["leans_on"].startswith("leans on 4 training fonts") and "(OFL-1.1)" in row["leans_on"]
               for row in rows)
    assert f"  {refs / 'plain.png'}: read as 'R'" in r.output and r.output.count("  leans on 4 training fonts") == 2
    single = tmp_path / "single.ttf"
    r = CliRunner().invoke(main, ["style-transfer", str(refs / "plain.png"), "-o", str(single), "--chars", "HOna",
                                  "--family", "Glyph2vec Transfer plain"])
    assert r.exit_code == 0, r.output
    assert single.read_bytes() == (tmp_path / "out" / "plain.ttf").read_bytes()
    assert_valid_font(tmp_path / "out" / "pair.ttf")


@pytest.mark.parametrize("args, message", [
    (["vectorize", "a-folder", "--each", "root", "-o", "out"], "INPUTS does not go with --each"),
    (["vectorize", "a-folder", "-o", "out", "--shard", "1/2"], "--shard goes with --each"),
    (["vectorize", "--each", "root", "-o", "out", "--shard", "3/2"], "expected K/N with 1 <= K <= N"),
    (["vectorize", "--each", "root", "-o", "out", "--font", "f.ttf"], "--font does not go with --each"),
    (["style-transfer", "--each", "root", "-o", "out", "--svg-dir", "s"], "--svg-dir does not go with --each"),
    (["style-transfer", "--each", "root", "-o", "out.ttf"], "with --each, -o names the folder"),
    (["style-transfer", "R.png", "-o", "out.ttf", "--fail-fast"], "--fail-fast goes with --each"),
])
def test_options_that_do_not_go_together_are_usage_errors(args, message, tmp_path):
    r = CliRunner().invoke(main, args)
    assert r.exit_code == 2 and message in r.output, r.output


def test_a_root_that_holds_no_fonts_is_one_line(tmp_path):
    (tmp_path / "empty").mkdir()
    r = CliRunner().invoke(main, ["vectorize", "--each", str(tmp_path / "empty"), "-o", str(tmp_path / "o")])
    assert r.exit_code == 1 and r.output.count("\n") == 1 and "no fonts found" in r.output
    r = CliRunner().invoke(main, ["vectorize", "--each", str(tmp_path / "nowhere"), "-o", str(tmp_path / "o")])
    assert r.exit_code == 1 and "not a folder" in r.output
    assert not (tmp_path / "o").exists()


# --------------------------------------------------------------------------- the batch's rules, with a fake job


@dataclass(frozen=True)
class Copy:
    """A converter that copies its inputs into ``<name>.txt`` and ``<name>/`` (a font of the fake job);
    an input named ``bad`` fails it; each font takes ``pause`` seconds."""

    pause: float = 0.0

    def outputs(self, font) -> list[str]:
        return [f"{font.name}.txt", font.name]

    def convert(self, font, stage: Path, threads: int) -> JobReport:
        time.sleep(self.pause)
        if any(p.stem == "bad" for p in font.inputs):
            raise InputError(f"{font.source}: bad input")
        (stage / font.name).mkdir()
        for p in font.inputs:
            shutil.copy(p, stage / font.name / p.name)
        (stage / f"{font.name}.txt").write_text(" ".join(sorted(p.name for p in font.inputs)))
        return JobReport(glyphs=len(font.inputs))


def _fake_root(tmp_path, names) -> Path:
    root = tmp_path / "root"
    for n in names:
        (root / n).mkdir(parents=True)
        (root / n / "x.png").write_bytes(n.encode())
    return root


def test_shards_cover_every_font_exactly_once_in_any_order(tmp_path):
    fonts = batch.find_fonts(_fake_root(tmp_path, [f"font{i:02d}" for i in range(10)]))
    shares = [batch.shard(fonts, k, 3) for k in (1, 2, 3)]
    names = [f.name for s in shares for f in s]
    assert sorted(names) == sorted(f.name for f in fonts) and len(set(names)) == 10
    assert [len(s) for s in shares] == [4, 3, 3]
    assert batch.shard(list(reversed(fonts)), 2, 3) == shares[1]  # stable: from the sorted names
    assert batch.default_summary(tmp_path, (2, 3)).name == "summary-2-of-3.csv"
    with pytest.raises(InputError, match="expected K/N"):
        batch.parse_shard("0/3")


def test_names_that_would_clash_are_refused_naming_both(tmp_path):
    root = _fake_root(tmp_path, ["alice"])
    (root / "Alice.png").write_bytes(b"png")
    (root / ".hidden").mkdir()
    with pytest.raises(InputError, match=r"alice and .*Alice\.png: both would be written as the font"):
        batch.find_fonts(root)


def test_names_keep_their_script_and_decomposed_names_read_composed(tmp_path):
    """``Ärger`` stays ``Ärger`` (it used to become ``_rger``, and two such names one ``_``); a name stored
    decomposed (NFD, as macOS may) is the composed one, so it clashes with it in one line."""
    import unicodedata

    root = _fake_root(tmp_path, ["Ärger", "Öl", "ξένος"])
    assert [f.name for f in batch.find_fonts(root)] == ["Ärger", "Öl", "ξένος"]
    (root / unicodedata.normalize("NFD", "Öl")).mkdir()
    (root / unicodedata.normalize("NFD", "Öl") / "A.png").write_bytes(b"png")
    with pytest.raises(InputError, match="both would be written as the font 'Öl'"):
        batch.find_fonts(root)


def test_an_interrupted_batch_run_again_finishes_without_rewriting_the_done_fonts(tmp_path):
    """Stopped after its second font (workers ended, not waited for), the batch leaves those two whole
    and no staging folder; the same call then does the rest and leaves the two untouched."""
    root = _fake_root(tmp_path, [f"f{i}" for i in range(6)])
    out = tmp_path / "out"
    fonts = batch.find_fonts(root)

    def stop_after_two(result, done, total):
        if done == 2:
            raise KeyboardInterrupt

    job = Copy(pause=0.3)
    with pytest.raises(KeyboardInterrupt):
        batch.run_batch(fonts, out, job, jobs=2, on_result=stop_after_two)
    done = sorted(p.name for p in out.glob("*.txt"))
    assert len(done) == 2 and not list((out / batch.STATE_DIR).glob("*.stage"))
    assert sorted(p.name for p in out.iterdir() if p.is_dir() and not p.name.startswith(".")) == [
        d[:-4] for d in done]
    assert [row["status"] for row in _summary(out / "summary.csv")].count("not done") == 4
    before = {n: ((out / n).stat().st_mtime_ns, (out / n).read_bytes()) for n in done}
    time.sleep(0.01)
    results = batch.run_batch(fonts, out, job, jobs=2)
    assert sorted(r.status for r in results) == ["skipped"] * 2 + ["written"] * 4
    assert {n: ((out / n).stat().st_mtime_ns, (out / n).read_bytes()) for n in done} == before
    assert sorted(p.name for p in out.glob("*.txt")) == [f"f{i}.txt" for i in range(6)]


def test_a_font_stopped_while_moving_into_place_is_redone(tmp_path):
    """A record left "moving" (the process killed between two renames) means the outputs are the
    batch's own: the next run redoes that font without --force."""
    root = _fake_root(tmp_path, ["a", "b"])
    out = tmp_path / "out"
    fonts = batch.find_fonts(root)
    batch.run_batch(fonts, out, Copy())
    record = out / batch.STATE_DIR / "a.json"
    record.write_text(record.read_text().replace('"done"', '"moving"'))
    shutil.rmtree(out / "a")  # the folder had not been moved yet
    results = batch.run_batch(fonts, out, Copy())
    assert [r.status for r in results] == ["written", "skipped"] and (out / "a" / "x.png").exists()


def test_fail_fast_starts_no_font_after_a_failure(tmp_path):
    root = _fake_root(tmp_path, ["a", "b", "c"])
    (root / "a" / "bad.png").write_bytes(b"")
    results = batch.run_batch(batch.find_fonts(root), tmp_path / "out", Copy(), fail_fast=True)
    assert [r.status for r in results] == ["failed", "not done", "not done"]
    assert [row["status"] for row in _summary(tmp_path / "out" / "summary.csv")] == ["failed", "not done", "not done"]


def test_on_a_terminal_the_progress_is_one_bar_redrawn_in_place_from_the_start():
    """The bar shows before any font is done, with the fonts being made; each result redraws it in place."""
    import io

    from glyph2vec.jobs.terminal import BatchProgress, Console

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    screen = Terminal()
    progress = BatchProgress(Console(1), screen)
    progress.start(3, 3)
    assert screen.getvalue().startswith("\r\x1b[K[--------------------] 0/3  ETA --:--")
    progress.begin("a")
    progress.begin("b")
    assert screen.getvalue().endswith("0/3  making a, b  ETA --:--")
    for k, (name, status) in enumerate([("a", batch.WRITTEN), ("b", batch.FAILED), ("c", batch.WRITTEN)], 1):
        if name == "c":
            progress.begin("c")
        progress.result(batch.FontResult(name, name, f"{name}.ttf", status, 2, seconds=1.0, message="b: bad"), k, 3)
    text = screen.getvalue()
    assert "\n" not in text.replace("[2/3] b: failed: b: bad\n", "")
    assert "] 1/3  making b  ETA " in text and "] 2/3  ETA " in text and text.endswith("\r\x1b[K")
    quiet = Terminal()
    progress = BatchProgress(Console(0), quiet)
    progress.start(1, 1)
    progress.begin("a")
    assert quiet.getvalue() == ""

def test_the_default_jobs_start_a_worker_only_for_enough_glyphs(tmp_path):
    """One worker per WORKER_GLYPHS glyphs to make, at most one a CPU and one a font: a batch of a few small
    fonts is made in this process (never slower than --jobs 1: benchmarks/jobs.py)."""
    from glyph2vec.jobs.each import TransferEach, VectorizeEach

    root = _fake_root(tmp_path, ["a", "b", "c"])
    fonts = batch.find_fonts(root)
    assert batch.default_jobs(fonts, VectorizeEach(), 2) == 1  # 3 glyphs: one process
    assert batch.default_jobs(fonts, TransferEach(), 2) == 2  # 3 x 62 glyphs: both CPUs
    assert batch.default_jobs(fonts, TransferEach(), 16) == 3  # no more workers than fonts
    from glyph2vec.jobs.transfer_job import StyleTransferJob

    assert batch.default_jobs(fonts, TransferEach(StyleTransferJob(refs=(), output=tmp_path, chars="HO")), 16) == 1
    assert batch.default_jobs(fonts[:1], TransferEach(), 16) == 1


def test_a_vectorize_batch_keys_its_records_as_the_version_before_it_held_a_job():
    """A batch run again by this version still knows the fonts an earlier one made: VectorizeEach's record key
    is the one its fields gave before it held a VectorizeJob (pinned hashes), and follows the options."""
    from glyph2vec.jobs.each import VectorizeEach
    from glyph2vec.jobs.vectorize_job import VectorizeJob
    from glyph2vec.outlines.policy import OutlineSettings

    assert batch._options_key(VectorizeEach(VectorizeJob(output=Path("out")))) == "ac1c8410f2e25fb8"
    given = VectorizeJob(fmt="otf", checkpoint=Path("m.pt"), settings=OutlineSettings(tolerance=3.0, tidy=None),
                         sheet_chars="AB", family="X")
    assert batch._options_key(VectorizeEach(given)) == "c62408cbe8b797fc"
