from pathlib import Path

import pytest
from fontTools.fontBuilder import FontBuilder
from fontTools.pens.ttGlyphPen import TTGlyphPen

from glyph2vec.shapes.curves import example_shapes


@pytest.fixture(scope="session")
def shapes():
    return example_shapes()


def _rect(pen, x0, y0, x1, y1):
    pen.moveTo((x0, y0)); pen.lineTo((x0, y1)); pen.lineTo((x1, y1)); pen.lineTo((x1, y0)); pen.closePath()


def box_font(path: Path, chars="HIO", upm=1000, cap=700, widths=None, descender_char=None, symbol=False,
             empty=()):
    """A TrueType font whose glyphs are rectangles: char -> box (width, 0 .. cap).

    ``descender_char`` gets a box from -200 to cap. Returns {char: (x0, y0, x1, y1)}.
    """
    widths = widths or {}
    fb = FontBuilder(upm, isTTF=True)
    names = [".notdef"] + [f"g{ord(c)}" for c in chars]
    fb.setupGlyphOrder(names)
    cmap = {ord(c): f"g{ord(c)}" for c in chars}
    fb.setupCharacterMap(cmap)
    glyphs, boxes = {}, {}
    pen = TTGlyphPen(None)
    _rect(pen, 50, 0, 450, cap)
    glyphs[".notdef"] = pen.glyph()
    for c in chars:
        pen = TTGlyphPen(None)
        w = widths.get(c, 300)
        y0 = -200 if c == descender_char else 0
        if c not in empty:
            _rect(pen, 100, y0, 100 + w, cap)
        glyphs[f"g{ord(c)}"] = pen.glyph()
        boxes[c] = (100, y0, 100 + w, cap)
    fb.setupGlyf(glyphs)
    fb.setupHorizontalMetrics({n: (600, 100 if n != ".notdef" else 50) for n in names})
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    fb.setupNameTable({"familyName": "Box", "styleName": "Regular"})
    fb.setupOS2(sCapHeight=cap)
    fb.setupPost()
    if symbol:
        from fontTools.ttLib.tables._c_m_a_p import cmap_format_4
        t = cmap_format_4(4)
        t.platformID, t.platEncID, t.language, t.cmap = 3, 0, 0, cmap
        fb.font["cmap"].tables = [t]
    fb.save(str(path))
    return boxes


@pytest.fixture
def box_font_factory(tmp_path):
    def make(name="box.ttf", **kw):
        path = tmp_path / name
        return path, box_font(path, **kw)
    return make


def assert_valid_font(path: Path) -> None:
    """A font written by glyph2vec passes OTS and reopens in fontTools and Pillow."""
    import ots
    from fontTools.ttLib import TTFont
    from PIL import ImageFont

    r = ots.sanitize(str(path), str(path.with_name(path.name + ".ots")), capture_output=True)
    assert r.returncode == 0, r.stderr
    TTFont(str(path)).getBestCmap()
    ImageFont.truetype(str(path), 40).getbbox("A")


@pytest.fixture(autouse=True)
def _one_torch_thread():
    """Each test's torch ops on one thread: the tests' models are tiny, and a second thread costs more in
    handing work over than it saves (the suite measured 136 s with two, on 2 cores). Commands under test
    set their own threads (models.inference.use_threads), as they do for a user."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


@pytest.fixture(autouse=True)
def _one_cpu_unless_workers_are_tested(request, monkeypatch):
    """Commands under test run on one CPU (no outline workers spawned for a handful of glyphs, one torch
    thread), except in the tests marked ``workers``, which test the workers themselves on every path a
    user's run takes (tests/test_portability.py, tests/test_fonts.py)."""
    if request.node.get_closest_marker("workers") is None:
        from glyph2vec import parallel

        monkeypatch.setattr(parallel, "usable_cpus", lambda: 1)
