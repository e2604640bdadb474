"""Outlines, fonts and SVG: a field becomes an outline here (:func:`glyph_outline`), and outlines
become TTF/OTF/WOFF2 fonts and SVG documents; fonts are read here for the datasets.

Outlines arrive here drawn onto fontTools pens in *field* coordinates (see
:mod:`glyph2vec.shapes.convention`) and leave as glyph images, SVG documents or fonts.
The field -> font-units mapping, with its single y-flip, is
:meth:`Convention.field_to_font`; this module only composes with it.
"""

from __future__ import annotations

import hashlib
import io
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from fontTools.misc.transform import Transform
from fontTools.pens.boundsPen import BoundsPen
from fontTools.pens.recordingPen import DecomposingRecordingPen, RecordingPen
from fontTools.pens.transformPen import TransformPen
from fontTools.ttLib import TTCollection, TTFont

from ..shapes.convention import DEFAULT, Convention, char_metrics
from ..errors import Glyph2vecError
from ..files import write_atomic

FONT_SUFFIXES = (".ttf", ".otf", ".woff", ".woff2", ".ttc", ".otc")


class FontReadError(Glyph2vecError):
    """A font cannot be used; ``reason`` is a short machine-friendly tag."""

    def __init__(self, reason: str, detail: str = ""):
        super().__init__(f"{reason}: {detail}" if detail else reason)
        self.reason = reason
        self.detail = detail


# --------------------------------------------------------------------------- reading


def split_font_path(path: str) -> tuple[Path, int]:
    """A dataset's font path, ``file`` or ``file#index`` (a face of a collection) -> (file, face index)."""
    file, _, index = str(path).partition("#")
    return Path(file), int(index or 0)


def open_font_path(path: str) -> TTFont:
    """The face a dataset's font path (``file`` or ``file#index``) names (:func:`split_font_path`)."""
    file, index = split_font_path(path)
    return open_fonts(file)[index]


def open_fonts(path: Path) -> list[TTFont]:
    """Open a font file; a collection gives one TTFont per face."""
    try:
        if path.suffix.lower() in (".ttc", ".otc"):
            return list(TTCollection(str(path), lazy=True).fonts)
        return [TTFont(str(path), lazy=True)]
    except Exception as exc:  # noqa: BLE001 - fontTools raises many kinds for a broken file
        raise FontReadError("unreadable", f"{type(exc).__name__}: {exc}") from None


def _is_symbol_font(font: TTFont) -> bool:
    cmap = font.get("cmap")
    if cmap is None:
        return True
    return all(t.platformID == 3 and t.platEncID == 0 for t in cmap.tables)


def _field_to_pixels(size: int) -> Transform:
    """Field square -> FreeType bitmap coordinates (origin bottom-left, y up)."""
    half = size / 2.0
    return Transform(half, 0, 0, -half, half, half)


@dataclass(frozen=True)
class FontGlyphs:
    """Glyph images of one face in the dataset convention."""

    images: np.ndarray  # (C, S, S) uint8, 255 = paper, 0 = ink
    units_per_field: float  # the face's scale (font units per field unit)
    outline_hash: str  # identifies the outlines; equal hashes = duplicate faces
    fit_scale: float = 1.0  # < 1 when the face was shrunk so that every glyph fits the canvas


def render_font(font: TTFont, chars: str, size: int, convention: Convention = DEFAULT) -> FontGlyphs:
    """Render ``chars`` of ``font`` in the dataset convention.

    One uniform scale per face puts its cap height (the 'H' ink height, else OS/2
    capHeight, else the tallest requested glyph) on ``convention.cap_height``; the
    scale is reduced for the whole face if any glyph would leave the canvas.
    Each glyph is centred horizontally; the baseline sits at ``baseline_y``.
    Raises :class:`FontReadError` with reasons ``symbol-font``, ``missing-char``,
    ``empty-outline``, ``unreadable``.
    """
    from fontTools.pens.freetypePen import FreeTypePen

    try:
        if _is_symbol_font(font):
            raise FontReadError("symbol-font")
        cmap = font.getBestCmap() or {}
        glyphset = font.getGlyphSet()
        names = []
        for ch in chars:
            name = cmap.get(ord(ch))
            if name is None or name not in glyphset:
                raise FontReadError("missing-char", repr(ch))
            names.append(name)
        recordings, boxes = [], []
        for ch, name in zip(chars, names):
            rec = DecomposingRecordingPen(glyphset)
            glyphset[name].draw(rec)
            bp = BoundsPen(None)
            rec.replay(bp)
            if bp.bounds is None or bp.bounds[2] <= bp.bounds[0] or bp.bounds[3] <= bp.bounds[1]:
                raise FontReadError("empty-outline", repr(ch))
            recordings.append(rec)
            boxes.append(bp.bounds)
        cap_units = _cap_height_units(font, chars, boxes, glyphset, cmap)
    except FontReadError:
        raise
    except Exception as exc:  # noqa: BLE001 - a broken font can fail anywhere in fontTools
        raise FontReadError("unreadable", f"{type(exc).__name__}: {exc}") from None

    c = convention
    scale = cap_scale = c.cap_height / cap_units  # field units per font unit
    room_x = 2.0 - 2 * c.margin
    room_up = c.baseline_y + 1.0 - c.margin
    room_down = 1.0 - c.margin - c.baseline_y
    for x0, y0, x1, y1 in boxes:
        scale = min(scale, room_x / (x1 - x0))
        if y1 > 0:
            scale = min(scale, room_up / y1)
        if y0 < 0:
            scale = min(scale, room_down / -y0)
    to_pixels = _field_to_pixels(size)
    images = np.empty((len(chars), size, size), dtype=np.uint8)
    digest = hashlib.sha1()
    for i, (rec, (x0, _, x1, _)) in enumerate(zip(recordings, boxes)):
        to_field = Transform(*c.font_to_field(1.0 / scale, (x0 + x1) / 2.0))
        pen = FreeTypePen(None)
        rec.replay(pen)
        coverage = pen.array(width=size, height=size, transform=to_pixels.transform(to_field))
        images[i] = np.round(255.0 * (1.0 - np.clip(coverage, 0.0, 1.0))).astype(np.uint8)
        digest.update(repr(rec.value).encode())
    return FontGlyphs(images, 1.0 / scale, digest.hexdigest(), scale / cap_scale)


def _cap_height_units(font, chars, boxes, glyphset, cmap) -> float:
    name = cmap.get(ord("H"))
    if name is not None and name in glyphset:
        bp = BoundsPen(glyphset)
        glyphset[name].draw(bp)
        if bp.bounds is not None and bp.bounds[3] > 0:
            return float(bp.bounds[3])
    os2 = font.get("OS/2")
    cap = getattr(os2, "sCapHeight", 0) if os2 is not None else 0
    if cap and cap > 0:
        return float(cap)
    return float(max(b[3] for b in boxes))


# --------------------------------------------------------------------------- outlines

#: Contours enclosing less than this many square font units are specks and dropped.
DEFAULT_SPECK_AREA = 100.0
#: Outline settings by source, named once. ``FOLLOWED``: a field that follows an input image
#: (vectorize's default). Chosen by measurement (BENCHMARKS.md): on the bench's 104 followed capitals
#: tolerance 4 units gave 1.65x the true font's points, 6 units 1.47x for 0.002 IoU at 256; corners
#: at 40 degrees gave 1.16x the true outlines' sharp turns, 55 1.05x (60 misses the 67-degree junction
#: of the two discs of the analytic B, the test shapes).
FOLLOWED = dict(tolerance=6.0, corner_angle=55.0, clean_radius=8.0, spur_radius=4.0, smooth=8.0)
#: The pitch (field units) of the field FOLLOWED was chosen on: a 64x64 image followed 4x finer.
FOLLOWED_PITCH = 2.0 / 256
#: ``CURVES``: a model's own curves (style-transfer, export, reconstruct, interpolate, vectorize
#: --no-follow). The decoder's seams (steps, notches and spurs where primitives meet) are about one
#: 64x64 canvas pixel (19 font units) across, a scale below which the model can say nothing of the
#: shape: notches up to 24 units are closed, spurs up to 16 opened, the outline smoothed over 16 and
#: fitted within 20, so the fit cannot follow a seam; corners at 55 degrees keep the real ones (a V's
#: apex: tests/test_generated.py) while a seam's kink (40-55 degrees over chords of 36 units) is smoothed
#: into its curve; at 40 a bowl came out faceted at 300 px. Measured in BENCHMARKS.md
#: ("Generated outlines") and TRAINING_NOTES.md ("Seams of generated glyphs"). A hole under
#: ``hole_area`` (1000 square units, a square 1.6 canvas pixels across) is a seam where primitives
#: failed to meet, wider than the closing disk (a 4's stroke pierced beside its counter); a font's
#: counter is rarely that small (62 characters of the 207 val fonts and every 6th train font, 595 in
#: all, at cap 700: 40 fonts have a contour under 1000, mostly textured display faces and pieces of
#: overlapping contours).
CURVES = dict(tolerance=20.0, corner_angle=55.0, clean_radius=12.0, spur_radius=8.0, smooth=16.0,
              hole_area=1000.0)


@dataclass(frozen=True)
class OutlineSettings:
    """How a field becomes an outline. Fields left None take the source's defaults (:data:`CURVES`
    for curve parameters, :data:`FOLLOWED` for a sampled field): :meth:`resolved`."""

    resolution: int = 512  # contour grid cells per side of the field square (laid over the ink only)
    tolerance: float | None = None  # max curve deviation from the contour, font units
    speck_area: float = DEFAULT_SPECK_AREA  # smaller contours are dropped, square font units
    hole_area: float | None = None  # smaller holes are filled, square font units (None: speck_area)
    corner_angle: float | None = None  # degrees of turning that make a corner
    corner_span: float = 10.0  # arc length on each side over which the turning is measured, font units
    clean_radius: float | None = None  # closing radius, font units: notches narrower than twice it go
    spur_radius: float | None = None  # opening radius, font units: spurs thinner than twice it go
    smooth: float | None = None  # Gaussian smoothing of the traced outline between corners, font units

    def resolved(self, from_curves: bool, pitch: float | None = None) -> "OutlineSettings":
        """These settings with every None taken from the source's defaults; a sampled field finer
        than vectorize's 64x64 follow (``pitch``, field units) scales FOLLOWED's lengths down with
        its pitch: a drawing followed at its own resolution keeps detail at that scale."""
        defaults = CURVES if from_curves else FOLLOWED
        if not from_curves and pitch is not None and pitch < FOLLOWED_PITCH:
            defaults = {k: v if k == "corner_angle" else v * pitch / FOLLOWED_PITCH for k, v in defaults.items()}
        return replace(self, **{k: v for k, v in defaults.items() if getattr(self, k) is None})


@dataclass(frozen=True)
class GlyphOutline:
    """A fitted outline in font units (y up), TrueType orientation, no overlaps."""

    recording: tuple  # RecordingPen value
    bounds: tuple | None  # (xMin, yMin, xMax, yMax) or None when empty
    advance: int
    x_shift: float = 0.0  # X = units_per_field * x + x_shift maps the field onto this outline

    def draw(self, pen) -> None:
        from fontTools.pens.recordingPen import replayRecording

        replayRecording(self.recording, pen)


def side_bearings(char: str | None, convention: Convention = DEFAULT) -> tuple[float, float]:
    """(left, right) side bearings in font units for a character: the training fonts' medians
    (``char_metrics.json``, in cap heights) at the written cap height; the convention's default
    for characters it does not list."""
    m = char_metrics().get(char) if char else None
    if m is None or "lsb" not in m:
        return float(convention.side_bearing_units), float(convention.side_bearing_units)
    return m["lsb"] * convention.cap_height_units, m["rsb"] * convention.cap_height_units


def glyph_outline(params, convention: Convention = DEFAULT, settings: OutlineSettings = OutlineSettings(),
                  char: str | None = None) -> GlyphOutline:
    """Curve parameters (v, p, 6) or a sampled field -> fitted, overlap-free outline in font units.
    Settings left None take the source's defaults (:meth:`OutlineSettings.resolved`).

    The zero level of the field, on a grid laid over the ink (sub-pixel accurate, notches and
    spurs under ``clean_radius`` removed: :func:`glyph2vec.shapes.contours.clean_contours`), is mapped
    to font units by :meth:`Convention.field_to_font` (the y-flip), shifted so the ink starts at
    the left side bearing, fitted with least-squares quadratic splines (corners kept sharp,
    on-curve points at the extrema: :func:`glyph2vec.shapes.bezier.fit_closed_spline`) and cleaned by
    skia-pathops (TrueType winding: outer contours clockwise). ``char`` spaces the glyph with
    that character's side bearings (:func:`side_bearings`).
    """
    import pathops

    from ..shapes.bezier import FitSettings, fit_closed_spline, polygon_area
    from ..shapes.contours import SampledField, clean_contours

    sampled = isinstance(params, SampledField)
    settings = settings.resolved(from_curves=not sampled, pitch=params.pitch if sampled else None)
    s = convention.units_per_field
    polys = clean_contours(params, 2.0 / settings.resolution, settings.clean_radius / s, settings.spur_radius / s)
    a, _, _, d, _, f = convention.field_to_font()
    # half the tolerance for the fit, half left for the grid and the rounding to integer units
    fit = FitSettings(tolerance=settings.tolerance / 2, corner_angle=settings.corner_angle,
                      corner_span=settings.corner_span)
    font_polys = []
    for poly in polys:
        q = np.stack([a * poly[:, 0], d * poly[:, 1] + f], axis=1)
        area = polygon_area(q)  # counter-clockwise (> 0) outside, clockwise inside a hole
        if abs(area) >= settings.speck_area and (area > 0 or -area >= (settings.hole_area or 0.0)):
            font_polys.append(q)
    left, right = side_bearings(char, convention)
    if not font_polys:
        return GlyphOutline((), None, int(round(left + right)))
    x_shift = left - min(float(q[:, 0].min()) for q in font_polys)
    path = pathops.Path()
    pen = path.getPen()
    trim = 1.5 * max(settings.clean_radius, settings.spur_radius)
    for q in font_polys:
        fit_closed_spline(q + np.array([x_shift, 0.0]), pen, fit, trim=trim, smooth=settings.smooth)
    path = pathops.simplify(path, fix_winding=True, clockwise=True)
    rec = RecordingPen()
    path.draw(rec)
    bounds = None
    if rec.value:
        bp = BoundsPen(None)
        rec.replay(bp)
        bounds = bp.bounds
    if bounds is None:
        return GlyphOutline((), None, int(round(left + right)))
    advance = int(round(bounds[2] + right))
    return GlyphOutline(tuple(rec.value), bounds, advance, x_shift)


# --------------------------------------------------------------------------- SVG


def svg_document(outline: GlyphOutline, convention: Convention = DEFAULT) -> str:
    """An SVG document of one glyph; viewBox in font units with y down.

    The font outline (y up) is drawn through the inverse of the single y-flip,
    ``Y_svg = ascender - Y``, so the viewBox is ``0 0 advance (ascender - descender)``.
    """
    import svgwrite
    from fontTools.pens.svgPathPen import SVGPathPen

    height = convention.ascender_units - convention.descender_units
    pen = SVGPathPen(None, ntos=lambda v: f"{v:.2f}".rstrip("0").rstrip("."))
    outline.draw(TransformPen(pen, (1, 0, 0, -1, 0, convention.ascender_units)))
    doc = svgwrite.Drawing(size=(f"{outline.advance}", f"{height}"), profile="tiny",
                           viewBox=f"0 0 {outline.advance} {height}")
    if pen.getCommands():
        doc.add(doc.path(d=pen.getCommands(), fill="black", fill_rule="nonzero"))
    return doc.tostring()


# --------------------------------------------------------------------------- fonts

#: head.created / head.modified of reproducible fonts (seconds since 1904-01-01: 2024-01-01).
FIXED_TIMESTAMP = 3786912000
FONT_FORMATS = ("ttf", "otf", "woff2")


class FontWriteError(Glyph2vecError):
    pass


def glyph_name(char: str) -> str:
    from fontTools.agl import UV2AGL

    cp = ord(char)
    return UV2AGL.get(cp, f"uni{cp:04X}" if cp <= 0xFFFF else f"u{cp:05X}")


def _notdef(convention: Convention) -> GlyphOutline:
    rec = RecordingPen()
    w, h, t = 500, convention.cap_height_units, 50
    for box, cw in (((50, 0, 50 + w, h), True), ((50 + t, t, 50 + w - t, h - t), False)):
        x0, y0, x1, y1 = box
        pts = [(x0, y0), (x0, y1), (x1, y1), (x1, y0)] if cw else [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        rec.moveTo(pts[0])
        for p in pts[1:]:
            rec.lineTo(p)
        rec.closePath()
    return GlyphOutline(tuple(rec.value), (50, 0, 50 + w, h), w + 100)


def build_font(outlines: dict[str, GlyphOutline], fmt: str, family: str = "Glyph2vec", style: str = "Regular",
               version: str = "1.000", convention: Convention = DEFAULT, timestamp: int | None = FIXED_TIMESTAMP,
               kern: bool = True, pairs: dict | None = None):
    """Build a TTFont from per-character outlines; ``fmt`` is ttf, otf or woff2.

    ``kern``: a GPOS ``kern`` feature with pair adjustments computed from the outlines
    (:mod:`glyph2vec.fonts.kerning`), or ``pairs`` ({(char, char): units}, e.g. a UFO's). A letter whose other case is not among the outlines stands for
    it too (a capitals-only font types capitals for lowercase: a unicase font)."""
    from fontTools.fontBuilder import FontBuilder
    from fontTools.pens.reverseContourPen import ReverseContourPen
    from fontTools.pens.t2CharStringPen import T2CharStringPen
    from fontTools.pens.ttGlyphPen import TTGlyphPen

    if fmt not in FONT_FORMATS:
        raise FontWriteError(f"unknown font format {fmt!r} (use one of {', '.join(FONT_FORMATS)})")
    if not family.strip():
        raise FontWriteError("the family name is empty")
    c = convention
    cff = fmt == "otf"
    glyphs = {".notdef": _notdef(c), "space": GlyphOutline((), None, c.upm // 4)}
    cmap = {0x20: "space", 0xA0: "space"}  # no-break space: the space glyph
    for ch, outline in sorted(outlines.items()):
        name = glyph_name(ch)
        glyphs[name] = outline
        cmap[ord(ch)] = name
    for ch in sorted(outlines):
        other = ch.swapcase()
        if ch.isalpha() and len(other) == 1 and other != ch and other not in outlines:
            cmap.setdefault(ord(other), glyph_name(ch))
    order = list(glyphs)
    fb = FontBuilder(c.upm, isTTF=not cff)
    fb.setupGlyphOrder(order)
    fb.setupCharacterMap(cmap)
    drawn = {}
    for name, outline in glyphs.items():
        if cff:
            pen = T2CharStringPen(outline.advance, None)
            outline.draw(ReverseContourPen(pen))  # CFF: outer contours counter-clockwise
            drawn[name] = pen.getCharString()
        else:
            pen = TTGlyphPen(None)
            outline.draw(pen)
            drawn[name] = pen.glyph(dropImpliedOnCurves=True)
    ps_family = "".join(ch for ch in family if ch.isalnum() or ch in "-_") or "Glyph2vec"
    ps_style = "".join(ch for ch in style if ch.isalnum()) or "Regular"
    ps_name = f"{ps_family}-{ps_style}"
    if cff:
        fb.setupCFF(ps_name, {"FullName": f"{family} {style}"}, drawn, {})
    else:
        fb.setupGlyf(drawn)
    # hmtx lsb must equal the xMin of the stored control box, or renderers shift the glyph; the
    # same stored boxes give the vertical metrics, so that nothing is clipped
    if cff:
        top = fb.font["CFF "].cff.topDictIndex[0]
        boxes = {n: top.CharStrings[n].calcBounds(top.CharStrings) for n in order}
    else:
        glyf = fb.font["glyf"]
        boxes = {}
        for n in order:
            g = glyf[n]
            g.recalcBounds(glyf)
            boxes[n] = (g.xMin, g.yMin, g.xMax, g.yMax) if g.numberOfContours else None
    lsb = {n: (int(math.floor(b[0])) if b else 0) for n, b in boxes.items()}
    fb.setupHorizontalMetrics({n: (o.advance, lsb[n]) for n, o in glyphs.items()})
    # win metrics: exactly the glyphs' extent (Windows clips outside it; fontbakery wants no more)
    y_max = int(math.ceil(max([b[3] for b in boxes.values() if b] + [1])))
    y_min = int(math.floor(min([b[1] for b in boxes.values() if b] + [0])))
    asc, desc = vertical_metrics(outlines, c)
    # line spacing of 1.2 em (USE_TYPO_METRICS is set); hhea repeats the typo metrics
    gap = max(0, int(round(1.2 * c.upm)) - (asc - desc))
    fb.setupHorizontalHeader(ascent=asc, descent=desc, lineGap=gap)
    fb.setupNameTable({"familyName": family, "styleName": style, "uniqueFontIdentifier": f"{version};{ps_name}",
                       "fullName": f"{family} {style}", "psName": ps_name, "version": f"Version {version}"},
                      mac=False)
    fb.setupOS2(sTypoAscender=asc, sTypoDescender=desc, sTypoLineGap=gap,
                usWinAscent=y_max, usWinDescent=-y_min,
                sxHeight=_measured_height(outlines, "x", c.x_height_units),
                sCapHeight=_measured_height(outlines, "H", c.cap_height_units), achVendID="G2V ", fsType=0,
                fsSelection=_fs_selection(style), usWeightClass=700 if "bold" in style.lower() else 400, version=4)
    fb.font["OS/2"].recalcUnicodeRanges(fb.font)
    fb.font["OS/2"].recalcCodePageRanges(fb.font)
    if not cff:
        fb.font["prep"] = _smart_dropout_prep()
    fb.setupPost()
    if kern:
        _add_kerning(fb.font, outlines, pairs)
    if timestamp is not None:
        fb.updateHead(created=timestamp, modified=timestamp, fontRevision=float(version))
        fb.font.recalcTimestamp = False
    if fmt == "woff2":
        fb.font.flavor = "woff2"
    return fb.font


def kerning_pairs(outlines: dict[str, GlyphOutline]) -> dict[tuple[str, str], int]:
    """{(left char, right char): adjustment in font units} computed from the outlines
    (:mod:`glyph2vec.fonts.kerning`): what a written font's kern feature holds."""
    from .kerning import kern_pairs, outline_profiles

    return kern_pairs(outline_profiles(outlines))


def _add_kerning(font, outlines: dict[str, GlyphOutline], pairs: dict | None = None) -> None:
    """A GPOS ``kern`` feature (DFLT and latn) with pair adjustments (default: the outlines'
    :func:`kerning_pairs`), if any."""
    from fontTools.feaLib.builder import addOpenTypeFeaturesFromString

    pairs = kerning_pairs(outlines) if pairs is None else pairs
    if not pairs:
        return
    rules = "".join(f"    pos {glyph_name(a)} {glyph_name(b)} {v};\n" for (a, b), v in sorted(pairs.items()))
    addOpenTypeFeaturesFromString(font, "languagesystem DFLT dflt;\nlanguagesystem latn dflt;\n"
                                        f"feature kern {{\n{rules}}} kern;\n")


#: Letters whose tops make the ascender and whose bottoms make the descender of the typo metrics.
ASCENDER_LETTERS, DESCENDER_LETTERS = "bdfhklt", "gjpqy"


def vertical_metrics(outlines: dict, convention: Convention = DEFAULT) -> tuple[int, int]:
    """(typo ascender, typo descender) measured from the glyphs: the highest ascender letter (at
    least the cap height) and the lowest descender letter; the convention's values where none."""
    tops = [outlines[ch].bounds[3] for ch in ASCENDER_LETTERS if ch in outlines and outlines[ch].bounds]
    bottoms = [outlines[ch].bounds[1] for ch in DESCENDER_LETTERS if ch in outlines and outlines[ch].bounds]
    caps = [o.bounds[3] for ch, o in outlines.items() if ch.isupper() and o.bounds]
    asc = max(tops + caps) if tops or caps else convention.ascender_units
    desc = min(bottoms) if bottoms else convention.descender_units
    return int(round(asc)), int(round(min(desc, 0)))


def _smart_dropout_prep():
    """A TrueType 'prep' program turning on dropout control at every size (what fontbakery asks for)."""
    from fontTools.ttLib import newTable
    from fontTools.ttLib.tables import ttProgram

    prep = newTable("prep")
    prep.program = ttProgram.Program()
    prep.program.fromAssembly(["PUSHW[ ]", "511", "SCANCTRL[ ]", "PUSHB[ ]", "4", "SCANTYPE[ ]"])
    return prep


def _measured_height(outlines: dict, char: str, default: int) -> int:
    """Top of ``char``'s ink when the font has it (OS/2 capHeight from H, xHeight from x), else ``default``."""
    o = outlines.get(char)
    return int(round(o.bounds[3])) if o is not None and o.bounds else default


def _fs_selection(style: str) -> int:
    """OS/2 fsSelection: ITALIC 0x01, BOLD 0x20, REGULAR 0x40, USE_TYPO_METRICS 0x80."""
    s = style.lower()
    bits = (0x01 if "italic" in s or "oblique" in s else 0) | (0x20 if "bold" in s else 0)
    return (bits or 0x40) | 0x80


def write_font(outlines: dict[str, GlyphOutline], path: Path, fmt: str | None = None, **kwargs) -> None:
    """Build and save a font atomically; ``fmt`` defaults to the file's suffix."""
    path = Path(path)
    fmt = fmt or path.suffix.lower().lstrip(".")
    font = build_font(outlines, fmt, **kwargs)
    buf = io.BytesIO()
    font.save(buf)
    write_atomic(path, buf.getvalue())


def font_coverage(path: Path, char: str, size: int, window_units: tuple) -> np.ndarray:
    """Render one glyph of a font file with FreeType: coverage (size, size), 1 = ink.

    ``window_units`` = (x0, y0, x1, y1) in font units, mapped onto the bitmap
    (y up, as FreeType's bitmaps are).
    """
    from fontTools.pens.freetypePen import FreeTypePen

    font = TTFont(str(path))
    glyphset = font.getGlyphSet()
    name = font.getBestCmap()[ord(char)]
    pen = FreeTypePen(glyphset)
    glyphset[name].draw(pen)
    x0, y0, x1, y1 = window_units
    sx, sy = size / (x1 - x0), size / (y1 - y0)
    return pen.array(width=size, height=size, transform=(sx, 0, 0, sy, -x0 * sx, -y0 * sy))


def recording_coverage(recording, size: int, transform) -> np.ndarray:
    """Rasterise a pen recording with FreeType: coverage (size, size), 1 = ink.

    ``transform`` maps the recording's coordinates to FreeType's bitmap space
    (origin bottom-left, y up, one unit per pixel).
    """
    from fontTools.pens.freetypePen import FreeTypePen

    from fontTools.pens.recordingPen import replayRecording

    pen = FreeTypePen(None)
    replayRecording(recording, pen)
    return pen.array(width=size, height=size, transform=transform)


def outline_coverage(outline: GlyphOutline, size: int, convention: Convention = DEFAULT) -> np.ndarray:
    """An outline (font units) rendered back onto the field square at ``size``: (size, size), 1 = ink.

    The inverse of the mapping :func:`glyph_outline` used (``Convention.font_to_field``),
    composed with the bitmap mapping exactly as the dataset does.
    """
    s = convention.units_per_field
    to_field = Transform(*convention.font_to_field(s, outline.x_shift))
    return recording_coverage(outline.recording, size, _field_to_pixels(size).transform(to_field))
