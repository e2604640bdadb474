"""What one font of a batch is, for each job that batches (:func:`glyph2vec.jobs.batch.run_batch`):
the job's options, frozen, with the names a font writes and how it is made. Importing this module
imports no torch: the process that runs the batch only plans it and moves the fonts into place; its
workers import the jobs (and torch) when they convert their first font."""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from pathlib import Path

from ..errors import InputError
from .transfer_job import StyleTransferJob
from .vectorize_job import VectorizeJob

#: A sheet's split, shown beside its font in a batch: ``<name>-preview.png``.
PREVIEW_SUFFIX = "-preview.png"
#: The glyphs of a font whose count is not known before it is read (a sheet) or not given (style-transfer's
#: whole set, A-Z a-z 0-9).
SHEET_GLYPHS = 62


def family_of(family: str, font) -> str:
    """A batch font's family: the given family followed by the font's name (``Glyph2vec alice``); an
    empty family gives the name alone. Fonts of one batch can then be installed side by side."""
    return f"{family} {font.name}".strip()


@dataclass(frozen=True)
class VectorizeEach:
    """``vectorize``'s job for every font of a batch (``vectorize --each``): one job, whose inputs, output,
    font, preview and family each font replaces (a folder or sheet is written as ``<name>.<fmt>``, its SVGs
    and curves file in ``<name>/``, and a sheet's split as ``<name>-preview.png``)."""

    job: VectorizeJob = VectorizeJob()

    @property
    def fmt(self) -> str:
        return self.job.fmt or "ttf"

    def record_options(self) -> dict:
        """The options that shape a font's output, as a batch's records key them (the same keys as before
        the batch held a job, so that the fonts an earlier version made stay done)."""
        j = self.job
        return dict(fmt=self.fmt, checkpoint=j.checkpoint, refine_steps=j.refine_steps, settings=asdict(j.settings),
                    kern=j.kern, hint=j.hint, recognise=j.recognise, follow=j.follow, ufo_curves=j.ufo_curves,
                    sheet_chars=j.sheet_chars, family=j.family, style=j.style, unicase=j.unicase)

    def outputs(self, font) -> list[str]:
        names = [f"{font.name}.{self.fmt}", font.name]
        return names if font.is_folder else names + [font.name + PREVIEW_SUFFIX]

    def glyphs(self, font) -> int:
        """The glyphs a font makes, about: a folder's images; a sheet's, as many as a sheet of A-Z a-z 0-9."""
        return len(font.inputs) if font.is_folder else SHEET_GLYPHS

    def convert(self, font, stage: Path, threads: int):
        """One font of the batch, written into ``stage`` under :meth:`outputs`' names: a JobReport."""
        from ..outlines.fit import OutlineWorkers, PARALLEL_MIN_GLYPHS
        from ..images.sheet import sheet_of
        from ..models.inference import use_threads
        from .vectorize import vectorize_job

        paths = list(font.inputs)
        sheet_chars = None if font.is_folder else self.job.sheet_chars
        page = None
        if not font.is_folder and sheet_chars is None:
            page = sheet_of(paths[0])
            if page is None:
                raise InputError(f"{font.source}: one glyph, not a sheet of letters (put each font's glyph "
                                 "images in a folder of their own)")
        job = replace(self.job, inputs=tuple(paths), output=stage / font.name, font=stage / f"{font.name}.{self.fmt}",
                      family=family_of(self.job.family, font), sheet_chars=sheet_chars, force=False,
                      preview=None if font.is_folder else stage / (font.name + PREVIEW_SUFFIX))
        many = len(paths) >= PARALLEL_MIN_GLYPHS or not font.is_folder
        with OutlineWorkers(threads if many else 1) as workers:
            use_threads(threads)
            return vectorize_job(job, paths, workers, page)


@dataclass(frozen=True)
class TransferEach:
    """``style-transfer``'s options for every font of a batch (``style-transfer --each``): one job, whose
    references, output and family each font replaces (a reference image, or a folder of references of one
    style, becomes ``<name>.<fmt>``)."""

    job: StyleTransferJob = StyleTransferJob(refs=(), output=Path())

    def outputs(self, font) -> list[str]:
        return [f"{font.name}.{self.job.fmt}"]

    def glyphs(self, font) -> int:
        """The glyphs a font makes: its characters."""
        return len(self.job.chars) if self.job.chars else SHEET_GLYPHS

    def convert(self, font, stage: Path, threads: int):
        """One font of the batch, written into ``stage`` under :meth:`outputs`' name: a JobReport."""
        from ..models.inference import use_threads
        from ..outlines.fit import OutlineWorkers
        from .transfer import run_style_transfer

        if self.job.ref_char is not None and len(font.inputs) != 1:
            raise InputError(f"{font.source}: --char names the letter of a single reference; this folder holds "
                             f"{len(font.inputs)} images")
        warnings = []
        job = replace(self.job, refs=tuple(font.inputs), output=stage / self.outputs(font)[0],
                      family=family_of(self.job.family, font), force=False)
        with OutlineWorkers(threads) as workers:
            use_threads(threads)
            report = run_style_transfer(job, warn=warnings.append, workers=workers)
        report.warnings += warnings
        return report
