"""The contour cleaning's disk morphology (glyph2vec.shapes.contours.dilate, erode) is the Euclidean
distance transform's: a pixel is within the disk exactly when its centre is within the radius."""

import numpy as np
import pytest
from scipy import ndimage

from glyph2vec.shapes.contours import dilate, erode

RNG = np.random.default_rng(7)
MASKS = [RNG.random((40, 50)) < p for p in (0.2, 0.45, 0.6)]


@pytest.mark.parametrize("radius", [1.0, 1.5, 2.5, 4.0])
@pytest.mark.parametrize("k", range(3))
def test_dilate_and_erode_match_the_distance_transform(k, radius):
    mask = MASKS[k]
    assert np.array_equal(dilate(mask, radius), ndimage.distance_transform_edt(~mask) <= radius)
    # erosion: pixels beyond the image count as inside (edt of the mask padded with ink)
    r = int(radius) + 1
    want = (ndimage.distance_transform_edt(np.pad(mask, r, constant_values=True)) > radius)[r:-r, r:-r]
    assert np.array_equal(erode(mask, radius), want)


def test_a_radius_under_one_pixel_changes_nothing():
    assert np.array_equal(dilate(MASKS[0], 0.9), MASKS[0]) and np.array_equal(erode(MASKS[0], 0.5), MASKS[0])
