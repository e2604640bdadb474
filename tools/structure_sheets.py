"""The tidy step's committed pictures (issue: typeface structure), from the README's main command and two
val fonts (one seeded capital each):

- ``docs/tidy-300px.png``: "Hamburg HOxz" at 300 px a line, the true font | tidied | ``--no-tidy``,
  with the baseline, x-height and cap height drawn across;
- ``docs/hinting-12-24px.png``: a sample at 12, 16 and 24 px, hinted (FreeType's TrueType interpreter)
  and unhinted, each also magnified 3x.

    python tools/structure_sheets.py [--corpus ../shared/fonts]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

#: The val fonts of the sheet (by file stem) and the capital each is made from.
VAL_FONTS = (("gf-rethink-sans-400-normal", "H"), ("gf-shippori-mincho-b1-400-normal", "R"))
TEXT = "Hamburg HOxz"
HINT_TEXT = "Hamburgefonstiv HOxz 0123"
HINT_SIZES = (12, 16, 24)
LINE_PX = 300


def _glyph2vec(args):
    subprocess.run([sys.executable, "-m", "glyph2vec", "-q", *args], check=True, cwd=ROOT)


def _line(font_path: Path, px: int, label: str) -> Image.Image:
    """One line of TEXT in a ``px``-high strip (the H 0.62 of it), set by Pillow, with the baseline,
    x-height and cap height drawn across and a label."""
    probe = ImageFont.truetype(str(font_path), 1000)
    h = probe.getbbox("H")
    size = round(0.62 * px * 1000 / max(1, h[3] - h[1]))
    font = ImageFont.truetype(str(font_path), size)
    w = int(font.getlength(TEXT)) + 40
    im = Image.new("L", (max(w, 600), px + 40), 255)
    d = ImageDraw.Draw(im)
    asc, _ = font.getmetrics()
    base = 20 + int(0.8 * px)
    top = base - asc
    d.text((20, top), TEXT, font=font, fill=0)
    upm_scale = size / _upm(font_path)
    for y_units in (0, _height(font_path, "x"), _height(font_path, "H")):
        y = base - int(round(y_units * upm_scale))
        d.line([(0, y), (im.width, y)], fill=170)
    d.text((24, 4), label, fill=90, font=ImageFont.load_default())
    return im


def _upm(path: Path) -> int:
    from fontTools.ttLib import TTFont

    return TTFont(str(path), lazy=True)["head"].unitsPerEm


def _height(path: Path, ch: str) -> float:
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.ttLib import TTFont

    f = TTFont(str(path), lazy=True)
    gs = f.getGlyphSet()
    bp = BoundsPen(gs)
    gs[f.getBestCmap()[ord(ch)]].draw(bp)
    return bp.bounds[3]


def _stack(images: list[Image.Image]) -> Image.Image:
    w = max(i.width for i in images)
    out = Image.new("L", (w, sum(i.height for i in images)), 255)
    y = 0
    for i in images:
        out.paste(i, (0, y))
        y += i.height
    return out


def _side_by_side(images: list[Image.Image], gap: int = 30) -> Image.Image:
    h = max(i.height for i in images)
    out = Image.new("L", (sum(i.width for i in images) + gap * (len(images) - 1), h), 255)
    x = 0
    for i in images:
        out.paste(i, (x, 0))
        x += i.width + gap
    return out


def _freetype_line(path: Path, px: int, hinted: bool) -> np.ndarray:
    """HINT_TEXT rendered by FreeType at ``px`` px an em, hinted by the font's own TrueType bytecode or
    unhinted: gray (paper 255)."""
    import freetype

    face = freetype.Face(str(path))
    face.set_pixel_sizes(0, px)
    flags = freetype.FT_LOAD_RENDER | (0 if hinted else freetype.FT_LOAD_NO_HINTING)
    width = int(px * 0.8 * len(HINT_TEXT)) + 10
    out = np.zeros((int(px * 1.4) + 4, width), np.float32)
    pen, base = 2, int(px * 1.05)
    for ch in HINT_TEXT:
        face.load_char(ch, flags)
        g = face.glyph
        bm = g.bitmap
        if bm.width and bm.rows:
            a = np.array(bm.buffer, np.float32).reshape(bm.rows, bm.pitch)[:, :bm.width] / 255
            y0, x0 = base - g.bitmap_top, pen + g.bitmap_left
            ys, xs = slice(max(y0, 0), min(y0 + bm.rows, out.shape[0])), slice(max(x0, 0), min(x0 + bm.width, width))
            out[ys, xs] = np.maximum(out[ys, xs], a[ys.start - y0:ys.stop - y0, xs.start - x0:xs.stop - x0])
        pen += (g.advance.x + 32) >> 6 if hinted else round(g.linearHoriAdvance / 65536)
    return np.uint8(255 - np.round(out[:, :pen + 4] * 255))


def hinting_sheet(ttf_hinted: Path, ttf_plain: Path, out: Path) -> None:
    rows = []
    for px in HINT_SIZES:
        for label, path, hinted in (("hinted", ttf_hinted, True), ("unhinted", ttf_plain, False)):
            a = _freetype_line(path, px, hinted)
            im = Image.fromarray(a)
            big = im.resize((im.width * 3, im.height * 3), Image.NEAREST)
            tag = Image.new("L", (110, big.height), 255)
            ImageDraw.Draw(tag).text((4, 4), f"{px} px {label}", fill=0, font=ImageFont.load_default())
            rows.append(_side_by_side([tag, im, big], 20))
    _stack(rows).save(out)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--corpus", type=Path, default=ROOT.parent / "shared" / "fonts")
    a = ap.parse_args(argv)
    from benchmarks.large import draw
    from benchmarks.measures import true_outline
    from glyph2vec.files import file_stem

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        cases = [("the README's main command (R.png of ABeeZee)", ROOT / "examples" / "reference" / "R.png",
                  a.corpus / "train" / "gf-abeezee-400-normal.ttf")]
        for stem, ch in VAL_FONTS:
            true = a.corpus / "val" / f"{stem}.ttf"
            rec, units = true_outline(str(true), ch)
            ref = tmp / f"{stem}-{file_stem(ch)}.png"
            Image.fromarray(np.uint8(np.round(draw(rec, units, 100) * 255))).save(ref)
            cases.append((f"{stem}, from its {ch}", ref, true))
        blocks = []
        for name, ref, true in cases:
            made = {}
            for label, extra in (("tidied", []), ("--no-tidy", ["--no-tidy"])):
                made[label] = tmp / f"{ref.stem}-{label}.ttf"
                _glyph2vec(["style-transfer", str(ref), "-o", str(made[label]), "--force", *extra])
            lines = [_line(true, LINE_PX, f"{name}: the true font")]
            lines += [_line(made[k], LINE_PX, f"{name}: glyph2vec, {k}") for k in ("tidied", "--no-tidy")]
            blocks.append(_stack(lines))
        _stack(blocks).save(ROOT / "docs" / "tidy-300px.png")
        plain = tmp / "readme-plain.ttf"
        hinted = tmp / "readme-hinted.ttf"
        _glyph2vec(["style-transfer", "examples/reference/R.png", "-o", str(hinted), "--force"])
        _glyph2vec(["style-transfer", "examples/reference/R.png", "-o", str(plain), "--force", "--no-hint"])
        hinting_sheet(hinted, plain, ROOT / "docs" / "hinting-12-24px.png")
    print("wrote docs/tidy-300px.png, docs/hinting-12-24px.png")


if __name__ == "__main__":
    main()
