"""FreeType renderings of outlines and fonts back onto a pixel grid (coverage, 1 = ink): what the
measurements and ``reconstruct`` read a written glyph as."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from fontTools.misc.transform import Transform
from fontTools.ttLib import TTFont

from ..shapes.convention import Convention, DEFAULT

if TYPE_CHECKING:
    from .outline import GlyphOutline


def field_to_pixels(size: int) -> Transform:
    """Field square -> FreeType bitmap coordinates (origin bottom-left, y up)."""
    half = size / 2.0
    return Transform(half, 0, 0, -half, half, half)


def font_coverage(path: Path, char: str, size: int, window_units: tuple) -> np.ndarray:
    """Render one glyph of a font file with FreeType: coverage (size, size), 1 = ink.

    ``window_units`` = (x0, y0, x1, y1) in font units, mapped onto the bitmap
    (y up, as FreeType's bitmaps are).
    """
    from fontTools.pens.freetypePen import FreeTypePen

    font = TTFont(str(path))
    glyphset = font.getGlyphSet()
    name = font.getBestCmap()[ord(char)]
    pen = FreeTypePen(glyphset)
    glyphset[name].draw(pen)
    x0, y0, x1, y1 = window_units
    sx, sy = size / (x1 - x0), size / (y1 - y0)
    return pen.array(width=size, height=size, transform=(sx, 0, 0, sy, -x0 * sx, -y0 * sy))


def recording_coverage(recording, size: int, transform) -> np.ndarray:
    """Rasterise a pen recording with FreeType: coverage (size, size), 1 = ink.

    ``transform`` maps the recording's coordinates to FreeType's bitmap space
    (origin bottom-left, y up, one unit per pixel).
    """
    return recording_coverage_rect(recording, size, size, transform)


def recording_coverage_rect(recording, width: int, height: int, transform) -> np.ndarray:
    """:func:`recording_coverage` on a ``width`` x ``height`` bitmap: coverage (height, width)."""
    from fontTools.pens.freetypePen import FreeTypePen
    from fontTools.pens.recordingPen import replayRecording

    pen = FreeTypePen(None)
    replayRecording(recording, pen)
    return pen.array(width=width, height=height, transform=transform)


def grid_coverage(recording, x0: float, y0: float, width: int, height: int, pitch: float) -> np.ndarray:
    """A recording (font units) rendered by FreeType on the grid of ``pitch`` font units a pixel whose
    bottom-left corner is (x0, y0), ``width`` x ``height`` pixels: coverage (height, width), 1 = ink, row 0
    at the top."""
    k = 1.0 / pitch
    return recording_coverage_rect(recording, width, height, (k, 0, 0, k, -x0 * k, -y0 * k))


def outline_coverage(outline: GlyphOutline, size: int, convention: Convention = DEFAULT) -> np.ndarray:
    """An outline (font units) rendered back onto the field square at ``size``: (size, size), 1 = ink.

    The inverse of the mapping :func:`glyph_outline` used (``Convention.font_to_field``),
    composed with the bitmap mapping exactly as the dataset does.
    """
    s = convention.units_per_field
    to_field = Transform(*convention.font_to_field(s, outline.x_shift))
    return recording_coverage(outline.recording, size, field_to_pixels(size).transform(to_field))
