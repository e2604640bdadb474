"""Networks that predict curve parameters ``P`` from glyph images.

The models only *predict parameters*; fields come from :mod:`glyph2vec.implicit`
and rendering, contouring and fitting live outside the ``nn.Module``.

Shapes: images (B, 1, 64, 64) with paper = 1, ink = 0; params (B, v, p, 6).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

import torch
import torch.nn as nn
import torch.nn.functional as F

from . import implicit

CHECKPOINT_FORMAT_VERSION = 1
#: Training fields: the exact min/max through a sigmoid, the same as an approximate
#: distance in pixels through a sigmoid, and the paper's relaxed sum.
FIELDS = ("exact", "distance", "relaxed")
#: Slope at the edge of the "distance" occupancy, per pixel of distance: a pixel's
#: coverage by a straight edge at distance r (pixels) from its centre has slope 1 at
#: r = 0, and sigmoid(4 r) has the same slope there.
DISTANCE_SLOPE = 4.0


@dataclass
class ReconConfig:
    v: int = 16  # primitives per glyph
    p: int = 6  # curves per primitive
    canvas: int = 64  # input image side in pixels
    width: int = 32  # channels of the first ResNet stage (the paper's ResNet-18: 64)
    blocks: tuple = (2, 2, 2, 2)  # residual blocks per stage (ResNet-18: 2, 2, 2, 2)
    latent: int = 256  # size of z
    hidden: int = 256  # width of the two M_param layers
    field: str = "exact"  # training field, one of FIELDS: "exact" = sigmoid(sharpness * min/max),
    #   "distance" = sigmoid(DISTANCE_SLOPE * distance in pixels), "relaxed" = the paper's SDF+
    sharpness: float = 20.0  # occupancy = sigmoid(sharpness * SDF) in the exact field
    lines_only: bool = False  # zero quadratic coefficients ("w/o curves" ablation)
    init_radius: float = 0.22  # initial primitives: hexagons of this radius on a grid
    init_spread: float = 0.5  # spacing of that grid, in field units
    head_gain: float = 0.05  # scale of the last layer's initial weights around the init bias
    # Relaxed field start: with the paper's sigma ~ 10 and W = 1 the clamp saturates everywhere
    # (measured: 0% of the canvas in (0.02, 0.98)); these values put ~40% in the linear range.
    sigma_init: float = 0.7  # initial sigma_ij of the relaxed field
    weight_init: float = 0.2  # initial W_i of the relaxed field (L_W pulls it towards 1)

    def __post_init__(self):
        self.blocks = tuple(self.blocks)
        if self.field not in FIELDS:
            raise ValueError(f"field must be one of {', '.join(FIELDS)}, got {self.field!r}")


class BasicBlock(nn.Module):
    def __init__(self, cin: int, cout: int, stride: int):
        super().__init__()
        self.conv1 = nn.Conv2d(cin, cout, 3, stride, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(cout)
        self.conv2 = nn.Conv2d(cout, cout, 3, 1, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(cout)
        self.skip = None
        if stride != 1 or cin != cout:
            self.skip = nn.Sequential(nn.Conv2d(cin, cout, 1, stride, bias=False), nn.BatchNorm2d(cout))

    def forward(self, x):
        y = F.leaky_relu(self.bn1(self.conv1(x)), 0.2)
        y = self.bn2(self.conv2(y))
        return F.leaky_relu(y + (x if self.skip is None else self.skip(x)), 0.2)


class Encoder(nn.Module):
    """ResNet-style image encoder E_I: (B, 1, S, S) -> z (B, latent)."""

    def __init__(self, width: int, blocks: tuple, latent: int, canvas: int):
        super().__init__()
        self.stem = nn.Sequential(nn.Conv2d(1, width, 3, 2, 1, bias=False), nn.BatchNorm2d(width),
                                  nn.LeakyReLU(0.2))  # S -> S/2
        layers, cin = [], width
        for i, n in enumerate(blocks):
            cout = width * 2 ** i
            for k in range(n):
                layers.append(BasicBlock(cin, cout, 2 if (k == 0 and i > 0) else 1))
                cin = cout
        self.stages = nn.Sequential(*layers)
        side = canvas // 2 // 2 ** (len(blocks) - 1)
        self.fc = nn.Linear(cin * side * side, latent)  # keeps where things are

    def forward(self, img):
        x = self.stages(self.stem(img * 2.0 - 1.0))  # (B, C, side, side)
        return self.fc(x.flatten(1))  # (B, latent)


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


class ReconModel(nn.Module):
    """Glyph image -> curve parameters (the paper's representation-learning model)."""

    selection_metric = "ssim_exact"  # validation metric that picks the best checkpoint

    def __init__(self, cfg: ReconConfig):
        super().__init__()
        self.cfg = cfg
        self.encoder = Encoder(cfg.width, cfg.blocks, cfg.latent, cfg.canvas)
        n_out = cfg.v * cfg.p * implicit.N_FEATURES
        self.head = nn.Sequential(nn.LeakyReLU(0.2), nn.Linear(cfg.latent, cfg.hidden), nn.LeakyReLU(0.2),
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
            return torch.sigmoid(DISTANCE_SLOPE / pixel * implicit.distance_field(params, points, tau))
        return torch.sigmoid(self.cfg.sharpness * implicit.exact_field(params, points))

    def aux_loss(self) -> torch.Tensor:
        if self.cfg.field == "relaxed":
            return implicit.weight_loss(self.weights)
        return torch.zeros(())

    def loss(self, x: torch.Tensor, lambda_w: float, tau: float = 0.0, pixels: torch.Tensor | None = None,
             target: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        """x (B, 1, S, S) -> (total loss, L_rec): L2 of the training field at the pixel centres
        of ``target`` (B, 1, T, T), by default x itself (the paper), for example the same glyphs
        rendered at a higher T; all pixels or the flat indices ``pixels`` (K,) shared by the batch."""
        target = x if target is None else target
        side = target.shape[-1]
        pts = implicit.pixel_centres(side, side, device=x.device)  # (T*T, 2)
        values = target.flatten(1)  # (B, T*T)
        if pixels is not None:
            pts, values = pts[pixels], values[:, pixels]  # (K, 2), (B, K)
        rec = ((self.occupancy(self(x), pts, tau, 2.0 / side) - values) ** 2).mean()
        return rec + lambda_w * self.aux_loss(), rec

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


@dataclass
class VAEConfig:
    canvas: int = 64  # image side in pixels
    width: int = 32  # channels of the first encoder stage; the decoder mirrors it
    blocks: tuple = (1, 1, 1, 1)  # residual blocks per encoder stage
    latent: int = 256  # size of z
    beta: float = 1e-3  # weight of the KL term against the per-pixel L2

    def __post_init__(self):
        self.blocks = tuple(self.blocks)


class VAE(nn.Module):
    """The paper's pixel baseline: a convolutional VAE, (B, 1, S, S) -> (B, 1, S, S)."""

    selection_metric = "ssim_pixels"

    def __init__(self, cfg: VAEConfig):
        super().__init__()
        self.cfg = cfg
        self.encoder = Encoder(cfg.width, cfg.blocks, 2 * cfg.latent, cfg.canvas)  # -> (mu, logvar)
        self.side = cfg.canvas // 2 ** len(cfg.blocks)  # 4 for 64 and four stages
        c = cfg.width * 2 ** (len(cfg.blocks) - 1)
        self.fc = nn.Linear(cfg.latent, c * self.side * self.side)
        ups = []
        for _ in range(len(cfg.blocks)):
            ups += [nn.ConvTranspose2d(c, max(c // 2, 8), 4, 2, 1), nn.BatchNorm2d(max(c // 2, 8)), nn.LeakyReLU(0.2)]
            c = max(c // 2, 8)
        self.up = nn.Sequential(*ups, nn.Conv2d(c, 1, 3, 1, 1))

    def encode(self, x):
        mu, logvar = self.encoder(x).chunk(2, dim=1)  # (B, latent) each
        return mu, logvar.clamp(-10, 10)

    def decode(self, z):
        h = self.fc(z).view(z.shape[0], -1, self.side, self.side)
        return torch.sigmoid(self.up(h))  # (B, 1, S, S), paper = 1

    def forward(self, x):
        return self.decode(self.encode(x)[0])

    def loss(self, x: torch.Tensor, lambda_w: float = 0.0, tau: float = 0.0, pixels: torch.Tensor | None = None,
             target: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        if target is not None:
            raise ValueError("the VAE reconstructs its input only (no separate target)")
        mu, logvar = self.encode(x)
        z = mu + torch.randn_like(mu) * (0.5 * logvar).exp()
        rec = ((self.decode(z) - x) ** 2).mean()
        kl = -0.5 * (1 + logvar - mu ** 2 - logvar.exp()).sum(1).mean() / x[0].numel()
        return rec + self.cfg.beta * kl, rec

    @torch.no_grad()
    def reconstruct(self, x: torch.Tensor) -> dict:
        return {"pixels": self(x)[:, 0]}


#: Checkpoint kinds and the classes that rebuild them.
KINDS = {"recon": (ReconConfig, ReconModel), "vae": (VAEConfig, VAE)}


def kind_of(model: nn.Module) -> str:
    return next(k for k, (_, cls) in KINDS.items() if isinstance(model, cls))


def save_checkpoint(path, model: nn.Module, extra: dict, half: bool = False) -> None:
    """Versioned checkpoint: plain dicts and tensors only (loads with weights_only=True)."""
    import os

    from . import __version__

    state = {k: (v.half() if half and v.is_floating_point() else v).cpu() for k, v in model.state_dict().items()}
    blob = {"format_version": CHECKPOINT_FORMAT_VERSION, "glyph2vec_version": __version__, "kind": kind_of(model),
            "config": asdict(model.cfg), "state_dict": state, **extra}
    tmp = f"{path}.tmp"
    torch.save(blob, tmp)
    os.replace(tmp, path)


class CheckpointError(Exception):
    pass


def load_checkpoint(path, map_location="cpu", kind: str = "recon") -> tuple[nn.Module, dict]:
    """Load a checkpoint of the given kind with ``torch.load(weights_only=True)``."""
    try:
        blob = torch.load(path, map_location=map_location, weights_only=True)
    except FileNotFoundError:
        raise CheckpointError(f"{path}: no such checkpoint") from None
    except Exception as exc:  # noqa: BLE001 - torch raises many kinds for a bad file
        raise CheckpointError(f"{path}: not a loadable checkpoint ({type(exc).__name__})") from None
    if not isinstance(blob, dict) or blob.get("kind") != kind:
        raise CheckpointError(f"{path}: not a glyph2vec {kind} checkpoint")
    if blob.get("format_version") != CHECKPOINT_FORMAT_VERSION:
        raise CheckpointError(f"{path}: checkpoint format {blob.get('format_version')}, "
                              f"expected {CHECKPOINT_FORMAT_VERSION}")
    config_cls, model_cls = KINDS[kind]
    model = model_cls(config_cls(**blob["config"]))
    model.load_state_dict({k: v.float() for k, v in blob["state_dict"].items()})
    model.eval()
    return model, blob


def slim_checkpoint(src, dst, kind: str = "recon") -> dict:
    """Copy a training checkpoint for shipping: fp16 weights, configs, step and history (and a
    ``training_cost`` record of all stages, where one was attached); no optimiser."""
    model, blob = load_checkpoint(src, kind=kind)
    keep = {k: blob[k] for k in ("train_config", "step", "best_ssim", "history", "training_cost") if k in blob}
    save_checkpoint(dst, model, keep, half=True)
    return keep
