"""The representation and its geometry: implicit quadratic curves, their fields and renderings, the
outline back end (contours, Bézier fitting), the curves file and the coordinate convention.
Depends on nothing else in glyph2vec but ``errors`` and ``files``."""
