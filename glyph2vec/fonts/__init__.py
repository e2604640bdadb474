"""Outlines to files: outline policy, TTF/OTF/WOFF2 and SVG writers, UFO sources, kerning and
specimens. Above ``shapes``; no torch."""
