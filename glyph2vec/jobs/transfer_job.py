"""What a run of ``style-transfer`` is asked to do: its options as one frozen value (:class:`StyleTransferJob`),
importable without torch, so that the command line and a batch's planning process build and pass it on
(``style-transfer --each`` replaces each font's references, output and family in one job)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..outlines.policy import OutlineSettings


@dataclass(frozen=True)
class StyleTransferJob:
    refs: tuple  # reference image paths (one font)
    output: Path  # the font to write
    fmt: str | None = "ttf"  # ttf, otf, woff2 or ufo (the command line's None: the output's suffix's)
    ufo_curves: str = "quadratic"  # a UFO's outlines: quadratic (the TTF's points) or cubic
    family: str = "Glyph2vec Transfer"
    style: str = "Regular"
    ref_char: str | None = None  # the letter of a single reference (else its file name's, else recognised)
    chars: str | None = None  # characters to generate (None: the model's set)
    refine_steps: int | None = None  # style refinement steps (None: DEFAULT_STYLE_REFINE_STEPS)
    svg_dir: Path | None = None
    curves: Path | None = None
    preview: Path | None = None
    checkpoint: Path | None = None
    settings: OutlineSettings = OutlineSettings()
    kern: bool = True  # a GPOS kern feature from the outlines
    hint: bool = True  # a TrueType font hinted by ttfautohint
    as_solid: bool = False  # take every reference as a solid letter (no outline, inline or stencil reading)
    corner_radius: float | None = None  # convex corners rounded to this radius, font units (None: read from the
    #   references, outlines.corners.reference_style: round, square or a pixel face; 0: as the model draws them)
    weights: tuple | None = None  # a family: one font a weight (100-900), written into the folder ``output``
    variable: bool = False  # with weights: one variable TTF (axis wght), its designspace and UFO masters instead
    report_json: Path | None = None  # the report written as JSON here too (--json)
    unicase: bool = True  # a letter whose other case the font lacks stands for it (fonts.metadata.font_metadata)
    force: bool = False
