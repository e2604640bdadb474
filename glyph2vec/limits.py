"""The bounds on the work a small input may ask for, named once: what a curves file, a UFO, an image
and the size options may hold, so that no file of a few megabytes or option of a few digits asks for
minutes of work or gigabytes of memory. Each bound's check raises one line naming the file and the
bound (BENCHMARKS.md, "Hostile inputs", measures the memory of the worst input each accepts)."""

from __future__ import annotations

#: A curves file's size in bytes (one font of 62 glyphs of 16 x 6 curves is about 0.3 MB).
MAX_CURVES_FILE_BYTES = 64_000_000
#: Glyphs in one curves file or UFO (Google Fonts' largest Latin sets hold about 1,000).
MAX_GLYPHS = 5_000
#: Primitives (shapes) a glyph of a curves file may have (the models draw 16).
MAX_PRIMITIVES = 64
#: Curves a primitive may have (the models draw 6).
MAX_CURVES = 16
#: The largest magnitude a curve's coefficient may have (a model's are within a few hundred; beyond
#: this, the field's sums overflow float32).
MAX_COEFFICIENT = 1e6
#: Points a UFO glyph's outline may have (a detailed script glyph has a few hundred).
MAX_POINTS = 20_000
#: How far a UFO point may lie from the origin, font units (TrueType stores coordinates as 16-bit ints).
MAX_COORDINATE = 16_000
#: The side of an image ``render`` and ``reconstruct`` may write, pixels.
MAX_IMAGE_SIDE = 8_192
#: Frames of an ``interpolate`` strip (and named instances of its variable font).
MAX_FRAMES = 256
#: Pixels of every frame of an ``interpolate`` strip together (``--steps`` x ``--size`` squared).
MAX_STRIP_PIXELS = 64_000_000
#: Pixels of an input image (a page of a sheet or a template at 600 dpi is about 35 million).
MAX_INPUT_PIXELS = 40_000_000
#: The side of a dataset's glyph images and of explain's panels, pixels.
MAX_SAMPLE_SIDE = 2_048
#: The side of an interpolate strip's frames, pixels.
MAX_FRAME_SIDE = 4_096
