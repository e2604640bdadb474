"""What a long job tells its user as it goes: the stage it is in (reading, model, outlines, writing) and
how many of the stage's items are done. A job takes a :class:`Progress` and calls it; this base class
reports nothing (a log, ``-q``, a test, a batch's worker), and the command line's terminal reporter draws
one line on stderr, redrawn in place."""

from __future__ import annotations


class Progress:
    """The reporter every job takes: :meth:`stage` starts a stage (with its item count when known),
    :meth:`advance` counts items done, :meth:`close` ends the report. Silent here."""

    def stage(self, name: str, total: int | None = None) -> None:
        """A new stage of the job: ``name`` (``"outlines"``, ``"weight 700 (Bold): outlines"``) of ``total``
        items (None: not counted)."""

    def advance(self, n: int = 1) -> None:
        """``n`` more items of the stage are done."""

    def close(self) -> None:
        """The job is over: whatever was drawn is cleared."""


#: The reporter of a job that reports nothing.
SILENT = Progress()


class Prefixed(Progress):
    """Another reporter's stages named with ``prefix`` before them (a family's ``weight 700 (Bold): ``)."""

    def __init__(self, inner: Progress, prefix: str):
        self.inner, self.prefix = inner, prefix

    def stage(self, name: str, total: int | None = None) -> None:
        self.inner.stage(self.prefix + name, total)

    def advance(self, n: int = 1) -> None:
        self.inner.advance(n)
