"""UFO sources for font editors (RoboFont, Glyphs, FontLab, FontForge; fontmake and ufo2ft build
from them), written and read through ufoLib2.

A UFO written here holds what the TTF that :func:`glyph2vec.fonts.build.build_font` writes holds, in
the form an editor keeps: the same glyphs (AGL names, the same Unicode mapping, a capitals-only
font's capitals typed for lowercase too), outlines quadratic as in the TTF or cubic (exact degree
elevation), fontinfo (family, style, UPM, vertical metrics measured the same way), kerning as
``kerning.plist`` pairs with groups where glyphs kern alike, ``features.fea`` with the language
systems the TTF's GPOS declares, and the glyph order and glyph2vec's version and source in lib.
ufo2ft builds it into the TTF glyph2vec writes directly (tests/test_ufo.py).
"""

from __future__ import annotations

import os
import plistlib
import re
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

from fontTools.pens.basePen import BasePen
from fontTools.pens.recordingPen import RecordingPen
from fontTools.pens.reverseContourPen import ReverseContourPen

from .. import __version__
from ..charsets import is_glyph_key
from ..files import staging_prefix, sweep_stale
from ..limits import MAX_COORDINATE, MAX_GLYPHS, MAX_POINTS
from ..shapes.convention import DEFAULT, Convention
from .build import kerning_pairs
from .metadata import (LANGUAGE_SYSTEMS, VENDOR_ID, FontWriteError, font_metadata, glyph_name, key_of_glyph_name,
                       style_link, win_metrics)
from ..outlines.outline import GlyphOutline

#: Curve kinds a UFO's outlines may be written in.
CURVE_KINDS = ("quadratic", "cubic")
#: The lib key under which a UFO records what wrote it and from what.
LIB_KEY = "org.glyph2vec"


class UFOError(FontWriteError):
    """A UFO cannot be written or read."""


class _CubicPen(BasePen):
    """Forwards to ``other`` with every quadratic segment as a cubic: BasePen's own exact degree
    elevation (the same curves)."""

    def __init__(self, other):
        super().__init__(None)
        self.other = other

    def _moveTo(self, pt):
        self.other.moveTo(pt)

    def _lineTo(self, pt):
        self.other.lineTo(pt)

    def _curveToOne(self, pt1, pt2, pt3):
        self.other.curveTo(pt1, pt2, pt3)

    def _closePath(self):
        self.other.closePath()


def _groups(pairs: dict[tuple[str, str], int]) -> tuple[dict, dict]:
    """Kerning groups where glyphs kern alike: left glyphs with the same row of (right, value) share a
    ``public.kern1`` group, right glyphs with the same column a ``public.kern2`` group (2+ members).
    -> (groups {name: [glyphs]}, kerning {(left or group, right or group): value}), the same
    adjustment for every glyph pair as ``pairs``."""
    def alike(side: int) -> dict[str, str]:
        rows: dict[str, set] = {}
        for (a, b), v in pairs.items():
            rows.setdefault((a, b)[side], set()).add(((b, a)[side], v))
        by_row: dict[frozenset, list] = {}
        for g, row in rows.items():
            by_row.setdefault(frozenset(row), []).append(g)
        prefix = "public.kern1." if side == 0 else "public.kern2."
        return {g: prefix + sorted(members)[0] for members in by_row.values() if len(members) > 1 for g in members}

    left, right = alike(0), alike(1)
    groups: dict[str, list] = {}
    for g, name in list(left.items()) + list(right.items()):
        groups.setdefault(name, []).append(g)
    kerning = {}
    for (a, b), v in pairs.items():
        kerning[(left.get(a, a), right.get(b, b))] = v
    return {k: sorted(v) for k, v in groups.items()}, kerning


def build_ufo(outlines: dict[str, GlyphOutline], family: str = "Glyph2vec", style: str = "Regular",
              version: str = "1.000", convention: Convention = DEFAULT, kern: bool = True,
              curves: str = "quadratic", source: dict | None = None, pairs: dict | None = None,
              unicase: bool = True):
    """A ufoLib2 Font of per-character outlines, holding what :func:`glyph2vec.fonts.build.build_font` puts in a TTF.
    ``curves``: "quadratic" (the TTF's own points) or "cubic"; ``source``: what the font was made
    from (checkpoint, references), kept in lib under :data:`LIB_KEY`; ``pairs``: the kerning
    ({(char, char): units}) instead of the outlines' own."""
    import ufoLib2

    if curves not in CURVE_KINDS:
        raise UFOError(f"unknown curve kind {curves!r} (use one of {', '.join(CURVE_KINDS)})")
    c = convention
    meta = font_metadata(outlines, family, style, version, c, unicase)
    font = ufoLib2.Font()
    for name, (outline, unicodes) in meta.glyphs.items():
        g = font.newGlyph(name)
        g.width = outline.advance
        g.unicodes = list(unicodes)
        pen = ReverseContourPen(g.getPen())  # a UFO winds PostScript's way: outer contours counter-clockwise
        outline.draw(pen if curves == "quadratic" else _CubicPen(pen))
    major, _, minor = version.partition(".")
    info = font.info
    info.familyName, info.styleName = family, style
    linked_family, linked_style, _ = style_link(family, style)
    info.styleMapFamilyName = linked_family
    info.styleMapStyleName = linked_style.lower() if linked_style.lower() in ("regular", "bold", "italic", "bold italic") \
        else "regular"
    info.unitsPerEm = c.upm
    asc, desc, gap = meta.ascender, meta.descender, meta.line_gap
    info.ascender, info.descender = asc, desc
    info.capHeight, info.xHeight = meta.cap_height, meta.x_height
    info.versionMajor, info.versionMinor = int(major or 1), int(minor or 0)
    info.openTypeOS2TypoAscender, info.openTypeOS2TypoDescender, info.openTypeOS2TypoLineGap = asc, desc, gap
    info.openTypeHheaAscender, info.openTypeHheaDescender, info.openTypeHheaLineGap = asc, desc, gap
    # the glyphs' extent, as the TTF
    info.openTypeOS2WinAscent, info.openTypeOS2WinDescent = win_metrics(o.bounds for o, _ in meta.glyphs.values())
    info.openTypeOS2WeightClass = meta.weight_class
    info.openTypeOS2Selection = [7]  # USE_TYPO_METRICS, as the TTF (metadata.fs_selection); ufo2ft sets the rest
    info.openTypeOS2VendorID = VENDOR_ID
    info.openTypeOS2Type = []  # installable embedding (fsType 0)
    _structure_info(info, outlines)
    if kern:
        pairs = kerning_pairs(outlines) if pairs is None else pairs
        groups, kerning = _groups({(glyph_name(a), glyph_name(b)): v for (a, b), v in pairs.items()})
        font.groups.update(groups)
        font.kerning.update(kerning)
    from .features import substitution_features

    font.features.text = LANGUAGE_SYSTEMS + substitution_features(outlines)
    font.lib["public.glyphOrder"] = list(meta.glyphs)
    font.lib[LIB_KEY] = {"version": __version__, **{k: str(v) for k, v in (source or {}).items()}}
    return font


def _structure_info(info, outlines: dict) -> None:
    """The font's measured structure in its fontinfo, as the binary fonts carry it: the italic angle and
    the PostScript blue zones and stems (the zones a font editor shows; ufo2ft writes them into CFF)."""
    from .build import cff_private
    from ..outlines.tidy import font_structure

    structure = font_structure(outlines)
    private = cff_private(structure)
    info.italicAngle = -structure.italic_angle
    info.postscriptBlueValues = private.get("BlueValues", [])
    info.postscriptOtherBlues = private.get("OtherBlues", [])
    info.postscriptStemSnapH = [private["StdHW"]] if "StdHW" in private else []
    info.postscriptStemSnapV = [private["StdVW"]] if "StdVW" in private else []


def write_ufo(outlines: dict[str, GlyphOutline], path: Path, **kwargs) -> None:
    """Build and write a UFO atomically: into a temporary folder beside ``path``, then renamed onto
    it (an existing UFO there is replaced only once the new one is complete)."""
    path = Path(path)
    font = build_ufo(outlines, **kwargs)
    sweep_stale(path)
    tmp = Path(tempfile.mkdtemp(prefix=staging_prefix(path), dir=path.parent))
    try:
        font.save(tmp / path.name)
        if path.exists():
            old = tmp / "old"
            os.rename(path, old)
        os.rename(tmp / path.name, path)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


@dataclass(frozen=True)
class UFOSource:
    """What :func:`read_ufo` reads of a UFO."""

    outlines: dict  # {char: GlyphOutline in font units}
    pairs: dict | None  # its kerning flattened to character pairs, or None when it has none
    family: str | None  # fontinfo's familyName (None when unset)
    style: str | None  # fontinfo's styleName


def _unreadable(path: Path, exc: Exception) -> UFOError:
    """One line for a UFO that ufoLib2 cannot open: which file of it is missing or broken."""
    msg = str(exc)
    missing = re.search(r"'([\w.]+\.plist)' is missing", msg)
    if missing:
        return UFOError(f"{path}: {missing.group(1)} is missing (a UFO source holds one)")
    broken = re.search(r"'([\w.]+\.plist)' could not be read", msg)
    if broken:
        return UFOError(f"{path}: {broken.group(1)} is not a valid property list")
    first = msg.strip().splitlines()[0] if msg.strip() else type(exc).__name__
    return UFOError(f"{path}: not a readable UFO ({first})")


def _glyph_files(path: Path) -> dict[str, str]:
    """{glyph name: its .glif's path inside the UFO} of the default layer, as far as it can be read."""
    try:
        with open(path / "glyphs" / "contents.plist", "rb") as f:
            return {name: f"glyphs/{file}" for name, file in plistlib.load(f).items()}
    except Exception:  # noqa: BLE001 - the error being reported is the UFO's, not this one
        return {}


def _bad_glyph(path: Path, name: str, exc: Exception) -> UFOError:
    where = _glyph_files(path).get(name, f"glyph {name}")
    msg = str(exc)
    if "invalid XML" in msg:
        problem = "is not valid XML"
    elif "does not exist" in msg:
        problem = "is missing (contents.plist names it)"
    else:
        problem = f"cannot be read ({msg.strip().splitlines()[0] if msg.strip() else type(exc).__name__})"
    return UFOError(f"{path}: glyph {name} ({where}) {problem}")


def _check_points(path: Path, glyph) -> None:
    """A UFO glyph's points and advance: at most :data:`MAX_POINTS`, each finite and within
    :data:`MAX_COORDINATE` units of the origin; else one line naming the glyph."""
    import math

    points = [(pt.x, pt.y) for contour in glyph.contours for pt in contour]
    points += [(c.transformation[4], c.transformation[5]) for c in glyph.components]
    if len(points) > MAX_POINTS:
        raise UFOError(f"{path}: glyph {glyph.name} has {len(points)} points; at most {MAX_POINTS}")
    for x, y in points + [(glyph.width, 0.0)]:
        if not (math.isfinite(x) and math.isfinite(y)):
            raise UFOError(f"{path}: glyph {glyph.name} has a point or an advance that is not a number ({x}, {y})")
        if max(abs(x), abs(y)) > MAX_COORDINATE:
            raise UFOError(f"{path}: glyph {glyph.name} has a point or an advance {max(abs(x), abs(y)):g} units "
                           f"from the origin; at most {MAX_COORDINATE}")


def read_ufo(path: Path) -> UFOSource:
    """A UFO (e.g. one a designer edited) -> its outlines (each glyph's first Unicode names its
    character), kerning flattened to character pairs, and names. Cubic outlines are converted to
    quadratic (cu2qu, within 1 unit) so every format can be written; contours are wound TrueType's way
    (outer clockwise), as :func:`glyph2vec.outlines.fit.glyph_outline`'s. A broken or incomplete UFO
    raises :class:`UFOError` naming the file of it at fault."""
    import ufoLib2
    from fontTools.pens.cu2quPen import Cu2QuPen

    path = Path(path)
    if not path.is_dir():
        raise UFOError(f"{path}: not a UFO source (a .ufo folder)" if path.exists() else f"{path}: does not exist")
    try:
        font = ufoLib2.Font.open(path)
    except Exception as exc:  # noqa: BLE001 - ufoLib2 raises many kinds for a broken source
        raise _unreadable(path, exc) from None
    glyphs = []
    for name in list(font.keys()):
        try:
            glyphs.append(font[name])
        except Exception as exc:  # noqa: BLE001 - a broken .glif fails in fontTools' parser
            raise _bad_glyph(path, name, exc) from None
    if len(glyphs) > MAX_GLYPHS:
        raise UFOError(f"{path}: {len(glyphs)} glyphs; at most {MAX_GLYPHS}")
    outlines, char_of = {}, {}
    for g in glyphs:
        if g.name in (".notdef", "space"):
            continue
        ch = chr(g.unicodes[0]) if g.unicodes else key_of_glyph_name(g.name)  # alternates and ligatures by name
        if ch is None or not is_glyph_key(ch):  # a control character's glyph (CR, NUL) is no glyph of ours
            continue
        _check_points(path, g)
        rec = RecordingPen()
        g.draw(Cu2QuPen(rec, max_err=1.0, reverse_direction=True))  # back to TrueType's winding
        outlines[ch] = GlyphOutline.from_recording(rec.value, int(round(g.width)))
        char_of[g.name] = ch
    if not outlines:
        raise UFOError(f"{path}: the UFO has no glyph with a Unicode value")
    family, style = font.info.familyName, font.info.styleName
    if not font.kerning:
        return UFOSource(outlines, None, family, style)
    members = {name: list(glyphs) for name, glyphs in font.groups.items()}
    pairs = {}
    # a glyph's own pair wins over a group's: glyph-glyph pairs first, group-group last
    for (a, b), v in sorted(font.kerning.items(), key=lambda kv: (kv[0][0] in members) + (kv[0][1] in members)):
        for ga in members.get(a, [a]):
            for gb in members.get(b, [b]):
                if ga in char_of and gb in char_of:
                    pairs.setdefault((char_of[ga], char_of[gb]), int(round(v)))
    return UFOSource(outlines, pairs, family, style)
