"""Measures of glyphs and outlines, in one place: SSIM, L1 and IoU of rasters; turning, sharp turns and
wiggle of outlines (pen recordings). Pure functions of arrays and recordings."""

from __future__ import annotations

import numpy as np

from ..outlines.bezier import flatten_recording, resampled_turns


def ssim_batch(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per-image SSIM (scikit-image, data range 1): (N, H, W) x2 -> (N,)."""
    from skimage.metrics import structural_similarity

    return np.array([structural_similarity(x, y, data_range=1.0) for x, y in zip(a, b)])


#: Ink threshold on coverage for IoU.
IOU_LEVEL = 0.5


def scores(pred: np.ndarray, target: np.ndarray, perceptual=None) -> dict:
    out = {"ssim": float(ssim_batch(pred, target).mean()), "l1": float(np.abs(pred - target).mean()),
           "l1_255": float(np.abs(pred - target).mean() * 255.0)}
    if perceptual is not None:  # an LPIPS module (glyph2vec.learning.lpips), when the user has its weights
        import torch

        with torch.no_grad():
            d = [perceptual(torch.from_numpy(np.ascontiguousarray(pred[i:i + 256]))[:, None],
                            torch.from_numpy(np.ascontiguousarray(target[i:i + 256]))[:, None])
                 for i in range(0, len(pred), 256)]
        out["lpips"] = float(torch.cat(d).mean())
    return out


def iou(a: np.ndarray, b: np.ndarray) -> float:
    """Intersection over union of two boolean masks (0 when both are empty)."""
    return float((a & b).sum() / max((a | b).sum(), 1))


def fitted(ink: np.ndarray, side: int = 256) -> np.ndarray:
    """A mask's ink box, scaled (aspect kept) to fit a ``side`` x ``side`` square and centred in it."""
    from PIL import Image

    rows, cols = np.nonzero(ink)
    if not len(rows):
        return np.zeros((side, side), bool)
    crop = ink[rows.min():rows.max() + 1, cols.min():cols.max() + 1]
    h, w = crop.shape
    k = side / max(h, w)
    th, tw = max(1, round(h * k)), max(1, round(w * k))
    im = Image.fromarray(crop.astype(np.uint8) * 255).resize((tw, th), Image.BILINEAR)
    out = np.zeros((side, side), bool)
    r, c = (side - th) // 2, (side - tw) // 2
    out[r:r + th, c:c + tw] = np.asarray(im) >= 128
    return out


def shape_iou(a: np.ndarray, b: np.ndarray, side: int = 256) -> float:
    """IoU of two ink masks' shapes: each cropped to its ink box and fitted into side x side
    (placement and scale do not count, proportions do)."""
    return iou(fitted(a, side), fitted(b, side))


#: The turning measure resamples each contour every cap height / TURNING_SAMPLES.
TURNING_SAMPLES = 150


#: A resampled vertex turning more than this many degrees is a "sharp turn".
SHARP_TURN = 45.0


def _resampled_turns(recording, step: float, min_length: float) -> list[np.ndarray]:
    """Per contour of length >= ``min_length``: the absolute direction changes (degrees) of the
    outline resampled at a uniform arc-length ``step``."""
    turns = (resampled_turns(poly, step, min_length)
             for poly in flatten_recording(recording, min(step, min_length / 3) / 4))
    return [np.degrees(np.abs(t)) for t in turns if t is not None]


def turning(recording, cap_height: float) -> tuple[float, int]:
    """(total turning in degrees, sharp turns) of an outline resampled every cap height / 150."""
    step = cap_height / TURNING_SAMPLES
    turns = _resampled_turns(recording, step, 3 * step)
    return float(sum(t.sum() for t in turns)), int(sum((t > SHARP_TURN).sum() for t in turns))


#: Wiggle compares the turning at a fine step (cap height / 150) with that at a coarse one (/ 25).
WIGGLE_COARSE_SAMPLES = 25


def wiggle(recording, cap_height: float) -> float | None:
    """turning(step = cap height / 150) / turning(step = cap height / 25) - 1, over the contours at
    least 3 coarse steps long: notches, spurs and bumps add turning that cancels over a few fine
    samples; curves and real corners turn the same at both steps. None for an empty outline."""
    coarse = cap_height / WIGGLE_COARSE_SAMPLES
    fine = sum(t.sum() for t in _resampled_turns(recording, cap_height / TURNING_SAMPLES, 3 * coarse))
    rough = sum(t.sum() for t in _resampled_turns(recording, coarse, 3 * coarse))
    return float(fine / rough - 1.0) if rough > 0 else None


def row_scores(pred: np.ndarray, target: np.ndarray, chars: str, subset: str, perceptual=None) -> dict:
    """SSIM / L1 of (F, C, S, S) predictions, over the chars of ``subset`` and over all."""
    cols = [i for i, c in enumerate(chars) if c in subset]
    out = {}
    for name, sel in (("upper", cols), ("all", list(range(len(chars))))):
        p = pred[:, sel].reshape(-1, *pred.shape[-2:])
        t = target[:, sel].reshape(-1, *target.shape[-2:])
        out[name] = scores(p, t, perceptual)
    return out
