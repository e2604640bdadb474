"""Paths that were untested: reconstruct, explain and evaluate through the command line, the choice of
the best checkpoint, the photo rule of large drawings, and which kerning a UFO's own pair overrides."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from click.testing import CliRunner
from PIL import Image

from glyph2vec.cli import main
from glyph2vec.images import normalize
from glyph2vec.learning.dataset import save_dataset
from glyph2vec.learning.train import TrainConfig, train
from glyph2vec.models.checkpoint import load_checkpoint
from glyph2vec.models.config import ReconConfig
from glyph2vec.models.recon import ReconModel

EXAMPLES = Path(__file__).parent.parent / "examples"


@pytest.fixture(scope="module")
def small_ds(shapes, tmp_path_factory):
    from glyph2vec.jobs.export import export
    from glyph2vec.learning.dataset import build_dataset
    from glyph2vec.shapes.curves import Curves

    path = tmp_path_factory.mktemp("paths") / "s.ttf"
    export(Curves(shapes), path)
    return build_dataset([path], "ODHBLJ", 64, jobs=1)[0]


def test_reconstruct_and_explain_write_what_the_shipped_model_sees(tmp_path):
    src = EXAMPLES / "abeezee" / "O.png"
    r = CliRunner().invoke(main, ["reconstruct", str(src), "--size", "256", "-o", str(tmp_path / "big.png")])
    assert r.exit_code == 0, r.output
    big = np.asarray(Image.open(tmp_path / "big.png").convert("L"), np.float32) / 255
    small = np.asarray(Image.open(src).convert("L"), np.float32) / 255
    # the 256 px reconstruction brought back to 64 px is the input's O: ink where it has ink
    back = big.reshape(64, 4, 64, 4).mean(axis=(1, 3))
    assert ((back < 0.5) == (small < 0.5)).mean() > 0.97
    assert (big < 0.5).any() and (big[big.shape[0] // 2, big.shape[1] // 2] > 0.5)  # the counter is open
    r = CliRunner().invoke(main, ["explain", str(src), "--size", "32", "-o", str(tmp_path / "x.png")])
    assert r.exit_code == 0, r.output
    sheet = np.asarray(Image.open(tmp_path / "x.png").convert("L"))
    assert sheet.shape == (2 * 32 + 2, 9 * 34)
    assert np.abs(sheet[:32, :32].astype(float) / 255 - small[::2, ::2]).mean() < 0.05  # the input, first


def test_evaluate_recon_reports_the_same_scores_it_writes(small_ds, tmp_path):
    save_dataset(small_ds, tmp_path / "d.npz")
    torch.manual_seed(0)
    from glyph2vec.models.checkpoint import save_checkpoint

    save_checkpoint(tmp_path / "m.pt", ReconModel(ReconConfig(width=8, blocks=(1, 1, 1, 1), latent=32, hidden=32)), {})
    r = CliRunner().invoke(main, ["evaluate", "recon", "--data", str(tmp_path / "d.npz"), "--checkpoint",
                                  str(tmp_path / "m.pt"), "--glyphs", "4", "--json", str(tmp_path / "m.json")])
    assert r.exit_code == 0, r.output
    printed, written = json.loads(r.output[r.output.index("{"):]), json.loads((tmp_path / "m.json").read_text())
    assert printed == written and written["glyphs"] == 4
    assert 0.0 <= written["model_exact"]["ssim"] <= 1.0 and written["model_exact"]["l1"] > 0


def test_the_best_checkpoint_is_the_best_validation_not_the_last(small_ds, tmp_path, monkeypatch):
    """best.pt is the step whose validation scored highest by the model's selection metric."""
    from glyph2vec.learning import train as loop

    scores = iter([0.5, 0.9, 0.7])  # validations at steps 2, 4, 6: the second is the best
    real = loop.evaluate_model
    monkeypatch.setattr(ReconModel, "selection_metric", "picked")

    def scored(*args, **kwargs):
        return {**real(*args, **kwargs), "picked": next(scores)}

    monkeypatch.setattr(loop, "evaluate_model", scored)
    torch.manual_seed(0)
    cfg = ReconConfig(width=8, blocks=(1, 1, 1, 1), latent=32, hidden=32)
    train(cfg, TrainConfig(steps=6, batch=4, val_every=2, val_glyphs=4), small_ds, small_ds, tmp_path / "run",
          log=lambda m: None)
    assert load_checkpoint(tmp_path / "run" / "best.pt", ReconModel)[1]["step"] == 4
    assert load_checkpoint(tmp_path / "run" / "last.pt", ReconModel)[1]["step"] == 6


def _drawing(noise: float, side: int = 600) -> np.ndarray:
    """An H drawn 400 px high, with Gaussian noise of ``noise`` gray levels (paper = 1)."""
    rng = np.random.default_rng(0)
    a = np.ones((side, side), np.float32)
    a[100:500, 150:230] = a[100:500, 370:450] = a[270:330, 150:450] = 0.0
    return np.clip(a + rng.normal(0, noise, a.shape), 0, 1).astype(np.float32)


def test_a_photo_is_followed_no_finer_than_the_least_detail():
    """The photo rule: a drawing noisier than TOO_NOISY_FOR_DETAIL is followed at LEAST_DETAIL, however
    many pixels it has; the same drawing clean, at as many times finer as it has pixels for (up to 8)."""
    clean = normalize.measure(_drawing(0.0), "H")
    noisy = normalize.measure(_drawing(0.06), "H")
    assert normalize.noise_level(noisy.gray) > normalize.TOO_NOISY_FOR_DETAIL > normalize.noise_level(clean.gray)
    assert normalize.detail_factor(clean, None) == 8
    assert normalize.detail_factor(noisy, None) == normalize.LEAST_DETAIL


def test_a_ufo_glyph_pair_wins_over_its_group_pair(tmp_path):
    """Kerning precedence as the UFO spec gives it: a glyph-glyph pair overrides a group pair."""
    import ufoLib2

    r = CliRunner().invoke(main, ["export", str(EXAMPLES / "shapes.json"), "-o", str(tmp_path / "k.ufo")])
    assert r.exit_code == 0, r.output
    font = ufoLib2.Font.open(tmp_path / "k.ufo")
    font.kerning.clear()
    font.groups.clear()
    font.groups["public.kern1.round"] = ["O", "D"]
    font.groups["public.kern2.straight"] = ["H", "L"]
    font.kerning[("public.kern1.round", "public.kern2.straight")] = -40
    font.kerning[("O", "H")] = 15  # the exception
    font.kerning[("O", "public.kern2.straight")] = -25  # a glyph-group pair, between the two
    font.save(tmp_path / "k.ufo", overwrite=True)
    from glyph2vec.fonts.ufo import read_ufo

    pairs = read_ufo(tmp_path / "k.ufo").pairs
    assert pairs[("O", "H")] == 15 and pairs[("O", "L")] == -25 and pairs[("D", "H")] == pairs[("D", "L")] == -40
