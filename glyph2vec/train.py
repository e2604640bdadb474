"""Training loop for the reconstruction model (``glyph2vec train recon``).

Seeded, resumable (``last.pt`` holds the optimiser and the step), validates the
exact field's SSIM every ``val_every`` steps and keeps the best checkpoint.
Checkpoints carry both configs, so resuming rebuilds the same model.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import torch

from . import implicit
from .dataset import GlyphDataset
from .models import ReconConfig, ReconModel, load_checkpoint, save_checkpoint
from .raster import render_batch


@dataclass
class TrainConfig:
    steps: int = 20000  # optimisation steps
    batch: int = 32  # glyphs per step
    lr: float = 1e-4  # Adam learning rate (the paper's)
    lr_final: float = 1e-4  # learning rate at the last step (cosine from lr)
    lambda_w: float = 0.1  # weight of L_W (relaxed field only)
    seed: int = 0  # seeds torch and the batch sampler
    val_every: int = 500  # steps between validations
    val_glyphs: int = 1024  # validation glyphs (a fixed, seeded subset of val)
    log_every: int = 50  # steps between progress lines
    threads: int = 0  # torch threads on CPU (0: leave torch's default)


def pick_device(name: str = "auto") -> torch.device:
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    return torch.device(name)


def _glyph_tensor(ds: GlyphDataset) -> torch.Tensor:
    """(F*C, 1, S, S) uint8 view of the dataset (no copy)."""
    imgs = torch.from_numpy(ds.images)
    return imgs.view(-1, 1, ds.size, ds.size)


def ssim_batch(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per-image SSIM (scikit-image, data range 1): (N, H, W) x2 -> (N,)."""
    from skimage.metrics import structural_similarity

    return np.array([structural_similarity(x, y, data_range=1.0) for x, y in zip(a, b)])


@torch.no_grad()
def evaluate_model(model: ReconModel, glyphs: torch.Tensor, device, batch: int = 256) -> dict:
    """SSIM of the trained field and of the exact (exported) field against the input.

    glyphs: (N, 1, S, S) uint8. Returns mean SSIM and L1 (on [0, 1]) of both.
    """
    model.eval()
    size = glyphs.shape[-1]
    pts = implicit.pixel_centres(size, size, device=device)
    trained, exact, target = [], [], []
    for i in range(0, glyphs.shape[0], batch):
        x = glyphs[i:i + batch].to(device).float() / 255.0
        P = model(x)
        trained.append(model.occupancy(P, pts).view(-1, size, size).cpu())
        exact.append(render_batch(P, size).cpu())
        target.append(x[:, 0].cpu())
    t, tr, ex = (torch.cat(v).numpy() for v in (target, trained, exact))
    model.train()
    return {
        "ssim_trained": float(ssim_batch(tr, t).mean()),
        "ssim_exact": float(ssim_batch(ex, t).mean()),
        "l1_trained": float(np.abs(tr - t).mean()),
        "l1_exact": float(np.abs(ex - t).mean()),
    }


def train(model_cfg: ReconConfig, cfg: TrainConfig, train_ds: GlyphDataset, val_ds: GlyphDataset, out: Path,
          resume: bool = False, device: str = "auto", log: Callable[[str], None] = print) -> dict:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    dev = pick_device(device)
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    start, best, history = 0, -1.0, []
    if resume and (out / "last.pt").exists():
        model, blob = load_checkpoint(out / "last.pt", map_location="cpu")
        cfg = TrainConfig(**blob["train_config"])
        start, best, history = blob["step"], blob["best_ssim"], blob["history"]
        model_cfg = model.cfg
    else:
        torch.manual_seed(cfg.seed)
        model = ReconModel(model_cfg)
        blob = None
    model.to(dev).train()
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr, betas=(0.9, 0.999))
    if blob is not None:
        opt.load_state_dict(blob["optimizer"])
        torch.set_rng_state(blob["rng"])
    glyphs = _glyph_tensor(train_ds)
    gen = torch.Generator().manual_seed(cfg.seed)
    vg = _glyph_tensor(val_ds)
    val_idx = torch.randperm(vg.shape[0], generator=torch.Generator().manual_seed(1234))[:cfg.val_glyphs]
    val_glyphs = vg[val_idx]
    pts = implicit.pixel_centres(train_ds.size, train_ds.size, device=dev)  # (S*S, 2)
    gen.manual_seed(cfg.seed + start)
    t0, seen = time.time(), 0
    n_params = sum(p.numel() for p in model.parameters())
    log(f"model: {n_params / 1e6:.2f}M parameters, device {dev}, steps {start}->{cfg.steps}")

    def ckpt(path, step):
        save_checkpoint(path, model, {"train_config": asdict(cfg), "step": step, "best_ssim": best,
                                      "history": history, "optimizer": opt.state_dict(),
                                      "rng": torch.get_rng_state()})

    for step in range(start, cfg.steps):
        lr = cfg.lr_final + 0.5 * (cfg.lr - cfg.lr_final) * (1 + math.cos(math.pi * step / cfg.steps))
        for g in opt.param_groups:
            g["lr"] = lr
        idx = torch.randint(0, glyphs.shape[0], (cfg.batch,), generator=gen)
        x = glyphs[idx].to(dev).float() / 255.0  # (B, 1, S, S)
        P = model(x)
        pred = model.occupancy(P, pts)  # (B, S*S)
        rec = ((pred - x.view(cfg.batch, -1)) ** 2).mean()
        loss = rec + cfg.lambda_w * model.aux_loss()
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        seen += cfg.batch
        done = step + 1
        if done % cfg.log_every == 0 or done == cfg.steps:
            el = time.time() - t0
            rate = (done - start) / el
            eta = (cfg.steps - done) / max(rate, 1e-9)
            log(f"step {done}/{cfg.steps} loss {loss.item():.5f} rec {rec.item():.5f} lr {lr:.2e} "
                f"{seen / el:.0f} glyphs/s eta {eta / 60:.1f} min")
        if done % cfg.val_every == 0 or done == cfg.steps:
            m = evaluate_model(model, val_glyphs, dev)
            m.update(step=done, wall_s=round(time.time() - t0, 1))
            history.append(m)
            log("val " + json.dumps(m))
            if m["ssim_exact"] > best:
                best = m["ssim_exact"]
                ckpt(out / "best.pt", done)
            ckpt(out / "last.pt", done)
    return history[-1] if history else {}
