"""Fonts read for the datasets: a font path (``file`` or ``file#index``), its faces, and a face's glyphs
rendered with FreeType in the dataset convention (one scale a face: its cap height)."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from fontTools.misc.transform import Transform
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.recordingPen import DecomposingRecordingPen
from fontTools.ttLib import TTCollection, TTFont

from ..errors import Glyph2vecError
from ..files import split_font_path
from ..shapes.convention import DEFAULT, Convention
from ..outlines.coverage import field_to_pixels
from ..outlines.outline import recording_bounds


#: Font files read for datasets (a collection gives one font per face).
READ_SUFFIXES = (".ttf", ".otf", ".woff", ".woff2", ".ttc", ".otc")


class FontReadError(Glyph2vecError):
    """A font cannot be used; ``reason`` is a short machine-friendly tag."""

    def __init__(self, reason: str, detail: str = ""):
        super().__init__(f"{reason}: {detail}" if detail else reason)
        self.reason = reason
        self.detail = detail


def open_font_path(path: str) -> TTFont:
    """The face a dataset's font path (``file`` or ``file#index``) names (:func:`split_font_path`)."""
    file, index = split_font_path(path)
    return open_fonts(file)[index]


def open_fonts(path: Path) -> list[TTFont]:
    """Open a font file; a collection gives one TTFont per face."""
    try:
        if path.suffix.lower() in (".ttc", ".otc"):
            return list(TTCollection(str(path), lazy=True).fonts)
        return [TTFont(str(path), lazy=True)]
    except Exception as exc:  # noqa: BLE001 - fontTools raises many kinds for a broken file
        raise FontReadError("unreadable", f"{type(exc).__name__}: {exc}") from None


def _is_symbol_font(font: TTFont) -> bool:
    cmap = font.get("cmap")
    if cmap is None:
        return True
    return all(t.platformID == 3 and t.platEncID == 0 for t in cmap.tables)


@dataclass(frozen=True)
class FontGlyphs:
    """Glyph images of one face in the dataset convention."""

    images: np.ndarray  # (C, S, S) uint8, 255 = paper, 0 = ink
    units_per_field: float  # the face's scale (font units per field unit)
    outline_hash: str  # identifies the outlines; equal hashes = duplicate faces
    fit_scale: float = 1.0  # < 1 when the face was shrunk so that every glyph fits the canvas


def render_font(font: TTFont, chars: str, size: int, convention: Convention = DEFAULT) -> FontGlyphs:
    """Render ``chars`` of ``font`` in the dataset convention.

    One uniform scale per face puts its cap height (the 'H' ink height, else OS/2
    capHeight, else the tallest requested glyph) on ``convention.cap_height``; the
    scale is reduced for the whole face if any glyph would leave the canvas.
    Each glyph is centred horizontally; the baseline sits at ``baseline_y``.
    Raises :class:`FontReadError` with reasons ``symbol-font``, ``missing-char``,
    ``empty-outline``, ``unreadable``.
    """
    from fontTools.pens.freetypePen import FreeTypePen

    try:
        if _is_symbol_font(font):
            raise FontReadError("symbol-font")
        cmap = font.getBestCmap() or {}
        glyphset = font.getGlyphSet()
        names = []
        for ch in chars:
            name = cmap.get(ord(ch))
            if name is None or name not in glyphset:
                raise FontReadError("missing-char", repr(ch))
            names.append(name)
        recordings, boxes = [], []
        for ch, name in zip(chars, names):
            rec = DecomposingRecordingPen(glyphset)
            glyphset[name].draw(rec)
            box = recording_bounds(rec.value)
            if box is None or box[2] <= box[0] or box[3] <= box[1]:
                raise FontReadError("empty-outline", repr(ch))
            recordings.append(rec)
            boxes.append(box)
        cap_units = _cap_height_units(font, chars, boxes, glyphset, cmap)
    except FontReadError:
        raise
    except Exception as exc:  # noqa: BLE001 - a broken font can fail anywhere in fontTools
        raise FontReadError("unreadable", f"{type(exc).__name__}: {exc}") from None

    c = convention
    scale = cap_scale = c.cap_height / cap_units  # field units per font unit
    room_x = 2.0 - 2 * c.margin
    room_up = c.baseline_y + 1.0 - c.margin
    room_down = 1.0 - c.margin - c.baseline_y
    for x0, y0, x1, y1 in boxes:
        scale = min(scale, room_x / (x1 - x0))
        if y1 > 0:
            scale = min(scale, room_up / y1)
        if y0 < 0:
            scale = min(scale, room_down / -y0)
    to_pixels = field_to_pixels(size)
    images = np.empty((len(chars), size, size), dtype=np.uint8)
    digest = hashlib.sha1()
    for i, (rec, (x0, _, x1, _)) in enumerate(zip(recordings, boxes)):
        to_field = Transform(*c.font_to_field(1.0 / scale, (x0 + x1) / 2.0))
        pen = FreeTypePen(None)
        rec.replay(pen)
        coverage = pen.array(width=size, height=size, transform=to_pixels.transform(to_field))
        images[i] = np.round(255.0 * (1.0 - np.clip(coverage, 0.0, 1.0))).astype(np.uint8)
        digest.update(repr(rec.value).encode())
    return FontGlyphs(images, 1.0 / scale, digest.hexdigest(), scale / cap_scale)


def h_height(font: TTFont) -> float | None:
    """The top of the H's ink in font units (the cap height every measure here uses), None when the
    font has no H with ink above the baseline."""
    cmap, glyphset = font.getBestCmap() or {}, font.getGlyphSet()
    name = cmap.get(ord("H"))
    if name is None or name not in glyphset:
        return None
    bp = BoundsPen(glyphset)
    glyphset[name].draw(bp)
    return float(bp.bounds[3]) if bp.bounds is not None and bp.bounds[3] > 0 else None


def _cap_height_units(font, chars, boxes, glyphset, cmap) -> float:
    """The face's cap height: its H's top (:func:`h_height`), else OS/2 capHeight, else its tallest glyph."""
    h = h_height(font)
    if h is not None:
        return h
    os2 = font.get("OS/2")
    cap = getattr(os2, "sCapHeight", 0) if os2 is not None else 0
    if cap and cap > 0:
        return float(cap)
    return float(max(b[3] for b in boxes))
