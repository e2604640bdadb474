"""Run under ``torchrun`` by test_distributed.py: a few steps of a tiny model through the one loop.

    torchrun --standalone --nproc_per_node 2 tests/ddp_worker.py DATA.npz OUT KIND
"""

import sys

import torch

from glyph2vec.learning.dataset import load_dataset
from glyph2vec.models.config import ReconConfig, TransferConfig
from glyph2vec.learning.train import TrainConfig, train

TINY = dict(width=8, blocks=(1, 1, 1, 1), latent=32, hidden=32, field="distance")
STEPS, BATCH = 6, 8


def configs(kind: str, chars: str):
    """(model config, train config) of the run both the test and the workers make."""
    tcfg = TrainConfig(steps=STEPS, batch=BATCH, lr=2e-3, lr_final=1e-3, val_every=3, val_glyphs=6, log_every=1,
                       pixels=256, threads=1)
    if kind == "recon":
        return ReconConfig(**TINY), tcfg
    # frozen encoder (BatchNorm in eval mode) and no classifier: nothing depends on the batch split
    return TransferConfig(recon=ReconConfig(**TINY), chars=chars, style=16, content=16, mlp_width=32,
                          classifier=False, content_font="content.ttf", frozen_base=True), tcfg


if __name__ == "__main__":
    data, out, kind = sys.argv[1:4]
    ds = load_dataset(data)
    torch.manual_seed(0)
    model_cfg, tcfg = configs(kind, ds.chars)
    train(model_cfg, tcfg, ds, ds, out, log=print)
