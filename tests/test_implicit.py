
import numpy as np
import pytest
import torch

from glyph2vec.shapes import implicit
from glyph2vec.shapes.curves import box, disc, glyph


def slow_exact(P, pts):
    """Reference: per point, per primitive, per curve loops."""
    out = []
    for b in range(P.shape[0]):
        row = []
        for x, y in pts.tolist():
            f = [x * x, x * y, y * y, x, y, 1.0]
            prims = [max(sum(f[k] * float(P[b, i, j, k]) for k in range(6)) for j in range(P.shape[2]))
                     for i in range(P.shape[1])]
            row.append(min(prims))
        out.append(row)
    return torch.tensor(out)


def slow_relaxed(P, pts, sigma, W):
    out = []
    for x, y in pts.tolist():
        f = [x * x, x * y, y * y, x, y, 1.0]
        total = 0.0
        for i in range(P.shape[1]):
            d = [sum(f[k] * float(P[0, i, j, k]) for k in range(6)) for j in range(P.shape[2])]
            Dp = sum(max(0.0, float(sigma[i, j]) * d[j]) for j in range(P.shape[2]))
            total += float(W[i]) * (1 - Dp)
        out.append(1 - min(max(total, 0.0), 1.0))
    return torch.tensor([out])


@pytest.mark.parametrize("v,p", [(16, 6), (3, 4), (1, 1)])
def test_exact_field_matches_loop(v, p):
    g = torch.Generator().manual_seed(v * 10 + p)
    P = torch.randn(2, v, p, 6, generator=g)
    pts = torch.rand(40, 2, generator=g) * 2 - 1
    np.testing.assert_allclose(implicit.exact_field(P, pts), slow_exact(P, pts), rtol=1e-5, atol=1e-5)


def test_relaxed_field_matches_loop():
    g = torch.Generator().manual_seed(3)
    P = torch.randn(1, 5, 3, 6, generator=g) * 0.3
    sigma = torch.rand(5, 3, generator=g) * 3
    W = torch.rand(5, generator=g)
    pts = torch.rand(50, 2, generator=g) * 2 - 1
    got = implicit.relaxed_field(P, pts, sigma, W)
    np.testing.assert_allclose(got, slow_relaxed(P, pts, sigma, W), rtol=1e-5, atol=1e-5)
    assert float(implicit.weight_loss(torch.tensor([1.0, 0.5, 2.0]))) == pytest.approx(1.5)


def test_analytic_disc_and_square():
    P = torch.from_numpy(glyph([disc(0.1, -0.2, 0.5)]))[None]
    pts = torch.tensor([[0.1, -0.2], [0.1, 0.29], [0.1, 0.31], [0.7, -0.2]])
    inside = (implicit.exact_field(P, pts)[0] <= 0).tolist()
    assert inside == [True, True, False, False]
    Q = torch.from_numpy(glyph([box(-0.5, -0.5, 0.5, 0.5)]))[None]
    pts = torch.tensor([[0.0, 0.0], [0.49, -0.49], [0.51, 0.0], [0.0, -0.51]])
    assert (implicit.exact_field(Q, pts)[0] <= 0).tolist() == [True, True, False, False]


def test_per_batch_points_and_primitive_field():
    P = torch.randn(3, 4, 2, 6)
    pts = torch.rand(3, 7, 2)
    per = implicit.exact_field(P, pts)
    for b in range(3):
        np.testing.assert_allclose(per[b], implicit.exact_field(P[b:b + 1], pts[b])[0], rtol=1e-6)
    # a primitive is the max over its curves, the glyph the min over primitives
    f = torch.stack([pts[..., 0] ** 2, pts[..., 0] * pts[..., 1], pts[..., 1] ** 2, pts[..., 0], pts[..., 1],
                     torch.ones_like(pts[..., 0])], -1)  # (3, 7, 6)
    by_hand = torch.einsum("bnk,bvpk->bnvp", f, P).amax(-1)  # (3, 7, 4)
    torch.testing.assert_close(implicit.primitive_field(P, pts), by_hand)
    torch.testing.assert_close(per, by_hand.amin(-1))


def test_lines_only_zeroes_quadratic_terms():
    P = torch.randn(2, 16, 6, 6)
    L = implicit.lines_only(P)
    assert torch.all(L[..., :3] == 0) and torch.equal(L[..., 3:], P[..., 3:])


def test_pixel_centres_layout():
    pts = implicit.pixel_centres(2, 4)
    assert pts.shape == (8, 2)
    np.testing.assert_allclose(pts[0], [-0.75, -0.5])  # row 0 is the top (y = -1 side)
    np.testing.assert_allclose(pts[-1], [0.75, 0.5])


def test_field_is_differentiable():
    P = torch.randn(1, 16, 6, 6, requires_grad=True)
    implicit.exact_field(P, torch.rand(30, 2)).sum().backward()
    assert P.grad is not None and P.grad.abs().sum() > 0


def test_exact_raster_matches_the_bounded_renderer():
    from glyph2vec.shapes import raster
    P = torch.from_numpy(np.stack([glyph([disc(0.1, -0.2, 0.5)]), glyph([box(-0.5, -0.5, 0.3, 0.5)])]))
    batch = implicit.exact_raster(P, 64)
    for i in range(2):
        np.testing.assert_allclose(batch[i].numpy(), raster.render(P[i].numpy(), 64), atol=1e-6)


def test_distance_field_keeps_the_shape_and_measures_distance():
    torch.manual_seed(1)
    P = torch.randn(3, 16, 6, 6)
    pts = torch.rand(2000, 2) * 2 - 1
    # dividing each curve by its gradient norm changes no sign
    assert torch.equal(implicit.distance_field(P, pts) <= 0, implicit.exact_field(P, pts) <= 0)
    # a disc of radius 0.5 written with an arbitrary scale: first-order distance to the circle
    r, s = 0.5, 7.0
    disc_p = torch.zeros(1, 1, 1, 6)
    disc_p[0, 0, 0] = torch.tensor([s, 0, s, 0, 0, -s * r * r])
    rho = torch.tensor([0.47, 0.49, 0.5, 0.51, 0.53])
    on_x = torch.stack([rho, torch.zeros_like(rho)], -1)
    np.testing.assert_allclose(implicit.distance_field(disc_p, on_x)[0], rho - r, atol=1.5e-3)
    # a half-plane 3 (x - 0.2) <= 0: the exact distance everywhere
    line = torch.zeros(1, 1, 1, 6)
    line[0, 0, 0, 3], line[0, 0, 0, 5] = 3.0, -0.6
    np.testing.assert_allclose(implicit.distance_field(line, pts)[0], pts[:, 0] - 0.2, atol=1e-5)


def test_smooth_distance_field_reaches_every_primitive():
    torch.manual_seed(2)
    P = torch.randn(1, 4, 3, 6).requires_grad_(True)
    pts = torch.rand(500, 2) * 2 - 1
    hard = implicit.distance_field(P, pts)
    gaps = [float((implicit.distance_field(P, pts, t) - hard).abs().max().detach()) for t in (0.05, 0.005, 0.0005)]
    assert gaps[0] > gaps[1] > gaps[2] and gaps[2] < 0.005
    for tau, all_get_gradient in ((0.0, False), (0.5, True)):
        P.grad = None
        implicit.distance_field(P, pts, tau).sum().backward()
        touched = (P.grad.abs().sum(dim=-1) > 0)  # (1, 4, 3): curves that received a gradient
        assert bool(touched.all()) == all_get_gradient


def test_active_distance_field_equals_the_distance_field_values_and_gradients():
    torch.manual_seed(0)
    P = torch.randn(3, 16, 6, 6) * 0.5
    pts = implicit.pixel_centres(24, 24)
    a, b = P.clone().requires_grad_(True), P.clone().requires_grad_(True)
    fa, fb = implicit.distance_field(a, pts), implicit.active_distance_field(b, pts)
    assert torch.allclose(fa, fb, atol=1e-5)
    torch.sigmoid(fa).sum().backward()
    torch.sigmoid(fb).sum().backward()
    assert torch.allclose(a.grad, b.grad, atol=1e-5) and float(a.grad.abs().sum()) > 0
