"""Outlines to files, and fonts read back: TTF/OTF/WOFF2 and SVG writers, UFO sources, the variable
font, names, features, kerning and specimens. Above ``outlines``; no torch."""
