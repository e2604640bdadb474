"""LPIPS as an optional extra: loads the two weight files a user has, scores, refuses what is not them."""

import pytest
import torch
from click.testing import CliRunner

from glyph2vec.cli import main
from glyph2vec.learning.lpips import LPIPS, SCALE, SHIFT, STAGES, TORCHVISION_CONVS, LPIPSWeightsError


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
    # the distance of Zhang et al. (2018), computed here from the two files' own tensors: each weight
    # must have reached its layer (torchvision's feature indices, the lin layers in order)
    alex, lin = torch.load(a, weights_only=True), torch.load(b, weights_only=True)
    F = torch.nn.functional
    shift, scale = torch.tensor(SHIFT).view(1, 3, 1, 1), torch.tensor(SCALE).view(1, 3, 1, 1)
    fx, fy = ((2 * t.expand(-1, 3, -1, -1) - 1 - shift) / scale for t in (x, y))
    want = torch.zeros(3)
    for k, ((_, _, _, stride, pad, pool), idx) in enumerate(zip(STAGES, TORCHVISION_CONVS)):
        if pool:
            fx, fy = F.max_pool2d(fx, 3, 2), F.max_pool2d(fy, 3, 2)
        w, bias = alex[f"features.{idx}.weight"], alex[f"features.{idx}.bias"]
        fx, fy = F.relu(F.conv2d(fx, w, bias, stride, pad)), F.relu(F.conv2d(fy, w, bias, stride, pad))
        nx, ny = (f / (f.pow(2).sum(1, keepdim=True).sqrt() + 1e-10) for f in (fx, fy))
        want += ((nx - ny) ** 2 * lin[f"lin{k}.model.1.weight"]).sum(1).mean(dim=(1, 2))
    torch.testing.assert_close(d_diff, want, rtol=1e-4, atol=1e-7)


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
