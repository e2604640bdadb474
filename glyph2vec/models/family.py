"""A family from one reference: its weight read from the training fonts it is nearest, and its other
weights made by analogy in the latent transfer model's code space.

The bank holds every training font's codes (F fonts x C letters), and the fonts come in families (the
corpus manifest's ``family_key``, ``weight`` and ``italic``, shipped beside the bank). For a reference
whose nearest bank fonts are n_1, n_2, ... (code distance of its letters, as retrieval orders them)::

    w_ref  = the median weight of the WEIGHT_VOTERS nearest fonts (rounded to a hundred)
    for a weight w, the nearest ANALOGY_FAMILIES families that have both w_ref and w (same slant):
        d_c(w) = mean over them of  z[their w, c] - z[their w_ref, c]         (C, latent)
    z_c(w) = z_c + d_c(w)                                                       each letter c

so the generated font moves as its neighbours' families move between those two weights, letter by
letter: a bold's heavier stems, its narrower counters and its wider letters, as drawn by designers.

The learned correction (:class:`WeightShiftModel`, shipped as ``weights/weight_shift.pt``) learns that move
from every pair of one family's weights in the bank, codes alone::

    d_c(w) = s * MLP([(z_c - m) / s, e_c, w_ref / 1000, w / 1000])     (latent,)  m, s: the codes' mean, spread

and is what ``--weights`` uses (BENCHMARKS.md, "Families": as near the true weights as the analogy, with
stems nearer their true ratio and more counters as the true fonts').
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import torch

import torch.nn as nn

from ..names import nearest_weight
from ..errors import InputError
from .config import WeightShiftConfig

#: Weight class names (OS/2 usWeightClass), as style names say them.
WEIGHT_NAMES = {100: "Thin", 200: "ExtraLight", 300: "Light", 400: "Regular", 500: "Medium", 600: "SemiBold",
                700: "Bold", 800: "ExtraBold", 900: "Black"}
#: The reference's weight is the median of this many nearest bank fonts' weights.
WEIGHT_VOTERS = 8
#: A weight's offset is the mean over this many nearest families that have both weights.
ANALOGY_FAMILIES = 8
#: Families are looked for among this many nearest bank fonts.
ANALOGY_SEARCH = 400


@dataclass(frozen=True)
class BankFamilies:
    """The bank's fonts as families: each row's family key, weight and slant."""

    family: tuple  # (F,) family keys
    weight: np.ndarray  # (F,) int
    italic: np.ndarray  # (F,) bool

    @classmethod
    def from_rows(cls, rows: list[dict]) -> "BankFamilies":
        """From the bank's rows (:func:`glyph2vec.models.inference.bank_fonts`)."""
        if not rows or "family_key" not in rows[0]:
            raise InputError("--weights: the transfer model's bank has no families (its rows name no family_key)")
        return cls(tuple(r["family_key"] for r in rows), np.array([int(float(r["weight"] or 400)) for r in rows]),
                   np.array([r["italic"] in ("1", "true", "True") for r in rows]))

    @cached_property
    def _rows(self) -> dict:
        """{(family key, italic, weight): the first bank row of it}."""
        out = {}
        for row, key in enumerate(zip(self.family, self.italic.tolist(), self.weight.tolist())):
            out.setdefault(key, row)
        return out

    def member(self, row: int, weight: int) -> int | None:
        """The bank row of ``row``'s family at ``weight`` (its own slant), or None."""
        return self._rows.get((self.family[row], bool(self.italic[row]), int(weight)))


def nearest_fonts(model, z_refs: torch.Tensor, ref_idx: torch.Tensor) -> np.ndarray:
    """Every bank font, nearest the references first (summed squared code distance, as retrieval)."""
    bank = model.bank()
    d = ((bank[:, ref_idx] - z_refs[None]) ** 2).sum(-1).sum(-1)
    return torch.argsort(d).numpy()


def reference_weight(order: np.ndarray, fams: BankFamilies, voters: int = WEIGHT_VOTERS) -> int:
    """The reference's weight: the median weight of its nearest bank fonts, to the hundred (100-900)."""
    w = float(np.median(fams.weight[order[:voters]]))
    return nearest_weight(w)


def weight_offset(model, order: np.ndarray, fams: BankFamilies, source: int, target: int,
                  families: int = ANALOGY_FAMILIES, search: int = ANALOGY_SEARCH) -> tuple[torch.Tensor, list[int]]:
    """The code offset (C, latent) from weight ``source`` to ``target``, by the nearest families that
    have both, and the bank rows of their ``target`` members. Raises :class:`InputError` when none of
    the nearest ``search`` fonts' families has both weights."""
    bank = model.bank()
    if source == target:
        return torch.zeros_like(bank[0]), []
    seen, pairs = set(), []
    for row in order[:search]:
        key = (fams.family[row], bool(fams.italic[row]))
        if key in seen:
            continue
        seen.add(key)
        a, b = fams.member(int(row), source), fams.member(int(row), target)
        if a is not None and b is not None:
            pairs.append((a, b))
            if len(pairs) == families:
                break
    if not pairs:
        raise InputError(f"no family among the {search} training fonts nearest the reference has both weight "
                         f"{source} and {target}; ask for weights nearer the reference's")
    src = torch.tensor([a for a, _ in pairs])
    dst = torch.tensor([b for _, b in pairs])
    return (bank[dst] - bank[src]).mean(0), [b for _, b in pairs]


# --------------------------------------------------------------------------- the learned correction


#: Weights enter the correction as weight / WEIGHT_SCALE.
WEIGHT_SCALE = 1000.0


class WeightShiftModel(nn.Module):
    """A letter's code and two weights -> the move of that code between a family's fonts of those weights."""

    kind = "weight_shift"
    Config = WeightShiftConfig

    def __init__(self, cfg: WeightShiftConfig):
        super().__init__()
        self.cfg = cfg
        self.embed = nn.Embedding(cfg.chars, cfg.char_embed)  # e_c
        self.net = nn.Sequential(nn.Linear(cfg.latent + cfg.char_embed + 2, cfg.width), nn.GELU(),
                                 nn.Linear(cfg.width, cfg.width), nn.GELU(), nn.Linear(cfg.width, cfg.latent))
        self.register_buffer("code_mean", torch.zeros(cfg.latent))  # the bank's statistics, carried along
        self.register_buffer("code_std", torch.ones(cfg.latent))

    def forward(self, z: torch.Tensor, c: torch.Tensor, source: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        """Codes (B, latent) of letters c (B,), weights (B,) -> their moves (B, latent)."""
        m, s = self.code_mean, self.code_std
        x = torch.cat([(z - m) / s, self.embed(c), source[:, None] / WEIGHT_SCALE, target[:, None] / WEIGHT_SCALE], 1)
        return self.net(x) * s


def family_pairs(fams: BankFamilies) -> np.ndarray:
    """(a, b) bank rows of one family and slant with different weights: (N, 2)."""
    fam = np.asarray(fams.family)
    out = []
    for key in sorted(set(fams.family)):
        rows = np.nonzero(fam == key)[0]
        out += [(a, b) for a in rows for b in rows
                if a != b and fams.italic[a] == fams.italic[b] and fams.weight[a] != fams.weight[b]]
    return np.array(out, dtype=np.int64).reshape(-1, 2)


def train_weight_shift(bank: torch.Tensor, fams: BankFamilies, code_mean: torch.Tensor, code_std: torch.Tensor,
                       cfg: WeightShiftConfig = WeightShiftConfig(), log=print) -> WeightShiftModel:
    """Train the correction on a bank's codes (F, C, latent): every pair of one family's weights, every letter."""
    pairs = family_pairs(fams)
    if not len(pairs):
        raise InputError("the bank holds no family with two weights")
    torch.manual_seed(cfg.seed)
    model = WeightShiftModel(cfg)
    model.code_mean.copy_(code_mean)
    model.code_std.copy_(code_std)
    opt = torch.optim.Adam(model.parameters(), cfg.lr)
    gen = torch.Generator().manual_seed(cfg.seed)
    weight = torch.as_tensor(fams.weight, dtype=torch.float32)
    for step in range(cfg.steps):
        k = torch.randint(0, len(pairs), (cfg.batch,), generator=gen)
        c = torch.randint(0, bank.shape[1], (cfg.batch,), generator=gen)
        a, b = torch.as_tensor(pairs[k.numpy(), 0]), torch.as_tensor(pairs[k.numpy(), 1])
        za, zb = bank[a, c], bank[b, c]
        loss = (((model(za, c, weight[a], weight[b]) - (zb - za)) / model.code_std) ** 2).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
        if step % 1000 == 0 or step == cfg.steps - 1:
            log(f"weight shift: step {step}, loss {loss.item():.4f} ({len(pairs)} pairs)")
    return model.eval()
