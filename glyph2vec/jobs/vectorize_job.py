"""What a run of ``vectorize`` is asked to do: its options as one frozen value (:class:`VectorizeJob`),
importable without torch, so that the command line and a batch's planning process build and pass it on
(``vectorize --each`` replaces each font's inputs, output and family in one job)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..outlines.policy import OutlineSettings


@dataclass(frozen=True)
class VectorizeJob:
    """``vectorize``: glyph images (files or folders, a sheet, template pages) of one font -> one SVG each, a
    curves file and optionally a font; a batch holds one (:class:`glyph2vec.jobs.each.VectorizeEach`)."""

    inputs: tuple = ()  # images and folders of images (a batch: none)
    output: Path = Path()  # the folder of SVGs and curves.json (a batch: of the fonts)
    font: Path | None = None  # also this font (.ttf .otf .woff2 .ufo)
    fmt: str | None = None  # a batch's fonts' format (None: ttf)
    family: str = "Glyph2vec"  # a batch: followed by each font's name
    style: str = "Regular"
    checkpoint: Path | None = None  # reconstruction checkpoint (None: the shipped one)
    refine_steps: int = 0  # test-time refinement (0: the encoder's curves; the outline follows the image)
    settings: OutlineSettings = OutlineSettings()
    kern: bool = True
    hint: bool = True
    ufo_curves: str = "quadratic"
    unicase: bool = True
    recognise: bool = True  # images whose names name no letter are read by the shipped classifier
    follow: bool = True  # the outline follows the image where the curves do not
    sheet_chars: str | None = None  # a sheet's letters in reading order (None: read)
    preview: Path | None = None  # a sheet: a PNG of it with each found glyph boxed
    template: bool = False  # the images are template pages (refused if not)
    force: bool = False

    def vectorize_options(self) -> dict:
        """The keyword options :func:`glyph2vec.jobs.vectorize.vectorize` takes of these: one mapping, for
        every font of a batch and for a single run alike."""
        from ..images.follow import FollowSettings

        return dict(refine_steps=self.refine_steps, settings=self.settings, style=self.style, kern=self.kern,
                    hint=self.hint, follow=FollowSettings() if self.follow else None, ufo_curves=self.ufo_curves,
                    unicase=self.unicase)
