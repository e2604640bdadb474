"""Large drawings and scans: every capital of seeded val fonts drawn at a cap height of 100 and 400 px,
clean and as photo-like scans, vectorized with the defaults beside potrace on the same images."""

from __future__ import annotations

import io
import shutil
import subprocess
import sys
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
SPECIMEN_PNG = Path("benchmarks/large-400px.png")


def _bounds(recording):
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.pens.recordingPen import replayRecording

    bp = BoundsPen(None)
    replayRecording(recording, bp)
    return bp.bounds


def _height(recording) -> float:
    x0, y0, x1, y1 = _bounds(recording)
    return y1 - y0


def draw(recording, cap_units: float, cap_px: int) -> np.ndarray:
    """A glyph's outline (font units, y up) drawn with FreeType at ``cap_px`` px a cap height, cropped to
    its ink box plus MARGIN cap heights: gray float32, paper = 1."""
    from glyph2vec.outlines.coverage import recording_coverage

    x0, y0, x1, y1 = _bounds(recording)
    k = cap_px / cap_units
    pad = MARGIN * cap_px
    w, h = int(np.ceil((x1 - x0) * k + 2 * pad)), int(np.ceil((y1 - y0) * k + 2 * pad))
    side = max(w, h)
    cov = recording_coverage(recording, side, (k, 0, 0, k, pad - x0 * k, pad - y0 * k))
    cov = cov[side - h:, :w]  # FreeType's bitmap rows run from the top; the drawing is the bottom-left w x h
    return (1.0 - np.clip(cov, 0, 1)).astype(np.float32)


#: Degradations of a drawing: blur (sigma, per px of cap height), noise (sigma, of 255), JPEG quality.
#: "scan": a flatbed scan; "photo": a phone photo of the page, blurrier, noisier, more compressed.
DEGRADED = {"scan": (1 / 160, 8.0, 50), "photo": (1 / 100, 12.0, 40)}
INPUTS = ("clean",) + tuple(DEGRADED)


def scan(gray: np.ndarray, cap_px: int, seed: int, kind: str = "scan") -> np.ndarray:
    """A drawing as a scan or photo (:data:`DEGRADED`): blurred, grey ink and unevenly lit grey paper,
    noise, JPEG -> gray float32, paper = 1."""
    blur, noise, quality = DEGRADED[kind]
    from PIL import Image, ImageFilter

    rng = np.random.default_rng(seed)
    h, w = gray.shape
    im = Image.fromarray(np.uint8(np.round(gray * 255))).filter(ImageFilter.GaussianBlur(blur * cap_px))
    yy, xx = np.mgrid[0:h, 0:w]
    light = 0.82 + 0.1 * np.sin(xx / w * 3.0 + rng.uniform(0, 3)) * np.cos(yy / h * 2.0 + rng.uniform(0, 3))
    g = (40 + np.asarray(im, np.float32) * (235 - 40) / 255) * light + rng.normal(0, noise, (h, w))
    buf = io.BytesIO()
    Image.fromarray(np.uint8(np.clip(g, 0, 255))).save(buf, format="JPEG", quality=quality)
    buf.seek(0)
    return np.asarray(Image.open(buf).convert("L"), dtype=np.float32) / 255.0


def mask_of(recording, flip: bool, side: int = 600) -> np.ndarray:
    """An outline rasterised with its ink box fitted into ``side`` (``flip``: its y runs down)."""
    from glyph2vec.outlines.coverage import recording_coverage

    bounds = _bounds(recording)
    if bounds is None:
        return np.zeros((side, side), bool)
    x0, y0, x1, y1 = bounds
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


#: potrace's speckle filter on scans (``-t``): paths under (the traced cap height / this)^2 px go.
SPECKLE_PER_CAP = 25


def potrace_outline(gray: np.ndarray, mkbitmap_radius: float | None, blur: float = 0.0, cap: float = 0.0):
    """potrace (the Debian binary) on a drawing: thresholded at half grey, or after ``mkbitmap`` with
    that highpass filter radius and lowpass ``blur`` (its defaults otherwise: 2x scale, threshold
    0.45) and speckles under (2 ``cap`` / SPECKLE_PER_CAP)^2 px suppressed -> recording, y up,
    POTRACE_UNITS a traced pixel."""
    from fontTools.pens.recordingPen import RecordingPen
    from fontTools.svgLib import SVGPath
    from PIL import Image

    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / "in.pgm"
        bmp = Path(tmp) / "in.pbm"
        im = Image.fromarray(np.uint8(np.round(gray * 255)))
        if mkbitmap_radius is None:
            im.point(lambda v: 255 if v >= 128 else 0).convert("1").save(bmp)
        else:
            im.save(src)
            subprocess.run(["mkbitmap", "-f", f"{mkbitmap_radius:.0f}", *(["-b", f"{blur:g}"] if blur else []), "-o", str(bmp), str(src)], check=True)
        speckle = ["-t", f"{(2 * cap / SPECKLE_PER_CAP) ** 2:.0f}"] if mkbitmap_radius is not None and cap else []
        svg = subprocess.run(["potrace", "-b", "svg", "--flat", *speckle, "-o", "-", str(bmp)], check=True,
                             capture_output=True).stdout
    rec = RecordingPen()
    SVGPath.fromstring(svg).draw(rec)
    return rec.value


def vtracer_seconds(paths: list[Path]) -> float | None:
    """Seconds vtracer (PyPI's, in process, binary colour mode, its defaults otherwise) takes to trace the
    images into SVGs; None where it is not installed (``pip install .[bench]``)."""
    try:
        import vtracer
    except ImportError:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        for p in paths:
            vtracer.convert_image_to_svg_py(str(p), str(Path(tmp) / f"{p.stem}.svg"), colormode="binary")
        return time.perf_counter() - t


def _points(recording) -> int:
    return sum(len(a) for op, a in recording if op != "closePath")


def measures(recording, cap: float, truth: np.ndarray, flip: bool) -> tuple[float, float | None, int, int]:
    """(shape IoU against the truth mask, wiggle, sharp turns, points) of one outline."""
    from glyph2vec.learning.metrics import shape_iou, turning, wiggle

    return (shape_iou(mask_of(recording, flip), truth, COMPARE_SIDE), wiggle(recording, cap),
            turning(recording, cap)[1], _points(recording))


def seeded_fonts(corpus: Path, n: int = N_FONTS) -> list[str]:
    fonts = sorted(str(p) for p in (corpus / "val").glob("*.[ot]tf"))
    rng = np.random.default_rng(SEED)
    return [fonts[i] for i in sorted(rng.choice(len(fonts), size=min(n, len(fonts)), replace=False))]


def mkbitmap_radius(gray_clean: np.ndarray) -> float:
    """mkbitmap's highpass radius for a drawing: above its thickest stroke (1.25x, at least mkbitmap's 4)."""
    return max(4.0, 1.25 * stroke_px(gray_clean))


#: mkbitmap's lowpass blur radius on scans, per px of cap height (1 px at 400 px, 0.25 at 100: within 0.003 of the best of
#: 0 / 0.5 / 1 / 2 / 4 px tried on the bench's scans and photos at each size).
MKBITMAP_BLUR = 1 / 400


def run_large(recon, corpus: Path, n_fonts: int = N_FONTS, caps=CAPS, vectorize_kwargs=None, keep: Path | None = None,
              kinds=INPUTS, fonts: list[str] | None = None) -> dict:
    """Every capital of ``n_fonts`` seeded val fonts at each cap height, clean and scanned, each font
    a folder of 26 images cropped to the ink: per input, vectorize's and potrace's measures beside
    the true font's, seconds per stage, the written fonts (in ``keep``), and vectorize's scale and
    baseline guess per font (the written H's height over the convention's cap height, - 1; the
    median over letters of the written bottom's offset from the true one, in cap heights)."""
    from PIL import Image

    from glyph2vec.shapes.convention import DEFAULT
    from benchmarks.measures import true_outline
    from glyph2vec.outlines.fit import OutlineWorkers
    from glyph2vec.jobs.vectorize import vectorize

    rows: dict = {}
    # the outline workers started once, as the command line starts them before its job (while torch loads)
    with OutlineWorkers() as workers:
        units = DEFAULT.cap_height_units  # the written fonts' cap height
        for cap in caps:
            for kind in kinds:
                r = rows.setdefault((cap, kind), {"ours": [], "potrace": [], "true": [], "timings": {},
                                                  "potrace_s": 0.0, "vtracer_s": 0.0, "glyphs": 0, "scale": [],
                                                  "baseline": [], "fonts": []})
                for fi, font in enumerate(fonts or seeded_fonts(corpus, n_fonts)):
                    outlines = {c: true_outline(font, c) for c in UPPER}
                    clean = {c: draw(*outlines[c], cap) for c in UPPER}
                    grays = {c: scan(clean[c], cap, SEED + 1000 * fi + ci, kind) if kind != "clean" else clean[c]
                             for ci, c in enumerate(UPPER)}
                    with tempfile.TemporaryDirectory() as tmp:
                        tmp = Path(tmp)
                        (tmp / "in").mkdir()
                        paths = []
                        for c in UPPER:
                            paths.append(tmp / "in" / f"{c}.png")
                            Image.fromarray(np.uint8(np.round(grays[c] * 255))).save(paths[-1])
                        ttf = (keep or tmp) / f"{Path(font).stem}-{cap}-{kind}.ttf"
                        report = vectorize(recon, paths, tmp / "out", font=ttf, kern=False, force=True,
                                           workers=workers, **(vectorize_kwargs or {}))
                        for stage, sec in report.timings.items():
                            r["timings"][stage] = r["timings"].get(stage, 0.0) + sec
                        vt = vtracer_seconds(paths)
                        r["vtracer_s"] = None if vt is None or r["vtracer_s"] is None else r["vtracer_s"] + vt
                        written = {c: true_outline(str(ttf), c) for c in UPPER}
                        r["fonts"].append(ttf)
                    t = time.perf_counter()
                    traced = {c: potrace_outline(grays[c], None if kind == "clean" else mkbitmap_radius(clean[c]),
                                                 0.0 if kind == "clean" else MKBITMAP_BLUR * cap, cap) for c in UPPER}
                    r["potrace_s"] += time.perf_counter() - t
                    r["glyphs"] += len(UPPER)
                    true_h = _height(outlines["H"][0]) / outlines["H"][1]
                    r["scale"].append(_height(written["H"][0]) / units / true_h - 1)
                    offs = []
                    for c in UPPER:
                        rec, cap_units = outlines[c]
                        truth = mask_of(rec, flip=False)
                        r["true"].append(measures(rec, cap_units, truth, False)[1:])
                        r["ours"].append(measures(written[c][0], written[c][1], truth, False))
                        r["potrace"].append(measures(traced[c], POTRACE_UNITS * cap * (1 if kind == "clean" else 2),
                                                     truth, False))
                        offs.append(_bounds(written[c][0])[1] / units - _bounds(rec)[1] / cap_units)
                    r["baseline"].append(float(np.median(offs)))
    return rows


#: Designs whose letters do not sit where the statistics say: each letter of a template bounces by up to
#: this share of the cap height; SWASHES letters of a cropped folder carry a swash under the line, SWASH deep.
BOUNCE, SWASHES, SWASH = 0.08, 3, 0.3


def framed(recording, cap_units: float, cap_px: int, shift: float) -> np.ndarray:
    """A glyph drawn on a template's frame (1.8 x 1.8 cap heights, the baseline 1.4 cap heights down,
    centred), raised by ``shift`` cap heights: gray float32, paper = 1."""
    from glyph2vec.outlines.coverage import recording_coverage

    x0, _, x1, _ = _bounds(recording)
    k = cap_px / cap_units
    side = int(round(1.8 * cap_px))
    cov = recording_coverage(recording, side, (k, 0, 0, k, side / 2 - (x0 + x1) / 2 * k, (0.4 + shift) * cap_px))
    return (1.0 - np.clip(cov, 0, 1)).astype(np.float32)


def with_swash(gray: np.ndarray, cap_px: int) -> np.ndarray:
    """A cropped drawing (:func:`draw`) with a swash: a bar from its baseline SWASH cap heights down
    under the middle 60% of its width (the image extended to hold it)."""
    h, w = gray.shape
    pad = int(round(MARGIN * cap_px))
    out = np.vstack([gray, np.ones((int(round(SWASH * cap_px)), w), np.float32)])
    base = h - pad  # the ink's bottom row: capitals stand on the baseline
    out[base - 2:base + int(round(SWASH * cap_px)) - pad, int(0.2 * w):int(0.8 * w)] = 0.0
    return out


def placement_guess(recon, corpus: Path, n_fonts: int = N_FONTS, cap: int = 400) -> dict:
    """vectorize's scale and baseline guess on designs that do not sit where the letter statistics
    say, per font: (scale error of the written H, median over letters of |written bottom - drawn
    bottom| in cap heights) for a template whose letters bounce (BOUNCE) and a cropped folder with
    SWASHES swashed letters (the swashed ones left out of the offsets)."""
    from PIL import Image

    from glyph2vec.shapes.convention import DEFAULT
    from benchmarks.measures import true_outline
    from glyph2vec.jobs.vectorize import vectorize

    units = DEFAULT.cap_height_units
    out = {"template, letters bouncing": [], "cropped, with swashes": []}
    for fi, font in enumerate(seeded_fonts(corpus, n_fonts)):
        rng = np.random.default_rng(SEED + fi)
        outlines = {c: true_outline(font, c) for c in UPPER}
        shifts = dict(zip(UPPER, rng.uniform(-BOUNCE, BOUNCE, len(UPPER))))
        swashed = set(rng.choice([c for c in UPPER if c != "H"], SWASHES, replace=False))
        for name in out:
            with tempfile.TemporaryDirectory() as tmp:
                tmp = Path(tmp)
                (tmp / "in").mkdir()
                paths = []
                for c in UPPER:
                    if name.startswith("template"):
                        g = framed(*outlines[c], cap, shifts[c])
                    else:
                        g = draw(*outlines[c], cap)
                        g = with_swash(g, cap) if c in swashed else g
                    paths.append(tmp / "in" / f"{c}.png")
                    Image.fromarray(np.uint8(np.round(g * 255))).save(paths[-1])
                vectorize(recon, paths, tmp / "out", font=tmp / "f.ttf", kern=False)
                written = {c: true_outline(str(tmp / "f.ttf"), c) for c in UPPER}
            scale = _height(written["H"][0]) / units / (_height(outlines["H"][0]) / outlines["H"][1]) - 1
            raise_ = shifts if name.startswith("template") else dict.fromkeys(UPPER, 0.0)
            offs = [abs(_bounds(written[c][0])[1] / units - (_bounds(outlines[c][0])[1] / outlines[c][1] + raise_[c]))
                    for c in UPPER if not (name.startswith("cropped") and c in swashed)]
            out[name].append((scale, float(np.median(offs))))
    return out


def _whole_process(folder: Path, out: Path) -> float:
    out.mkdir(exist_ok=True)
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "glyph2vec", "vectorize", str(folder), "-o", str(out / "svg"), "--font",
                    str(out / "f.ttf"), "--force"], check=True, capture_output=True)
    return time.perf_counter() - t


def speed(corpus: Path) -> dict:
    """Whole-process seconds of ``glyph2vec vectorize`` on the 26 capitals of the first seeded font as
    400 px drawings and as a 64x64 folder in the canvas convention (the best of 3 runs each), beside
    ``python -c "import torch"`` in the same run."""
    from PIL import Image

    from benchmarks.measures import true_outline
    from glyph2vec.fonts.read import open_font_path, render_font

    font = seeded_fonts(corpus)[0]
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for name in ("400", "64"):
            (tmp / name).mkdir()
        canvas = render_font(open_font_path(font), UPPER, 64)
        for i, c in enumerate(UPPER):
            Image.fromarray(np.uint8(np.round(draw(*true_outline(font, c), 400) * 255))).save(tmp / "400" / f"{c}.png")
            Image.fromarray(np.asarray(canvas.images[i], np.uint8)).save(tmp / "64" / f"{c}.png")
        for name in ("400", "64"):
            out[name] = min(_whole_process(tmp / name, tmp / f"out{name}") for _ in range(3))
        t = []
        for _ in range(3):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", "import torch"], check=True)
            t.append(time.perf_counter() - t0)
        out["torch"] = min(t)
    return out


#: The specimen: (seeded font index, input kind, letters) per row group, each glyph at 400 px.
SPECIMEN = ((7, "scan", "RAG"), (2, "scan", "RAG"), (3, "photo", "RQG"))


def specimen(recon, corpus: Path, out: Path, side: int = 400) -> None:
    """Capitals drawn at a cap height of 400 px and scanned or photographed, at 400 px: the input |
    vectorize | potrace after mkbitmap | the true outline (each fitted into its square)."""
    from PIL import Image, ImageDraw

    from benchmarks.measures import true_outline
    from glyph2vec.jobs.vectorize import vectorize

    fonts, rows = seeded_fonts(corpus), []
    for fi, kind, chars in SPECIMEN:
        font = fonts[fi]
        with tempfile.TemporaryDirectory() as tmp:
            tmp = Path(tmp)
            (tmp / "in").mkdir()
            drawn = {}
            for ci, c in enumerate(UPPER):
                clean = draw(*true_outline(font, c), 400)
                drawn[c] = (scan(clean, 400, SEED + 1000 * fi + ci, kind), clean)
                Image.fromarray(np.uint8(np.round(drawn[c][0] * 255))).save(tmp / "in" / f"{c}.png")
            vectorize(recon, sorted((tmp / "in").iterdir()), tmp / "out", font=tmp / "f.ttf", kern=False)
            for c in chars:
                g, clean = drawn[c]
                masks = [mask_of(true_outline(str(tmp / "f.ttf"), c)[0], False, side),
                         mask_of(potrace_outline(g, mkbitmap_radius(clean), MKBITMAP_BLUR * 400, 400), False, side),
                         mask_of(true_outline(font, c)[0], False, side)]
                k = side / max(g.shape)
                small = Image.fromarray(np.uint8(np.round(g * 255))).resize((round(g.shape[1] * k), round(g.shape[0] * k)))
                tile = np.full((side, side), 255, np.uint8)
                tile[:small.size[1], :small.size[0]] = np.asarray(small)
                rows.append(np.hstack([tile] + [np.uint8(255 * (1 - m)) for m in masks]))
    im = Image.fromarray(np.vstack(rows))
    d = ImageDraw.Draw(im)
    for i, label in enumerate(("input (cap 400 px)", "vectorize", "potrace after mkbitmap", "true outline")):
        d.text((i * side + 8, 4), label, fill=0)
    im.save(out)


def bench_large(lines: list[str], recon, corpus: Path, n_fonts: int = N_FONTS) -> None:
    from benchmarks.fontforge import fontforge_report, share

    lines += ["## Large drawings and scans", ""]
    missing = [t for t in ("potrace", "mkbitmap") if shutil.which(t) is None]
    if not (corpus / "val").is_dir() or missing:
        lines += [f"Skipped: {corpus / 'val'} not found" if not (corpus / "val").is_dir() else
                  f"Skipped: {', '.join(missing)} not installed (Debian's potrace package)", ""]
        return
    t0 = time.time()
    with tempfile.TemporaryDirectory() as keep:
        rows = run_large(recon, corpus, n_fonts, keep=Path(keep))
        ff = {key: fontforge_report(r["fonts"]) for key, r in rows.items()}
    sp = speed(corpus)
    specimen(recon, corpus, SPECIMEN_PNG)
    lines += [f"`benchmarks/large.py` ({time.time() - t0:.0f} s): every capital of {n_fonts} seeded val fonts "
              f"(seed {SEED}) drawn with FreeType from the font's outline at a cap height of "
              + " and ".join(f"{c}" for c in CAPS) + " px, each image cropped to the ink with a margin of "
              f"{MARGIN:.0%} of the cap height (a folder of 26 per font: the scale and baseline are guessed from "
              "letter statistics). Scans and photos are the same drawings blurred, with grey ink and unevenly lit grey "
              "paper, noise and JPEG, seeded: a scan blur sigma cap / 160 px, noise sigma 8 of 255, quality 50; a photo "
              "cap / 100, 12, quality 40. vectorize with its "
              "defaults (`glyph2vec vectorize DIR --font f.ttf`, in process), read back from the written font; potrace "
              "1.16 (the Debian binary) on the same images: thresholded at half grey on clean drawings, after its "
              "`mkbitmap` on scans and photos (highpass radius 1.25x the glyph's thickest stroke, lowpass blur cap / "
              "400 px: within 0.003 of the best of 0 / 0.5 / 1 / 2 / 4 px tried; speckles under (cap / 25)² px "
              "suppressed with `-t`). IoU of the shape: each result and the true outline cropped "
              f"to its ink box and fitted, aspect kept, into {COMPARE_SIDE}×{COMPARE_SIDE}. Wiggle (turning at cap / "
              "150 over turning at cap / 25, − 1), sharp turns (> 45°) and points per glyph beside the true "
              "outline's. Targets (issue): clean IoU ≥ potrace's; scans and photos ≥ max(0.96, potrace's + 0.02); wiggle within "
              "0.01 of the true font's, sharp turns 0.9–1.1×, points ≤ 1.5×, FontForge clean ≥ 95%.", "",
              "| input | IoU vectorize | IoU potrace | wiggle vectorize / potrace (true) | sharp turns vectorize / "
              "potrace (true) | points vectorize / potrace (true) | FontForge clean |", "|---|---|---|---|---|---|---|"]
    for (cap, kind), r in rows.items():
        o, p, t = (np.array(r[k], dtype=float) for k in ("ours", "potrace", "true"))
        lines.append(
            f"| {kind}, cap {cap} px | **{o[:, 0].mean():.4f}** | {p[:, 0].mean():.4f} | "
            f"{np.nanmean(o[:, 1]):.3f} / {np.nanmean(p[:, 1]):.3f} ({np.nanmean(t[:, 0]):.3f}) | "
            f"{o[:, 2].mean():.1f} ({o[:, 2].mean() / t[:, 1].mean():.2f}×) / {p[:, 2].mean():.1f} "
            f"({t[:, 1].mean():.1f}) | {o[:, 3].mean():.0f} ({o[:, 3].mean() / t[:, 2].mean():.2f}×) / "
            f"{p[:, 3].mean():.0f} ({t[:, 2].mean():.0f}) | {share(ff[(cap, kind)])} |")
    lines += ["", "Speed on the same images in the same run, ms a glyph: vectorize in process by stage (the job's own "
              "timings; the outline workers started once for the run, as the command line starts them before its job), "
              "potrace as whole processes (a `potrace` call a glyph, `mkbitmap` first on scans and photos: "
              "the binaries' own start included), vtracer in process (PyPI's, binary colour mode). Targets (issue 50): "
              "the outline step ≤ 40 ms at 400 px, clean and scanned; all of vectorize ≤ 10× potrace on clean "
              "drawings and ≤ 3× potrace + mkbitmap on scans.", "",
              "| input | read | follow | outline | write | vectorize (all) | potrace | vtracer | vectorize / potrace |",
              "|---|---|---|---|---|---|---|---|---|"]
    for (cap, kind), r in rows.items():
        n = r["glyphs"]
        ms = {k: 1000 * v / n for k, v in r["timings"].items()}
        pot = 1000 * r["potrace_s"] / n
        vt = f"{1000 * r['vtracer_s'] / n:.0f}" if r["vtracer_s"] is not None else "not installed"
        lines.append(f"| {kind}, cap {cap} px | {ms.get('read', 0):.0f} | {ms.get('follow', 0):.0f} | "
                     f"**{ms.get('outline', 0):.0f}** | {ms.get('write', 0):.0f} | {sum(ms.values()):.0f} | {pot:.0f} | "
                     f"{vt} | **{sum(ms.values()) / pot:.1f}×** |")
    lines += ["", "The scale and baseline vectorize guessed for each font (no metrics given: each image is cropped "
              "to its ink): scale error = the written H's height over the written cap height relative to the "
              "true font's, − 1; baseline offset = the median over the letters of the written bottom minus the "
              "true bottom, in cap heights. Two designs that do not sit where the letter statistics say, clean at 400 px: "
              f"a template (every image one frame, the baseline at one row) whose letters bounce by up to ±{BOUNCE:.0%} of "
              f"the cap height (seeded; the offset is from where each was drawn), and the cropped folder with "
              f"{SWASHES} seeded letters carrying a swash {SWASH:.0%} of the cap height under the line (offsets of the "
              "others).", "",
              "| input | scale error: mean abs / worst font | baseline offset: mean abs / worst font |", "|---|---|---|"]
    for (cap, kind), r in rows.items():
        sc, bo = np.abs(r["scale"]), np.abs(r["baseline"])
        lines.append(f"| {kind}, cap {cap} px | {sc.mean():.2%} / {sc.max():.2%} | {bo.mean():.3f} / {bo.max():.3f} |")
    for name, per_font in placement_guess(recon, corpus, n_fonts).items():
        sc, bo = np.abs([v[0] for v in per_font]), np.array([v[1] for v in per_font])
        lines.append(f"| {name}, cap 400 px | {sc.mean():.2%} / {sc.max():.2%} | {bo.mean():.3f} / {bo.max():.3f} |")
    lines += ["", f"Whole process (`python -m glyph2vec vectorize DIR -o OUT --font f.ttf`, the best of 3 runs) on the "
              f"26 capitals of {Path(seeded_fonts(corpus)[0]).name}: drawn at 400 px **{sp['400']:.2f} s**, the same "
              f"letters as a 64×64 folder in the canvas convention {sp['64']:.2f} s (**{sp['400'] / sp['64']:.2f}×**; "
              f"target ≤ 2×); `python -c \"import torch\"` {sp['torch']:.2f} s in the same run "
              f"({sp['400'] / sp['torch']:.1f}× and {sp['64'] / sp['torch']:.1f}× it); the 400 px run is "
              f"{1000 * sp['400'] / len(UPPER):.0f} ms a glyph as a whole process, its start included.", "",
              f"Specimen at 400 px (input | vectorize | potrace after mkbitmap | true outline; two fonts' scans and one's "
              f"photo): `{SPECIMEN_PNG}`.", ""]
