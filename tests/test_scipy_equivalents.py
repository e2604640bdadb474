"""The hand-written replacements for scipy.ndimage (kept out of vectorize's imports: 0.3 s a run)
give scipy's results: connected components, disk dilation and erosion, Gaussian smoothing along a
polyline."""

import numpy as np
import pytest
from scipy import ndimage

from glyph2vec.images import normalize
from glyph2vec.shapes.bezier import gaussian_along
from glyph2vec.shapes.contours import dilate, erode

RNG = np.random.default_rng(7)
MASKS = [RNG.random((40, 50)) < p for p in (0.2, 0.45, 0.6)] + [np.zeros((8, 8), bool), np.ones((8, 9), bool)]


def _same_partition(a: np.ndarray, b: np.ndarray) -> bool:
    """Two labellings split the pixels the same way (labels may be numbered differently)."""
    if not np.array_equal(a == 0, b == 0):
        return False
    pairs = set(zip(a[a > 0].tolist(), b[b > 0].tolist()))
    return len(pairs) == len({p for p, _ in pairs}) == len({q for _, q in pairs})


@pytest.mark.parametrize("k", range(len(MASKS)))
def test_components_match_scipy(k):
    mask = MASKS[k]
    ours = normalize._components(mask)
    theirs = ndimage.label(mask, structure=np.ones((3, 3), dtype=bool))[0]
    assert ours.max() == theirs.max() and _same_partition(ours, theirs)


def test_components_fall_back_to_scipy_when_the_private_labeller_changes(monkeypatch):
    import skimage.measure._ccomp as ccomp

    def changed(*args, **kwargs):
        raise TypeError("label_cython() got an unexpected keyword argument 'background'")

    monkeypatch.setattr(ccomp, "label_cython", changed)
    mask = MASKS[1]
    assert _same_partition(normalize._components(mask), ndimage.label(mask, structure=np.ones((3, 3)))[0])


@pytest.mark.parametrize("radius", [1.0, 1.5, 2.5, 4.0])
@pytest.mark.parametrize("k", range(3))
def test_dilate_and_erode_match_the_distance_transform(k, radius):
    mask = MASKS[k]
    assert np.array_equal(dilate(mask, radius), ndimage.distance_transform_edt(~mask) <= radius)
    # erosion: pixels beyond the image count as inside (edt of the mask padded with ink)
    padded = np.pad(mask, int(radius) + 1, constant_values=True)
    want = (ndimage.distance_transform_edt(padded) > radius)[int(radius) + 1:-int(radius) - 1, int(radius) + 1:-int(radius) - 1]
    assert np.array_equal(erode(mask, radius), want)


@pytest.mark.parametrize("wrap", [True, False])
@pytest.mark.parametrize("sigma", [0.7, 2.0, 5.0])
def test_gaussian_along_matches_gaussian_filter1d(wrap, sigma):
    pts = RNG.normal(size=(60, 2)).cumsum(axis=0)
    want = ndimage.gaussian_filter1d(pts, sigma, axis=0, mode="wrap" if wrap else "nearest", truncate=4.0)
    assert np.allclose(gaussian_along(pts, sigma, wrap), want, atol=1e-9)
