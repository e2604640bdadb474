"""Accuracy of the whole back end: curves -> contours -> fitted quadratics -> TTF -> FreeType."""

import numpy as np
import pytest
from fontTools.pens.recordingPen import RecordingPen
from fontTools.ttLib import TTFont
from scipy.spatial import cKDTree
from skimage.measure import find_contours

from glyph2vec.shapes import raster
from glyph2vec.outlines.bezier import FitError, FitSettings, find_corners, fit_closed_spline, split_at_extrema
from glyph2vec.shapes.contours import field_contours
from glyph2vec.shapes.convention import DEFAULT
from glyph2vec.shapes.curves import Curves
from glyph2vec.outlines.fit import glyph_outline
from glyph2vec.outlines.policy import FOLLOWED, OutlineSettings
from glyph2vec.outlines.coverage import font_coverage
from glyph2vec.jobs.export import export

from glyph2vec.learning.metrics import iou

from conftest import assert_valid_font

RES = 512
EM = DEFAULT.upm


#: The back end at the precision it follows an image with (outline.FOLLOWED), and at the defaults for
#: a model's curves (outline.CURVES: seams below a canvas pixel smoothed away, fitted within 20 units).
#: The fit itself, against the exact field: untidied (the tidy step moves a ring's extrema onto the
#: zones on purpose; tests/test_tidy.py tests it).
SETTINGS = {"precise": OutlineSettings(**FOLLOWED, tidy=None), "curves": OutlineSettings(tidy=None)}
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


_EXACT = {}


def _exact(char, P):
    """(exact coverage at RES, exact boundary points from a 1024 grid: pitch 1.2 font units, sub-pixel)
    of a test shape, once per shape."""
    if char not in _EXACT:
        _EXACT[char] = raster.coverage(P, RES), np.vstack(field_contours(P, 1024))
    return _EXACT[char]


@pytest.mark.parametrize("setting", ["precise", "curves"])
@pytest.mark.parametrize("fmt", ["ttf", "otf"])
@pytest.mark.parametrize("char", ["O", "D", "H", "B", "L", "J"])
def test_font_matches_exact_field(shapes, exported, char, fmt, setting):
    P = shapes[char]
    outline = glyph_outline(P, settings=SETTINGS[setting], char=char)  # spaced as the font spaces it
    win = _field_window(outline)
    font_cov = font_coverage(exported[setting, fmt], char, RES, win)
    exact_cov, truth = _exact(char, P)
    min_iou, max_dist = BOUNDS[setting]
    # the fit may leave the field by up to half its tolerance: on the thin ring O that is 0.9855 IoU
    # at this size for the precise 6 units; the bound that matters is the distance below
    assert iou(font_cov > 0.5, exact_cov > 0.5) >= min_iou
    # every boundary point of the rendered font lies within the bound of the exact boundary
    unit = (win[2] - win[0]) / RES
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
        from fontTools.pens.areaPen import AreaPen
        from fontTools.pens.recordingPen import replayRecording

        rec = RecordingPen()
        gs[f.getBestCmap()[ord(char)]].draw(rec)
        contours, cur = [], []
        for op, args in rec.value:  # each contour's signed area (fontTools' AreaPen: > 0 counter-clockwise)
            cur.append((op, args))
            if op == "closePath":
                pen = AreaPen()
                replayRecording(cur, pen)
                contours.append(pen.value)
                cur = []
        return sorted(contours, key=abs, reverse=True)

    ttf = areas(exported["curves", "ttf"], "O")
    assert len(ttf) == 2 and ttf[0] < 0 < ttf[1]  # outer clockwise, hole counter-clockwise (y up)
    cff = areas(exported["curves", "otf"], "O")
    assert len(cff) == 2 and cff[0] > 0 > cff[1]  # reversed for CFF


def test_overlaps_are_removed(shapes):
    """Two overlapping discs (r = 0.4, centres 0.44 apart): one contour enclosing their union's area
    (within 2%: the curves' smoothing; counted twice where they overlap, the lens would add 20%)."""
    import math

    import pathops

    from glyph2vec.shapes.convention import DEFAULT

    out = glyph_outline(shapes["B"])
    path = pathops.Path()
    out.draw(path.getPen())
    assert len(list(path.contours)) == 1
    r, d = 0.4, 0.44
    lens = 2 * r * r * math.acos(d / (2 * r)) - d / 2 * math.sqrt(4 * r * r - d * d)
    union = (2 * math.pi * r * r - lens) * DEFAULT.units_per_field ** 2
    assert abs(abs(path.area) - union) < 0.02 * union


def test_curves_are_fitted_not_polylines(shapes):
    rec = glyph_outline(shapes["D"]).recording
    ops = [op for op, _ in rec]
    points = sum(len(args) for op, args in rec)
    assert "qCurveTo" in ops and points < 40  # a circle needs few quadratic points, not ~2000 steps


def test_specks_are_dropped():
    from glyph2vec.shapes.curves import disc, glyph
    P = glyph([disc(0, 0, 0.5), disc(0.8, 0.8, 0.012), disc(-0.8, 0.8, 0.008)])
    # areas: 0.012 -> ~175 square units (kept), 0.008 -> ~78 (a speck); at the precise settings
    # (the curves' defaults open away a disc this small: 15 units across, below a canvas pixel)
    out = glyph_outline(P, settings=OutlineSettings(**FOLLOWED))
    assert sum(op == "closePath" for op, _ in out.recording) == 2


def test_empty_glyph():
    from glyph2vec.shapes.curves import glyph
    out = glyph_outline(glyph([]))
    assert out.recording == () and out.bounds is None and out.advance > 0


def _samples(recording) -> np.ndarray:
    """Points along a pen recording's lines (one a unit) and quadratic splines (65 each)."""
    from fontTools.pens.basePen import decomposeQuadraticSegment

    samples, cur = [], None
    for op, args in recording:
        if op == "moveTo":
            cur = args[0]
        elif op == "lineTo":
            n = max(2, int(np.hypot(*np.subtract(args[0], cur))))  # a sample per unit
            samples += [tuple(np.array(cur) + u * np.subtract(args[0], cur)) for u in np.linspace(0, 1, n)]
            cur = args[0]
        elif op == "qCurveTo":
            for (c, e) in decomposeQuadraticSegment(args):
                for u in np.linspace(0, 1, 65):
                    samples.append(tuple((1 - u) ** 2 * np.array(cur) + 2 * u * (1 - u) * np.array(c) + u * u * np.array(e)))
                cur = e
    return np.array(samples)


def _dense(pts: np.ndarray) -> np.ndarray:
    return np.concatenate([np.linspace(pts[i], pts[(i + 1) % len(pts)], 10) for i in range(len(pts))])


def _circle(r=300.0, n=400):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.stack([r * np.cos(t), r * np.sin(t)], 1)


def _rectangle(w=400.0, h=200.0, step=2.0):
    edges = [np.stack([np.arange(0, w, step), np.zeros(int(w / step))], 1),
             np.stack([np.full(int(h / step), w), np.arange(0, h, step)], 1),
             np.stack([np.arange(w, 0, -step), np.full(int(w / step), h)], 1),
             np.stack([np.zeros(int(h / step)), np.arange(h, 0, -step)], 1)]
    return np.vstack(edges)


def _s_curve(n=600):
    """A closed S: a thick sine band (two sine edges joined by straight ends), sampled densely as the
    contour grid samples every outline (the fit is checked at the polyline's points)."""
    x = np.linspace(0, 600, n // 2)
    wave = 200 * np.sin(x / 600 * 2 * np.pi)
    end = np.linspace(-60, 60, 60)[1:-1]
    return np.vstack([np.stack([x, wave - 60], 1), np.stack([np.full_like(end, 600), end], 1),
                      np.stack([x, wave + 60], 1)[::-1], np.stack([np.zeros_like(end), end[::-1]], 1)])


@pytest.mark.parametrize("tol", [0.5, 4.0])
@pytest.mark.parametrize("shape", ["circle", "rectangle", "S", "wavy"])
def test_spline_fit_keeps_within_its_tolerance(shape, tol):
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    pts = {"circle": _circle(), "rectangle": _rectangle(), "S": _s_curve(),
           "wavy": np.stack([300 * np.cos(t) + 30 * np.cos(5 * t), 300 * np.sin(t)], 1)}[shape]
    rec = RecordingPen()
    fit_closed_spline(pts, rec, FitSettings(tolerance=tol, corner_angle=55.0, corner_span=10.0))
    dist, _ = cKDTree(_dense(pts)).query(_samples(rec.value))
    # the tolerance holds at the points fitted (a piece of over MAX_FIT_POINTS is subsampled), nearly so
    # between them
    assert dist.max() <= tol * 1.1 + 0.4
    back, _ = cKDTree(_samples(rec.value)).query(pts)  # ... and covers the whole polyline
    assert back.max() <= tol * 1.05 + 2.0


def test_spline_fit_of_analytic_shapes():
    # a circle: few quadratics, on-curve points at its 4 extrema, all within 0.5 units of the radius
    rec = RecordingPen()
    fit_closed_spline(_circle(), rec, FitSettings(tolerance=0.5, corner_angle=55.0, corner_span=10.0))
    r = np.hypot(*_samples(rec.value).T)
    assert np.abs(r - 300).max() <= 0.5 and sum(len(a) for _, a in rec.value) <= 24
    from fontTools.pens.basePen import decomposeQuadraticSegment
    on = [a[-1] for op, a in rec.value if op in ("moveTo", "lineTo")]
    on += [e for op, a in rec.value if op == "qCurveTo" for _, e in decomposeQuadraticSegment(a)]  # implied too
    for ext in [(300, 0), (0, 300), (-300, 0), (0, -300)]:
        assert min(np.hypot(*np.subtract(p, ext)) for p in on) <= 0.5, ext
    # a rectangle: four lines through its four corners, exactly
    rec = RecordingPen()
    fit_closed_spline(_rectangle(), rec, FitSettings(tolerance=0.5, corner_angle=55.0, corner_span=10.0))
    assert [op for op, _ in rec.value] == ["moveTo", "lineTo", "lineTo", "lineTo", "lineTo", "closePath"]
    corners = {tuple(np.round(a[-1], 6)) for op, a in rec.value if op in ("moveTo", "lineTo")}
    assert corners == {(0, 0), (400, 0), (400, 200), (0, 200)}


def test_split_at_extrema():
    # a quadratic bulging right: split once, at its vertical-tangent extremum x = 50
    parts = split_at_extrema(np.array([[0.0, 0.0], [100.0, 50.0], [0.0, 100.0]]))
    assert len(parts) == 2 and np.allclose(parts[0][2], [50.0, 50.0]) and np.allclose(parts[1][0], [50.0, 50.0])
    assert np.isclose(parts[0][1][0], parts[0][2][0]) and np.isclose(parts[1][1][0], parts[1][0][0])  # flat there
    # no interior extremum: unchanged
    seg = np.array([[0.0, 0.0], [50.0, 10.0], [100.0, 50.0]])
    assert len(split_at_extrema(seg)) == 1 and np.allclose(split_at_extrema(seg)[0], seg)
    # an extremum within the margin of an end moves onto it (the control point takes the end's y)
    near = split_at_extrema(np.array([[0.0, 0.0], [50.0, -1.0], [100.0, 60.0]]))
    assert len(near) == 1 and np.isclose(near[0][1][1], 0.0)


def test_corner_detection_and_errors():
    square = np.array([[0, 0], [50, 0], [100, 0], [100, 50], [100, 100], [50, 100], [0, 100], [0, 50]], float)
    assert sorted(find_corners(square, 40, 10)) == [0, 2, 4, 6]
    with pytest.raises(FitError):
        fit_closed_spline(np.array([[0, 0], [1, 1]]), RecordingPen())
    with pytest.raises(FitError):
        fit_closed_spline(square, RecordingPen(), FitSettings(tolerance=0))


def test_near_is_numpys_allclose_for_points():
    import numpy as np

    from glyph2vec.outlines.bezier import _near

    rng = np.random.default_rng(11)
    for _ in range(2000):
        a = rng.normal(0, 10.0 ** rng.integers(-3, 4), 2)
        b = a + rng.normal(0, 10.0 ** rng.integers(-10, 0), 2) * rng.integers(0, 2, 2)
        for atol in (1e-8, 1e-6):
            assert _near(a, b, atol=atol) == bool(np.allclose(a, b, atol=atol))


def test_resolved_outline_settings_are_their_own_type_and_refuse_an_unset_length():
    from dataclasses import replace

    import pytest

    from glyph2vec.errors import ConfigError
    from glyph2vec.outlines.policy import CURVES, OutlineSettings, ResolvedOutlineSettings

    r = OutlineSettings(tolerance=7.0).resolved(from_curves=True)
    assert isinstance(r, ResolvedOutlineSettings) and r.tolerance == 7.0 and r.smooth == CURVES["smooth"]
    assert r.resolved(from_curves=False) is r  # resolved once, for its source
    with pytest.raises(ConfigError, match="smooth"):
        replace(r, smooth=None)
