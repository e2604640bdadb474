"""Font specimens: a font set in text, so a designer sees it without installing it.

The PNG is set with FreeType (Pillow); the HTML page loads the font through ``@font-face``.
"""

from __future__ import annotations

import base64
import io
from pathlib import Path

import numpy as np

from ..errors import Glyph2vecError
from ..files import write_atomic


class SpecimenError(Glyph2vecError):
    """A font to set cannot be read."""


ALPHABET_LINES = ("ABCDEFGHIJKLMNOPQRSTUVWXYZ", "abcdefghijklmnopqrstuvwxyz", "0123456789")
SAMPLE = "Hamburgefonstiv 0123456789"
PANGRAM = "The quick brown fox jumps over the lazy dog"
WATERFALL = (12, 18, 24, 36, 48, 72, 100, 150, 200)  # px
#: Pixel sizes of the alphabet and sample lines.
ALPHABET_PX, SAMPLE_PX = 64, 110
MARGIN = 24


def truetype(path: Path, px: int):
    """A Pillow font from a TTF, OTF or WOFF2 file (WOFF2 decompressed in memory)."""
    from PIL import ImageFont

    path = Path(path)
    font = _open(path)
    if font.flavor is not None:
        font.flavor = None
    buf = io.BytesIO()
    font.save(buf)
    buf.seek(0)
    try:
        return ImageFont.truetype(buf, px)
    except OSError as exc:  # FreeType refuses it
        raise SpecimenError(f"{path}: not a font FreeType can set ({exc})") from None


def _open(path: Path):
    from fontTools.ttLib import TTFont

    try:
        font = TTFont(str(path), lazy=False)  # every table read now: a truncated one fails here, in one line
        for tag in font.keys():
            font[tag]
        return font
    except FileNotFoundError:
        raise SpecimenError(f"{path}: no such font file") from None
    except Exception as exc:  # noqa: BLE001 - fontTools raises many kinds for a broken file
        why = str(exc).strip().splitlines()[0][:120] if str(exc).strip() else type(exc).__name__
        raise SpecimenError(f"{path}: not a readable font, truncated or corrupt ({why})") from None


def _lines(font_path: Path, waterfall: bool = True) -> list[tuple[str, int]]:
    """(text, px) of each line, set only in the characters the font has (no .notdef boxes: a capitals-only
    font's sample loses its digits, its digit line goes); lines left empty are dropped."""
    cmap = set(_open(font_path).getBestCmap() or {})

    def has(text: str) -> str:
        return " ".join("".join(c for c in word if ord(c) in cmap) for word in text.split()).strip()

    lines = [(has(line), ALPHABET_PX) for line in ALPHABET_LINES]
    lines += [(has(SAMPLE), SAMPLE_PX), (has(PANGRAM), 48)]
    if waterfall:
        lines += [(has(SAMPLE), px) for px in WATERFALL]
    return [(t, px) for t, px in lines if t]


def specimen_image(font_path: Path, compare: Path | None = None, width: int = 2400) -> np.ndarray:
    """The specimen as a uint8 gray image (H, W): each line in the font, and under it in ``compare``."""
    from PIL import Image, ImageDraw, ImageFont

    rows = []
    label = ImageFont.load_default()
    for text, px in _lines(font_path):
        for path in [font_path] + ([compare] if compare else []):
            f = truetype(path, px)
            asc, desc = f.getmetrics()
            im = Image.new("L", (width, asc + desc + 8), 255)
            d = ImageDraw.Draw(im)
            d.text((MARGIN + 60, 4), text, font=f, fill=0)
            d.text((4, 4), f"{px}px" if path == font_path else "true", font=label, fill=128)
            rows.append(np.asarray(im))
    return np.vstack(rows)


def specimen_png(font_path: Path, out: Path, compare: Path | None = None) -> None:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(specimen_image(font_path, compare)).save(buf, format="PNG")
    write_atomic(out, buf.getvalue())


def specimen_html(font_path: Path, out: Path, compare: Path | None = None) -> None:
    """An HTML page that loads the font(s) through @font-face (embedded as data: URLs)."""
    def face(name, path):
        kind = {"ttf": "truetype", "otf": "opentype", "woff2": "woff2"}.get(Path(path).suffix.lower()[1:], "truetype")
        data = base64.b64encode(Path(path).read_bytes()).decode("ascii")
        return f"@font-face {{ font-family: '{name}'; src: url(data:font/{kind};base64,{data}) format('{kind}'); }}"

    faces = [face("G2VSpecimen", font_path)] + ([face("G2VCompare", compare)] if compare else [])
    body = []
    for text, px in _lines(font_path):
        body.append(f'<div class="line" style="font-size:{px}px"><span class="px">{px}px</span>'
                    f'<span class="g">{text}</span></div>')
        if compare:
            body.append(f'<div class="line" style="font-size:{px}px"><span class="px">true</span>'
                        f'<span class="c">{text}</span></div>')
    html = ("<!doctype html><html><head><meta charset='utf-8'><title>specimen</title><style>"
            + " ".join(faces)
            + " body{margin:24px;background:#fff;color:#000} .line{white-space:nowrap;line-height:1.3}"
              " .px{font:11px sans-serif;color:#888;display:inline-block;width:60px}"
              " .g{font-family:'G2VSpecimen'} .c{font-family:'G2VCompare'}"
              "</style></head><body>" + "\n".join(body) + "</body></html>\n")
    write_atomic(out, html)
