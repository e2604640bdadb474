"""Outlines of generated curves: the decoder's seams smoothed away, real corners kept sharp.

``data/generated.json`` holds glyphs decoded by the shipped transfer model (``glyph2vec
style-transfer examples/abeezee/R.png --curves``, the characters 2345HRSVaeg), seams and all:
notches, steps and spurs where primitives meet, and a hole where two strokes of the 4 fail to meet.
"""

from pathlib import Path

import numpy as np
import pytest

from glyph2vec.shapes.curves import load_curves
from glyph2vec.learning.metrics import wiggle
from glyph2vec.outlines.fit import glyph_outline
from glyph2vec.outlines.policy import FOLLOWED, OutlineSettings

DATA = Path(__file__).parent / "data" / "generated.json"
CAP = 700.0  # the written cap height, font units


@pytest.fixture(scope="module")
def generated():
    return load_curves(DATA).glyphs


def test_generated_outlines_are_as_smooth_as_a_font(generated):
    ours = {c: wiggle(glyph_outline(P, char=c).recording, CAP) for c, P in generated.items()}
    # real fonts' glyphs score ~0.02 (BENCHMARKS.md, "Generated outlines"); the seams scored 0.28
    assert np.mean(list(ours.values())) <= 0.05, ours
    assert max(ours.values()) <= 0.15, ours
    # the same curves at the precision that follows an image keep their seams: the measure sees them
    seams = [wiggle(glyph_outline(P, settings=OutlineSettings(**FOLLOWED), char=c).recording, CAP)
             for c, P in generated.items()]
    assert np.mean(seams) >= 0.15


def _on_curve_turns(recording):
    """(point, turning in degrees) of every on-curve point, from its neighbours in its contour."""
    out = []
    for contour in _contours(recording):
        n = len(contour)
        for k, (p, on) in enumerate(contour):
            if on:
                a, b = np.subtract(p, contour[k - 1][0]), np.subtract(contour[(k + 1) % n][0], p)
                cos = a @ b / (np.linalg.norm(a) * np.linalg.norm(b) + 1e-9)
                out.append((np.asarray(p), np.degrees(np.arccos(np.clip(cos, -1, 1)))))
    return out


def _contours(recording):
    contours, cur = [], []
    for op, args in recording:
        if op in ("moveTo", "lineTo"):
            cur.append((args[0], True))
        elif op == "qCurveTo":
            cur += [(a, False) for a in args[:-1]] + [(args[-1], True)]
        elif op == "closePath":
            if cur and np.allclose(cur[0][0], cur[-1][0]):
                cur.pop()
            contours.append(cur)
            cur = []
    return contours


#: Corners of the generated glyphs, read off their curves by hand (font units): H's stem feet and
#: V's apex, outside and inside.
CORNERS = {"H": [(50, 2), (143, 0), (486, 0), (581, 2)], "V": [(276, -1), (375, 3), (323, 143)]}
#: A listed corner must be an on-curve point within this distance (font units) ...
CORNER_DISTANCE = 8.0
#: ... turning by at least this much (degrees): sharp, not rounded.
CORNER_TURN = 45.0


@pytest.mark.parametrize("char", sorted(CORNERS))
def test_real_corners_stay_sharp(generated, char):
    turns = _on_curve_turns(glyph_outline(generated[char], char=char).recording)
    for corner in CORNERS[char]:
        near = [t for p, t in turns if np.hypot(*(p - corner)) <= CORNER_DISTANCE]
        assert near and max(near) >= CORNER_TURN, (corner, near)


def _holes(recording):
    """Areas (square font units) of the holes of an outline: its counter-clockwise contours
    (TrueType winding: outer contours run clockwise)."""
    from glyph2vec.outlines.bezier import flatten_recording, polygon_area

    return sorted(a for a in (polygon_area(p) for p in flatten_recording(recording, 2.0)) if a > 0)


def test_a_seam_hole_is_filled_and_a_counter_kept(generated):
    from glyph2vec.outlines.policy import CURVES, DEFAULT_SPECK_AREA

    # closed, the 4's field holds its counter (~39,000 square units) and a hole of ~290 between
    # the stroke and the stem, wider than the closing disk; kept as a speck is, both are there
    seams = _holes(glyph_outline(generated["4"], settings=OutlineSettings(hole_area=DEFAULT_SPECK_AREA),
                                 char="4").recording)
    assert len(seams) == 2 and seams[0] < CURVES["hole_area"] < seams[1], seams
    holes = _holes(glyph_outline(generated["4"], char="4").recording)
    assert len(holes) == 1 and holes[0] > 30000, holes
