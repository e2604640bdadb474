"""How a job talks to the person at the terminal: its messages on stderr by verbosity (:class:`Console`, the
``ui`` every command's job runs with), a batch's bar redrawn in place or its log, one line per font
(:class:`BatchProgress`), and one run's stage and glyphs on one line (:class:`TerminalProgress`, a
:class:`glyph2vec.progress.Progress`; it registers as the console's ``status`` so that messages clear it
first)."""

from __future__ import annotations

import sys
import time

import click

from ..errors import plural
from ..progress import Progress


class Console:
    """The command line's messages: ``info`` (what was written; not under ``-q``), ``debug`` (``-v``),
    ``warn``, ``error`` (an input that failed) on stderr, ``out`` (metrics) on stdout."""

    def __init__(self, verbosity: int, traceback: bool = False):
        self.verbosity = verbosity  # 0: errors only (-q), 1: what was written, 2+: detail (-v)
        self.traceback = traceback  # --debug: an error shows its traceback
        self.status = None  # the progress line drawn on the terminal (TerminalProgress), cleared for a message

    def echo(self, msg: str) -> None:
        """A line on stderr, the progress line (if any) cleared for it and drawn again under it."""
        if self.status is not None:
            self.status.clear()
        click.echo(msg, err=True)
        if self.status is not None and self.status.on:
            self.status.draw(force=True)

    def info(self, msg: str) -> None:
        if self.verbosity >= 1:
            self.echo(msg)

    def warn(self, msg: str) -> None:
        self.echo(f"Warning: {msg}")

    def debug(self, msg: str) -> None:
        if self.verbosity >= 2:
            self.echo(msg)

    def error(self, line: str) -> None:
        """An input that failed, in the one error form (``Error: <file>: <problem>``)."""
        from ..errors import one_line

        self.echo(f"Error: {one_line(line)}")

    def out(self, text: str) -> None:
        click.echo(text)

    def progress(self) -> "TerminalProgress":
        return TerminalProgress(self)

    def run(self, job) -> None:
        """Run a command's job (:mod:`glyph2vec.jobs.commands`); an input that failed exits with status 1."""
        status = job.run(self)
        if status:
            sys.exit(status)


class BatchProgress:
    """A batch's progress on stderr: on a terminal a bar redrawn in place from the start (fonts done / total,
    the fonts being made, the time left), one line per font otherwise (a log). Failures are always shown."""

    def __init__(self, obj, stream=None):
        self.obj = obj
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.t0 = time.perf_counter()
        self.todo = self.converted = self.done = self.total = 0
        self.running: list[str] = []

    def start(self, total: int, todo: int) -> None:
        self.t0, self.todo, self.total = time.perf_counter(), todo, total
        if self.obj.verbosity >= 1 and not self.tty:
            click.echo(f"{plural(total, 'font')}, {todo} to convert", err=True)
        self._bar()

    def begin(self, name: str) -> None:
        self.running.append(name)
        self._bar()

    def _eta(self) -> str:
        if not self.converted:
            return "--:--"
        left = (time.perf_counter() - self.t0) / self.converted * max(self.todo - self.converted, 0)
        return f"{int(left) // 60}:{int(left) % 60:02d}"

    def _bar(self) -> None:
        """The bar, on a terminal: fonts done of the total, those being made, the time left."""
        if not self.tty or self.obj.verbosity < 1 or self.done >= self.total:
            return
        filled = round(20 * self.done / self.total)
        making = f"  making {', '.join(self.running[:3])}{' ...' if len(self.running) > 3 else ''}" if self.running else ""
        self.stream.write(f"\r\x1b[K[{'#' * filled}{'-' * (20 - filled)}] {self.done}/{self.total}{making}  "
                          f"ETA {self._eta()}")
        self.stream.flush()

    def result(self, r, done: int, total: int) -> None:
        from .batch import FAILED, SKIPPED

        self.done = done
        if r.name in self.running:
            self.running.remove(r.name)
        if r.status != SKIPPED:
            self.converted += 1
        width = len(str(total))
        head = f"[{done:>{width}}/{total}] {r.name}"
        if r.status == FAILED:
            line = f"{head}: failed: {r.message}"
        elif r.status == SKIPPED:
            line = f"{head}: skipped (done by an earlier run)"
        else:
            line = f"{head}: {plural(r.glyphs, 'glyph')} in {r.seconds:.1f} s" + (
                f" ({plural(len(r.warnings), 'warning')}: see the summary)" if r.warnings else "")
        detail = [f"  {x}" for x in r.readings] + ([f"  {r.leans_on}"] if r.leans_on else [])
        if not self.tty:
            if self.obj.verbosity >= 1 or r.status == FAILED:
                click.echo(line, file=self.stream)
            if self.obj.verbosity >= 1 and r.status != SKIPPED:
                for x in detail:
                    click.echo(x, file=self.stream)
            return
        self.stream.write("\r\x1b[K")
        if r.status == FAILED or ((r.warnings or r.readings) and self.obj.verbosity >= 1):
            self.stream.write(line + "\n")
        if self.obj.verbosity >= 1 and r.status != SKIPPED:
            self.stream.write("".join(x + "\n" for x in detail))
        self._bar()
        self.stream.flush()


class TerminalProgress(Progress):
    """One run's progress on stderr, when it is a terminal (and not under ``-q``): the stage and the glyphs
    done, one line redrawn in place at most REDRAW_S apart, cleared at the end; nothing in a log."""

    #: The least time between two redraws of the line, seconds.
    REDRAW_S = 0.1

    def __init__(self, obj, stream=None):
        self.stream = stream or sys.stderr
        self.on = obj.verbosity >= 1 and self.stream.isatty()
        self.name, self.total, self.count, self.last, self.t0 = "", None, 0, 0.0, time.perf_counter()
        if self.on:
            obj.status = self

    def stage(self, name: str, total: int | None = None) -> None:
        self.name, self.total, self.count = name, total, 0
        self.draw(force=True)

    def advance(self, n: int = 1) -> None:
        self.count += n
        self.draw(force=self.count == self.total)

    def draw(self, force: bool = False) -> None:
        now = time.perf_counter()
        if not self.on or (not force and now - self.last < self.REDRAW_S):
            return
        self.last = now
        count = f" {min(self.count, self.total)}/{self.total}" if self.total else ""
        self.stream.write(f"\r\x1b[K{self.name}{count}  ({now - self.t0:.0f} s)")
        self.stream.flush()

    def clear(self) -> None:
        if self.on:
            self.stream.write("\r\x1b[K")
            self.stream.flush()

    def close(self) -> None:
        self.clear()
        self.on = False
