"""What the one training loop (:mod:`glyph2vec.learning.train`) hands every model kind.

A model kind is an ``nn.Module`` with

* ``kind`` (the checkpoint tag), ``Config`` (its config dataclass) and ``selection_metric``;
* ``sample(data, cfg, step, gen, device) -> batch``: a training batch (a dict) drawn with ``gen``;
  every tensor in it has one row per glyph of the batch (first dimension ``cfg.batch``), except the
  entries of :data:`SHARED_BATCH_KEYS` (under ``torchrun`` each process takes its rows);
* ``loss(batch) -> {"loss": total, name: term, ...}``: the weighted total and its named terms;
* ``val_batch(data, n, seed) -> batch``: a fixed validation batch holding ``"target"`` (N, S, S);
* ``predict(batch) -> {name: raster (N, S, S)}``: rasters scored against ``batch["target"]``.

``cfg`` is the loop's :class:`glyph2vec.learning.train.TrainConfig`; a model reads the fields it uses.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch


@dataclass(frozen=True)
class TrainData:
    """A glyph dataset as tensors, without a copy."""

    glyphs: torch.Tensor  # (F, C, 1, S, S) uint8, 255 = paper
    chars: str  # the C characters, in order
    paths: tuple  # the F fonts' source files
    targets: torch.Tensor | None = None  # (F, C, 1, T, T) uint8: the same glyphs at a higher T, or None

    @property
    def fonts(self) -> int:
        return self.glyphs.shape[0]

    def flat(self) -> torch.Tensor:
        """(F*C, 1, S, S) uint8 view."""
        return self.glyphs.flatten(0, 1)


def as_float(x: torch.Tensor, device) -> torch.Tensor:
    """uint8 images -> float32 in [0, 1] on ``device``."""
    return x.to(device).float() / 255.0


def glyph_val_batch(data: TrainData, n: int, seed: int) -> dict:
    """A fixed, seeded sample of ``n`` glyphs: each is its own input and target."""
    flat = data.flat()
    idx = torch.randperm(flat.shape[0], generator=torch.Generator().manual_seed(seed))[:n]
    return {"x": flat[idx], "target": flat[idx][:, 0]}


#: Batch entries that serve the whole batch (the sampled pixel set): not split between processes.
SHARED_BATCH_KEYS = ("pixels",)


def shard_batch(batch: dict, rank: int, world: int) -> dict:
    """Process ``rank``'s part of a global batch: the rows ``rank * B / world ...`` of every
    per-glyph tensor (B rows each), shared entries and non-tensors as they are."""
    if world == 1:
        return batch
    rows = {v.shape[0] for k, v in batch.items()
            if isinstance(v, torch.Tensor) and v.ndim and k not in SHARED_BATCH_KEYS}
    if len(rows) != 1:
        raise ValueError(f"batch tensors disagree on the batch size: {sorted(rows)}")
    (b,) = rows
    if b % world:
        raise ValueError(f"the batch ({b}) does not split into {world} equal parts")
    part = slice(rank * b // world, (rank + 1) * b // world)
    return {k: v[part] if isinstance(v, torch.Tensor) and v.ndim and k not in SHARED_BATCH_KEYS else v
            for k, v in batch.items()}
