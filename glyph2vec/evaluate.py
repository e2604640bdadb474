"""Measurements of the reconstruction model (``glyph2vec evaluate recon``) and figures.

Scores on a fixed, seeded sample of glyphs of a dataset:

* ``model_trained``: the training field (sigmoid of the exact field, or the relaxed
  field) at the 64 x 64 pixel centres, as the network sees it in training;
* ``model_exact``: the exact field, supersampled -- what is exported;
* ``vector``: the exported, fitted outline re-rendered by FreeType through the
  dataset's mapping (so the loss of vectorisation shows);
* with ``refine``: the same after test-time refinement;
* with a high-resolution copy of the dataset: IoU at that size against the true
  outline, for our vectors and for potrace on the 64 x 64 glyph (and after 4x
  bicubic upsampling), with seconds per glyph for each.
"""

from __future__ import annotations

import time

import numpy as np
import torch

from . import implicit
from .dataset import GlyphDataset, same_glyphs
from .fontio import glyph_outline, outline_coverage, recording_coverage
from .pipeline import refine as refine_params
from .raster import render
from .train import ssim_batch

#: Seed of the glyph sample, so every method is scored on the same glyphs.
SAMPLE_SEED = 1234
#: Ink threshold on coverage for IoU.
IOU_LEVEL = 0.5


def _sample(ds: GlyphDataset, n: int) -> np.ndarray:
    total = len(ds) * len(ds.chars)
    if total == 0:
        raise ValueError("the dataset has no glyphs")
    return np.random.default_rng(SAMPLE_SEED).choice(total, size=min(n, total), replace=False)


def _scores(pred: np.ndarray, target: np.ndarray) -> dict:
    return {"ssim": float(ssim_batch(pred, target).mean()), "l1": float(np.abs(pred - target).mean()),
            "l1_255": float(np.abs(pred - target).mean() * 255.0)}


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / max((a | b).sum(), 1))


def potrace_coverage(gray: np.ndarray, out_size: int, upsample: int = 1) -> np.ndarray:
    """Trace a glyph image (paper = 1) with potrace; coverage at ``out_size`` (1 = ink)."""
    import potrace
    from fontTools.pens.recordingPen import RecordingPen
    from PIL import Image

    src = gray
    if upsample > 1:
        im = Image.fromarray(np.round(gray * 255).astype(np.uint8))
        im = im.resize((gray.shape[1] * upsample, gray.shape[0] * upsample), Image.BICUBIC)
        src = np.asarray(im, dtype=np.float32) / 255.0
    def xy(p):
        return (p.x, p.y)

    rec = RecordingPen()
    # potracer thresholds uint8 data at 127 (brighter = paper)
    for curve in potrace.Bitmap(np.round(src * 255).astype(np.uint8)).trace():
        rec.moveTo(xy(curve.start_point))
        for seg in curve.segments:
            if seg.is_corner:
                rec.lineTo(xy(seg.c))
                rec.lineTo(xy(seg.end_point))
            else:
                rec.curveTo(xy(seg.c1), xy(seg.c2), xy(seg.end_point))
        rec.closePath()
    k = out_size / src.shape[0]
    # potrace points are (column, row) in source pixels, y down; FreeType bitmaps are y up
    return recording_coverage(rec.value, out_size, (k, 0, 0, -k, 0, out_size))


def evaluate_reconstruction(model, ds: GlyphDataset, hires: GlyphDataset | None = None, n_glyphs: int = 520,
                            refine_steps: int = 0, with_potrace: bool = False) -> dict:
    if hires is not None and not same_glyphs(hires, ds):
        raise ValueError("the high-resolution dataset must hold the same fonts and chars as --data")
    idx = _sample(ds, n_glyphs)
    flat = ds.images.reshape(-1, ds.size, ds.size)
    target = flat[idx].astype(np.float32) / 255.0  # (N, S, S)
    x = torch.from_numpy(target)[:, None]
    pts = implicit.pixel_centres(ds.size, ds.size)
    t0 = time.time()
    with torch.no_grad():
        P = torch.cat([model(x[i:i + 128]) for i in range(0, len(x), 128)])
        trained = torch.cat([model.occupancy(P[i:i + 128], pts) for i in range(0, len(P), 128)])
    encode_s = (time.time() - t0) / len(x)
    trained = trained.view(-1, ds.size, ds.size).numpy()
    exact = implicit.exact_raster(P, ds.size).numpy()
    out = {"glyphs": int(len(idx)), "fonts": len(ds), "model_trained": _scores(trained, target),
           "model_exact": _scores(exact, target), "encode_s_per_glyph": encode_s}
    t0 = time.time()
    outlines = [glyph_outline(P[i].numpy()) for i in range(len(P))]
    out["vectorize_s_per_glyph"] = (time.time() - t0) / len(P) + encode_s
    vec = np.stack([1.0 - outline_coverage(o, ds.size) for o in outlines])
    out["vector"] = _scores(vec, target)
    out["points_per_glyph"] = float(np.mean([sum(len(a) for _, a in o.recording) for o in outlines]))
    if refine_steps:
        t0 = time.time()
        Pr = torch.cat([refine_params(model, P[i:i + 64], target[i:i + 64], refine_steps)
                        for i in range(0, len(P), 64)])
        out["refine_steps"] = refine_steps
        out["refine_s_per_glyph"] = (time.time() - t0) / len(P)
        out["refined_exact"] = _scores(implicit.exact_raster(Pr, ds.size).numpy(), target)
        refined = [glyph_outline(Pr[i].numpy()) for i in range(len(Pr))]
        out["refined_vector"] = _scores(np.stack([1.0 - outline_coverage(o, ds.size) for o in refined]), target)
    if hires is not None:
        size = hires.size
        truth = hires.images.reshape(-1, size, size)[idx] < 128

        def mean_iou(outs):
            return float(np.mean([_iou(outline_coverage(o, size) >= IOU_LEVEL, t) for o, t in zip(outs, truth)]))

        out["iou_size"] = size
        out["iou_vector"] = mean_iou(outlines)
        if refine_steps:
            out["iou_refined_vector"] = mean_iou(refined)
        if with_potrace:
            for name, up in (("potrace", 1), ("potrace_bicubic4x", 4)):
                t0 = time.time()
                covs = [potrace_coverage(g, size, up) for g in target]
                out[f"{name}_s_per_glyph"] = (time.time() - t0) / len(target)
                out[f"iou_{name}"] = float(np.mean([_iou(c >= IOU_LEVEL, t) for c, t in zip(covs, truth)]))
    return out


@torch.no_grad()
def evaluate_vae(vae, ds: GlyphDataset, n_glyphs: int = 520) -> dict:
    """SSIM and L1 of the VAE baseline's reconstructions on the same glyph sample."""
    idx = _sample(ds, n_glyphs)
    target = ds.images.reshape(-1, ds.size, ds.size)[idx].astype(np.float32) / 255.0
    x = torch.from_numpy(target)[:, None]
    pred = torch.cat([vae(x[i:i + 128])[:, 0] for i in range(0, len(x), 128)]).numpy()
    return _scores(pred, target)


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
