"""Large drawings and scans: every capital of seeded val fonts drawn at a cap height of 100 and 400 px,
clean and as photo-like scans, vectorized with the defaults beside potrace on the same images."""

from __future__ import annotations

import io
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

#: Cap heights the capitals are drawn at (px), seeded val fonts, their seed, the margin around the ink
#: (share of the cap height), and the side the shapes are compared at (ink box fitted, aspect kept).
CAPS = (100, 400)
N_FONTS = 8
SEED = 1357
MARGIN = 0.15
COMPARE_SIDE = 256
UPPER = "ABCDEFGHIJKLMNOPQRSTUVWXYZ"


def draw(recording, cap_units: float, cap_px: int) -> np.ndarray:
    """A glyph's outline (font units, y up) drawn with FreeType at ``cap_px`` px a cap height, cropped to
    its ink box plus MARGIN cap heights: gray float32, paper = 1."""
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.pens.recordingPen import replayRecording

    from glyph2vec.fontio import recording_coverage

    bp = BoundsPen(None)
    replayRecording(recording, bp)
    x0, y0, x1, y1 = bp.bounds
    k = cap_px / cap_units
    pad = MARGIN * cap_px
    w, h = int(np.ceil((x1 - x0) * k + 2 * pad)), int(np.ceil((y1 - y0) * k + 2 * pad))
    side = max(w, h)
    cov = recording_coverage(recording, side, (k, 0, 0, k, pad - x0 * k, pad - y0 * k))
    cov = cov[side - h:, :w]  # FreeType's bitmap rows run from the top; the drawing is the bottom-left w x h
    return (1.0 - np.clip(cov, 0, 1)).astype(np.float32)


def scan(gray: np.ndarray, cap_px: int, seed: int) -> np.ndarray:
    """A photo-like scan of a drawing: blur (sigma cap/160 px), grey ink and uneven grey paper, noise
    (sigma 8 of 255), JPEG at quality 50 -> gray float32, paper = 1."""
    from PIL import Image, ImageFilter

    rng = np.random.default_rng(seed)
    h, w = gray.shape
    im = Image.fromarray(np.uint8(np.round(gray * 255))).filter(ImageFilter.GaussianBlur(cap_px / 160))
    yy, xx = np.mgrid[0:h, 0:w]
    light = 0.82 + 0.1 * np.sin(xx / w * 3.0 + rng.uniform(0, 3)) * np.cos(yy / h * 2.0 + rng.uniform(0, 3))
    g = (40 + np.asarray(im, np.float32) * (235 - 40) / 255) * light + rng.normal(0, 8, (h, w))
    buf = io.BytesIO()
    Image.fromarray(np.uint8(np.clip(g, 0, 255))).save(buf, format="JPEG", quality=50)
    buf.seek(0)
    return np.asarray(Image.open(buf).convert("L"), dtype=np.float32) / 255.0


def mask_of(recording, flip: bool, side: int = 600) -> np.ndarray:
    """An outline rasterised with its ink box fitted into ``side`` (``flip``: its y runs down)."""
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.pens.recordingPen import replayRecording

    from glyph2vec.fontio import recording_coverage

    bp = BoundsPen(None)
    replayRecording(recording, bp)
    if bp.bounds is None:
        return np.zeros((side, side), bool)
    x0, y0, x1, y1 = bp.bounds
    k = 0.9 * side / max(x1 - x0, y1 - y0)
    t = (k, 0, 0, -k, -x0 * k + 0.05 * side, y1 * k + 0.05 * side) if flip else \
        (k, 0, 0, k, -x0 * k + 0.05 * side, -y0 * k + 0.05 * side)
    return recording_coverage(recording, side, t) >= 0.5


def stroke_px(gray: np.ndarray) -> float:
    """The thickest stroke of a drawing in its pixels: twice the largest distance from ink to paper."""
    from scipy.ndimage import distance_transform_edt

    return 2.0 * float(distance_transform_edt(gray < 0.5).max())


#: potrace's SVG coordinates per traced pixel (its path data, y up, before the group's transform).
POTRACE_UNITS = 10


def potrace_outline(gray: np.ndarray, mkbitmap_radius: float | None, blur: float = 0.0):
    """potrace (the Debian binary) on a drawing: thresholded at half grey, or after ``mkbitmap`` with
    that highpass filter radius and lowpass ``blur`` (its defaults otherwise: 2x scale, threshold
    0.45) -> recording, y up, POTRACE_UNITS a traced pixel."""
    from fontTools.pens.recordingPen import RecordingPen
    from fontTools.svgLib import SVGPath
    from PIL import Image

    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "in.pgm"
        bmp = Path(tmp) / "in.pbm"
        Image.fromarray(np.uint8(np.round(gray * 255))).save(src)
        if mkbitmap_radius is None:
            Image.fromarray(np.uint8(np.round(gray * 255))).point(lambda v: 255 if v >= 128 else 0).convert("1").save(bmp)
        else:
            subprocess.run(["mkbitmap", "-f", f"{mkbitmap_radius:.0f}", *(["-b", f"{blur:g}"] if blur else []), "-o", str(bmp), str(src)], check=True)
        svg = subprocess.run(["potrace", "-b", "svg", "--flat", "-o", "-", str(bmp)], check=True,
                             capture_output=True).stdout
    rec = RecordingPen()
    SVGPath.fromstring(svg).draw(rec)
    return rec.value


def _points(recording) -> int:
    return sum(len(a) for op, a in recording if op != "closePath")


def measures(recording, cap: float, truth: np.ndarray, flip: bool) -> tuple[float, float | None, int, int]:
    """(shape IoU against the truth mask, wiggle, sharp turns, points) of one outline."""
    from glyph2vec.metrics import shape_iou, turning, wiggle

    return (shape_iou(mask_of(recording, flip), truth, COMPARE_SIDE), wiggle(recording, cap),
            turning(recording, cap)[1], _points(recording))


def _height(recording) -> float:
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.pens.recordingPen import replayRecording

    bp = BoundsPen(None)
    replayRecording(recording, bp)
    return bp.bounds[3] - bp.bounds[1]


def seeded_fonts(corpus: Path, n: int = N_FONTS) -> list[str]:
    fonts = sorted(str(p) for p in (corpus / "val").glob("*.[ot]tf"))
    rng = np.random.default_rng(SEED)
    return [fonts[i] for i in sorted(rng.choice(len(fonts), size=min(n, len(fonts)), replace=False))]


def run_large(recon, corpus: Path, n_fonts: int = N_FONTS, caps=CAPS, vectorize_kwargs=None,
              potrace_blur: float = 0.0) -> dict:
    """Every capital of ``n_fonts`` seeded val fonts at each cap height, clean and scanned: per input
    kind, vectorize's and potrace's measures beside the true font's, ms a glyph, and vectorize's
    scale and baseline guess per font."""
    from PIL import Image

    from glyph2vec.convention import DEFAULT
    from glyph2vec.evaluate import true_outline
    from glyph2vec.pipeline import vectorize

    rows: dict = {}
    for cap in caps:
        for kind in ("clean", "scan"):
            r = rows.setdefault((cap, kind), {"ours": [], "potrace": [], "true": [], "ours_s": 0.0,
                                              "potrace_s": 0.0, "glyphs": 0, "scale": [], "baseline": []})
            for fi, font in enumerate(seeded_fonts(corpus, n_fonts)):
                chars = [c for c in UPPER]
                outlines = {c: true_outline(font, c) for c in chars}
                with tempfile.TemporaryDirectory() as tmp:
                    tmp = Path(tmp)
                    (tmp / "in").mkdir()
                    grays, paths = {}, []
                    for ci, c in enumerate(chars):
                        rec, cap_units = outlines[c]
                        g = draw(rec, cap_units, cap)
                        if kind == "scan":
                            g = scan(g, cap, SEED + 1000 * fi + ci)
                        grays[c] = g
                        p = tmp / "in" / f"{c}.png"
                        Image.fromarray(np.uint8(np.round(g * 255))).save(p)
                        paths.append(p)
                    t = time.perf_counter()
                    vectorize(recon, paths, tmp / "out", font=tmp / "f.ttf", kern=False, **(vectorize_kwargs or {}))
                    r["ours_s"] += time.perf_counter() - t
                    written = {c: true_outline(str(tmp / "f.ttf"), c) for c in chars}
                t = time.perf_counter()
                traced = {}
                for c in chars:
                    radius = None if kind == "clean" else max(4.0, 1.25 * stroke_px(draw(*outlines[c], cap)))
                    traced[c] = potrace_outline(grays[c], radius, potrace_blur)
                r["potrace_s"] += time.perf_counter() - t
                r["glyphs"] += len(chars)
                units = DEFAULT.cap_height_units  # the written fonts' cap height
                r["scale"].append(_height(written["H"][0]) / units / (_height(outlines["H"][0]) / outlines["H"][1]) - 1)
                offs = []
                for c in chars:
                    rec, cap_units = outlines[c]
                    truth = mask_of(rec, flip=False)
                    r["true"].append(measures(rec, cap_units, truth, False)[1:])
                    r["ours"].append(measures(written[c][0], written[c][1], truth, False))
                    r["potrace"].append(measures(traced[c], POTRACE_UNITS * cap * (2 if kind == "scan" else 1), truth, False))
                    from fontTools.pens.boundsPen import BoundsPen
                    from fontTools.pens.recordingPen import replayRecording

                    bt, bw = BoundsPen(None), BoundsPen(None)
                    replayRecording(rec, bt)
                    replayRecording(written[c][0], bw)
                    offs.append(bw.bounds[1] / units - bt.bounds[1] / cap_units)
                r["baseline"].append(float(np.median(offs)))
    return rows
