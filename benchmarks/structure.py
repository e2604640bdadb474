"""Typeface structure of a written font, as a type designer checks it (issue: typeface structure), in units
of a cap height of 700:

- **zone**: the letters flat at the bottom (``E F H I K L M N T Z x z``) and at the top (``E F H I T`` at
  the cap height, ``x z v w y`` at the x-height) should share their line exactly: the mean |deviation
  from the group's median| over those bottoms and tops;
- **semi**: line segments of at least 20 units within 0.1–5° of horizontal, or of vertical in an
  upright face, per glyph of A–Z a–z 0–9;
- **stem**: the coefficient of variation of stem widths: the left stem of ``H E F I L P B D R K`` read
  at a quarter of the cap height and of ``l i h n m r b k p`` at a third of the x-height, from a
  FreeType rendering; capitals and lowercase apart, then averaged.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

ALNUM = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"
FLAT_BOTTOM = "EFHIKLMNTZxz"
FLAT_CAP = "EFHIT"
FLAT_X = "xzvwy"
CAP_STEMS = "HEFILPBDRK"
LOWER_STEMS = "lihnmrbkp"
#: The measures' scale (a cap height of 700 units), the shortest line counted by semi (units at that
#: scale), the angles a "semi" line lies within (degrees), and an upright face's largest italic angle.
CAP = 700.0
SEMI_MIN_LENGTH = 20.0
SEMI_ANGLES = (0.1, 5.0)
UPRIGHT_MOST = 2.0
#: Pixels a cap height in the FreeType rendering the stems are read from.
STEM_CAP_PX = 400


def _glyph_recording(font, char: str):
    from fontTools.pens.recordingPen import DecomposingRecordingPen

    gs = font.getGlyphSet()
    name = font.getBestCmap().get(ord(char))
    if name is None:
        return None
    rec = DecomposingRecordingPen(gs)
    gs[name].draw(rec)
    return rec.value


def _bounds(rec):
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.pens.recordingPen import replayRecording

    bp = BoundsPen(None)
    replayRecording(rec, bp)
    return bp.bounds


def cap_height(font) -> float:
    """The font's cap height: the top of its H (else its OS/2 value, else 0.7 em)."""
    rec = _glyph_recording(font, "H")
    b = _bounds(rec) if rec else None
    if b:
        return float(b[3])
    os2 = font["OS/2"] if "OS/2" in font else None
    return float(getattr(os2, "sCapHeight", 0) or 0.7 * font["head"].unitsPerEm)


def lines_of(rec) -> list[tuple[tuple, tuple]]:
    """The straight segments of an outline: lineTo's, and closePath's closing line where it has one."""
    out, start, cur = [], None, None
    for op, pts in rec:
        if op == "moveTo":
            start = cur = pts[0]
        elif op == "lineTo":
            out.append((cur, pts[0]))
            cur = pts[0]
        elif op in ("qCurveTo", "curveTo"):
            if pts:
                cur = pts[-1] if pts[-1] is not None else cur
        elif op in ("closePath", "endPath"):
            if op == "closePath" and cur is not None and start is not None and tuple(cur) != tuple(start):
                out.append((cur, start))
            cur = start
    return out


def italic_angle(font) -> float:
    """The font's lean, degrees (positive: leaning right): post.italicAngle, negated."""
    return -float(font["post"].italicAngle) if "post" in font else 0.0


def zone_deviation(font) -> float | None:
    """zone (the module's definition), in units of a 700 cap height; None without any of the letters."""
    k = CAP / cap_height(font)
    devs = []
    for chars, side in ((FLAT_BOTTOM, 1), (FLAT_CAP, 3), (FLAT_X, 3)):
        values = []
        for c in chars:
            rec = _glyph_recording(font, c)
            b = _bounds(rec) if rec else None
            if b:
                values.append(b[side] * k)
        if values:
            med = float(np.median(values))
            devs += [abs(v - med) for v in values]
    return float(np.mean(devs)) if devs else None


def semi_per_glyph(font) -> float:
    """semi (the module's definition): near-horizontal (and, upright, near-vertical) lines a glyph."""
    k = CAP / cap_height(font)
    upright = abs(italic_angle(font)) < UPRIGHT_MOST
    lo, hi = SEMI_ANGLES
    count, glyphs = 0, 0
    for c in ALNUM:
        rec = _glyph_recording(font, c)
        if rec is None:
            continue
        glyphs += 1
        for (x0, y0), (x1, y1) in lines_of(rec):
            dx, dy = (x1 - x0) * k, (y1 - y0) * k
            if math.hypot(dx, dy) < SEMI_MIN_LENGTH:
                continue
            off_h = math.degrees(math.atan2(abs(dy), abs(dx)))
            if lo <= off_h <= hi or (upright and lo <= 90 - off_h <= hi):
                count += 1
    return count / max(glyphs, 1)


def _left_stem(path: str, char: str, height: float, cap: float) -> float | None:
    """The width of the first ink run from the left at ``height`` (font units), units at a 700 cap."""
    import freetype

    face = freetype.Face(path)
    upm = face.units_per_EM
    px_per_unit = STEM_CAP_PX / cap
    face.set_char_size(int(round(upm * px_per_unit * 64)))
    if face.get_char_index(ord(char)) == 0:
        return None
    face.load_char(char, freetype.FT_LOAD_RENDER | freetype.FT_LOAD_NO_HINTING)
    g = face.glyph
    bm = g.bitmap
    if bm.rows == 0 or bm.width == 0:
        return None
    img = np.array(bm.buffer, np.float32).reshape(bm.rows, bm.pitch)[:, :bm.width] / 255.0
    row = int(round(g.bitmap_top - height * px_per_unit))
    if not 0 <= row < bm.rows:
        return None
    cov = img[row]
    ink = np.nonzero(cov > 0.5)[0]
    if not len(ink):
        return None
    start = ink[0]
    end = start
    while end + 1 < len(cov) and cov[end + 1] > 0.5:
        end += 1
    # sub-pixel width: the coverage summed over the run and its two edge pixels
    lo, hi = max(start - 1, 0), min(end + 1, len(cov) - 1)
    width_px = float(cov[lo:hi + 1].sum())
    return width_px / px_per_unit * (CAP / cap)


def stem_cv(path: str) -> float | None:
    """stem (the module's definition): the stems' coefficient of variation, capitals and lowercase apart."""
    from fontTools.ttLib import TTFont

    font = TTFont(path, lazy=True)
    cap = cap_height(font)
    xrec = _glyph_recording(font, "x")
    xh = _bounds(xrec)[3] if xrec and _bounds(xrec) else 0.5 * font["head"].unitsPerEm
    cvs = []
    for chars, h in ((CAP_STEMS, cap / 4), (LOWER_STEMS, xh / 3)):
        w = [v for v in (_left_stem(path, c, h, cap) for c in chars) if v]
        if len(w) >= 3:
            cvs.append(float(np.std(w) / np.mean(w)))
    return float(np.mean(cvs)) if cvs else None


def structure(path: Path) -> dict:
    """zone, semi and stem of a font file."""
    from fontTools.ttLib import TTFont

    font = TTFont(str(path), lazy=True)
    return {"zone": zone_deviation(font), "semi": semi_per_glyph(font), "stem": stem_cv(str(path))}


def font_measures(path: Path) -> tuple[dict, dict]:
    """A font file's wiggle and sharp turns a glyph (``glyph2vec.learning.metrics``, against its own cap height)
    beside its :func:`structure`, and each character's topology
    (:func:`glyph2vec.learning.evaluate.font_topologies`), over A-Z a-z 0-9."""
    from fontTools.pens.recordingPen import RecordingPen
    from fontTools.ttLib import TTFont

    from glyph2vec.learning.evaluate import font_topologies
    from glyph2vec.learning.metrics import turning, wiggle

    font = TTFont(str(path))
    gs, cmap, cap = font.getGlyphSet(), font.getBestCmap(), cap_height(font)
    wig, sharp = [], []
    for c in ALNUM:
        pen = RecordingPen()
        gs[cmap[ord(c)]].draw(pen)
        w = wiggle(pen.value, cap)
        if w is not None:
            wig.append(w)
        sharp.append(turning(pen.value, cap)[1])
    return ({"wiggle": float(np.mean(wig)), "sharp": float(np.mean(sharp)), **structure(path)},
            font_topologies(str(path), ALNUM))


# --------------------------------------------------------------------------- fontbakery's outline checks, uncut

#: fontbakery's outline checks' constants (fontbakery/checks/outline.py), here without its cut-off of
#: 100 reports: points this near a zone but off it, lines this near level or upright but not, and so on.
ALIGNMENT_MISS_EPSILON = 2
SEMI_VERTICAL_DEG = 0.5
COLINEAR_EPSILON = 0.1  # radians
JAG_ANGLE = 0.25  # radians
SHORT_PATH_EPSILON = 0.006
SHORT_PATH_ABSOLUTE_EPSILON = 3


def _contour_segments(rec) -> list[list]:
    """Each contour's segments (start, controls, end), its closing line included; contours of only
    off-curve points (a TrueType circle of implied points) are left out."""
    out, cur, start, at, whole = [], [], None, None, True
    for op, pts in rec:
        if op == "moveTo":
            cur, start, at, whole = [], tuple(pts[0]), tuple(pts[0]), True
        elif op in ("lineTo", "qCurveTo", "curveTo"):
            if pts[-1] is None:
                whole = False
                continue
            cur.append((at, tuple(map(tuple, pts[:-1])), tuple(pts[-1])))
            at = tuple(pts[-1])
        elif op in ("closePath", "endPath"):
            if at is not None and start is not None and at != start:
                cur.append((at, (), start))
            if whole and cur:
                out.append(cur)
            cur, start, at = [], None, None
    return out


def outline_checks(path: Path) -> dict:
    """Counts over A–Z a–z 0–9 of what fontbakery's outline checks report (reimplemented from their
    definitions, every instance counted): on-curve points within 2 units of the baseline, x-height,
    cap height, ascender or descender but off it; lines within 0.5° of level or upright but not (upright
    faces); consecutive lines within 0.1 rad of collinear; turns sharper than pi - 0.25 rad (jags);
    segments under 3 units or 0.6% of their contour's length."""
    from fontTools.ttLib import TTFont

    font = TTFont(str(path), lazy=True)
    os2 = font["OS/2"]
    lines_y = {0, getattr(os2, "sxHeight", 0) or 0, getattr(os2, "sCapHeight", 0) or 0,
               font["hhea"].ascent, font["hhea"].descent}
    upright = abs(italic_angle(font)) < UPRIGHT_MOST
    n = {"alignment miss": 0, "semi-vertical": 0, "collinear": 0, "jaggy": 0, "short": 0}
    for c in ALNUM:
        rec = _glyph_recording(font, c)
        if not rec:
            continue
        for segs in _contour_segments(rec):
            total = sum(math.dist(s, e) for s, _, e in segs) or 1.0
            for k, (s, ctrl, e) in enumerate(segs):
                if any(0 < abs(e[1] - y) <= ALIGNMENT_MISS_EPSILON for y in lines_y):
                    n["alignment miss"] += 1
                length = math.dist(s, e)
                if length < SHORT_PATH_ABSOLUTE_EPSILON or length < SHORT_PATH_EPSILON * total:
                    n["short"] += 1
                if not ctrl and length > 0:
                    off = math.degrees(math.atan2(abs(e[1] - s[1]), abs(e[0] - s[0])))
                    if 0 < off <= SEMI_VERTICAL_DEG or (upright and 0 < 90 - off <= SEMI_VERTICAL_DEG):
                        n["semi-vertical"] += 1
                ns, nctrl, ne = segs[(k + 1) % len(segs)]
                d_out = (e[0] - (ctrl[-1] if ctrl else s)[0], e[1] - (ctrl[-1] if ctrl else s)[1])
                d_in = ((nctrl[0] if nctrl else ne)[0] - ns[0], (nctrl[0] if nctrl else ne)[1] - ns[1])
                if math.hypot(*d_out) == 0 or math.hypot(*d_in) == 0:
                    continue
                turn = abs(math.atan2(d_out[0] * d_in[1] - d_out[1] * d_in[0], d_out[0] * d_in[0] + d_out[1] * d_in[1]))
                if not ctrl and not nctrl and turn < COLINEAR_EPSILON:
                    n["collinear"] += 1
                if turn > math.pi - JAG_ANGLE:
                    n["jaggy"] += 1
    return n


# --------------------------------------------------------------------------- the bench

#: Fonts of each row, their seed, and the drawings' sizes: style-transfer references at a cap height
#: of 100 px (one seeded capital), vectorize drawings at 300 px on a fixed frame, sheets at SHEET_CAP.
TRANSFER_FONTS, VECTORIZE_FONTS, SHEET_FONTS = 12, 8, 4
SEED = 8642
REF_CAP, DRAW_CAP = 100, 300
#: Whole-process runs of the README's main command per setting (the median is reported).
SPEED_RUNS = 3


def _seeded(corpus: Path, n: int, skip: int = 0) -> list[Path]:
    """The seeded val fonts with all 62 letters and digits, in their seeded order: the n after ``skip``
    (so that the bench's sets are disjoint)."""
    from fontTools.ttLib import TTFont

    fonts = sorted((corpus / "val").glob("*.[ot]tf"))
    out = []
    for i in np.random.default_rng(SEED).permutation(len(fonts)):
        cmap = TTFont(str(fonts[i]), lazy=True).getBestCmap() or {}
        if all(ord(c) in cmap for c in ALNUM):
            out.append(fonts[i])
        if len(out) == n + skip:
            break
    return out[skip:]


def _cli(args: list[str]) -> None:
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "glyph2vec", "-q", *args], capture_output=True, text=True)
    if r.returncode not in (0, 1):
        raise RuntimeError(f"glyph2vec {' '.join(args[:4])}: {r.stderr[-400:]}")


def _potrace_font(drawings: dict, out: Path) -> None:
    """potrace (thresholded at half grey, its defaults) on each framed drawing -> a TTF in font units
    (a cap height of 700), written unhinted, untidied, with the writer's own metadata."""
    import pathops
    from fontTools.pens.cu2quPen import Cu2QuPen
    from fontTools.pens.recordingPen import RecordingPen
    from fontTools.pens.transformPen import TransformPen

    from benchmarks.large import POTRACE_UNITS, potrace_outline
    from glyph2vec.outlines.outline import GlyphOutline
    from glyph2vec.fonts.write import write_outlines

    k = 700.0 / (DRAW_CAP * POTRACE_UNITS)
    outs = {}
    for ch, gray in drawings.items():
        rec = potrace_outline(gray, None)
        path = pathops.Path()
        from fontTools.pens.recordingPen import replayRecording

        replayRecording(rec, TransformPen(path.getPen(), (k, 0, 0, k, 0, -0.4 * DRAW_CAP * POTRACE_UNITS * k)))
        path = pathops.simplify(path, fix_winding=True, clockwise=True)
        q = RecordingPen()
        path.draw(Cu2QuPen(q, max_err=1.0, reverse_direction=False))
        b = path.bounds
        outs[ch] = GlyphOutline(tuple(q.value), b if q.value else None, int(b[2] + 60) if q.value else 400)
    write_outlines(outs, out, "ttf", kern=False, hint=False)


def _make_inputs(corpus: Path, tmp: Path) -> dict:
    """The bench's inputs on disk: references, framed drawings, 64x64 folders and sheets."""
    from PIL import Image

    from benchmarks.large import draw, framed
    from benchmarks.measures import true_outline
    from benchmarks.sheets import SHEET_CAP, SHEET_ROWS, render_sheet
    from glyph2vec.files import file_stem
    from glyph2vec.fonts.read import open_font_path, render_font

    rng = np.random.default_rng(SEED)
    sets = {"transfer": _seeded(corpus, TRANSFER_FONTS), "vectorize": _seeded(corpus, VECTORIZE_FONTS, TRANSFER_FONTS),
            "sheet": _seeded(corpus, SHEET_FONTS, TRANSFER_FONTS + VECTORIZE_FONTS)}
    for f in sets["transfer"]:
        c = ALNUM[int(rng.integers(26))]
        (tmp / "refs" / f.stem).mkdir(parents=True)
        rec, units = true_outline(str(f), c)
        Image.fromarray(np.uint8(np.round(draw(rec, units, REF_CAP) * 255))).save(tmp / "refs" / f.stem / f"{file_stem(c)}.png")
    drawings = {}
    for f in sets["vectorize"]:
        (tmp / "frames" / f.stem).mkdir(parents=True)
        (tmp / "canvas" / f.stem).mkdir(parents=True)
        canvas = render_font(open_font_path(str(f)), ALNUM, 64)
        drawings[f.stem] = {}
        for i, c in enumerate(ALNUM):
            rec, units = true_outline(str(f), c)
            gray = framed(rec, units, DRAW_CAP, 0.0)
            drawings[f.stem][c] = gray
            Image.fromarray(np.uint8(np.round(gray * 255))).save(tmp / "frames" / f.stem / f"{file_stem(c)}.png")
            Image.fromarray(np.asarray(canvas.images[i], np.uint8)).save(tmp / "canvas" / f.stem / f"{file_stem(c)}.png")
    (tmp / "sheets").mkdir()
    for f in sets["sheet"]:
        page, _, _ = render_sheet(str(f), SHEET_CAP)
        Image.fromarray(page).save(tmp / "sheets" / f"{f.stem}.png")
    return {"sets": sets, "drawings": drawings, "sheet_chars": " ".join(SHEET_ROWS)}


def _row(paths: list[Path]) -> dict:
    """Medians over fonts of zone, semi and stem, and the outline checks summed over them."""
    ms = [structure(p) for p in paths]
    checks = [outline_checks(p) for p in paths]
    med = {k: float(np.median([m[k] for m in ms if m[k] is not None])) if any(m[k] is not None for m in ms) else None
           for k in ("zone", "semi", "stem")}
    med["checks"] = {k: sum(c[k] for c in checks) for k in checks[0]} if checks else {}
    med["fonts"] = len(paths)
    return med


def _speed(tmp: Path) -> dict:
    import statistics
    import subprocess
    import sys
    import time

    out = {}
    for name, extra in (("tidy", []), ("no-tidy", ["--no-tidy", "--no-hint"])):
        ts = []
        for _ in range(SPEED_RUNS):
            t = time.perf_counter()
            subprocess.run([sys.executable, "-m", "glyph2vec", "-q", "style-transfer", "examples/reference/R.png",
                            "-o", str(tmp / f"speed-{name}.ttf"), "--force", *extra], check=True)
            ts.append(time.perf_counter() - t)
        out[name] = statistics.median(ts)
    t = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import torch"], check=True)
    out["torch"] = time.perf_counter() - t
    return out


def measure(corpus: Path, tmp: Path) -> dict:
    inp = _make_inputs(corpus, tmp)
    sets = inp["sets"]
    rows = {}
    rows["true fonts (the style-transfer set)"] = _row(sets["transfer"])
    for name, extra in (("tidy", []), ("--no-tidy", ["--no-tidy"])):
        out = tmp / f"transfer-{name}"
        _cli(["style-transfer", "--each", str(tmp / "refs"), "-o", str(out), *extra])
        rows[f"`style-transfer`, one seeded capital ({name})"] = _row(sorted(out.glob("*.ttf")))
        _cli(["style-transfer", "examples/reference/R.png", "-o", str(tmp / f"readme-{name}.ttf"), *extra])
        rows[f"the README's main command ({name})"] = _row([tmp / f"readme-{name}.ttf"])
    rows["true fonts (the vectorize set)"] = _row(sets["vectorize"])
    for name, extra in (("tidy", []), ("--no-tidy", ["--no-tidy"])):
        out = tmp / f"frames-{name}"
        _cli(["vectorize", "--each", str(tmp / "frames"), "-o", str(out), *extra])
        rows[f"`vectorize`, drawings at cap {DRAW_CAP} px on a fixed frame ({name})"] = _row(sorted(out.glob("*.ttf")))
    potrace_dir = tmp / "potrace"
    potrace_dir.mkdir()
    for stem, drawn in inp["drawings"].items():
        _potrace_font(drawn, potrace_dir / f"{stem}.ttf")
    rows[f"potrace {_potrace_version()} on the same drawings"] = _row(sorted(potrace_dir.glob("*.ttf")))
    for name, extra in (("tidy", []), ("--no-tidy", ["--no-tidy"])):
        out = tmp / f"canvas-{name}"
        _cli(["vectorize", "--each", str(tmp / "canvas"), "-o", str(out), *extra])
        rows[f"`vectorize`, the same fonts as 64×64 folders ({name})"] = _row(sorted(out.glob("*.ttf")))
    rows["true fonts (the sheet set)"] = _row(sets["sheet"])
    for name, extra in (("tidy", []), ("--no-tidy", ["--no-tidy"])):
        out = tmp / f"sheets-{name}"
        _cli(["vectorize", "--each", str(tmp / "sheets"), "-o", str(out), "--chars", inp["sheet_chars"], *extra])
        rows[f"`vectorize`, a sheet of the 62 at cap 120 px ({name})"] = _row(sorted(out.glob("*.ttf")))
    return {"rows": rows, "speed": _speed(tmp)}


def _potrace_version() -> str:
    import subprocess

    try:
        return subprocess.run(["potrace", "--version"], capture_output=True, text=True).stdout.split()[1].rstrip(".")
    except (OSError, IndexError):
        return "?"


def bench_structure(lines: list[str], corpus: Path) -> None:
    import tempfile

    if not (corpus / "val").exists():
        lines += ["## Typeface structure", "", f"*(skipped: no corpus at {corpus})*", ""]
        return
    with tempfile.TemporaryDirectory() as tmp:
        m = measure(corpus, Path(tmp))
    fmt = lambda v, d: "—" if v is None else f"{v:.{d}f}"  # noqa: E731
    check_names = list(next(iter(m["rows"].values()))["checks"])
    lines += ["## Typeface structure", "",
              "What a type designer fixes first, per font over A–Z a–z 0–9, in units of a cap height of 700 "
              "(`benchmarks/structure.py`): **zone**, the mean |deviation from their group's median| of the bottoms "
              "of `E F H I K L M N T Z x z` and the tops of `E F H I T` (cap height) and `x z v w y` (x-height); "
              "**semi**, lines of 20 units or more within 0.1–5° of level (or of upright in an upright face) a glyph; "
              "**stem**, the coefficient of variation of the left stems of `H E F I L P B D R K` at a quarter of the "
              "cap height and of `l i h n m r b k p` at a third of the x-height (FreeType, unhinted, 400 px a cap "
              "height; capitals and lowercase apart, then averaged). Medians over the fonts. Beside them fontbakery's "
              "outline checks, reimplemented from their definitions and counted without their 100-report cut-off "
              "(summed over the row's fonts). Seeded val fonts (seed "
              f"{SEED}; those with all 62 letters and digits), disjoint sets for transfer, vectorize and sheets. "
              "Command: `make bench ONLY=structure`.", "",
              "| fonts written by | fonts | zone | semi / glyph | stem CV | " + " | ".join(check_names) + " |",
              "|---|---|---|---|---|" + "---|" * len(check_names)]
    for name, r in m["rows"].items():
        lines.append(f"| {name} | {r['fonts']} | {fmt(r['zone'], 2)} | {fmt(r['semi'], 2)} | {fmt(r['stem'], 3)} | "
                     + " | ".join(str(r["checks"][k]) for k in check_names) + " |")
    sp = m["speed"]
    lines += ["", f"The README's main command, whole process, median of {SPEED_RUNS}: {sp['tidy']:.2f} s tidied and "
              f"hinted, {sp['no-tidy']:.2f} s with `--no-tidy --no-hint` ({sp['tidy'] / sp['no-tidy'] - 1:+.0%}); "
              f"`import torch` {sp['torch']:.2f} s in the same run.", "",
              "Targets (issue: typeface structure): style-transfer zone ≤ 0.3, semi ≤ 0.2 a glyph, stem CV ≤ the true "
              "fonts' + 0.01; vectorize zone ≤ the true fonts' + 0.2, semi ≤ + 0.1, stem CV ≤ + 0.005, and better "
              "than potrace on all three; the whole process at most 10% slower.", ""]
