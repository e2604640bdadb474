"""``make bench`` sections of the outline back end, spacing, FontForge and style transfer (see bench.py)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

#: FontForge's validation bits that a type designer would fix by hand.
FF_OPEN, FF_SELF_INTERSECT, FF_DIRECTION, FF_EXTREMA = 0x2, 0x4, 0x8, 0x20
FONTFORGE_PYTHON = "/usr/bin/python3"  # Debian's python3-fontforge
FF_SNIPPET = """
import fontforge, json, sys
out = {}
for path in sys.argv[1:]:
    f = fontforge.open(path)
    rows = []
    for g in f.glyphs():
        if g.glyphname in (".notdef", "space") or not g.foreground:
            continue
        rows.append(g.validate(True))
    out[path] = rows
    f.close()
print(json.dumps(out))
"""


def fontforge_report(paths: list[Path]) -> dict | None:
    """Share of glyphs FontForge's validate finds clean (no open contour, self-intersection, wrong
    direction or missing extremum), and each problem per glyph; None without FontForge."""
    if not Path(FONTFORGE_PYTHON).exists():
        return None
    r = subprocess.run([FONTFORGE_PYTHON, "-c", FF_SNIPPET, *map(str, paths)], capture_output=True, text=True)
    if r.returncode != 0:
        return None
    masks = [m for rows in json.loads(r.stdout.strip().splitlines()[-1]).values() for m in rows]
    bad = FF_OPEN | FF_SELF_INTERSECT | FF_DIRECTION | FF_EXTREMA
    n = max(len(masks), 1)
    return {"glyphs": len(masks), "clean": sum(1 for m in masks if not m & bad) / n,
            "clean_but_direction": sum(1 for m in masks if not m & (bad & ~FF_DIRECTION)) / n,
            "self_intersections": sum(1 for m in masks if m & FF_SELF_INTERSECT) / n,
            "missing_extrema": sum(1 for m in masks if m & FF_EXTREMA) / n,
            "wrong_direction": sum(1 for m in masks if m & FF_DIRECTION) / n}


def contact_sheet_240(model, ds, out: Path, n: int = 12) -> None:
    """Glyphs of the bench sample as vectorize writes them (encoder + the outline that follows the
    image), set at 240 px (what a designer looks at): input upsampled bicubic | written outline."""
    import torch
    from PIL import Image

    from .evaluate import _sample
    from .follow import follow_fields
    from .fontio import glyph_outline, outline_coverage

    idx = _sample(ds, n)
    tgt = ds.images.reshape(-1, ds.size, ds.size)[idx].astype(np.float32) / 255.0
    with torch.no_grad():
        P = model(torch.from_numpy(tgt)[:, None])
    fields = follow_fields(P, tgt)
    tiles = []
    for k in range(len(idx)):
        inp = np.asarray(Image.fromarray(np.uint8(tgt[k] * 255)).resize((240, 240), Image.BICUBIC))
        cov = outline_coverage(glyph_outline(fields[k]), 240)
        tiles.append(np.hstack([inp, np.uint8(255 * (1 - np.clip(cov, 0, 1)))]))
    rows = [np.hstack(tiles[i:i + 3]) for i in range(0, len(tiles), 3)]
    Image.fromarray(np.vstack(rows)).save(out)


def _fontforge_of(outlines: list) -> dict | None:
    """FontForge's verdict on outlines, 26 to a font (one font maps a character once), whatever their letter."""
    from .fontio import write_font

    with tempfile.TemporaryDirectory() as d:
        fonts = []
        for k in range(0, len(outlines), 26):
            path = Path(d) / f"sample{k}.ttf"
            write_font({chr(ord("A") + i): o for i, o in enumerate(outlines[k:k + 26])}, path, kern=False)
            fonts.append(path)
        return fontforge_report(fonts)


def bench_outlines(lines: list[str], model, data: Path, hires: Path, glyphs: int = 104) -> None:
    from .dataset import load_dataset
    from .evaluate import outline_quality
    from .follow import FollowSettings

    lines += ["## Outline quality (the back end)", ""]
    if not (data.exists() and hires.exists()):
        lines += [f"Skipped: {data} or {hires} not found.", ""]
        return
    ds, hi = load_dataset(data), load_dataset(hires)
    t = time.time()
    follow = FollowSettings()
    r = outline_quality(model, ds, hi, glyphs, 0, keep_outlines=True, follow=follow)
    c = outline_quality(model, ds, hi, glyphs, 20, keep_outlines=True, with_potrace=False)
    lines += [f"`evaluate.outline_quality` on {r['glyphs']} val glyphs (the bench's seeded sample), default outline "
              f"settings ({time.time() - t:.0f} s): the shipped model as `vectorize` writes (the encoder's curves, "
              f"the outline following the image: `glyph2vec.follow`, {follow.steps} coverage steps on a "
              f"{follow.upsample}× grid), and the curves' own outline after 20 refinement steps (`--no-follow "
              "--refine 20`). Turning: the sum of |change of direction| along each contour resampled every cap "
              "height / 150, mean over the glyphs, against the true outline's; sharp turns: resampled vertices "
              "turning > 45°.", "",
              f"| outline | IoU at {hi.size} (mean) | 5th percentile | worst font | turning vs true | sharp turns / glyph "
              "| points / glyph | FontForge clean |",
              "|---|---|---|---|---|---|---|---|"]
    ff, ff_c = _fontforge_of(r["outlines"]), _fontforge_of(c["outlines"])
    for q, name, label, judged in ((r, "glyph2vec", "glyph2vec, as vectorize writes (follow)", ff),
                                   (c, "glyph2vec", "glyph2vec curves alone (refine 20, `--no-follow`)", ff_c),
                                   (r, "potrace_bicubic4x", "potrace after 4× bicubic", None),
                                   (r, "true", "true font", None)):
        g = q.get(name)
        if g:
            lines.append(f"| {label} | {g['iou_mean']:.4f} | {g['iou_p5']:.3f} | {g['iou_worst_font']:.3f} | "
                         f"{g['turning_vs_true']:+.1%} | {g['sharp_turns']:.1f} | {g['points']:.0f} | "
                         f"{_share(judged) if judged or name == 'glyph2vec' else '–'} |")
    lines += ["", f"- contour + fit: {1000 * r['fit_s_per_glyph']:.0f} ms per glyph (one thread, the best of 3 runs) for the followed "
              f"outline, {1000 * c['fit_s_per_glyph']:.0f} ms for the curves' own; the follow step "
              f"{1000 * r['follow_s_per_glyph']:.0f} ms per glyph (batched, all threads)",
              f"- how far the followed outline departs from the curves' own: {r['departure']:.2%} of the canvas "
              "area changes side (mean over the glyphs); on an analytic shape whose curves are exact, 0.15% and a "
              "boundary within 0.13 input pixels (`tests/test_follow.py`)",
              f"- written SSIM at {ds.size}×{ds.size}: followed {r['written']['ssim']:.4f}, curves alone "
              f"{c['written']['ssim']:.4f} (their exact field {c['exact']['ssim']:.4f})"]
    if ff:
        lines.append(f"- FontForge `validate` on the followed outlines ({ff['glyphs']} glyphs): per glyph "
                     f"self-intersections {ff['self_intersections']:.2f}, missing extrema {ff['missing_extrema']:.2f}, "
                     f"wrong direction {ff['wrong_direction']:.2f}")
    sheet = Path("benchmarks/outlines-240px.png")
    contact_sheet_240(model, ds, sheet)
    lines += ["", f"Contact sheet at 240 px (input upsampled bicubic | written outline, as vectorize writes): `{sheet}`.",
              ""]


def bench_fonts(lines: list[str], recon, transfer_ckpt: Path | None, data: Path, corpus: Path) -> None:
    """FontForge validate and fontbakery on written fonts; spacing against the true fonts."""
    from .dataset import load_dataset
    from .evaluate import side_bearing_error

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
        from .evaluate import _potrace
        from .normalize import read_image
    except ImportError:
        return []
    grays = [read_image(p) for p in paths]
    t = time.perf_counter()
    for g in grays:
        try:
            _potrace(g, 4)
        except ImportError:
            return ["potrace (potracer) not installed: its timing skipped."]
        except (ValueError, ZeroDivisionError):  # potracer's optimiser fails on a few bitmaps
            pass
    ms = 1000 * (time.perf_counter() - t) / max(len(grays), 1)
    return [f"potrace after 4× bicubic on the same images, in-process (no start-up): {ms:.0f} ms per glyph."]


def bench_transfer(lines: list[str], transfer_ckpt: Path, recon_ckpt: Path, n_fonts: int = 30) -> None:
    from .dataset import load_dataset
    from .evaluate import evaluate_transfer
    from .models import ReconModel, TransferModel, load_checkpoint

    lines += ["## One-shot style transfer", ""]
    val62, train62 = Path("data/val62.npz"), Path("data/train62.npz")
    if not (transfer_ckpt.exists() and val62.exists()):
        lines += [f"Skipped: {transfer_ckpt} or {val62} not found.", ""]
        return
    model, blob = load_checkpoint(transfer_ckpt, TransferModel)
    recon = load_checkpoint(recon_ckpt, ReconModel)[0]
    t = time.time()
    r = evaluate_transfer(model, load_dataset(val62), load_dataset(train62) if train62.exists() else None, recon,
                          n_fonts, (0, 20, 80), vector_fonts=10)
    lines += [f"`glyph2vec evaluate transfer --data data/val62.npz --train data/train62.npz --fonts {n_fonts} "
              f"--refine 0,20,80` ({time.time() - t:.0f} s): {r['fonts']} val fonts, one seeded capital each as the "
              f"only reference (letters {r['reference_letters']}), every character generated; SSIM (data range 1) "
              f"and L1 on 0–255 of 64×64 rasters against the true glyphs. Checkpoint step {blob.get('step')}.", "",
              "| row | SSIM A–Z | L1 A–Z | SSIM all 62 | L1 all 62 |", "|---|---|---|---|---|"]
    for name, row in r["rows"].items():
        extra = f" (first {row['fonts']} fonts)" if "fonts" in row else ""
        lines.append(f"| {name}{extra} | {row['upper']['ssim']:.4f} | {row['upper']['l1_255']:.2f} | "
                     f"{row['all']['ssim']:.4f} | {row['all']['l1_255']:.2f} |")
    secs = {k: v["s_per_font"] for k, v in r["rows"].items() if "s_per_font" in v}
    lines += ["", "Seconds per font (all characters, one thread): " +
              ", ".join(f"{k} {v:.2f}" for k, v in secs.items()), ""]
    # the whole process, as a user runs it
    ref = Path("examples/abeezee/R.png")
    with tempfile.TemporaryDirectory() as d:
        for chars, label in (("upper", "26 glyphs"), (None, "62 glyphs")):
            cmd = [sys.executable, "-m", "glyph2vec.cli", "-v", "style-transfer", str(ref), "-o", str(Path(d) / "f.ttf"),
                   "--checkpoint", str(transfer_ckpt), "--force"] + (["--chars", chars] if chars else [])
            t = time.time()
            p = subprocess.run(cmd, capture_output=True, text=True)
            wall = time.time() - t
            tail = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""
            lines.append(f"- `glyph2vec style-transfer {ref} -o font.ttf{' --chars ' + chars if chars else ''}`: "
                         f"{label} in **{wall:.1f} s** wall including start-up ({tail.split(' in ', 1)[-1]})")
    lines.append("")


def write_transfer_card(path: Path, ckpt: Path) -> None:
    """The transfer checkpoint's card, from its own record (config, training config, history, cost)."""
    from .models import TransferModel, load_checkpoint

    _, blob = load_checkpoint(ckpt, TransferModel)
    cfg, tcfg, hist = blob["config"], blob.get("train_config", {}), blob.get("history", [])
    last = hist[-1] if hist else {}
    lines = ["# Model card: `transfer.pt`", "",
             "One-shot style-transfer model of glyph2vec (the paper's disentangled encoder and auxiliary character "
             "classifier): one glyph image → curve parameters of every character of its set in the same style. "
             "Regenerated by `make bench` from the checkpoint's stored record.", "",
             "## Data", "",
             f"- trained on `../shared/fonts/train`: 2330 faces with all {len(cfg['chars'])} characters "
             f"(`{cfg['chars']}`), 64×64 (`glyph2vec dataset build ../shared/fonts/train --chars alnum`)",
             f"- content references: the glyphs of `{cfg['content_font']}` (OFL), kept in the checkpoint",
             "- selected on `../shared/fonts/val` (205 faces): exact-field SSIM of "
             f"{tcfg.get('val_glyphs', '?')} seeded (font, reference letter, target letter) triplets", "",
             "## Model and training", "",
             f"- config: `{json.dumps(cfg)}`",
             f"- training: `{json.dumps(tcfg)}`",
             f"- E_I and M_param: warm-started from `{tcfg.get('warm_start')}` "
             + ("and kept frozen (training in its latent space)" if cfg.get("frozen_base") else "and trained"),
             f"- step {blob.get('step')}; wall {last.get('wall_total_s', 0) / 3600:.2f} h and "
             f"{last.get('cpu_total_s', 0) / 3600:.2f} CPU-hours in all (the reconstruction weights it starts "
             "from included), 2-core CPU machine", "",
             "| step | SSIM (exact field, one-shot triplets) | L1 |", "|---|---|---|"]
    for h in hist:
        lines.append(f"| {h['step']} | {h['ssim_exact']:.4f} | {h['l1_exact']:.4f} |")
    lines += ["", "The one-shot table (every row on the same fonts and references) is in BENCHMARKS.md."]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def bench_subsets(lines: list[str], model, glyphs: int = 130) -> None:
    """vectorize's scores per character subset of val (A–Z, a–z, 0–9), as vectorize writes (encoder +
    follow): the written outline's SSIM at 64×64, its IoU at 256 against the true outline (potrace
    beside it), turning, sharp turns, points and FontForge's verdict, each beside the true font's."""
    from .dataset import GlyphDataset, load_dataset
    from .evaluate import outline_quality
    from .follow import FollowSettings

    val62, hires = Path("data/val62.npz"), Path("data/val62_256.npz")
    lines += ["## vectorize per character subset", ""]
    if not (val62.exists() and hires.exists()):
        lines += [f"Skipped: {val62} or {hires} (`dataset build ../shared/fonts/val --chars alnum --size 256`) "
                  "not found.", ""]
        return
    ds, hi = load_dataset(val62), load_dataset(hires)
    lines += [f"`evaluate.outline_quality` on {glyphs} seeded glyphs of each subset of `data/val62.npz` ({len(ds)} "
              "fonts), as `vectorize` writes (the encoder's curves, the outline following the image); SSIM and L1 "
              "of the written outline re-rendered at 64×64 through the dataset's mapping (and of the curves' exact "
              "field); IoU at 256 against `data/val62_256.npz` (the true outlines rendered at 256) for glyph2vec and "
              "for potrace after 4× bicubic; turning, sharp turns (> 45°) and points per glyph beside the true "
              "outlines'; FontForge `validate` on the written glyphs (clean: no open contour, self-intersection, "
              "wrong direction or missing extremum).", "",
              "| subset | exact field SSIM | written SSIM | L1 (0–255) | IoU at 256 (p5, worst font) | potrace 4× IoU "
              "| turning vs true | sharp turns (true) | points (true) | FontForge clean |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for name, sel in (("A–Z", str.isupper), ("a–z", str.islower), ("0–9", str.isdigit)):
        cols = [i for i, c in enumerate(ds.chars) if sel(c)]
        chars = "".join(ds.chars[i] for i in cols)
        sub = GlyphDataset(np.ascontiguousarray(ds.images[:, cols]), ds.paths, chars, ds.size)
        sub_hi = GlyphDataset(np.ascontiguousarray(hi.images[:, cols]), hi.paths, chars, hi.size)
        q = outline_quality(model, sub, sub_hi, glyphs, 0, keep_outlines=True, follow=FollowSettings())
        g, p, t = q["glyph2vec"], q.get("potrace_bicubic4x"), q["true"]
        ff = _fontforge_of(q["outlines"])
        lines.append(f"| {name} | {q['exact']['ssim']:.4f} | {q['written']['ssim']:.4f} | "
                     f"{q['written']['l1_255']:.2f} | {g['iou_mean']:.4f} ({g['iou_p5']:.3f}, "
                     f"{g['iou_worst_font']:.3f}) | {p['iou_mean']:.4f} | {g['turning_vs_true']:+.1%} | "
                     f"{g['sharp_turns']:.1f} ({t['sharp_turns']:.1f}) | {g['points']:.0f} ({t['points']:.0f}) | "
                     f"{_share(ff)} |")
    lines.append("")


def _share(ff: dict | None) -> str:
    return f"{ff['clean']:.0%}" if ff else "no FontForge"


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
    """Pair kerning from outlines (:mod:`glyph2vec.kerning`) against the val fonts' own kerning."""
    import torch

    from .dataset import load_dataset
    from .evaluate import kerning_error, true_kerning, true_profiles
    from .follow import follow_fields
    from .fontio import glyph_outline
    from .kerning import CAPITAL_PAIRS, CONTROL_PAIRS, LOWERCASE_PAIRS, MIXED_PAIRS, kern_pairs, outline_profiles
    from .pipeline import encode, refine as refine_params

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


#: Degradations of a glyph drawn at 512×512 in the dataset's placement (gray uint8, 255 = paper),
#: the way users make references; each returns the image a user would hand over.
def _scan(a: np.ndarray) -> np.ndarray:
    """A photo-like scan: blurred, grey paper and ink, uneven light, JPEG at quality 40."""
    import io

    from PIL import Image, ImageFilter

    im = Image.fromarray(np.uint8(40 + a.astype(np.float32) * (235 - 40) / 255)).filter(ImageFilter.GaussianBlur(2.5))
    shade = np.linspace(0.8, 1.0, a.shape[1])[None, :]
    buf = io.BytesIO()
    Image.fromarray(np.uint8(np.asarray(im) * shade)).save(buf, format="JPEG", quality=40)
    buf.seek(0)
    return np.asarray(Image.open(buf).convert("L"))


def _huge_margin(a: np.ndarray) -> np.ndarray:
    out = np.full((4 * a.shape[0], 4 * a.shape[1]), 255, np.uint8)
    out[700:700 + a.shape[0], 1100:1100 + a.shape[1]] = a
    return out


def _tiny(a: np.ndarray) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.fromarray(a).resize((32, 32), Image.LANCZOS))


def _em_placement_64(a: np.ndarray) -> np.ndarray:
    """The glyph drawn 64×64 in another placement: 1 em = the canvas (cap height 0.7 em), baseline at row 52."""
    from PIL import Image

    from .convention import DEFAULT

    S = a.shape[0]
    k = (0.7 * S) / (DEFAULT.cap_height * S / 2)  # the em placement's cap height over the convention's
    base = (DEFAULT.baseline_y + 1) / 2 * S  # the convention's baseline row
    # output pixel (u, v) <- input (S/2 + (u - S/2) / k, base + (v - 52/64 S) / k)
    im = Image.fromarray(a).transform((S, S), Image.AFFINE,
                                      (1 / k, 0, S / 2 - S / 2 / k, 0, 1 / k, base - 52 / 64 * S / k),
                                      resample=Image.BILINEAR, fillcolor=255)
    return np.asarray(im.resize((64, 64), Image.LANCZOS))


DEGRADATIONS = {
    "drawn at 512×512": lambda a: a,
    "photo-like scan (blur, grey paper, uneven light, JPEG q40)": _scan,
    "white on black": lambda a: 255 - a,
    "huge margin (2048×2048, glyph off centre)": _huge_margin,
    "tiny (32×32 image, cap height 18 px)": _tiny,
    "64×64 in another placement (1 em = canvas, baseline row 52)": _em_placement_64,
}


def bench_inputs(lines: list[str], recon, transfer_ckpt: Path, n_fonts: int = 12, refine: int = 0) -> None:
    """How much vectorize's IoU and style-transfer's one-shot SSIM drop when the inputs are made
    the way users make them (degraded), against the dataset's clean 64×64 images."""
    import torch

    from . import implicit, normalize
    from .dataset import GlyphDataset, load_dataset
    from .evaluate import TRANSFER_SEED, _row_scores, outline_quality
    from .follow import FollowSettings
    from .fontio import open_fonts, render_font
    from .models import TransferModel, load_checkpoint
    from .pipeline import transfer_params

    val, hires, val62 = Path("data/val.npz"), Path("data/val256.npz"), Path("data/val62.npz")
    lines += ["## Inputs made the way users make them", ""]
    if not (val.exists() and hires.exists() and val62.exists()):
        lines += ["Skipped: data/val.npz, data/val256.npz or data/val62.npz not found.", ""]
        return
    ds, hi, ds62 = load_dataset(val), load_dataset(hires), load_dataset(val62)
    rng = np.random.default_rng(TRANSFER_SEED)
    order = rng.permutation(len(ds))
    picked, renders = [], []
    for i in order:
        file, _, index = ds.paths[i].partition("#")
        g = render_font(open_fonts(Path(file))[int(index or 0)], ds.chars, 512)
        if g.fit_scale < 1.0:  # shrunk to fit: its 64×64 images are not at the convention's cap height
            continue
        picked.append(int(i))
        renders.append(g.images)
        if len(picked) == n_fonts:
            break
    sub = lambda d: GlyphDataset(np.ascontiguousarray(d.images[picked]), tuple(d.paths[i] for i in picked),  # noqa: E731
                                 d.chars, d.size)
    clean, truth_hi = sub(ds), sub(hi)
    n = len(picked) * len(ds.chars)
    variants, fines = {"clean: the dataset's 64×64 images": clean}, {}
    for name, fn in DEGRADATIONS.items():
        imgs, fine = np.zeros_like(clean.images), []
        for f, r in enumerate(renders):
            norm = normalize.normalise_fine([(fn(r[c]).astype(np.float32) / 255.0, ch, f"{ch}.png")
                                             for c, ch in enumerate(ds.chars)], oversample=FollowSettings.upsample)
            for x in norm:
                if isinstance(x, normalize.InputError):
                    raise x
            imgs[f] = np.uint8(np.clip(np.stack([x[0] for x in norm]), 0, 1) * 255 + 0.5)
            fine += [None if x[1] is None else np.clip(x[1], 0, 1) for x in norm]
        variants[name] = GlyphDataset(imgs, clean.paths, clean.chars, clean.size)
        fines[name] = fine
    model = load_checkpoint(transfer_ckpt, TransferModel)[0] if transfer_ckpt.exists() else None
    lines += [f"{len(picked)} val fonts (seeded, not shrunk to fit), 26 capitals each, drawn at 512×512 from the font "
              "files and degraded as below, then read through `glyph2vec.normalize` with their letters known (one "
              f"scale per font). vectorize as it writes ({refine} refinement steps, the outline following the 64×64 image; beside it `--fine-detail`: the drawing placed on a canvas 4× finer where the source has the pixels, `normalize.normalise_fine`, and followed there), against the true outline at "
              "256 (`evaluate.outline_quality`). style-transfer (the shipped transfer model, no refinement): one seeded "
              "capital of the font, degraded the same way, is the only reference; 64×64 exact-field SSIM over A–Z against the true glyphs.",
              "", "| input | vectorize IoU at 256 (p5) | with `--fine-detail` (p5) | one-shot SSIM A–Z | L1 (0–255) |",
              "|---|---|---|---|---|"]
    upper = ds.chars
    ref_rng = np.random.default_rng(TRANSFER_SEED + 1)
    ref_letters = [upper[i] for i in ref_rng.integers(0, len(upper), size=len(picked))]
    truth62 = ds62.images.astype(np.float32) / 255.0
    names62 = list(ds62.paths)
    for name, v in variants.items():
        q = outline_quality(recon, v, truth_hi, n_glyphs=n, refine_steps=refine, with_potrace=False,
                            follow=FollowSettings())["glyph2vec"]
        qf = outline_quality(recon, v, truth_hi, n_glyphs=n, refine_steps=refine, with_potrace=False,
                             follow=FollowSettings(), fine=fines[name])["glyph2vec"] if name in fines else q
        cell = "—", "—"
        if model is not None:
            preds, truths = [], []
            for f, letter in enumerate(ref_letters):
                if v.paths[f] not in names62:
                    continue
                ref = v.images[f, upper.index(letter)].astype(np.float32) / 255.0
                P = transfer_params(model, ref[None], [letter], model.cfg.chars, 0)
                preds.append(implicit.exact_raster(torch.from_numpy(np.stack([P[c] for c in model.cfg.chars])),
                                                   64).numpy())
                truths.append(truth62[names62.index(v.paths[f])])
            if preds:
                s = _row_scores(np.stack(preds), np.stack(truths), model.cfg.chars, upper)["upper"]
                cell = f"{s['ssim']:.4f}", f"{s['l1_255']:.2f}"
        lines.append(f"| {name} | {q['iou_mean']:.4f} ({q['iou_p5']:.3f}) | {qf['iou_mean']:.4f} ({qf['iou_p5']:.3f}) | "
                     f"{cell[0]} | {cell[1]} |")
    lines.append("")


def bench_generated(lines: list[str], recon, transfer_ckpt: Path, n_fonts: int = 12) -> None:
    """Outlines written from generated curves (style-transfer, vectorize --no-follow) beside the true
    fonts' and vectorize's: wiggle, sharp turns, points per subset; written SSIM; FontForge."""
    from .dataset import load_dataset
    from .evaluate import SUBSETS, generated_outlines
    from .fontio import FOLLOWED, OutlineSettings
    from .models import TransferModel, load_checkpoint

    lines += ["## Generated outlines", ""]
    val62 = Path("data/val62.npz")
    if not (transfer_ckpt.exists() and val62.exists()):
        lines += [f"Skipped: {transfer_ckpt} or {val62} not found.", ""]
        return
    model = load_checkpoint(transfer_ckpt, TransferModel)[0]
    t = time.time()
    r = generated_outlines(model, recon, load_dataset(val62), n_fonts, previous=OutlineSettings(**FOLLOWED))
    lines += [f"`evaluate.generated_outlines` ({time.time() - t:.0f} s) on the first {r['fonts']} of `evaluate "
              f"transfer`'s seeded val fonts, one seeded capital each as the only reference (letters "
              f"{r['reference_letters']}), all 62 characters. **Wiggle** of a glyph = turning(step = cap height / 150) "
              "/ turning(step = cap height / 25) − 1 (turning: the sum of |direction change| of the outline "
              "resampled at a uniform arc-length step; cap height: the height of the font's H); mean over "
              "glyphs. Sharp turns (> 45° at the fine step) and points per glyph; beside each the true fonts' on "
              "the same glyphs. Rows: the style-transfer font (curves' outline defaults, `fontio.CURVES`); the "
              "same curves through the previous defaults (`fontio.FOLLOWED`, what style-transfer used before); "
              "the true glyphs through `vectorize` (following the image) and `vectorize --no-follow` (the "
              "encoder's curves, `fontio.CURVES`).", "",
              "| outlines | wiggle A–Z | a–z | 0–9 | sharp turns A–Z / a–z / 0–9 (× true) | points A–Z / a–z / 0–9 "
              "(× true) | FontForge clean |", "|---|---|---|---|---|---|---|"]
    true = r["rows"]["true"]
    names = {"true": "true fonts", "style_transfer": "style-transfer", "style_transfer_previous":
             "style-transfer, previous back end", "vectorize": "vectorize", "vectorize_no_follow": "vectorize --no-follow"}
    for key in ("true", "style_transfer", "style_transfer_previous", "vectorize", "vectorize_no_follow"):
        row = r["rows"][key]
        subs = [n for n, _ in SUBSETS]
        ff = _fontforge_of(r["outlines"][key]) if key in r["outlines"] else None
        sharp = " / ".join(f"{row[s]['sharp_turns']:.1f}" + ("" if key == "true" else
                           f" ({row[s]['sharp_turns'] / true[s]['sharp_turns']:.2f})") for s in subs)
        pts = " / ".join(f"{row[s]['points']:.0f}" + ("" if key == "true" else
                         f" ({row[s]['points'] / true[s]['points']:.2f})") for s in subs)
        lines.append(f"| {names[key]} | " + " | ".join(f"{row[s]['wiggle']:.4f}" for s in subs) +
                     f" | {sharp} | {pts} | {'—' if key == 'true' else _share(ff)} |")
    lines += ["", "Written style-transfer font re-rendered at 64×64 against the true glyphs (SSIM, data range 1; "
              "L1 on 0–255):", "", "| back end | SSIM A–Z | a–z | 0–9 | L1 A–Z |", "|---|---|---|---|---|"]
    for key in ("style_transfer", "style_transfer_previous"):
        w = r["written"][key]
        lines.append(f"| {names[key]} | " + " | ".join(f"{w[s]['ssim']:.4f}" for s, _ in SUBSETS) +
                     f" | {w['A–Z']['l1_255']:.2f} |")
    lines.append("")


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
