import numpy as np
import pytest

from glyph2vec.shapes import raster
from glyph2vec.shapes.curves import Curves
from glyph2vec.learning.dataset import (DatasetError, build_dataset, collect_font_paths, contact_sheet, load_dataset,
                               save_dataset)
from glyph2vec.fonts.read import open_fonts, render_font
from glyph2vec.jobs.export import export

from glyph2vec.learning.metrics import iou

from conftest import assert_valid_font


def ink_box(img):
    rows, cols = np.nonzero(img < 128)
    return rows.min(), rows.max() + 1, cols.min(), cols.max() + 1


def test_placement_baseline_cap_height_centring(box_font_factory):
    path, boxes = box_font_factory(chars="HIQ", widths={"I": 100}, descender_char="Q")
    g = render_font(open_fonts(path)[0], "HIQ", 64)
    # cap height 700 units -> 36 px, from row 12 to row 48 (the baseline)
    r0, r1, c0, c1 = ink_box(g.images[0])
    assert (r0, r1) == (12, 48)
    assert (c0 + c1) / 2 == pytest.approx(32, abs=0.5)  # centred
    r0, r1, c0, c1 = ink_box(g.images[1])
    assert (r0, r1) == (12, 48) and (c0 + c1) / 2 == pytest.approx(32, abs=0.5)
    r0, r1, _, _ = ink_box(g.images[2])  # descends 200 units = 10.3 px below the baseline
    assert r0 == 12 and r1 == 58
    assert g.images.dtype == np.uint8 and g.images.max() == 255 and g.images.min() == 0


def test_too_wide_font_is_scaled_down_as_a_whole(box_font_factory):
    path, _ = box_font_factory(chars="HW", widths={"W": 1500})
    g = render_font(open_fonts(path)[0], "HW", 64)
    hr0, hr1, _, _ = ink_box(g.images[0])
    wr0, wr1, wc0, wc1 = ink_box(g.images[1])
    assert wc1 - wc0 <= 62 and hr1 == 48 and wr1 == 48  # fits; baseline kept
    assert hr1 - hr0 < 36 and hr1 - hr0 == wr1 - wr0  # both glyphs shrink together


def test_written_font_renders_back_onto_its_field(shapes, tmp_path):
    from glyph2vec.outlines.policy import FOLLOWED, OutlineSettings

    curves = Curves({ch: shapes[ch] for ch in "HODBL"})
    # the mapping, at the precise fit, untidied (the tidy step would bring these unrelated shapes to one stem)
    export(curves, tmp_path / "g.ttf", settings=OutlineSettings(**FOLLOWED, tidy=None))
    assert_valid_font(tmp_path / "g.ttf")
    g = render_font(open_fonts(tmp_path / "g.ttf")[0], "HODBL", 64)
    for i, ch in enumerate("HODBL"):
        P = shapes[ch]
        # the dataset centres each glyph's ink box on x = 0; the test shapes are centred to the pixel
        field64 = raster.coverage(P, 64, supersample=16) >= 0.5
        font64 = (255 - g.images[i].astype(int)) >= 128
        # (the thin ring O: 0.9796 at the default tolerance of 6 units, one pixel's difference)
        assert iou(font64, field64) >= 0.975, ch


def test_skips_with_reasons_and_duplicates(box_font_factory, tmp_path):
    good, _ = box_font_factory("good.ttf", chars="AB")
    dup, _ = box_font_factory("dup.ttf", chars="AB")
    missing, _ = box_font_factory("missing.ttf", chars="A")
    empty, _ = box_font_factory("empty.ttf", chars="AB", empty=("B",))
    symbol, _ = box_font_factory("symbol.ttf", chars="AB", symbol=True)
    broken = tmp_path / "broken.ttf"
    broken.write_bytes(b"not a font at all")
    ds, rep = build_dataset([good, dup, missing, empty, symbol, broken], "AB", 32, jobs=1)
    assert rep.fonts_read == 6 and rep.kept == 1 and len(ds) == 1
    assert dict(rep.skipped) == {"duplicate": 1, "missing-char": 1, "empty-outline": 1, "symbol-font": 1,
                                 "unreadable": 1}
    assert "missing.ttf" in rep.examples["missing-char"] and "'B'" in rep.examples["missing-char"]
    assert "kept: 1" in rep.summary()


def test_round_trip_and_version_check(box_font_factory, tmp_path):
    path, _ = box_font_factory(chars="HI")
    ds, _ = build_dataset([path], "HI", 48, jobs=1)
    save_dataset(ds, tmp_path / "d.npz")
    back = load_dataset(tmp_path / "d.npz")
    assert back.chars == "HI" and back.size == 48 and back.paths == (str(path),)
    np.testing.assert_array_equal(back.images, ds.images)
    z = dict(np.load(tmp_path / "d.npz"))
    z["convention_version"] = np.array(99)
    np.savez(tmp_path / "old.npz", **z)
    with pytest.raises(DatasetError, match="convention version 99"):
        load_dataset(tmp_path / "old.npz")
    (tmp_path / "junk.npz").write_bytes(b"junk")
    with pytest.raises(DatasetError, match="junk.npz"):
        load_dataset(tmp_path / "junk.npz")
    sheet = contact_sheet(back, 4)  # one row a font, one column a character, a 1 px gutter
    assert sheet.shape == (49, 98)
    np.testing.assert_array_equal(sheet[:48, :48], ds.images[0, 0])
    np.testing.assert_array_equal(sheet[:48, 49:97], ds.images[0, 1])
    assert (sheet[48] == 200).all() and (sheet[:, 48] == 200).all()


def test_collect_paths(box_font_factory, tmp_path):
    a, _ = box_font_factory("a.ttf")
    (tmp_path / "sub").mkdir()
    b, _ = box_font_factory("sub/b.ttf")
    lst = tmp_path / "list.txt"
    lst.write_text("a.ttf\n# comment\n\nsub/b.ttf\n")
    assert collect_font_paths([tmp_path / "sub"]) == [b]
    assert collect_font_paths([lst]) == [a, b]
    with pytest.raises(DatasetError, match="nope"):
        collect_font_paths([tmp_path / "nope"])


def test_cli_build_and_show(box_font_factory, tmp_path):
    from click.testing import CliRunner
    from PIL import Image

    from glyph2vec.cli import main

    (tmp_path / "fonts").mkdir()
    box_font_factory("fonts/a.ttf", chars="AB")
    box_font_factory("fonts/b.ttf", chars="A")
    (tmp_path / "fonts" / "c.otf").write_bytes(b"garbage")
    out = tmp_path / "d.npz"
    r = CliRunner().invoke(main, ["dataset", "build", str(tmp_path / "fonts"), "--chars", "AB", "--size", "32",
                                  "--jobs", "1", "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert "fonts read: 3, kept: 1" in r.output and "skipped (missing-char): 1" in r.output
    assert "skipped (unreadable): 1" in r.output and "c.otf" in r.output
    ds = load_dataset(out)
    assert ds.images.shape == (1, 2, 32, 32)
    r = CliRunner().invoke(main, ["dataset", "build", str(tmp_path / "fonts"), "-o", str(out)])
    assert r.exit_code == 1 and "already exists" in r.output
    r = CliRunner().invoke(main, ["dataset", "show", str(out), "-o", str(tmp_path / "g.png")])
    assert r.exit_code == 0
    np.testing.assert_array_equal(np.asarray(Image.open(tmp_path / "g.png")), contact_sheet(ds, 16))
    r = CliRunner().invoke(main, ["dataset", "build", str(tmp_path / "nothing-here"), "-o", str(tmp_path / "x.npz")])
    assert r.exit_code == 1 and "nothing-here" in r.output and not (tmp_path / "x.npz").exists()


def test_collections_give_one_font_per_face(box_font_factory, tmp_path):
    from fontTools.ttLib import TTCollection, TTFont

    a, _ = box_font_factory("a.ttf", chars="AB")
    b, _ = box_font_factory("b.ttf", chars="AB", widths={"A": 500})
    coll = TTCollection()
    coll.fonts = [TTFont(str(a)), TTFont(str(b))]
    coll.save(str(tmp_path / "c.ttc"))
    ds, rep = build_dataset([tmp_path / "c.ttc"], "AB", 32, jobs=1)
    assert rep.kept == 2 and ds.paths == (f"{tmp_path / 'c.ttc'}#0", f"{tmp_path / 'c.ttc'}#1")
