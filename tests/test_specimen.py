"""The specimen shows what a font has and what it lacks: --text, the lacking characters named, no line
cut at the right edge, the second font labelled by its name, one alphabet line for a unicase font."""

from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from glyph2vec.cli import main
from glyph2vec.fonts import specimen

SHAPES = Path(__file__).parent.parent / "examples" / "shapes.json"


@pytest.fixture(scope="module")
def caps(tmp_path_factory) -> Path:
    """A unicase font of six capitals (B D H J L O), their lowercase code points on the same glyphs."""
    path = tmp_path_factory.mktemp("spec") / "caps.ttf"
    r = CliRunner().invoke(main, ["-q", "export", str(SHAPES), "-o", str(path), "--family", "Shapes Test"])
    assert r.exit_code == 0, r.output
    return path


def test_a_unicase_font_shows_its_alphabet_once_and_names_what_it_lacks(caps):
    lines = specimen._lines(caps)
    assert [t for t, px in lines if px == specimen.ALPHABET_PX] == ["BDHJLO"]
    lacks = specimen.lacking(caps)
    assert "A" in lacks and "0" in lacks and "B" not in lacks and "b" not in lacks and " " not in lacks


def test_text_is_set_and_its_missing_characters_named(caps, tmp_path):
    r = CliRunner().invoke(main, ["specimen", str(caps), "-o", str(tmp_path / "s.html"), "--text", "HOLD ON, 9!"])
    assert r.exit_code == 0, r.output
    html = (tmp_path / "s.html").read_text()
    lacks = specimen.lacking(caps, "HOLD ON, 9!")
    assert lacks.endswith("9,!") and "N" in lacks  # the alphabet's and digits' first, then the text's
    assert "HOLD O" in html and f"not in the font ({len(lacks)}): {' '.join(lacks)}" in html
    assert "Hamburgefonstiv" not in html and "quick brown" not in html
    r = CliRunner().invoke(main, ["specimen", str(caps), "-o", str(tmp_path / "e.png"), "--text", " "])
    assert r.exit_code == 2 and "empty" in r.output


def test_the_waterfall_is_not_cut_and_the_second_font_is_labelled_by_its_name(caps, tmp_path):
    text = "HOLDBJ" * 8  # at 200 px far wider than the default sheet
    gray = specimen.specimen_image(caps, compare=caps, text=text)
    assert gray.shape[1] > 2400
    ink_cols = np.nonzero((gray < 128).any(axis=0))[0]
    assert ink_cols.max() < gray.shape[1] - specimen.MARGIN // 2  # the longest line ends inside the sheet
    assert specimen.font_label(caps) == "Shapes Test Regular"
    r = CliRunner().invoke(main, ["specimen", str(caps), "-o", str(tmp_path / "c.html"), "--compare", str(caps)])
    assert r.exit_code == 0 and ">Shapes Test Regular<" in (tmp_path / "c.html").read_text()
    assert ">true<" not in (tmp_path / "c.html").read_text()
    r = CliRunner().invoke(main, ["specimen", str(caps), "-o", str(tmp_path / "c.png"), "--compare", str(caps)])
    assert r.exit_code == 0 and Image.open(tmp_path / "c.png").width == 2400


def test_a_capitals_only_font_is_unicase_unless_told(caps, tmp_path):
    from fontTools.ttLib import TTFont

    cmap = TTFont(str(caps)).getBestCmap()
    assert cmap[ord("b")] == cmap[ord("B")]  # the lowercase code point types the capital
    r = CliRunner().invoke(main, ["-q", "export", str(SHAPES), "-o", str(tmp_path / "n.ttf"), "--no-unicase"])
    assert r.exit_code == 0, r.output
    cmap = TTFont(str(tmp_path / "n.ttf")).getBestCmap()
    assert ord("B") in cmap and ord("b") not in cmap
    assert "b" in specimen.lacking(tmp_path / "n.ttf")
