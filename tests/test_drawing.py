"""How a reference is drawn (glyph2vec.images.drawing): solid, outline (hollow), inline and stencil letters
made here from boxes and rings, and what style-transfer does with each."""

import numpy as np
import pytest
from click.testing import CliRunner
from fontTools.pens.recordingPen import RecordingPen
from fontTools.ttLib import TTFont
from PIL import Image
from scipy import ndimage

from glyph2vec.cli import main
from glyph2vec.images.drawing import Style, filled, read_drawing
from glyph2vec.shapes.contours import disk

SIDE, CAP = 260, 200  # the images' side and the letters' height, pixels


def _h(stem=36) -> np.ndarray:
    ink = np.zeros((SIDE, SIDE), bool)
    top, left = 30, 60
    ink[top:top + CAP, left:left + stem] = True
    ink[top:top + CAP, left + 140 - stem:left + 140] = True
    ink[top + 85:top + 85 + stem * 3 // 4, left:left + 140] = True
    return ink


def _o(stem=36) -> np.ndarray:
    yy, xx = np.mgrid[:SIDE, :SIDE]
    r = ((yy - 130) / 100.0) ** 2 + ((xx - 130) / 80.0) ** 2
    inner = ((yy - 130) / (100.0 - stem)) ** 2 + ((xx - 130) / (80.0 - stem)) ** 2
    return (r <= 1) & (inner > 1)


def _line(solid: np.ndarray, width: int) -> np.ndarray:
    """The solid's contour drawn as a line ``width`` pixels wide centred on its edge: an outline letter."""
    half = width / 2
    return ndimage.binary_dilation(solid, disk(half)) & ~ndimage.binary_erosion(solid, disk(half))


def _gray(ink: np.ndarray) -> np.ndarray:
    return np.where(ink, 0.0, 1.0).astype(np.float32)


def test_solid_letters_are_solid_even_thin_ones():
    for char, ink in (("H", _h()), ("O", _o()), ("O", _o(stem=10)), ("H", _h(stem=12))):
        assert read_drawing(_gray(ink), char).style is Style.SOLID, char


def test_an_outline_letter_is_read_with_its_line_and_filled_back_to_its_solid():
    for char, solid in (("H", _h()), ("O", _o())):
        d = read_drawing(_gray(_line(solid, 8)), char)
        assert d.style is Style.OUTLINE, char
        assert d.line * CAP == pytest.approx(8, rel=0.25)
        back = filled(_gray(_line(solid, 8)), d) < 0.5
        assert (back & solid).sum() / (back | solid).sum() >= 0.95
    # a solid O read as an unknown letter is solid too (no letter has more than two counters)
    assert read_drawing(_gray(_o()), None).style is Style.SOLID


def test_inline_and_stencil_letters_are_told_apart():
    h = _h()
    inline = h & ~(ndimage.binary_erosion(h, disk(10)) & ~ndimage.binary_erosion(h, disk(13)))
    assert read_drawing(_gray(inline), "H").style is Style.INLINE
    stencil = _o()
    stencil[:, 126:134] = False  # cut at the top and the bottom
    d = read_drawing(_gray(stencil), "O")
    assert d.style is Style.STENCIL and d.pieces == 2
    assert "stencil" in d.describe() and "2 pieces" in d.describe()


def test_an_outline_face_drawn_too_small_is_not_called_a_stencil():
    """At 64 px an outline face's hairline contour breaks into pieces: it is refused saying it may be an
    outline face drawn too small, not as a stencil."""
    small = np.asarray(Image.fromarray(np.uint8(_gray(_line(_o(), 6)) * 255)).resize((64, 64), Image.BILINEAR),
                       np.float32) / 255.0
    small = np.where(small < 0.5, 0.0, 1.0).astype(np.float32)
    small[30:34, :] = 1.0  # the hairline broken where it thins
    d = read_drawing(small, "O")
    assert d.style is Style.STENCIL and d.maybe_small_outline, d
    assert "may be an outline (hollow) face drawn too small" in d.describe() and "stencil" not in d.describe()
    big = _o()
    big[:, 126:134] = False
    assert not read_drawing(_gray(big), "O").maybe_small_outline  # a stencil's strokes are not lines


def _save(ink, path):
    Image.fromarray(np.uint8(_gray(ink) * 255)).save(path)
    return path


def _contours(font: TTFont, char: str) -> int:
    rec = RecordingPen()
    font.getGlyphSet()[font.getBestCmap()[ord(char)]].draw(rec)
    return sum(1 for op, _ in rec.value if op == "moveTo")


def test_style_transfer_writes_an_outline_font_from_an_outline_reference_and_refuses_a_stencil(tmp_path):
    ref = _save(_line(_h(), 8), tmp_path / "H.png")
    r = CliRunner().invoke(main, ["style-transfer", str(ref), "-o", str(tmp_path / "f.ttf"), "--chars", "HIO"])
    assert r.exit_code == 0, r.output
    assert "outline (hollow)" in r.output
    font = TTFont(tmp_path / "f.ttf")
    # every glyph is drawn as its contour: an H's one contour becomes two (the line's two sides), an O's two four
    assert _contours(font, "H") == 2 and _contours(font, "I") == 2 and _contours(font, "O") == 4
    stencil = _o()
    stencil[:, 126:134] = False
    ref = _save(stencil, tmp_path / "O.png")
    r = CliRunner().invoke(main, ["style-transfer", str(ref), "-o", str(tmp_path / "s.ttf")])
    assert r.exit_code == 1 and "Traceback" not in r.output
    assert len(r.output.strip().splitlines()) == 1 and "O.png: a stencil letter" in r.output
    assert not (tmp_path / "s.ttf").exists()
    r = CliRunner().invoke(main, ["style-transfer", str(ref), "-o", str(tmp_path / "s.ttf"), "--as-solid",
                                  "--chars", "HO"])
    assert r.exit_code == 0 and "outline" not in r.output, r.output
    solid = TTFont(tmp_path / "s.ttf")  # taken as a solid letter: drawn solid, not as contours
    assert _contours(solid, "H") == 1 and _contours(solid, "O") == 2
