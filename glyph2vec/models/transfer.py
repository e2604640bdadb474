"""One-shot font style transfer (the paper's Section "One-Shot Font Style Transfer").

A style reference ``g(s1, c1)`` and a content reference ``g(s2, c2)`` give the glyph
``g(s1, c2)``::

    z = E_I(g)                       (B, latent)        the reconstruction model's encoder
    f, h = M_sep(z)                  (B, style), (B, content)
    z^ = M_merge([f(s1), h(c2)])     (B, latent)
    P = M_param(z^)                  (B, v, p, 6)       the reconstruction model's head

plus an auxiliary character classifier ``C`` over glyph images. At inference the content
references are the glyphs of one content font (ABeeZee, the paper's choice), kept in the
model as a buffer, so a checkpoint alone turns one reference image into a whole alphabet.
"""

from __future__ import annotations

import math
import time

import torch
import torch.nn as nn
import torch.nn.functional as F
from torch.func import functional_call

from ..shapes import implicit
from .base import TrainData, as_float
from .blocks import Encoder, mlp
from .checkpoint import CheckpointError
from .recon import ReconModel, sample_pixels, tau_at
from ..errors import DataMismatchError
from ..files import split_font_path
from .config import TransferConfig

#: Fitting M_merge o M_sep to the identity after a warm start: glyphs encoded, Adam steps, learning rate.
LATENT_FIT_GLYPHS = 4096
LATENT_FIT_STEPS = 1500
LATENT_FIT_LR = 1e-3
#: Triplets per step of the latent pretraining.
LATENT_PRETRAIN_BATCH = 512


class TransferModel(nn.Module):
    kind = "transfer"
    Config = TransferConfig
    selection_metric = "ssim_exact"

    def __init__(self, cfg: TransferConfig):
        super().__init__()
        self.cfg = cfg
        r = cfg.recon
        self.recon = ReconModel(r)  # E_I (encoder), M_param (head) and the training field
        if not cfg.disentangle:  # one encoder over [style, content] stacked as channels
            self.recon.encoder = Encoder(r.width, r.blocks, r.latent, r.canvas, channels=2)
        self.sep = mlp([r.latent] + [cfg.mlp_width] * (cfg.sep_layers - 1) + [cfg.style + cfg.content])  # M_sep
        self.merge = mlp([cfg.style + cfg.content] + [cfg.mlp_width] * (cfg.merge_layers - 1) + [r.latent])  # M_merge
        self.classifier = (Encoder(cfg.classifier_width, (1, 1, 1, 1), len(cfg.chars), cfg.classifier_size)
                           if cfg.classifier else None)  # C
        # the content font's glyphs, (C, 1, S, S) in [0, 1]; set from the training data by prepare()
        self.register_buffer("content_glyphs", torch.ones(len(cfg.chars), 1, r.canvas, r.canvas))
        self._content_index = None  # the content font's index in the training data
        self._codes = None  # frozen base: (F, C, latent) float16 codes of the training glyphs
        if cfg.frozen_base:
            for p in list(self.recon.encoder.parameters()) + list(self.recon.head.parameters()):
                p.requires_grad_(False)
        self._fresh_mlps = False  # set by warm_start: M_sep and M_merge still to be fitted as inverses

    # ------------------------------------------------------------------ pieces

    def split(self, z: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """M_sep: z (B, latent) -> style f (B, style), content h (B, content)."""
        fh = self.sep(z)
        return fh[:, :self.cfg.style], fh[:, self.cfg.style:]

    def join(self, f: torch.Tensor, h: torch.Tensor) -> torch.Tensor:
        """M_merge: f (B, style), h (B, content) -> z^ (B, latent)."""
        return self.merge(torch.cat([f, h], dim=1))

    def decode(self, f: torch.Tensor, h: torch.Tensor) -> torch.Tensor:
        """(B, style), (B, content) -> params (B, v, p, 6)."""
        return self.recon.decode(self.join(f, h))

    def style_of(self, refs: torch.Tensor) -> torch.Tensor:
        """Style vectors of reference glyphs: (R, 1, S, S) in [0, 1] -> (R, style)."""
        return self.split(self.recon.encoder(refs))[0]

    def content_codes(self) -> torch.Tensor:
        """Content vectors of the content font's glyphs: (C, content)."""
        return self.split(self.recon.encoder(self.content_glyphs))[1]

    def generate(self, refs: torch.Tensor, chars: torch.Tensor) -> torch.Tensor:
        """Style references (N, 1, S, S) in [0, 1] and target character indices (N,) -> params (N, v, p, 6)."""
        content = self.content_glyphs[chars]  # (N, 1, S, S)
        if not self.cfg.disentangle:
            return self.recon.decode(self.recon.encoder(torch.cat([refs, content], dim=1)))
        f = self.style_of(refs)
        h = self.split(self.recon.encoder(content))[1]
        return self.decode(f, h)

    def pooled(self, x: torch.Tensor) -> torch.Tensor:
        """Glyphs (B, 1, S, S) average-pooled to the classifier's side."""
        return F.adaptive_avg_pool2d(x, self.cfg.classifier_size)

    @property
    def classifier_chars(self) -> str:
        """The characters C tells apart, in the order of its logits."""
        return self.cfg.chars

    def classify(self, x: torch.Tensor) -> torch.Tensor:
        """Character logits of glyphs (B, 1, S, S) in [0, 1]: (B, C)."""
        return self.classifier(self.pooled(x))

    # ------------------------------------------------------------------ training

    def train(self, mode: bool = True):
        super().train(mode)
        if self.cfg.frozen_base:
            self.recon.eval()  # frozen BatchNorm statistics
        return self

    @torch.no_grad()
    def encode_all(self, glyphs: torch.Tensor, chunk: int = 512) -> torch.Tensor:
        """Codes z of glyphs (F, C, 1, S, S) uint8 through E_I: (F, C, latent) float16."""
        was = self.recon.training
        self.recon.eval()
        dev = self.content_glyphs.device
        flat = glyphs.flatten(0, 1)
        z = torch.cat([self.recon.encoder(as_float(flat[i:i + chunk], dev)).half().cpu()
                       for i in range(0, flat.shape[0], chunk)])
        self.recon.train(was)
        return z.view(glyphs.shape[0], glyphs.shape[1], -1)

    def prepare(self, data: TrainData, log=print) -> None:
        """Check the data's characters and take the content font's glyphs from it."""
        if data.chars != self.cfg.chars:
            raise DataMismatchError(f"the training data holds {data.chars!r}, the model is configured for {self.cfg.chars!r}")
        names = [split_font_path(p)[0].name for p in data.paths]
        if self.cfg.content_font not in names:
            raise DataMismatchError(f"the content font {self.cfg.content_font} is not in the training data")
        self._content_index = names.index(self.cfg.content_font)
        with torch.no_grad():
            self.content_glyphs.copy_(as_float(data.glyphs[self._content_index], self.content_glyphs.device))
        log(f"content references: {self.cfg.content_font} (font {self._content_index} of the training data)")
        if self.cfg.frozen_base:
            t = time.time()
            self._codes = self.encode_all(data.glyphs)
            log(f"frozen E_I: codes of {data.fonts * len(data.chars)} training glyphs in {time.time() - t:.0f} s")
        if self._fresh_mlps and self.cfg.disentangle:
            err = self.fit_inverse(data.flat())
            log(f"M_merge(M_sep(z)) fitted to z on the warm-started encoder's codes: L1 {err:.4f}")
            if self._codes is not None and self.cfg.latent_pretrain_steps > 0:
                t = time.time()
                err = self.pretrain_latent(self.cfg.latent_pretrain_steps)
                log(f"latent pretraining: {self.cfg.latent_pretrain_steps} steps, L_latent {err:.4f} "
                    f"({time.time() - t:.0f} s)")
            self._fresh_mlps = False

    def pretrain_latent(self, steps: int, batch: int = LATENT_PRETRAIN_BATCH, lr: float = LATENT_FIT_LR,
                        seed: int = 0) -> float:
        """Train M_sep and M_merge on the codes alone: triplets (s1, c1), (s2, c2), (s1, c2) of the
        training glyphs, L_latent + lambda_cont L_cont + lambda_style L_style. Returns the last L_latent."""
        z = self._codes
        F_, C_ = z.shape[:2]
        gen = torch.Generator().manual_seed(seed)
        dev = self.content_glyphs.device
        opt = torch.optim.Adam(list(self.sep.parameters()) + list(self.merge.parameters()), lr=lr)
        for k in range(steps):
            for g in opt.param_groups:  # cosine to a tenth
                g["lr"] = lr * (0.55 + 0.45 * math.cos(math.pi * k / steps))
            s1, s2 = torch.randint(0, F_, (batch,), generator=gen), torch.randint(0, F_, (batch,), generator=gen)
            s2 = torch.where(torch.rand(batch, generator=gen) < self.cfg.content_share, self._content_index, s2)
            c1, c2 = torch.randint(0, C_, (batch,), generator=gen), torch.randint(0, C_, (batch,), generator=gen)
            z11, z22, z12 = (z[s1, c1].float().to(dev), z[s2, c2].float().to(dev), z[s1, c2].float().to(dev))
            (f11, _), (_, h22), (f12, h12) = self.split(z11), self.split(z22), self.split(z12)
            z_hat = self.join(f11, h22)
            latent = (z12 - z_hat).abs().mean()
            loss = latent + self.cfg.lambda_cont * (h12 - h22).abs().mean() \
                + self.cfg.lambda_style * (f11 - f12).abs().mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
        return float(latent.detach())

    def fit_inverse(self, glyphs: torch.Tensor, n: int = LATENT_FIT_GLYPHS, steps: int = LATENT_FIT_STEPS,
                    lr: float = LATENT_FIT_LR, seed: int = 0) -> float:
        """Fit M_sep and M_merge so that M_merge(M_sep(z)) = z on the codes of ``n`` random glyphs
        (N, 1, S, S) uint8 of a frozen, warm-started encoder: then M_param starts from what it was
        trained on instead of noise. Returns the final mean L1 error."""
        gen = torch.Generator().manual_seed(seed)
        idx = torch.randperm(glyphs.shape[0], generator=gen)[:n]
        dev = self.content_glyphs.device
        was = self.training
        self.eval()
        with torch.no_grad():
            z = torch.cat([self.recon.encoder(as_float(glyphs[idx[i:i + 256]], dev)) for i in range(0, len(idx), 256)])
        params = list(self.sep.parameters()) + list(self.merge.parameters())
        opt = torch.optim.Adam(params, lr=lr)
        for _ in range(steps):
            zb = z[torch.randint(0, z.shape[0], (256,), generator=gen)]
            err = (self.join(*self.split(zb)) - zb).abs().mean()
            opt.zero_grad()
            err.backward()
            opt.step()
        self.train(was)
        return float(err.detach())

    def warm_start(self, path, load) -> dict:
        """Start E_I and M_param from a reconstruction checkpoint (``load(path, ReconModel)`` reads it);
        for the stacked-channel ablation the first convolution sees the same filters, halved, on both
        channels. Returns the last row of that checkpoint's history (its cost so far)."""
        recon, blob = load(path, ReconModel)
        state = recon.state_dict()
        if not self.cfg.disentangle:
            w = state["encoder.stem.0.weight"]
            state["encoder.stem.0.weight"] = torch.cat([w, w], dim=1) / 2
        try:
            missing = self.recon.load_state_dict(state, strict=False)
        except RuntimeError as exc:
            raise CheckpointError(f"{path}: the reconstruction model does not fit this transfer model "
                             f"({str(exc).splitlines()[1].strip()[:100]}...)") from None
        if missing.missing_keys or missing.unexpected_keys:
            raise CheckpointError(f"{path}: the reconstruction model does not fit ({missing})")
        self._fresh_mlps = True
        return (blob.get("history") or [{}])[-1]

    def sample(self, data: TrainData, cfg, step: int, gen: torch.Generator, device) -> dict:
        """Triplets: style reference (s1, c1), content reference (s2, c2), target (s1, c2)."""
        if self._content_index is None:
            raise ValueError("prepare() the model with the training data first")
        if data.targets is not None:
            raise DataMismatchError("the transfer model trains against its 64x64 targets only")
        B, n_fonts, n_chars = cfg.batch, data.fonts, len(data.chars)
        s1 = torch.randint(0, n_fonts, (B,), generator=gen)
        s2 = torch.randint(0, n_fonts, (B,), generator=gen)
        s2 = torch.where(torch.rand(B, generator=gen) < self.cfg.content_share, self._content_index, s2)
        c1 = torch.randint(0, n_chars, (B,), generator=gen)
        c2 = torch.randint(0, n_chars, (B,), generator=gen)
        g = data.glyphs
        batch = {"style": as_float(g[s1, c1], device), "content": as_float(g[s2, c2], device),
                 "target": as_float(g[s1, c2], device), "c1": c1.to(device), "c2": c2.to(device),
                 "pixels": sample_pixels(cfg, g.shape[-1], gen, device), "tau": tau_at(cfg, step),
                 "lambda_w": cfg.lambda_w}
        if self._codes is not None:  # frozen base: the three codes instead of three encodings
            z = self._codes
            batch["codes"] = torch.stack([z[s1, c1], z[s2, c2], z[s1, c2]], dim=1).float().to(device)  # (B, 3, latent)
        return batch

    def loss(self, batch: dict) -> dict:
        cfg, r = self.cfg, self.recon
        style, content, target = batch["style"], batch["content"], batch["target"]  # (B, 1, S, S) each
        B = style.shape[0]
        terms = {}
        if cfg.disentangle:
            if "codes" in batch:  # (B, 3, latent) -> (3B, latent): style refs, content refs, targets
                z = batch["codes"].transpose(0, 1).flatten(0, 1)
            else:
                z = r.encoder(torch.cat([style, content, target]))  # (3B, latent)
            z11, z22, z12 = z[:B], z[B:2 * B], z[2 * B:]
            (f11, _), (_, h22), (f12, h12) = self.split(z11), self.split(z22), self.split(z12)
            z_hat = self.join(f11, h22)  # (B, latent)
            P = r.decode(z_hat)
            terms["cont"] = (h12 - h22).abs().mean()
            terms["style"] = (f11 - f12).abs().mean()
            terms["latent"] = (z12 - z_hat).abs().mean()
        else:
            P = r.decode(r.encoder(torch.cat([style, content], dim=1)))
        terms["rec"] = r.rec_loss(P, target, batch.get("pixels"), batch.get("tau", 0.0))
        total = terms["rec"] + cfg.lambda_cont * terms.get("cont", 0.0) + cfg.lambda_style * terms.get("style", 0.0) \
            + cfg.lambda_latent * terms.get("latent", 0.0)
        if cfg.recon.field == "relaxed":
            terms["w"] = r.aux_loss()
            total = total + batch.get("lambda_w", 0.0) * terms["w"]
        if self.classifier is not None:
            labels = torch.cat([batch["c1"], batch["c2"], batch["c2"]])
            logits = self.classify(torch.cat([style, content, target]))
            terms["c"] = F.cross_entropy(logits, labels)  # L_c: C learns from real glyphs
            side = cfg.classifier_size
            pts = implicit.pixel_centres(side, side, device=P.device)
            out = r.occupancy(P, pts, batch.get("tau", 0.0), 2.0 / side).view(B, 1, side, side)
            # L_cate: the generated glyph must be read as its character; C's weights are held
            # fixed here (its statistics too: copies), so this term only trains the generator
            frozen = {k: v.detach() for k, v in self.classifier.named_parameters()}
            frozen.update({k: v.clone() for k, v in self.classifier.named_buffers()})
            terms["cate"] = F.cross_entropy(functional_call(self.classifier, frozen, (out,)), batch["c2"])
            total = total + terms["c"] + cfg.lambda_cate * terms["cate"]
        return {"loss": total, **terms}

    def val_batch(self, data: TrainData, n: int, seed: int) -> dict:
        """``n`` seeded (font, reference letter, target letter) triplets; the content font gives the content."""
        if data.chars != self.cfg.chars:
            raise DataMismatchError(f"the validation data holds {data.chars!r}, the model is configured for "
                             f"{self.cfg.chars!r}")
        gen = torch.Generator().manual_seed(seed)
        font = torch.randint(0, data.fonts, (n,), generator=gen)
        ref = torch.randint(0, len(data.chars), (n,), generator=gen)
        tgt = torch.randint(0, len(data.chars), (n,), generator=gen)
        return {"style": data.glyphs[font, ref], "chars": tgt, "target": data.glyphs[font, tgt][:, 0]}

    @torch.no_grad()
    def predict(self, batch: dict) -> dict:
        P = self.generate(as_float(batch["style"], batch["style"].device), batch["chars"])
        return {"exact": implicit.exact_raster(P, self.cfg.recon.canvas)}
