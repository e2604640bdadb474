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
    warnings: list = field(default_factory=list)  # "path: what to check" (e.g. a reading in doubt)
    leans_on: list = field(default_factory=list)  # style-transfer: the training fonts its output leans on
    #   (models.inference.BankFont, nearest first)
    readings: list = field(default_factory=list)  # "path: read as 'O' (p = 0.85)": each letter the classifier
    #   read, sure or not (also said in notes or warnings)

    def leans_on_line(self) -> str:
        """The training fonts leaned on, with their licences, as one line (empty when none)."""
        if not self.leans_on:
            return ""
        return (f"leans on {len(self.leans_on)} training font{'s' if len(self.leans_on) != 1 else ''} (each "
                f"{self.leans_on[0].weight:.0%} of the retrieved answer): "
                + "; ".join(f"{f.family} {f.style} ({f.license})" for f in self.leans_on))

    def as_dict(self) -> dict:
        """The report as plain JSON values (``--json``)."""
        from dataclasses import asdict

        return {"written": [str(p) for p in self.written], "failures": list(self.failures), "glyphs": self.glyphs,
                "timings_s": {k: round(v, 4) for k, v in self.timings.items()}, "notes": list(self.notes),
                "warnings": list(self.warnings), "readings": list(self.readings),
                "leans_on": [asdict(f) for f in self.leans_on]}
