"""Handwriting templates (`glyph2vec template`, then `glyph2vec vectorize PAGE... --font`): val fonts'
letters drawn into a template's cells with a seeded jitter, printed clean, scanned and photographed, and
read back; beside the same drawings handed over as a folder."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks.pages import JITTER_POSITION, JITTER_ROTATION, JITTER_SIZE, fill_page, flatbed_scan, phone_photo

TEMPLATE_FONTS = 3
TEMPLATE_SEED = 1357
LIGATURES = "fi fl ff th"
#: A cell's glyph is its drawing when their ink boxes (mm) overlap by this IoU.
READ_BOX_IOU = 0.9
#: A drawing deeper than this under the baseline (cap heights) runs beyond the canvas (0.444 caps, less its
#: one-pixel margin): it is drawn smaller on the canvas and its outline brought back to its written size.
LEAST_BELOW = 0.42
#: The letters whose written size is measured (they reach under the baseline).
DESCENDING = "gjpqy"
VARIANTS = {
    "clean page": lambda a, s: a,
    "flatbed scan (0.8° askew, blur, grey paper, noise, JPEG q85)": flatbed_scan,
    "phone photo (15° perspective, 2° turn, uneven light, noise, JPEG q70)": phone_photo,
}


def glyph_mask(font_path: Path, name: str, cap_px: float = 200.0) -> np.ndarray:
    """A written glyph's ink at ``cap_px`` per cap height (700 units), by glyph name (alternates have no
    code point), even-odd filled."""
    from fontTools.pens.recordingPen import RecordingPen
    from fontTools.ttLib import TTFont
    from skimage.draw import polygon

    from glyph2vec.outlines.bezier import flatten_recording

    gs = TTFont(str(font_path)).getGlyphSet()
    rec = RecordingPen()
    gs[name].draw(rec)
    polys = flatten_recording(rec.value, 2.0)
    if not polys:
        return np.zeros((4, 4), bool)
    k = cap_px / 700.0
    pts = np.vstack(polys)
    x0, y1 = pts[:, 0].min(), pts[:, 1].max()
    W = int((pts[:, 0].max() - x0) * k) + 4
    H = int((y1 - pts[:, 1].min()) * k) + 4
    mask = np.zeros((H, W), bool)
    for p in polys:
        rr, cc = polygon((y1 - p[:, 1]) * k + 2, (p[:, 0] - x0) * k + 2, mask.shape)
        mask[rr, cc] ^= True
    return mask


def _ymin(font_path: Path, name: str) -> float | None:
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.ttLib import TTFont

    gs = TTFont(str(font_path)).getGlyphSet()
    bp = BoundsPen(gs)
    gs[name].draw(bp)
    return None if bp.bounds is None else bp.bounds[1]


def _height(font_path: Path, name: str) -> float | None:
    """A written glyph's ink height, in cap heights (700 units)."""
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.ttLib import TTFont

    gs = TTFont(str(font_path)).getGlyphSet()
    bp = BoundsPen(gs)
    gs[name].draw(bp)
    return None if bp.bounds is None else (bp.bounds[3] - bp.bounds[1]) / 700.0


def _shaped(path: Path, text: str) -> list[str]:
    import uharfbuzz as hb
    from fontTools.ttLib import TTFont

    buf = hb.Buffer()
    buf.add_str(text)
    buf.guess_segment_properties()
    hb.shape(hb.Font(hb.Face(hb.Blob.from_file_path(str(path)))), buf)
    order = TTFont(str(path)).getGlyphOrder()
    return [order[i.codepoint] for i in buf.glyph_infos]


def _same_ink(a: tuple, b: tuple) -> bool:
    """Whether two ink boxes (y0, y1, x0, x1) overlap by READ_BOX_IOU."""
    h = max(0.0, min(a[1], b[1]) - max(a[0], b[0]))
    w = max(0.0, min(a[3], b[3]) - max(a[2], b[2]))
    area = lambda r: (r[1] - r[0]) * (r[3] - r[2])  # noqa: E731
    return h * w / max(area(a) + area(b) - h * w, 1e-9) >= READ_BOX_IOU


def _ots(path: Path) -> bool:
    import ots

    return ots.sanitize(str(path), str(path) + ".ots", capture_output=True).returncode == 0


def bench_templates(lines: list[str], recon, corpus: Path = Path("../shared/fonts"),
                    n_fonts: int = TEMPLATE_FONTS) -> None:
    import os
    import shutil

    from PIL import Image

    from glyph2vec.charsets import CHAR_SETS, key_text
    from glyph2vec.images.sheet import ON_BASELINE
    from glyph2vec.shapes.convention import char_metrics
    from glyph2vec.files import file_stem
    from glyph2vec.fonts.metadata import glyph_name
    from glyph2vec.images.follow import FollowSettings
    from glyph2vec.images.scan import read_page
    from glyph2vec.images.template import TemplateSpec, layout
    from glyph2vec.jobs.vectorize import vectorize
    from glyph2vec.learning.metrics import shape_iou

    lines += ["## Handwriting templates", ""]
    val = corpus / "val"
    if not val.exists():
        lines += [f"Skipped: {val} not found.", ""]
        return
    rng = np.random.default_rng(TEMPLATE_SEED)
    pool = sorted(p for p in val.glob("*.ttf"))
    fonts = [pool[i] for i in rng.choice(len(pool), size=min(n_fonts, len(pool)), replace=False)]
    spec = TemplateSpec(chars="alnum", samples=2, ligatures=LIGATURES)
    lay = layout(spec)
    cells = sum(len(p.cells) for p in lay.pages)
    stats = {v: {"right": 0, "cells": 0, "iou": [], "lig_iou": [], "base": [], "s": [], "valid": 0, "shrunk": 0,
                 "size": [], "warnings": 0} for v in VARIANTS}
    cap_of = {c.key: c.cap for p in lay.pages for c in p.cells}
    metrics = char_metrics()
    on_line = {c for c in CHAR_SETS["alnum"] if abs(metrics[c]["bottom"]) <= ON_BASELINE}  # letters on the line
    folder = {"iou": [], "base": []}
    shaping, fb_font = [], None
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for fi, font in enumerate(fonts):
            filled = [fill_page(lay, page, str(font), TEMPLATE_SEED + 10 * fi + page.number) for page in lay.pages]
            drawn = {d.key: d for _, ds in filled for d in ds}
            truth = {k: d.image < 128 for k, d in drawn.items()}
            # the same drawings as folders of single images: one a sample (a folder names a letter once)
            for sample in (0, 1):
                fo = tmp / f"folder{fi}-{sample}"
                fo.mkdir()
                for k, d in drawn.items():
                    if len(key_text(k)) == 1 and (" " in k) == bool(sample):
                        Image.fromarray(d.image).save(fo / f"{file_stem(key_text(k))}.png")
                out = tmp / f"fo{fi}-{sample}.ttf"
                vectorize(recon, sorted(fo.glob("*.png")), tmp / f"fo{fi}-{sample}", font=out,
                          follow=FollowSettings())
                for k in drawn:
                    if len(key_text(k)) == 1 and (" " in k) == bool(sample):
                        folder["iou"].append(shape_iou(glyph_mask(out, glyph_name(key_text(k))), truth[k]))
                        y = _ymin(out, glyph_name(key_text(k)))
                        if y is not None and key_text(k) in on_line:
                            folder["base"].append(abs(y / 700.0 - drawn[k].bottom))
            for vi, (vname, fn) in enumerate(VARIANTS.items()):
                st = stats[vname]
                paths = []
                for (im, ds), page in zip(filled, lay.pages):
                    a = fn(im, TEMPLATE_SEED + 10 * fi + page.number)
                    src = tmp / f"t{fi}-{vi}-{page.number + 1}.{'png' if vi == 0 else 'jpg'}"
                    Image.fromarray(a).save(src, **({} if vi == 0 else {"quality": 92}))
                    paths.append(src)
                    st["cells"] += len(ds)
                    rp = read_page(a.astype(np.float32) / 255.0, str(src))
                    if rp is None:
                        continue
                    got = {g[0].key: g[4] for g in rp.glyphs}
                    for d in ds:  # right: its cell's glyph is where the letter was drawn, and as large
                        st["right"] += int(d.key in got and _same_ink(got[d.key], d.box))
                out = tmp / f"t{fi}-{vi}.ttf"
                t = time.perf_counter()
                report = vectorize(recon, paths[::-1], tmp / f"tv{fi}-{vi}", font=out,
                                   follow=FollowSettings())  # pages in any order
                st["s"].append(time.perf_counter() - t)
                st["warnings"] += sum(n.startswith("warning") for n in report.notes)
                st["valid"] += int(_ots(out))
                for k, d in drawn.items():
                    mask = glyph_mask(out, glyph_name(k))
                    iou = shape_iou(mask, truth[k])
                    (st["iou"] if len(key_text(k)) == 1 else st["lig_iou"]).append(iou)
                    y = _ymin(out, glyph_name(k))
                    if y is not None and key_text(k) in on_line:
                        st["base"].append(abs(y / 700.0 - d.bottom))
                    if y is not None and len(key_text(k)) == 1 and d.bottom < -LEAST_BELOW:
                        st["shrunk"] += 1
                    if key_text(k) in DESCENDING and y is not None:  # written size against the drawing's
                        st["size"].append(_height(out, glyph_name(k)) / ((d.box[1] - d.box[0]) / cap_of[k]))
                if fi == 0:
                    shaping.append((vname, _shaped(out, "banana little"), _shaped(out, "fine")))
                    if vi == 0:
                        fb_font = tmp / "fontbakery.ttf"
                        shutil.copy(out, fb_font)
        fb = _fontbakery(fb_font, os.environ.get("FONTBAKERY") or shutil.which("fontbakery")) if fb_font else None
    import subprocess
    import sys

    t = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import torch"], check=True, capture_output=True)
    torch_s = time.perf_counter() - t
    n = len(fonts)
    lines += [f"`python -m benchmarks.run --only templates` ({n} val fonts, seeded): `glyph2vec template --samples 2 "
              f"--ligatures \"{LIGATURES}\"` ({len(lay.pages)} A4 pages, {cells} cells: 62 characters twice and "
              f"{len(LIGATURES.split())} ligatures), each cell filled with the font's letter at the cell's cap height "
              f"with a seeded jitter (position ±{JITTER_POSITION:.0%} of the cell, size ±{JITTER_SIZE:.0%}, rotation "
              f"±{JITTER_ROTATION:g}°; `benchmarks/pages.py`), printed at 300 dpi, then read by `vectorize PAGE2 PAGE1 "
              "-o DIR --font f.ttf` (pages given out of order; `jobs.vectorize.vectorize` in process). **Read as its "
              f"character**: the page's cell gives a glyph of its key whose ink box on the page is the drawn letter's "
              f"(box IoU ≥ {READ_BOX_IOU}: found where it was drawn, whole and alone). **Glyph IoU**: the written glyph (by name: alternates have no code point) against the "
              "drawing itself, each cropped to its ink box and fitted into 256×256 (`metrics.shape_iou`); its peer is the "
              "same drawings handed over as folders of single clean images (one folder a sample: a folder names a letter "
              "once). **Baseline error**, of the letters that stand on the baseline (" + "".join(sorted(on_line)) +
              "): where the written glyph's ink bottom stands against where the drawing's stood over the printed guide "
              "line, in cap heights; the folder's peer places each letter by its typical bottom (a folder has no "
              "line). **Beyond the canvas**: drawings whose descender reaches deeper than the canvas "
              f"({LEAST_BELOW} caps under the baseline): drawn smaller on the canvas, their outline brought back to "
              f"their written size. **Written size**: the written glyph's ink height over the drawing's, of every "
              f"{' '.join(DESCENDING)} (median, least and most). **Warnings**: cells whose ink ran over their box "
              "(all pages, every font).", "",
              "| page | read as its character | glyph IoU (letters) | ligatures' IoU | baseline error, cap heights "
              "(mean / 95th percentile / max) | beyond the canvas | written size of g j p q y (median / least / most) "
              "| warnings | OTS | s for all pages (in process) |", "|---|---|---|---|---|---|---|---|---|---|"]
    for vname, st in stats.items():
        b = np.asarray(st["base"])
        lines.append(f"| {vname} | {st['right']}/{st['cells']} ({100 * st['right'] / max(st['cells'], 1):.1f}%) | "
                     f"{np.mean(st['iou']):.4f} | {np.mean(st['lig_iou']):.4f} | {b.mean():.4f} / {np.quantile(b, 0.95):.4f} / "
                     f"{b.max():.4f} | {st['shrunk']} | {np.median(st['size']):.1%} / {min(st['size']):.1%} / "
                     f"{max(st['size']):.1%} | {st['warnings']} | {st['valid']}/{n} | {np.mean(st['s']):.1f} |")
    fb_ = np.asarray(folder["base"])
    lines.append(f"| the same drawings as folders | — | {np.mean(folder['iou']):.4f} | — | {fb_.mean():.4f} / "
                 f"{np.quantile(fb_, 0.95):.4f} / {fb_.max():.4f} | | | | | |")
    s_all = [v for st in stats.values() for v in st["s"]]
    lines += ["", f"Speed: {np.mean(s_all):.1f} s for all pages (128 glyphs) in process, against `python -c \"import "
              f"torch\"` {torch_s:.1f} s in the same run ({np.mean(s_all) / torch_s:.1f}×).", "",
              "Shaping (HarfBuzz, the first font's fonts): "]
    for vname, banana, fine in shaping:
        lines.append(f"- {vname}: \"banana little\" → `{' '.join(banana)}`; \"fine\" → `{' '.join(fine)}`")
    lines += ["", fb or "fontbakery not found (`FONTBAKERY=fb/bin/fontbakery make bench ONLY=templates`): skipped.", ""]


def _fontbakery(font: Path, exe: str | None) -> str | None:
    if not exe:
        return None
    from benchmarks.fonts import fontbakery_counts

    counts = fontbakery_counts(exe, font)
    return (f"fontbakery check-universal on the first font's clean-page TTF (alternates, calt, liga, kern): "
            f"FAIL {counts.get('FAIL', 0)}, ERROR {counts.get('ERROR', 0)} (checks that need the network), "
            f"WARN {counts.get('WARN', 0)}.")
