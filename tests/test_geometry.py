"""Accuracy of the whole back end: curves -> contours -> fitted quadratics -> TTF -> FreeType."""

import numpy as np
import pytest
from fontTools.pens.recordingPen import RecordingPen
from fontTools.ttLib import TTFont
from scipy.spatial import cKDTree
from skimage.measure import find_contours

from glyph2vec import raster
from glyph2vec.bezier import FitError, FitSettings, find_corners, fit_closed, polygon_area
from glyph2vec.contours import field_contours
from glyph2vec.convention import DEFAULT
from glyph2vec.curves import Curves
from glyph2vec.fontio import FOLLOWED, OutlineSettings, font_coverage, glyph_outline
from glyph2vec.pipeline import export

from conftest import assert_valid_font, iou

RES = 512
EM = DEFAULT.upm


#: The back end at the precision it follows an image with (fontio.FOLLOWED), and at the defaults for
#: a model's curves (fontio.CURVES: seams below a canvas pixel smoothed away, fitted within 20 units).
SETTINGS = {"precise": OutlineSettings(**FOLLOWED), "curves": OutlineSettings()}
#: (IoU at 512, max distance of the rendered boundary from the exact one in font units) per setting:
#: precise 0.5% of the em; the curves' defaults half their tolerance plus the grid's pitch.
BOUNDS = {"precise": (0.98, 0.005 * EM), "curves": (0.96, 12.5)}


@pytest.fixture(scope="module")
def exported(shapes, tmp_path_factory):
    d = tmp_path_factory.mktemp("geom")
    paths = {}
    for name, settings in SETTINGS.items():
        for fmt in ("ttf", "otf"):
            paths[name, fmt] = d / f"shapes-{name}.{fmt}"
            export(Curves(shapes), paths[name, fmt], settings=settings)
            assert_valid_font(paths[name, fmt])
    return paths


def _field_window(outline):
    s = DEFAULT.units_per_field
    return (outline.x_shift - s, s * (DEFAULT.baseline_y - 1), outline.x_shift + s, s * (DEFAULT.baseline_y + 1))


@pytest.mark.parametrize("setting", ["precise", "curves"])
@pytest.mark.parametrize("fmt", ["ttf", "otf"])
@pytest.mark.parametrize("char", ["O", "D", "H", "B", "L", "J"])
def test_font_matches_exact_field(shapes, exported, char, fmt, setting):
    P = shapes[char]
    outline = glyph_outline(P, settings=SETTINGS[setting], char=char)  # spaced as the font spaces it
    win = _field_window(outline)
    font_cov = font_coverage(exported[setting, fmt], char, RES, win)
    exact_cov = raster.coverage(P, RES)
    min_iou, max_dist = BOUNDS[setting]
    # the fit may leave the field by up to half its tolerance: on the thin ring O that is 0.9855 IoU
    # at this size for the precise 6 units; the bound that matters is the distance below
    assert iou(font_cov > 0.5, exact_cov > 0.5) >= min_iou
    # every boundary point of the rendered font lies within the bound of the exact boundary
    unit = (win[2] - win[0]) / RES
    truth = np.vstack(field_contours(P, 2048))
    s = DEFAULT.units_per_field
    truth_units = np.stack([s * truth[:, 0] + outline.x_shift, s * (DEFAULT.baseline_y - truth[:, 1])], 1)
    tree = cKDTree(truth_units)
    for c in find_contours(font_cov, 0.5):
        rows, cols = c[:, 0], c[:, 1]
        pts = np.stack([win[0] + (cols + 0.5) * unit, win[3] - (rows + 0.5) * unit], 1)
        dist, _ = tree.query(pts)
        assert dist.max() <= max_dist


def test_orientation_ttf_and_cff(shapes, exported):
    def areas(path, char):
        f = TTFont(str(path))
        gs = f.getGlyphSet()
        rec = RecordingPen()
        gs[f.getBestCmap()[ord(char)]].draw(rec)
        contours, cur = [], []
        for op, args in rec.value:
            if op in ("moveTo", "lineTo"):
                cur.append(args[-1])
            elif op in ("qCurveTo", "curveTo"):
                cur.extend(args)
            elif op == "closePath":
                contours.append(polygon_area(np.array(cur)))
                cur = []
        return sorted(contours, key=abs, reverse=True)

    ttf = areas(exported["curves", "ttf"], "O")
    assert len(ttf) == 2 and ttf[0] < 0 < ttf[1]  # outer clockwise, hole counter-clockwise (y up)
    cff = areas(exported["curves", "otf"], "O")
    assert len(cff) == 2 and cff[0] > 0 > cff[1]  # reversed for CFF


def test_overlaps_are_removed(shapes):
    # two overlapping discs: one contour, no self-intersection
    import pathops
    out = glyph_outline(shapes["B"])
    path = pathops.Path()
    out.draw(path.getPen())
    assert len(list(path.contours)) == 1
    simplified = pathops.simplify(path, clockwise=True)
    assert abs(simplified.area - path.area) < 1e-6 * abs(path.area)


def test_curves_are_fitted_not_polylines(shapes):
    rec = glyph_outline(shapes["D"]).recording
    ops = [op for op, _ in rec]
    points = sum(len(args) for op, args in rec)
    assert "qCurveTo" in ops and points < 40  # a circle needs few quadratic points, not ~2000 steps


def test_specks_are_dropped():
    from glyph2vec.curves import disc, glyph
    P = glyph([disc(0, 0, 0.5), disc(0.8, 0.8, 0.012), disc(-0.8, 0.8, 0.008)])
    # areas: 0.012 -> ~175 square units (kept), 0.008 -> ~78 (a speck); at the precise settings
    # (the curves' defaults open away a disc this small: 15 units across, below a canvas pixel)
    out = glyph_outline(P, settings=OutlineSettings(**FOLLOWED))
    assert sum(op == "closePath" for op, _ in out.recording) == 2


def test_empty_glyph():
    from glyph2vec.curves import glyph
    out = glyph_outline(glyph([]))
    assert out.recording == () and out.bounds is None and out.advance > 0


def test_fit_tolerance_is_respected():
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    pts = np.stack([300 * np.cos(t) + 30 * np.cos(5 * t), 300 * np.sin(t)], 1)
    for tol in (0.5, 4.0):
        rec = RecordingPen()
        fit_closed(pts, rec, FitSettings(tolerance=tol))
        # sample the quadratic splines and check distance to the polyline
        from fontTools.pens.basePen import decomposeQuadraticSegment
        samples, cur = [], None
        for op, args in rec.value:
            if op == "moveTo":
                cur = args[0]
            elif op == "lineTo":
                cur = args[0]
                samples.append(cur)
            elif op == "qCurveTo":
                for (c, e) in decomposeQuadraticSegment(args):
                    for u in np.linspace(0, 1, 9):
                        samples.append(tuple((1 - u) ** 2 * np.array(cur) + 2 * u * (1 - u) * np.array(c) + u * u * np.array(e)))
                    cur = e
        dense = np.concatenate([np.linspace(pts[i], pts[(i + 1) % len(pts)], 10) for i in range(len(pts))])
        dist, _ = cKDTree(dense).query(np.array(samples))
        assert dist.max() <= tol * 1.05


def test_corner_detection_and_errors():
    square = np.array([[0, 0], [50, 0], [100, 0], [100, 50], [100, 100], [50, 100], [0, 100], [0, 50]], float)
    assert sorted(find_corners(square, 40, 10)) == [0, 2, 4, 6]
    with pytest.raises(FitError):
        fit_closed(np.array([[0, 0], [1, 1]]), RecordingPen())
    with pytest.raises(FitError):
        fit_closed(square, RecordingPen(), FitSettings(tolerance=0))
