"""The paper's pixel baseline: a convolutional VAE, (B, 1, S, S) -> (B, 1, S, S)."""

from __future__ import annotations


import torch
import torch.nn as nn

from .base import TrainData, as_float, glyph_val_batch
from .blocks import LEAK, Encoder
from ..errors import DataMismatchError
from .config import VAEConfig

#: Clamp of the predicted log-variance (keeps exp() finite early in training).
LOGVAR_CLAMP = 10.0


class VAE(nn.Module):
    kind = "vae"
    Config = VAEConfig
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
            ups += [nn.ConvTranspose2d(c, max(c // 2, 8), 4, 2, 1), nn.BatchNorm2d(max(c // 2, 8)), nn.LeakyReLU(LEAK)]
            c = max(c // 2, 8)
        self.up = nn.Sequential(*ups, nn.Conv2d(c, 1, 3, 1, 1))

    def encode(self, x):
        mu, logvar = self.encoder(x).chunk(2, dim=1)  # (B, latent) each
        return mu, logvar.clamp(-LOGVAR_CLAMP, LOGVAR_CLAMP)

    def decode(self, z):
        h = self.fc(z).view(z.shape[0], -1, self.side, self.side)
        return torch.sigmoid(self.up(h))  # (B, 1, S, S), paper = 1

    def forward(self, x):
        return self.decode(self.encode(x)[0])

    def sample(self, data: TrainData, cfg, step: int, gen: torch.Generator, device) -> dict:
        if data.targets is not None:
            raise DataMismatchError("the VAE reconstructs its input only (no separate target)")
        idx = torch.randint(0, data.fonts * len(data.chars), (cfg.batch,), generator=gen)
        return {"x": as_float(data.flat()[idx], device)}

    def loss(self, batch: dict) -> dict:
        x = batch["x"]
        mu, logvar = self.encode(x)
        z = mu + torch.randn_like(mu) * (0.5 * logvar).exp()
        rec = ((self.decode(z) - x) ** 2).mean()
        kl = -0.5 * (1 + logvar - mu ** 2 - logvar.exp()).sum(1).mean() / x[0].numel()
        return {"loss": rec + self.cfg.beta * kl, "rec": rec, "kl": kl}

    def val_batch(self, data: TrainData, n: int, seed: int) -> dict:
        return glyph_val_batch(data, n, seed)

    def predict(self, batch: dict) -> dict:
        return self.reconstruct(as_float(batch["x"], batch["x"].device))

    @torch.no_grad()
    def reconstruct(self, x: torch.Tensor) -> dict:
        return {"pixels": self(x)[:, 0]}
