"""The one training loop under torchrun: 2 CPU processes (gloo) against one process at the same global batch."""

import os
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from glyph2vec.learning.dataset import save_dataset
from glyph2vec.models.recon import ReconModel
from glyph2vec.models.transfer import TransferModel
from glyph2vec.models.checkpoint import load_checkpoint
from glyph2vec.learning.train import train

import ddp_worker
from test_transfer import two_fonts  # noqa: F401 - the fixture

WORKER = Path(__file__).with_name("ddp_worker.py")


def _torchrun(data, out, kind):
    env = dict(os.environ, OMP_NUM_THREADS="1", PYTHONPATH=str(WORKER.parent))
    r = subprocess.run([sys.executable, "-m", "torch.distributed.run", "--standalone", "--nproc_per_node", "2",
                        str(WORKER), str(data), str(out), kind], capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 0, (r.stdout + r.stderr)[-3000:]
    return r.stdout


@pytest.mark.slow  # two torchrun processes start torch: run by `make test-slow` (and CI), not `make test`
@pytest.mark.parametrize("kind,cls,atol", [("transfer", TransferModel, 1e-5), ("recon", ReconModel, None)])
def test_two_processes_train_like_one(two_fonts, tmp_path, kind, cls, atol):  # noqa: F811
    data = tmp_path / "d.npz"
    save_dataset(two_fonts, data)
    log = _torchrun(data, tmp_path / "ddp", kind)
    # the loop compares the processes' weights at every validation: identical
    spreads = [float(l.rsplit(" ", 1)[1]) for l in log.splitlines() if "weights agree across 2 processes" in l]
    assert len(spreads) == 2 and max(spreads) == 0.0, log[-2000:]
    assert "x 2 processes" in log  # rank 0 logs, once
    assert sum("model:" in l for l in log.splitlines()) == 1
    torch.manual_seed(0)
    model_cfg, tcfg = ddp_worker.configs(kind, two_fonts.chars)
    train(model_cfg, tcfg, two_fonts, two_fonts, tmp_path / "one", log=lambda m: None)
    two, blob2 = load_checkpoint(tmp_path / "ddp" / "last.pt", cls)
    one, blob1 = load_checkpoint(tmp_path / "one" / "last.pt", cls)
    assert blob2["step"] == blob1["step"] == ddp_worker.STEPS
    # CPU seconds of both processes are counted: two busy processes spend more CPU than the wall time
    last2 = blob2["history"][-1]
    assert last2["cpu_total_s"] > last2["wall_total_s"], last2
    torch.manual_seed(0)
    start = cls(model_cfg)
    # the weights (parameters; BatchNorm's running statistics are buffers, not compared)
    moved = max(float((p1 - p0).detach().abs().max()) for p1, p0 in zip(one.parameters(), start.parameters()))
    diff = max(float((a - b).detach().abs().max()) for a, b in zip(one.parameters(), two.parameters()))
    assert moved > 1e-3  # the weights did train
    if atol is not None:
        # nothing depends on how the global batch is split: the same weights as one process
        assert diff <= atol, diff
    else:
        # recon: BatchNorm in training mode normalises each process's half batch (there is no
        # SyncBatchNorm on the CPU) and Adam's first steps follow the gradients' signs, so the two
        # processes agree with each other exactly and with one process only roughly (weights 0.017
        # apart after 6 steps, each 0.009 from the start, when measured): the validation scores of the
        # two runs agree (L1 0.290 against 0.263 when measured)
        l1_two, l1_one = blob2["history"][-1]["l1_exact"], blob1["history"][-1]["l1_exact"]
        assert abs(l1_two - l1_one) < 0.06, (l1_two, l1_one)
