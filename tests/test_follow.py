"""The outline follows the input image where the model's curves do not (glyph2vec.images.follow)."""

import numpy as np
import pytest
import torch

from glyph2vec.shapes import implicit
from scipy.spatial import cKDTree

from glyph2vec.shapes.contours import SampledField, clean_contours, field_contours
from glyph2vec.shapes.curves import box, disc, glyph
from glyph2vec.outlines.fit import glyph_outline
from glyph2vec.images.follow import FollowSettings, departure, follow_fields

CY = -0.0625


def _image(P: np.ndarray) -> np.ndarray:
    """The 64 x 64 input image of exact curves (area coverage, paper = 1), as the dataset draws glyphs."""
    return implicit.exact_raster(torch.as_tensor(P)[None].float(), 64, supersample=8)[0].numpy()


def _radii(field) -> np.ndarray:
    polys = clean_contours(field)
    assert len(polys) == 1
    return np.hypot(polys[0][:, 0], polys[0][:, 1] - CY)


def test_follows_the_image_where_the_model_is_wrong():
    drawn = glyph([disc(0, CY, 0.5)])
    guessed = torch.as_tensor(glyph([disc(0, CY, 0.42)]))[None]  # the model's shape: 16% too small
    field = follow_fields(guessed, _image(drawn)[None])[0]
    r = _radii(field)
    # within 0.005 field units (0.16 input pixels; 0.004 measured) of the drawn circle all round;
    # the model's is 0.08 off
    assert np.abs(r - 0.5).max() < 0.005, (r.min(), r.max())
    assert departure([field], guessed)[0] > 0.05


def test_an_exact_model_is_kept():
    P = glyph([disc(0, CY, 0.45) + disc(0, CY, 0.25, inside=False), box(-0.8, -0.6, -0.6, 0.4)])
    field = follow_fields(torch.as_tensor(P)[None], _image(P)[None])[0]
    # the followed outline departs from the exact field on under 0.4% of the canvas (0.15%
    # measured: a mean shift of a tenth of a sampled pixel along the 6.8 field units of boundary)...
    assert departure([field], torch.as_tensor(P)[None])[0] < 0.004
    # ...and its boundary within a quarter of an input pixel of the exact one (0.13 measured), a
    # tenth on average (0.04)
    exact = np.vstack(field_contours(P, 1024))
    dist, _ = cKDTree(exact).query(np.vstack(clean_contours(field)))
    assert dist.max() < 0.25 * 2 / 64 and dist.mean() < 0.1 * 2 / 64, (dist.max(), dist.mean())


def test_a_missing_stroke_is_drawn_from_the_image():
    drawn = glyph([box(-0.5, -0.625, -0.3, 0.5), box(0.3, -0.625, 0.5, 0.5)])  # two stems
    guessed = torch.as_tensor(glyph([box(-0.5, -0.625, -0.3, 0.5)]))[None]  # the model saw one
    field = follow_fields(guessed, _image(drawn)[None])[0]
    polys = clean_contours(field)
    assert len(polys) == 2
    right = max(polys, key=lambda p: p[:, 0].mean())
    assert abs(right[:, 0].min() - 0.3) < 0.01 and abs(right[:, 0].max() - 0.5) < 0.01


def test_blank_image_and_empty_model_give_no_outline():
    P = torch.full((1, 16, 6, 6), 0.0)
    P[..., 5] = 1.0  # every curve positive everywhere: nothing inside
    field = follow_fields(P, np.ones((1, 64, 64), np.float32))[0]
    assert isinstance(field, SampledField) and clean_contours(field) == []
    assert glyph_outline(field).bounds is None


def test_settings_and_shapes_are_checked():
    P = torch.as_tensor(glyph([disc(0, CY, 0.5)]))[None]
    with pytest.raises(ValueError, match="shape"):
        follow_fields(P, np.ones((1, 64, 32), np.float32))
    plain = follow_fields(P, _image(glyph([disc(0, CY, 0.5)]))[None], FollowSettings(steps=0))[0]
    # without the steps the field is the model's own distance where it agrees with the image: the disc
    assert plain.values.shape == (256, 256)
    poly = np.vstack(clean_contours(plain))
    radius = np.hypot(poly[:, 0], poly[:, 1] - CY)
    assert abs(radius.mean() - 0.5) < 0.01 and radius.std() < 0.01


def test_a_large_drawing_is_followed_at_its_own_detail():
    """Chain links thinner than a canvas pixel: the 64 x 64 canvas loses them, the placement of the
    same drawing at its own resolution (normalize.normalise_fine: 8x finer, the most) keeps them."""
    from PIL import Image, ImageDraw

    from glyph2vec.images import normalize

    im = Image.new("L", (512, 512), 255)
    draw = ImageDraw.Draw(im)
    for k in range(4):  # a column of four touching rings, 5 px strokes at 512 (0.6 canvas pixels)
        draw.ellipse((200, 60 + 95 * k, 300, 160 + 95 * k), outline=0, width=5)
    (canvas, fine), = normalize.normalise_fine([(np.asarray(im, np.float32) / 255, "I", "i.png")])
    assert canvas.shape == (64, 64) and fine.shape == (512, 512)
    blocks = fine.reshape(64, 8, 64, 8).mean(axis=(1, 3))  # the same placement: a shift of a pixel moves
    assert np.abs(blocks - canvas).max() < 0.2  # thin rings' edges by 0.5 or more; the filters differ by less
    centre = [np.average(np.indices(canvas.shape)[i], weights=1 - a) for a in (blocks, canvas) for i in (0, 1)]
    assert np.allclose(centre[:2], centre[2:], atol=0.05)
    guessed = torch.as_tensor(glyph([box(-0.2, -0.6, 0.2, 0.5)]))[None]  # a model that saw a plain stem
    followed = follow_fields(guessed, canvas[None], fine=[fine])[0]
    assert len(clean_contours(followed)) == 5  # one outline round the chain, four holes
    assert len(clean_contours(follow_fields(guessed, canvas[None])[0])) != 5
    ink = fine < 0.5
    mine = followed.values <= 0
    assert (ink & mine).sum() / (ink | mine).sum() > 0.75


@pytest.mark.parametrize("unsure_share", [0.003, 0.03])
def test_confidence_at_unsure_pixels_alone_equals_the_whole_grid_filter(monkeypatch, unsure_share):
    """The edge term measured pixel by pixel (few unsure pixels) is the whole-grid max/min filter's, edges
    included: a blurred disc with a soft rim (unsure) and a sharp one, plus scattered mid-grey pixels."""
    from glyph2vec.images import follow

    rng = np.random.default_rng(7)
    n = 96
    yy, xx = np.mgrid[:n, :n]
    r = np.hypot(yy - 40, xx - 50)
    image = np.clip((r - 20) / 3 + 0.5, 0, 1).astype(np.float32)[None].repeat(2, 0)
    image[1] = np.where(r < 30, 0.0, 1.0)
    spots = rng.random(image.shape) < unsure_share
    image[spots] = rng.uniform(0.3, 0.7, spots.sum())
    image[:, 0, :5] = 0.5  # unsure pixels on the border: their windows repeat the edge
    settings = FollowSettings()
    monkeypatch.setattr(follow, "SPARSE_SHARE", 1.0)
    monkeypatch.setattr(follow, "SPARSE_CHUNK", 100)  # several chunks
    sparse = follow.confidence(image, 4, settings)
    monkeypatch.setattr(follow, "SPARSE_SHARE", -1.0)
    whole = follow.confidence(image, 4, settings)
    assert sparse.dtype == whole.dtype == np.float32
    assert np.array_equal(sparse, whole)
    assert 0.0 < whole.min() < 1.0  # the soft rim is unsure: the test sees the edge term
