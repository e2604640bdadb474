"""Alphabet sheets: one page of letters split into its glyphs (glyph2vec.images.sheet, vectorize on a sheet)."""
import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image, ImageDraw

from glyph2vec.images import sheet as sh
from glyph2vec.cli import main
from glyph2vec.errors import InputError

CAP = 100  # cap height of the drawn letters, pixels
STROKE = 16


def draw_letter(d: ImageDraw.ImageDraw, ch: str, x: int, base: int) -> None:
    """Crude letters of stems, bowls and dots, standing on ``base`` (the row's baseline)."""
    x_h = int(0.7 * CAP)
    if ch == "H":
        d.rectangle([x, base - CAP, x + STROKE, base], fill=0)
        d.rectangle([x + 54, base - CAP, x + 54 + STROKE, base], fill=0)
        d.rectangle([x, base - CAP // 2 - 8, x + 70, base - CAP // 2 + 8], fill=0)
    elif ch == "I":
        d.rectangle([x, base - CAP, x + STROKE, base], fill=0)
    elif ch == "i":  # a stem and its dot, apart
        d.rectangle([x, base - x_h, x + STROKE, base], fill=0)
        d.ellipse([x - 2, base - CAP - 4, x + STROKE + 2, base - CAP + 16], fill=0)
    elif ch == "o":
        d.ellipse([x, base - x_h, x + 70, base], fill=0)
        d.ellipse([x + STROKE, base - x_h + STROKE, x + 70 - STROKE, base - STROKE], fill=255)
    elif ch == "p":  # a bowl and a stem that descends 40 px below the baseline
        d.rectangle([x, base - x_h, x + STROKE, base + 40], fill=0)
        d.ellipse([x, base - x_h, x + 70, base], fill=0)
        d.ellipse([x + STROKE, base - x_h + STROKE, x + 70 - STROKE, base - STROKE], fill=255)
    elif ch == "l":
        d.rectangle([x, base - CAP - 5, x + STROKE, base], fill=0)
    else:
        raise KeyError(ch)


ROWS = ["HIi", "opl"]


def page(rows=ROWS, boxes=False, skew=0.0, specks=False, rules=False) -> np.ndarray:
    """A sheet of ``rows`` (paper = 1), letters 130 px apart, rows 200 px apart."""
    im = Image.new("L", (60 + 130 * max(map(len, rows)), 100 + 200 * len(rows)), 255)
    d = ImageDraw.Draw(im)
    for r, row in enumerate(rows):
        base = 170 + 200 * r
        for k, ch in enumerate(row):
            x = 50 + 130 * k
            draw_letter(d, ch, x, base)
            if boxes:  # a template's box around each letter, apart from the ink
                d.rectangle([x - 25, base - CAP - 35, x + 100, base + 55], outline=0, width=3)
    if rules:  # a template's guide lines: the baseline and the cap line of every row, through the letters
        for r in range(len(rows)):
            for y in (170 + 200 * r, 170 + 200 * r - CAP):
                d.line([(10, y), (im.width - 10, y)], fill=0, width=2)
    if specks:
        rng = np.random.default_rng(1)
        for _ in range(30):
            cx, cy = rng.integers(5, im.width - 5), rng.integers(5, im.height - 5)
            d.point([(cx, cy), (cx + 1, cy)], fill=0)
    if skew:
        im = im.rotate(skew, resample=Image.BICUBIC, expand=True, fillcolor=255)
    return np.asarray(im, np.float32) / 255.0


def test_a_page_splits_into_its_letters_in_reading_order_with_dots_and_descenders_kept():
    s = sh.split_sheet(page())
    assert [g.row for g in s.glyphs] == [0, 0, 0, 1, 1, 1]
    boxes = [g.box for g in s.glyphs]
    i_box = boxes[2]
    assert i_box[0] <= 170 - CAP  # the i's dot is part of the i (its box reaches the dot's top)
    assert i_box[1] - i_box[0] > CAP  # ... and its stem
    p_box = boxes[4]
    assert p_box[1] >= 370 + 38  # the p's descender stays with it, in its row
    cols = [(b[2] + b[3]) / 2 for b in boxes[:3]]
    assert cols == sorted(cols)  # left to right


@pytest.mark.parametrize("kind", ["boxes", "rules", "skew", "specks"])
def test_templates_skew_and_specks_find_the_same_letters(kind):
    plain = sh.split_sheet(page())
    s = sh.split_sheet(page(boxes=kind == "boxes", skew=2.0 if kind == "skew" else 0.0, specks=kind == "specks",
                            rules=kind == "rules"))
    assert [g.row for g in s.glyphs] == [g.row for g in plain.glyphs]
    if kind == "rules":  # the lines are gone; a letter standing on one loses at most the line's width
        assert s.rules_removed > 0
        for a, b in zip(s.glyphs, plain.glyphs):
            assert all(abs(x - y) <= 3 for x, y in zip(a.box, b.box)), (a.box, b.box)
            assert abs(int((a.gray < 0.5).sum()) - int((b.gray < 0.5).sum())) <= 0.06 * int((b.gray < 0.5).sum())
        # the p's stem crosses the baseline's rule: it stays whole through it
        p_ink = s.glyphs[4].gray < 0.5
        assert p_ink[:, :10].any(axis=1)[p_ink.any(axis=1)].all()
    if kind == "boxes":
        assert s.rules_removed > 0
        # the boxes are gone: each glyph's ink box is the letter's, not the box's
        for a, b in zip(s.glyphs, plain.glyphs):
            assert abs((a.box[1] - a.box[0]) - (b.box[1] - b.box[0])) <= 2
    if kind == "skew":
        assert s.skew == pytest.approx(2.0, abs=0.3)


def test_each_row_keeps_one_scale_and_baseline_and_descenders_go_below_it():
    s = sh.split_sheet(page())
    placed = [c for c, _ in sh.place_glyphs(s, list("HIiopl"))]
    bottoms = [int(np.nonzero((c < 0.5).any(axis=1))[0].max()) for c in placed]
    tops = [int(np.nonzero((c < 0.5).any(axis=1))[0].min()) for c in placed]
    assert bottoms[0] == bottoms[1] == bottoms[2]  # H, I, i on one baseline
    # o and l on the second row's, placed alike (within the o's overshoot, which real fonts have)
    assert abs(bottoms[3] - bottoms[0]) <= 1 and abs(bottoms[5] - bottoms[0]) <= 1
    assert bottoms[4] > bottoms[3] + 2  # the p descends below it
    assert tops[0] == tops[1]  # H and I one size (the row's one scale)
    assert tops[3] > tops[0] + 3  # o is x-height, shorter than H


def test_bad_pages_are_refused_with_one_line():
    with pytest.raises(InputError, match="blank"):
        sh.split_sheet(np.ones((300, 400), np.float32))
    blob = np.ones((300, 400), np.float32)
    blob[20:280, 20:380] = 0.0
    blob[100:120, 100:300] = 1.0
    with pytest.raises(InputError, match="one shape"):
        sh.split_sheet(blob)
    with pytest.raises(InputError, match="found 6 glyphs in 2 rows \\(3, 3\\), but --chars names 5"):
        sh.check_count(sh.split_sheet(page()), list("HIiop"))


def test_vectorize_splits_a_sheet_writes_its_font_and_preview_and_refuses_a_wrong_count(tmp_path):
    from fontTools.ttLib import TTFont

    src = tmp_path / "sheet.png"
    Image.fromarray(np.round(page() * 255).astype(np.uint8)).save(src)
    out, font, prev = tmp_path / "o", tmp_path / "f.ttf", tmp_path / "p.png"
    r = CliRunner().invoke(main, ["vectorize", str(src), "--chars", "HIi opl", "-o", str(out), "--font", str(font),
                                  "--preview", str(prev)])
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in out.iterdir()) == ["H_.svg", "I_.svg", "curves.json", "i.svg", "l.svg", "o.svg",
                                                     "p.svg"]
    assert set("HIiopl") <= {chr(c) for c in TTFont(str(font)).getBestCmap()}
    with Image.open(prev) as im:
        assert im.size == (page().shape[1], page().shape[0])
        assert np.asarray(im.convert("RGB"))[..., 2].max() > 200  # the boxes are drawn in colour
    for args, message, status in ((["--chars", "HIiop"], "but --chars names 5", 1),  # the page disagrees
                                  (["--chars", "HIi{op"], "unclosed", 2)):  # a malformed option
        r = CliRunner().invoke(main, ["vectorize", str(src), *args, "-o", str(tmp_path / "bad")])
        assert r.exit_code == status and message in r.output and "Traceback" not in r.output
        assert not (tmp_path / "bad").exists()  # nothing written
    blank = tmp_path / "blank.png"
    Image.new("L", (300, 200), 255).save(blank)
    r = CliRunner().invoke(main, ["vectorize", str(blank), "--chars", "AB", "-o", str(tmp_path / "bad")])
    assert r.exit_code == 1 and "blank" in r.output and not (tmp_path / "bad").exists()


def test_a_letter_named_twice_on_a_sheet_is_an_alternate(tmp_path):
    from fontTools.ttLib import TTFont

    src = tmp_path / "sheet.png"
    Image.fromarray(np.round(page() * 255).astype(np.uint8)).save(src)
    out, font = tmp_path / "o", tmp_path / "f.ttf"
    r = CliRunner().invoke(main, ["vectorize", str(src), "--chars", "HIi opi", "-o", str(out), "--font", str(font)])
    assert r.exit_code == 0, r.output
    assert "i.alt1.svg" in {p.name for p in out.iterdir()}
    f = TTFont(str(font))
    assert "i.alt1" in f.getGlyphOrder() and "i.alt1" not in f.getBestCmap().values()
    assert "calt" in {fr.FeatureTag for fr in f["GSUB"].table.FeatureList.FeatureRecord}


def test_without_chars_the_classifier_reads_a_sheet_and_reports_what_it_is_unsure_of(tmp_path):
    from pathlib import Path

    from fontTools.ttLib import TTFont

    examples = Path(__file__).parents[1] / "examples" / "abeezee"
    rows = ["HKRX", "BDGW"]  # capitals unlike one another (the examples hold A-Z)
    page_im = Image.new("L", (64 * 4 * 3, 64 * 3 * 3), 255)
    for r, row in enumerate(rows):
        for k, ch in enumerate(row):
            glyph = Image.open(examples / f"{ch}.png").convert("L").resize((192, 192), Image.LANCZOS)
            page_im.paste(glyph, (k * 192, 60 + r * 200))
    src = tmp_path / "page.png"
    page_im.save(src)
    r = CliRunner().invoke(main, ["vectorize", str(src), "-o", str(tmp_path / "o"), "--font", str(tmp_path / "f.ttf")])
    assert r.exit_code == 0, r.output
    assert "glyphs by the classifier" in r.output
    read = int(r.output.split("page.png: read ")[1].split(" of ")[0])
    cmap = {chr(c) for c in TTFont(str(tmp_path / "f.ttf")).getBestCmap()}
    assert read >= 7 and len(cmap & set("HKRXBDGW")) >= 7
    # every glyph the classifier left out is named by its place, and its reason is reported
    unsure = [p.name for p in (tmp_path / "o").iterdir() if p.name.startswith("page-row")]
    assert len(unsure) == 8 - read and r.output.count("left out of the font") == 8 - read
