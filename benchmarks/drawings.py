"""How references are drawn (issue: whole letters, "References outside the model's styles"): what
``images.drawing.read_drawing`` reads on every val font, and outline fonts made from outline references.

- **Reading:** every val font's 26 capitals drawn at a cap height of 150 px, each read knowing its letter;
  the fonts whose seeded capital (the bench's one reference) is not read as solid are listed.
- **Outline references:** val has no outline (hollow) face, so one is made of each of 6 seeded val text
  fonts: its seeded capital drawn as its contour, a line 3% of the cap height wide. ``style-transfer``
  writes an outline font from it; each glyph, rendered at 256, is compared with the true font's glyph
  drawn as its contour in the same line: **broken** when it has more pieces of ink, **closed** when it
  has fewer enclosed holes. A contact sheet shows the reference, the true face drawn as outlines and the
  written font, "Hamburg HOxz" at 200 px: ``benchmarks/outline-refs-200px.png``.
"""

from __future__ import annotations

import tempfile
from collections import Counter
from pathlib import Path

import numpy as np

SEED = 4242
CAP_PX = 150
OUTLINE_FONTS = 6
LINE = 0.03  # the made outline references' line, a share of the cap height
CAPITALS = "ABCDEFGHIJKLMNOPQRSTUVWXYZ"
ALNUM = CAPITALS + "abcdefghijklmnopqrstuvwxyz0123456789"
RENDER = 256
SAMPLE = "Hamburg HOxz"


def _drawn(path: str, char: str, cap_px: int):
    from benchmarks.large import draw
    from benchmarks.measures import true_outline

    rec, units = true_outline(path, char)
    return draw(rec, units, cap_px) if rec else None


def _line(solid: np.ndarray, width: float) -> np.ndarray:
    from scipy import ndimage

    from glyph2vec.shapes.contours import disk

    return ndimage.binary_dilation(solid, disk(width / 2)) & ~ndimage.binary_erosion(solid, disk(width / 2))


def reading(corpus: Path) -> dict:
    from glyph2vec.images.drawing import Style, read_drawing

    fonts = sorted((corpus / "val").glob("*.[ot]tf"))
    rng = np.random.default_rng(SEED)
    per_style, seeded = Counter(), {}
    for f in fonts:
        ref = CAPITALS[int(rng.integers(26))]
        for c in CAPITALS:
            gray = _drawn(str(f), c, CAP_PX)
            if gray is None:
                continue
            d = read_drawing(gray, c)
            per_style[d.style] += 1
            if c == ref and d.style is not Style.SOLID:
                seeded[f.name] = (c, d.describe())
    return {"fonts": len(fonts), "styles": per_style, "seeded": seeded}


def outline_fonts(corpus: Path, tmp: Path) -> dict:
    import subprocess
    import sys

    from PIL import Image
    from fontTools.ttLib import TTFont

    from glyph2vec.fonts.read import open_font_path, render_font
    from glyph2vec.outlines.topology import ink_topology

    fonts = sorted((corpus / "val").glob("*.[ot]tf"))
    rng = np.random.default_rng(SEED + 1)
    picked = []
    for i in rng.permutation(len(fonts)):
        cmap = TTFont(str(fonts[i]), lazy=True).getBestCmap() or {}
        if all(ord(c) in cmap for c in ALNUM) and "brk" not in fonts[i].name:  # text faces
            picked.append(fonts[i])
        if len(picked) == OUTLINE_FONTS:
            break
    rows, sheet = [], []
    for f in picked:
        c = CAPITALS[int(rng.integers(26))]
        gray = _drawn(str(f), c, 200)
        ref = np.where(_line(gray < 0.5, LINE * 200), 0.0, 1.0)
        ref_path = tmp / f"{f.stem}-{c}.png"
        Image.fromarray(np.uint8(ref * 255)).save(ref_path)
        out = tmp / f"{f.stem}.ttf"
        r = subprocess.run([sys.executable, "-m", "glyph2vec", "style-transfer", str(ref_path), "--char", c,
                            "-o", str(out)], capture_output=True, text=True)
        if r.returncode != 0:
            rows.append({"font": f.name, "char": c, "error": r.stderr.strip()[-200:]})
            continue
        true = render_font(open_font_path(str(f)), ALNUM, RENDER)
        ours = render_font(open_font_path(str(out)), ALNUM, RENDER)
        width = LINE * RENDER * 36 / 64  # the line at the render's cap height (36 of 64 rows)
        broken = closed = 0
        for k in range(len(ALNUM)):
            t = ink_topology(_line(np.asarray(true.images[k]) < 128, width))
            o = ink_topology(np.asarray(ours.images[k]) < 128)
            broken += o.pieces > t.pieces
            closed += o.counters < t.counters
        rows.append({"font": f.name, "char": c, "broken": broken, "closed": closed, "glyphs": len(ALNUM)})
        sheet.append((f, ref_path, out))
    return {"rows": rows, "sheet": sheet}


def contact_sheet(sheet: list, out: Path, px: int = 200) -> None:
    """Per font: the reference, the true face drawn as outlines and the written outline font, SAMPLE at px."""
    from PIL import Image, ImageDraw

    from glyph2vec.fonts.read import open_font_path, render_font

    def line_image(path: str, outline: bool) -> Image.Image:
        g = render_font(open_font_path(path), SAMPLE.replace(" ", ""), px)
        imgs = [np.asarray(im) < 128 for im in g.images]
        if outline:
            imgs = [_line(m, LINE * px * 36 / 64) for m in imgs]
        crops = []
        for m in imgs:
            cols = np.nonzero(m.any(axis=0))[0]
            crops.append(m[:, cols.min():cols.max() + 1] if cols.size else m[:, : px // 4])
        gap = np.zeros((px, px // 12), bool)
        row = np.hstack([x for c in crops for x in (c, gap)])
        return Image.fromarray(np.uint8(np.where(row, 0, 255)))

    tiles = []
    for f, ref, font in sheet:
        a = Image.open(ref).convert("L")
        a = a.resize((int(a.width * px / a.height), px))
        b, c = line_image(str(f), True), line_image(str(font), False)
        w = a.width + 20 + max(b.width, c.width)
        tile = Image.new("L", (w, 2 * px + 30), 255)
        tile.paste(a, (0, px // 2))
        tile.paste(b, (a.width + 20, 0))
        tile.paste(c, (a.width + 20, px + 30))
        ImageDraw.Draw(tile).text((2, 2), f"{f.stem}: reference | true face drawn as outlines / written", fill=0)
        tiles.append(tile)
    save_stacked(tiles, out)


def save_stacked(tiles: list, out: Path, gap: int = 20) -> None:
    """Contact-sheet tiles (PIL images) one under the other, ``gap`` pixels apart, saved as ``out``."""
    from PIL import Image

    page = Image.new("L", (max(t.width for t in tiles), sum(t.height + gap for t in tiles)), 255)
    y = 0
    for t in tiles:
        page.paste(t, (0, y))
        y += t.height + gap
    page.save(out)


def bench_drawings(lines: list[str], corpus: Path) -> None:
    from glyph2vec.images.drawing import Style

    lines += ["## Reference drawings", ""]
    if not (corpus / "val").exists():
        lines += [f"Skipped: {corpus / 'val'} not found.", ""]
        return
    r = reading(corpus)
    lines += [__doc__.split("\n\n", 1)[1].strip(), "", "Command: `make bench ONLY=drawings`.", "",
              f"Read on {r['fonts']} val fonts × 26 capitals: " + ", ".join(
                  f"{s.value} {r['styles'].get(s, 0)}" for s in Style) + ". Seeded capitals not read as solid "
              "(these references are refused, or give an outline font): " + "; ".join(
                  f"{name} ({c}: {what})" for name, (c, what) in sorted(r["seeded"].items())) + ".", ""]
    with tempfile.TemporaryDirectory() as d:
        o = outline_fonts(corpus, Path(d))
        lines += ["| outline reference made of | letter | broken | counters closed | of glyphs |", "|---|---|---|---|---|"]
        for row in o["rows"]:
            if "error" in row:
                lines.append(f"| {row['font']} | {row['char']} | error: {row['error']} | | |")
            else:
                lines.append(f"| {row['font']} | {row['char']} | {row['broken']} | {row['closed']} | {row['glyphs']} |")
        ok = [row for row in o["rows"] if "error" not in row]
        if ok:
            n = sum(row["glyphs"] for row in ok)
            lines += ["", f"In all: {sum(row['broken'] for row in ok)} of {n} glyphs broken, "
                          f"{sum(row['closed'] for row in ok)} with a counter closed."]
        if o["sheet"]:
            contact_sheet(o["sheet"], Path("benchmarks/outline-refs-200px.png"))
            lines += ["", "Contact sheet: `benchmarks/outline-refs-200px.png`."]
    lines.append("")
