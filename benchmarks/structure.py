"""Typeface structure of a written font, as a type designer checks it (issue: typeface structure), in units
of a cap height of 700:

- **zone**: the letters flat at the bottom (``E F H I K L M N T Z x z``) and at the top (``E F H I T`` at
  the cap height, ``x z v w y`` at the x-height) should share their line exactly: the mean |deviation
  from the group's median| over those bottoms and tops;
- **semi**: line segments of at least 20 units within 0.1–5° of horizontal, or of vertical in an
  upright face, per glyph of A–Z a–z 0–9;
- **stem**: the coefficient of variation of stem widths: the left stem of ``H E F I L P B D R K`` read
  at a quarter of the cap height and of ``l i h n m r b k p`` at a third of the x-height, from a
  FreeType rendering; capitals and lowercase apart, then averaged.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

ALNUM = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"
FLAT_BOTTOM = "EFHIKLMNTZxz"
FLAT_CAP = "EFHIT"
FLAT_X = "xzvwy"
CAP_STEMS = "HEFILPBDRK"
LOWER_STEMS = "lihnmrbkp"
#: The measures' scale (a cap height of 700 units), the shortest line counted by semi (units at that
#: scale), the angles a "semi" line lies within (degrees), and an upright face's largest italic angle.
CAP = 700.0
SEMI_MIN_LENGTH = 20.0
SEMI_ANGLES = (0.1, 5.0)
UPRIGHT_MOST = 2.0
#: Pixels a cap height in the FreeType rendering the stems are read from.
STEM_CAP_PX = 400


def _glyph_recording(font, char: str):
    from fontTools.pens.recordingPen import DecomposingRecordingPen

    gs = font.getGlyphSet()
    name = font.getBestCmap().get(ord(char))
    if name is None:
        return None
    rec = DecomposingRecordingPen(gs)
    gs[name].draw(rec)
    return rec.value


def _bounds(rec):
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.pens.recordingPen import replayRecording

    bp = BoundsPen(None)
    replayRecording(rec, bp)
    return bp.bounds


def cap_height(font) -> float:
    """The font's cap height: the top of its H (else its OS/2 value, else 0.7 em)."""
    rec = _glyph_recording(font, "H")
    b = _bounds(rec) if rec else None
    if b:
        return float(b[3])
    os2 = font["OS/2"] if "OS/2" in font else None
    return float(getattr(os2, "sCapHeight", 0) or 0.7 * font["head"].unitsPerEm)


def lines_of(rec) -> list[tuple[tuple, tuple]]:
    """The straight segments of an outline: lineTo's, and closePath's closing line where it has one."""
    out, start, cur = [], None, None
    for op, pts in rec:
        if op == "moveTo":
            start = cur = pts[0]
        elif op == "lineTo":
            out.append((cur, pts[0]))
            cur = pts[0]
        elif op in ("qCurveTo", "curveTo"):
            if pts:
                cur = pts[-1] if pts[-1] is not None else cur
        elif op in ("closePath", "endPath"):
            if op == "closePath" and cur is not None and start is not None and tuple(cur) != tuple(start):
                out.append((cur, start))
            cur = start
    return out


def italic_angle(font) -> float:
    """The font's lean, degrees (positive: leaning right): post.italicAngle, negated."""
    return -float(font["post"].italicAngle) if "post" in font else 0.0


def zone_deviation(font) -> float | None:
    """zone (the module's definition), in units of a 700 cap height; None without any of the letters."""
    k = CAP / cap_height(font)
    devs = []
    for chars, side in ((FLAT_BOTTOM, 1), (FLAT_CAP, 3), (FLAT_X, 3)):
        values = []
        for c in chars:
            rec = _glyph_recording(font, c)
            b = _bounds(rec) if rec else None
            if b:
                values.append(b[side] * k)
        if values:
            med = float(np.median(values))
            devs += [abs(v - med) for v in values]
    return float(np.mean(devs)) if devs else None


def semi_per_glyph(font) -> float:
    """semi (the module's definition): near-horizontal (and, upright, near-vertical) lines a glyph."""
    k = CAP / cap_height(font)
    upright = abs(italic_angle(font)) < UPRIGHT_MOST
    lo, hi = SEMI_ANGLES
    count, glyphs = 0, 0
    for c in ALNUM:
        rec = _glyph_recording(font, c)
        if rec is None:
            continue
        glyphs += 1
        for (x0, y0), (x1, y1) in lines_of(rec):
            dx, dy = (x1 - x0) * k, (y1 - y0) * k
            if math.hypot(dx, dy) < SEMI_MIN_LENGTH:
                continue
            off_h = math.degrees(math.atan2(abs(dy), abs(dx)))
            if lo <= off_h <= hi or (upright and lo <= 90 - off_h <= hi):
                count += 1
    return count / max(glyphs, 1)


def _left_stem(path: str, char: str, height: float, cap: float) -> float | None:
    """The width of the first ink run from the left at ``height`` (font units), units at a 700 cap."""
    import freetype

    face = freetype.Face(path)
    upm = face.units_per_EM
    px_per_unit = STEM_CAP_PX / cap
    face.set_char_size(int(round(upm * px_per_unit * 64)))
    if face.get_char_index(ord(char)) == 0:
        return None
    face.load_char(char, freetype.FT_LOAD_RENDER | freetype.FT_LOAD_NO_HINTING)
    g = face.glyph
    bm = g.bitmap
    if bm.rows == 0 or bm.width == 0:
        return None
    img = np.array(bm.buffer, np.float32).reshape(bm.rows, bm.pitch)[:, :bm.width] / 255.0
    row = int(round(g.bitmap_top - height * px_per_unit))
    if not 0 <= row < bm.rows:
        return None
    cov = img[row]
    ink = np.nonzero(cov > 0.5)[0]
    if not len(ink):
        return None
    start = ink[0]
    end = start
    while end + 1 < len(cov) and cov[end + 1] > 0.5:
        end += 1
    # sub-pixel width: the coverage summed over the run and its two edge pixels
    lo, hi = max(start - 1, 0), min(end + 1, len(cov) - 1)
    width_px = float(cov[lo:hi + 1].sum())
    return width_px / px_per_unit * (CAP / cap)


def stem_cv(path: str) -> float | None:
    """stem (the module's definition): the stems' coefficient of variation, capitals and lowercase apart."""
    from fontTools.ttLib import TTFont

    font = TTFont(path, lazy=True)
    cap = cap_height(font)
    xrec = _glyph_recording(font, "x")
    xh = _bounds(xrec)[3] if xrec and _bounds(xrec) else 0.5 * font["head"].unitsPerEm
    cvs = []
    for chars, h in ((CAP_STEMS, cap / 4), (LOWER_STEMS, xh / 3)):
        w = [v for v in (_left_stem(path, c, h, cap) for c in chars) if v]
        if len(w) >= 3:
            cvs.append(float(np.std(w) / np.mean(w)))
    return float(np.mean(cvs)) if cvs else None


def structure(path: Path) -> dict:
    """zone, semi and stem of a font file."""
    from fontTools.ttLib import TTFont

    font = TTFont(str(path), lazy=True)
    return {"zone": zone_deviation(font), "semi": semi_per_glyph(font), "stem": stem_cv(str(path))}
