import math

import numpy as np
import pytest

from glyph2vec.shapes import raster
from glyph2vec.shapes.curves import disc, glyph


@pytest.fixture
def disc_params():
    return glyph([disc(0.0, 0.0, 0.5)])


@pytest.mark.parametrize("size", [64, 300, 700])
def test_disc_coverage_matches_area(disc_params, size):
    cov = raster.coverage(disc_params, size)
    area = cov.sum() * (2.0 / size) ** 2
    assert area == pytest.approx(math.pi * 0.25, rel=2e-3)


def test_antialiased_edge_values(disc_params):
    img = raster.render(disc_params, 64)
    assert img.min() == 0.0 and img.max() == 1.0
    partial = ((img > 0) & (img < 1)).sum()
    assert partial > 50  # the boundary is grey, not binary


def test_window_is_a_crop(disc_params):
    full = raster.render(disc_params, 512)
    crop = raster.render(disc_params, 256, window=(0.0, 0.0, 1.0, 1.0))
    np.testing.assert_allclose(full[256:, 256:], crop, atol=1e-6)


def test_tiling_does_not_change_the_result(disc_params):
    big = raster.render(disc_params, 400)
    small_tiles = raster.render(disc_params, 400, tile_points=999)
    np.testing.assert_array_equal(big, small_tiles)


def test_boundary_supersampling_matches_full_supersampling(disc_params):
    # above FULL_SUPERSAMPLE_MAX only boundary pixels are re-sampled; must agree with brute force
    n = 520
    fast = raster.coverage(disc_params, n)
    brute = (raster.field_image(disc_params, n * 4) <= 0).reshape(n, 4, n, 4).mean(axis=(1, 3))
    assert np.abs(fast - brute).max() == 0.0


def test_non_square_and_errors(disc_params):
    assert raster.render(disc_params, 10, 20).shape == (10, 20)
    with pytest.raises(ValueError):
        raster.render(disc_params, 0)
    with pytest.raises(ValueError):
        raster.render(np.zeros((16, 6)), 10)


def test_png(tmp_path, disc_params):
    from PIL import Image
    raster.save_png(raster.render(disc_params, 32), tmp_path / "a.png")
    im = Image.open(tmp_path / "a.png")
    assert im.size == (32, 32) and im.mode == "L" and im.getpixel((16, 16)) == 0 and im.getpixel((0, 0)) == 255


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_block_skipping_agrees_with_every_pixel(seed):
    import torch
    g = torch.Generator().manual_seed(seed)
    P = torch.randn(16, 6, 6, generator=g) * 0.5
    fast = raster._inside_at_centres(P[None], 301, 517, (-1.0, -0.5, 1.0, 1.0), 5000).numpy()
    brute = raster.field_image(P, 301, 517, (-1.0, -0.5, 1.0, 1.0)) <= 0
    assert fast.any() and (~fast).any()
    np.testing.assert_array_equal(fast, brute)
