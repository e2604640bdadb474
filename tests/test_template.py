"""Handwriting templates: the layout code, the printed files, and filled pages read back (clean, in
perspective, cut off, of another template, not a template at all)."""

import math

import numpy as np
import pytest
from PIL import Image, ImageDraw

from glyph2vec.errors import InputError
from glyph2vec.images.scan import (cell_glyphs, homography, placed, project, read_page, resample_page,
                                   template_pages)
from glyph2vec.images.template import (MM_PER_INCH, TemplateError, TemplateSpec, code_bits, code_rows, decode_code,
                                       layout, page_image, template_files)
from glyph2vec.shapes.convention import DEFAULT

DPI = 150
K = DPI / MM_PER_INCH


#: The stem drawn for a p: from the x height to this many cap heights under the baseline (deeper than the
#: canvas's 0.44: it must keep its written size).
P_DEPTH = 0.58


def _draw(page_im: Image.Image, cell, shift_caps: float = 0.0, spill: bool = False) -> None:
    """A letter drawn into a cell: a stem (I), a ring (O), two stems (a ligature), a descending stem with a
    bowl (p), standing on the printed baseline moved up by ``shift_caps``; ``spill``: a stroke running
    out of the box."""
    d = ImageDraw.Draw(page_im)
    cap, base = cell.cap * K, (cell.baseline - shift_caps * cell.cap) * K
    mid = (cell.x + cell.width / 2) * K
    stem = 0.16 * cap
    if cell.key.startswith("p"):
        d.rectangle([mid - 0.3 * cap, base - 0.7 * cap, mid - 0.3 * cap + stem, base + P_DEPTH * cap], fill=20)
        d.ellipse([mid - 0.3 * cap, base - 0.7 * cap, mid + 0.35 * cap, base], fill=20)
        d.ellipse([mid - 0.3 * cap + stem, base - 0.7 * cap + stem, mid + 0.35 * cap - stem, base - stem], fill=255)
    elif cell.key.startswith("O"):
        d.ellipse([mid - 0.45 * cap, base - cap, mid + 0.45 * cap, base], fill=20)
        d.ellipse([mid - 0.45 * cap + stem, base - cap + stem, mid + 0.45 * cap - stem, base - stem], fill=255)
    elif len(cell.key.split(" ")[0]) > 1:
        for dx in (-0.4 * cap, 0.4 * cap):
            d.rectangle([mid + dx - stem / 2, base - cap, mid + dx + stem / 2, base], fill=20)
    else:
        d.rectangle([mid - stem / 2, base - cap, mid + stem / 2, base], fill=20)
    if spill:
        d.rectangle([mid, base - stem, (cell.x + cell.width + 4) * K, base], fill=20)


def _filled(spec: TemplateSpec, skip=(), spill=(), shift=None, number: int = 0) -> tuple[np.ndarray, object]:
    lay = layout(spec)
    im = page_image(lay, lay.pages[number], DPI)
    for cell in lay.pages[number].cells:
        if cell.key not in skip:
            _draw(im, cell, (shift or {}).get(cell.key, 0.0), cell.key in spill)
    return np.asarray(im, np.float32) / 255.0, lay


def _photo(a: np.ndarray, tilt: float, turn: float = 0.0) -> np.ndarray:
    """The page seen by a camera: turned ``tilt`` degrees about its horizontal middle (perspective) and
    ``turn`` degrees in its plane, on a darker table."""
    from scipy.ndimage import map_coordinates

    h, w = a.shape
    t, f = math.radians(tilt), 2.0 * h
    pts = []
    for x, y in [(0, 0), (w, 0), (w, h), (0, h)]:
        X, Y = x - w / 2, y - h / 2
        pts.append((X * f / (f + Y * math.sin(t)), Y * math.cos(t) * f / (f + Y * math.sin(t))))
    r = math.radians(turn)
    c = np.asarray(pts) @ np.array([[math.cos(r), math.sin(r)], [-math.sin(r), math.cos(r)]])
    c = c - c.min(axis=0) + 40
    W, H = int(c[:, 0].max() + 40), int(c[:, 1].max() + 40)
    Hm = homography(c, np.array([(0, 0), (w, 0), (w, h), (0, h)], float))
    yy, xx = np.mgrid[0:H, 0:W].astype(np.float64)
    px, py = project(Hm, xx + 0.5, yy + 0.5)
    inside = (px >= 0) & (px < w) & (py >= 0) & (py < h)
    page = map_coordinates(a, [py - 0.5, px - 0.5], order=1, cval=1.0)
    return np.where(inside, page * 0.85, 0.3).astype(np.float32)


SPEC = TemplateSpec(chars="IO", samples=2, ligatures="fi", cell=30.0)


def test_layout_code_round_trip():
    spec = TemplateSpec(chars="alnum", samples=2, ligatures="fi fl ff th")
    lay = layout(spec)
    assert len(lay.pages) == 3 and sum(len(p.cells) for p in lay.pages) == 62 * 2 + 4  # room for descenders
    keys = [c.key for p in lay.pages for c in p.cells]
    assert keys[:2] == ["A", "B"] and keys[62] == "A 1" and keys[-4:] == ["fi", "fl", "ff", "th"]
    lig = lay.pages[-1].cells[-1]
    assert lig.width > 2 * spec.cell  # a ligature's cell is two wide
    for number in (0, 1):
        rows = code_bits(spec, number, 2)
        assert code_rows(rows[0]) == len(rows) - 1
        assert decode_code(rows[1:]) == (number, 2, spec)
    old = TemplateSpec(chars="alnum", samples=2, ligatures="fi fl ff th", geometry=1)  # printed before: still read
    assert decode_code(code_bits(old, 0, 2)[1:]) == (0, 2, old) and old.text().startswith("g2v1|")
    assert len(layout(old).pages) == 2
    rows = code_bits(spec, 1, 2)
    rows[2][5] ^= 1  # one module misread: the CRC refuses it
    assert decode_code(rows[1:]) is None
    odd = TemplateSpec(chars="ÆØÅ {ij} xyz", samples=3, paper="letter", cell=25.0)
    assert decode_code(code_bits(odd, 0, 1)[1:]) == (0, 1, odd)


@pytest.mark.parametrize("spec,problem", [
    (TemplateSpec(chars="AA"), "named twice"),
    (TemplateSpec(paper="a3"), "--paper"),
    (TemplateSpec(cell=4.0), "--cell"),
    (TemplateSpec(ligatures="f"), "one character"),
    (TemplateSpec(chars="A {fi}", ligatures="fi"), "in --chars already"),
])
def test_bad_templates(spec, problem):
    with pytest.raises(InputError, match=problem):
        layout(spec)


def test_template_files(tmp_path):
    spec = TemplateSpec(samples=2, ligatures="fi fl")
    pdf = template_files(spec, tmp_path / "t.pdf", "pdf")
    data = pdf[tmp_path / "t.pdf"]
    assert data.startswith(b"%PDF-1.4") and data.count(b"/Type /Page ") == 2 and data.rstrip().endswith(b"%%EOF")
    pngs = template_files(spec, tmp_path / "t.png", "png")
    assert [p.name for p in pngs] == ["t-1.png", "t-2.png"]
    svg = template_files(TemplateSpec(chars="AB"), tmp_path / "t.svg", "svg")
    assert list(svg) == [tmp_path / "t.svg"] and b"<svg" in svg[tmp_path / "t.svg"]


def test_a_filled_page_read_back_by_its_guide_lines():
    a, lay = _filled(SPEC, shift={"I 1": 0.2})
    rp = read_page(a, "page.png")
    assert rp is not None and rp.number == 0 and rp.layout.spec == SPEC
    assert [c.key for c, *_ in rp.glyphs] == ["I", "O", "I 1", "O 1", "fi"]
    assert not rp.empty and not rp.overruns
    canvases = {c.key: canvas for c, canvas, _ in placed(rp)}
    rows = {k: np.nonzero((v < 0.5).any(axis=1))[0] for k, v in canvases.items()}
    base_row = (1 + DEFAULT.baseline_y) * DEFAULT.canvas / 2  # canvas row of the baseline
    cap_rows = DEFAULT.cap_height * DEFAULT.canvas / 2
    assert abs(rows["I"].max() + 1 - base_row) <= 1  # on the printed baseline
    assert abs(rows["I"].max() + 1 - rows["I"].min() - cap_rows) <= 1.5  # the printed cap height
    assert abs(rows["I 1"].max() + 1 - (base_row - 0.2 * cap_rows)) <= 1  # written 0.2 caps high: kept so


@pytest.mark.parametrize("tilt,turn", [(15.0, 2.0), (-12.0, 180.0), (10.0, 90.0)])
def test_perspective_and_rotation_recovered(tilt, turn):
    a, _ = _filled(SPEC)
    flat = {c.key: canvas for c, canvas, _ in placed(read_page(a, "flat"))}
    rp = read_page(_photo(a, tilt, turn), "photo.jpg")
    assert rp is not None and [c.key for c, *_ in rp.glyphs] == list(flat)
    for cell, canvas, _ in placed(rp):
        ink, ref = canvas < 0.5, flat[cell.key] < 0.5
        assert (ink & ref).sum() / (ink | ref).sum() > 0.9, cell.key


def test_empty_cell_and_ink_over_the_border():
    a, lay = _filled(SPEC, skip={"O 1"}, spill={"I"})
    rp = read_page(a, "page.png")
    assert [c.key for c in rp.empty] == ["O 1"]
    assert [c.key for c in rp.overruns] == ["I"]
    assert "O 1" not in [c.key for c, *_ in rp.glyphs]


def test_pages_that_cannot_be_read(tmp_path):
    a, _ = _filled(SPEC)
    h, w = a.shape
    with pytest.raises(TemplateError, match="2 of the template's 4 corner marks"):
        read_page(a[: int(h * 0.9)], "cut.png")  # the bottom marks cut off...
    with pytest.raises(TemplateError, match="3 of the template's 4 corner marks"):
        corner = (np.arange(w)[None, :] > w * 0.9) & (np.arange(h)[:, None] > h * 0.9)
        read_page(np.where(corner, 1.0, a).astype(np.float32), "cut.png")  # ... or one
    covered = a.copy()
    covered[int(0.04 * h):int(0.065 * h), int(0.15 * w):int(0.5 * w)] = 0.0  # the layout code blacked out
    with pytest.raises(TemplateError, match="layout code"):
        read_page(covered, "covered.png")
    with pytest.raises(TemplateError, match="at an angle"):
        read_page(_photo(a, 42.0), "steep.jpg")
    blank = np.ones((1200, 900), np.float32)
    blank[500:700, 400:450] = 0.0
    assert read_page(blank, "letters.png") is None  # not a template: the usual sheet path takes it
    for name, img in [("one.png", a), ("other.png", _filled(TemplateSpec(chars="IOX"))[0]), ("blank.png", blank)]:
        Image.fromarray(np.uint8(img * 255)).save(tmp_path / name)
    with pytest.raises(TemplateError, match="another template"):
        template_pages([tmp_path / "one.png", tmp_path / "other.png"])
    with pytest.raises(TemplateError, match="page 1 again"):
        template_pages([tmp_path / "one.png", tmp_path / "one.png"])
    with pytest.raises(TemplateError, match="not a glyph2vec template"):
        template_pages([tmp_path / "blank.png"], forced=True)
    assert template_pages([tmp_path / "blank.png"]) is None


def test_cells_take_the_ink_that_is_mostly_theirs():
    a, lay = _filled(SPEC)
    rp = read_page(a, "page.png")
    glyphs, empty, _ = cell_glyphs(resample_page(np.ones_like(a), np.diag([K, K, 1.0]), lay.size), lay.pages[0].cells)
    assert not glyphs and len(empty) == len(lay.pages[0].cells)  # paper alone: every cell empty
    assert len(rp.glyphs) == len(lay.pages[0].cells)


def test_template_command_and_a_filled_page_to_a_font(tmp_path):
    import uharfbuzz as hb
    from click.testing import CliRunner
    from fontTools.ttLib import TTFont

    from glyph2vec.cli import main

    r = CliRunner().invoke(main, ["template", "-o", str(tmp_path / "t.pdf"), "--chars", "IO", "--samples", "2",
                                  "--ligatures", "fi", "--cell", "30"])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "t.pdf").read_bytes().startswith(b"%PDF")
    r = CliRunner().invoke(main, ["template", "-o", str(tmp_path / "t.pdf")])
    assert r.exit_code == 1 and "already exists" in r.output
    r = CliRunner().invoke(main, ["template", "-o", str(tmp_path / "t.docx")])
    assert r.exit_code == 1 and "unknown template type" in r.output
    a, _ = _filled(TemplateSpec(chars="IOfi", samples=2, ligatures="fi", cell=30.0), skip={"O 1"})
    Image.fromarray(np.uint8(_photo(a, 12.0, 1.0) * 255)).save(tmp_path / "filled.jpg", quality=80)
    out, font = tmp_path / "out", tmp_path / "hand.ttf"
    r = CliRunner().invoke(main, ["vectorize", str(tmp_path / "filled.jpg"), "-o", str(out), "--font", str(font)])
    assert r.exit_code == 0, r.output
    assert "empty cell left out: O (2)" in r.output
    assert sorted(p.name for p in out.iterdir()) == ["I_.alt1.svg", "I_.svg", "O_.svg", "curves.json", "f.alt1.svg",
                                                     "f.svg", "f_i.svg", "i.alt1.svg", "i.svg"]
    order = TTFont(str(font)).getGlyphOrder()
    buf = hb.Buffer()
    buf.add_str("IIfi")  # a sample never follows itself; f and i make their ligature
    buf.guess_segment_properties()
    hb.shape(hb.Font(hb.Face(hb.Blob.from_file_path(str(font)))), buf)
    assert [order[i.codepoint] for i in buf.glyph_infos] == ["I", "I.alt1", "f_i"]
    r = CliRunner().invoke(main, ["vectorize", str(tmp_path / "t.pdf"), "--template", "-o", str(tmp_path / "bad")])
    assert r.exit_code == 1 and "Traceback" not in r.output and not (tmp_path / "bad").exists()


@pytest.mark.parametrize("geometry", [2, 1])
def test_a_descender_deeper_than_the_canvas_keeps_its_written_size(tmp_path, geometry):
    """A p written 0.58 cap heights under the line (the canvas holds 0.44) is written at its size and place:
    in today's boxes without a warning; in a box printed by an earlier version (0.44 under the line) with
    one, and still at its size."""
    from click.testing import CliRunner
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.ttLib import TTFont

    from glyph2vec.cli import main

    spec = TemplateSpec(chars="Ip", cell=30.0, geometry=geometry)
    a, _ = _filled(spec)
    Image.fromarray(np.uint8(a * 255)).save(tmp_path / "page.png")
    r = CliRunner().invoke(main, ["vectorize", str(tmp_path / "page.png"), "-o", str(tmp_path / "out"), "--font",
                                  str(tmp_path / "f.ttf")])
    assert r.exit_code == 0, r.output
    assert ("runs over its box" in r.output) == (geometry == 1), r.output
    gs = TTFont(str(tmp_path / "f.ttf")).getGlyphSet()
    box = {}
    for name in ("I", "p"):
        pen = BoundsPen(gs)
        gs[name].draw(pen)
        box[name] = pen.bounds
    cap = box["I"][3] - box["I"][1]
    assert abs((box["p"][3] - box["p"][1]) / cap - (0.7 + P_DEPTH)) <= 0.05 * (0.7 + P_DEPTH)
    assert abs(box["p"][1] / cap + P_DEPTH) <= 0.03  # its written depth under the baseline


def test_an_outline_is_scaled_about_its_left_edge_on_the_baseline():
    from fontTools.pens.recordingPen import RecordingPen

    from glyph2vec.outlines.outline import GlyphOutline

    rec = RecordingPen()
    rec.moveTo((100, -200))
    rec.lineTo((100, 500))
    rec.qCurveTo((300, 600), (400, 300), None)  # an all-off-curve end, as TrueType contours may have
    rec.closePath()
    from fontTools.pens.boundsPen import BoundsPen

    bp = BoundsPen(None)
    rec.replay(bp)
    o = GlyphOutline(tuple(rec.value), bp.bounds, 450, 0.0)
    big = o.scaled(1.5)
    assert big.bounds[0] == 100 and big.bounds[1] == -300  # the left edge and the baseline stay put
    assert abs((big.advance - big.bounds[2]) - (o.advance - o.bounds[2])) <= 0.5  # the right side bearing kept
    assert big.recording[2] == ("qCurveTo", ((400, 900), (550, 450), None))
    assert o.scaled(1.0) is o


def test_no_homography_takes_four_points_onto_one_and_a_map_takes_them_where_asked():
    square = np.array([(0, 0), (10, 0), (10, 10), (0, 10)], float)
    assert homography(square, np.zeros((4, 2))) is None
    Hm = homography(square, square * 2 + 1)
    assert np.allclose(np.column_stack(project(Hm, square[:, 0], square[:, 1])), square * 2 + 1)
