"""The reconstruction model on val and its model card."""

from __future__ import annotations

import json
import time
from pathlib import Path

from glyph2vec.learning.train import training_cost_text


def bench_model(lines: list[str], data: Path, hires: Path, glyphs: int, refine_steps: list[int],
                vaes: list[Path], corpus: Path) -> tuple[dict, dict] | None:
    """Append the model section; return the shipped checkpoint and its measurement (None if skipped)."""
    from glyph2vec.learning.dataset import load_dataset
    from glyph2vec.learning.evaluate import evaluate_reconstruction
    from glyph2vec.models.vae import VAE
    from glyph2vec.models.recon import ReconModel
    from glyph2vec.models.checkpoint import load_checkpoint
    from glyph2vec.models.inference import default_checkpoint

    lines += ["## Reconstruction model on `val`", ""]
    for path, size in ((data, 64), (hires, 256)):
        if not path.exists() and (corpus / "val").is_dir():  # build what is missing from the corpus
            from glyph2vec.learning.dataset import build_dataset, collect_font_paths, save_dataset

            path.parent.mkdir(parents=True, exist_ok=True)
            save_dataset(build_dataset(collect_font_paths([corpus / "val"]), size=size)[0], path)
    if not data.exists():
        lines += [f"Skipped: {data} not found (build it with `glyph2vec dataset build ../shared/fonts/val "
                  f"-o {data}`).", ""]
        return None
    model, blob = load_checkpoint(default_checkpoint(), ReconModel)
    ds = load_dataset(data)
    hi = load_dataset(hires) if hires.exists() else None
    t = time.perf_counter()
    m = evaluate_reconstruction(model, ds, hi, glyphs, 0, with_potrace=hi is not None)
    dt = time.perf_counter() - t
    cmd = (f"glyph2vec evaluate recon --data {data}" + (f" --hires {hires} --potrace" if hi else "")
           + f" --glyphs {glyphs}")
    cost = blob.get("training_cost")
    lines += [f"Shipped checkpoint `glyph2vec/weights/recon.pt` (step {blob.get('step')}"
              + (f"; {training_cost_text(cost)}" if cost else "") + "). "
              f"Command: `{cmd}` ({dt:.0f} s). The same {m['glyphs']} glyphs (seeded sample of "
              f"{m['fonts']} fonts × A–Z) for every row.", "",
              "| output | SSIM | L1 [0,1] | L1 [0,255] |", "|---|---|---|---|"]
    field = {"exact": "sigmoid of the exact field", "distance": "sigmoid of the distance in pixels",
             "relaxed": "the paper's relaxed field"}[blob["config"]["field"]]
    for key, label in (("model_trained", f"training field ({field}) at pixel centres"),
                       ("model_exact", "exact field, supersampled 4×4 (what is exported)"),
                       ("vector", "exported vector outline re-rendered by FreeType")):
        s = m[key]
        lines.append(f"| {label} | {s['ssim']:.4f} | {s['l1']:.4f} | {s['l1_255']:.2f} |")
    lines += ["", f"- points per exported glyph (on + off curve): {m['points_per_glyph']:.1f}",
              f"- encode: {m['encode_s_per_glyph'] * 1000:.1f} ms/glyph; encode + contour + fit: "
              f"{m['vectorize_s_per_glyph']:.2f} s/glyph", ""]
    if hi is not None:
        lines += [f"IoU at {m['iou_size']}×{m['iou_size']} against the true outline rendered from the font:", "",
                  "| method | IoU | ms/glyph |", "|---|---|---|",
                  f"| glyph2vec vectors (from the 64×64 glyph) | {m['iou_vector']:.4f} | "
                  f"{m['vectorize_s_per_glyph'] * 1000:.0f} |"]
        if "iou_potrace" in m:
            lines += [f"| potrace (potracer) on the 64×64 glyph | {m['iou_potrace']:.4f} | "
                      f"{m['potrace_s_per_glyph'] * 1000:.0f} |",
                      f"| potrace after 4× bicubic upsampling | {m['iou_potrace_bicubic4x']:.4f} | "
                      f"{m['potrace_bicubic4x_s_per_glyph'] * 1000:.0f} |"]
        lines.append("")
    for vae in vaes:
        if not vae.exists():
            lines += [f"VAE baseline `{vae}`: not found, skipped.", ""]
            continue
        from glyph2vec.learning.evaluate import evaluate_vae

        v, vblob = load_checkpoint(vae, VAE)
        r = evaluate_vae(v, ds, glyphs)
        h = vblob["history"][-1] if vblob.get("history") else {}
        wall = h.get("wall_total_s", h.get("wall_s", 0))
        cost = f"{wall / 60:.0f} min wall" + (f", {h['cpu_total_s'] / 3600:.2f} CPU-hours" if "cpu_total_s" in h else "")
        threads = vblob.get("train_config", {}).get("threads") or "default"
        init = vblob.get("train_config", {}).get("init")
        origin = f"fine-tuned from `{init}` (cost included), " if init else ""
        vcost = f"{cost}, {threads} thread(s)" + (f"; the shipped model: {training_cost_text(blob['training_cost'])}"
                                                  if blob.get("training_cost") else "")
        lines += [f"VAE baseline `{vae}` (β = {vblob['config']['beta']}, step {vblob.get('step')}, {origin}"
                  f"{vcost}; `glyph2vec evaluate recon --data {data} "
                  f"--vae {vae}`), same glyphs: SSIM {r['ssim']:.4f}, L1 {r['l1']:.4f} ({r['l1_255']:.2f} on 0–255).",
                  ""]
    if refine_steps:
        n = min(glyphs, 104)
        iou_col = hi is not None
        lines += [f"Test-time refinement (`--refine N`), {n} glyphs, batched 64 at a time"
                  f" (`glyph2vec evaluate recon --data {data} --glyphs {n} --refine N`):", "",
                  "| N | exact-field SSIM | vector SSIM |" + (f" vector IoU at {hi.size} |" if iou_col else "")
                  + " s/glyph of refinement |", "|---|---|---|" + ("---|" if iou_col else "") + "---|"]
        base = evaluate_reconstruction(model, ds, hi, n, 0, with_potrace=iou_col)
        lines.append(f"| 0 | {base['model_exact']['ssim']:.4f} | {base['vector']['ssim']:.4f} |"
                     + (f" {base['iou_vector']:.4f} |" if iou_col else "") + " 0 |")
        for k in refine_steps:
            r = evaluate_reconstruction(model, ds, hi, n, k)
            lines.append(f"| {k} | {r['refined_exact']['ssim']:.4f} | {r['refined_vector']['ssim']:.4f} |"
                         + (f" {r['iou_refined_vector']:.4f} |" if iou_col else "")
                         + f" {r['refine_s_per_glyph']:.3f} |")
        lines.append("")
        if "iou_potrace" in base:
            lines += [f"On these {n} glyphs potrace scores IoU {base['iou_potrace']:.4f} "
                      f"({base['iou_potrace_bicubic4x']:.4f} after 4× bicubic upsampling).", ""]
    return blob, m


def write_model_card(path: Path, blob: dict, metrics: dict | None = None) -> None:
    """The shipped checkpoint's card, from the checkpoint's own record (and a measurement, when given);
    how it was trained and chosen is linked (docs/TRAINING_NOTES.md), not repeated."""
    cfg, tcfg, hist = blob["config"], blob.get("train_config", {}), blob.get("history", [])
    lines = ["# Model card: `recon.pt`", "",
             "Reconstruction model of glyph2vec: a 64×64 glyph image → 16 primitives × 6 quadratic curves.",
             "Regenerated by `python tools/model_cards.py` from the checkpoint's stored record. How each stage "
             "was trained and why it was chosen: [docs/TRAINING_NOTES.md](../../docs/TRAINING_NOTES.md); "
             "measured figures: [BENCHMARKS.md](../../BENCHMARKS.md).", "",
             "## Data", "",
             "- stages 1–3 trained on `../shared/fonts/train` (2349 faces, A–Z, 64×64, `glyph2vec dataset build "
             "../shared/fonts/train -o data/train.npz`); stage 4 on its 2330 faces with all of A–Z a–z 0–9 "
             "(`--chars alnum -o data/train62.npz`)",
             "- checkpoint selected on `../shared/fonts/val` (205 faces with all 62 characters; a fixed sample of "
             f"{tcfg.get('val_glyphs', '?')} glyphs) by the exact-field SSIM", "",
             "## Model and training", "",
             f"- config: `{json.dumps(cfg)}`",
             f"- training: `{json.dumps({k: v for k, v in tcfg.items()})}`",
             *([f"- fine-tuned from `{tcfg['init']}` (the earlier stages: docs/TRAINING_NOTES.md)"]
               if tcfg.get("init") else []),
             *([f"- loss targets: the training fonts rendered at {tcfg['target_size']}×{tcfg['target_size']} "
                f"(the input stays {cfg['canvas']}×{cfg['canvas']})"] if tcfg.get("target_size") else []),
             *([f"- cost: {training_cost_text(blob['training_cost'])} "
                f"({blob['training_cost'].get('source', 'from the run logs')})"] if blob.get("training_cost") else []),
             f"- step of this checkpoint: {blob.get('step')}; format version {blob.get('format_version')}, "
             f"glyph2vec {blob.get('glyph2vec_version')}; weights stored as fp16", "",
             "Validation during this checkpoint's run (fixed val sample; SSIM of the training field and of the "
             "exact field):", "",
             "| step | SSIM trained field | SSIM exact field | L1 exact | primitives in use |", "|---|---|---|---|---|"]
    for h in hist:
        lines.append(f"| {h['step']} | {h['ssim_trained']:.4f} | {h['ssim_exact']:.4f} | {h['l1_exact']:.4f} | "
                     f"{h.get('primitives_used', 'not logged')} |")
    if metrics:
        lines += ["", "## Measured on val by `make bench`", "",
                  f"- exact field SSIM {metrics['model_exact']['ssim']:.4f}, exported vectors SSIM "
                  f"{metrics['vector']['ssim']:.4f} ({metrics['glyphs']} glyphs); see BENCHMARKS.md"]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
