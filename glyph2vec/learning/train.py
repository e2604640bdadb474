"""The one training loop for every model kind (``glyph2vec train recon|vae|transfer|latent``).

Seeded, resumable (``last.pt`` holds the optimiser and the step), validates every
``val_every`` steps and keeps the best checkpoint by the model's ``selection_metric``.
Checkpoints carry both configs, so resuming rebuilds the same model. A model kind plugs
in through the small interface of :mod:`glyph2vec.models.base` (``sample``, ``loss``,
``val_batch``, ``predict``); nothing here knows what a model's loss is made of.

The same loop runs under ``torchrun`` (PyTorch DistributedDataParallel: gloo on the CPU, NCCL
on GPUs, one GPU per process): ``cfg.batch`` stays the global batch, every process draws the
same global batch and trains on its own equal share of its rows, gradients are averaged, and
rank 0 alone validates, logs and writes checkpoints. CPU seconds are summed over the
processes; GPU seconds are wall seconds times the processes on GPUs. BatchNorm statistics are
synchronised on GPUs (SyncBatchNorm); on the CPU (where PyTorch has no SyncBatchNorm) each
process normalises its own share, so a BatchNorm layer in training mode sees a smaller batch
than a single process would.
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Callable

import numpy as np
import torch

from .dataset import GlyphDataset, same_glyphs
from .metrics import ssim_batch
from ..models.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from ..models.base import TrainData, shard_batch
from ..models.recon import tau_at
from ..errors import DataMismatchError
from .config import TrainConfig


    #   its recorded CPU and wall seconds count toward the run's totals, like ``init``


#: A primitive is "in use" when it owns at least this share of the inside pixels.
PRIMITIVE_IN_USE = 0.01
#: Largest difference allowed between two processes' copies of a weight under torchrun (they
#: apply the same averaged gradients, so they should not differ at all).
WEIGHT_SPREAD_LIMIT = 1e-6
#: Seed of the fixed validation sample.
VAL_SEED = 1234


def training_cost_text(cost: dict) -> str:
    """One line from a checkpoint's ``training_cost`` record (all stages of its training)."""
    bound = "≤ " if cost.get("cpu_is_bound") else ""
    return (f"{len(cost['stages'])} training stages, {sum(s['steps'] for s in cost['stages'])} steps, "
            f"{cost['wall_s'] / 3600:.1f} h wall, {bound}{cost['cpu_s'] / 3600:.2f} CPU-hours in all")


def pick_device(name: str = "auto") -> torch.device:
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    return torch.device(name)


@dataclass(frozen=True)
class Distributed:
    """This process's place in a ``torchrun`` job (rank 0 of 1 without one)."""

    rank: int = 0
    world: int = 1
    local_rank: int = 0

    @property
    def main(self) -> bool:
        return self.rank == 0

    @classmethod
    def from_env(cls) -> "Distributed":
        world = int(os.environ.get("WORLD_SIZE", "1"))
        if world == 1:
            return cls()
        return cls(int(os.environ["RANK"]), world, int(os.environ.get("LOCAL_RANK", "0")))

    def start(self, device: torch.device) -> torch.device:
        """Join the process group; returns this process's device (its own GPU under NCCL)."""
        if self.world == 1:
            return device
        import torch.distributed as dist

        if device.type == "cuda":
            device = torch.device("cuda", self.local_rank)
            torch.cuda.set_device(device)
        if not dist.is_initialized():
            dist.init_process_group("nccl" if device.type == "cuda" else "gloo")
        return device

    def total(self, value: float) -> float:
        """The sum of ``value`` over the processes (a collective: every process must call it)."""
        if self.world == 1:
            return value
        import torch.distributed as dist

        t = torch.tensor([value], dtype=torch.float64)
        dist.all_reduce(t)
        return float(t.item())

    def spread(self, model) -> float:
        """The largest difference between any two processes' copies of a parameter (a collective)."""
        import torch.distributed as dist

        flat = torch.cat([p.detach().flatten().double().cpu() for p in model.parameters()])
        hi, lo = flat.clone(), flat.clone()
        dist.all_reduce(hi, op=dist.ReduceOp.MAX)
        dist.all_reduce(lo, op=dist.ReduceOp.MIN)
        return float((hi - lo).max()) if flat.numel() else 0.0

    def stop(self) -> None:
        if self.world > 1:
            import torch.distributed as dist

            if dist.is_initialized():
                # every process past its last collective before the group goes: a gloo group torn down while
                # the other process still talks to it aborts that process at exit ("terminate called without
                # an active exception", seen once in a few runs of tests/test_distributed.py)
                import gc

                gc.collect()  # the DDP wrapper's reducer (it holds the group's pending work) goes first
                dist.barrier()
                dist.destroy_process_group()


class _LossOf(torch.nn.Module):
    """``forward(batch) = model.loss(batch)``: what DistributedDataParallel wraps, so that the
    loop keeps calling the models' one ``loss`` interface."""

    def __init__(self, model):
        super().__init__()
        self.model = model

    def forward(self, batch):
        return self.model.loss(batch)


def _glyph_tensor(ds: GlyphDataset) -> torch.Tensor:
    """(F*C, 1, S, S) uint8 view of the dataset (no copy)."""
    imgs = torch.from_numpy(ds.images)
    return imgs.view(-1, 1, ds.size, ds.size)


@torch.no_grad()
def evaluate_model(model, val_batch: dict, device, batch: int = 256) -> dict:
    """SSIM and L1 (on [0, 1]) of each raster the model predicts for a validation batch
    (``model.val_batch``), against its ``"target"`` (N, S, S) uint8."""
    was_training = model.training
    model.eval()
    outs, n = {}, val_batch["target"].shape[0]
    for i in range(0, n, batch):
        part = {k: v[i:i + batch].to(device) for k, v in val_batch.items() if k != "target"}
        for k, v in model.predict(part).items():
            outs.setdefault(k, []).append(v.cpu())
    t = val_batch["target"].float().numpy() / 255.0
    metrics = {}
    for k, v in outs.items():
        r = torch.cat(v).numpy()
        metrics[f"ssim_{k}"] = float(ssim_batch(r, t).mean())
        metrics[f"l1_{k}"] = float(np.abs(r - t).mean())
    if hasattr(model, "primitive_share") and "x" in val_batch:  # primitives owning >= 1% of the inside pixels
        x = val_batch["x"][:batch].to(device).float() / 255.0
        metrics["primitives_used"] = int((model.primitive_share(x) >= PRIMITIVE_IN_USE).sum())
    model.train(was_training)
    return metrics


def start_from(model, path: Path) -> dict:
    """Load the weights of the checkpoint ``path`` into ``model`` (same kind and architecture).

    Returns the last row of that checkpoint's validation history ({} when it has none): its
    ``wall_total_s`` / ``cpu_total_s`` are what those weights cost so far."""
    other, blob = load_checkpoint(path, type(model))
    mine, theirs = model.state_dict(), other.state_dict()
    # (an empty buffer, e.g. the latent model's bank, takes the checkpoint's size)
    wrong = [k for k in mine if k not in theirs or (theirs[k].shape != mine[k].shape and mine[k].numel() > 0)]
    if wrong or len(theirs) != len(mine):
        raise CheckpointError(f"{path}: a different architecture ({len(wrong)} tensors do not match this model's)")
    model.load_state_dict({k: v.float() for k, v in theirs.items()})
    return (blob.get("history") or [{}])[-1]


def revive_primitives(model, glyphs: torch.Tensor, cfg: TrainConfig, log: Callable[[str], None]) -> None:
    """Make the primitives that own less than ``cfg.revive_below`` of the ink of 512 training
    glyphs copies of the used ones (round robin, most used first). glyphs: (N, 1, S, S) uint8."""
    probe = glyphs[torch.randperm(glyphs.shape[0], generator=torch.Generator().manual_seed(cfg.seed))[:512]]
    share = model.primitive_share(probe.float() / 255.0)
    dead = [i for i, s in enumerate(share.tolist()) if s < cfg.revive_below]
    live = [i for i in share.argsort(descending=True).tolist() if i not in dead]
    sources = [live[k % len(live)] for k in range(len(dead))] if live else []
    model.clone_primitives(dead[:len(sources)], sources, cfg.revive_jitter)
    log(f"primitive shares {[round(s, 3) for s in share.tolist()]}; {dict(zip(dead, sources))} (unused: copy of)")


def _tensor_data(ds: GlyphDataset, target_ds: GlyphDataset | None = None) -> TrainData:
    """A dataset as (F, C, 1, S, S) uint8 tensors sharing the arrays' memory (no copy)."""
    def view(d):
        return torch.from_numpy(d.images).unsqueeze(2)
    return TrainData(view(ds), ds.chars, ds.paths, view(target_ds) if target_ds is not None else None)


def train(model_cfg, cfg: TrainConfig, train_ds: GlyphDataset, val_ds: GlyphDataset, out: Path,
          resume: bool = False, device: str = "auto", log: Callable[[str], None] = print,
          steps: int | None = None, threads: int | None = None, target_ds: GlyphDataset | None = None) -> dict:
    """Train a model of ``model_cfg`` (ReconConfig, VAEConfig or TransferConfig); return the last
    validation metrics.

    ``target_ds``: the training fonts rendered at a higher resolution; the loss then compares
    the field with those pixels (the input is still ``train_ds``). Its size must match the
    stored ``target_size`` of a resumed run.

    With ``resume`` the configs stored in ``out/last.pt`` win, except ``steps`` when given
    (the cosine schedule then follows the new length) and ``threads``.
    """
    if target_ds is not None and not same_glyphs(target_ds, train_ds):
        raise DataMismatchError("the target dataset must hold the same fonts and chars as the training data")
    out = Path(out)
    job = Distributed.from_env()
    dev = job.start(pick_device(device))
    if not job.main:
        log = _quiet
    if job.main:
        out.mkdir(parents=True, exist_ok=True)
    try:
        return _train(model_cfg, cfg, train_ds, val_ds, out, resume, dev, log, steps, threads, target_ds, job)
    finally:
        job.stop()


def _quiet(_msg: str) -> None:
    pass


def _train(model_cfg, cfg, train_ds, val_ds, out, resume, dev, log, steps, threads, target_ds, job) -> dict:
    cls = model_class(model_cfg)
    start, best, history, blob, before = 0, -1.0, [], None, {}
    if resume and (out / "last.pt").exists():
        model, blob = load_checkpoint(out / "last.pt", cls)
        cfg = TrainConfig(**blob["train_config"])
        start, best, history = blob["step"], blob["best_ssim"], blob["history"]
    else:
        torch.manual_seed(cfg.seed)
        model = cls(model_cfg)
        if cfg.warm_start:
            before = model.warm_start(Path(cfg.warm_start), load_checkpoint)
            log(f"encoder and M_param from {cfg.warm_start} ({before.get('cpu_total_s', 0.0):.0f} CPU-s so far)")
        if cfg.init:
            before = start_from(model, Path(cfg.init))
            log(f"weights from {cfg.init} ({before.get('cpu_total_s', 0.0):.0f} CPU-s so far)")
        if cfg.revive_below > 0:
            revive_primitives(model, _glyph_tensor(train_ds), cfg, log)
    if steps is not None:
        cfg = replace(cfg, steps=steps)
    if threads is not None:
        cfg = replace(cfg, threads=threads)
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    if target_ds is not None and blob is None:
        cfg = replace(cfg, target_size=target_ds.size)
    if cfg.target_size != (target_ds.size if target_ds is not None else 0):
        raise DataMismatchError(f"this run trains against {cfg.target_size or train_ds.size}-pixel targets; "
                         f"give a target dataset of that size")
    if cfg.batch % job.world:
        raise DataMismatchError(f"the batch ({cfg.batch}) does not split into {job.world} equal parts (one per process)")
    data = _tensor_data(train_ds, target_ds)
    t0, c0 = time.time(), time.process_time()  # a model's preparation (e.g. encoding codes) counts too
    if hasattr(model, "prepare"):
        model.prepare(data, log)
    model.to(dev).train()
    step_loss = model.loss
    if job.world > 1:
        from torch.nn.parallel import DistributedDataParallel

        if dev.type == "cuda":
            model = torch.nn.SyncBatchNorm.convert_sync_batchnorm(model)
        # rank 0's weights (and buffers, at every step) reach every process; some parameters serve
        # one field only (the relaxed field's sigma and weights) or are frozen: unused ones are allowed
        step_loss = DistributedDataParallel(_LossOf(model), device_ids=[dev.index] if dev.type == "cuda" else None,
                                            find_unused_parameters=True)
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr, betas=(0.9, 0.999))
    if blob is not None:
        opt.load_state_dict(blob["optimizer"])
        torch.set_rng_state(blob["rng"])
    val_batch = model.val_batch(_tensor_data(val_ds), cfg.val_glyphs, VAL_SEED)
    gen = torch.Generator().manual_seed(cfg.seed + start)
    seen, t_steps = 0, time.time()
    # wall and CPU seconds accumulate over resumed segments
    # (and, for a fine-tuning run, start from what its initial weights cost)
    last = history[-1] if history else before
    wall0 = last.get("wall_total_s", last.get("wall_s", 0.0))
    cpu0 = last.get("cpu_total_s", 0.0)
    # the CPU seconds of the weights this run started from (a warm start, --init): the rest is its own
    inherited = (history[-1] if history else before).get("inherited_cpu_s", before.get("cpu_total_s", 0.0))
    gpu0 = last.get("gpu_total_s", 0.0)
    n_params = sum(p.numel() for p in model.parameters())
    log(f"{model.kind} model: {n_params / 1e6:.2f}M parameters, device {dev}"
        + (f" x {job.world} processes" if job.world > 1 else "") + f", steps {start}->{cfg.steps}")

    def ckpt(path, step):
        save_checkpoint(path, model, {"train_config": asdict(cfg), "step": step, "best_ssim": best,
                                      "history": history, "optimizer": opt.state_dict(),
                                      "rng": torch.get_rng_state()})

    for step in range(start, cfg.steps):
        lr = cfg.lr_final + 0.5 * (cfg.lr - cfg.lr_final) * (1 + math.cos(math.pi * step / cfg.steps))
        for g in opt.param_groups:
            g["lr"] = lr
        # every process draws the same global batch (same generator) and trains on its share
        terms = step_loss(shard_batch(model.sample(data, cfg, step, gen, dev), job.rank, job.world))
        opt.zero_grad(set_to_none=True)
        terms["loss"].backward()
        opt.step()
        seen += cfg.batch
        done = step + 1
        if done % cfg.log_every == 0 or done == cfg.steps:
            el = time.time() - t_steps
            eta = (cfg.steps - done) * el / (done - start)
            named = " ".join(f"{k} {float(v.detach()):.5f}" for k, v in terms.items())
            log(f"step {done}/{cfg.steps} {named} lr {lr:.2e} tau {tau_at(cfg, step):.4f} "
                f"{seen / el:.0f} glyphs/s eta {eta / 60:.1f} min")
        if done % cfg.val_every == 0 or done == cfg.steps:
            cpu = job.total(time.process_time() - c0)  # all processes' CPU seconds (a collective)
            if job.world > 1:
                spread = job.spread(model)
                log(f"weights agree across {job.world} processes: max difference {spread:.3g}")
                if spread > WEIGHT_SPREAD_LIMIT:
                    raise RuntimeError(f"the processes' weights diverged (max difference {spread:.3g})")
            if not job.main:
                continue
            m = evaluate_model(model, val_batch, dev)
            m.update(step=done, wall_s=round(time.time() - t0, 1),
                     wall_total_s=round(wall0 + time.time() - t0, 1),
                     cpu_total_s=round(cpu0 + cpu, 1), inherited_cpu_s=round(inherited, 1))
            if dev.type == "cuda":
                m["gpu_total_s"] = round(gpu0 + job.world * (time.time() - t0), 1)
            history.append(m)
            log("val " + json.dumps(m))
            if m[model.selection_metric] > best:
                best = m[model.selection_metric]
                ckpt(out / "best.pt", done)
            ckpt(out / "last.pt", done)
    return history[-1] if history else {}


def model_class(model_cfg):
    """The model class a config builds (each model module defines its ``Config``)."""
    from ..models.vae import VAE
    from ..models.latent import LatentTransferModel
    from ..models.recon import ReconModel
    from ..models.transfer import TransferModel

    for cls in (ReconModel, VAE, TransferModel, LatentTransferModel):
        if isinstance(model_cfg, cls.Config):
            return cls
    raise TypeError(f"not a model config: {type(model_cfg).__name__}")


def latent_config(base: Path, chars: str, **fields):
    """The latent transfer model's config on a base checkpoint (its E_I and M_param, frozen): the base's
    reconstruction config, the data's characters, references drawn from its capitals (where it has
    any), and ``fields`` (neighbours, width, ...)."""
    from ..models.checkpoint import read_blob
    from ..models.config import LatentTransferConfig, ReconConfig

    cfg = read_blob(base).get("config") or {}
    recon = ReconConfig(**cfg["recon"]) if "recon" in cfg else ReconConfig(**cfg)
    refs = "".join(c for c in chars if c.isupper()) or chars
    read = (cfg.get("classifier_chars") or cfg.get("chars") or chars) if "recon" in cfg else chars
    return LatentTransferConfig(recon=recon, chars=chars, ref_chars=refs,
                                classifier_chars="" if read == chars else read, **fields)
