"""Figures of what a model does: a glyph image reconstructed at any size (``reconstruct``) and the explain
sheet (input, reconstruction and each primitive alone)."""

from __future__ import annotations

import numpy as np
import torch

from ..shapes.raster import render


def explain_sheet(image: np.ndarray, params: torch.Tensor, size: int) -> np.ndarray:
    """Input | reconstruction | each primitive alone: float image (2 rows)."""
    from PIL import Image

    P = params.detach().numpy() if isinstance(params, torch.Tensor) else np.asarray(params)
    inp = np.asarray(Image.fromarray(np.round(image * 255).astype(np.uint8)).resize((size, size), Image.NEAREST),
                     dtype=np.float32) / 255.0
    panels = [inp, render(P, size)]
    empty = np.tile(np.asarray([0, 0, 0, 0, 0, 1.0], np.float32), (P.shape[1], 1))
    for i in range(P.shape[0]):
        alone = np.tile(empty, (P.shape[0], 1, 1))
        alone[0] = P[i]
        panels.append(render(alone, size))
    per_row = (len(panels) + 1) // 2
    panels += [np.ones((size, size), np.float32)] * (2 * per_row - len(panels))
    sep = np.full((size, 2), 0.6, np.float32)
    rows = [np.hstack(sum(([p, sep] for p in panels[r * per_row:(r + 1) * per_row]), [])) for r in range(2)]
    return np.vstack([rows[0], np.full((2, rows[0].shape[1]), 0.6, np.float32), rows[1]])


def reconstruction(model, image: np.ndarray, size: int, refine_steps: int, settings) -> np.ndarray:
    """``reconstruct``: a glyph image (the canvas) -> the outline a font gets of the model's curves for it
    (the decoder's seams smoothed away, tidied unless ``settings.tidy`` is None) rendered by FreeType at
    ``size`` x ``size``: float image, paper = 1 (made in place: a poster-sized image is large)."""
    from ..outlines.coverage import outline_coverage
    from ..outlines.pipeline import fit_outline_list
    from ..models.inference import curves_of

    P = curves_of(model, image, refine_steps)
    outline = fit_outline_list([(P.numpy(), None)], settings)[0]
    ink = outline_coverage(outline, size)
    return np.subtract(1.0, ink, out=ink)
