"""Punctuation placed by vectorize: the 94 printable ASCII characters of seeded val fonts drawn at a cap
height of 200 px, each image one frame (the same height, the baseline at the same row) as wide as the page's
template (fixed) or as each glyph (varying), or cropped to its ink; vectorized as one folder with the
defaults; each of the 32 punctuation marks and symbols compared with the true font's, its bottom and top in
cap heights (the written H's against the true H's).

    make bench ONLY=marks          (or: python -m benchmarks.marks [--fonts 8] [--root OTHER_CHECKOUT])
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

#: Seeded val fonts with every printable ASCII character, the cap height drawn (px), a frame's height and
#: its baseline above its bottom (cap heights), a fixed frame's width and a varying one's margin, a cropped
#: image's margin (cap heights), and how near the true bottom and top a mark must land (cap heights).
N_FONTS, CAP_PX, FRAME, FRAME_BASE, FIXED_WIDTH, SIDE_MARGIN, CROP_MARGIN, NEAR = 8, 200, 2.0, 0.5, 1.8, 0.2, 0.15, 0.05
MODES = ("frame, fixed width", "frame, each glyph's width", "cropped to the ink")
ASCII = "".join(chr(c) for c in range(0x21, 0x7F))


def _fonts(corpus: Path, n: int) -> list[str]:
    from fontTools.ttLib import TTFont

    from benchmarks.large import seeded_fonts

    out = []
    for f in seeded_fonts(corpus, 60):
        cmap = TTFont(f, lazy=True).getBestCmap() or {}
        if all(ord(c) in cmap for c in ASCII):
            out.append(f)
        if len(out) == n:
            break
    return out


def _image(recording, units: float, mode: str) -> np.ndarray:
    try:
        from glyph2vec.outlines.coverage import recording_coverage
    except ImportError:  # a checkout from before glyph2vec/outlines/ (--root)
        from glyph2vec.fonts.coverage import recording_coverage
    from benchmarks.large import _bounds

    x0, _, x1, _ = _bounds(recording)
    k = CAP_PX / units
    h = int(round(FRAME * CAP_PX))
    w = int(round(FIXED_WIDTH * CAP_PX)) if mode == MODES[0] else int(np.ceil((x1 - x0) * k + 2 * SIDE_MARGIN * CAP_PX))
    side = max(w, h)
    cov = recording_coverage(recording, side, (k, 0, 0, k, w / 2 - (x0 + x1) / 2 * k, FRAME_BASE * CAP_PX))
    gray = (1.0 - np.clip(cov, 0, 1))[side - h:, :w]
    if mode == MODES[2]:
        rr, cc = np.nonzero(gray < 0.5)
        m = int(CROP_MARGIN * CAP_PX)
        gray = np.pad(gray, m, constant_values=1.0)[rr.min():rr.max() + 1 + 2 * m, cc.min():cc.max() + 1 + 2 * m]
    return gray


def measure(corpus: Path, n_fonts: int = N_FONTS) -> dict:
    """{mode: {"near": marks within NEAR, "marks": marks compared, "errors": |bottom| and |top| offsets,
    "worst": {mark: mean offset}}}."""
    from fontTools.ttLib import TTFont
    from PIL import Image

    from benchmarks.large import _bounds
    from benchmarks.measures import true_outline
    from glyph2vec.files import file_stem
    from glyph2vec.jobs.vectorize import vectorize
    from glyph2vec.models.checkpoint import load_checkpoint
    from glyph2vec.models.inference import default_checkpoint
    from glyph2vec.models.recon import ReconModel

    marks = [c for c in ASCII if not c.isalnum()]
    recon = load_checkpoint(default_checkpoint(), ReconModel)[0]
    fonts = _fonts(corpus, n_fonts)
    out = {}
    for mode in MODES:
        row = {"near": 0, "marks": 0, "errors": [], "by_mark": {c: [] for c in marks}, "missing": []}
        for font in fonts:
            with tempfile.TemporaryDirectory() as tmp:
                tmp = Path(tmp)
                (tmp / "in").mkdir()
                truth = {}
                for c in ASCII:
                    rec, units = true_outline(font, c)
                    if rec:
                        truth[c] = _bounds(rec)[1] / units, _bounds(rec)[3] / units
                        Image.fromarray(np.uint8(np.round(_image(rec, units, mode) * 255))).save(
                            tmp / "in" / f"{file_stem(c)}.png")
                vectorize(recon, sorted((tmp / "in").iterdir()), tmp / "out", font=tmp / "f.ttf", kern=False,
                          force=True)
                written = TTFont(str(tmp / "f.ttf")).getBestCmap()
                h_written = _bounds(true_outline(str(tmp / "f.ttf"), "H")[0])[3]
                h_rec, h_units = true_outline(font, "H")
                h_true = _bounds(h_rec)[3] / h_units
                for c in marks:
                    if c not in truth:
                        continue
                    row["marks"] += 1
                    if ord(c) not in written:  # not written (an input refused): not placed
                        row["missing"].append(f"{Path(font).stem} {c}")
                        continue
                    rec, _ = true_outline(str(tmp / "f.ttf"), c)
                    if not rec:
                        continue
                    b = _bounds(rec)
                    d = (b[1] / h_written - truth[c][0] / h_true, b[3] / h_written - truth[c][1] / h_true)
                    row["errors"] += [abs(d[0]), abs(d[1])]
                    row["by_mark"][c].append(max(abs(d[0]), abs(d[1])))
                    row["near"] += max(abs(d[0]), abs(d[1])) <= NEAR
        out[mode] = row
    return out


def lines_of(m: dict, n_fonts: int, seconds: float) -> list[str]:
    rows = ["| images | marks within 0.05 cap heights of the true bottom and top | median offset (cap heights) "
            "| marks furthest off (mean offset) |", "|---|---|---|---|"]
    for mode, r in m.items():
        worst = sorted(((float(np.mean(v)), c) for c, v in r["by_mark"].items() if v), reverse=True)[:4]
        rows.append(f"| {mode} | **{r['near']} of {r['marks']}** | {float(np.median(r['errors'])):.3f} | "
                    + ", ".join(f"`{c}` {e:.2f}" for e, c in worst) + " |")
    missing = sorted({x for r in m.values() for x in r["missing"]})
    rows += ["", f"Not written (counted as not placed): {', '.join(missing)}." if missing else "Every mark was written."]
    return ["## Punctuation placement", "",
            f"`benchmarks/marks.py` ({seconds:.0f} s): the 94 printable ASCII characters of {n_fonts} seeded val fonts "
            f"(those with all of them) drawn at a cap height of {CAP_PX} px, each image a frame {FRAME:g} cap heights "
            f"high with the baseline {FRAME_BASE:g} up (as wide as a template's cell, {FIXED_WIDTH:g} cap heights, or "
            f"as each glyph, {SIDE_MARGIN:g} either side) or cropped to its ink ({CROP_MARGIN:g} round it); one folder "
            "a font, `vectorize` with its defaults; the 32 punctuation marks and symbols' bottoms and tops in the "
            "written font against the true font's, in cap heights (each font's H). A cropped mark has lost where it "
            "sat: it is placed where the training fonts put it (`char_metrics.json` `marks`, tools/mark_metrics.py).",
            "", *rows, ""]


def bench_marks(lines: list[str], corpus: Path, n_fonts: int = N_FONTS) -> None:
    if not (corpus / "val").is_dir():
        lines += ["## Punctuation placement", "", f"Skipped: no corpus at {corpus}.", ""]
        return
    t = time.time()
    m = measure(corpus, n_fonts)
    lines += lines_of(m, n_fonts, time.time() - t)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--corpus", type=Path, default=Path("../shared/fonts"))
    ap.add_argument("--fonts", type=int, default=N_FONTS)
    ap.add_argument("--root", type=Path, default=None, help="another checkout's glyph2vec (a before/after run)")
    a = ap.parse_args()
    if a.root is not None:
        sys.path.insert(0, str(a.root.resolve()))
    t0 = time.time()
    print("\n".join(lines_of(measure(a.corpus, a.fonts), a.fonts, time.time() - t0)))
