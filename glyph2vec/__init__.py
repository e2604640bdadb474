"""glyph2vec: implicit quadratic-curve glyph shapes, rendering, vectorisation and font export."""

__version__ = "0.1.0"
