import numpy as np
import pytest
import torch
from click.testing import CliRunner

from glyph2vec.cli import main
from glyph2vec.shapes.curves import Curves
from glyph2vec.learning.dataset import build_dataset, save_dataset
from glyph2vec.models.checkpoint import CheckpointError, load_checkpoint, save_checkpoint
from glyph2vec.models.config import ReconConfig, TransferConfig
from glyph2vec.models.recon import ReconModel
from glyph2vec.models.transfer import TransferModel
from glyph2vec.models.inference import transfer_params
from glyph2vec.jobs.export import export
from glyph2vec.learning.train import TrainConfig, train

from conftest import assert_valid_font

TINY = dict(width=8, blocks=(1, 1, 1, 1), latent=32, hidden=32, field="distance")
CHARS = "ODHBLJ"


@pytest.fixture(scope="module")
def two_fonts(shapes, tmp_path_factory):
    """Two 'fonts' of the analytic shapes: as they are, and a bolder copy (each curve pushed out)."""
    d = tmp_path_factory.mktemp("fonts")
    export(Curves(shapes), d / "content.ttf")
    bold = {}
    for ch, P in shapes.items():
        Q = np.array(P, dtype=np.float32)
        Q[..., 5] -= 0.03 * np.linalg.norm(Q[..., 3:5], axis=-1)  # offset every line outwards
        bold[ch] = Q
    export(Curves(bold), d / "bold.ttf")
    ds, _ = build_dataset([d / "content.ttf", d / "bold.ttf"], CHARS, 64, jobs=1)
    assert len(ds) == 2
    return ds


def tiny_cfg(**kw):
    return TransferConfig(recon=ReconConfig(**TINY), chars=CHARS, style=16, content=16, mlp_width=32,
                          classifier_width=4, content_font="content.ttf", **kw)


@pytest.mark.parametrize("kw", [{}, {"classifier": False}, {"disentangle": False}, {"frozen_base": True}])
def test_transfer_trains_through_the_one_loop(two_fonts, tmp_path, kw):
    logs = []
    cfg = tiny_cfg(**kw)
    train(cfg, TrainConfig(steps=40, batch=8, lr=2e-3, lr_final=2e-3, val_every=40, val_glyphs=6, log_every=1,
                           pixels=512), two_fonts, two_fonts, tmp_path / "run", log=logs.append)
    steps = [l for l in logs if l.startswith("step")]
    rec = [float(l.split(" rec ")[1].split()[0]) for l in steps]
    total = [float(l.split(" loss ")[1].split()[0]) for l in steps]
    assert np.mean(total[-10:]) < np.mean(total[:10]), total  # the loss falls (means of 10 batches of 8)
    if not cfg.frozen_base:  # (a frozen random base leaves L_rec where it is within 40 steps)
        assert np.mean(rec[-10:]) < np.mean(rec[:10]), rec  # L_rec falls
    names = set(steps[-1].split())
    assert ("cate" in names) == cfg.classifier and ("latent" in names) == cfg.disentangle
    model, blob = load_checkpoint(tmp_path / "run" / "best.pt", TransferModel)
    assert blob["config"]["chars"] == CHARS and model.cfg == cfg
    assert "ssim_exact" in blob["history"][-1]
    # the content font's glyphs travel in the checkpoint: generation needs nothing else
    assert float(model.content_glyphs.min()) < 0.5
    with pytest.raises(CheckpointError, match="not a glyph2vec recon"):
        load_checkpoint(tmp_path / "run" / "best.pt", ReconModel)


def test_warm_start_copies_the_reconstruction_model(two_fonts, tmp_path):
    torch.manual_seed(0)
    recon = ReconModel(ReconConfig(**TINY))
    save_checkpoint(tmp_path / "r.pt", recon, {"history": [{"cpu_total_s": 500.0}]})
    m = TransferModel(tiny_cfg())
    before = m.warm_start(tmp_path / "r.pt", load_checkpoint)
    assert before["cpu_total_s"] == 500.0
    for k, v in recon.state_dict().items():
        assert torch.equal(m.recon.state_dict()[k], v), k
    with pytest.raises(CheckpointError, match="does not fit"):
        TransferModel(TransferConfig(recon=ReconConfig(**dict(TINY, width=16)), chars=CHARS, style=16, content=16)
                      ).warm_start(tmp_path / "r.pt", load_checkpoint)


def test_style_refinement_only_moves_the_style_and_lowers_the_loss(two_fonts):
    from glyph2vec.shapes import implicit
    from glyph2vec.models.inference import refine_style

    torch.manual_seed(0)
    m = TransferModel(tiny_cfg()).eval()
    m.content_glyphs.copy_(torch.from_numpy(two_fonts.floats()[0])[:, None])
    refs = torch.from_numpy(two_fonts.floats()[1, :2])[:, None]  # two letters of the bold font
    idx = torch.tensor([0, 1])
    with torch.no_grad():
        f0 = m.style_of(refs).mean(0, keepdim=True)
    pts = implicit.pixel_centres(64, 64)

    def loss(f):
        with torch.no_grad():
            P = m.decode(f.expand(2, -1), m.content_codes()[idx])
            return float(((m.recon.occupancy(P, pts) - refs.reshape(2, -1)) ** 2).mean())

    weights = {k: v.clone() for k, v in m.state_dict().items()}
    f1 = refine_style(m, f0, refs, idx, 30)
    assert loss(f1) < loss(f0) and f1.shape == f0.shape
    assert all(torch.equal(v, m.state_dict()[k]) for k, v in weights.items())  # nothing else changed
    ref = two_fonts.floats()[1, :1]
    plain = transfer_params(m, ref, ["O"], CHARS, 5)
    out = transfer_params(m, ref, ["O"], CHARS, 5, follow_refs=5)
    assert sorted(out) == sorted(CHARS)

    def miss(P):  # the reference letter against its image
        with torch.no_grad():
            return float(((m.recon.occupancy(torch.from_numpy(P)[None], pts) - torch.from_numpy(ref).reshape(1, -1))
                          ** 2).mean())

    assert miss(out["O"]) < miss(plain["O"])  # following the reference brings its own letter closer to it
    assert all(np.array_equal(out[c], plain[c]) for c in CHARS if c != "O")  # the others are not touched


def test_style_transfer_cli_writes_a_valid_font(two_fonts, tmp_path):
    from fontTools.ttLib import TTFont
    from PIL import Image

    torch.manual_seed(0)
    m = TransferModel(tiny_cfg()).eval()
    m.content_glyphs.copy_(torch.from_numpy(two_fonts.floats()[0])[:, None])
    save_checkpoint(tmp_path / "t.pt", m, {})
    Image.fromarray(two_fonts.images[1, 0]).save(tmp_path / "O.png")
    # untidied: an untrained model's glyphs come out in many pieces, which the tidy step's mending searches for
    # seconds; the README's command runs the tidy step through this command (test_portability)
    base = ["style-transfer", str(tmp_path / "O.png"), "--checkpoint", str(tmp_path / "t.pt"), "--refine", "2",
            "--no-tidy"]
    r = CliRunner().invoke(main, base + ["-o", str(tmp_path / "f.ttf"), "--svg-dir", str(tmp_path / "svg"),
                                         "--preview", str(tmp_path / "p.png"), "--curves", str(tmp_path / "c.json")])
    assert r.exit_code == 0, r.output
    assert_valid_font(tmp_path / "f.ttf")
    assert set(TTFont(str(tmp_path / "f.ttf")).getBestCmap()) >= {ord(c) for c in CHARS} | {0x20, 0xA0}
    assert sorted(p.name for p in (tmp_path / "svg").iterdir()) == sorted(f"{c}_.svg" for c in CHARS)
    assert Image.open(tmp_path / "p.png").size[0] > 1000
    # nothing is overwritten without --force; a wrong suffix is a one-line error
    before = (tmp_path / "f.ttf").read_bytes()
    r = CliRunner().invoke(main, base + ["-o", str(tmp_path / "f.ttf")])
    assert r.exit_code == 1 and "already exists" in r.output and (tmp_path / "f.ttf").read_bytes() == before
    r = CliRunner().invoke(main, base + ["-o", str(tmp_path / "f.png")])
    assert r.exit_code == 1 and "unknown font type" in r.output and "Traceback" not in r.output
    # an unnamed reference is recognised by the classifier (an untrained one: low confidence, said so)
    Image.fromarray(two_fonts.images[1, 2]).save(tmp_path / "ref.png")
    r = CliRunner().invoke(main, ["style-transfer", str(tmp_path / "ref.png"), "--checkpoint", str(tmp_path / "t.pt"),
                                  "--refine", "0", "--no-tidy", "-o", str(tmp_path / "g.otf")])
    assert r.exit_code == 0, r.output
    assert "read as" in r.output
    assert_valid_font(tmp_path / "g.otf")
    r = CliRunner().invoke(main, ["style-transfer", str(tmp_path / "ref.png"), "--checkpoint", str(tmp_path / "t.pt"),
                                  "--char", "x", "-o", str(tmp_path / "h.ttf")])
    assert r.exit_code == 1 and "has no 'x'" in r.output and not (tmp_path / "h.ttf").exists()


def test_train_transfer_cli(two_fonts, tmp_path):
    save_dataset(two_fonts, tmp_path / "d.npz")
    torch.manual_seed(0)
    save_checkpoint(tmp_path / "r.pt", ReconModel(ReconConfig(**TINY)), {})
    args = ["-q", "train", "transfer", "--data", str(tmp_path / "d.npz"), "--val", str(tmp_path / "d.npz"),
            "--out", str(tmp_path / "run"), "--steps", "2", "--batch", "4", "--width", "8", "--val-every", "2",
            "--val-glyphs", "8", "--content-font", "content.ttf"]
    r = CliRunner().invoke(main, args + ["--recon", str(tmp_path / "r.pt")])
    # the CLI's model has the reconstruction defaults (latent 256): a tiny recon does not fit
    assert r.exit_code == 1 and "does not fit" in r.output and "Traceback" not in r.output
    r = CliRunner().invoke(main, args)
    assert r.exit_code == 0, r.output
    assert load_checkpoint(tmp_path / "run" / "last.pt", TransferModel)[1]["step"] == 2
    r = CliRunner().invoke(main, args[:-2] + ["--out", str(tmp_path / "run2"), "--content-font", "nope.ttf"])
    assert r.exit_code == 1 and "nope.ttf" in r.output
