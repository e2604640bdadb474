"""One glyph's outline as an SVG document (viewBox in font units, y down)."""

from __future__ import annotations

from fontTools.pens.transformPen import TransformPen

from ..shapes.convention import DEFAULT, Convention
from ..outlines.outline import GlyphOutline


#: The namespaces an SVG Tiny 1.2 document declares (as svgwrite, which wrote these files before, declared them).
SVG_NS = "http://www.w3.org/2000/svg"
EVENTS_NS = "http://www.w3.org/2001/xml-events"
XLINK_NS = "http://www.w3.org/1999/xlink"


def svg_document(outline: GlyphOutline, convention: Convention = DEFAULT) -> str:
    """An SVG document of one glyph; viewBox in font units with y down.

    The font outline (y up) is drawn through the inverse of the single y-flip,
    ``Y_svg = ascender - Y``, so the viewBox is ``0 0 advance (ascender - descender)``.
    """
    from fontTools.pens.svgPathPen import SVGPathPen

    height = convention.ascender_units - convention.descender_units
    pen = SVGPathPen(None, ntos=lambda v: f"{v:.2f}".rstrip("0").rstrip("."))
    outline.draw(TransformPen(pen, (1, 0, 0, -1, 0, convention.ascender_units)))
    d = pen.getCommands()  # letters and numbers only: nothing to escape
    path = f'<path d="{d}" fill="black" fill-rule="nonzero" />' if d else ""
    return (f'<svg baseProfile="tiny" height="{height}" version="1.2" viewBox="0 0 {outline.advance} {height}" '
            f'width="{outline.advance}" xmlns="{SVG_NS}" xmlns:ev="{EVENTS_NS}" xmlns:xlink="{XLINK_NS}">'
            f"<defs />{path}</svg>")
