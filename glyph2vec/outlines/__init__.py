"""The geometry of outlines: a field (a model's curves or a followed image) traced and fitted with
quadratic splines, its stems evened, mended to its letter's pieces and counters, tidied as a font,
its corners drawn, and the masters of a family made point-compatible; :mod:`glyph2vec.outlines.pipeline`
runs the chain. Above ``shapes``; no torch; the writers in ``fonts`` take what it makes."""
