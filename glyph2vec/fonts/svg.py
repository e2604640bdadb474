"""One glyph's outline as an SVG document (viewBox in font units, y down)."""

from __future__ import annotations

from fontTools.pens.transformPen import TransformPen

from ..shapes.convention import DEFAULT, Convention
from .outline import GlyphOutline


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
