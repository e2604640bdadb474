"""Font specimens: a font set in text, so a designer sees it without installing it.

The PNG is set with FreeType (Pillow); the HTML page loads the font through ``@font-face``.
"""

from __future__ import annotations

import base64
import io
import math
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..errors import Glyph2vecError
from ..files import write_atomic


class SpecimenError(Glyph2vecError):
    """A font to set cannot be read."""


ALPHABET_LINES = ("ABCDEFGHIJKLMNOPQRSTUVWXYZ", "abcdefghijklmnopqrstuvwxyz", "0123456789")
#: The punctuation line: what the font has of the printable ASCII marks (a font without any has no such line,
#: and none is named as lacking: a font of letters is not a font missing its punctuation).
PUNCT_LINE = "!\"#$%&'()*+,-./:;<=>?@[\\]^_`{|}~"
SAMPLE = "Hamburgefonstiv 0123456789"
PANGRAM = "The quick brown fox jumps over the lazy dog"
WATERFALL = (12, 18, 24, 36, 48, 72, 100, 150, 200)  # px
#: Pixel sizes of the alphabet and sample lines.
ALPHABET_PX, SAMPLE_PX = 64, 110
MARGIN = 24
#: Pixel size of the line naming the characters a font lacks, and its gray (the labels' tone: nothing
#: the specimen prints besides the font's own glyphs is as dark as them).
LACKING_PX = 24
NOTE_GRAY = 128


def truetype(path: Path, px: int):
    """A Pillow font from a TTF, OTF or WOFF2 file (WOFF2 decompressed in memory)."""
    from PIL import ImageFont

    try:
        return ImageFont.truetype(io.BytesIO(_sfnt(Path(path))), px)
    except OSError as exc:  # FreeType refuses it
        raise SpecimenError(f"{path}: not a font FreeType can set ({exc})") from None


def _sfnt(path: Path) -> bytes:
    """A font file's bytes as plain sfnt (WOFF2 decompressed), every table read once to see it is whole:
    read once a file (and once again after it changes), whatever the number of lines set in it."""
    try:
        stamp = path.stat().st_mtime_ns
    except FileNotFoundError:
        raise SpecimenError(f"{path}: no such font file") from None
    return _read_sfnt(str(path), stamp)


@lru_cache(maxsize=8)
def _read_sfnt(path: str, stamp: int) -> bytes:
    from fontTools.ttLib import TTFont

    try:
        font = TTFont(path, lazy=False)  # every table read now: a truncated one fails here, in one line
        for tag in font.keys():
            font[tag]
        font.flavor = None
        buf = io.BytesIO()
        font.save(buf)
        return buf.getvalue()
    except FileNotFoundError:
        raise SpecimenError(f"{path}: no such font file") from None
    except Exception as exc:  # noqa: BLE001 - fontTools raises many kinds for a broken file
        why = str(exc).strip().splitlines()[0][:120] if str(exc).strip() else type(exc).__name__
        raise SpecimenError(f"{path}: not a readable font, truncated or corrupt ({why})") from None


def _open(path: Path):
    """The font of a file, read once (:func:`_sfnt`)."""
    from fontTools.ttLib import TTFont

    return TTFont(io.BytesIO(_sfnt(Path(path))))


def _lines(font_path: Path, waterfall: bool = True, text: str | None = None) -> list[tuple[str, int]]:
    """(text, px) of each line, set only in the characters the font has (no .notdef boxes: a capitals-only
    font's sample loses its digits, its digit line goes; :func:`lacking` names what was left out); a
    unicase font (its lowercase code points on its capitals' glyphs) gets one alphabet line, not the same
    one twice; ``text`` is set in place of the sample and the pangram. Lines left empty are dropped."""
    font = _open(font_path)
    best = font.getBestCmap() or {}
    cmap = set(best)

    def has(line: str) -> str:
        return " ".join("".join(c for c in word if ord(c) in cmap) for word in line.split()).strip()

    alphabet = list(ALPHABET_LINES)
    if unicase(best):
        alphabet.remove(ALPHABET_LINES[1])
    lines = [(has(line), ALPHABET_PX) for line in alphabet + [PUNCT_LINE]]
    sample = text if text is not None else SAMPLE
    lines += [(has(sample), SAMPLE_PX)] + ([(has(PANGRAM), 48)] if text is None else [])
    if waterfall:
        lines += [(has(sample), px) for px in WATERFALL]
    return [(t, px) for t, px in lines if t]


def unicase(cmap: dict) -> bool:
    """Whether a font's lowercase letters are its capitals (the unicase mapping a capitals-only font is
    written with: each of a-z maps to the glyph of its capital)."""
    present = [c for c in ALPHABET_LINES[1] if ord(c) in cmap]
    return bool(present) and all(cmap[ord(c)] == cmap.get(ord(c.upper())) for c in present)


def lacking(font_path: Path, text: str | None = None) -> str:
    """The characters the specimen asks for (the alphabet, the digits, the sample and pangram, or
    ``text``) that the font does not have, in order, each once."""
    cmap = set(_open(font_path).getBestCmap() or {})
    wanted = "".join(ALPHABET_LINES) + (text if text is not None else SAMPLE + PANGRAM)
    return "".join(dict.fromkeys(c for c in wanted if not c.isspace() and ord(c) not in cmap))


def font_label(path: Path) -> str:
    """What a font is called in a specimen: its full name (name ID 4), else its file's name."""
    try:
        name = _open(path)["name"].getDebugName(4)
    except (SpecimenError, KeyError):
        name = None
    return name or Path(path).name


def specimen_image(font_path: Path, compare: Path | None = None, width: int = 2400,
                   text: str | None = None) -> np.ndarray:
    """The specimen as a uint8 gray image (H, W): the characters the font lacks named first, then each
    line in the font and under it in ``compare`` (labelled by its name); as wide as its longest line
    (``width`` at least), so no line of the waterfall is cut."""
    from PIL import Image, ImageDraw, ImageFont

    label = ImageFont.load_default()
    heads = {font_path: "{px}px", **({compare: font_label(compare)} if compare else {})}
    gutter = MARGIN + max(60, *(int(label.getlength(h.format(px=200))) + 12 for h in heads.values()))
    lines = _lines(font_path, text=text)
    fonts = {(path, px): truetype(path, px) for _, px in lines for path in heads}
    width = max([width] + [gutter + int(math.ceil(fonts[path, px].getlength(t))) + MARGIN
                           for t, px in lines for path in heads])
    rows = []
    missing = lacking(font_path, text)
    if missing:
        im = Image.new("L", (width, LACKING_PX + 16), 255)
        ImageDraw.Draw(im).text((4, 8), f"not in the font ({len(missing)}): {' '.join(missing)}",
                                font=ImageFont.load_default(size=LACKING_PX), fill=NOTE_GRAY)
        rows.append(np.asarray(im))
    for t, px in lines:
        for path, head in heads.items():
            f = fonts[path, px]
            asc, desc = f.getmetrics()
            im = Image.new("L", (width, asc + desc + 8), 255)
            d = ImageDraw.Draw(im)
            d.text((gutter, 4), t, font=f, fill=0)
            d.text((4, 4), head.format(px=px), font=label, fill=128)
            rows.append(np.asarray(im))
    return np.vstack(rows)


def specimen_png(font_path: Path, out: Path, compare: Path | None = None, text: str | None = None) -> None:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(specimen_image(font_path, compare, text=text)).save(buf, format="PNG")
    write_atomic(out, buf.getvalue())


def specimen_html(font_path: Path, out: Path, compare: Path | None = None, text: str | None = None) -> None:
    """An HTML page that loads the font(s) through @font-face (embedded as data: URLs): the lines of
    :func:`specimen_image`, the characters the font lacks named first."""
    from html import escape

    def face(name, path):
        kind = {"ttf": "truetype", "otf": "opentype", "woff2": "woff2"}.get(Path(path).suffix.lower()[1:], "truetype")
        data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
        return f"@font-face {{ font-family: '{name}'; src: url(data:font/{kind};base64,{data}) format('{kind}'); }}"

    faces = [face("G2VSpecimen", font_path)] + ([face("G2VCompare", compare)] if compare else [])
    body = []
    missing = lacking(font_path, text)
    if missing:
        body.append(f'<p class="lacks">not in the font ({len(missing)}): {escape(" ".join(missing))}</p>')
    name = escape(font_label(compare)) if compare else ""
    for line, px in _lines(font_path, text=text):
        body.append(f'<div class="line" style="font-size:{px}px"><span class="px">{px}px</span>'
                    f'<span class="g">{escape(line)}</span></div>')
        if compare:
            body.append(f'<div class="line" style="font-size:{px}px"><span class="px">{name}</span>'
                        f'<span class="c">{escape(line)}</span></div>')
    html = ("<!doctype html><html><head><meta charset='utf-8'><title>specimen</title><style>"
            + " ".join(faces)
            + " body{margin:24px;background:#fff;color:#000} .line{white-space:nowrap;line-height:1.3}"
              " .px{font:11px sans-serif;color:#888;display:inline-block;min-width:60px;padding-right:8px}"
              " .lacks{font:13px sans-serif;color:#808080}"
              " .g{font-family:'G2VSpecimen'} .c{font-family:'G2VCompare'}"
              "</style></head><body>" + "\n".join(body) + "</body></html>\n")
    write_atomic(out, html)
