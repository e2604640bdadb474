"""Many fonts in one call (``vectorize --each``, ``style-transfer --each``): the fonts of a folder found,
shared out (``--shard K/N``), converted by worker processes that load the models once, each written
whole or not at all, skipped when already done, and listed in a summary.

A batch is generic: what one font is made of and how it is made is a *converter* (a frozen
dataclass of the job's options, :mod:`glyph2vec.jobs.each`) with two methods:

- ``outputs(font)``: the names it writes in the batch's folder (``alice.ttf``, ``alice``);
- ``convert(font, stage, threads)``: makes them inside ``stage`` and returns a
  :class:`~glyph2vec.jobs.report.JobReport` (its models loaded once a process);
- and, if its fields are not what its records are keyed by, ``record_options()``: the options that shape
  a font's output (:func:`_options_key`).

How a font's output stays whole: a worker writes into ``OUTDIR/.glyph2vec-batch/<name>.stage``; this
process then records the font as *moving*, renames each output into place, and records it *done*
(the record holds the options, a signature of the input files, the outputs). A later run with the
same options skips a done font whose outputs are there, redoes a font that was moving when it was
stopped, and refuses (unless ``--force``) to write over anything else.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import io
import json
import os
import shutil
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..files import held_lock, is_within, make_output_dir, write_atomic

#: The folder inside a batch's output folder that holds its records and its staging folders.
STATE_DIR = ".glyph2vec-batch"
#: The lock file a batch holds in STATE_DIR while it runs (a share's: ``lock-K-of-N`` beside it).
LOCK_FILE = "lock"
#: The summary written beside the fonts unless ``--summary`` says where (a shard's: ``summary-K-of-N.csv``).
SUMMARY_FILE = "summary.csv"
#: The summary's columns, in order.
SUMMARY_FIELDS = ("name", "input", "output", "status", "glyphs", "warnings", "seconds", "message", "readings",
                  "leans_on")

# A font's status in the summary.
WRITTEN = "written"  # converted and written by this run
SKIPPED = "skipped"  # already done by an earlier run with the same options and inputs
FAILED = "failed"  # nothing written; the message says why
NOT_DONE = "not done"  # the run was interrupted before it got to this font


@dataclass(frozen=True)
class BatchFont:
    """One font of a batch: its name (its output's stem) and its input (a folder, a sheet, a reference)."""

    name: str
    source: Path  # the folder or image file in the batch's root
    inputs: tuple  # the image files it is made from (a folder's, searched recursively; or the file)

    @property
    def is_folder(self) -> bool:
        return self.source.is_dir()


@dataclass(frozen=True)
class FontResult:
    """What became of one font of a batch (a row of the summary)."""

    name: str
    input: str
    output: str  # the font written (or to be written)
    status: str  # WRITTEN, SKIPPED, FAILED or NOT_DONE
    glyphs: int = 0
    warnings: tuple = ()  # one line each: inputs of the font that were left out, readings in doubt
    seconds: float = 0.0
    message: str = ""  # why it failed
    readings: tuple = ()  # the classifier's readings of its letters (JobReport.readings), one line each
    leans_on: str = ""  # style-transfer: the training fonts it leans on, with licences (JobReport.leans_on_line)

    def row(self) -> dict:
        return {"name": self.name, "input": self.input, "output": self.output, "status": self.status,
                "glyphs": self.glyphs, "warnings": len(self.warnings), "seconds": f"{self.seconds:.2f}",
                "message": self.message or " | ".join(self.warnings), "readings": " | ".join(self.readings),
                "leans_on": self.leans_on}


# --------------------------------------------------------------------------- finding and sharing fonts


def find_fonts(root: Path, exclude: Path | None = None) -> list[BatchFont]:
    """The fonts of a batch's root folder, sorted by name: each subfolder (its images, searched
    recursively) and each image file is one font, named by its stem (:func:`batch_name`: any script
    kept). Hidden entries and ``exclude`` are left out; a link is followed only to a folder or file
    inside the root that is not the root or above it (no loop, nothing outside). Two entries that
    would write the same name (case-insensitively: ``alice/`` and ``Alice.png``) raise
    :class:`InputError` naming both, before any work."""
    from ..images.normalize import IMAGE_SUFFIXES, collect_images

    root = Path(root)
    if not root.is_dir():
        raise InputError(f"{root}: not a folder (--each takes a folder of fonts: subfolders or sheet images)")
    top = os.path.realpath(root)
    skip = Path(exclude).resolve() if exclude is not None else None
    fonts, taken = [], {}
    for entry in sorted(root.iterdir(), key=lambda p: p.name):
        if entry.name.startswith(".") or (skip is not None and entry.resolve() == skip):
            continue
        if entry.is_symlink() and not is_within(os.path.realpath(entry), top):
            continue  # a link out of the root, to it or above it: not followed
        if entry.is_dir():
            inputs = tuple(collect_images([entry]))
            if not inputs:
                continue  # a folder of something else
            name = batch_name(entry.name)
        elif entry.is_file() and entry.suffix.lower() in IMAGE_SUFFIXES:
            inputs, name = (entry,), batch_name(entry.stem)
        else:
            continue
        key = name.casefold()
        if key in taken:
            raise InputError(f"{entry} and {taken[key]}: both would be written as the font {name!r} (rename one)")
        taken[key] = entry
        fonts.append(BatchFont(name, entry, inputs))
    if not fonts:
        raise InputError(f"{root}: no fonts found (give a folder holding one subfolder of glyph images, "
                         "or one image, per font)")
    return fonts


#: The longest font name of a batch (its output's stem).
MAX_NAME = 120


def batch_name(stem: str) -> str:
    """A batch font's name, from its folder's or file's name: composed (NFC), letters and digits of any
    script kept, with ``- _ + .``; anything else (a separator, a control or a space) becomes ``_``, and
    a dot at either end is dropped (hidden on POSIX, dropped by Windows) (``Ärger`` stays ``Ärger``)."""
    import unicodedata

    text = unicodedata.normalize("NFC", stem)
    out = "".join(c if (c.isalnum() or c in "-_+.") else "_" for c in text).strip(".")
    return out[:MAX_NAME] or "_"


def parse_shard(text: str) -> tuple[int, int]:
    """``"2/5"`` -> (2, 5): the K-th of N shares (1 <= K <= N)."""
    k, sep, n = str(text).partition("/")
    try:
        k, n = int(k), int(n)
    except ValueError:
        k = n = 0
    if not sep or n < 1 or not 1 <= k <= n:
        raise InputError(f"--shard {text!r}: expected K/N with 1 <= K <= N, e.g. 1/4")
    return k, n


def shard(fonts: list[BatchFont], k: int, n: int) -> list[BatchFont]:
    """The K-th of N disjoint shares of the fonts, chosen from their sorted names: the i-th name
    (0-based) belongs to share ``i % N + 1``. The shares together hold every font once; each array
    task of a scheduler can take its own with no coordination."""
    ordered = sorted(fonts, key=lambda f: f.name)
    return [f for i, f in enumerate(ordered) if i % n == k - 1]


def check_batch_paths(root: Path, outdir: Path, summary: Path, fonts: list[BatchFont], converter,
                      force: bool) -> None:
    """A batch's output folder and summary, checked before any work: neither is, holds or lies inside the
    root of fonts; the summary is none of the fonts' outputs, and an existing file other than an earlier
    batch's summary is not replaced without ``force``."""
    from ..files import refuse_inputs_as_outputs

    refuse_inputs_as_outputs([outdir, summary], [root])
    target = os.path.realpath(summary)
    for font in fonts:
        for o in converter.outputs(font):
            out = os.path.realpath(Path(outdir) / o)
            if target == out or is_within(target, out):
                raise InputError(f"--summary {summary}: is the output of the font {font.name} (name another file)")
    if Path(summary).is_dir():
        raise InputError(f"--summary {summary}: a folder; give a file name")
    if Path(summary).exists() and not force and not _is_summary(summary):
        raise InputError(f"--summary {summary}: already exists and is not a batch's summary (use --force to "
                         "overwrite)")


def _is_summary(path: Path) -> bool:
    """Whether a file is a summary an earlier batch wrote (its first line is the summary's header)."""
    try:
        with open(path, encoding="utf-8", newline="") as f:
            return f.readline().rstrip("\r\n") == ",".join(SUMMARY_FIELDS)
    except (OSError, UnicodeDecodeError):
        return False


#: A batch worker is worth starting for this many glyphs to make, or more: its start (a fresh interpreter
#: importing torch and loading the models, 2-3x `import torch`) costs what about 60 glyphs do. Measured by
#: benchmarks/jobs.py (BENCHMARKS.md, "Batch workers"): 3 fonts of 13 capitals (39 glyphs) made faster by one
#: process than by two workers on a loaded machine, 3 references' fonts (186 glyphs) faster by two workers.
WORKER_GLYPHS = 60


def default_jobs(fonts: list[BatchFont], converter, cpus: int) -> int:
    """How many fonts a batch makes at once unless ``--jobs`` says: the CPUs this process may use, no more
    than the fonts, and one worker per :data:`WORKER_GLYPHS` glyphs to make, so that a batch of small fonts
    is made in this process (never slower than ``--jobs 1``, quiet or loaded: benchmarks/jobs.py). The
    machine's load average is not used: it lags a minute behind, and a batch run right after another
    would take the last one's load for its own."""
    work = sum(converter.glyphs(font) for font in fonts)
    return max(1, min(cpus, len(fonts), work // WORKER_GLYPHS))


def default_summary(outdir: Path, part: tuple[int, int] | None) -> Path:
    """Where the summary goes unless told: ``OUTDIR/summary.csv``, or one file per shard."""
    if part is None or part == (1, 1):
        return Path(outdir) / SUMMARY_FILE
    return Path(outdir) / f"summary-{part[0]}-of-{part[1]}.csv"


# --------------------------------------------------------------------------- records


#: Options added to the converters after batches were first recorded: left out of the record's key at these
#: values (their defaults), so that a batch run again by a newer version still knows its done fonts.
LATER_OPTIONS = {"unicase": True}


def _options_key(converter) -> str:
    """The options that shape a batch's output, as a short hash (a record made with others differs)."""
    record = getattr(converter, "record_options", None)  # else its fields
    options = {k: v for k, v in (record() if record else dataclasses.asdict(converter)).items()
               if not (k in LATER_OPTIONS and v == LATER_OPTIONS[k])}
    blob = json.dumps(options, sort_keys=True, default=str)
    return hashlib.sha256(f"{type(converter).__name__}:{blob}".encode()).hexdigest()[:16]


def _signature(font: BatchFont) -> str:
    """The input files' names, sizes and modification times, as a short hash."""
    parts = []
    for p in font.inputs:
        st = os.stat(p)
        parts.append([os.path.relpath(p, font.source.parent), st.st_size, st.st_mtime_ns])
    return hashlib.sha256(json.dumps(parts).encode()).hexdigest()[:16]


def _record_path(outdir: Path, name: str) -> Path:
    return Path(outdir) / STATE_DIR / f"{name}.json"


def _stage_path(outdir: Path, name: str) -> Path:
    return Path(outdir) / STATE_DIR / f"{name}.stage"


def _read_record(outdir: Path, name: str) -> dict | None:
    try:
        return json.loads(_record_path(outdir, name).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def _write_record(outdir: Path, name: str, record: dict) -> None:
    write_atomic(_record_path(outdir, name), json.dumps(record, indent=1) + "\n")


def _remove(path: Path) -> None:
    if path.is_dir():
        shutil.rmtree(path)
    elif path.exists():
        path.unlink()


# --------------------------------------------------------------------------- the run


@dataclass
class BatchPlan:
    """The fonts of a run, sorted: those to convert, and the results known before any work."""

    todo: list
    known: dict  # name -> FontResult (skipped, or refused)


def plan_batch(fonts: list[BatchFont], outdir: Path, converter, force: bool) -> BatchPlan:
    """Decide, before any work, which fonts are converted: a font done by an earlier run with the same
    options and inputs, whose outputs are all there, is skipped (unless ``force``); one whose outputs
    exist otherwise is refused (unless ``force``); one that was stopped while moving into place is redone."""
    key = _options_key(converter)
    todo, known = [], {}
    for font in fonts:
        outs = converter.outputs(font)
        output = str(Path(outdir) / outs[0])
        record = _read_record(outdir, font.name)
        present = [o for o in outs if (Path(outdir) / o).exists()]
        same = (record is not None and record.get("options") == key and record.get("signature") == _signature(font))
        if not force and same and record.get("state") == "done" and len(present) == len(outs):
            known[font.name] = FontResult(font.name, str(font.source), output, SKIPPED, record.get("glyphs", 0),
                                          tuple(record.get("warnings", ())), record.get("seconds", 0.0),
                                          "done by an earlier run", tuple(record.get("readings", ())),
                                          record.get("leans_on", ""))
            continue
        if present and not force and not (record is not None and record.get("state") == "moving"):
            first = Path(outdir) / present[0]
            if record is not None and record.get("state") == "done":
                why = "with other options" if record.get("options") != key else "from inputs that have changed since"
                msg = f"{first}: written by an earlier batch {why} (use --force to redo it)"
            else:
                msg = f"{first}: already exists (use --force to overwrite)"
            known[font.name] = FontResult(font.name, str(font.source), output, FAILED, message=msg)
            continue
        todo.append(font)
    return BatchPlan(todo, known)


def _convert(converter, font: BatchFont, stage: Path, threads: int) -> FontResult:
    """One font converted into its staging folder (in a worker or here): its result, FAILED with the
    one-line reason when the job refused it."""
    from ..errors import Glyph2vecError, os_error_line

    t = time.perf_counter()
    output = str(stage.parent.parent / converter.outputs(font)[0])
    try:
        _remove(stage)
        stage.mkdir(parents=True)
        report = converter.convert(font, stage, threads)
    except (Glyph2vecError, OSError) as exc:  # a bad input, or a full disk: this font fails, the batch goes on
        _remove(stage)
        return FontResult(font.name, str(font.source), output, FAILED, seconds=time.perf_counter() - t,
                          message=str(exc) if isinstance(exc, Glyph2vecError) else os_error_line(exc))
    missing = [o for o in converter.outputs(font) if not (stage / o).exists()]
    if missing:  # e.g. no image of the folder names a character: the job wrote SVGs but no font
        _remove(stage)
        why = report.failures[-1] if report.failures else f"{missing[0]} was not written"
        return FontResult(font.name, str(font.source), output, FAILED, report.glyphs,
                          seconds=time.perf_counter() - t, message=why)
    return FontResult(font.name, str(font.source), output, WRITTEN, report.glyphs,
                      tuple(report.failures + report.warnings), time.perf_counter() - t,
                      readings=tuple(report.readings), leans_on=report.leans_on_line())


def _commit(outdir: Path, font: BatchFont, converter, result: FontResult) -> None:
    """Move a converted font's outputs from its staging folder into place, recorded before and after."""
    outs = converter.outputs(font)
    record = {"input": str(font.source), "options": _options_key(converter), "signature": _signature(font),
              "outputs": outs, "glyphs": result.glyphs, "warnings": list(result.warnings),
              "readings": list(result.readings), "leans_on": result.leans_on,
              "seconds": round(result.seconds, 3), "state": "moving"}
    _write_record(outdir, font.name, record)
    stage = _stage_path(outdir, font.name)
    for o in outs:
        target = Path(outdir) / o
        _remove(target)
        os.replace(stage / o, target)
    _write_record(outdir, font.name, {**record, "state": "done"})
    _remove(stage)


def write_summary(path: Path, results: list[FontResult]) -> None:
    """The summary: one CSV row per font (sorted by name), written atomically."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=SUMMARY_FIELDS, lineterminator="\n")
    w.writeheader()
    for r in sorted(results, key=lambda r: r.name):
        w.writerow(r.row())
    write_atomic(path, buf.getvalue())


def run_batch(fonts: list[BatchFont], outdir: Path, converter, jobs: int = 1, force: bool = False,
              fail_fast: bool = False, summary: Path | None = None, part: tuple[int, int] | None = None,
              on_start=lambda total, todo: None, on_result=lambda result, done, total: None,
              on_begin=lambda name: None) -> list[FontResult]:
    """Convert a batch's fonts into ``outdir``; every font's result (sorted by name; NOT_DONE where
    ``fail_fast`` stopped first), also written to ``summary`` (default :func:`default_summary` unsharded).

    ``jobs`` fonts are converted at once, each in a spawned worker process that loads the models
    once and uses one thread (memory: one loaded model set a worker, whatever the batch's size); with
    ``jobs`` 1, or one font to do, the font is converted here. A font that fails is listed and the
    others go on (``fail_fast``: no new font starts after it). ``on_start(total, to_convert)``,
    ``on_begin(name)`` (a font is started) and ``on_result(result, done, total)`` report progress. An interruption stops the workers, leaves
    every finished font whole and no staging folder behind, writes the summary so far, and is raised.
    ``part``: the share of a sharded batch these fonts are (:func:`batch_lock`)."""
    outdir = Path(outdir)
    make_output_dir(outdir)
    make_output_dir(outdir / STATE_DIR)
    summary = Path(summary) if summary is not None else default_summary(outdir, None)
    with batch_lock(outdir, part):
        return _run_locked(fonts, outdir, converter, jobs, force, fail_fast, summary, on_start, on_result, on_begin)


@contextmanager
def batch_lock(outdir: Path, part: tuple[int, int] | None = None):
    """One batch at a time on an output folder: a batch holds ``OUTDIR/.glyph2vec-batch/lock`` for its
    run, and a second one on the folder is refused in one line (:class:`glyph2vec.files.LockedError`).
    The shares of a sharded batch (``--shard K/N``, disjoint fonts) run side by side: each holds the
    folder's lock shared and its own share's lock alone. A lock whose process has died is taken over."""
    state = Path(outdir) / STATE_DIR
    if part is None or part == (1, 1):
        with held_lock(state / LOCK_FILE, holder="another batch", where=outdir):
            yield
        return
    with held_lock(state / LOCK_FILE, shared=True, holder="a batch of the whole folder", where=outdir):
        with held_lock(state / f"{LOCK_FILE}-{part[0]}-of-{part[1]}", where=outdir,
                       holder=f"another batch of share {part[0]}/{part[1]}"):
            yield


def _run_locked(fonts: list[BatchFont], outdir: Path, converter, jobs: int, force: bool, fail_fast: bool,
                summary: Path, on_start, on_result, on_begin=lambda name: None) -> list[FontResult]:
    """:func:`run_batch`'s work, with the folder's lock held."""
    plan = plan_batch(fonts, outdir, converter, force)
    results = dict(plan.known)
    total = len(fonts)
    on_start(total, len(plan.todo))
    done = 0
    for name in sorted(plan.known):
        done += 1
        on_result(plan.known[name], done, total)
    failed = any(r.status == FAILED for r in plan.known.values())

    def finish(font: BatchFont, result: FontResult) -> None:
        nonlocal done, failed
        if result.status == WRITTEN:
            _commit(outdir, font, converter, result)
        results[font.name] = result
        failed = failed or result.status == FAILED
        done += 1
        on_result(result, done, total)

    todo = [] if (fail_fast and failed) else list(plan.todo)
    try:
        if jobs <= 1 or len(todo) <= 1:
            for font in todo:
                on_begin(font.name)
                finish(font, _convert(converter, font, _stage_path(outdir, font.name), jobs))
                if fail_fast and failed:
                    break
        else:
            _run_in_workers(todo, outdir, converter, min(jobs, len(todo)), fail_fast, finish, lambda: failed,
                            on_begin)
    except BaseException:
        for font in todo:
            if font.name not in results:
                _remove(_stage_path(outdir, font.name))
        _write_summary_of(summary, fonts, results, converter, outdir)
        raise
    return _write_summary_of(summary, fonts, results, converter, outdir)


def _write_summary_of(summary: Path, fonts, results: dict, converter, outdir: Path) -> list[FontResult]:
    """Every font's result (NOT_DONE for those not reached), sorted by name, written to the summary."""
    rows = list(results.values()) + [FontResult(f.name, str(f.source), str(outdir / converter.outputs(f)[0]),
                                                NOT_DONE) for f in fonts if f.name not in results]
    rows.sort(key=lambda r: r.name)
    write_summary(summary, rows)
    return rows


def _run_in_workers(todo: list, outdir: Path, converter, workers: int, fail_fast: bool, finish, failed,
                    on_begin=lambda name: None) -> None:
    """The fonts converted by ``workers`` spawned processes, one font each at a time, in name order;
    each result committed here as it comes."""
    from concurrent.futures import FIRST_COMPLETED, wait
    from concurrent.futures.process import BrokenProcessPool

    from ..errors import Glyph2vecError
    from ..parallel import process_pool, stop_pool

    pool = process_pool(workers)
    queue = list(todo)
    running = {}
    try:
        while queue or running:
            while queue and len(running) < workers and not (fail_fast and failed()):
                font = queue.pop(0)
                running[pool.submit(_convert, converter, font, _stage_path(outdir, font.name), 1)] = font
                on_begin(font.name)
            if not running:
                break
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for future in sorted(finished, key=lambda f: running[f].name):
                font = running.pop(future)
                try:
                    result = future.result()
                except BrokenProcessPool:
                    raise Glyph2vecError(f"{font.source}: a batch worker stopped before it finished (out of "
                                         "memory?); the fonts done so far are written, run again to go on") from None
                finish(font, result)
    except BaseException:
        stop_pool(pool)
        raise
    pool.shutdown(wait=True)
