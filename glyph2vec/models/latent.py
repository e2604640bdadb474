"""One-shot style transfer in the reconstruction model's latent space: retrieval, then a learned correction.

The encoder E_I and the head M_param are the reconstruction model's, frozen. Every training glyph's
code z = E_I(g) is computed once and kept, compressed, as the model's **bank** (F fonts x C chars).
A style reference g of letter r (one or a few letters of one font) gives every letter c::

    z_r = E_I(g)                                      (latent,)      the reference's code
    N   = the K bank fonts whose letter r is nearest z_r (code distance; pooled over references)
    b_c = mean_N z[n, c] + (z_r - mean_N z[n, r])    (latent,)      kNN + offset: the training-free answer
    z_c = b_c + MLP([z_r, b_c, e_r, e_c])             (latent,)      the learned correction (zero at init)
    P_c = M_param(z_c)                                (v, p, 6)

so at initialisation the model is the kNN + offset baseline, and training (on codes alone, no
rendering: microseconds a sample) learns what that answer misses. While training, a font's
neighbours never come from its own family (the manifest's ``family_key`` beside the training fonts,
else leave-one-font-out), as a val font's family is never in the bank. The reference letter itself
decodes from its own code. The auxiliary character classifier C (for unnamed references) is
carried over from the disentangled transfer model.
"""

from __future__ import annotations

import csv

import torch
import torch.nn as nn
import torch.nn.functional as F

from ..shapes import implicit
from ..errors import DataMismatchError
from ..files import split_font_path
from .base import TrainData, as_float
from .blocks import Encoder
from .config import LatentTransferConfig
from .recon import ReconModel, sample_pixels

#: Glyphs encoded at a time while the bank is built.
ENCODE_CHUNK = 1024
#: int8 levels either side of zero for the bank's PCA coefficients.
BANK_LEVELS = 127


class LatentTransferModel(nn.Module):
    kind = "latent_transfer"
    Config = LatentTransferConfig
    selection_metric = "ssim_exact"

    def __init__(self, cfg: LatentTransferConfig):
        super().__init__()
        self.cfg = cfg
        r = cfg.recon
        self.recon = ReconModel(r)  # E_I and M_param, frozen
        for p in self.recon.parameters():
            p.requires_grad_(False)
        self.classifier = Encoder(cfg.classifier_width, (1, 1, 1, 1), len(self.classifier_chars),
                                  cfg.classifier_size)  # C
        for p in self.classifier.parameters():
            p.requires_grad_(False)
        C, L, D = len(cfg.chars), r.latent, cfg.bank_dims
        # the bank: codes ~ mean + (q * scale) @ basis, q int8 (F, C, D); filled by prepare()
        self.register_buffer("bank_q", torch.zeros(0, C, D, dtype=torch.int8))
        self.register_buffer("bank_scale", torch.ones(D))
        self.register_buffer("bank_basis", torch.zeros(D, L))
        self.register_buffer("code_mean", torch.zeros(L))  # per-dimension statistics of the codes,
        self.register_buffer("code_std", torch.ones(L))  # to feed the MLP unit-scale inputs
        self.embed_ref = nn.Embedding(C, cfg.char_embed)  # e_r
        self.embed_tgt = nn.Embedding(C, cfg.char_embed)  # e_c
        layers, width = [], 2 * L + 2 * cfg.char_embed  # input: [z_r, b_c, e_r, e_c]
        for k in range(cfg.layers):  # hidden layers; dropout after each but the last
            layers += [nn.Linear(width, cfg.width), nn.GELU()] + ([nn.Dropout(cfg.dropout)] if k < cfg.layers - 1 else [])
            width = cfg.width
        self.correction = nn.Sequential(*layers, nn.Linear(width, L))  # the MLP; its last layer starts at zero
        nn.init.zeros_(self.correction[-1].weight)
        nn.init.zeros_(self.correction[-1].bias)
        self.ref_idx = torch.tensor([cfg.chars.index(c) for c in cfg.ref_chars])  # letters a reference is drawn from
        self._codes = None  # (F, C, latent) float: the bank decoded (a cache)
        self._neighbours = None  # training: (F, R, K) each font's neighbours by each reference letter

    # ------------------------------------------------------------------ the bank

    def _load_from_state_dict(self, state_dict, prefix, *args, **kwargs):
        q = state_dict.get(prefix + "bank_q")
        if q is not None:  # the bank's size is the checkpoint's
            self.bank_q = torch.zeros(q.shape, dtype=torch.int8, device=self.bank_q.device)
        self._codes = None
        super()._load_from_state_dict(state_dict, prefix, *args, **kwargs)

    def bank(self) -> torch.Tensor:
        """The bank's codes, (F, C, latent) float."""
        if self._codes is None or self._codes.shape[0] != self.bank_q.shape[0]:
            q = self.bank_q.float() * self.bank_scale
            self._codes = q @ self.bank_basis + self.code_mean
        return self._codes

    @torch.no_grad()
    def fill_bank(self, z: torch.Tensor) -> None:
        """Compress codes (F, C, latent) into the bank: the top ``bank_dims`` principal components, int8."""
        flat = z.reshape(-1, z.shape[-1]).float()
        mean = flat.mean(0)
        x = flat - mean
        _, vecs = torch.linalg.eigh(x.T @ x / len(x))
        basis = vecs.flip(1)[:, :self.cfg.bank_dims].T.contiguous()  # (D, latent)
        coef = x @ basis.T  # (F*C, D)
        scale = coef.abs().amax(0).clamp_min(1e-6) / BANK_LEVELS
        self.bank_q = torch.round(coef / scale).clamp(-BANK_LEVELS, BANK_LEVELS).to(torch.int8).view(
            z.shape[0], z.shape[1], -1)
        self.bank_scale.copy_(scale)
        self.bank_basis.copy_(basis)
        self.code_mean.copy_(mean)
        self.code_std.copy_(flat.std(0).clamp_min(1e-6))
        self._codes = None

    # ------------------------------------------------------------------ the model

    def encode(self, refs: torch.Tensor) -> torch.Tensor:
        """Codes of reference glyphs (R, 1, S, S) in [0, 1]: (R, latent)."""
        return self.recon.encoder(refs)

    def nearest(self, z_refs: torch.Tensor, ref_idx: torch.Tensor, exclude: torch.Tensor | None = None) -> torch.Tensor:
        """The K bank fonts nearest the references (R, latent) of letters ref_idx (R,), squared code
        distances summed over the references; ``exclude`` (F,) bool: fonts not to retrieve. -> (K,)."""
        return self.retrieve(z_refs, ref_idx, exclude)[0]

    def retrieve(self, z_refs: torch.Tensor, ref_idx: torch.Tensor,
                 exclude: torch.Tensor | None = None) -> tuple[torch.Tensor, torch.Tensor]:
        """:meth:`nearest`'s K bank fonts, nearest first, and their summed squared code distances: (K,), (K,).
        Each weighs 1/K in the kNN + offset answer that the correction starts from."""
        bank = self.bank()
        d = ((bank[:, ref_idx] - z_refs[None]) ** 2).sum(-1).sum(-1)  # (F,)
        if exclude is not None:
            d = d.masked_fill(exclude, float("inf"))
        top = torch.topk(d, self.cfg.neighbours, largest=False)
        return top.indices, top.values

    def baseline(self, nn_idx: torch.Tensor, z_ref: torch.Tensor, r: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
        """kNN + offset, batched: neighbours (B, K), reference codes (B, latent), letters r, c (B,) -> (B, latent)."""
        bank = self.bank()
        return bank[nn_idx, c[:, None]].mean(1) + z_ref - bank[nn_idx, r[:, None]].mean(1)

    def correct(self, z_ref: torch.Tensor, base: torch.Tensor, r: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
        """The learned correction of the baseline: (B, latent) each, letters (B,) -> (B, latent)."""
        m, s = self.code_mean, self.code_std
        x = torch.cat([(z_ref - m) / s, (base - m) / s, self.embed_ref(r), self.embed_tgt(c)], dim=1)
        return base + self.correction(x) * s

    def codes_for(self, z_refs: torch.Tensor, ref_idx: torch.Tensor, idx: torch.Tensor,
                  exclude: torch.Tensor | None = None) -> torch.Tensor:
        """References' codes (R, latent) of letters ref_idx (R,) -> codes of letters idx (N,): (N, latent).
        Neighbours are pooled over the references; each reference predicts every letter and the
        predictions are averaged; a reference letter takes its own code."""
        nn_idx = self.nearest(z_refs, ref_idx, exclude)  # (K,)
        N, R = len(idx), len(ref_idx)
        preds = []
        for k in range(R):
            r = ref_idx[k].expand(N)
            z = z_refs[k].expand(N, -1)
            preds.append(self.correct(z, self.baseline(nn_idx.expand(N, -1), z, r, idx), r, idx))
        out = torch.stack(preds).mean(0)
        for k in range(R):
            out = torch.where((idx == ref_idx[k])[:, None], z_refs[k], out)
        return out

    def params_for(self, refs: torch.Tensor, ref_idx: torch.Tensor, idx: torch.Tensor) -> torch.Tensor:
        """Reference glyphs (R, 1, S, S) of letters ref_idx (R,) -> params (N, v, p, 6) of letters idx (N,)."""
        return self.recon.decode(self.codes_for(self.encode(refs), ref_idx, idx))

    @property
    def classifier_chars(self) -> str:
        """The characters C tells apart, in the order of its logits."""
        return self.cfg.classifier_chars or self.cfg.chars

    def classify(self, x: torch.Tensor) -> torch.Tensor:
        """Character logits of glyphs (B, 1, S, S) in [0, 1]: (B, len(classifier_chars))."""
        return self.classifier(F.adaptive_avg_pool2d(x, self.cfg.classifier_size))

    # ------------------------------------------------------------------ training

    def train(self, mode: bool = True):
        super().train(mode)
        self.recon.eval()  # frozen BatchNorm statistics
        self.classifier.eval()
        return self

    def warm_start(self, path, load) -> dict:
        """E_I, M_param (and C) from a checkpoint: a transfer model's of either kind (its base and its
        classifier) or a reconstruction model's. Returns the last row of its history."""
        from .transfer import TransferModel

        model, blob = load(path, (LatentTransferModel, TransferModel, ReconModel))
        if isinstance(model, ReconModel):
            self.recon.load_state_dict(model.state_dict())
        else:
            self.recon.load_state_dict(model.recon.state_dict())
            if model.classifier is not None:
                self.classifier.load_state_dict(model.classifier.state_dict())
        return (blob.get("history") or [{}])[-1]

    def prepare(self, data: TrainData, log=print) -> None:
        """Build the bank from the training glyphs (unless resumed with one) and each training font's
        neighbours, never of its own family."""
        import time

        if data.chars != self.cfg.chars:
            raise DataMismatchError(f"the training data holds {data.chars!r}, the model is configured for "
                                    f"{self.cfg.chars!r}")
        if self.bank_q.shape[0] != data.fonts:
            t = time.time()
            with torch.no_grad():
                self.recon.eval()
                flat = data.flat()
                z = torch.cat([self.recon.encoder(as_float(flat[i:i + ENCODE_CHUNK], self.code_mean.device))
                               for i in range(0, len(flat), ENCODE_CHUNK)])
            self.fill_bank(z.view(data.fonts, len(data.chars), -1))
            err = (self.bank() - z.view(data.fonts, len(data.chars), -1)).pow(2).mean() / z.var()
            log(f"bank: codes of {len(flat)} training glyphs in {time.time() - t:.0f} s, {self.cfg.bank_dims} "
                f"components, int8 (relative error {float(err):.4f})")
        fam = families(data.paths)
        codes = {f: i for i, f in enumerate(dict.fromkeys(fam))}
        ids = torch.tensor([codes[f] for f in fam])
        same = ids[:, None] == ids[None, :]  # (F, F): fonts of one family
        bank = self.bank()
        K = self.cfg.neighbours
        nn_idx = torch.empty(data.fonts, len(self.ref_idx), K, dtype=torch.long)
        for j, r in enumerate(self.ref_idx.tolist()):
            d = torch.cdist(bank[:, r], bank[:, r]).masked_fill(same, float("inf"))
            nn_idx[:, j] = torch.topk(d, K, largest=False).indices
        self._neighbours = nn_idx
        log(f"neighbours: {K} per font and reference letter, none of its own family "
            f"({len(set(fam))} families in {data.fonts} fonts)")

    def sample(self, data: TrainData, cfg, step: int, gen: torch.Generator, device) -> dict:
        """(font, reference letter, target letter) triplets of training codes."""
        B, F_ = cfg.batch, data.fonts
        font = torch.randint(0, F_, (B,), generator=gen)
        j = torch.randint(0, len(self.cfg.ref_chars), (B,), generator=gen)
        c = torch.randint(0, len(self.cfg.chars), (B,), generator=gen)
        r = self.ref_idx[j]
        batch = {"font": font, "r": r, "c": c, "nn": self._neighbours[font, j]}
        if self.cfg.ref_noise > 0:
            batch["noise"] = self.cfg.ref_noise * torch.randn(B, self.cfg.recon.latent, generator=gen)
        if self.cfg.lambda_image > 0:
            batch["image"] = as_float(data.glyphs[font, c], device)  # (B, 1, S, S)
            batch["pixels"] = sample_pixels(cfg, data.glyphs.shape[-1], gen, device)
        return batch

    def loss(self, batch: dict) -> dict:
        bank = self.bank()
        font, r, c = batch["font"], batch["r"], batch["c"]
        z_ref, target = bank[font, r], bank[font, c]
        if "noise" in batch:
            z_ref = z_ref + batch["noise"] * self.code_std
        base = self.baseline(batch["nn"], z_ref, r, c)
        pred = self.correct(z_ref, base, r, c)
        s = self.code_std
        mse = (((pred - target) / s) ** 2).mean()  # in units of each dimension's spread
        with torch.no_grad():
            knn = (((base - target) / s) ** 2).mean()
        terms = {"loss": mse, "code": mse, "knn": knn}
        if self.cfg.lambda_image > 0:
            terms["image"] = self.recon.rec_loss(self.recon.decode(pred), batch["image"], batch.get("pixels"))
            terms["loss"] = mse + self.cfg.lambda_image * terms["image"]
        return terms

    def val_batch(self, data: TrainData, n: int, seed: int) -> dict:
        """``n`` seeded (font, reference capital, target letter) triplets of the val fonts."""
        if data.chars != self.cfg.chars:
            raise DataMismatchError(f"the validation data holds {data.chars!r}, the model is configured for "
                                    f"{self.cfg.chars!r}")
        gen = torch.Generator().manual_seed(seed)
        font = torch.randint(0, data.fonts, (n,), generator=gen)
        ref = self.ref_idx[torch.randint(0, len(self.ref_idx), (n,), generator=gen)]
        tgt = torch.randint(0, len(data.chars), (n,), generator=gen)
        return {"style": data.glyphs[font, ref], "ref": ref, "chars": tgt, "target": data.glyphs[font, tgt][:, 0]}

    @torch.no_grad()
    def predict(self, batch: dict) -> dict:
        z = self.encode(as_float(batch["style"], self.code_mean.device))
        P = torch.cat([self.recon.decode(self.codes_for(z[i:i + 1], batch["ref"][i:i + 1], batch["chars"][i:i + 1]))
                       for i in range(len(z))])
        return {"exact": implicit.exact_raster(P, self.cfg.recon.canvas)}


def families(paths) -> list[str]:
    """Each training font's family: ``family_key`` of the ``manifest.tsv`` beside its folder (the
    corpus's layout), else the font's own file (leave-one-font-out)."""
    out, manifests = [], {}
    for p in paths:
        path = split_font_path(p)[0]
        man = path.parent.parent / "manifest.tsv"
        if man not in manifests:
            manifests[man] = {}
            if man.exists():
                with open(man, encoding="utf-8", newline="") as fh:
                    manifests[man] = {row["file"]: row.get("family_key") or row["file"]
                                      for row in csv.DictReader(fh, delimiter="\t")}
        out.append(manifests[man].get(path.name, str(path)))
    return out
