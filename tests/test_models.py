import pickle
from pathlib import Path

import numpy as np
import pytest
import torch
from click.testing import CliRunner
from PIL import Image

from glyph2vec.shapes import implicit
from glyph2vec.cli import main
from glyph2vec.shapes.curves import Curves
from glyph2vec.learning.dataset import GlyphDataset, build_dataset
from glyph2vec.models.checkpoint import CheckpointError, load_checkpoint, save_checkpoint, slim_checkpoint
from glyph2vec.models.config import ReconConfig, VAEConfig
from glyph2vec.models.recon import ReconModel
from glyph2vec.models.inference import default_checkpoint, refine
from glyph2vec.jobs.export import export
from glyph2vec.images.normalize import load_glyph_image
from glyph2vec.models.recon import tau_at
from glyph2vec.learning.metrics import ssim_batch
from glyph2vec.learning.train import TrainConfig, train

from conftest import assert_valid_font

TINY = dict(width=8, blocks=(1, 1, 1, 1), latent=32, hidden=32)


@pytest.fixture(scope="module")
def small_font(shapes, tmp_path_factory):
    path = tmp_path_factory.mktemp("ds") / "s.ttf"
    export(Curves(shapes), path)
    assert_valid_font(path)
    return path


@pytest.fixture(scope="module")
def small_ds(small_font):
    return build_dataset([small_font], "ODHBLJ", 64, jobs=1)[0]


@pytest.mark.parametrize("field", ["exact", "distance", "relaxed"])
def test_initial_field_is_not_saturated(field):
    torch.manual_seed(0)
    m = ReconModel(ReconConfig(field=field, **TINY)).eval()
    with torch.no_grad():
        occ = m.occupancy(m(torch.rand(4, 1, 64, 64)), implicit.pixel_centres(64, 64))
    linear = ((occ > 0.02) & (occ < 0.98)).float().mean()
    assert linear > 0.1, f"only {float(linear):.3f} of the canvas in the linear range"
    assert 0.05 < float((occ < 0.5).float().mean()) < 0.95  # neither all ink nor all paper


# exact on sampled pixels (0.27 of its first loss after 60 steps, 1.9 s; all pixels: 0.23, 6.9 s), relaxed
# on all of them (0.22, 3.7 s): each path of the loss once
@pytest.mark.parametrize("field,tau,pixels", [("exact", 0, 1024), ("relaxed", 0, 0), ("distance", 0.02, 1024)])
def test_loss_falls_in_the_first_steps(small_ds, tmp_path, field, tau, pixels):
    logs = []
    train(ReconConfig(field=field, **TINY), TrainConfig(steps=60, batch=8, lr=2e-3, lr_final=2e-3, val_every=60,
                                                         val_glyphs=6, log_every=5, tau_start=tau,
                                                         tau_end=tau / 10, pixels=pixels),
          small_ds, small_ds, tmp_path / "run", log=logs.append)
    losses = [float(l.split(" rec ")[1].split()[0]) for l in logs if l.startswith("step")]
    assert np.mean(losses[-3:]) < 0.6 * np.mean(losses[:2]), losses


def test_checkpoint_round_trip_and_resume(small_ds, tmp_path):
    out = tmp_path / "run"
    cfg = ReconConfig(**TINY)
    train(cfg, TrainConfig(steps=4, batch=4, val_every=2, val_glyphs=6, log_every=2), small_ds, small_ds, out,
          log=lambda s: None)
    model, blob = load_checkpoint(out / "last.pt", ReconModel)
    assert blob["step"] == 4 and model.cfg == cfg and len(blob["history"]) == 2
    # weights_only: the file is plain data
    torch.load(out / "last.pt", weights_only=True)
    # resume continues from step 4 with the stored configs
    train(ReconConfig(), TrainConfig(steps=6, batch=4, val_every=2, val_glyphs=6, log_every=2), small_ds, small_ds,
          out, resume=True, log=lambda s: None)
    model2, blob2 = load_checkpoint(out / "last.pt", ReconModel)
    assert blob2["step"] == 4  # the stored train_config (steps=4) wins: nothing left to do
    slim = tmp_path / "slim.pt"
    slim_checkpoint(out / "best.pt", slim, ReconModel)
    m3, b3 = load_checkpoint(slim, ReconModel)
    assert "optimizer" not in b3 and b3["state_dict"]["head.3.weight"].dtype == torch.float16
    x = torch.rand(2, 1, 64, 64)
    with torch.no_grad():
        np.testing.assert_allclose(m3(x), model(x), atol=0.05)


def test_tau_schedule():
    cfg = TrainConfig(steps=100, tau_start=0.04, tau_end=0.004, tau_until=0.5)
    taus = [tau_at(cfg, s) for s in range(100)]
    assert taus[0] == pytest.approx(0.04) and taus[49] == pytest.approx(0.004, rel=0.05)
    assert all(a > b for a, b in zip(taus[:49], taus[1:50])) and set(taus[50:]) == {0.0}
    assert tau_at(TrainConfig(), 0) == 0.0  # default: the hard field throughout


def test_cloned_primitives_keep_the_shape_and_fine_tuning_starts_from_weights(small_ds, tmp_path):
    torch.manual_seed(0)
    m = ReconModel(ReconConfig(field="distance", **TINY)).eval()
    x = torch.from_numpy(small_ds.floats()[0])[:, None]  # (6, 1, 64, 64)
    share = m.primitive_share(x)
    assert share.shape == (16,) and float(share.sum()) == pytest.approx(1.0)
    # kill every primitive but 0 and 1: they own everything
    with torch.no_grad():
        rows = 6 * implicit.N_FEATURES
        for i in range(2, 16):
            m.head[-1].bias[i * rows:(i + 1) * rows] = torch.tensor([0, 0, 0, 0, 0, 10.0] * 6)
            m.head[-1].weight[i * rows:(i + 1) * rows] = 0
    assert float(m.primitive_share(x)[2:].sum()) == 0.0
    before = m.reconstruct(x)["exact"]
    m.clone_primitives(range(2, 16), [0, 1] * 7, jitter=1e-3)
    after = m.reconstruct(x)["exact"]
    assert float((after - before).abs().mean()) < 1e-3  # the union of near-copies: the same glyph
    pts = implicit.pixel_centres(64, 64)
    with torch.no_grad():
        prim = implicit.primitive_field(m(x), pts)  # (6, N, 16)
    inside = prim.min(dim=-1).values <= 0
    owners = set(prim.argmin(dim=-1)[inside].tolist())
    assert len(owners) > 4  # copies own part of the ink now, so they get gradients
    # fine-tuning: the run starts from the saved weights and revives what is unused
    # (whose recorded cost the new run's totals continue from)
    save_checkpoint(tmp_path / "w.pt", m, {"history": [{"step": 9, "wall_total_s": 2000.0, "cpu_total_s": 1000.0}]})
    logs = []
    train(ReconConfig(field="distance", **TINY), TrainConfig(steps=1, batch=2, lr=0.0, lr_final=0.0, val_every=1,
                                                             val_glyphs=6, init=str(tmp_path / "w.pt"),
                                                             revive_below=0.01),
          small_ds, small_ds, tmp_path / "ft", log=logs.append)
    assert any(l.startswith("weights from") for l in logs) and any("(unused: copy of)" in l for l in logs)
    _, blob = load_checkpoint(tmp_path / "ft" / "last.pt", ReconModel)
    row = blob["history"][-1]
    assert 1000.0 <= row["cpu_total_s"] < 1000.0 + 60 and row["wall_total_s"] == pytest.approx(2000.0 + row["wall_s"], abs=0.2)
    # one step at lr 0: the run's model is the cloned one (BatchNorm statistics aside)
    assert blob["history"][-1]["ssim_exact"] == pytest.approx(float(ssim_batch(after.numpy(), x[:, 0].numpy()).mean()),
                                                              abs=0.02)
    with pytest.raises(CheckpointError, match="different architecture"):
        train(ReconConfig(**dict(TINY, width=16)), TrainConfig(steps=1, init=str(tmp_path / "w.pt")),
              small_ds, small_ds, tmp_path / "ft2", log=logs.append)


@pytest.mark.filterwarnings("ignore:Detected pickle protocol")
def test_checkpoint_rejects_code_and_junk(tmp_path):
    class Evil:
        def __reduce__(self):
            return (print, ("pwned",))

    bad = tmp_path / "evil.pt"
    bad.write_bytes(pickle.dumps({"kind": "recon", "x": Evil()}))
    with pytest.raises(CheckpointError, match="evil.pt"):
        load_checkpoint(bad, ReconModel)
    with pytest.raises(CheckpointError, match="no such checkpoint"):
        load_checkpoint(tmp_path / "missing.pt", ReconModel)
    torch.save({"kind": "other"}, tmp_path / "other.pt")
    with pytest.raises(CheckpointError, match="not a glyph2vec"):
        load_checkpoint(tmp_path / "other.pt", ReconModel)


@pytest.mark.parametrize("field", ["exact", "distance"])
def test_refinement_lowers_the_loss(small_ds, field):
    torch.manual_seed(0)
    m = ReconModel(ReconConfig(field=field, **TINY)).eval()
    imgs = small_ds.floats()[0, :3]
    with torch.no_grad():
        P = m(torch.from_numpy(imgs)[:, None])
    pts = implicit.pixel_centres(64, 64)
    target = torch.from_numpy(imgs).reshape(3, -1)
    before = float(((m.occupancy(P, pts) - target) ** 2).mean())
    after = float(((m.occupancy(refine(m, P, imgs, 60), pts) - target) ** 2).mean())
    assert after < 0.7 * before


def test_the_shipped_checkpoint_carries_its_training_cost_through_slimming(tmp_path):
    model, blob = load_checkpoint(default_checkpoint(), ReconModel)
    assert blob["format_version"] == 1 and "config" in blob and "optimizer" not in blob
    # what all of its training stages cost travels with it, and survives re-slimming
    from glyph2vec.learning.train import training_cost_text
    cost = blob["training_cost"]
    assert cost["cpu_s"] == pytest.approx(sum(s["cpu_s"] for s in cost["stages"]))
    # the record covers the weights' own run, and all stages cost at least what the run's totals count
    assert cost["stages"][-1]["steps"] >= blob["step"] and cost["cpu_s"] >= blob["history"][-1]["cpu_total_s"]
    assert training_cost_text(cost).startswith(f"{len(cost['stages'])} training stages")
    slim_checkpoint(default_checkpoint(), tmp_path / "again.pt", ReconModel)
    assert load_checkpoint(tmp_path / "again.pt", ReconModel)[1]["training_cost"] == cost


def test_vectorize_writes_the_good_images_names_them_by_the_rule_and_lists_the_bad(tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    Image.open("examples/abeezee/O.png").save(src / "O.png")
    Image.open("examples/abeezee/H.png").save(src / "U+0048.png")
    (src / "broken.png").write_bytes(b"not an image")
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["vectorize", str(src), "-o", str(out), "--font", str(tmp_path / "f.ttf")])
    assert r.exit_code == 1  # one file failed
    assert "broken.png" in r.output and "not a readable image" in r.output and "Traceback" not in r.output
    assert sorted(p.name for p in out.iterdir()) == ["H_.svg", "O_.svg", "curves.json"]  # the naming rule
    from fontTools.ttLib import TTFont
    assert_valid_font(tmp_path / "f.ttf")
    cmap = TTFont(str(tmp_path / "f.ttf")).getBestCmap()
    assert ord("O") in cmap and ord("H") in cmap


def test_the_shipped_model_reconstructs_an_o_with_its_hole():
    model = load_checkpoint(default_checkpoint(), ReconModel)[0]
    img = load_glyph_image(Path("examples/abeezee/O.png"))
    with torch.no_grad():
        P = model(torch.from_numpy(img)[None, None])[0]
    from glyph2vec.shapes.raster import render
    rec = render(P, 64)
    ink_true, ink_rec = img < 0.5, rec < 0.5
    assert (ink_true & ink_rec).sum() / (ink_true | ink_rec).sum() > 0.7
    assert rec[30, 32] > 0.5  # the centre is paper, the ring is ink


def test_foreign_images_are_normalised(tmp_path):
    # a big RGBA image of a black square on transparency: ink box scaled to the cap height, on the baseline
    im = Image.new("RGBA", (300, 200), (0, 0, 0, 0))
    im.paste((0, 0, 0, 255), (100, 50, 200, 150))
    im.save(tmp_path / "sq.png")
    g = load_glyph_image(tmp_path / "sq.png")
    rows, cols = np.nonzero(g < 0.5)
    assert g.shape == (64, 64) and rows.max() + 1 == 48 and rows.max() - rows.min() + 1 == 36
    assert abs((cols.min() + cols.max() + 1) / 2 - 32) <= 0.5
    Image.new("L", (64, 64), 255).save(tmp_path / "blank.png")
    from glyph2vec.errors import InputError
    with pytest.raises(InputError, match="no ink"):
        load_glyph_image(tmp_path / "blank.png")


def test_train_cli_vae_and_recon(small_ds, tmp_path):
    from glyph2vec.learning.dataset import save_dataset
    from glyph2vec.models.vae import VAE

    save_dataset(small_ds, tmp_path / "d.npz")
    for kind, cls in (("vae", VAE), ("recon", ReconModel)):
        out = tmp_path / kind
        args = ["-q", "train", kind, "--data", str(tmp_path / "d.npz"), "--val", str(tmp_path / "d.npz"), "--out",
                str(out), "--steps", "3", "--batch", "4", "--width", "8", "--val-every", "3"]
        r = CliRunner().invoke(main, args)
        assert r.exit_code == 0, r.output
        model, blob = load_checkpoint(out / "best.pt", cls)
        assert blob["step"] == 3
        r = CliRunner().invoke(main, args)  # a second run into the same folder needs --resume
        assert r.exit_code == 1 and "--resume" in r.output
        r = CliRunner().invoke(main, args[:-6] + ["--steps", "5", "--resume", "--val-every", "3"])
        assert r.exit_code == 0, r.output
        assert load_checkpoint(out / "last.pt", cls)[1]["step"] == 5
    vae, _ = load_checkpoint(tmp_path / "vae" / "best.pt", VAE)
    assert vae.cfg.width == 8 and vae.cfg.beta == VAEConfig().beta  # the options (and the defaults) reached it
    # the VAE fine-tunes like the reconstruction model: its totals continue from the weights' cost
    ft = ["-q", "train", "vae", "--data", str(tmp_path / "d.npz"), "--val", str(tmp_path / "d.npz"), "--steps", "2",
          "--batch", "4", "--width", "8", "--val-every", "2"]
    blob = torch.load(tmp_path / "vae" / "last.pt", weights_only=True)
    blob["history"][-1]["cpu_total_s"] = 1000.0  # a costly start, so that the sum shows
    torch.save(blob, tmp_path / "vae" / "last.pt")
    r = CliRunner().invoke(main, ft + ["--out", str(tmp_path / "vae-ft"), "--init", str(tmp_path / "vae" / "last.pt")])
    assert r.exit_code == 0, r.output
    after = load_checkpoint(tmp_path / "vae-ft" / "last.pt", VAE)[1]
    assert after["train_config"]["init"].endswith("last.pt") and 1000.0 <= after["history"][-1]["cpu_total_s"] < 1060
    r = CliRunner().invoke(main, ft + ["--out", str(tmp_path / "vae-ft2"), "--init", str(tmp_path / "recon" / "last.pt")])
    assert r.exit_code == 1 and "not a glyph2vec vae checkpoint" in r.output and "Traceback" not in r.output
    with pytest.raises(CheckpointError, match="not a glyph2vec recon checkpoint"):
        load_checkpoint(tmp_path / "vae" / "best.pt", ReconModel)


def test_train_cli_fine_tuning_options(small_ds, tmp_path):
    from glyph2vec.learning.dataset import save_dataset

    save_dataset(small_ds, tmp_path / "d.npz")
    base = ["train", "recon", "--data", str(tmp_path / "d.npz"), "--val", str(tmp_path / "d.npz"), "--steps", "2",
            "--batch", "2", "--val-every", "2", "--threads", "1"]
    r = CliRunner().invoke(main, base + ["--out", str(tmp_path / "a"), "--width", "8", "--tau", "0.02", "0.002"])
    assert r.exit_code == 1 and "--field distance" in r.output and not (tmp_path / "a").exists()
    r = CliRunner().invoke(main, base + ["--out", str(tmp_path / "b"), "--width", "8", "--field", "distance",
                                         "--tau", "0.02", "0.002", "--pixels", "512", "--revive", "0.01"])
    assert r.exit_code == 0, r.output
    _, blob = load_checkpoint(tmp_path / "b" / "last.pt", ReconModel)
    assert blob["config"]["field"] == "distance" and blob["train_config"]["pixels"] == 512
    assert blob["train_config"]["tau_start"] == 0.02 and blob["train_config"]["revive_below"] == 0.01
    # fine-tuning a width-8 run with a width-16 model: a one-line error naming the checkpoint
    r = CliRunner().invoke(main, base + ["--out", str(tmp_path / "c"), "--width", "16",
                                         "--init", str(tmp_path / "b" / "last.pt")])
    assert r.exit_code == 1 and "last.pt" in r.output and "different architecture" in r.output
    assert "Traceback" not in r.output and len(r.output.strip().splitlines()) == 1


def test_training_against_high_resolution_targets(small_font, small_ds, tmp_path):
    hires = build_dataset([small_font], "ODHBLJ", 128, jobs=1)[0]
    torch.manual_seed(0)
    m = ReconModel(ReconConfig(field="distance", **TINY)).eval()
    x = torch.from_numpy(small_ds.floats()[0])[:, None]
    t = torch.from_numpy(hires.floats()[0])[:, None]
    # the same glyphs at 64 and 128 pixels give nearly the same loss for the same field
    with torch.no_grad():
        P = m(x)
        low, high = m.rec_loss(P, x), m.rec_loss(P, t)
    assert abs(float(low) - float(high)) < 0.25 * float(low)
    logs = []
    train(ReconConfig(field="distance", **TINY), TrainConfig(steps=60, batch=8, lr=2e-3, lr_final=2e-3,
                                                             val_every=60, val_glyphs=6, log_every=5, pixels=2048),
          small_ds, small_ds, tmp_path / "run", log=logs.append, target_ds=hires)
    losses = [float(l.split(" rec ")[1].split()[0]) for l in logs if l.startswith("step")]
    assert np.mean(losses[-3:]) < 0.6 * np.mean(losses[:2]), losses
    _, blob = load_checkpoint(tmp_path / "run" / "last.pt", ReconModel)
    assert blob["train_config"]["target_size"] == 128
    with pytest.raises(ValueError, match="128-pixel targets"):  # resuming without them
        train(ReconConfig(), TrainConfig(), small_ds, small_ds, tmp_path / "run", resume=True, steps=61,
              log=logs.append)
    other = build_dataset([small_font], "ODH", 128, jobs=1)[0]
    with pytest.raises(ValueError, match="same fonts and chars"):
        train(ReconConfig(), TrainConfig(steps=1), small_ds, small_ds, tmp_path / "run2", target_ds=other,
              log=logs.append)


def test_evaluation_reports_consistent_scores(shapes, tmp_path):
    from glyph2vec.learning.evaluate import evaluate_reconstruction, evaluate_vae
    from glyph2vec.jobs.figures import explain_sheet
    from glyph2vec.models.vae import VAE
    from glyph2vec.models.config import VAEConfig

    export(Curves(shapes), tmp_path / "s.ttf")
    ds, _ = build_dataset([tmp_path / "s.ttf"], "ODHBLJ", 64, jobs=1)
    hi, _ = build_dataset([tmp_path / "s.ttf"], "ODHBLJ", 128, jobs=1)
    model, _ = load_checkpoint(default_checkpoint(), ReconModel)
    m = evaluate_reconstruction(model, ds, hi, 6, refine_steps=5)
    # the shipped model reconstructs the analytic shapes (SSIM 0.95-0.98, L1 under 0.011 when measured)
    for key in ("model_trained", "model_exact", "vector", "refined_exact", "refined_vector"):
        assert m[key]["ssim"] > 0.93 and m[key]["l1"] < 0.015, (key, m[key])
    # refinement against the images brings the curves closer to them (0.962 -> 0.982 when measured)
    assert m["refined_exact"]["ssim"] > m["model_exact"]["ssim"] + 0.01
    # the exported vectors are the exact field's shape: their scores agree closely
    assert abs(m["vector"]["ssim"] - m["model_exact"]["ssim"]) < 0.03
    assert 0.5 < m["iou_vector"] <= 1.0 and m["glyphs"] == 6
    with pytest.raises(ValueError, match="same fonts"):
        evaluate_reconstruction(model, ds, GlyphDataset(hi.images[:, :2], hi.paths, "OD", 128), 6)
    v = evaluate_vae(VAE(VAEConfig(width=8)).eval(), ds, 6)
    assert v["ssim"] < m["model_exact"]["ssim"] - 0.2 and v["l1"] > 10 * m["model_exact"]["l1"]  # untrained: far off
    with torch.no_grad():
        P = model(torch.from_numpy(ds.floats()[0, :1])[:, None])[0]
    sheet = explain_sheet(ds.floats()[0, 0], P, 32)
    assert sheet.shape == (2 * 32 + 2, 9 * 34)  # input, reconstruction and 16 primitives, 9 a row
    from glyph2vec.shapes.raster import render

    np.testing.assert_allclose(sheet[:32, 34:66], render(P.numpy(), 32))  # the reconstruction
    alone = [sheet[r * 34:r * 34 + 32, c * 34:c * 34 + 32] for r in range(2) for c in range(9)][2:]
    union = np.min(np.stack(alone), axis=0)  # each primitive's ink; together they are the glyph
    assert np.abs(union - render(P.numpy(), 32)).mean() < 0.02


def test_potrace_baseline_traces_the_glyph():
    pytest.importorskip("potrace")
    from glyph2vec.learning.baselines import potrace_coverage

    img = load_glyph_image("examples/abeezee/O.png")
    for up in (1, 4):
        cov = potrace_coverage(img, 256, up) >= 0.5
        truth = np.asarray(Image.fromarray(np.uint8(img * 255)).resize((256, 256), Image.BICUBIC)) < 128
        assert (cov & truth).sum() / (cov | truth).sum() > 0.85


def test_refinement_adam_steps_like_torch_adam():
    import torch

    from glyph2vec.optim import Adam

    torch.manual_seed(0)
    target = torch.randn(5, 3)
    a = torch.randn(5, 3, requires_grad=True)
    b = a.detach().clone().requires_grad_(True)
    ours, theirs = Adam(a, lr=0.05), torch.optim.Adam([b], lr=0.05)
    for _ in range(30):
        for p, opt in ((a, ours), (b, theirs)):
            opt.zero_grad()
            ((p - target) ** 3).abs().sum().backward()
            opt.step()
    assert torch.allclose(a, b, atol=1e-6) and not torch.allclose(a, target.new_zeros(5, 3))


def test_vectorize_follows_the_image_unless_told_not_to(tmp_path):
    """The written outline follows the image (glyph2vec.images.follow); --no-follow writes the curves' own."""
    from glyph2vec.fonts.read import open_fonts, render_font

    src = tmp_path / "in"
    src.mkdir()
    for c in "OR":
        Image.open(f"examples/abeezee/{c}.png").save(src / f"{c}.png")
    ious = {}
    for flag in ([], ["--no-follow"]):
        font = tmp_path / f"f{len(flag)}.ttf"
        r = CliRunner().invoke(main, ["vectorize", str(src), "-o", str(tmp_path / f"o{len(flag)}"), "--font", str(font),
                                      *flag])
        assert r.exit_code == 0, r.output
        assert_valid_font(font)
        ious[bool(flag)] = []
        written = render_font(open_fonts(font)[0], "OR", 64)  # read back as the dataset reads fonts
        for k, c in enumerate("OR"):
            img = load_glyph_image(src / f"{c}.png") < 0.5
            cov = written.images[k] < 128
            ious[bool(flag)].append((img & cov).sum() / (img | cov).sum())
    # read back at the input's own 64 x 64 the followed outline is closer than the curves' own
    # (measured: O 0.991 / 0.977, R 0.985 / 0.925)
    assert min(ious[False]) > 0.97 and np.mean(ious[False]) > np.mean(ious[True]) + 0.01
