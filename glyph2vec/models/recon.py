"""The reconstruction model: glyph image -> curve parameters ``P`` (the paper's representation learning).

The model only *predicts parameters*; fields come from :mod:`glyph2vec.shapes.implicit` and
rendering, contouring and fitting live outside the ``nn.Module``.

Shapes: images (B, 1, 64, 64) with paper = 1, ink = 0; params (B, v, p, 6).
"""

from __future__ import annotations

import math

import torch
import torch.nn as nn

from ..shapes import implicit
from .base import TrainData, as_float, glyph_val_batch
from .blocks import LEAK, Encoder
#: Slope at the edge of the "distance" occupancy, per pixel of distance: a pixel's
#: coverage by a straight edge at distance r (pixels) from its centre has slope 1 at
#: r = 0, and sigmoid(4 r) has the same slope there.
DISTANCE_SLOPE = 4.0
from .config import ReconConfig


def init_params(cfg: ReconConfig) -> torch.Tensor:
    """Initial curves: primitive i is a hexagon of lines centred on a grid cell.

    With this start the occupancy is in its linear range near many boundaries,
    so neither the exact nor the relaxed field saturates. -> (v, p, 6)
    """
    n = math.ceil(math.sqrt(cfg.v))
    P = torch.zeros(cfg.v, cfg.p, implicit.N_FEATURES)
    for i in range(cfg.v):
        cx = (i % n - (n - 1) / 2) * cfg.init_spread
        cy = (i // n - (n - 1) / 2) * cfg.init_spread
        for j in range(cfg.p):
            a = 2 * math.pi * j / cfg.p
            nx, ny = math.cos(a), math.sin(a)
            # n . (x - c) - r <= 0 inside
            P[i, j, 3], P[i, j, 4] = nx, ny
            P[i, j, 5] = -(nx * cx + ny * cy) - cfg.init_radius
    return P


def tau_at(cfg, step: int) -> float:
    """Temperature of the smooth max/min at ``step`` of a run of ``cfg`` (a TrainConfig):
    geometric from tau_start to tau_end, then 0."""
    end = cfg.tau_until * cfg.steps
    if cfg.tau_start <= 0 or step >= end:
        return 0.0
    if cfg.tau_end <= 0:
        return cfg.tau_start
    return cfg.tau_start * (cfg.tau_end / cfg.tau_start) ** (step / end)


def sample_pixels(cfg, side: int, gen: torch.Generator, device) -> torch.Tensor | None:
    """``cfg.pixels`` flat pixel indices of a ``side`` x ``side`` target, shared by a batch (None: all)."""
    return torch.randperm(side * side, generator=gen)[:cfg.pixels].to(device) if cfg.pixels else None


class ReconModel(nn.Module):
    """Glyph image -> curve parameters (the paper's representation-learning model)."""

    kind = "recon"  # checkpoint tag
    Config = ReconConfig
    selection_metric = "ssim_exact"  # validation metric that picks the best checkpoint

    def __init__(self, cfg: ReconConfig):
        super().__init__()
        self.cfg = cfg
        self.encoder = Encoder(cfg.width, cfg.blocks, cfg.latent, cfg.canvas)
        n_out = cfg.v * cfg.p * implicit.N_FEATURES
        self.head = nn.Sequential(nn.LeakyReLU(LEAK), nn.Linear(cfg.latent, cfg.hidden), nn.LeakyReLU(LEAK),
                                  nn.Linear(cfg.hidden, n_out))  # M_param
        last = self.head[-1]
        with torch.no_grad():
            last.weight.mul_(cfg.head_gain)
            last.bias.copy_(init_params(cfg).reshape(-1))
        # relaxed-field coefficients (used only when cfg.field == "relaxed")
        self.sigma = nn.Parameter(torch.full((cfg.v, cfg.p), cfg.sigma_init))  # (v, p)
        self.weights = nn.Parameter(torch.full((cfg.v,), cfg.weight_init))  # (v,)

    def decode(self, z: torch.Tensor) -> torch.Tensor:
        """z (B, latent) -> params (B, v, p, 6)."""
        P = self.head(z).view(-1, self.cfg.v, self.cfg.p, implicit.N_FEATURES)
        return implicit.lines_only(P) if self.cfg.lines_only else P

    def forward(self, img: torch.Tensor) -> torch.Tensor:
        """img (B, 1, S, S) in [0, 1] -> params (B, v, p, 6)."""
        return self.decode(self.encoder(img))

    def occupancy(self, params: torch.Tensor, points: torch.Tensor, tau: float = 0.0,
                  pixel: float | None = None) -> torch.Tensor:
        """Training field as a pixel value (0 ink, 1 paper): (B, v, p, 6), (N, 2) -> (B, N).

        ``tau`` (field units) smooths the max/min of the "distance" field; 0 is the hard one.
        ``pixel``: the size of a pixel of the image compared against, in field units
        (default: a pixel of the input canvas)."""
        if self.cfg.field == "relaxed":
            return implicit.relaxed_field(params, points, self.sigma, self.weights)
        if self.cfg.field == "distance":
            pixel = pixel or 2.0 / self.cfg.canvas  # field units per pixel
            d = implicit.distance_field(params, points, tau) if tau > 0 else \
                implicit.active_distance_field(params, points)  # the same values, a cheaper backward
            return torch.sigmoid(DISTANCE_SLOPE / pixel * d)
        return torch.sigmoid(self.cfg.sharpness * implicit.exact_field(params, points))

    def aux_loss(self) -> torch.Tensor:
        if self.cfg.field == "relaxed":
            return implicit.weight_loss(self.weights)
        return torch.zeros(())

    def rec_loss(self, params: torch.Tensor, target: torch.Tensor, pixels: torch.Tensor | None = None,
                 tau: float = 0.0) -> torch.Tensor:
        """L_rec: L2 of the training field of params (B, v, p, 6) at the pixel centres of ``target``
        (B, 1, T, T) -- all of them, or the flat indices ``pixels`` (K,) shared by the batch."""
        side = target.shape[-1]
        pts = implicit.pixel_centres(side, side, device=target.device)  # (T*T, 2)
        values = target.flatten(1)  # (B, T*T)
        if pixels is not None:
            pts, values = pts[pixels], values[:, pixels]  # (K, 2), (B, K)
        return ((self.occupancy(params, pts, tau, 2.0 / side) - values) ** 2).mean()

    # ------------------------------------------------------------------ the training loop's interface

    def sample(self, data: TrainData, cfg, step: int, gen: torch.Generator, device) -> dict:
        idx = torch.randint(0, data.fonts * len(data.chars), (cfg.batch,), generator=gen)
        x = as_float(data.flat()[idx], device)  # (B, 1, S, S)
        target = x if data.targets is None else as_float(data.targets.flatten(0, 1)[idx], device)  # (B, 1, T, T)
        return {"x": x, "target": target, "pixels": sample_pixels(cfg, target.shape[-1], gen, device),
                "tau": tau_at(cfg, step), "lambda_w": cfg.lambda_w}

    def loss(self, batch: dict) -> dict:
        """The input's L_rec against the batch's target (the paper: the input itself), plus L_W for
        the relaxed field: {"loss", "rec"[, "w"]}."""
        rec = self.rec_loss(self(batch["x"]), batch["target"], batch.get("pixels"), batch.get("tau", 0.0))
        if self.cfg.field != "relaxed":
            return {"loss": rec, "rec": rec}
        w = self.aux_loss()
        return {"loss": rec + batch.get("lambda_w", 0.0) * w, "rec": rec, "w": w}

    def val_batch(self, data: TrainData, n: int, seed: int) -> dict:
        return glyph_val_batch(data, n, seed)

    def predict(self, batch: dict) -> dict:
        return self.reconstruct(as_float(batch["x"], batch["x"].device))

    @torch.no_grad()
    def primitive_share(self, x: torch.Tensor) -> torch.Tensor:
        """Share of the inside pixels that each primitive owns (is the min at), over a batch.

        x (B, 1, S, S) -> (v,), summing to 1 (or 0 if nothing is inside)."""
        pts = implicit.pixel_centres(x.shape[-2], x.shape[-1], device=x.device)
        prim = implicit.primitive_field(self(x), pts)  # (B, N, v)
        value, owner = prim.min(dim=-1)  # (B, N)
        owned = torch.bincount(owner[value <= 0], minlength=self.cfg.v).float()
        return owned / owned.sum().clamp(min=1.0)

    @torch.no_grad()
    def clone_primitives(self, targets, sources, jitter: float) -> None:
        """Make primitive ``targets[k]`` a copy of ``sources[k]`` (the M_param rows that
        produce it), its constant terms shifted by independent noise of std ``jitter``.

        The union of a primitive and its near-copies is the same shape, so nothing
        changes in the output; but each copy owns the part of the boundary where it is
        the outermost and gets the gradient there, so the copies can specialise (like
        splitting in densification). Revives primitives that no glyph uses."""
        last = self.head[-1]
        rows = self.cfg.p * implicit.N_FEATURES
        for t, s in zip(targets, sources):
            dst, src = slice(t * rows, (t + 1) * rows), slice(s * rows, (s + 1) * rows)
            last.weight[dst] = last.weight[src]
            last.bias[dst] = last.bias[src]
            const = last.bias[dst].view(self.cfg.p, implicit.N_FEATURES)[:, -1]  # the curves' "1" terms
            const += torch.randn_like(const) * jitter

    @torch.no_grad()
    def reconstruct(self, x: torch.Tensor) -> dict:
        """x (B, 1, S, S) -> rasters (B, S, S): the training field and the exact (exported) field."""
        size = x.shape[-1]
        P = self(x)
        pts = implicit.pixel_centres(size, size, device=x.device)
        return {"trained": self.occupancy(P, pts).view(-1, size, size), "exact": implicit.exact_raster(P, size)}
