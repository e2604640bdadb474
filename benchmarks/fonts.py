"""Written fonts: vectorize's whole-process time beside potrace's, FontForge, fontbakery, kerning, UFO."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks.fontforge import FONTFORGE_PYTHON, fontforge_report


def bench_fonts(lines: list[str], recon, transfer_ckpt: Path | None, data: Path, corpus: Path) -> None:
    """FontForge validate and fontbakery on written fonts; spacing against the true fonts."""
    from glyph2vec.learning.dataset import load_dataset
    from benchmarks.measures import side_bearing_error

    lines += ["## Written fonts", ""]
    val62 = Path("data/val62.npz")
    if val62.exists():
        ds = load_dataset(val62)
        e = side_bearing_error(list(ds.paths), ds.chars)
        lines += [f"Side bearings against the true val fonts (all {len(ds)} fonts × {len(ds.chars)} characters, scaled "
                  f"to the written cap height; `evaluate.side_bearing_error`): mean absolute error "
                  f"**{e['per_character_medians']:.1f}** font units with the training fonts' per-character medians "
                  f"(what written fonts use), {e['fixed']:.1f} with one fixed 60-unit bearing.", ""]
    with tempfile.TemporaryDirectory() as d:
        fonts = []
        ex = Path("examples/abeezee")
        if ex.is_dir():
            out = Path(d) / "abeezee.ttf"
            walls = []
            for _ in range(TIMING_RUNS):
                t = time.time()
                r = subprocess.run([sys.executable, "-m", "glyph2vec.cli", "-q", "vectorize", str(ex), "-o",
                                    str(Path(d) / "v"), "--font", str(out), "--force"], capture_output=True, text=True)
                walls.append(time.time() - t)
            t = time.time()
            subprocess.run([sys.executable, "-c", "import torch"])
            torch_s = time.time() - t
            wall = float(np.median(walls))
            if r.returncode == 0:
                fonts.append(out)
                n = len(list(ex.glob("*.png")))
                lines += [f"`glyph2vec vectorize examples/abeezee -o v --font f.ttf` (the README's folder, {n} images, "
                          f"defaults: no refinement, the outline following the image, the outlines on all cores): "
                          f"**{wall:.1f} s** wall including start-up (median of {TIMING_RUNS} runs: "
                          f"{', '.join(f'{w:.2f}' for w in walls)}), {1000 * wall / n:.0f} ms per glyph; of that, "
                          f"`python -c 'import torch'` alone takes {torch_s:.2f} s on this machine."]
                lines += _potrace_timing(sorted(ex.glob("*.png"))) + [""]
        ff = fontforge_report(fonts) if fonts else None
        if ff:
            lines += [f"FontForge `validate` on the README's `vectorize` font ({ff['glyphs']} glyphs): "
                      f"{ff['clean']:.0%} clean (no open contour, self-intersection, wrong direction or missing "
                      f"extremum); self-intersections {ff['self_intersections']:.2f}, missing extrema "
                      f"{ff['missing_extrema']:.2f}, wrong direction {ff['wrong_direction']:.2f} per glyph.", ""]
        else:
            lines += ["FontForge not found (`apt-get install fontforge python3-fontforge`): validate skipped.", ""]


#: Runs of the timed vectorize (the median is reported: this machine's timings vary by 25%).
TIMING_RUNS = 3


def _potrace_timing(paths: list[Path]) -> list[str]:
    """potrace's time on the same images (4× bicubic first, as in the outline measures)."""
    try:
        from glyph2vec.learning.baselines import potrace_trace
        from glyph2vec.images.normalize import read_image
    except ImportError:
        return []
    grays = [read_image(p) for p in paths]
    t = time.perf_counter()
    for g in grays:
        try:
            potrace_trace(g, 4)
        except ImportError:
            return ["potrace (potracer) not installed: its timing skipped."]
        except (ValueError, ZeroDivisionError):  # potracer's optimiser fails on a few bitmaps
            pass
    ms = 1000 * (time.perf_counter() - t) / max(len(grays), 1)
    return [f"potrace after 4× bicubic on the same images, in-process (no start-up): {ms:.0f} ms per glyph."]


def fontbakery_counts(exe: str, font: Path) -> dict:
    """``fontbakery check-universal`` on one font: {"FAIL": n, "ERROR": n, "WARN": n}."""
    r = subprocess.run([exe, "check-universal", str(font)], capture_output=True, text=True)
    counts = {k: 0 for k in ("FAIL", "ERROR", "WARN")}
    for line in (r.stdout + r.stderr).splitlines():
        s = line.strip()
        for k in counts:
            if s.startswith(f"{k}:"):
                counts[k] = int(s.split(":")[1].split()[0])
    return counts


def bench_fontbakery(lines: list[str], transfer_ckpt: Path, exe: str | None = None) -> None:
    """fontbakery check-universal on the fonts each writer produces (a development-only tool:
    FONTBAKERY=/path/to/fontbakery, else the one on PATH)."""
    import shutil

    exe = exe or os.environ.get("FONTBAKERY") or shutil.which("fontbakery")
    lines += ["## fontbakery", ""]
    if not exe:
        lines += ["fontbakery not found (`python -m venv fb && fb/bin/pip install fontbakery`, then "
                  "`FONTBAKERY=fb/bin/fontbakery make bench`): skipped.", ""]
        return
    lines += ["`fontbakery check-universal` on what each writer wrote (fontbakery takes no WOFF2: a WOFF2 is checked "
              "through the tables it holds, decompressed to a TTF by fontTools). Counts of FAIL / ERROR / WARN; an "
              "ERROR is a check that needs the network.", "", "| font | FAIL | ERROR | WARN | the FAILs | the ERRORs |", "|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        jobs = []
        ref = Path("examples/abeezee/R.png")
        for fmt in ("ttf", "otf", "woff2"):
            jobs.append((f"style-transfer {ref} -o f.{fmt}", ["style-transfer", str(ref), "-o", str(d / f"st.{fmt}"),
                                                              "--checkpoint", str(transfer_ckpt)], d / f"st.{fmt}"))
        for fmt in ("ttf", "otf", "woff2"):
            jobs.append((f"vectorize examples/abeezee --font f.{fmt} (capitals only)",
                         ["vectorize", "examples/abeezee", "-o", str(d / f"v{fmt}"), "--font", str(d / f"v.{fmt}")],
                         d / f"v.{fmt}"))
        for fmt in ("ttf", "otf", "woff2"):
            jobs.append((f"export examples/shapes.json -o f.{fmt}",
                         ["export", "examples/shapes.json", "-o", str(d / f"e.{fmt}")], d / f"e.{fmt}"))
        for label, args, font in jobs:
            subprocess.run([sys.executable, "-m", "glyph2vec.cli", "-q", *args], capture_output=True, text=True)
            if not font.exists():
                lines.append(f"| `{label}` | not written | | | | |")
                continue
            if font.suffix == ".woff2":  # fontbakery takes no WOFF2: check the tables it holds
                from fontTools.ttLib import TTFont

                plain = TTFont(str(font))
                plain.flavor = None
                font = font.with_name(font.stem + "-from-woff2.ttf")
                plain.save(str(font))
            r = subprocess.run([exe, "check-universal", str(font)], capture_output=True, text=True)
            text = r.stdout + r.stderr
            counts = {k: 0 for k in ("FAIL", "ERROR", "WARN")}
            named, check = {"FAIL": [], "ERROR": []}, ""
            for line in text.splitlines():
                s = line.strip()
                if s.startswith(">> "):
                    check = s[3:].strip()
                for k in counts:
                    if s.startswith(f"{k}:"):
                        counts[k] = int(s.split(":")[1].split()[0])
                    if s == f"Result: {k}" and k in named:
                        named[k].append(check)
            lines.append(f"| `{label}` | {counts['FAIL']} | {counts['ERROR']} | {counts['WARN']} | "
                         f"{', '.join(named['FAIL']) or '—'} | {', '.join(named['ERROR']) or '—'} |")
    lines.append("")


def bench_kerning(lines: list[str], recon, n_fonts: int = 30, refine: int = 0) -> None:
    """Pair kerning from outlines (:mod:`glyph2vec.fonts.kerning`) against the val fonts' own kerning."""
    import torch

    from glyph2vec.learning.dataset import load_dataset
    from benchmarks.measures import kerning_error, true_kerning, true_profiles
    from glyph2vec.images.follow import follow_fields
    from glyph2vec.outlines.fit import glyph_outline
    from glyph2vec.fonts.kerning import CAPITAL_PAIRS, CONTROL_PAIRS, LOWERCASE_PAIRS, MIXED_PAIRS, kern_pairs, outline_profiles
    from glyph2vec.models.inference import encode, refine as refine_params

    val62 = Path("data/val62.npz")
    lines += ["## Kerning", ""]
    if not val62.exists():
        lines += [f"Skipped: {val62} not found.", ""]
        return
    ds = load_dataset(val62)
    groups = (("capital pairs (AV AW AY AT LT LV LY TA VA WA YA FA PA)", CAPITAL_PAIRS),
              ("mixed-case pairs (" + " ".join(MIXED_PAIRS) + ")", MIXED_PAIRS),
              ("lowercase pairs (" + " ".join(LOWERCASE_PAIRS) + ")", LOWERCASE_PAIRS),
              ("control pairs, rarely kerned (" + " ".join(CONTROL_PAIRS) + ")", CONTROL_PAIRS))
    every = [p for _, g in groups for p in g]
    trues, from_true, from_written = [], [], []
    t_kern, n_glyph_sets = 0.0, 0
    for i, path in enumerate(ds.paths):
        t = true_kerning(path, every)
        if not any(t[p] for p in CAPITAL_PAIRS):
            continue
        prof, k = true_profiles(path, ds.chars)
        trues.append({p: v * k for p, v in t.items()})
        from_true.append(kern_pairs(prof))
        images = ds.images[i].astype(np.float32) / 255.0
        with torch.no_grad():
            P = encode(recon, images)
        P = refine_params(recon, P, images, refine)
        fields = follow_fields(P, images)  # the outlines vectorize writes
        outs = {c: glyph_outline(fields[j], char=c) for j, c in enumerate(ds.chars)}
        t0 = time.perf_counter()
        from_written.append(kern_pairs(outline_profiles(outs)))
        t_kern += time.perf_counter() - t0
        n_glyph_sets += 1
        if len(trues) == n_fonts:
            break
    lines += [f"{len(trues)} val fonts that kern their capital pairs (in file order of `data/val62.npz`), each font's "
              "own adjustments read by a shaper (uharfbuzz: the pair's advance with the `kern` feature minus without; "
              "`evaluate.true_kerning`), scaled to the written cap height (700 units). glyph2vec's kerning "
              "(`kerning.kern_pairs`, profile method, defaults chosen on 120 training fonts' own outlines with "
              "`python tools/kern_tune.py data/train62.npz`) from the true outlines and advances, and from the "
              f"outlines `vectorize` writes (the font's 64×64 images, {refine} refinement steps, the outline following the image, the written side "
              "bearings). Mean absolute error of the pair adjustment in font units; no kerning at all is the mean "
              "size of the true adjustments.", "",
              "| pairs | no kerning | glyph2vec, true outlines | glyph2vec, vectorize's outlines |", "|---|---|---|---|"]
    for name, group in groups:
        a = kerning_error(trues, from_true, list(group))
        b = kerning_error(trues, from_written, list(group))
        lines.append(f"| {name} | {a['none']:.1f} | {a['ours']:.1f} | {b['ours']:.1f} |")
    n_pairs = np.mean([len(k) for k in from_written]) if from_written else 0
    lines += ["", f"Kerned pairs per written font: {n_pairs:.0f} of {len(ds.chars) ** 2}; computing them takes "
              f"{1000 * t_kern / max(n_glyph_sets, 1):.0f} ms per 62-glyph font. `--no-kern` (`export`, `vectorize`, "
              "`style-transfer`) writes no kern feature.", ""]


FF_OWN_UFO = """
import fontforge, sys
f = fontforge.open(sys.argv[1])
f.generate(sys.argv[2])
"""

FF_DIRECTION_FLAGS = """
import fontforge, json, sys
f = fontforge.open(sys.argv[1])
print(json.dumps(sum(1 for g in f.glyphs() if g.foreground and g.glyphname not in (".notdef", "space")
                     and g.validate(True) & 0x8)))
"""


def _fontforge_own_ufo_winding(corpus_font: Path) -> dict | None:
    """How FontForge winds a UFO it writes itself, and what its validate says of that UFO and of the
    same UFO reversed (the UFO convention); None without FontForge or the font."""
    import ufoLib2
    from fontTools.pens.areaPen import AreaPen
    from fontTools.pens.pointPen import ReverseContourPointPen

    if not (Path(FONTFORGE_PYTHON).exists() and corpus_font.exists()):
        return None
    with tempfile.TemporaryDirectory() as d:
        own, ccw = Path(d) / "own.ufo", Path(d) / "ccw.ufo"
        if subprocess.run([FONTFORGE_PYTHON, "-c", FF_OWN_UFO, str(corpus_font), str(own)],
                          capture_output=True).returncode != 0:
            return None
        font = ufoLib2.Font.open(own)
        outers = clockwise = glyphs = 0
        for g in font:
            if not g.contours:
                continue
            glyphs += 1
            areas = []
            for c in g.contours:
                pen = AreaPen()
                c.draw(pen)
                areas.append(pen.value)
            outers += 1
            clockwise += int(min(areas, key=lambda a: -abs(a)) < 0)  # the largest contour's sign
            contours = list(g.contours)
            g.clearContours()
            for c in contours:
                rev = ReverseContourPointPen(g.getPointPen())
                c.drawPoints(rev)
        font.save(ccw)

        def flags(path):
            r = subprocess.run([FONTFORGE_PYTHON, "-c", FF_DIRECTION_FLAGS, str(path)], capture_output=True, text=True)
            return int(r.stdout.strip().splitlines()[-1]) if r.returncode == 0 else None

        return {"outer": "clockwise" if clockwise > outers / 2 else "counter-clockwise", "clockwise": clockwise,
                "outers": outers, "glyphs": glyphs, "flagged_own": flags(own), "flagged_ccw": flags(ccw)}


def bench_ufo(lines: list[str], transfer_ckpt: Path) -> None:
    """FontForge opens the README's style-transfer font written as a UFO (quadratic and cubic) and
    validates its glyphs beside the TTF's."""
    lines += ["## UFO sources", ""]
    ref = Path("examples/abeezee/R.png")
    with tempfile.TemporaryDirectory() as d:
        rows = []
        for name, extra in (("f.ttf", []), ("f.ufo", []), ("cubic.ufo", ["--ufo-curves", "cubic"])):
            out = Path(d) / name
            p = subprocess.run([sys.executable, "-m", "glyph2vec.cli", "-q", "style-transfer", str(ref), "-o", str(out),
                                "--checkpoint", str(transfer_ckpt)] + extra, capture_output=True, text=True)
            ff = fontforge_report([out]) if p.returncode == 0 else None
            rows.append((name, extra, p.returncode, ff))
    lines += [f"`glyph2vec style-transfer {ref} -o f.ttf` beside the same font as a UFO source (`-o f.ufo`, "
              "`--ufo-curves cubic`), each opened by FontForge (`fontforge.open`) and checked with `validate` "
              "(clean: no open contour, self-intersection, wrong direction or missing extremum).", "",
              "| written | FontForge opens it | glyphs | clean | clean, direction aside | missing extrema / glyph "
              "| wrong direction / glyph |", "|---|---|---|---|---|---|---|"]
    for name, extra, rc, ff in rows:
        cmd = f"`-o {name}{' ' + ' '.join(extra) if extra else ''}`"
        if ff is None:
            lines.append(f"| {cmd} | {'no FontForge' if rc == 0 else 'write failed'} | | | | | |")
        else:
            lines.append(f"| {cmd} | yes | {ff['glyphs']} | {ff['clean']:.0%} | {ff['clean_but_direction']:.0%} | "
                         f"{ff['missing_extrema']:.2f} | {ff['wrong_direction']:.2f} |")
    lines += ["", "A UFO's contours wind the PostScript way (outer counter-clockwise: the UFO convention, what "
              "ufo2ft and fontmake reverse for TrueType, as RoboFont and Glyphs draw); FontForge wants every "
              "outer contour clockwise whatever the format, so its validate flags each UFO glyph's direction. "
              "Written the TrueType way instead, FontForge finds the UFO clean but ufo2ft's default build then "
              "winds the TTF backwards.", ""]
    own = _fontforge_own_ufo_winding(corpus_font=Path("../shared/fonts/train/gf-abeezee-400-normal.ttf"))
    if own is not None:
        lines += [f"FontForge's own convention, measured: it opens ABeeZee's TTF, writes it as a UFO "
                  f"(`font.generate('x.ufo')`), and its outer contours there wind {own['outer']} "
                  f"(the largest contour clockwise in {own['clockwise']} of {own['outers']} glyphs), the TrueType way, against the "
                  "UFO convention that ufo2ft, fontmake, RoboFont and Glyphs follow; FontForge's validate flags "
                  f"{own['flagged_own']} of its own UFO's glyphs and {own['flagged_ccw']} of {own['glyphs']} once "
                  "the same UFO is reversed to the UFO convention. The two conventions cannot both hold in one "
                  "file; glyph2vec keeps the UFO one.", ""]
