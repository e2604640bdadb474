"""LPIPS as an optional extra: loads the two weight files a user has, scores, refuses what is not them."""

import pytest
import torch
from click.testing import CliRunner

from glyph2vec.cli import main
from glyph2vec.learning.lpips import LPIPS, STAGES, TORCHVISION_CONVS, LPIPSWeightsError


def _weights(tmp_path):
    """Files laid out as torchvision's AlexNet and lpips' alex.pth are (random values)."""
    torch.manual_seed(0)
    alex, lin = {}, {}
    for k, ((i, o, kk, *_), idx) in enumerate(zip(STAGES, TORCHVISION_CONVS)):
        alex[f"features.{idx}.weight"] = torch.randn(o, i, kk, kk) * 0.05
        alex[f"features.{idx}.bias"] = torch.zeros(o)
        lin[f"lin{k}.model.1.weight"] = torch.rand(1, o, 1, 1)
    alex["classifier.1.weight"] = torch.zeros(4, 4)  # torchvision's file holds the classifier too
    torch.save(alex, tmp_path / "alexnet.pth")
    torch.save(lin, tmp_path / "alex.pth")
    return tmp_path / "alexnet.pth", tmp_path / "alex.pth"


def test_lpips_from_the_two_files(tmp_path):
    a, b = _weights(tmp_path)
    m = LPIPS.from_files(a, b)
    x = torch.rand(3, 1, 64, 64)
    y = x.clone()
    y[:, :, 20:40, 20:40] = 1 - y[:, :, 20:40, 20:40]
    d_same, d_diff = m(x, x), m(x, y)
    assert d_same.shape == (3,) and torch.allclose(d_same, torch.zeros(3))
    assert (d_diff > 0).all()
    assert torch.allclose(m(x, y), m(y, x))  # symmetric


def test_lpips_refuses_other_files(tmp_path):
    a, b = _weights(tmp_path)
    with pytest.raises(LPIPSWeightsError, match="not the LPIPS AlexNet linear layers"):
        LPIPS.from_files(a, a)
    with pytest.raises(LPIPSWeightsError, match="no such weights file"):
        LPIPS.from_files(tmp_path / "nope.pth", b)
    (tmp_path / "junk.pth").write_bytes(b"junk")
    r = CliRunner().invoke(main, ["evaluate", "transfer", "--data", "x.npz", "--lpips", str(tmp_path / "junk.pth"),
                                  str(b)])
    assert r.exit_code == 1 and "junk.pth: not a weights file" in r.output and "Traceback" not in r.output


def test_scores_carry_lpips_when_given(tmp_path):
    import numpy as np

    from glyph2vec.learning.metrics import row_scores

    m = LPIPS.from_files(*_weights(tmp_path))
    rng = np.random.default_rng(0)
    pred, truth = rng.random((2, 3, 64, 64), dtype=np.float32), rng.random((2, 3, 64, 64), dtype=np.float32)
    with_lpips = row_scores(pred, truth, "ABc", "AB", m)
    assert with_lpips["upper"]["lpips"] > 0 and "lpips" not in row_scores(pred, truth, "ABc", "AB")["upper"]
    assert row_scores(truth, truth, "ABc", "AB", m)["all"]["lpips"] == pytest.approx(0.0, abs=1e-6)
