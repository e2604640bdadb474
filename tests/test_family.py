"""A family from one reference: the weight analogy on a small synthetic bank, the names and weight classes
of each weight's font, and --weights' bad inputs."""

from pathlib import Path

import numpy as np
import pytest
import torch
from click.testing import CliRunner

from glyph2vec.cli import main
from glyph2vec.errors import InputError
from glyph2vec.fonts.metadata import fs_selection, style_link, weight_class
from glyph2vec.models.family import BankFamilies, reference_weight, weight_offset

REF = Path(__file__).parent.parent / "examples" / "reference" / "R.png"


class _Bank:
    """A stand-in for the latent model: a bank of codes (F, C, latent)."""

    def __init__(self, codes):
        self.codes = torch.as_tensor(codes, dtype=torch.float32)

    def bank(self):
        return self.codes


def _rows(spec):
    return [{"family_key": f, "weight": str(w), "italic": i} for f, w, i in spec]


def test_the_analogy_moves_as_the_nearest_families_move():
    rng = np.random.default_rng(0)
    spec = [("a", 400, "0"), ("a", 700, "0"), ("b", 400, "0"), ("b", 700, "0"), ("b", 700, "1"), ("c", 300, "0")]
    fams = BankFamilies.from_rows(_rows(spec))
    codes = rng.normal(size=(6, 3, 4))
    move = {"a": np.array([1.0, 0, 0, 0]), "b": np.array([0, 2.0, 0, 0])}
    codes[1] = codes[0] + move["a"]  # each family's bold: its regular moved
    codes[3] = codes[2] + move["b"]
    bank = _Bank(codes)
    assert fams.member(0, 700) == 1 and fams.member(2, 700) == 3 and fams.member(0, 300) is None
    assert fams.member(4, 400) is None  # an italic's family member is italic
    order = np.array([0, 2, 5, 1, 3, 4])
    off, used = weight_offset(bank, order, fams, 400, 700)
    assert used == [1, 3]
    np.testing.assert_allclose(off.numpy(), np.broadcast_to((move["a"] + move["b"]) / 2, (3, 4)), atol=1e-6)
    off1, used1 = weight_offset(bank, order, fams, 400, 700, families=1)  # the nearest family alone
    np.testing.assert_allclose(off1.numpy()[0], move["a"], atol=1e-6)
    assert torch.count_nonzero(weight_offset(bank, order, fams, 400, 400)[0]) == 0
    with pytest.raises(InputError, match="both weight 400 and 900"):
        weight_offset(bank, order, fams, 400, 900)
    assert reference_weight(order, fams, voters=3) == 400
    assert reference_weight(np.array([5, 5, 0]), fams, voters=3) == 300
    with pytest.raises(InputError, match="no families"):
        BankFamilies.from_rows([{"file": "x.ttf"}])


@pytest.mark.parametrize("style,weight,bold,names", [
    ("Regular", 400, False, ("F", "Regular", {})),
    ("Bold", 700, True, ("F", "Bold", {})),
    ("Light", 300, False, ("F Light", "Regular", {"typographicFamily": "F", "typographicSubfamily": "Light"})),
    ("SemiBold", 600, False, ("F SemiBold", "Regular", {"typographicFamily": "F", "typographicSubfamily": "SemiBold"})),
    ("ExtraBold Italic", 800, False, ("F ExtraBold", "Italic",
                                      {"typographicFamily": "F", "typographicSubfamily": "ExtraBold Italic"})),
])
def test_weight_classes_and_style_linking(style, weight, bold, names):
    assert weight_class(style) == weight
    assert bool(fs_selection(style) & 0x20) == bold
    assert style_link("F", style) == names


@pytest.mark.parametrize("args,message", [
    (["--weights", "400,1000"], "outside 100-900"),
    (["--weights", "400,400"], "given twice"),
    (["--weights", "400,700", "--style", "Bold"], "--style does not go with --weights"),
    (["--weights", "400,700", "--preview", "p.png"], "--preview does not go with --weights"),
    (["--weights", "4x0"], "comma-separated integers"),
])
def test_bad_weights_are_usage_errors(tmp_path, args, message):
    r = CliRunner().invoke(main, ["style-transfer", str(REF), "-o", str(tmp_path / "fam"), *args])
    assert r.exit_code == 2 and message in r.output and "Traceback" not in r.output
    assert not (tmp_path / "fam").exists()


def test_a_family_of_two_weights(tmp_path):
    from fontTools.ttLib import TTFont

    out = tmp_path / "fam"
    r = CliRunner().invoke(main, ["style-transfer", str(REF), "-o", str(out), "--weights", "400,700",
                                  "--chars", "HIOno", "--family", "My Face"])
    assert r.exit_code == 0, r.output
    assert "the reference's weight: 400" in r.output
    assert sorted(p.name for p in out.iterdir()) == ["MyFace-Bold.ttf", "MyFace-Regular.ttf"]
    bold, regular = TTFont(str(out / "MyFace-Bold.ttf")), TTFont(str(out / "MyFace-Regular.ttf"))
    assert bold["OS/2"].usWeightClass == 700 and bold["head"].macStyle & 1 and bold["OS/2"].fsSelection & 0x20
    assert regular["OS/2"].usWeightClass == 400 and regular["name"].getDebugName(1) == "My Face"
    # the bold's stems are heavier: more ink in its I
    def ink(font):
        from fontTools.pens.areaPen import AreaPen

        gs = font.getGlyphSet()
        pen = AreaPen(gs)
        gs["I"].draw(pen)
        return abs(pen.value)
    assert ink(bold) > 1.2 * ink(regular)
    r = CliRunner().invoke(main, ["style-transfer", str(REF), "-o", str(out), "--weights", "400,700", "--chars", "HI",
                                  "--family", "My Face"])
    assert r.exit_code == 1 and "already exists" in r.output
    r = CliRunner().invoke(main, ["style-transfer", str(REF), "-o", str(tmp_path / "f.ttf"), "--weights", "400,700"])
    assert r.exit_code == 2 and "names the folder" in r.output


def _rings_and_h():
    from glyph2vec.shapes.curves import box, disc, glyph

    cy = -0.0625
    thin = {"O": glyph([disc(0, cy, 0.55) + disc(0, cy, 0.45, inside=False)]),
            "H": glyph([box(-0.5, -0.625, -0.4, 0.5), box(0.4, -0.625, 0.5, 0.5), box(-0.45, -0.1, 0.45, -0.02)])}
    thick = {"O": glyph([disc(0, cy, 0.58) + disc(0, cy, 0.3, inside=False)]),
             "H": glyph([box(-0.55, -0.625, -0.3, 0.5), box(0.3, -0.625, 0.55, 0.5), box(-0.45, -0.15, 0.45, 0.05)])}
    return thin, thick


def test_masters_moved_onto_another_field_are_compatible_and_fit_it(tmp_path):
    import subprocess
    import sys

    from fontTools.pens.areaPen import AreaPen
    from fontTools.ttLib import TTFont

    from glyph2vec.outlines.masters import _Edge, compatible, crossing, master_outlines
    from glyph2vec.fonts.variable import write_variable
    from glyph2vec.outlines.pipeline import fit_outlines
    from glyph2vec.outlines.tidy import contours_of
    from glyph2vec.outlines.policy import OutlineSettings

    thin, thick = _rings_and_h()
    s = OutlineSettings()
    default = fit_outlines(thin, s, jobs=1)
    fitted = fit_outlines(thick, s, jobs=1)
    bold = master_outlines(default, fitted)
    assert compatible([default, bold]) == []
    for k in bold:
        assert not crossing(bold[k].recording)
        assert np.allclose(bold[k].bounds, fitted[k].bounds, atol=2)  # the thick master's own outline
        assert bold[k].advance == fitted[k].advance
        edge = _Edge(fitted[k], fitted[k].x_shift)  # the ring's counter shrinks by 93 units a side
        assert edge.mismatch(bold[k].recording) < 0.01 * edge.area
        # the default's level and upright lines stay so, on the thick master's own whole-unit coordinates
        ons = {(p[0], p[1]) for c in contours_of(fitted[k].recording) for p in c if p[2] == "on"}
        for c0, c1 in zip(contours_of(default[k].recording), contours_of(bold[k].recording)):
            for (p, q), (u, v) in zip(zip(c0, c0[1:] + c0[:1]), zip(c1, c1[1:] + c1[:1])):
                if p[2] == q[2] == "on" and (p[0] == q[0] or p[1] == q[1]):
                    assert (u[0] == v[0]) if p[0] == q[0] else (u[1] == v[1]), (k, p, q, u, v)
        if k == "H":
            assert all((p[0], p[1]) in ons for c in contours_of(bold[k].recording) for p in c if p[2] == "on")

        def area(rec):
            pen = AreaPen()
            for op, pts in rec:
                getattr(pen, op)(*pts)
            return abs(pen.value)
        assert area(bold[k].recording) == pytest.approx(area(fitted[k].recording), rel=0.03)
    out = write_variable({400: default, 700: bold}, 400, tmp_path, "VF Test", {400: "Regular", 700: "Bold"}.get)
    r = subprocess.run([sys.executable, "-m", "fontTools.varLib.interpolatable", str(out["designspace"])],
                       capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.strip() == "", r.stdout
    vf = TTFont(str(out["variable"]))
    assert [(a.axisTag, a.minValue, a.defaultValue, a.maxValue) for a in vf["fvar"].axes] == [("wght", 400, 400, 700)]
    assert "gvar" in vf and len(out["masters"]) == 2
    from conftest import assert_valid_font

    assert_valid_font(out["variable"])


def test_crossings_are_found_on_long_straight_segments_and_not_where_contours_only_meet():
    from glyph2vec.outlines.masters import crossings

    bowtie = (("moveTo", ((0, 0),)), ("lineTo", ((1000, 1000),)), ("lineTo", ((1000, 0),)), ("lineTo", ((0, 1000),)),
              ("closePath", ()))
    assert np.allclose(crossings(bowtie), [[500, 500]])
    square = (("moveTo", ((0, 0),)), ("lineTo", ((0, 1000),)), ("lineTo", ((1000, 1000),)), ("lineTo", ((1000, 0),)),
              ("closePath", ()))
    assert len(crossings(square)) == 0
    bar = (("moveTo", ((-200, 450),)), ("lineTo", ((-200, 550),)), ("lineTo", ((1200, 550),)), ("lineTo", ((1200, 450),)),
           ("closePath", ()))
    assert len(crossings(square + bar)) == 4  # a bar through the square's two sides: two edges each


def test_variable_family_and_its_bad_inputs(tmp_path):
    r = CliRunner().invoke(main, ["style-transfer", str(REF), "-o", str(tmp_path / "v"), "--variable"])
    assert r.exit_code == 2 and "--variable needs --weights" in r.output
    r = CliRunner().invoke(main, ["style-transfer", str(REF), "-o", str(tmp_path / "v"), "--weights", "600,900",
                                  "--variable", "--chars", "HIO"])
    assert r.exit_code == 1 and "does not hold the reference's weight (400" in r.output
    assert not (tmp_path / "v").exists()
    r = CliRunner().invoke(main, ["style-transfer", str(REF), "-o", str(tmp_path / "v"), "--weights", "400,700",
                                  "--variable", "--chars", "HIOno"])
    assert r.exit_code == 0, r.output
    names = sorted(p.name for p in (tmp_path / "v").iterdir())
    assert names == ["Glyph2vecTransfer-Bold.ufo", "Glyph2vecTransfer-Regular.ufo", "Glyph2vecTransfer-VF.ttf",
                     "Glyph2vecTransfer-Variable.designspace"]


def test_interpolate_writes_a_variable_font_between_two_references(tmp_path):
    from fontTools.ttLib import TTFont

    other = REF.parent.parent / "abeezee" / "O.png"
    r = CliRunner().invoke(main, ["interpolate", str(REF), str(other), "--variable", "-o", str(tmp_path / "ab.otf")])
    assert r.exit_code == 2 and "variable TrueType font" in r.output
    r = CliRunner().invoke(main, ["interpolate", str(REF), str(other), "--variable", "--steps", "3",
                                  "-o", str(tmp_path / "ab.ttf")])
    assert r.exit_code == 0, r.output
    vf = TTFont(str(tmp_path / "ab.ttf"))
    assert [(a.axisTag, a.minValue, a.maxValue) for a in vf["fvar"].axes] == [("BLND", 0, 100)]
    assert [i.coordinates["BLND"] for i in vf["fvar"].instances] == [0, 50, 100]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ab.ttf"]  # its masters were built aside
    # --checkpoint is the transfer model that draws both fonts (it was silently ignored); --size has no
    # meaning for a font and says so
    (tmp_path / "bad.pt").write_bytes(b"not a checkpoint")
    r = CliRunner().invoke(main, ["interpolate", str(REF), str(other), "--variable", "--checkpoint",
                                  str(tmp_path / "bad.pt"), "-o", str(tmp_path / "c.ttf")])
    assert r.exit_code == 1 and "bad.pt" in r.output and not (tmp_path / "c.ttf").exists()
    r = CliRunner().invoke(main, ["interpolate", str(REF), str(other), "--variable", "--size", "256",
                                  "-o", str(tmp_path / "d.ttf")])
    assert r.exit_code == 2 and "--size" in r.output


def test_the_learned_correction_learns_a_family_move_and_round_trips(tmp_path):
    from glyph2vec.models.checkpoint import load_checkpoint, save_checkpoint
    from glyph2vec.models.config import WeightShiftConfig
    from glyph2vec.models.family import WeightShiftModel, family_pairs, train_weight_shift

    rng = np.random.default_rng(1)
    spec = [(f"f{k}", w, "0") for k in range(12) for w in (400, 700)]
    fams = BankFamilies.from_rows(_rows(spec))
    codes = rng.normal(size=(24, 3, 8)).astype(np.float32)
    move = np.array([0.5, -0.3, 0, 0, 0, 0, 0, 0.2], np.float32)
    codes[1::2] = codes[0::2] + move  # every family's bold: its regular moved alike
    bank = torch.as_tensor(codes)
    assert len(family_pairs(fams)) == 24  # each family's two weights, both ways
    cfg = WeightShiftConfig(latent=8, chars=3, width=32, char_embed=4, steps=600, lr=3e-3)
    model = train_weight_shift(bank, fams, bank.reshape(-1, 8).mean(0), bank.reshape(-1, 8).std(0), cfg, log=lambda m: None)
    z = torch.as_tensor(rng.normal(size=(5, 8)).astype(np.float32))  # codes it has not seen
    c = torch.tensor([0, 1, 2, 0, 1])
    with torch.no_grad():
        up = model(z, c, torch.full((5,), 400.0), torch.full((5,), 700.0))
        down = model(z, c, torch.full((5,), 700.0), torch.full((5,), 400.0))
    assert np.abs(up.numpy() - move).mean() < 0.1 and np.abs(down.numpy() + move).mean() < 0.1
    save_checkpoint(tmp_path / "w.pt", model, {})
    back = load_checkpoint(tmp_path / "w.pt", WeightShiftModel)[0]
    with torch.no_grad():
        np.testing.assert_allclose(back(z, c, torch.full((5,), 400.0), torch.full((5,), 700.0)).numpy(), up.numpy(),
                                   atol=1e-6)


def test_a_weight_move_that_would_thin_glyphs_away_or_fill_them_is_cut_back():
    from glyph2vec.jobs.transfer import transfer_model
    from glyph2vec.models.inference import INK_SIZE, INK_SUPERSAMPLE, _held_moves, _ink_bounds, weight_shift_model
    from glyph2vec.shapes.implicit import exact_raster

    model = transfer_model()
    bank, letters = model.bank(), [model.cfg.chars.index(c) for c in "HOae"]
    codes = bank[:2, letters].reshape(-1, bank.shape[-1])
    idx = torch.tensor(letters * 2)

    def ink(z):
        return 1 - exact_raster(model.recon.decode(z), INK_SIZE, supersample=INK_SUPERSAMPLE).mean(dim=(1, 2))

    base = ink(codes)
    for own, w in ((400, 300), (400, 700)):  # the learned correction's move, four times over
        n = len(codes)
        move = 4 * weight_shift_model()(codes, idx, torch.full((n,), float(own)), torch.full((n,), float(w)))
        lo, hi = _ink_bounds(own, w)
        raw = ink(codes + move) / base
        assert ((raw < lo) | (raw > hi)).any()  # the move as it is takes some glyphs out of bounds
        held = _held_moves(model, codes, move, (lo, hi))
        r = ink(codes + held) / base
        assert ((r >= lo) & (r <= hi)).all()
        kept = torch.isclose(held, move).all(dim=1)  # a glyph within its bounds keeps its whole move
        assert torch.equal(kept, (raw >= lo) & (raw <= hi))


def test_a_glyph_whose_masters_do_not_match_keeps_the_reference_weights_outline_in_every_master():
    """matched(): a glyph whose masters differ in point structure (a square against a triangle) is given the
    reference weight's outline in every master, so the font interpolates; the others are left as they are."""
    from glyph2vec.outlines.masters import compatible, matched
    from glyph2vec.outlines.outline import GlyphOutline

    def shape(*pts):
        rec = (("moveTo", (pts[0],)), *(("lineTo", (p,)) for p in pts[1:]), ("closePath", ()))
        return GlyphOutline.from_recording(rec, 600)

    square, wide = shape((0, 0), (0, 500), (500, 500), (500, 0)), shape((0, 0), (0, 500), (560, 500), (560, 0))
    tri = shape((0, 0), (250, 500), (500, 0))
    masters = {400: {"a": square, "b": square}, 700: {"a": tri, "b": wide}}
    assert compatible(list(masters.values())) == ["a"]
    out, kept = matched(masters, 400)
    assert kept == ["a"] and out[700]["a"] is square and out[700]["b"] is wide and out[400] == masters[400]
    assert compatible(list(out.values())) == []
    assert matched(out, 400) == (out, [])
