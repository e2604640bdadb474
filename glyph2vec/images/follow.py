"""Follow the input image where the model's shape cannot: a sampled field for the outline.

The model's curves are a prior, not the truth: on fonts unlike the training set (chains, dots,
heavy serifs) even a refined P misses strokes, and where P is close its boundary still sits up to a
pixel off. The outline of a vectorised glyph is therefore taken from a field sampled on a grid
``upsample`` times finer than the input image, made in three small pure steps:

1. the input image, Lanczos-upsampled, read as a signed distance (an anti-aliased edge pixel's
   value is ``0.5 + d / pixel``, exact for a straight edge within half a pixel of it);
2. :func:`blend` -- the model's distance where its rendering agrees with the image, the image's own
   where it does not (the residual, dilated and upsampled, above ``agree``);
3. :func:`fit_coverage` -- a few Adam steps on a smooth update of the sampled field so that its
   area coverage of each input pixel matches the image (inverse rendering with a pixel-box
   filter, as the image was made).

A drawing with more pixels than the canvas (a glyph of ``fine``, :func:`normalize.normalise_fine`) is
followed on its own finer grid instead (:func:`_detailed`): its own zero crossing wherever it is sure
of it (:func:`confidence`), the model's distance where it is not; the outline back end's lengths scale
with that grid (``outlines.policy.OutlineSettings.resolved``).

The result is a :class:`~glyph2vec.shapes.contours.SampledField` (field units, <= 0 inside), which the
outline back end contours like the model's own field. How far it departs from the model's field
is measured by :func:`departure` (see BENCHMARKS.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F
from scipy.ndimage import maximum_filter, minimum_filter

from ..shapes import implicit
from ..shapes.contours import SampledField
from ..shapes.raster import active_distance
from .normalize import LEAST_DETAIL
from ..optim import Adam

#: The field's window: the input canvas (images are glyphs in the dataset convention).
CANVAS = (-1.0, -1.0, 1.0, 1.0)


@dataclass(frozen=True)
class FollowSettings:
    upsample: int = LEAST_DETAIL  # sampled-field pixels per input pixel (side)
    agree: float = 0.2  # rendering-vs-image residual (0-1) at which the image's field fully takes over
    reach: int = 3  # side of the max filter spreading the residual, input pixels
    clamp: float = 1.0  # the model's distance is clamped to +-clamp input pixels before blending
    steps: int = 12  # Adam steps of the coverage fit (0: the blend as it is)
    lr: float = 0.5  # Adam learning rate of the per-input-pixel update, sampled-field pixels per step
    slope: float = 4.0  # coverage of a sampled pixel = sigmoid(-slope * distance in its pixels)
    # a drawing larger than the canvas is followed at its own resolution, up to this bound
    most_detail: int = 8  # largest working grid of a detailed glyph, sampled pixels per canvas pixel
    sure_level: float = 0.25  # |gray - 0.5| (0-1) from which a pixel is surely ink or surely paper
    sure_edge: float = 0.6  # local gray range (0-1) from which an edge is sharp enough to follow as drawn
    edge_reach: float = 0.5  # radius of the local range's window, canvas pixels


def _upsample(images: np.ndarray, factor: int, lanczos: bool = True) -> np.ndarray:
    """(B, S, S) float -> (B, S*factor, S*factor), Lanczos (or bilinear) resampling."""
    from PIL import Image

    side = images.shape[-1] * factor
    mode = Image.LANCZOS if lanczos else Image.BILINEAR
    return np.stack([np.asarray(Image.fromarray(np.asarray(a, dtype=np.float32), mode="F").resize((side, side), mode))
                     for a in images])


@torch.no_grad()
def model_distance(params: torch.Tensor, side: int, factor: int, limit: float) -> np.ndarray:
    """The model's signed distance (:func:`~glyph2vec.shapes.raster.active_distance`), clamped to
    +-``limit`` field units, at the pixel centres of a grid ``factor`` times finer than a ``side``
    grid over the canvas: (B, v, p, 6) -> (B, side*f, side*f). Coarse-to-fine: the fine grid is
    evaluated only in input pixels whose centre lies within ``limit`` + half a pixel diagonal of
    the boundary; elsewhere the clamp decides from the centre's sign."""
    coarse_pts = implicit.pixel_centres(side, side)
    fine_pts = implicit.pixel_centres(side * factor, side * factor).view(side, factor, side, factor, 2)
    reach = limit + 0.75 * 2.0 / side
    out = []
    for P in params.float():
        coarse = active_distance(P, coarse_pts).view(side, side)
        fine = torch.where(coarse <= 0, -limit, limit)[:, None, :, None].expand(side, factor, side, factor).clone()
        rows, cols = torch.nonzero(coarse.abs() < reach, as_tuple=True)
        if rows.numel():
            pts = fine_pts[rows, :, cols].reshape(-1, 2)  # (K*f*f, 2)
            d = active_distance(P, pts).clamp(-limit, limit).view(-1, factor, factor)
            fine[rows, :, cols] = d
        out.append(fine.view(side * factor, side * factor))
    return torch.stack(out).numpy()


def image_of(distance: np.ndarray, factor: int) -> np.ndarray:
    """The input pixels (B, S, S) rendered from a sampled distance (B, S*f, S*f), paper = 1 as the images
    are: one minus the mean over each pixel's f x f block of a one-pixel ink ramp across the boundary."""
    pitch = 2.0 / distance.shape[-1]
    ink = np.clip(0.5 - distance / pitch, 0.0, 1.0)
    b, n = ink.shape[0], ink.shape[-1] // factor
    return 1.0 - ink.reshape(b, n, factor, n, factor).mean(axis=(2, 4))


def _block(distance: np.ndarray, images: np.ndarray) -> int:
    """Sampled pixels per image pixel (side): the image is the canvas, or the canvas oversampled."""
    f, rem = divmod(distance.shape[-1], images.shape[-1])
    if rem or f < 1:
        raise ValueError(f"images of side {images.shape[-1]} do not tile a sampled grid of {distance.shape[-1]}")
    return f


def blend(model_d: np.ndarray, image_d: np.ndarray, images: np.ndarray, settings: FollowSettings) -> np.ndarray:
    """The model's distance where its rendering matches ``images`` (B, S, S), the image's where
    it does not; (B, S*f, S*f) each, field units. ``reach`` is in canvas pixels whatever the
    image's resolution."""
    f = _block(model_d, images)
    residual = np.abs(image_of(model_d, f) - images)
    reach = settings.reach * images.shape[-1] * settings.upsample // model_d.shape[-1]  # in image pixels
    reach += 1 - reach % 2  # odd: a centred window
    if reach > 1:  # a max filter over reach x reach image pixels
        residual = maximum_filter(np.asarray(residual, dtype=np.float32), size=(1, reach, reach), mode="nearest")
    w = np.clip((_upsample(residual, f, lanczos=False) if f > 1 else residual) / settings.agree, 0.0, 1.0)
    return (1.0 - w) * model_d + w * image_d


def fit_coverage(distance: np.ndarray, images: np.ndarray, settings: FollowSettings) -> np.ndarray:
    """Adam on the sampled field (B, S*f, S*f) so that the mean coverage over each image pixel's
    f x f block matches the image's ink (B, S, S). The update has one value per image pixel,
    bilinearly interpolated onto the fine grid: as many unknowns as the image has pixels, so the
    boundary moves smoothly and cannot wiggle inside a block (a free update per sampled pixel met
    the same coverage with visible waves along straight stems). Returns the field, field units."""
    if settings.steps <= 0:
        return distance
    f, side = _block(distance, images), images.shape[-1]
    pitch = 2.0 / distance.shape[-1]
    ink = torch.from_numpy(1.0 - np.asarray(images, dtype=np.float32))
    phi0 = torch.from_numpy((distance / pitch).astype(np.float32))  # sampled pixels
    delta = torch.zeros(len(phi0), 1, side, side, requires_grad=True)  # one update per image pixel

    def field() -> torch.Tensor:
        if f == 1:
            return phi0 + delta[:, 0]
        return phi0 + F.interpolate(delta, scale_factor=f, mode="bilinear", align_corners=False)[:, 0]

    opt = Adam(delta, lr=settings.lr)
    with torch.enable_grad():
        for _ in range(settings.steps):
            cover = torch.sigmoid(-settings.slope * field())[:, None]
            cover = (F.avg_pool2d(cover, f) if f > 1 else cover)[:, 0]  # (B, S, S)
            loss = ((cover - ink) ** 2).sum()
            opt.zero_grad()
            loss.backward()
            opt.step()
    with torch.no_grad():
        return field().numpy() * pitch


def _follow(model_d: np.ndarray, images: np.ndarray, settings: FollowSettings) -> np.ndarray:
    f = _block(model_d, images)
    image_d = ((_upsample(images, f) if f > 1 else images) - 0.5) * (2.0 / images.shape[-1])
    return fit_coverage(blend(model_d, image_d, images, settings), images, settings)


#: The confidence's edge term is measured at each unsure pixel alone (those neither surely ink nor surely
#: paper: 0.3% of a clean 400 px drawing's grid, 1.2% of a scan's; 28 and 37 ms for 26 glyphs against 120
#: and 147 ms by filters over the whole grid) while they are at most this share of the grid, else by the
#: filters (which cost about as much from this share on); at most SPARSE_CHUNK such pixels' windows at a
#: time (memory: their k x k grays each). The same values either way.
SPARSE_SHARE, SPARSE_CHUNK = 0.04, 16384


def confidence(image: np.ndarray, factor: int, settings: FollowSettings) -> np.ndarray:
    """How sure a detailed image (B, N, N) is of its own outline, per pixel in [0, 1]: surely ink or
    paper (|gray - 0.5| >= ``sure_level``), or on a sharp edge (the gray range within ``edge_reach``
    canvas pixels >= ``sure_edge``). Low on blurred hairlines, faint or broken strokes and smudges."""
    level = np.clip(np.abs(image - 0.5) / settings.sure_level, 0.0, 1.0)
    k = 2 * max(1, round(settings.edge_reach * factor)) + 1
    t = np.asarray(image, dtype=np.float32)
    unsure = level < 1.0  # elsewhere the level alone says 1, whatever the edge
    if unsure.mean() > SPARSE_SHARE:
        window = (1, k, k)  # each image's own k x k neighbourhood (edges repeated: the same max and min)
        edge = np.clip((maximum_filter(t, window, mode="nearest") - minimum_filter(t, window, mode="nearest"))
                       / settings.sure_edge, 0.0, 1.0)
        return np.maximum(level, edge)
    from numpy.lib.stride_tricks import sliding_window_view

    h = k // 2
    windows = sliding_window_view(np.pad(t, ((0, 0), (h, h), (h, h)), mode="edge"), (k, k), axis=(1, 2))
    out = level.copy()
    where = np.nonzero(unsure)
    for i in range(0, len(where[0]), SPARSE_CHUNK):
        at = tuple(w[i:i + SPARSE_CHUNK] for w in where)
        grays = windows[at].reshape(len(at[0]), k * k)  # each unsure pixel's k x k neighbourhood, edges repeated
        edge = np.clip((grays.max(axis=1) - grays.min(axis=1)) / settings.sure_edge, 0.0, 1.0)
        out[at] = np.maximum(level[at], edge)
    return out


def _detailed(model_d: np.ndarray, images: np.ndarray, factor: int, settings: FollowSettings) -> np.ndarray:
    """A detailed image's own zero crossing where it is sure (:func:`confidence`), the model's field
    where it is not; (B, N, N). The image's gray level is read as a ramp one sampled pixel wide (the
    contour finds its crossing to a fraction of a pixel), the model's distance compressed ``factor``
    times to the same scale (its zero crossing unchanged)."""
    pitch = 2.0 / images.shape[-1]
    w = confidence(images, factor, settings)
    # w * (images - 0.5) * pitch + (1 - w) * model_d / factor, in two arrays rather than seven (the same values)
    own = images - 0.5
    np.multiply(w, own, out=own)
    own *= pitch
    np.subtract(1.0, w, out=w)
    w *= model_d
    w /= factor
    own += w
    return own


def follow_fields(params: torch.Tensor, images: np.ndarray, settings: FollowSettings = FollowSettings(),
                  fine: list | None = None) -> list[SampledField]:
    """Curve parameters (B, v, p, 6) and their input images (B, S, S), paper = 1, -> one sampled
    field per glyph over the canvas, following the image (module docstring). ``fine``: for each
    glyph its image placed on a grid as many times finer as its drawing has pixels for
    (``normalize.normalise_fine``) or None; a glyph with one follows that instead (:func:`_detailed`)."""
    images = np.asarray(images, dtype=np.float32)
    if images.ndim != 3 or images.shape[1] != images.shape[2]:
        raise ValueError(f"images must have shape (B, S, S), got {images.shape}")
    side, f = images.shape[-1], settings.upsample
    fine = fine if fine is not None else [None] * len(images)
    out: list = [None] * len(images)
    coarse = [b for b, x in enumerate(fine) if x is None]
    if coarse:
        model_d = model_distance(params[coarse], side, f, settings.clamp * 2.0 / side)
        for b, v in zip(coarse, _follow(model_d, images[coarse], settings)):
            out[b] = v
    factors = {b: np.asarray(x).shape[-1] // side for b, x in enumerate(fine) if x is not None}
    for k in sorted(set(factors.values())):  # detailed glyphs, grouped by their working grid
        group = [b for b, x in factors.items() if x == k]
        model_d = model_distance(params[group], side, k, settings.clamp * 2.0 / side)
        for b, v in zip(group, _detailed(model_d, np.stack([np.asarray(fine[b], np.float32) for b in group]), k,
                                         settings)):
            out[b] = v
    return [SampledField(v.astype(np.float32), CANVAS) for v in out]


def departure(fields: list[SampledField], params: torch.Tensor, factor: int = FollowSettings.upsample) -> np.ndarray:
    """How far each followed outline departs from the model's: the share of the sampled grid whose
    inside/outside differs from the model's field (B,), in [0, 1] of the canvas area."""
    side = fields[0].values.shape[0]
    model_d = model_distance(params, side // factor, factor, 2.0 / side)
    return np.array([np.mean((f.values <= 0) != (m <= 0)) for f, m in zip(fields, model_d)])
