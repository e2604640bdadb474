"""The tracing baseline every outline figure is given beside: potrace (potracer, a development
dependency) on a glyph image, optionally upsampled first."""

from __future__ import annotations

import numpy as np

from ..outlines.coverage import recording_coverage


def potrace_trace(gray: np.ndarray, upsample: int):
    """potrace (potracer) on a glyph image (paper = 1), after ``upsample``x bicubic: (recording in the
    traced image's pixels, y down; that image's side). Raises what potracer raises."""
    import potrace
    from fontTools.pens.recordingPen import RecordingPen
    from PIL import Image

    src = np.round(gray * 255).astype(np.uint8)
    if upsample > 1:
        src = np.asarray(Image.fromarray(src).resize((gray.shape[1] * upsample, gray.shape[0] * upsample),
                                                     Image.BICUBIC))
    rec = RecordingPen()
    # potracer thresholds uint8 data at 127 (brighter = paper)
    for curve in potrace.Bitmap(src).trace():
        rec.moveTo((curve.start_point.x, curve.start_point.y))
        for seg in curve.segments:
            if seg.is_corner:
                rec.lineTo((seg.c.x, seg.c.y))
                rec.lineTo((seg.end_point.x, seg.end_point.y))
            else:
                rec.curveTo((seg.c1.x, seg.c1.y), (seg.c2.x, seg.c2.y), (seg.end_point.x, seg.end_point.y))
        rec.closePath()
    return rec.value, src.shape[0]


def potrace_cover(recording, side: int, out_size: int) -> np.ndarray:
    k = out_size / side
    # potrace points are (column, row) in source pixels, y down; FreeType bitmaps are y up
    return recording_coverage(recording, out_size, (k, 0, 0, -k, 0, out_size))


def potrace_coverage(gray: np.ndarray, out_size: int, upsample: int = 1) -> np.ndarray:
    """Trace a glyph image (paper = 1) with potrace; coverage at ``out_size`` (1 = ink)."""
    rec, side = potrace_trace(gray, upsample)
    return potrace_cover(rec, side, out_size)
