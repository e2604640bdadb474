"""The one-shot style-transfer table and the transfer model card."""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def bench_transfer(lines: list[str], transfer_ckpt: Path, recon_ckpt: Path, n_fonts: int = 30) -> None:
    from glyph2vec.learning.dataset import load_dataset
    from glyph2vec.learning.evaluate import evaluate_transfer
    from glyph2vec.models.inference import TRANSFER_KINDS
    from glyph2vec.models.recon import ReconModel
    from glyph2vec.models.checkpoint import load_checkpoint

    lines += ["## One-shot style transfer", ""]
    if not transfer_ckpt.exists():
        lines += [f"Skipped: {transfer_ckpt} not found.", ""]
        return
    model, blob = load_checkpoint(transfer_ckpt, TRANSFER_KINDS)
    n = len(model.cfg.chars)  # the datasets of the model's characters: data/val94.npz for A-Z a-z 0-9 and ASCII's
    val_n, train_n = Path(f"data/val{n}.npz"), Path(f"data/train{n}.npz")
    if not val_n.exists():
        lines += [f"Skipped: {val_n} not found (`glyph2vec dataset build ../shared/fonts/val --chars "
                  f"{'ascii' if n == 94 else 'alnum'} -o {val_n}`).", ""]
        return
    recon = load_checkpoint(recon_ckpt, ReconModel)[0]
    t = time.time()
    steps = (0,) if hasattr(model, "bank") else (0, 20, 80)  # the latent model has no style vector to refine
    r = evaluate_transfer(model, load_dataset(val_n), load_dataset(train_n) if train_n.exists() else None, recon,
                          n_fonts, steps, vector_fonts=10)
    lines += [f"`glyph2vec evaluate transfer --data {val_n} --train {train_n} --fonts {n_fonts} "
              f"--refine {','.join(map(str, steps))}` ({time.time() - t:.0f} s): {r['fonts']} val fonts, one seeded capital each as the "
              f"only reference (letters {r['reference_letters']}), every character generated; SSIM (data range 1) "
              f"and L1 on 0–255 of 64×64 rasters against the true glyphs. Checkpoint step {blob.get('step')}.", "",
              f"| row | SSIM A–Z | L1 A–Z | SSIM all {n} | L1 all {n} |", "|---|---|---|---|---|"]
    for name, row in r["rows"].items():
        extra = f" (first {row['fonts']} fonts)" if "fonts" in row else ""
        lines.append(f"| {name}{extra} | {row['upper']['ssim']:.4f} | {row['upper']['l1_255']:.2f} | "
                     f"{row['all']['ssim']:.4f} | {row['all']['l1_255']:.2f} |")
    secs = {k: v["s_per_font"] for k, v in r["rows"].items() if "s_per_font" in v}
    lines += ["", "Seconds per font (all characters, one thread): " +
              ", ".join(f"{k} {v:.2f}" for k, v in secs.items()), ""]
    # the whole process, as a user runs it
    ref = Path("examples/abeezee/R.png")
    t = time.time()
    subprocess.run([sys.executable, "-c", "import torch"])
    torch_s = time.time() - t
    with tempfile.TemporaryDirectory() as d:
        for chars, label in (("upper", "26 glyphs"), (None, f"{n} glyphs")):
            cmd = [sys.executable, "-m", "glyph2vec.cli", "-v", "style-transfer", str(ref), "-o", str(Path(d) / "f.ttf"),
                   "--checkpoint", str(transfer_ckpt), "--force"] + (["--chars", chars] if chars else [])
            t = time.time()
            p = subprocess.run(cmd, capture_output=True, text=True)
            wall = time.time() - t
            tail = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""
            lines.append(f"- `glyph2vec style-transfer {ref} -o font.ttf{' --chars ' + chars if chars else ''}`: "
                         f"{label} in **{wall:.1f} s** wall including start-up, {wall / torch_s:.2f}× "
                         f"`python -c 'import torch'` ({torch_s:.2f} s in the same run) "
                         f"({tail.split(' in ', 1)[-1]})")
    lines.append("")


def _set_name(chars: str) -> str:
    from glyph2vec.charsets import CHAR_SETS

    return next((name for name, held in CHAR_SETS.items() if held == chars), f"'{chars}'")


def _bank_size() -> int:
    from glyph2vec.models.inference import bank_fonts

    return len(bank_fonts() or [])


def _chars_count() -> int:
    from glyph2vec.models.checkpoint import read_blob
    from glyph2vec.models.inference import default_transfer_checkpoint

    return len(read_blob(default_transfer_checkpoint())["config"]["chars"])


def _val_size(n: int) -> str:
    """The val faces with all ``n`` characters (data/val{n}.npz, as the bench builds it)."""
    import numpy as np

    path = Path(f"data/val{n}.npz")
    if not path.exists():
        return "?"
    with np.load(path, allow_pickle=False) as z:
        return str(len(z["paths"])) if "paths" in z else "?"


def write_transfer_card(path: Path, ckpt: Path) -> None:
    """The transfer checkpoint's card, from its own record (config, training config, history, cost)."""
    from glyph2vec.models.inference import TRANSFER_KINDS
    from glyph2vec.models.checkpoint import load_checkpoint

    _, blob = load_checkpoint(ckpt, TRANSFER_KINDS)
    cfg, tcfg, hist = blob["config"], blob.get("train_config", {}), blob.get("history", [])
    last = hist[-1] if hist else {}
    latent = blob.get("kind") == "latent_transfer"
    what = ("retrieval of training fonts by the reference's code and a learned correction in the reconstruction "
            "model's latent space (`glyph2vec/models/latent.py`)" if latent else
            "the paper's disentangled encoder and auxiliary character classifier")
    lines = ["# Model card: `transfer.pt`", "",
             f"One-shot style-transfer model of glyph2vec ({what}): one glyph image (or a few of one font) → "
             "curve parameters of every character of its set in the same style. "
             "Regenerated by `python tools/model_cards.py` from the checkpoint's stored record; training notes: "
             "[docs/TRAINING_NOTES.md](../../docs/TRAINING_NOTES.md).", "",
             "## Data", "",
             f"- trained on `../shared/fonts/train`: {_bank_size()} faces with all {len(cfg['chars'])} characters "
             f"(`{cfg['chars']}`), 64×64 (`glyph2vec dataset build ../shared/fonts/train --chars "
             f"{_set_name(cfg['chars'])}`)",
             (f"- the bank: every training glyph's code, {cfg['bank_dims']} principal components, int8, kept in the "
              "checkpoint; while training, a font's neighbours never come from its own family "
              "(`family_key` of `../shared/fonts/manifest.tsv`)" if latent else
              f"- content references: the glyphs of `{cfg['content_font']}` (OFL), kept in the checkpoint"),
             f"- selected on `../shared/fonts/val` ({_val_size(len(cfg['chars']))} faces with all of them): exact-field SSIM of "
             f"{tcfg.get('val_glyphs', '?')} seeded (font, reference letter, target letter) triplets", "",
             "## Model and training", "",
             f"- config: `{json.dumps(cfg)}`",
             f"- training: `{json.dumps(tcfg)}`",
             f"- E_I and M_param: warm-started from `{tcfg.get('warm_start')}` "
             + ("and kept frozen (training in its latent space)" if cfg.get("frozen_base") or latent
                else "and trained") + ("; the character classifier C copied from it" if latent else ""),
             f"- step {blob.get('step')}; wall {last.get('wall_total_s', 0) / 3600:.2f} h and "
             f"{last.get('cpu_total_s', 0) / 3600:.2f} CPU-hours in all (the reconstruction weights it starts "
             "from included), 2-core CPU machine"
             + (f"; this model's own training (the bank's codes included): "
                f"{(last.get('cpu_total_s', 0) - last.get('inherited_cpu_s', 0)) / 3600:.2f} CPU-hours"
                if "inherited_cpu_s" in last else ""), "",
             "| step | SSIM (exact field, one-shot triplets) | L1 |", "|---|---|---|"]
    for h in hist:
        lines.append(f"| {h['step']} | {h['ssim_exact']:.4f} | {h['l1_exact']:.4f} |")
    lines += ["", "The one-shot table (every row on the same fonts and references) is in BENCHMARKS.md."]
    if latent:
        lines += bank_section()
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def bank_section() -> list[str]:
    """What the shipped bank holds, by license (glyph2vec/weights/transfer_bank.tsv)."""
    from collections import Counter

    from glyph2vec.models.inference import bank_fonts

    rows = bank_fonts() or []
    if not rows:
        return []
    licenses = Counter(r["license"] for r in rows)
    families = len({r["family"] for r in rows})
    lines = ["", "## What the bank holds, and what a generated font leans on", "",
             f"The bank holds the codes of all {_chars_count()} characters of {len(rows)} training fonts ({families} families), "
             "font by font in `glyph2vec/weights/transfer_bank.tsv` (file, family, style and the license the corpus "
             "manifest gives). A one-shot font starts from the mean of its K = 4 nearest bank fonts (kNN + offset), "
             "which the learned correction then moves: every `style-transfer` run names those 4 fonts, their "
             "families and licenses, on one line (and in `--json`). A designer who sells a font made here should "
             "check that it does not lean on a font whose license forbids that.", "",
             "| license (manifest) | fonts |", "|---|---|"]
    bar = "|"
    lines += [f"| {lic.replace(bar, ' or ')} | {n} |" for lic, n in licenses.most_common()]
    return lines
