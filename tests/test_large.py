"""Large drawings: vectorize follows a drawing at its own resolution, and a scan without its noise."""

import io

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image, ImageDraw, ImageFilter

from glyph2vec.cli import main

#: The drawing (px, y down, a 600 px square): an 80 px stem 400 px tall (the cap height), a hairline
#: 6 px thick (half a canvas pixel at this size) leaving it, and a wedge serif with a sharp 50° tip.
STEM = (250, 100, 330, 500)
HAIRLINE = (330, 297, 480, 303)  # x0, y0, x1, y1
SERIF_TIP = (200, 500)
SERIF = [(200, 500), (250, 440), (250, 500)]


def drawing() -> Image.Image:
    im = Image.new("L", (2400, 2400), 255)  # drawn 4x larger, then reduced: anti-aliased edges
    d = ImageDraw.Draw(im)
    d.rectangle([4 * v for v in STEM], fill=0)
    d.rectangle([4 * v for v in HAIRLINE], fill=0)
    d.polygon([(4 * x, 4 * y) for x, y in SERIF], fill=0)
    return im.resize((600, 600), Image.BOX)


def scanned(im: Image.Image, seed: int = 3) -> Image.Image:
    """Blur, grey uneven paper, noise, dust specks and JPEG."""
    rng = np.random.default_rng(seed)
    a = np.asarray(im.filter(ImageFilter.GaussianBlur(1.2)), np.float32)
    a = 40 + a * (225 - 40) / 255 * np.linspace(0.85, 1.0, 600)[None, :] + rng.normal(0, 10, a.shape)
    for _ in range(25):  # dust: 2-4 px specks away from the letter
        y, x = rng.integers(20, 580, 2)
        if not (150 < x < 500 and 80 < y < 520):
            r = rng.integers(1, 3)
            a[y - r:y + r, x - r:x + r] = 60
    buf = io.BytesIO()
    Image.fromarray(np.uint8(np.clip(a, 0, 255))).save(buf, format="JPEG", quality=60)
    buf.seek(0)
    return Image.open(buf).convert("L")


def vectorized(tmp_path, im: Image.Image, name: str):
    """vectorize one image as the letter I -> (its recording in font units, its bounds)."""
    from fontTools.pens.boundsPen import BoundsPen
    from fontTools.pens.recordingPen import RecordingPen
    from fontTools.ttLib import TTFont

    src = tmp_path / name
    src.mkdir()
    im.save(src / "I.png")
    font = tmp_path / f"{name}.ttf"
    r = CliRunner().invoke(main, ["vectorize", str(src), "-o", str(tmp_path / f"{name}-out"), "--font", str(font)])
    assert r.exit_code == 0, r.output
    f = TTFont(str(font))
    glyph = f.getGlyphSet()[f.getBestCmap()[ord("I")]]
    rec, bounds = RecordingPen(), BoundsPen(None)
    glyph.draw(rec)
    glyph.draw(bounds)
    return rec.value, bounds.bounds


def written(tmp_path, im: Image.Image, name: str):
    """vectorize the drawing -> (recording in font units, units per drawing pixel, the drawing's
    origin in font units: (x of drawing px 0, y of drawing px 0))."""
    rec, (x0, y0, x1, y1) = vectorized(tmp_path, im, name)
    k = (y1 - y0) / (STEM[3] - STEM[1])  # the ink is as tall as the stem
    return rec, k, (x0 - SERIF_TIP[0] * k, y0 + STEM[3] * k)


def ink_run(rec, k, origin, x_px: float) -> list[tuple[float, float]]:
    """The ink runs (top, bottom), drawing px, down the column at drawing x ``x_px``, read from
    the outline rasterised at 8 samples a drawing px."""
    from glyph2vec.outlines.coverage import recording_coverage

    side = 600 * 8
    s = 8 / k  # bitmap px per font unit
    cov = recording_coverage(rec, side, (s, 0, 0, s, -origin[0] * s, -(origin[1] - 600 * k) * s))
    col = cov[::-1][:, int(x_px * 8)] >= 0.5  # rows from the drawing's top
    edges = np.flatnonzero(np.diff(np.concatenate([[0], col.astype(int), [0]])))
    return [(a / 8, b / 8) for a, b in zip(edges[::2], edges[1::2])]


def on_curve(rec) -> np.ndarray:
    from fontTools.pens.basePen import decomposeQuadraticSegment

    pts = [a[-1] for op, a in rec if op in ("moveTo", "lineTo")]
    pts += [e for op, a in rec if op == "qCurveTo" for _, e in decomposeQuadraticSegment(a)]
    return np.array(pts, float)


@pytest.fixture(scope="module")
def outlines(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("large")
    im = drawing()
    return {"clean": written(tmp, im, "clean"), "scan": written(tmp, scanned(im), "scan")}


@pytest.mark.parametrize("kind", ["clean", "scan"])
def test_a_large_drawing_keeps_its_hairline_and_its_sharp_serif(outlines, kind):
    rec, k, origin = outlines[kind]
    # the hairline, half a canvas pixel thick, is there at its drawn place and thickness: within
    # 1 px (clean) or 2 px (the scan's blur and noise) of 6 px, its middle within 1 px of the drawn
    runs = [r for r in ink_run(rec, k, origin, 420) if r[1] - r[0] > 0.5]
    assert len(runs) == 1, runs
    top, bottom = runs[0]
    assert abs((bottom - top) - 6) <= (1.0 if kind == "clean" else 2.0), runs
    assert abs((top + bottom) / 2 - 300) <= 1.0, runs
    # the serif's 50-degree tip stays a sharp on-curve point within 2 px (clean) or 4 px of where it was drawn
    tip = np.array([origin[0] + SERIF_TIP[0] * k, origin[1] - SERIF_TIP[1] * k])
    assert np.hypot(*(on_curve(rec) - tip).T).min() <= (2.0 if kind == "clean" else 4.0) * k


def test_a_scan_keeps_no_speck_and_no_notch(outlines):
    from glyph2vec.learning.metrics import wiggle

    rec, k, _ = outlines["scan"]
    clean, kc, _ = outlines["clean"]
    # one contour, as drawn: no dust speck, no hole
    assert sum(op == "closePath" for op, _ in rec) == 1
    # no notch or bump: it turns no more at a fine step than the clean drawing's outline does (+ 0.01)
    assert wiggle(rec, 400 * k) <= wiggle(clean, 400 * kc) + 0.01
    # and the stem's edges stay straight: the ink run down the stem's column is one, 400 px long
    runs = [r for r in ink_run(rec, k, outlines["scan"][2], 290) if r[1] - r[0] > 0.5]
    assert len(runs) == 1 and abs((runs[0][1] - runs[0][0]) - 400) <= 2.0, runs


def test_a_chain_of_sub_canvas_links_keeps_its_holes_at_their_drawn_size(tmp_path):
    """Chain links of 5 px strokes (0.6 of a canvas pixel) drawn at 512 px keep their one outline and
    four holes of the drawn size (rings 50 px across the outside, 45 inside: measured within 2%);
    the same drawing handed over at 64 x 64 blurs the strokes thicker."""
    from fontTools.pens.areaPen import AreaPen
    from fontTools.pens.recordingPen import replayRecording

    im = Image.new("L", (512, 512), 255)
    d = ImageDraw.Draw(im)
    for k in range(4):
        d.ellipse((200, 60 + 95 * k, 300, 160 + 95 * k), outline=0, width=5)
    holes = {}
    for name, image in (("large", im), ("small", im.resize((64, 64), Image.LANCZOS))):
        rec, bounds = vectorized(tmp_path, image, name)
        units_per_px = (bounds[3] - bounds[1]) / 385  # the chain is 385 px tall
        areas, contour = [], []
        for op, args in rec:
            contour.append((op, args))
            if op == "closePath":
                pen = AreaPen()
                replayRecording(contour, pen)
                areas.append(abs(pen.value) / units_per_px ** 2 / (np.pi * 45 ** 2))
                contour = []
        holes[name] = sorted(areas)[:-1]  # all but the outline round the chain
    assert len(holes["large"]) == 4 and all(abs(h - 1) < 0.04 for h in holes["large"]), holes
    assert np.mean(holes["small"]) < 0.92, holes
