"""What the models are asked: encode images, refine curves against them, read letters, transfer a
style. Shared by the jobs (:mod:`glyph2vec.jobs`) and the measurements (:mod:`glyph2vec.learning.evaluate`).

Functions take and return arrays and tensors; nothing here reads or writes files except the
shipped checkpoints' paths.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np
import torch

from ..shapes import implicit
from .latent import LatentTransferModel
from .transfer import TransferModel
from ..errors import InputError
from ..optim import Adam

#: The model kinds a transfer checkpoint may hold (the shipped one is the latent model).
TRANSFER_KINDS = (LatentTransferModel, TransferModel)


def default_checkpoint() -> Path:
    """The reconstruction checkpoint shipped inside the package."""
    return Path(str(resources.files("glyph2vec") / "weights" / "recon.pt"))


def default_transfer_checkpoint() -> Path:
    """The style-transfer checkpoint shipped inside the package."""
    return Path(str(resources.files("glyph2vec") / "weights" / "transfer.pt"))


def default_weight_shift_checkpoint() -> Path:
    """The learned weight correction shipped inside the package (:class:`glyph2vec.models.family.WeightShiftModel`)."""
    return Path(str(resources.files("glyph2vec") / "weights" / "weight_shift.pt"))


@lru_cache(maxsize=1)
def weight_shift_model():
    """The shipped weight correction, loaded once a process."""
    from .checkpoint import load_checkpoint
    from .family import WeightShiftModel

    return load_checkpoint(default_weight_shift_checkpoint(), WeightShiftModel)[0]


#: The shipped transfer model's bank, font by font (tools/bank_fonts.py): row, file, family, style, license.
BANK_FONTS_FILE = "transfer_bank.tsv"


@dataclass(frozen=True)
class BankFont:
    """A training font whose codes are in a transfer model's bank, as far as the model leans on it."""

    row: int  # its row of the bank
    file: str  # the font file it was read from
    family: str
    style: str
    license: str  # the corpus manifest's license tag (e.g. OFL-1.1)
    weight: float  # its share of the kNN + offset answer the learned correction starts from
    distance: float  # summed squared code distance to the references (the retrieval's order)


def bank_fonts(checkpoint: Path | None = None) -> list[dict] | None:
    """The rows of a transfer checkpoint's bank as training fonts (file, family, style, license), or None
    when they are not known (a checkpoint other than the shipped one, whose bank they describe)."""
    import csv

    if checkpoint is not None and Path(checkpoint).resolve() != default_transfer_checkpoint().resolve():
        return None
    path = Path(str(resources.files("glyph2vec") / "weights" / BANK_FONTS_FILE))
    if not path.exists():
        return None
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f, delimiter="\t"))


def leaned_on(model, refs: np.ndarray, ref_chars: list[str], fonts: list[dict] | None) -> list[BankFont]:
    """The training fonts a latent transfer model's output for these references leans on: the K bank
    fonts it retrieves (nearest first), each weighing 1/K in the answer its correction starts from.
    ``fonts``: the bank's rows (:func:`bank_fonts`); [] for a model without a bank or rows unknown."""
    if not isinstance(model, LatentTransferModel) or not fonts or len(fonts) != model.bank_q.shape[0]:
        return []
    x = torch.as_tensor(refs, dtype=torch.float32)[:, None]
    ref_idx = torch.tensor([model.cfg.chars.index(c) for c in ref_chars])
    with torch.no_grad():
        rows, dist = model.retrieve(model.encode(x), ref_idx)
    k = len(rows)
    return [BankFont(int(r), fonts[int(r)]["file"], fonts[int(r)]["family"], fonts[int(r)]["style"],
                     fonts[int(r)]["license"], 1.0 / k, float(d)) for r, d in zip(rows, dist)]


def use_threads(n: int | None = None) -> None:
    """Let torch use ``n`` threads (default: the CPUs this process may use, on every platform)."""
    from ..parallel import usable_cpus

    torch.set_num_threads(n or usable_cpus())


def load_transfer_model(checkpoint: Path | None = None):
    """The transfer model of a checkpoint (default: the shipped one), whichever kind it holds."""
    from .checkpoint import load_checkpoint

    return load_checkpoint(checkpoint or default_transfer_checkpoint(), TRANSFER_KINDS)[0]


def curves_of(model, image: np.ndarray, refine_steps: int = 0) -> torch.Tensor:
    """One glyph image (S, S) -> its curve parameters (v, p, 6): encoded, then refined ``refine_steps``."""
    P = encode(model, image[None])
    return refine(model, P, image[None], refine_steps)[0]


@torch.no_grad()
def encode(model, images: np.ndarray) -> torch.Tensor:
    """images (N, S, S) in [0, 1] -> params (N, v, p, 6)."""
    x = torch.as_tensor(images, dtype=torch.float32)[:, None]
    return model(x)


#: Adam learning rate of test-time refinement per training field, chosen by measurement on
#: val glyphs (vector IoU at 256 after 100 steps): for the exact field 5e-3 beat 2e-3 (52 glyphs,
#: 0.910 vs 0.903); for the distance field, which is invariant to the scale of P, 4e-2 gave 0.958
#: against 0.935 / 0.945 / 0.951 / 0.955 at 2e-3 / 5e-3 / 1e-2 / 2e-2 (52 glyphs; an intermediate
#: checkpoint of the shipped run, its step 2500).
REFINE_LR = {"exact": 5e-3, "distance": 4e-2, "relaxed": 5e-3}


def _fit_to_images(model, start: torch.Tensor, decode, images: np.ndarray, steps: int, lr: float) -> torch.Tensor:
    """``start`` optimised for ``steps`` Adam steps at ``lr`` so that ``decode(start)`` (curve parameters,
    (N, v, p, 6)) draws ``images`` (N, S, S) through the model's differentiable training field."""
    if steps <= 0:
        return start
    size = images.shape[-1]
    target = torch.as_tensor(images, dtype=torch.float32).reshape(len(images), -1)
    pts = implicit.pixel_centres(size, size)
    x = start.detach().clone().requires_grad_(True)
    opt = Adam(x, lr=lr)
    with torch.enable_grad():  # (callers decode under no_grad)
        for _ in range(steps):
            loss = ((model.occupancy(decode(x), pts) - target) ** 2).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
    return x.detach()


def refine(model, params: torch.Tensor, images: np.ndarray, steps: int, lr: float | None = None) -> torch.Tensor:
    """Test-time refinement: optimise params (N, v, p, 6) against the images through the
    model's differentiable training field for ``steps`` Adam steps (``lr``: REFINE_LR of
    the model's field unless given)."""
    lr = REFINE_LR[model.cfg.field] if lr is None else lr
    return _fit_to_images(model, params, lambda P: P, images, steps, lr)


#: Adam learning rate of test-time style refinement (the style vector f; BENCHMARKS.md, "Measured choices").
STYLE_REFINE_LR = 1.5e-2


@dataclass(frozen=True)
class Recognised:
    char: str  # the letter the classifier reads
    probability: float  # its softmax probability


@torch.no_grad()
def recognise(model, images: np.ndarray) -> list[Recognised]:
    """The transfer model's classifier on glyphs (N, S, S) in the convention."""
    if model.classifier is None:
        raise InputError("this transfer model has no character classifier; name the reference's letter (--char)")
    probs = torch.softmax(model.classify(torch.as_tensor(images, dtype=torch.float32)[:, None]), dim=1)
    best = probs.max(dim=1)
    return [Recognised(model.classifier_chars[i], float(p)) for p, i in zip(best.values, best.indices)]


def refine_style(model, f: torch.Tensor, refs: torch.Tensor, ref_idx: torch.Tensor, steps: int,
                 lr: float = STYLE_REFINE_LR) -> torch.Tensor:
    """Test-time style refinement: optimise one style vector f (style,) so that every reference letter,
    decoded from f and its content vector, matches its image (R, 1, S, S) through the training field.
    Nothing that belongs to other letters changes."""
    if steps <= 0 or not model.cfg.disentangle:
        return f
    with torch.no_grad():
        h = model.content_codes()[ref_idx]  # (R, content)
    size = refs.shape[-1]
    target = refs.reshape(len(refs), -1)
    pts = implicit.pixel_centres(size, size)
    f = f.detach().clone().requires_grad_(True)
    opt = Adam(f, lr=lr)
    for _ in range(steps):
        P = model.decode(f.expand(len(refs), -1), h)
        loss = ((model.recon.occupancy(P, pts) - target) ** 2).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
    return f.detach()


#: Refinement steps that make the reference letters themselves follow their images.
FOLLOW_REF_STEPS = 20


def refine_code(recon, z: torch.Tensor, images: np.ndarray, steps: int, lr: float) -> torch.Tensor:
    """Test-time refinement of the references' own codes (R, latent) against their images (R, S, S)
    through the decoder and the model's training field, for ``steps`` Adam steps at ``lr``: a code
    that decodes closer to the reference retrieves and corrects from where the reference is."""
    return _fit_to_images(recon, z, recon.decode, images, steps, lr)


#: Refinement of the references' codes before retrieval and correction (:func:`refine_code`): steps and
#: Adam rate, chosen on evaluate transfer's 30 val fonts (``tools/code_refine_ab.py``; BENCHMARKS.md,
#: "Measured choices").
CODE_REFINE_STEPS = 30
CODE_REFINE_LR = 1e-2


@torch.no_grad()
def transfer_params(model, refs: np.ndarray, ref_chars: list[str], chars: str, refine_steps: int,
                    follow_refs: int = 0, timings: dict | None = None,
                    code_steps: int = CODE_REFINE_STEPS) -> dict[str, np.ndarray]:
    """References (R, S, S) of the letters ``ref_chars`` -> curve parameters of every char of ``chars``.

    One style vector for all references (their mean), refined for ``refine_steps``; a latent model's
    reference codes refined against their images for ``code_steps`` first (:func:`refine_code`); with
    ``follow_refs`` > 0 the reference letters themselves are then refined against their images
    for that many steps (the output follows the input where the model's shape cannot)."""
    timings = timings if timings is not None else {}
    unknown = [c for c in list(chars) + list(ref_chars) if c not in model.cfg.chars]
    if unknown:
        raise InputError(f"the model has no {unknown[0]!r} (it knows {model.cfg.chars})")
    t = time.perf_counter()
    x = torch.as_tensor(refs, dtype=torch.float32)[:, None]
    ref_idx = torch.tensor([model.cfg.chars.index(c) for c in ref_chars])
    idx = torch.tensor([model.cfg.chars.index(c) for c in chars])
    if isinstance(model, LatentTransferModel):  # retrieval + correction in the latent space
        if refine_steps > 0:
            raise InputError("--refine: the latent transfer model has no style vector to refine (use 0)")
        z = model.encode(x)
        z = refine_code(model.recon, z, refs, code_steps, CODE_REFINE_LR)
        timings["encode"] = time.perf_counter() - t
        t = time.perf_counter()
        P = model.recon.decode(model.codes_for(z, ref_idx, idx))
    elif model.cfg.disentangle:
        f = model.style_of(x).mean(dim=0, keepdim=True)  # (1, style)
        timings["encode"] = time.perf_counter() - t
        t = time.perf_counter()
        with torch.enable_grad():
            f = refine_style(model, f, x, ref_idx, refine_steps)
        timings["refine"] = time.perf_counter() - t
        t = time.perf_counter()
        P = model.decode(f.expand(len(idx), -1), model.content_codes()[idx])
    else:
        P = model.generate(x[:1].expand(len(idx), -1, -1, -1), idx)
    timings["decode"] = time.perf_counter() - t
    return _follow_references(model, {c: P[i].numpy() for i, c in enumerate(chars)}, refs, ref_chars, follow_refs,
                              timings)


def _follow_references(model, out: dict, refs: np.ndarray, ref_chars: list[str], steps: int, timings: dict) -> dict:
    """The reference letters' parameters refined against their own images for ``steps`` (the output follows
    the input where the model's shape cannot)."""
    if steps > 0:
        t = time.perf_counter()
        for k, c in enumerate(ref_chars):
            if c in out:
                with torch.enable_grad():
                    out[c] = refine(model.recon, torch.from_numpy(out[c])[None], refs[k:k + 1], steps)[0].numpy()
        timings["follow"] = time.perf_counter() - t
    return out


@torch.no_grad()
def family_params(model, refs: np.ndarray, ref_chars: list[str], chars: str, weights: list[int], rows: list[dict] | None,
                  timings: dict | None = None, learned: bool = True,
                  with_own: bool = False) -> tuple[int, dict[int, dict[str, np.ndarray]]]:
    """References of one font -> (their weight, estimated; {weight: curve parameters of every char}): the
    reference's own weight exactly as :func:`transfer_params` makes it, every other weight by the learned
    correction of :mod:`glyph2vec.models.family` (``learned`` False: by the analogy, the nearest training
    families' move between the two weights) added to each letter's code, cut back for a glyph it would
    thin away or fill (:data:`INK_STEP`). ``rows``: the bank's fonts
    (:func:`bank_fonts`); ``with_own``: the reference's own weight made too, asked for or not."""
    from .family import BankFamilies, nearest_fonts, reference_weight, weight_offset

    if not isinstance(model, LatentTransferModel):
        raise InputError("--weights needs the latent transfer model (its bank of training fonts)")
    if rows is None or len(rows) != model.bank_q.shape[0]:
        raise InputError("--weights: the fonts of this checkpoint's bank are not known (the shipped model's are)")
    fams = BankFamilies.from_rows(rows)
    x = torch.as_tensor(refs, dtype=torch.float32)[:, None]
    ref_idx = torch.tensor([model.cfg.chars.index(c) for c in ref_chars])
    idx = torch.tensor([model.cfg.chars.index(c) for c in chars])
    z = refine_code(model.recon, model.encode(x), refs, CODE_REFINE_STEPS, CODE_REFINE_LR)
    order = nearest_fonts(model, z, ref_idx)
    own = reference_weight(order, fams)
    codes = model.codes_for(z, ref_idx, idx)  # (N, latent)
    out = {}
    for w in sorted(set(weights) | {own}) if with_own else weights:
        if w == own:  # exactly what style-transfer makes of the references
            P = model.recon.decode(codes)
            out[w] = _follow_references(model, {c: P[i].numpy() for i, c in enumerate(chars)}, refs, ref_chars,
                                        FOLLOW_REF_STEPS, timings if timings is not None else {})
            continue
        if learned:
            n = len(idx)
            move = weight_shift_model()(codes, idx, torch.full((n,), float(own)), torch.full((n,), float(w)))
        else:
            move = weight_offset(model, order, fams, own, w)[0][idx]
        P = model.recon.decode(codes + _held_moves(model, codes, move, _ink_bounds(own, w)))
        out[w] = {c: P[i].numpy() for i, c in enumerate(chars)}
    return own, out


#: A weight one step (100) lighter than the reference's keeps at least INK_STEP[0] of each glyph's ink (its
#: area at 64 px), one step heavier at most INK_STEP[1] times it; k steps, those to the power k. The val
#: references' glyphs move within 0.59-0.90 (300 from 400) and 1.08-1.86 (700 from 400); a face far from
#: the training families' (a hairline handwriting face) moves much further by the same correction: its
#: light glyphs vanish, its bold ones fill. Beyond the bounds a glyph's move is cut back until it is within.
INK_STEP = (0.55, 1.5)
#: Halvings of the search for the share of a glyph's move that keeps it within its bounds.
HOLD_SEARCH = 6


def _ink_bounds(own: int, w: int) -> tuple[float, float]:
    """(least, most) ink of a glyph at weight ``w``, a share of its ink at the reference's weight ``own``."""
    steps = abs(w - own) / 100.0
    return (INK_STEP[0] ** steps, np.inf) if w < own else (0.0, INK_STEP[1] ** steps)


@torch.no_grad()
def _held_moves(model, codes: torch.Tensor, move: torch.Tensor, bounds: tuple[float, float]) -> torch.Tensor:
    """The weight moves of a font's codes (N, latent), each glyph's cut back (the largest share of it,
    searched by halving) where it would take the glyph's ink outside ``bounds`` (shares of its ink
    unmoved). The ink is read roughly first (one sample a pixel); the glyphs that are not within the
    bounds by INK_MARGIN there are read again, and searched, at INK_SUPERSAMPLE (a hairline's ink needs it)."""
    lo, hi = bounds

    def ink(z: torch.Tensor, samples: int = INK_SUPERSAMPLE) -> torch.Tensor:
        return 1.0 - implicit.exact_raster(model.recon.decode(z), INK_SIZE, supersample=samples).mean(dim=(1, 2))

    rough = ink(codes + move, 1) / ink(codes, 1).clamp_min(1e-6)
    k = torch.nonzero((rough < lo * INK_MARGIN) | (rough > hi / INK_MARGIN)).flatten()
    if len(k):
        base = ink(codes[k]).clamp_min(1e-6)
        r = ink(codes[k] + move[k]) / base
        out = (r < lo) | (r > hi)
        k, base = k[out], base[out]
    if not len(k):
        return move
    good, bad = torch.zeros(len(k)), torch.ones(len(k))  # no move is within; the whole move is not
    for _ in range(HOLD_SEARCH):
        mid = (good + bad) / 2
        r = ink(codes[k] + mid[:, None] * move[k]) / base
        ok = (r >= lo) & (r <= hi)
        good, bad = torch.where(ok, mid, good), torch.where(ok, bad, mid)
    held = move.clone()
    held[k] = good[:, None] * move[k]
    return held


#: The size the ink of a glyph is measured at (the model's raster), and its samples a pixel each way.
INK_SIZE, INK_SUPERSAMPLE = 64, 2
#: The factor by which a glyph's ink read roughly (one sample a pixel) must be within its bounds to be taken
#: as within.
INK_MARGIN = 1.25


def interpolate(model, image_a: np.ndarray, image_b: np.ndarray, steps: int) -> torch.Tensor:
    """The linear walk between two glyph images' latents: curve parameters (steps, v, p, 6), ends included."""
    with torch.no_grad():
        z = model.encoder(torch.from_numpy(np.stack([image_a, image_b]))[:, None])  # (2, latent)
        t = torch.linspace(0, 1, steps)[:, None]  # (steps, 1)
        return model.decode((1 - t) * z[0] + t * z[1])  # (steps, v, p, 6)


#: A recognised reference letter below this classifier probability is reported as uncertain.
LOW_CONFIDENCE = 0.5
