"""What every written font says of itself, computed once for the TTF/OTF/WOFF2 builder and the UFO
builder alike: the glyph set and its Unicode mapping (a letter stands for its missing other case),
the vertical metrics measured from the glyphs, the line gap, the cap and x heights, the weight
class and style bits, and the names."""

from __future__ import annotations

import math
from dataclasses import dataclass

from fontTools.pens.recordingPen import RecordingPen

from ..charsets import glyph_key, key_sample, key_text
from ..errors import Glyph2vecError
from ..names import postscript_name
from ..shapes.convention import DEFAULT, Convention
from ..outlines.outline import GlyphOutline


class FontWriteError(Glyph2vecError):
    """A font (binary or UFO) cannot be written as asked."""


def _char_name(char: str) -> str:
    from fontTools.agl import UV2AGL

    cp = ord(char)
    return UV2AGL.get(cp, f"uni{cp:04X}" if cp <= 0xFFFF else f"u{cp:05X}")


#: The suffix of an alternate glyph's name before its sample number (``a.alt1``).
ALT_SUFFIX = ".alt"


def glyph_name(key: str) -> str:
    """The glyph name of a glyph key (:mod:`glyph2vec.charsets`), by the AGL's rules: ``A``, ``f_i`` for a
    ligature, ``a.alt1`` for a letter's second sample."""
    text, sample = key_text(key), key_sample(key)
    base = "_".join(_char_name(c) for c in text)
    return base if sample == 0 else f"{base}{ALT_SUFFIX}{sample}"


def key_of_glyph_name(name: str) -> str | None:
    """The glyph key a glyph name written by :func:`glyph_name` stands for (None: a name of no text)."""
    from fontTools.agl import toUnicode

    base, dot, suffix = name.partition(".")
    number = suffix[len(ALT_SUFFIX) - 1:]
    if dot and not (f"{dot}{suffix}".startswith(ALT_SUFFIX) and number.isdigit()):
        return None
    sample = int(number) if dot else 0
    text = toUnicode(base)
    if not text or any(not c.isprintable() or c.isspace() for c in text):
        return None
    return glyph_key(text, sample)


def notdef(convention: Convention = DEFAULT) -> GlyphOutline:
    """The .notdef glyph: a box of the cap height."""
    rec = RecordingPen()
    w, h, t = 500, convention.cap_height_units, 50
    for box, cw in (((50, 0, 50 + w, h), True), ((50 + t, t, 50 + w - t, h - t), False)):
        x0, y0, x1, y1 = box
        pts = [(x0, y0), (x0, y1), (x1, y1), (x1, y0)] if cw else [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        rec.moveTo(pts[0])
        for p in pts[1:]:
            rec.lineTo(p)
        rec.closePath()
    return GlyphOutline(tuple(rec.value), (50, 0, 50 + w, h), w + 100)


#: Letters whose tops make the ascender and whose bottoms make the descender of the typo metrics.
ASCENDER_LETTERS, DESCENDER_LETTERS = "bdfhklt", "gjpqy"


def vertical_metrics(outlines: dict, convention: Convention = DEFAULT) -> tuple[int, int]:
    """(typo ascender, typo descender) measured from the glyphs: the highest ascender letter (at
    least the cap height) and the lowest descender letter; the convention's values where none."""
    tops = [outlines[ch].bounds[3] for ch in ASCENDER_LETTERS if ch in outlines and outlines[ch].bounds]
    bottoms = [outlines[ch].bounds[1] for ch in DESCENDER_LETTERS if ch in outlines and outlines[ch].bounds]
    caps = [o.bounds[3] for ch, o in outlines.items() if ch.isupper() and o.bounds]
    asc = max(tops + caps) if tops or caps else convention.ascender_units
    desc = min(bottoms) if bottoms else convention.descender_units
    return int(round(asc)), int(round(min(desc, 0)))


def measured_height(outlines: dict, char: str, default: int) -> int:
    """Top of ``char``'s ink when the font has it (OS/2 capHeight from H, xHeight from x), else ``default``."""
    o = outlines.get(char)
    return int(round(o.bounds[3])) if o is not None and o.bounds else default


def _italic(style: str) -> bool:
    s = style.lower()
    return "italic" in s or "oblique" in s


def fs_selection(style: str) -> int:
    """OS/2 fsSelection: ITALIC 0x01, BOLD 0x20 (a Bold style, weight 700, not SemiBold or ExtraBold),
    REGULAR 0x40, USE_TYPO_METRICS 0x80."""
    bits = (0x01 if _italic(style) else 0) | (0x20 if weight_class(style) == 700 else 0)
    return (bits or 0x40) | 0x80


#: Line spacing of every written font, in ems (USE_TYPO_METRICS is set; hhea repeats the typo metrics).
LINE_SPACING = 1.2
#: The language systems every written font's GPOS (and a UFO's features.fea) declares.
LANGUAGE_SYSTEMS = "languagesystem DFLT dflt;\nlanguagesystem latn dflt;\n"
#: OS/2 vendor ID of written fonts.
VENDOR_ID = "G2V "


#: Weight classes by the names style names use (longest first: "SemiBold" before "Bold").
WEIGHT_WORDS = (("extralight", 200), ("ultralight", 200), ("semibold", 600), ("demibold", 600), ("extrabold", 800),
                ("ultrabold", 800), ("thin", 100), ("light", 300), ("medium", 500), ("bold", 700), ("black", 900),
                ("heavy", 900))


def weight_class(style: str) -> int:
    """OS/2 usWeightClass from the style name ("Light" 300, "SemiBold" 600, "Bold" 700, ...), else 400."""
    s = style.lower().replace(" ", "").replace("-", "")
    return next((w for word, w in WEIGHT_WORDS if word in s), 400)


def style_link(family: str, style: str) -> tuple[str, str, dict]:
    """The names a style is linked by (name IDs 1 and 2, and 16 and 17 when they differ): a Regular, Bold,
    Italic or Bold Italic keeps its family; any other weight is its own family of four (``Family Light``,
    ``Regular``), under the typographic family ``Family`` and subfamily ``Light``."""
    weight, italic = weight_class(style), _italic(style)
    if weight in (400, 700):
        return family, style, {}
    word = style.replace("Italic", "").replace("Oblique", "").strip() or style
    return f"{family} {word}", "Italic" if italic else "Regular", {"typographicFamily": family,
                                                                     "typographicSubfamily": style}


def win_metrics(boxes) -> tuple[int, int]:
    """(usWinAscent, usWinDescent): exactly the glyphs' extent (Windows clips outside it; fontbakery
    wants no more), of their boxes (xMin, yMin, xMax, yMax), None for an empty glyph."""
    boxes = [b for b in boxes if b]
    y_max = int(math.ceil(max([b[3] for b in boxes] + [1])))
    y_min = int(math.floor(min([b[1] for b in boxes] + [0])))
    return y_max, -y_min


@dataclass(frozen=True)
class FontMetadata:
    """What a written font says of itself, whatever its format."""

    family: str
    style: str
    version: str  # "major.minor"
    ps_name: str
    glyphs: dict  # {glyph name: (GlyphOutline, [code points])}, .notdef and space first
    ascender: int  # typo (and hhea) ascender, measured
    descender: int  # typo descender (<= 0), measured
    line_gap: int  # so that a line is LINE_SPACING ems
    cap_height: int  # the H's top, else the convention's
    x_height: int  # the x's top, else the convention's
    weight_class: int
    fs_selection: int

    @property
    def cmap(self) -> dict[int, str]:
        return {cp: name for name, (_, cps) in self.glyphs.items() for cp in cps}


def font_metadata(outlines: dict[str, GlyphOutline], family: str = "Glyph2vec", style: str = "Regular",
                  version: str = "1.000", convention: Convention = DEFAULT, unicase: bool = True) -> FontMetadata:
    """The metadata of a font of outlines by glyph key (:mod:`glyph2vec.charsets`: characters, and their
    alternates and ligatures, which take no code point and come after them). ``unicase``: a letter whose other
    case is not among the outlines stands for it too (a capitals-only font types capitals for lowercase: a
    unicase font); False: it does not (the other case types nothing)."""
    from ..names import check_font_name

    try:
        check_font_name(family, "the family name")
        check_font_name(style, "the style name")
    except Glyph2vecError as exc:
        raise FontWriteError(str(exc)) from None
    c = convention
    glyphs = {".notdef": (notdef(c), []), "space": (GlyphOutline((), None, c.upm // 4), [0x20, 0xA0])}
    for key, outline in sorted(outlines.items(), key=lambda kv: (key_sample(kv[0]), len(key_text(kv[0])), kv[0])):
        glyphs[glyph_name(key)] = (outline, [ord(key)] if len(key) == 1 else [])  # alternates and ligatures: no code point
    for ch in sorted(k for k in outlines if len(k) == 1 and unicase):
        other = ch.swapcase()
        if ch.isalpha() and len(other) == 1 and other != ch and other not in outlines:
            glyphs[glyph_name(ch)][1].append(ord(other))
    asc, desc = vertical_metrics(outlines, c)
    gap = max(0, int(round(LINE_SPACING * c.upm)) - (asc - desc))
    return FontMetadata(family, style, version, postscript_name(family, style), glyphs, asc, desc, gap,
                        measured_height(outlines, "H", c.cap_height_units),
                        measured_height(outlines, "x", c.x_height_units), weight_class(style), fs_selection(style))
