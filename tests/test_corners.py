"""The reference's corners (glyph2vec.outlines.corners): convex corners rounded on analytic outlines, concave
ones kept, and a round-ended reference told from a square one by its image alone."""

import math

import numpy as np
import pytest
from fontTools.pens.areaPen import AreaPen
from fontTools.pens.recordingPen import replayRecording

from glyph2vec.outlines.corners import reference_radius, rounded
from glyph2vec.outlines.coverage import outline_coverage
from glyph2vec.outlines.outline import GlyphOutline
from glyph2vec.learning.metrics import turning


def _outline(*contours) -> GlyphOutline:
    """Polygons (font units, TrueType orientation: clockwise outside) as an outline."""
    rec = []
    for pts in contours:
        rec.append(("moveTo", (tuple(pts[0]),)))
        rec += [("lineTo", (tuple(p),)) for p in pts[1:]]
        rec.append(("closePath", ()))
    xs, ys = [p[0] for c in contours for p in c], [p[1] for c in contours for p in c]
    return GlyphOutline(tuple(rec), (min(xs), min(ys), max(xs), max(ys)), int(max(xs) + 60))


def _area(o: GlyphOutline) -> float:
    pen = AreaPen()
    replayRecording(o.recording, pen)
    return -pen.value  # clockwise outside: AreaPen counts it negative


SQUARE = [(0, 0), (0, 400), (400, 400), (400, 0)]  # clockwise: the ink on the right
HOLE = [(100, 100), (300, 100), (300, 300), (100, 300)]  # counter-clockwise: a counter


@pytest.mark.parametrize("r", [20.0, 50.0])
def test_convex_corners_rounded_concave_ones_kept(r):
    o = _outline(SQUARE, HOLE)
    out = rounded(o, r)
    # each outer corner loses the triangle of legs r less the parabolic arc's 2/3 of it: r^2 / 6; the counter's
    # corners are concave (the ink turns round them) and keep their area
    assert _area(out) == pytest.approx(400 ** 2 - 200 ** 2 - 4 * r * r / 6, abs=0.5)
    assert out.bounds == pytest.approx((0, 0, 400, 400)) and out.advance == o.advance
    ons = [p for op, pts in out.recording if op in ("moveTo", "lineTo", "qCurveTo") for p in pts[-1:]]
    assert (400, 400) not in ons and (100, 100) in ons and (r, 400) in ons
    # a circle's fillet would turn smoothly: no sharp turn left outside, the counter's four remain
    assert turning(o.recording, 700)[1] == 8 and turning(out.recording, 700)[1] == 4


def test_an_l_keeps_its_inner_corner_and_a_thin_end_meets_in_the_middle():
    ell = [(0, 0), (0, 500), (80, 500), (80, 80), (300, 80), (300, 0)]  # clockwise; (80, 80) turns left
    out = rounded(_outline(ell), 60.0)
    ons = [pts[-1] for op, pts in out.recording if op in ("moveTo", "lineTo", "qCurveTo")]
    assert (80.0, 80.0) in ons
    # the stem's end is 80 wide: each corner takes half of it, so the end is one arc, no line left between
    assert (40.0, 500.0) in ons and not any(op == "lineTo" and pts[-1][1] == 500.0 for op, pts in out.recording)
    assert rounded(_outline(ell), 0.0) == _outline(ell)


def _stadium(width: float, height: float, x0: float = 150.0, y0: float = 50.0, n: int = 24) -> list:
    """A stroke with round ends (half circles of radius width / 2), clockwise, as a fine polygon."""
    r = width / 2
    top = [(x0 + r - r * math.cos(a), y0 + height - r + r * math.sin(a)) for a in np.linspace(0, math.pi, n)]
    bottom = [(x0 + r + r * math.cos(a), y0 + r - r * math.sin(a)) for a in np.linspace(0, math.pi, n)]
    return top + bottom


def test_a_round_ended_reference_reads_round_a_square_one_square():
    square = _outline([(150, 50), (150, 650), (290, 650), (290, 50)])  # the model's square-ended stroke
    round_image = 1.0 - outline_coverage(_outline(_stadium(140, 600)), 64)  # the canvas: 1 = paper
    square_image = 1.0 - outline_coverage(square, 64)
    r = reference_radius([square], [round_image])
    assert 40.0 <= r <= 80.0  # the ends' radius is 70: the parabola's legs reach a circle's at about that
    assert reference_radius([square], [square_image]) == 0.0
    assert reference_radius([], []) == 0.0


# --------------------------------------------------------------------------- pixel faces

from glyph2vec.outlines.corners import PixelGrid, on_grid, read_grid
from glyph2vec.shapes.convention import DEFAULT  # noqa: E402
from glyph2vec.outlines.topology import recording_topology

PX = 3 * 2 * DEFAULT.units_per_field / 64  # a pixel face's pixel: 3 canvas pixels of the 64 x 64 reference


def _cells_outline(cells, pitch=PX, x0=-250.0, y0=0.0) -> GlyphOutline:
    """Cells (column, row from the baseline up) of a grid as an outline of squares, overlaps removed."""
    import pathops
    from fontTools.pens.recordingPen import RecordingPen

    path = pathops.Path()
    pen = path.getPen()
    for c, r in cells:
        x, y = x0 + c * pitch, y0 + r * pitch
        for p in [(x, y), (x, y + pitch), (x + pitch, y + pitch), (x + pitch, y)]:
            (pen.lineTo if p != (x, y) else pen.moveTo)(p)
        pen.closePath()
    path = pathops.simplify(path, fix_winding=True, clockwise=True)
    rec = RecordingPen()
    path.draw(rec)
    xs = [p[0] for _, pts in rec.value for p in pts]
    ys = [p[1] for _, pts in rec.value for p in pts]
    return GlyphOutline(tuple(rec.value), (min(xs), min(ys), max(xs), max(ys)), int(max(xs) + 60))


# a pixel K: a stem of 2 x 12 cells, an arm and a leg stepping a cell a row, two cells thick
K_CELLS = ([(c, r) for c in range(2) for r in range(14)] + [(2 + k + j, 7 + k) for k in range(7) for j in range(2)]
           + [(2 + k + j, 6 - k) for k in range(7) for j in range(2)])


def test_a_pixel_faces_reference_reads_its_grid_a_smooth_one_none():
    image = 1.0 - outline_coverage(_cells_outline(K_CELLS), 64)
    grid = read_grid(image, "K")
    assert grid is not None and grid.pitch == pytest.approx(PX, rel=0.03)
    assert (grid.y0 / PX) % 1 == pytest.approx(0, abs=0.05) or (grid.y0 / PX) % 1 == pytest.approx(1, abs=0.05)
    assert read_grid(image, "H") is None  # a letter of straight strokes tells no grid from a slab face's
    smooth = 1.0 - outline_coverage(_outline(_stadium(140, 600)), 64)
    assert read_grid(smooth, "O") is None


def test_a_glyph_drawn_on_the_grid_keeps_its_pieces_and_only_steps():
    grid = PixelGrid(60.0, 0.0)
    # a slanted stroke 20 units wide (a third of a cell: at half coverage it would fall to pieces) and a blob
    bar = [(100, 0), (400, 600), (420, 600), (120, 0)]
    square = [(600, 0), (600, 180), (780, 180), (780, 0)]
    out = on_grid(_outline(bar, square), grid)
    assert recording_topology(out.recording, 100, 1000) == recording_topology(_outline(bar, square).recording, 100, 1000)
    pts = [p for op, ps in out.recording if op != "closePath" for p in ps]
    assert all(op in ("moveTo", "lineTo", "closePath") for op, _ in out.recording)
    assert all(abs(y / 60 - round(y / 60)) < 1e-6 for _, y in pts)  # every edge on a grid row
    xs = sorted({round(x, 4) for x, _ in pts})
    assert all(abs((x - xs[0]) / 60 - round((x - xs[0]) / 60)) < 1e-6 for x in xs)  # and on the glyph's columns


def _pixel_k(rows: int = 10, cell: int = 16) -> np.ndarray:
    """A pixel face's K drawn at ``cell`` pixels a grid cell, ``rows`` cells high: a gray image, ink 0."""
    cells = [(c, r) for c in range(2) for r in range(rows)]
    half = rows // 2
    cells += [(2 + k + j, half + k) for k in range(rows - half) for j in range(2)]
    cells += [(2 + k + j, half - 1 - k) for k in range(half) for j in range(2)]
    width, height = (max(c for c, _ in cells) + 3) * cell + 40, rows * cell + 40
    image = np.full((height, width), 255, np.uint8)
    for c, r in cells:
        y, x = height - 20 - (r + 1) * cell, 20 + c * cell
        image[y:y + cell, x:x + cell] = 0
    return image


def test_style_transfer_from_a_pixel_face_writes_a_pixel_font(tmp_path):
    from click.testing import CliRunner
    from fontTools.ttLib import TTFont
    from PIL import Image

    from glyph2vec.cli import main

    ref = tmp_path / "K.png"
    Image.fromarray(_pixel_k()).save(ref)
    r = CliRunner().invoke(main, ["style-transfer", str(ref), "-o", str(tmp_path / "p.ttf"), "--chars", "HOag"])
    assert r.exit_code == 0, r.output
    assert "a pixel face" in r.output and "70-unit pixels" in r.output  # 700 units of cap height in 10 rows
    glyf = TTFont(tmp_path / "p.ttf")["glyf"]
    for name in ("H", "O", "a", "g"):
        g = glyf[name]
        assert g.numberOfContours > 0 and all(f & 1 for f in g.flags)  # steps only: every point on the curve
    r = CliRunner().invoke(main, ["style-transfer", str(ref), "-o", str(tmp_path / "s.ttf"), "--chars", "O",
                                  "--corner-radius", "0"])
    assert r.exit_code == 0 and "pixel face" not in r.output
    assert not all(f & 1 for f in TTFont(tmp_path / "s.ttf")["glyf"]["O"].flags)  # the model's own curves


def test_a_fine_reference_is_read_by_its_own_corners():
    from glyph2vec.outlines.corners import reference_style, traced_radii

    square = _outline([(150, 50), (150, 650), (290, 650), (290, 50)])  # the model's square-ended stroke
    stadium = _outline(_stadium(140, 600, n=64))
    fine_round, fine_square = (1.0 - outline_coverage(o, 256) for o in (stadium, square))
    assert np.median(traced_radii(fine_round)) == pytest.approx(70, rel=0.15)  # the ends' radius
    assert np.median(traced_radii(fine_square)) < 10  # a square corner: the anti-aliasing's few units
    coarse = [1.0 - outline_coverage(o, 64) for o in (stadium, square)]
    assert reference_style([square], [coarse[0]], ["I"], [fine_round]).radius >= 40
    assert reference_style([square], [coarse[1]], ["I"], [fine_square]).radius == 0
    assert reference_style([square], [coarse[1]], ["I"], [None]).radius == 0  # no fine canvas: the canvas's reading
