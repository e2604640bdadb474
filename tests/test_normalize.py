"""Image normalisation (each step) and the failure behaviour users meet first."""
import struct
from pathlib import Path
import zlib

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image, ImageDraw, ImageFilter

from glyph2vec.images import normalize as nz
from glyph2vec.cli import main
from glyph2vec.files import char_from_stem, file_stem, write_atomic
from glyph2vec.errors import InputError


def letter_image(size=1000, box=(300, 200, 700, 800), bg=255, ink=0, mode="L"):
    im = Image.new(mode, (size, size), bg)
    ImageDraw.Draw(im).rectangle(box, fill=ink)
    return im


def test_naming_rule_reads_every_form_and_writes_names_that_cannot_clash():
    assert [char_from_stem(s) for s in ("A", "a", "A_", "U+0041", "uni0061", "u+0030", "7")] == \
        ["A", "a", "A", "A", "a", "0", "7"]
    assert char_from_stem("glyph") is None and char_from_stem("U+0020") is None  # a space names nothing
    stems = [file_stem(c) for c in "Aa0%"]
    assert stems == ["A_", "a", "0", "U+0025"] and len({s.casefold() for s in stems}) == 4


def test_polarity_background_and_specks():
    a = np.ones((100, 100), np.float32)
    a[30:70, 40:60] = 0.0
    inv, flipped = nz.fix_polarity(1.0 - a)
    assert flipped and np.array_equal(inv, a)
    assert not nz.fix_polarity(a)[1]
    # an uneven ground (a scan's shading) is flattened: the ink stays, the ground becomes paper
    shade = np.linspace(0.55, 1.0, 100, dtype=np.float32)[None, :].repeat(100, 0)
    flat = nz.flatten_background(a * shade)
    assert flat[50, 50] < 0.2 and (flat[:, :20] > 0.8).all()
    # a speck far smaller than the glyph is not ink
    b = a.copy()
    b[5, 5] = 0.0
    assert not nz.ink_mask(b)[5, 5] and nz.ink_mask(b)[50, 50]


def test_several_glyphs_blank_and_all_ink_are_refused():
    word = np.ones((100, 300), np.float32)
    word[20:80, 20:80] = 0
    word[20:80, 150:210] = 0
    with pytest.raises(InputError, match="2 glyphs side by side"):
        nz.measure(word, None, "w.png")
    with pytest.raises(InputError, match="no ink"):
        nz.measure(np.ones((64, 64), np.float32), None, "b.png")
    with pytest.raises(InputError, match="all ink"):
        nz.measure(np.zeros((64, 64), np.float32), None, "k.png")
    stencil = np.ones((100, 100), np.float32)  # a stencil O: two halves side by side, a letter's shape
    stencil[10:90, 10:47] = 0
    stencil[10:90, 53:90] = 0
    nz.measure(stencil, "O", "o.png")


def test_placement_one_scale_per_font_and_known_letters_on_the_baseline():
    # one font drawn at 1000 px: cap height 600 px; x-height 420; a descender letter 180 px below
    H = letter_image(box=(300, 200, 700, 799))
    x = letter_image(box=(300, 380, 700, 799))
    p = letter_image(box=(300, 380, 700, 979))
    out = nz.normalise([(nz.to_gray(im), ch, ch) for im, ch in ((H, "H"), (x, "x"), (p, "p"))])
    rows = [np.nonzero((o < 0.5).any(axis=1))[0] for o in out]
    assert rows[0][-1] + 1 == 48 and rows[1][-1] + 1 == 48  # H and x stand on the baseline
    assert rows[0][-1] - rows[0][0] + 1 == pytest.approx(36, abs=2)  # H is the cap height
    assert rows[1][-1] - rows[1][0] + 1 == pytest.approx(36 * 420 / 600, abs=2)  # x keeps its height
    assert rows[2][-1] + 1 > 52  # p descends below the baseline


def test_an_image_in_the_convention_passes_unchanged():
    from glyph2vec.shapes.curves import example_shapes
    from glyph2vec.shapes import raster

    g = raster.render(example_shapes()["D"], 64).astype(np.float32)
    assert np.array_equal(nz.normalise([(g, None, "D")])[0], g)


@pytest.mark.parametrize("kind", ["rgba", "palette", "i16", "one_bit", "jpeg_scan", "white_on_black", "gif", "svg",
                                  "tiny", "huge_margin"])
def test_reference_images_made_the_way_users_make_them(tmp_path, kind):
    path = tmp_path / f"H.{'svg' if kind == 'svg' else 'jpg' if kind == 'jpeg_scan' else 'gif' if kind == 'gif' else 'png'}"
    if kind == "rgba":
        im = Image.new("RGBA", (400, 400), (0, 0, 0, 0))
        ImageDraw.Draw(im).rectangle((100, 50, 300, 350), fill=(20, 20, 200, 255))
        im.save(path)
    elif kind == "palette":
        letter_image(400, (100, 50, 300, 350)).convert("P").save(path)
    elif kind == "i16":
        Image.fromarray((np.asarray(letter_image(400, (100, 50, 300, 350)), np.uint16) * 257)).save(path)
    elif kind == "one_bit":
        letter_image(400, (100, 50, 300, 350)).convert("1").save(path)
    elif kind == "jpeg_scan":
        im = letter_image(800, (200, 100, 600, 700), bg=235, ink=40).filter(ImageFilter.GaussianBlur(3))
        grad = np.linspace(0.8, 1.0, 800)[None, :]
        Image.fromarray(np.uint8(np.asarray(im) * grad)).save(path, quality=40)
    elif kind == "white_on_black":
        letter_image(400, (100, 50, 300, 350), bg=0, ink=255).save(path)
    elif kind == "gif":
        letter_image(200, (50, 20, 150, 180)).save(path)
    elif kind == "svg":
        path.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100">'
                        '<rect x="25" y="10" width="50" height="80" fill="black"/></svg>')
    elif kind == "tiny":
        letter_image(40, (15, 8, 24, 31)).save(path)
    elif kind == "huge_margin":
        letter_image(3000, (1400, 1300, 1600, 1700)).save(path)
    g = nz.normalise([(nz.read_image(path), "H", str(path))])[0]
    ink = g < 0.5
    rows, cols = np.nonzero(ink)
    assert g.shape == (64, 64) and rows.max() + 1 == pytest.approx(48, abs=1)
    assert rows.max() - rows.min() + 1 == pytest.approx(36, abs=2)
    assert abs((cols.min() + cols.max() + 1) / 2 - 32) <= 1
    assert ink.mean() > 0.05  # a solid block, not a hollow or a speck


def _png_header(w, h):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)) + \
        chunk(b"IDAT", zlib.compress(b"\x00" * 10)) + chunk(b"IEND", b"")


@pytest.mark.parametrize("content,message", [
    (None, "no such file"), (b"not an image", "not a readable image"), ("dir", "a folder"),
    (_png_header(100000, 100000), "too large"), (b"\x89PNG\r\n\x1a\n\x00\x00", "not a readable image"),
])
def test_bad_inputs_give_one_line_and_write_nothing(tmp_path, content, message):
    path = tmp_path / "A.png"
    if content == "dir":
        path.mkdir()
    elif content is not None:
        path.write_bytes(content)
    out = tmp_path / "out"
    for args in (["reconstruct", str(path), "-o", str(tmp_path / "big.png")],
                 ["style-transfer", str(path), "-o", str(tmp_path / "f.ttf")]):
        r = CliRunner().invoke(main, args)
        assert r.exit_code == 1, (args, r.output)
        assert message in r.output and "Traceback" not in r.output and len(r.output.strip().splitlines()) == 1
    assert not (tmp_path / "big.png").exists() and not (tmp_path / "f.ttf").exists() and not out.exists()


def test_vectorize_goes_on_past_bad_inputs_reports_clashes_and_cannot_escape(tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    letter_image(200, (50, 20, 150, 180)).save(src / "A.png")
    letter_image(200, (50, 20, 150, 180)).save(src / "U+0041.png")  # the same character twice
    letter_image(200, (50, 60, 150, 180)).save(src / "a.png")
    (src / "bad.png").write_bytes(b"junk")
    letter_image(200, (50, 20, 150, 180)).save(src / "..evil name.png")
    out = tmp_path / "out"
    r = CliRunner().invoke(main, ["vectorize", str(src), "-o", str(out), "--refine", "0"])
    assert r.exit_code == 1
    assert "bad.png" in r.output and "would write the same A_.svg" in r.output and "Traceback" not in r.output
    names = sorted(p.name for p in out.iterdir())
    assert names == ["A_.svg", "__evil_name.svg", "a.svg", "curves.json"]
    r = CliRunner().invoke(main, ["vectorize", str(src), "-o", str(tmp_path / "o2"), "--refine", "0", "--fail-fast"])
    assert r.exit_code == 1 and "would write the same" in r.output and not (tmp_path / "o2").exists()
    r = CliRunner().invoke(main, ["vectorize", str(src), "-o", str(out), "--refine", "0"])
    assert r.exit_code == 1 and "already exists" in r.output
    (tmp_path / "file").write_text("x")
    r = CliRunner().invoke(main, ["vectorize", str(src / "A.png"), "-o", str(tmp_path / "file" / "sub")])
    assert r.exit_code == 1 and "cannot create the folder" in r.output and "Traceback" not in r.output


def test_atomic_write_leaves_old_or_new(tmp_path, monkeypatch):
    import os
    import stat

    write_atomic(tmp_path / "y.svg", "y")
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE((tmp_path / "y.svg").stat().st_mode) == 0o666 & ~umask  # not private
    (tmp_path / "y.svg").unlink()
    path = tmp_path / "x.svg"
    path.write_text("old")

    def boom(*a):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        write_atomic(path, "new")
    assert path.read_text() == "old" and list(tmp_path.iterdir()) == [path]


def test_preprocess_shows_what_the_model_sees(tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    letter_image(500, (100, 50, 300, 450)).save(src / "H.png")
    letter_image(500, (100, 170, 300, 450)).save(src / "x.png")
    (src / "junk.png").write_bytes(b"junk")
    r = CliRunner().invoke(main, ["preprocess", str(src), "-o", str(tmp_path / "out")])
    assert r.exit_code == 1 and "junk.png" in r.output
    names = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert names == ["H_.png", "contact.png", "x.png"]
    x = np.asarray(Image.open(tmp_path / "out" / "x.png")) < 128
    rows = np.nonzero(x.any(axis=1))[0]
    assert rows[-1] + 1 == 48 and rows[-1] - rows[0] + 1 == pytest.approx(36 * 280 / 400, abs=2)  # one scale


def test_vectorize_reads_the_letter_of_unnamed_images(tmp_path):
    import shutil

    from fontTools.ttLib import TTFont

    src = tmp_path / "in"
    src.mkdir()
    examples = Path(__file__).parents[1] / "examples" / "abeezee"
    shutil.copy(examples / "A.png", src / "A.png")
    shutil.copy(examples / "R.png", src / "scan1.png")  # no letter in the name
    shutil.copy(examples / "A.png", src / "scan2.png")  # reads as A, which A.png already is
    r = CliRunner().invoke(main, ["vectorize", str(src), "-o", str(tmp_path / "o"), "--font", str(tmp_path / "f.ttf"),
                                  "--refine", "0"])
    assert r.exit_code == 0, r.output
    assert "scan1.png: read as 'R'" in r.output and "already is: left out of the font" in r.output
    cmap = TTFont(str(tmp_path / "f.ttf")).getBestCmap()
    assert cmap[ord("R")] == "R" and cmap[ord("A")] == "A"
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["A_.svg", "curves.json", "scan1.svg", "scan2.svg"]
    r = CliRunner().invoke(main, ["vectorize", str(src), "-o", str(tmp_path / "o2"), "--font", str(tmp_path / "g.ttf"),
                                  "--refine", "0", "--no-recognise"])
    assert r.exit_code == 0 and ord("R") not in TTFont(str(tmp_path / "g.ttf")).getBestCmap()


def test_images_of_one_frame_keep_their_own_heights_above_one_baseline():
    # six capitals drawn on one 400 px template (baseline at row 350, cap height 300 px); E bounces 20 px up
    boxes = {ch: (100, 50, 300, 350) for ch in "HFLTI"}
    boxes["E"] = (100, 30, 300, 330)
    images = [(np.asarray(letter_image(400, b), np.float32) / 255, ch, f"{ch}.png") for ch, b in boxes.items()]
    out = dict(zip(boxes, nz.normalise(images)))
    bottom = {ch: int(np.nonzero((g < 0.5).any(axis=1))[0].max()) for ch, g in out.items()}
    assert bottom["H"] == bottom["T"] == 47  # on the baseline (row 48 is the first below it)
    assert bottom["E"] == pytest.approx(47 - 20 * 36 / 300, abs=1)  # still 20 px (2.4 canvas px) up
    # the same glyphs cropped to their ink (no shared frame): each stands on the baseline
    cropped = [(g[30:360, 90:310] if ch == "E" else g[40:360, 90:310], ch, n) for g, ch, n in images]
    out = dict(zip(boxes, nz.normalise(cropped)))
    assert int(np.nonzero((out["E"] < 0.5).any(axis=1))[0].max()) == 47


def test_a_canvas_folder_in_the_convention_keeps_letters_that_hang_below_the_line():
    # 64 x 64 capitals in the convention (cap height 36 px, centred) whose design hangs 2 px below the
    # baseline (a chain's beads): they pass unchanged; moved 5 px down they are another frame, placed
    def caps(shift):
        return [(np.asarray(letter_image(64, (20, 12 + shift, 43, 47 + shift)), np.float32) / 255, ch, f"{ch}.png")
                for ch in "HEFLTI"]

    hanging = caps(2)
    for (g, _, _), o in zip(hanging, nz.normalise(hanging)):
        assert np.array_equal(o, g)
    for o in nz.normalise(caps(5)):
        assert int(np.nonzero((o < 0.5).any(axis=1))[0].max()) == 47  # stood on the baseline


def test_a_scans_ink_is_black_at_its_own_level_not_at_its_darkest_noise():
    # a 400 px bar drawn clean, then as a scan: grey ink (60) and paper (220) with noise (sigma 12)
    clean = np.asarray(letter_image(400, (100, 50, 300, 350)), np.float32) / 255
    rng = np.random.default_rng(0)
    scan = (60 + clean * 160 + rng.normal(0, 12, clean.shape)) / 255
    assert nz.noise_level(clean) == 0.0 and nz.noise_level(scan) > nz.NOISY
    flat = nz.flatten_background(scan.astype(np.float32))
    ink, paper = flat[clean < 0.5], flat[clean > 0.5]
    # the ink's median is black, so half grey is the edge: the bar keeps its width at the 0.5 threshold
    assert np.median(ink) < 0.05 and np.median(paper) > 0.95  # (its darkest noise as black left the ink at 0.2)
    cols = np.nonzero((flat < 0.5)[200])[0]
    assert abs(cols.max() - cols.min() + 1 - 201) <= 2


def test_block_reduce_is_the_blocks_max_and_min():
    from glyph2vec.images.normalize import block_reduce

    a = np.random.default_rng(3).random((12, 18)).astype(np.float32)
    for f in (1, 2, 3, 6):
        blocks = a.reshape(12 // f, f, 18 // f, f)
        assert np.array_equal(block_reduce(a, f), blocks.max(axis=(1, 3)))
        assert np.array_equal(block_reduce(a, f, np.minimum), blocks.min(axis=(1, 3)))


def _ink_rows(g):
    rows = np.nonzero((g < 0.5).any(axis=1))[0]
    return int(rows.min()), int(rows.max())


def test_a_frame_of_one_height_keeps_a_marks_height_whatever_each_images_width():
    """Frames of one height and baseline (a page cut into boxes as wide as each glyph): a quote drawn at the
    cap height stays there, a comma under the line; the letters set the scale and the baseline."""
    letters = {ch: letter_image(400, (100, 50, 300 - 10 * k, 350)).crop((0, 0, 320 - 12 * k, 400))
               for k, ch in enumerate("HFLTIE")}  # each its own width
    quote = letter_image(400, (40, 50, 60, 140)).crop((0, 0, 100, 400))  # cap height 300 px: top 50, baseline 350
    comma = letter_image(400, (40, 320, 60, 400)).crop((0, 0, 100, 400))  # from above the line to under it
    images = [(np.asarray(im, np.float32) / 255, ch, f"{file_stem(ch)}.png")
              for ch, im in [*letters.items(), ("'", quote), (",", comma)]]
    assert len({g.shape for g, _, _ in images}) > 1 and len({g.shape[0] for g, _, _ in images}) == 1
    out = dict(zip([ch for _, ch, _ in images], nz.normalise(images)))
    cap_px = 36  # the canvas cap height; the baseline: row 48
    assert _ink_rows(out["H"]) == (12, 47)
    top, bottom = _ink_rows(out["'"])
    assert top == pytest.approx(12, abs=1) and bottom == pytest.approx(12 + 90 * cap_px / 300, abs=1)
    top, bottom = _ink_rows(out[","])
    assert top == pytest.approx(48 - 30 * cap_px / 300, abs=1) and bottom == pytest.approx(48 + 50 * cap_px / 300, abs=1)


def test_a_cropped_mark_is_placed_where_the_training_fonts_put_it():
    """Cropped to its ink, a mark has lost where it sat: a quote goes near the cap height, a comma under the
    line, a hyphen between the baseline and the x-height (char_metrics.json's ``marks``)."""
    from glyph2vec.shapes.convention import char_metrics, glyph_metrics

    marks = glyph_metrics()
    assert all(c in marks for c in "'\",.-()") and "'" not in char_metrics()  # marks tell no scale
    letters = [(np.asarray(letter_image(400, (100, 50, 300, 350)), np.float32)[40:360, 90:310] / 255, ch, f"{ch}.png")
               for ch in "HFLTIE"]  # cropped capitals, cap height 300 px
    crops = {"'": (20, 90), ",": (20, 80), "-": (60, 40)}  # (width, height) in px
    images = letters + [(np.pad(np.zeros((h, w), np.float32), 15, constant_values=1.0), ch, f"{file_stem(ch)}.png")
                        for ch, (w, h) in crops.items()]
    out = dict(zip([ch for _, ch, _ in images], nz.normalise(images)))
    base, cap_px = 48, 36
    for ch in crops:
        top, bottom = _ink_rows(out[ch])
        assert bottom == pytest.approx(base - marks[ch]["bottom"] * cap_px, abs=1.5), ch
    assert _ink_rows(out["'"])[0] < base - 0.9 * cap_px and _ink_rows(out[","])[1] > base + 2
