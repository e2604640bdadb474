"""What a job reports back to the command line: files written, inputs that failed, notes and timings."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class JobReport:
    """What a batch job wrote and which inputs failed (each failure: one line naming the file)."""

    written: list = field(default_factory=list)  # paths written
    failures: list = field(default_factory=list)  # "path: problem"
    glyphs: int = 0
    timings: dict = field(default_factory=dict)  # stage -> seconds
    notes: list = field(default_factory=list)  # "path: what was decided" (e.g. a recognised letter)
