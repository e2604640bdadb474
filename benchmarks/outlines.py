"""Outline quality: vectorize's followed outlines, per subset, and outlines of generated curves."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from benchmarks.fontforge import fontforge_of, share


def contact_sheet_240(model, ds, out: Path, n: int = 12) -> None:
    """Glyphs of the bench sample as vectorize writes them (encoder + the outline that follows the
    image), set at 240 px (what a designer looks at): input upsampled bicubic | written outline."""
    import torch
    from PIL import Image

    from glyph2vec.learning.evaluate import sample_glyphs
    from glyph2vec.images.follow import follow_fields
    from glyph2vec.outlines.fit import glyph_outline
    from glyph2vec.outlines.coverage import outline_coverage

    idx = sample_glyphs(ds, n)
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


def bench_outlines(lines: list[str], model, data: Path, hires: Path, glyphs: int = 104) -> None:
    from glyph2vec.learning.dataset import load_dataset
    from benchmarks.measures import outline_quality
    from glyph2vec.images.follow import FollowSettings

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
              f"the outline following the image: `glyph2vec.images.follow`, {follow.steps} coverage steps on a "
              f"{follow.upsample}× grid), and the curves' own outline after 20 refinement steps (`--no-follow "
              "--refine 20`). Turning: the sum of |change of direction| along each contour resampled every cap "
              "height / 150, mean over the glyphs, against the true outline's; sharp turns: resampled vertices "
              "turning > 45°.", "",
              f"| outline | IoU at {hi.size} (mean) | 5th percentile | worst font | turning vs true | sharp turns / glyph "
              "| points / glyph | FontForge clean |",
              "|---|---|---|---|---|---|---|---|"]
    ff, ff_c = fontforge_of(r["outlines"]), fontforge_of(c["outlines"])
    for q, name, label, judged in ((r, "glyph2vec", "glyph2vec, as vectorize writes (follow)", ff),
                                   (c, "glyph2vec", "glyph2vec curves alone (refine 20, `--no-follow`)", ff_c),
                                   (r, "potrace_bicubic4x", "potrace after 4× bicubic", None),
                                   (r, "true", "true font", None)):
        g = q.get(name)
        if g:
            lines.append(f"| {label} | {g['iou_mean']:.4f} | {g['iou_p5']:.3f} | {g['iou_worst_font']:.3f} | "
                         f"{g['turning_vs_true']:+.1%} | {g['sharp_turns']:.1f} | {g['points']:.0f} | "
                         f"{share(judged) if judged or name == 'glyph2vec' else '–'} |")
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


def bench_subsets(lines: list[str], model, glyphs: int = 130) -> None:
    """vectorize's scores per character subset of val (A–Z, a–z, 0–9), as vectorize writes (encoder +
    follow): the written outline's SSIM at 64×64, its IoU at 256 against the true outline (potrace
    beside it), turning, sharp turns, points and FontForge's verdict, each beside the true font's."""
    from glyph2vec.learning.dataset import GlyphDataset, load_dataset
    from benchmarks.measures import outline_quality
    from glyph2vec.images.follow import FollowSettings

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
        ff = fontforge_of(q["outlines"])
        lines.append(f"| {name} | {q['exact']['ssim']:.4f} | {q['written']['ssim']:.4f} | "
                     f"{q['written']['l1_255']:.2f} | {g['iou_mean']:.4f} ({g['iou_p5']:.3f}, "
                     f"{g['iou_worst_font']:.3f}) | {p['iou_mean']:.4f} | {g['turning_vs_true']:+.1%} | "
                     f"{g['sharp_turns']:.1f} ({t['sharp_turns']:.1f}) | {g['points']:.0f} ({t['points']:.0f}) | "
                     f"{share(ff)} |")
    lines.append("")


def _corners(style) -> str:
    """A corner style (glyph2vec.outlines.corners.CornerStyle) in a table cell."""
    if style.grid is not None:
        return f"pixels of {style.grid.pitch:.0f} units"
    return f"radius {style.radius:g}" if style.radius else "square"


def bench_generated(lines: list[str], recon, transfer_ckpt: Path, n_fonts: int = 12) -> None:
    """Outlines written from generated curves (style-transfer, vectorize --no-follow) beside the true
    fonts' and vectorize's: wiggle, sharp turns, points per subset; written SSIM; FontForge."""
    from glyph2vec.learning.dataset import load_dataset
    from benchmarks.measures import SUBSETS, generated_outlines
    from glyph2vec.outlines.policy import FOLLOWED, OutlineSettings
    from glyph2vec.models.inference import TRANSFER_KINDS
    from glyph2vec.models.checkpoint import load_checkpoint

    lines += ["## Generated outlines", ""]
    val62 = Path("data/val62.npz")
    if not (transfer_ckpt.exists() and val62.exists()):
        lines += [f"Skipped: {transfer_ckpt} or {val62} not found.", ""]
        return
    model = load_checkpoint(transfer_ckpt, TRANSFER_KINDS)[0]
    t = time.time()
    r = generated_outlines(model, recon, load_dataset(val62), n_fonts, previous=OutlineSettings(**FOLLOWED))
    lines += [f"`evaluate.generated_outlines` ({time.time() - t:.0f} s) on the first {r['fonts']} of `evaluate "
              f"transfer`'s seeded val fonts, one seeded capital each as the only reference (letters "
              f"{r['reference_letters']}), all 62 characters. **Wiggle** of a glyph = turning(step = cap height / 150) "
              "/ turning(step = cap height / 25) − 1 (turning: the sum of |direction change| of the outline "
              "resampled at a uniform arc-length step; cap height: the height of the font's H); mean over "
              "glyphs. Sharp turns (> 45° at the fine step) and points per glyph; beside each the true fonts' on "
              "the same glyphs. Rows: the style-transfer font (curves' outline defaults, `outline.CURVES`, its corners drawn as the reference's are read: `outlines.corners.reference_style`, a pixel face's grid or round corners' radius); the "
              "same curves through the previous defaults (`outline.FOLLOWED`, what style-transfer used before); "
              "the true glyphs through `vectorize` (following the image) and `vectorize --no-follow` (the "
              "encoder's curves, `outline.CURVES`).", "",
              "| outlines | wiggle A–Z | a–z | 0–9 | sharp turns A–Z / a–z / 0–9 (× true) | points A–Z / a–z / 0–9 "
              "(× true) | FontForge clean |", "|---|---|---|---|---|---|---|"]
    true = r["rows"]["true"]
    names = {"true": "true fonts", "style_transfer": "style-transfer", "style_transfer_previous":
             "style-transfer, previous back end", "vectorize": "vectorize", "vectorize_no_follow": "vectorize --no-follow"}
    for key in ("true", "style_transfer", "style_transfer_previous", "vectorize", "vectorize_no_follow"):
        row = r["rows"][key]
        subs = [n for n, _ in SUBSETS]
        ff = fontforge_of(r["outlines"][key]) if key in r["outlines"] else None
        sharp = " / ".join(f"{row[s]['sharp_turns']:.1f}" + ("" if key == "true" else
                           f" ({row[s]['sharp_turns'] / true[s]['sharp_turns']:.2f})") for s in subs)
        pts = " / ".join(f"{row[s]['points']:.0f}" + ("" if key == "true" else
                         f" ({row[s]['points'] / true[s]['points']:.2f})") for s in subs)
        lines.append(f"| {names[key]} | " + " | ".join(f"{row[s]['wiggle']:.4f}" for s in subs) +
                     f" | {sharp} | {pts} | {'—' if key == 'true' else share(ff)} |")
    lines += ["", "Sharp turns per glyph (all 62 characters) font by font, × the true font's (the table above "
              "pools every glyph, so the faces with many sharp turns weigh most there).", "",
              "| font (reference) | corners read | read from 200 px | true | style-transfer | vectorize --no-follow | vectorize |",
              "|---|---|---|---|---|---|---|"]
    ratios = {key: [] for key in ("style_transfer", "vectorize_no_follow", "vectorize")}
    for row in r["per_font"]:
        st = row["sharp_turns"]
        for key in ratios:
            ratios[key].append(st[key] / st["true"])
        lines.append(f"| {row['font']} ({row['reference']}) | {_corners(row['corners'])} | {_corners(row['corners_drawn'])} | {st['true']:.1f} | " + " | ".join(
            f"{st[key]:.1f} ({st[key] / st['true']:.2f})" for key in ratios) + " |")
    lines += ["", "Corners read (`outlines.corners.reference_style`, from the one 64×64 reference): **square** leaves the "
              "model's corners; **radius r**: every convex corner rounded by an arc of radius r, the radius whose "
              "rounding of the generated reference letter draws the reference nearest near its corners (at least 4% "
              "nearer than square); **pixels**: the reference's edges lie on one lattice (both axes) and every glyph "
              "is drawn on that grid, its pieces kept. **Read from 200 px**: the same letter drawn at a cap height of 200 px, "
              "as a user gives a reference (`benchmarks.measures.drawn_corners`): its canvas 4× finer shows its own "
              "corners, round when their traced median radius is 20 units or more and a radius draws it 1.5% nearer "
              "(`outlines.corners.fine_radius`)."]
    lines += ["", "Median over fonts of the ratio, and the fonts within 0.9–1.1× of their true font: " + "; ".join(
        f"{names[key]} {np.median(v):.2f}×, {sum(0.9 <= x <= 1.1 for x in v)} of {len(v)}"
        for key, v in ratios.items()) + "."]
    lines += ["", "Written style-transfer font re-rendered at 64×64 against the true glyphs (SSIM, data range 1; "
              "L1 on 0–255):", "", "| back end | SSIM A–Z | a–z | 0–9 | L1 A–Z |", "|---|---|---|---|---|"]
    for key in ("style_transfer", "style_transfer_previous"):
        w = r["written"][key]
        lines.append(f"| {names[key]} | " + " | ".join(f"{w[s]['ssim']:.4f}" for s, _ in SUBSETS) +
                     f" | {w['A–Z']['l1_255']:.2f} |")
    lines.append("")
