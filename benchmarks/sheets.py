"""Alphabet sheets: pages rendered from val fonts, split and vectorized as one page."""

from __future__ import annotations

import io
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

#: The page: 62 letters in 5 rows (the issue's layout), cap height in pixels, seeded val fonts.
SHEET_ROWS = ("ABCDEFGHIJKLM", "NOPQRSTUVWXYZ", "abcdefghijklm", "nopqrstuvwxyz", "0123456789")
SHEET_CAP = 120
SHEET_FONTS = 6
SHEET_SEED = 2468
SKEW_DEG = 2.0


def render_sheet(font_path: str, cap: int = SHEET_CAP, boxed: bool = False):
    """A page of SHEET_ROWS set in the font at cap height ``cap`` px -> (gray uint8 page, each letter's
    ink box centre (x, y) on it, each letter's own image (gray uint8) as a folder would hold it)."""
    from PIL import Image, ImageDraw, ImageFont

    from glyph2vec.files import split_font_path

    path, index = split_font_path(font_path)
    probe = ImageFont.truetype(str(path), 1000, index=index)
    h_box = probe.getbbox("H")
    size = max(8, round(cap * 1000 / max(1, h_box[3] - h_box[1])))
    font = ImageFont.truetype(str(path), size, index=index)
    boxes = {ch: font.getbbox(ch) for row in SHEET_ROWS for ch in row}
    cell = max(b[2] - b[0] for b in boxes.values()) + cap // 2
    asc, desc = font.getmetrics()
    line = asc + desc + cap // 2
    W = cell * max(map(len, SHEET_ROWS)) + cell
    H = line * len(SHEET_ROWS) + line
    im = Image.new("L", (W, H), 255)
    d = ImageDraw.Draw(im)
    centres, singles = [], []
    for r, row in enumerate(SHEET_ROWS):
        for k, ch in enumerate(row):
            b = boxes[ch]
            x = cell // 2 + k * cell + (cell - (b[2] - b[0])) / 2 - b[0]
            y = line // 2 + r * line
            d.text((x, y), ch, font=font, fill=0)
            centres.append((x + (b[0] + b[2]) / 2, y + (b[1] + b[3]) / 2))
            if boxed:  # a template's box around each cell, apart from the ink
                d.rectangle([cell // 2 + k * cell + 4, y - cap // 5, cell // 2 + (k + 1) * cell - 4,
                             y + asc + desc + cap // 8], outline=0, width=3)
            one = Image.new("L", (cell, line + cap // 2), 255)
            ImageDraw.Draw(one).text(((cell - (b[2] - b[0])) / 2 - b[0], cap // 4), ch, font=font, fill=0)
            singles.append(np.asarray(one))
    return np.asarray(im), centres, singles


def _scan(a: np.ndarray, seed: int) -> np.ndarray:
    """A photo-like scan of a page: blur, uneven grey paper, grey ink, noise, JPEG at quality 50."""
    from PIL import Image, ImageFilter

    rng = np.random.default_rng(seed)
    h, w = a.shape
    im = Image.fromarray(a).filter(ImageFilter.GaussianBlur(1.2))
    yy, xx = np.mgrid[0:h, 0:w]
    light = 0.82 + 0.1 * np.sin(xx / w * 3.0 + rng.uniform(0, 3)) * np.cos(yy / h * 2.0 + rng.uniform(0, 3))
    g = (40 + np.asarray(im, np.float32) * (235 - 40) / 255) * light + rng.normal(0, 6, (h, w))
    buf = io.BytesIO()
    Image.fromarray(np.uint8(np.clip(g, 0, 255))).save(buf, format="JPEG", quality=50)
    buf.seek(0)
    return np.asarray(Image.open(buf).convert("L"))


def _rotate(a: np.ndarray, deg: float) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.fromarray(a).rotate(deg, resample=Image.BICUBIC, expand=True, fillcolor=255))


def _rotated_point(p, size, deg):
    """Where point p of an image of ``size`` (w, h) lands after PIL's rotate(deg, expand=True)."""
    w, h = size
    t = math.radians(deg)
    W = abs(w * math.cos(t)) + abs(h * math.sin(t))
    H = abs(w * math.sin(t)) + abs(h * math.cos(t))
    dx, dy = p[0] - w / 2, p[1] - h / 2
    return W / 2 + dx * math.cos(t) + dy * math.sin(t), H / 2 - dx * math.sin(t) + dy * math.cos(t)


VARIANTS = {
    "clean": lambda a, s: a,
    "photo-like scan (blur, uneven grey paper, noise, JPEG q50)": _scan,
    f"skewed {SKEW_DEG:g}°": lambda a, s: _rotate(a, SKEW_DEG),
    "boxed template": None,  # drawn with its boxes
}


def _written_masks(font_path: Path, chars: str, side: int = 256) -> list[np.ndarray]:
    from glyph2vec.fonts.read import open_font_path, render_font

    g = render_font(open_font_path(str(font_path)), chars, side)
    return [im < 128 for im in g.images]


def bench_sheets(lines: list[str], recon, corpus: Path = Path("../shared/fonts"), n_fonts: int = SHEET_FONTS) -> None:
    from PIL import Image

    from glyph2vec.images import normalize
    from glyph2vec.images import sheet as sh
    from glyph2vec.learning.dataset import load_dataset
    from glyph2vec.images.follow import FollowSettings
    from glyph2vec.learning.metrics import shape_iou
    from glyph2vec.jobs.vectorize import vectorize

    lines += ["## Alphabet sheets", ""]
    val62 = Path("data/val62.npz")
    if not val62.exists():
        lines += ["Skipped: data/val62.npz not found.", ""]
        return
    ds = load_dataset(val62)
    chars = "".join(SHEET_ROWS)
    rng = np.random.default_rng(SHEET_SEED)
    fonts = [ds.paths[i] for i in rng.choice(len(ds), size=min(n_fonts, len(ds)), replace=False)]
    stats = {v: {"found": 0, "right": 0, "iou": [], "folder_iou": [], "pages": 0, "s": []} for v in VARIANTS}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for fi, font in enumerate(fonts):
            truth = _written_masks(Path(font), chars)
            clean, centres, singles = render_sheet(font)
            from glyph2vec.files import file_stem

            def folder_iou(fn, tag):
                """The same letters, each degraded alike, handed over as a folder of single images."""
                folder = tmp / f"folder{fi}-{tag}"
                folder.mkdir()
                for ch, one in zip(chars, singles):
                    Image.fromarray(one if fn is None else fn(one, fi)).save(folder / f"{file_stem(ch)}.png")
                vectorize(recon, sorted(folder.glob("*.png")), tmp / f"fo{fi}-{tag}", font=tmp / f"fo{fi}-{tag}.ttf",
                          follow=FollowSettings(), kern=False)
                return [shape_iou(a, b) for a, b in zip(_written_masks(tmp / f"fo{fi}-{tag}.ttf", chars), truth)]

            for vi, (name, fn) in enumerate(VARIANTS.items()):
                page = render_sheet(font, boxed=True)[0] if fn is None else fn(clean, fi)
                src = tmp / f"sheet{fi}-{vi}.png"
                Image.fromarray(page).save(src)
                st = stats[name]
                st["pages"] += 1
                t = time.perf_counter()
                try:
                    split = sh.split_sheet(page.astype(np.float32) / 255.0, str(src))
                except normalize.InputError:
                    continue
                found = len(split.glyphs)
                st["found"] += min(found, len(chars))
                if found == len(chars):
                    # each found glyph's box must hold its letter's drawn centre (moved as the page was)
                    right = 0
                    for g, c in zip(split.glyphs, centres):
                        if "skewed" in name:
                            c = _rotated_point(c, clean.shape[::-1], SKEW_DEG)
                            c = _rotated_point(c, page.shape[::-1], -split.skew)
                        r0, r1, c0, c1 = g.box
                        right += int(r0 - 2 <= c[1] <= r1 + 2 and c0 - 2 <= c[0] <= c1 + 2)
                    st["right"] += right
                    out = tmp / f"out{fi}-{vi}"
                    vectorize(recon, [src], out, font=tmp / f"s{fi}-{vi}.ttf", follow=FollowSettings(), kern=False,
                              sheet_chars=chars)
                    st["s"].append(time.perf_counter() - t)
                    written = _written_masks(tmp / f"s{fi}-{vi}.ttf", chars)
                    st["iou"] += [shape_iou(a, b) for a, b in zip(written, truth)]
                    st["folder_iou"] += folder_iou(fn, vi)
        # whole process, as a user runs it, on the first font's clean page and its scan
        torch_s = _timed([sys.executable, "-c", "import torch"])
        cli = {}
        for vi, name in enumerate(list(VARIANTS)[:2]):
            src = tmp / f"sheet0-{vi}.png"
            cli[name] = _timed([sys.executable, "-m", "glyph2vec", "vectorize", str(src), "--chars", "alnum", "-o",
                                str(tmp / f"cli{vi}"), "--font", str(tmp / f"cli{vi}.ttf")])
        cli["the same 62 letters as a folder of single images"] = _timed(
            [sys.executable, "-m", "glyph2vec", "vectorize", str(tmp / "folder0-0"), "-o", str(tmp / "clifolder"),
             "--font", str(tmp / "clifolder.ttf")])
    n = len(chars)
    lines += [f"`python -m benchmarks.run` part `sheets` ({len(fonts)} val fonts, seeded): each font set on one page, "
              f"{len(chars)} letters in {len(SHEET_ROWS)} rows ({' / '.join(SHEET_ROWS)}) at a cap height of "
              f"{SHEET_CAP} px (PIL, FreeType), then split and vectorized as `glyph2vec vectorize SHEET.png --chars "
              "alnum -o DIR --font f.ttf` does (`jobs.vectorize.vectorize` with `sheet_chars`). Variants: the clean page; a "
              "photo-like scan of it (blur 1.2 px, grey ink on unevenly lit grey paper, noise σ 6, JPEG q50, seeded); "
              f"the page turned {SKEW_DEG:g}°; the page drawn with a box around every letter's cell. **Found and "
              "right**: the page split into exactly its letters, and each glyph's box holding its letter's drawn "
              "centre (moved with the page where it was turned). **IoU**: the written font's glyph against the true "
              "font's, each rendered at 256 and cropped to its ink box and fitted, aspect kept, into 256×256 "
              "(`metrics.shape_iou`); beside it the same letters handed over as a folder of single images "
              "(one PNG per letter at the same size, degraded alike: each scanned with the same seed, each turned "
              "alike; the boxed page's folder holds the letters without boxes), through the folder path.", "",
              "| page | found and right | glyph IoU | same glyphs as a folder | s per page (in process) |",
              "|---|---|---|---|---|"]
    for name, st in stats.items():
        total = st["pages"] * n
        lines.append(f"| {name} | {st['right']}/{total} ({100 * st['right'] / max(total, 1):.1f}%) | "
                     f"{np.mean(st['iou']):.4f} | {np.mean(st['folder_iou']):.4f} | "
                     f"{np.mean(st['s']):.1f} |" if st["iou"] else f"| {name} | {st['found']}/{total} found | — | — | — |")
    lines += ["", "Whole process for a 62-letter page (`glyph2vec vectorize SHEET.png --chars alnum -o DIR --font f.ttf`, "
              "first font): " + ", ".join(f"{k}: **{v:.1f} s**" for k, v in cli.items())
              + f", beside `python -c \"import torch\"` {torch_s:.1f} s in the same run "
              f"({', '.join(f'{v / torch_s:.1f}×' for v in cli.values())}).", ""]


def _timed(cmd: list[str]) -> float:
    t = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    return time.perf_counter() - t
