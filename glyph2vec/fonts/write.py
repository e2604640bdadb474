"""The one font writer of the jobs: outlines -> a binary font (:mod:`glyph2vec.fonts.build`) or a UFO
source (:mod:`glyph2vec.fonts.ufo`), by format, atomically."""

from __future__ import annotations

from pathlib import Path

from .build import BINARY_FORMATS, FIXED_TIMESTAMP, write_font
from ..outlines.outline import GlyphOutline

#: Font formats every writer takes (the suffix of the output names it).
WRITE_FORMATS = BINARY_FORMATS + ("ufo",)
WRITE_SUFFIXES = tuple("." + f for f in WRITE_FORMATS)


def write_outlines(outs: dict[str, GlyphOutline], path: Path, fmt: str, family: str = "Glyph2vec",
                   style: str = "Regular", timestamp: int | None = FIXED_TIMESTAMP, kern: bool = True,
                   pairs: dict | None = None, ufo_curves: str = "quadratic", source: dict | None = None,
                   hint: bool = True, unicase: bool = True) -> None:
    """Write ``outs`` as a font of format ``fmt`` (:data:`WRITE_FORMATS`) at ``path``; ``hint``: a TrueType
    font (ttf, woff2) is hinted by ttfautohint (a UFO carries its zones instead); ``unicase``: a letter
    whose other case the font lacks stands for it (:func:`glyph2vec.fonts.metadata.font_metadata`)."""
    if fmt == "ufo":
        from .ufo import write_ufo

        write_ufo(outs, path, family=family, style=style, kern=kern, curves=ufo_curves, source=source,
                  pairs=pairs, unicase=unicase)
    else:
        write_font(outs, path, fmt, family=family, style=style, timestamp=timestamp, kern=kern, pairs=pairs,
                   hint=hint, unicase=unicase)
