"""The latent transfer model: its bank, retrieval, the correction that starts at kNN + offset, training
on codes through the one loop, checkpoints, and style-transfer with it."""
import numpy as np
import pytest
import torch
from click.testing import CliRunner

from glyph2vec.cli import main
from glyph2vec.shapes.curves import Curves
from glyph2vec.learning.dataset import build_dataset, save_dataset
from glyph2vec.models.inference import TRANSFER_KINDS
from glyph2vec.models.config import LatentTransferConfig, ReconConfig
from glyph2vec.models.latent import LatentTransferModel
from glyph2vec.models.recon import ReconModel
from glyph2vec.models.checkpoint import load_checkpoint, save_checkpoint
from glyph2vec.models.latent import families
from glyph2vec.jobs.export import export
from glyph2vec.learning.train import TrainConfig, train

from conftest import assert_valid_font

TINY = dict(width=8, blocks=(1, 1, 1, 1), latent=32, hidden=32, field="distance")
CHARS = "ODHBLJ"
WEIGHTS = (-0.04, -0.015, 0.0, 0.02, 0.045)  # each font's curves pushed out (bold) or in (light)


@pytest.fixture(scope="module")
def fonts(shapes, tmp_path_factory):
    """Five 'fonts' of the analytic shapes, from light to bold."""
    d = tmp_path_factory.mktemp("latentfonts")
    paths = []
    for k, w in enumerate(WEIGHTS):
        out = {}
        for ch, P in shapes.items():
            Q = np.array(P, dtype=np.float32)
            Q[..., 5] -= w * np.linalg.norm(Q[..., 3:5], axis=-1)
            out[ch] = Q
        paths.append(d / f"w{k}.ttf")
        export(Curves(out), paths[-1])
    ds, _ = build_dataset(paths, CHARS, 64, jobs=1)
    assert len(ds) == len(WEIGHTS)
    return ds


def tiny(**kw):
    return LatentTransferConfig(recon=ReconConfig(**TINY), chars=CHARS, ref_chars="ODH", neighbours=2, bank_dims=8,
                                width=32, layers=2, char_embed=4, classifier_width=4, **kw)


def test_bank_keeps_codes_of_low_rank_and_survives_a_checkpoint(tmp_path):
    torch.manual_seed(0)
    m = LatentTransferModel(tiny())
    z = torch.randn(7, len(CHARS), 6) @ torch.randn(6, 32) + 3.0  # codes of rank 6 < 8 components
    m.fill_bank(z)
    assert m.bank_q.dtype == torch.int8 and m.bank_q.shape == (7, len(CHARS), 8)
    err = float((m.bank() - z).abs().max() / z.abs().max())
    assert err < 0.02  # int8 steps only
    save_checkpoint(tmp_path / "m.pt", m, {}, half=True)
    back, _ = load_checkpoint(tmp_path / "m.pt", TRANSFER_KINDS)
    assert isinstance(back, LatentTransferModel) and back.bank_q.shape == m.bank_q.shape
    assert torch.allclose(back.bank(), m.bank(), atol=2e-2 * float(z.abs().max()))


def test_retrieval_pools_references_and_the_correction_starts_at_knn_offset():
    torch.manual_seed(0)
    m = LatentTransferModel(tiny()).eval()
    z = torch.randn(6, len(CHARS), 32)
    m.fill_bank(z)
    bank = m.bank()
    # a reference equal to font 3's O retrieves font 3 first, and its nearest other font second
    nn_idx = m.nearest(bank[3, :1], torch.tensor([0]))
    assert int(nn_idx[0]) == 3
    d = ((bank[:, 0] - bank[3, 0]) ** 2).sum(-1)
    d[3] = float("inf")
    assert int(nn_idx[1]) == int(d.argmin())
    excluded = m.nearest(bank[3, :1], torch.tensor([0]), exclude=torch.arange(6) == 3)
    assert 3 not in excluded.tolist()
    # two references: distances summed over both letters
    both = m.nearest(bank[2, :2], torch.tensor([0, 1]))
    assert int(both[0]) == 2
    # at initialisation the model is kNN + offset exactly; a reference letter keeps its own code
    idx = torch.arange(len(CHARS))
    ref = bank[3, 1:2] + 0.5
    out = m.codes_for(ref, torch.tensor([1]), idx)
    nn2 = m.nearest(ref, torch.tensor([1]))
    base = bank[nn2].mean(0) + (ref[0] - bank[nn2, 1].mean(0))
    keep = idx != 1
    assert torch.allclose(out[keep], base[keep], atol=1e-5)
    assert torch.allclose(out[1], ref[0])


def test_latent_model_trains_on_codes_through_the_one_loop_and_beats_its_start(fonts, tmp_path):
    torch.manual_seed(0)
    save_checkpoint(tmp_path / "r.pt", ReconModel(ReconConfig(**TINY)), {})
    logs = []
    cfg = tiny()
    tcfg = TrainConfig(steps=150, batch=64, lr=3e-3, lr_final=3e-4, val_every=150, val_glyphs=12, log_every=1,
                       warm_start=str(tmp_path / "r.pt"))
    train(cfg, tcfg, fonts, fonts, tmp_path / "run", log=logs.append)
    assert any("none of its own family" in line for line in logs)
    steps = [line for line in logs if line.startswith("step")]
    code = [float(line.split(" code ")[1].split()[0]) for line in steps]
    knn = [float(line.split(" knn ")[1].split()[0]) for line in steps]
    assert np.isclose(code[0], knn[0], rtol=1e-4)  # it starts as the baseline
    assert np.mean(code[-20:]) < 0.8 * np.mean(knn[-20:]), (code[-5:], knn[-5:])  # and learns past it
    model, blob = load_checkpoint(tmp_path / "run" / "last.pt", LatentTransferModel)
    assert model.bank_q.shape[0] == len(WEIGHTS) and blob["step"] == 150
    # resuming keeps the bank (no new encoding) and goes on
    logs2 = []
    train(cfg, tcfg, fonts, fonts, tmp_path / "run", resume=True, steps=160, log=logs2.append)
    assert not any(line.startswith("bank:") for line in logs2)
    assert load_checkpoint(tmp_path / "run" / "last.pt", LatentTransferModel)[1]["step"] == 160


def test_families_come_from_the_manifest_beside_the_fonts(tmp_path):
    (tmp_path / "train").mkdir()
    (tmp_path / "manifest.tsv").write_text("file\tfamily_key\na.ttf\tsans\nb.ttf\tsans\nc.ttf\tserif\n")
    paths = [str(tmp_path / "train" / n) for n in ("a.ttf", "b.ttf", "c.ttf", "d.ttf#1")]
    fam = families(paths)
    assert fam[0] == fam[1] == "sans" and fam[2] == "serif" and fam[3].endswith("d.ttf")


def test_style_transfer_runs_on_a_latent_checkpoint(fonts, tmp_path):
    from PIL import Image

    torch.manual_seed(0)
    m = LatentTransferModel(tiny()).eval()
    with torch.no_grad():
        m.fill_bank(m.recon.encoder(torch.from_numpy(fonts.floats()).flatten(0, 1)[:, None]).view(len(fonts), len(CHARS), -1))
    save_checkpoint(tmp_path / "t.pt", m, {})
    Image.fromarray(fonts.images[1, 0]).save(tmp_path / "O.png")
    base = ["style-transfer", str(tmp_path / "O.png"), "--checkpoint", str(tmp_path / "t.pt")]
    # untidied: an untrained model's glyphs come out in many pieces, which the tidy step's mending searches
    # for seconds (the tidy step has its own tests, and test_transfer runs it through this command)
    r = CliRunner().invoke(main, base + ["--no-tidy", "-o", str(tmp_path / "f.ttf")])
    assert r.exit_code == 0, r.output
    assert_valid_font(tmp_path / "f.ttf")
    r = CliRunner().invoke(main, base + ["--refine", "3", "-o", str(tmp_path / "g.ttf")])
    assert r.exit_code == 1 and "no style vector to refine" in r.output and not (tmp_path / "g.ttf").exists()


def test_evaluate_transfer_runs_on_a_latent_model_with_its_retrieval_rows(fonts):
    from glyph2vec.learning.evaluate import evaluate_transfer

    torch.manual_seed(0)
    m = LatentTransferModel(tiny()).eval()
    with torch.no_grad():
        m.fill_bank(m.recon.encoder(torch.from_numpy(fonts.floats()).flatten(0, 1)[:, None]).view(len(fonts), len(CHARS), -1))
    # rows, not outlines; the references' codes as the encoder gives them
    out = evaluate_transfer(m, fonts, fonts, None, n_fonts=2, few_shot=2, vector_fonts=0, code_steps=0)
    assert {"model_refine0", "code_knn_offset", "soft_knn_offset", "oracle_font"} <= set(out["rows"])
    # an untrained model is its kNN + offset row exactly (the reference letter included)
    rows = out["rows"]
    assert rows["model_refine0_reference_letter_as_generated"]["all"]["ssim"] == \
        pytest.approx(rows["code_knn_offset"]["all"]["ssim"], abs=1e-6)


def test_train_latent_cli(fonts, tmp_path):
    save_dataset(fonts, tmp_path / "d.npz")
    torch.manual_seed(0)
    save_checkpoint(tmp_path / "r.pt", ReconModel(ReconConfig(**TINY)), {})
    args = ["-q", "train", "latent", "--data", str(tmp_path / "d.npz"), "--val", str(tmp_path / "d.npz"),
            "--out", str(tmp_path / "run"), "--steps", "3", "--batch", "8", "--val-every", "3", "--val-glyphs", "6",
            "--base", str(tmp_path / "r.pt"), "--neighbours", "2", "--bank-dims", "8", "--mlp-width", "16",
            "--lambda-image", "1", "--pixels", "64"]
    r = CliRunner().invoke(main, args)
    assert r.exit_code == 0, r.output
    model, blob = load_checkpoint(tmp_path / "run" / "last.pt", LatentTransferModel)
    assert blob["step"] == 3 and model.cfg.neighbours == 2 and model.cfg.lambda_image == 1.0
    r = CliRunner().invoke(main, args)
    assert r.exit_code == 1 and "--resume" in r.output


def test_the_report_names_the_bank_fonts_the_output_leans_on(monkeypatch):
    """On a synthetic bank: the fonts reported are the K rows nearest the reference's code, nearest
    first, each weighing 1/K, with the rows' family and license; rows of another size are not trusted."""
    from glyph2vec.models import inference

    torch.manual_seed(0)
    m = LatentTransferModel(tiny()).eval()
    ref = torch.rand(1, 64, 64)
    with torch.no_grad():
        z = m.encode(ref[:, None])[0]  # (32,)
    # bank rows along one direction from the reference's code: row 3 at it, row 1 near, the rest far
    u, v = torch.randn(32), torch.randn(32)
    step = torch.tensor([9.0, 1.0, 6.0, 0.0, 12.0])[:, None, None]  # (F, 1, 1)
    letter = torch.arange(len(CHARS), dtype=torch.float32)[None, :, None]  # (1, C, 1)
    m.fill_bank(z + step * u + letter * v)  # rank 2: kept exactly but for int8 steps
    fonts = [{"file": f"f{k}.ttf", "family": f"Family {k}", "style": "Regular", "license": lic}
             for k, lic in enumerate(["OFL-1.1", "GPL", "OFL-1.1", "Apache-2.0", "LPPL"])]
    got = inference.leaned_on(m, ref.numpy(), ["O"], fonts)
    assert [f.row for f in got] == [3, 1] and [f.weight for f in got] == [0.5, 0.5]
    assert (got[0].family, got[0].license, got[1].license) == ("Family 3", "Apache-2.0", "GPL")
    assert got[0].distance <= got[1].distance
    assert inference.leaned_on(m, ref.numpy(), ["O"], fonts[:4]) == []  # rows of another bank
    assert inference.leaned_on(m, ref.numpy(), ["O"], None) == []


def test_the_shipped_bank_is_described_font_by_font():
    from glyph2vec.models.inference import bank_fonts, default_transfer_checkpoint

    rows = bank_fonts()
    model = load_checkpoint(default_transfer_checkpoint(), TRANSFER_KINDS)[0]
    assert len(rows) == model.bank_q.shape[0] == 2170  # the training fonts with all 94 characters
    assert {"file", "family", "style", "license"} <= set(rows[0]) and all(r["license"] for r in rows)
    assert bank_fonts("other.pt") is None  # another checkpoint's bank is not this one


def test_a_references_code_refined_against_its_image_decodes_closer_to_it():
    from glyph2vec.models.inference import default_transfer_checkpoint, refine_code
    from glyph2vec.shapes import implicit

    model = load_checkpoint(default_transfer_checkpoint(), TRANSFER_KINDS)[0]
    image = np.ones((1, 64, 64), np.float32)
    image[0, 12:48, 20:30] = 0.0  # an I, a stem of the convention's cap height
    pts = implicit.pixel_centres(64, 64)
    with torch.no_grad():
        z = model.encode(torch.from_numpy(image)[:, None])

        def loss(code):
            return float(((model.recon.occupancy(model.recon.decode(code), pts) - torch.from_numpy(image).reshape(1, -1))
                          ** 2).mean())

        refined = refine_code(model.recon, z, image, 30, 1e-2)
    assert loss(refined) < 0.8 * loss(z)
    assert torch.equal(refine_code(model.recon, z, image, 0, 1e-2), z)
