"""The training loop's configuration (``train``'s options default to it); torch-free."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class TrainConfig:
    steps: int = 18000  # optimisation steps
    batch: int = 32  # glyphs per step
    lr: float = 5e-4  # Adam learning rate (the paper's 1e-4 trained slower here: TRAINING_NOTES.md)
    lr_final: float = 2e-5  # learning rate at the last step (cosine from lr)
    lambda_w: float = 0.1  # weight of L_W (relaxed field only)
    seed: int = 0  # seeds torch and the batch sampler
    val_every: int = 1000  # steps between validations
    val_glyphs: int = 1024  # validation glyphs (a fixed, seeded subset of val)
    log_every: int = 50  # steps between progress lines
    threads: int = 0  # torch threads on CPU (0: leave torch's default)
    tau_start: float = 0.0  # smoothing temperature of the "distance" field at step 0 (field units; 0: hard)
    tau_end: float = 0.0  # temperature reached (geometrically) at tau_until
    tau_until: float = 0.6  # fraction of the run after which the field is hard (tau = 0)
    pixels: int = 0  # pixel centres sampled per step for the loss (0: all of them)
    target_size: int = 0  # side of the loss targets: 0 = the input images; else a copy of the
    #   training set rendered at this size (same fonts and chars) is the target
    init: str = ""  # checkpoint whose weights start the run (fine-tuning); "" = fresh initialisation.
    #   Its recorded wall and CPU seconds count toward this run's wall_total_s / cpu_total_s
    revive_below: float = 0.0  # at the start, primitives owning less than this share of the inside pixels
    #   become copies of the used ones (round robin, most used first)
    revive_jitter: float = 0.005  # std of the noise added to the copies' constant terms
    warm_start: str = ""  # a reconstruction checkpoint whose encoder and M_param start a transfer model;
