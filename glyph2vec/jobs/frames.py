"""The ``interpolate`` job's output: a walk's frames as a PNG strip and, optionally, one SVG a frame."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..files import check_writable, png_bytes, refuse_existing, staged_folder, write_atomic
from ..outlines.pipeline import fit_outline_list
from ..outlines.policy import OutlineSettings
from ..fonts.svg import svg_document


def write_frames(P, strip: Path, size: int, svg_dir: Path | None = None, force: bool = False,
                 settings: OutlineSettings = OutlineSettings()) -> list[Path]:
    """Frames (steps, v, p, 6) -> a PNG strip of their renderings at ``size`` and, with ``svg_dir``, one
    SVG per frame (``frame00.svg`` ...) from the curves' outline; every name is checked before
    anything is written, every file written atomically."""
    from ..shapes.raster import render, to_uint8

    frames = [Path(svg_dir) / f"frame{i:02d}.svg" for i in range(len(P))] if svg_dir is not None else []
    check_writable(strip, force)
    refuse_existing(frames, force)
    strip_png = png_bytes(to_uint8(np.hstack([render(P[i], size) for i in range(len(P))])))
    if frames:
        outs = fit_outline_list([(P[i].numpy(), None) for i in range(len(P))], settings, one_font=False)
        with staged_folder(svg_dir) as stage:
            for path, o in zip(frames, outs):
                write_atomic(stage / path.name, svg_document(o))
    write_atomic(strip, strip_png)
    return [Path(strip)] + frames
