"""Alternates (a letter drawn twice) and ligatures as glyphs of a written font: names, calt and liga as
HarfBuzz shapes them, kerning classes, UFO sources."""

import pytest
from fontTools.pens.recordingPen import RecordingPen
from fontTools.ttLib import TTFont

from glyph2vec.charsets import glyph_key, parse_entries, parse_ligatures, sample_keys
from glyph2vec.errors import InputError
from glyph2vec.fonts.build import kerning_pairs, with_alternates, write_font
from glyph2vec.fonts.metadata import glyph_name, key_of_glyph_name
from glyph2vec.outlines.outline import GlyphOutline

from conftest import assert_valid_font


def _box(width: float, height: float = 500, notch: int = 0) -> GlyphOutline:
    """A box glyph (clockwise, TrueType's way); ``notch`` makes samples of one letter differ."""
    rec = RecordingPen()
    x0, x1 = 50, 50 + width
    rec.moveTo((x0, 0)); rec.lineTo((x0, height + notch)); rec.lineTo((x1, height)); rec.lineTo((x1, 0))
    rec.closePath()
    return GlyphOutline(tuple(rec.value), (x0, 0, x1, height + notch), int(width) + 100)


@pytest.fixture(scope="module")
def outlines():
    out = {c: _box(200 + 20 * k) for k, c in enumerate("abeilntfAVT")}
    for c in "antl":
        out[glyph_key(c, 1)] = _box(200, notch=30)
    out["fi"] = _box(420)
    out["ffi"] = _box(600)
    return out


def _shaped(path, text: str) -> list[str]:
    import uharfbuzz as hb

    blob = hb.Blob.from_file_path(str(path))
    font = hb.Font(hb.Face(blob))
    buf = hb.Buffer()
    buf.add_str(text)
    buf.guess_segment_properties()
    hb.shape(font, buf)
    order = TTFont(str(path)).getGlyphOrder()
    return [order[i.codepoint] for i in buf.glyph_infos]


def test_keys_and_names_round_trip():
    assert parse_entries("ab a {fi} f_f_i upper")[:5] == ["a", "b", "a", "fi", "ffi"]
    assert sample_keys(["a", "b", "a", "a"]) == ["a", "b", "a 1", "a 2"]
    assert parse_ligatures("fi f_l th") == ["fi", "fl", "th"]
    with pytest.raises(InputError, match="one character"):
        parse_ligatures("fi x")
    with pytest.raises(InputError, match="unclosed"):
        parse_entries("ab{fi")
    for key, name in [("a", "a"), ("A", "A"), ("a 1", "a.alt1"), ("fi", "f_i"), ("T 2", "T.alt2"), ("1", "one")]:
        assert glyph_name(key) == name
        assert key_of_glyph_name(name) == key
    assert key_of_glyph_name("a.sc") is None


@pytest.mark.parametrize("fmt", ["ttf", "otf"])
def test_calt_cycles_samples_and_liga_makes_ligatures(outlines, tmp_path, fmt):
    path = tmp_path / f"alt.{fmt}"
    write_font(outlines, path, family="Alt Test")
    assert_valid_font(path)
    font = TTFont(str(path))
    assert {"a.alt1", "n.alt1", "t.alt1", "l.alt1", "f_i", "f_f_i"} <= set(font.getGlyphOrder())
    assert "a.alt1" not in font.getBestCmap().values()  # alternates take no code point
    names = _shaped(path, "banana little")
    assert names == ["b", "a", "n", "a.alt1", "n.alt1", "a", "space",
                     "l", "i", "t", "t.alt1", "l.alt1", "e"]
    for letter in "antl":  # both samples used; no sample follows itself
        seen = [n for n in names if n.split(".")[0] == letter]
        assert set(seen) == {letter, f"{letter}.alt1"}
        assert all(x != y for x, y in zip(seen, seen[1:]))
    assert _shaped(path, "fine")[0] == "f_i"
    assert _shaped(path, "ffi")[0] == "f_f_i"  # the longest ligature first
    assert _shaped(path, "aaa") == ["a", "a.alt1", "a"]


def test_alternates_kern_with_their_default(outlines):
    pairs = kerning_pairs({**outlines, "V": _box(300, 700), "A": _box(300, 700)})
    for (a, b), v in pairs.items():
        if a == "a" and (b in "ant"):
            assert pairs[(glyph_key(a, 1), b)] == v
    assert with_alternates({("a", "V"): -40}, ["a", "a 1", "V"]) == {("a", "V"): -40, ("a 1", "V"): -40}
    from glyph2vec.fonts.ufo import _groups

    pairs = with_alternates({("a", "V"): -40, ("V", "a"): -30, ("T", "o"): -60}, ["a", "a 1", "V", "T", "o"])
    groups, _ = _groups({(glyph_name(x), glyph_name(y)): v for (x, y), v in pairs.items()})
    assert ["a", "a.alt1"] in groups.values()  # the UFO's kerning classes put an alternate with its default


def test_ufo_carries_alternates_ligatures_and_features(outlines, tmp_path):
    import ufo2ft
    import ufoLib2

    from glyph2vec.fonts.ufo import read_ufo, write_ufo

    path = tmp_path / "alt.ufo"
    write_ufo(outlines, path, family="Alt Test")
    ufo = ufoLib2.Font.open(path)
    assert {"a.alt1", "f_i"} <= set(ufo.keys())
    assert "feature calt" in ufo.features.text and "feature liga" in ufo.features.text
    assert set(read_ufo(path).outlines) == set(outlines)  # read back by their names
    ttf = ufo2ft.compileTTF(ufo)
    ttf.save(str(tmp_path / "from-ufo.ttf"))
    assert _shaped(tmp_path / "from-ufo.ttf", "banana")[3] == "a.alt1"
