"""Outlines to binary fonts through FontBuilder: TrueType (glyf), OpenType (CFF) and WOFF2, with the
metadata of :mod:`glyph2vec.fonts.metadata` and a GPOS kern feature from the outlines; written
atomically."""

from __future__ import annotations

import io
import math
from pathlib import Path

from ..charsets import key_sample, key_text
from ..files import write_atomic
from ..names import cff_text
from ..shapes.convention import DEFAULT, Convention
from .metadata import (LANGUAGE_SYSTEMS, VENDOR_ID, FontWriteError, font_metadata, glyph_name, style_link,
                       win_metrics)
from ..outlines.outline import GlyphOutline
from ..outlines.tidy import font_structure


#: head.created / head.modified of reproducible fonts (seconds since 1904-01-01: 2024-01-01).
FIXED_TIMESTAMP = 3786912000
#: Binary font formats (the UFO source is :mod:`glyph2vec.fonts.ufo`'s).
BINARY_FORMATS = ("ttf", "otf", "woff2")


def build_font(outlines: dict[str, GlyphOutline], fmt: str, family: str = "Glyph2vec", style: str = "Regular",
               version: str = "1.000", convention: Convention = DEFAULT, timestamp: int | None = FIXED_TIMESTAMP,
               kern: bool = True, pairs: dict | None = None, hint: bool = True, unicase: bool = True):
    """Build a TTFont from per-character outlines; ``fmt`` is ttf, otf or woff2.

    The font carries its measured structure (:func:`glyph2vec.outlines.tidy.font_structure`): its italic
    angle in ``post`` and the ``hhea`` caret; a CFF font its zones as ``BlueValues``/``OtherBlues`` and
    its stems as ``StdHW``/``StdVW``; a TrueType one (``hint``) is hinted by ttfautohint, which finds
    the same zones in its letters (:func:`autohint`).

    ``kern``: a GPOS ``kern`` feature with pair adjustments computed from the outlines
    (:mod:`glyph2vec.fonts.kerning`), or ``pairs`` ({(char, char): units}, e.g. a UFO's). A letter whose other case is not among the outlines stands for
    it too (a capitals-only font types capitals for lowercase: a unicase font)."""
    from fontTools.fontBuilder import FontBuilder
    from fontTools.pens.reverseContourPen import ReverseContourPen
    from fontTools.pens.t2CharStringPen import T2CharStringPen
    from fontTools.pens.ttGlyphPen import TTGlyphPen

    if fmt not in BINARY_FORMATS:
        raise FontWriteError(f"unknown font format {fmt!r} (use one of {', '.join(BINARY_FORMATS)})")
    c = convention
    meta = font_metadata(outlines, family, style, version, c, unicase)
    cff = fmt == "otf"
    glyphs = {name: outline for name, (outline, _) in meta.glyphs.items()}
    order = list(glyphs)
    fb = FontBuilder(c.upm, isTTF=not cff)
    fb.setupGlyphOrder(order)
    fb.setupCharacterMap(meta.cmap)
    drawn = {}
    for name, outline in glyphs.items():
        if cff:
            pen = T2CharStringPen(outline.advance, None)
            outline.draw(ReverseContourPen(pen))  # CFF: outer contours counter-clockwise
            drawn[name] = pen.getCharString()
        else:
            pen = TTGlyphPen(None)
            outline.draw(pen)
            drawn[name] = pen.glyph(dropImpliedOnCurves=True)
    structure = font_structure(outlines)
    if cff:
        fb.setupCFF(meta.ps_name, {"FullName": cff_text(f"{family} {style}"), "ItalicAngle": -structure.italic_angle},
                    drawn, cff_private(structure))
    else:
        fb.setupGlyf(drawn)
    # hmtx lsb must equal the xMin of the stored control box, or renderers shift the glyph; the
    # same stored boxes give the win metrics, so that nothing is clipped
    if cff:
        top = fb.font["CFF "].cff.topDictIndex[0]
        boxes = {n: top.CharStrings[n].calcBounds(top.CharStrings) for n in order}
    else:
        glyf = fb.font["glyf"]
        boxes = {}
        for n in order:
            g = glyf[n]
            g.recalcBounds(glyf)
            boxes[n] = (g.xMin, g.yMin, g.xMax, g.yMax) if g.numberOfContours else None
    lsb = {n: (int(math.floor(b[0])) if b else 0) for n, b in boxes.items()}
    fb.setupHorizontalMetrics({n: (o.advance, lsb[n]) for n, o in glyphs.items()})
    win_ascent, win_descent = win_metrics(boxes.values())
    asc, desc, gap = meta.ascender, meta.descender, meta.line_gap
    rise, run = caret_slope(structure.italic_angle, c.upm)
    fb.setupHorizontalHeader(ascent=asc, descent=desc, lineGap=gap, caretSlopeRise=rise, caretSlopeRun=run)
    linked_family, linked_style, typographic = style_link(family, style)
    fb.setupNameTable({"familyName": linked_family, "styleName": linked_style,
                       "uniqueFontIdentifier": f"{version};{meta.ps_name}", "fullName": f"{family} {style}",
                       "psName": meta.ps_name, "version": f"Version {version}", **typographic}, mac=False)
    fb.setupOS2(sTypoAscender=asc, sTypoDescender=desc, sTypoLineGap=gap,
                usWinAscent=win_ascent, usWinDescent=win_descent, sxHeight=meta.x_height,
                sCapHeight=meta.cap_height, achVendID=VENDOR_ID, fsType=0,
                fsSelection=meta.fs_selection, usWeightClass=meta.weight_class, version=4)
    fb.font["head"].macStyle = (0x01 if meta.fs_selection & 0x20 else 0) | (0x02 if meta.fs_selection & 0x01 else 0)
    fb.font["OS/2"].recalcUnicodeRanges(fb.font)
    fb.font["OS/2"].recalcCodePageRanges(fb.font)
    if not cff:
        fb.font["prep"] = smart_dropout_prep()
    fb.setupPost(italicAngle=-structure.italic_angle)
    _add_features(fb.font, outlines, pairs if kern else {})
    if timestamp is not None:
        fb.updateHead(created=timestamp, modified=timestamp, fontRevision=float(version))
        fb.font.recalcTimestamp = False
    font = autohint(fb.font) if hint and not cff else fb.font
    if fmt == "woff2":
        font.flavor = "woff2"
    return font


#: CFF's default BlueScale, and the share of 1 / BlueScale a zone may span (the Type 1 rule that
#: BlueScale x the tallest zone stays under 1).
BLUE_SCALE = 0.039625
BLUE_ROOM = 0.95


def cff_private(structure) -> dict:
    """A CFF Private dict of a font's structure: its zones (the baseline and the tops in BlueValues,
    each from its line to its overshoot; the descender in OtherBlues) and its stems."""
    blues, others = [], []
    for z in structure.zones:
        lo, hi = sorted((z.flat, z.overshoot if z.overshoot is not None else z.flat))
        (others if z.name == "descender" else blues).append((int(lo), int(hi)))
    private = {"BlueValues": [v for pair in sorted(blues)[:7] for v in pair],
               "OtherBlues": [v for pair in sorted(others)[:5] for v in pair]}
    tallest = max([hi - lo for lo, hi in blues + others] + [1])
    private["BlueScale"] = min(BLUE_SCALE, BLUE_ROOM / tallest)
    if structure.std_hw:
        private["StdHW"] = structure.std_hw
    if structure.std_vw:
        private["StdVW"] = structure.std_vw
    return {k: v for k, v in private.items() if v != []}


def caret_slope(italic_angle: float, upm: int) -> tuple[int, int]:
    """hhea's caret slope (rise, run) of an italic angle (degrees, leaning right): upright (1, 0)."""
    if italic_angle == 0:
        return 1, 0
    return upm, int(round(upm * math.tan(math.radians(italic_angle))))


#: head.flags bit 3: "force ppem to integer values", which a hinted font sets (fontbakery's
#: integer_ppem_if_hinted).
HEAD_INTEGER_PPEM = 1 << 3


def autohint(font):
    """A TrueType font hinted by ttfautohint (its blue zones found from the font's own letters, which the
    tidy step put on one line each); a font it cannot hint (no Latin letter to find zones from, say)
    is returned as it was, unhinted."""
    from fontTools.ttLib import TTFont
    from ttfautohint import TAError, ttfautohint

    buf = io.BytesIO()
    font.save(buf)
    try:
        hinted = ttfautohint(in_buffer=buf.getvalue(), no_info=True, fallback_script="latn")
    except TAError:
        return font
    out = TTFont(io.BytesIO(hinted))
    out["head"].flags |= HEAD_INTEGER_PPEM  # hinted instructions assume whole pixel sizes
    for field in ("created", "modified"):  # ttfautohint stamps the time it ran: keep the font's own
        setattr(out["head"], field, getattr(font["head"], field))
    out.recalcTimestamp = font.recalcTimestamp
    return out


def kerning_pairs(outlines: dict[str, GlyphOutline]) -> dict[tuple[str, str], int]:
    """{(left key, right key): adjustment in font units} computed from the outlines
    (:mod:`glyph2vec.fonts.kerning`): what a written font's kern feature holds. Alternates kern as their
    default glyph does (one kerning class), ligatures as glyphs of their own."""
    from .kerning import kern_pairs, outline_profiles

    return with_alternates(kern_pairs(outline_profiles({k: o for k, o in outlines.items() if key_sample(k) == 0})),
                           outlines)


def with_alternates(pairs: dict, keys) -> dict:
    """Pairs of default glyphs given to every alternate of each side too (keys the font has)."""
    alternates: dict[str, list] = {}
    for k in keys:
        if key_sample(k):
            alternates.setdefault(key_text(k), []).append(k)
    if not alternates:
        return dict(pairs)
    out = {}
    for (a, b), v in pairs.items():
        for a2 in [a] + alternates.get(a, []):
            for b2 in [b] + alternates.get(b, []):
                out[(a2, b2)] = v
    return out


def _add_features(font, outlines: dict[str, GlyphOutline], pairs: dict | None = None) -> None:
    """The font's OpenType features (DFLT and latn): its ``liga`` and ``calt`` substitutions
    (:mod:`glyph2vec.fonts.features`) and a GPOS ``kern`` feature with pair adjustments (default: the
    outlines' :func:`kerning_pairs`; ``{}``: none)."""
    from fontTools.feaLib.builder import addOpenTypeFeaturesFromString

    from .features import substitution_features

    pairs = kerning_pairs(outlines) if pairs is None else pairs
    rules = "".join(f"    pos {glyph_name(a)} {glyph_name(b)} {v};\n" for (a, b), v in sorted(pairs.items()))
    fea = substitution_features(outlines) + (f"feature kern {{\n{rules}}} kern;\n" if rules else "")
    if fea:
        addOpenTypeFeaturesFromString(font, LANGUAGE_SYSTEMS + fea)


def smart_dropout_prep():
    """A TrueType 'prep' program turning on dropout control at every size (what fontbakery asks for)."""
    from fontTools.ttLib import newTable
    from fontTools.ttLib.tables import ttProgram

    prep = newTable("prep")
    prep.program = ttProgram.Program()
    prep.program.fromAssembly(["PUSHW[ ]", "511", "SCANCTRL[ ]", "PUSHB[ ]", "4", "SCANTYPE[ ]"])
    return prep


def write_font(outlines: dict[str, GlyphOutline], path: Path, fmt: str | None = None, **kwargs) -> None:
    """Build and save a font atomically; ``fmt`` defaults to the file's suffix."""
    path = Path(path)
    fmt = fmt or path.suffix.lower().lstrip(".")
    font = build_font(outlines, fmt, **kwargs)
    buf = io.BytesIO()
    font.save(buf)
    write_atomic(path, buf.getvalue())
