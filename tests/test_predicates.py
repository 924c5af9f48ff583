"""Orientation and in-circle predicates: hand-computed values in both vertex orders, and near-degenerate
inputs where only the exact fallback gets the sign right (checked against rationals computed here)."""

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from topochannel.predicates import incircle, incircle_sign, orient2d, orient2d_float, orient2d_sign

from helpers import exact_incircle


def exact_orient(a, b, c) -> int:
    """Sign of the 3x3 orientation determinant [[ax, ay, 1], [bx, by, 1], [cx, cy, 1]] in rationals."""
    (ax, ay), (bx, by), (cx, cy) = ((Fraction(float(u)), Fraction(float(v))) for u, v in (a, b, c))
    det = ax * (by - cy) - ay * (bx - cx) + (bx * cy - by * cx)
    return (det > 0) - (det < 0)


# --- hand-computed cases ------------------------------------------------------------------------------------

def test_orient2d_unit_triangle_both_orders():
    a, b, c = (0.0, 0.0), (1.0, 0.0), (0.0, 1.0)
    assert orient2d(a, b, c) == pytest.approx(1.0)  # twice the area 1/2
    assert orient2d(a, c, b) == pytest.approx(-1.0)
    assert orient2d(b, c, a) == pytest.approx(1.0)  # cyclic shift keeps the sign


def test_orient2d_value_is_twice_signed_area():
    a, b, c = (1.0, 1.0), (4.0, 2.0), (2.0, 5.0)
    # (b - a) x (c - a) = (3, 1) x (1, 4) = 12 - 1 = 11
    assert orient2d(a, b, c) == pytest.approx(11.0)
    assert orient2d(c, b, a) == pytest.approx(-11.0)


def test_orient2d_collinear_is_zero():
    assert orient2d((0, 0), (1, 1), (3, 3)) == 0.0
    assert orient2d((3, 3), (1, 1), (0, 0)) == 0.0
    # Decimal inputs are not exactly collinear in binary: the sign must be the rational one, whatever it is.
    a, b, c = (0.1, 0.2), (0.3, 0.6), (0.7, 1.4)
    assert orient2d_sign(a, b, c) == exact_orient(a, b, c)


def test_incircle_unit_circle_both_orders():
    a, b, c = (1.0, 0.0), (0.0, 1.0), (-1.0, 0.0)  # counter-clockwise on the unit circle centred at 0
    # For ccw abc the determinant is orient2d(a, b, c) * (r^2 - |d - o|^2) = 2 * (1 - |d|^2).
    assert incircle(a, b, c, (0.0, 0.0)) == pytest.approx(2.0)
    assert incircle(a, b, c, (2.0, 0.0)) == pytest.approx(-6.0)
    assert incircle(a, b, c, (0.0, 0.5)) == pytest.approx(1.5)
    # Clockwise order reverses the sign.
    assert incircle(a, c, b, (0.0, 0.0)) == pytest.approx(-2.0)
    assert incircle(a, c, b, (2.0, 0.0)) == pytest.approx(6.0)


def test_incircle_cocircular_is_zero():
    # Pythagorean points on the circle of radius 5 about the origin.
    a, b, c, d = (5.0, 0.0), (3.0, 4.0), (-4.0, 3.0), (0.0, -5.0)
    assert incircle(a, b, c, d) == 0.0
    assert incircle(c, b, a, d) == 0.0


def test_vectorised_shapes_and_signs():
    a = np.array([[0.0, 0.0], [0.0, 0.0]])
    b = np.array([[1.0, 0.0], [0.0, 1.0]])
    c = np.array([[0.0, 1.0], [1.0, 0.0]])
    assert orient2d_sign(a, b, c).tolist() == [1, -1]
    assert orient2d(a, b, c).shape == (2,)


# --- near-degenerate inputs ---------------------------------------------------------------------------------

def test_orient2d_classic_grid_near_diagonal():
    """Kettner et al.'s example: p = (0.5 + i u, 0.5 + j u), u = 2^-53, against q = (12, 12), r = (24, 24)."""
    u = 2.0 ** -53
    i, j = np.meshgrid(np.arange(48), np.arange(48), indexing="ij")
    p = np.stack([0.5 + i.ravel() * u, 0.5 + j.ravel() * u], axis=1)
    q, r = np.array([12.0, 12.0]), np.array([24.0, 24.0])
    want = np.array([exact_orient(pp, q, r) for pp in p])
    got = orient2d_sign(p, q, r)
    assert np.array_equal(got, want)
    # The test is only meaningful if plain floating point gets some of these wrong.
    naive = np.sign(orient2d_float(p, q, r))
    assert np.any(naive != want)
    assert {-1, 0, 1} <= set(want.tolist())


def test_orient2d_nearly_collinear_at_large_offset():
    big = 1e15  # spacing of doubles here is 0.125
    a, b = (big, big), (big + 1.0, big + 1.0)
    for dy, sign in ((0.125, 1), (0.0, 0), (-0.125, -1)):
        c = (big + 2.0, big + 2.0 + dy)
        assert exact_orient(a, b, c) == sign
        assert orient2d_sign(a, b, c) == sign
        assert orient2d_sign(b, a, c) == -sign


def test_ccw_sure_is_the_filters_counter_clockwise_on_the_kettner_grid():
    # The branch-free filter the kinetic update's loops ask first (predicates.ccw_sure): it says counter-clockwise
    # for a clear triangle, never for a clockwise or collinear one, and on this grid, all within its error bound, for
    # none, where the exact sign finds some counter-clockwise: it leaves them to orient_sign.
    from topochannel.predicates import ccw_sure

    u = 2.0 ** -53
    i, j = np.meshgrid(np.arange(48), np.arange(48), indexing="ij")
    p = np.stack([0.5 + i.ravel() * u, 0.5 + j.ravel() * u], axis=1)
    q, r = (12.0, 12.0), (24.0, 24.0)
    sure = np.array([ccw_sure(*pp, *q, *r) for pp in p])
    want = np.array([exact_orient(pp, q, r) for pp in p])
    assert not sure.any() and (want == 1).any()
    assert ccw_sure(0.0, 0.0, 1.0, 0.0, 0.0, 1.0) and not ccw_sure(0.0, 0.0, 0.0, 1.0, 1.0, 0.0)
    assert not ccw_sure(0.0, 0.0, 1.0, 1.0, 2.0, 2.0)


@settings(max_examples=400, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1), st.sampled_from([0.0, 1.0, 1e6, 1e15]), st.sampled_from([1e-15, 1e-9, 1.0]))
def test_ccw_sure_implies_the_exact_sign(seed, offset, spread):
    from topochannel.predicates import ccw_sure, orient_sign

    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=2) + offset, rng.normal(size=2) + offset
    c = a + rng.uniform(-1, 2) * (b - a) + rng.normal(size=2) * spread  # near the line through a and b
    if ccw_sure(*a, *b, *c):
        assert orient_sign(*a, *b, *c) == 1 and exact_orient(a, b, c) == 1


def test_incircle_cocircular_at_large_offset_and_one_ulp_off():
    base = np.array([[5.0, 0.0], [3.0, 4.0], [-4.0, 3.0], [0.0, -5.0]])
    for off in (1e6, 3.0e8, 1e10):
        pts = base + off  # all sums exact, so the four points stay exactly co-circular
        a, b, c, d = pts
        assert exact_incircle(a, b, c, d) == 0
        assert incircle_sign(a, b, c, d) == 0
        for step in (np.nextafter(d[1], np.inf), np.nextafter(d[1], -np.inf)):
            dd = np.array([d[0], step])
            want = exact_incircle(a, b, c, dd)
            assert want != 0
            assert incircle_sign(a, b, c, dd) == want
            assert incircle_sign(c, b, a, dd) == -want


def test_incircle_random_near_cocircular_matches_rationals():
    rng = np.random.default_rng(7)
    ang = rng.uniform(0, 2 * np.pi, (200, 4))
    ang[:, :3].sort(axis=1)  # a, b, c counter-clockwise
    centre = rng.uniform(-1e3, 1e3, (200, 1, 2))
    pts = centre + 10.0 * np.stack([np.cos(ang), np.sin(ang)], axis=2)  # d rounded onto or near the circle
    a, b, c, d = (pts[:, k] for k in range(4))
    got = incircle_sign(a, b, c, d)
    assert got.shape == (200,)
    want = np.array([exact_incircle(*(pts[i, k] for k in range(4))) for i in range(len(pts))])
    assert np.array_equal(got, want)


def test_fallback_sign_survives_when_float_is_unsure():
    """Regression: an unsure float sign with a non-zero exact sign raised (np.copysign of a Fraction)."""
    u = 2.0 ** -53
    a, b, c = (0.5 + u, 0.5), (12.0, 12.0), (24.0, 24.0)
    assert exact_orient(a, b, c) != 0
    assert orient2d_sign(a, b, c) == exact_orient(a, b, c)
    a, b, c = (5.0 + 1e8, 1e8), (3.0 + 1e8, 4.0 + 1e8), (-4.0 + 1e8, 3.0 + 1e8)
    d = (1e8, np.nextafter(-5.0 + 1e8, np.inf))
    assert incircle_sign(a, b, c, d) == exact_incircle(a, b, c, d) == 1


# --- the compiled expansion arithmetic, against rationals ---------------------------------------------------

def _near_degenerate(draw_seed: int, scale_exp: float, kind: int) -> np.ndarray:
    """Four points: on a circle (rounded), on a grid of a non-binary step, or three collinear and one off."""
    rng = np.random.default_rng(draw_seed)
    scale = 10.0 ** scale_exp
    if kind == 0:
        centre = rng.uniform(-1e3, 1e3, 2) * scale
        ang = np.sort(rng.uniform(0, 2 * np.pi, 4))
        return centre + scale * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    if kind == 1:
        return np.round(rng.uniform(0, 10, (4, 2)) / 0.6) * 0.6 * scale + rng.uniform(-1e4, 1e4)
    p = rng.normal(size=(4, 2)) * scale
    p[2] = p[0] + rng.uniform(-2, 2) * (p[1] - p[0])
    return p


@given(seed=st.integers(0, 2**32 - 1), scale_exp=st.floats(-30, 30), kind=st.integers(0, 2))
@settings(max_examples=400, deadline=None, derandomize=True)
def test_expansion_signs_match_rationals(seed, scale_exp, kind):
    from topochannel.predicates import incircle_exact, orient_exact, scratch

    p = _near_degenerate(seed, scale_exp, kind)
    w = scratch()
    assert incircle_exact(*p.ravel(), w) == exact_incircle(*p)
    assert orient_exact(*p[0], *p[1], *p[2], w) == exact_orient(p[0], p[1], p[2])
    assert orient_exact(*p[0], *p[1], *p[3], w) == exact_orient(p[0], p[1], p[3])


def test_expansion_signs_by_hand():
    from topochannel.predicates import EXACT_RANGE, UNDECIDED, incircle_exact, orient_exact, scratch

    w = scratch()
    # A rectangle of a non-binary step is exactly co-circular only if its rounded corners still are: these are.
    x0, x1, y0, y1 = 0.3, 0.3 + 0.6, 0.3, 0.3 + 10.2
    assert incircle_exact(x0, y0, x1, y0, x1, y1, x0, y1, w) == exact_incircle((x0, y0), (x1, y0), (x1, y1),
                                                                               (x0, y1))
    assert incircle_exact(1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, -1.0, w) == 0
    assert incircle_exact(1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, np.nextafter(-1.0, 0.0), w) == 1
    assert incircle_exact(1.0, 0.0, -1.0, 0.0, 0.0, 1.0, 0.0, np.nextafter(-1.0, 0.0), w) == -1
    assert orient_exact(0.0, 0.0, 3.0, 1.0, 0.3, np.nextafter(0.1, 1.0), w) == 1
    assert orient_exact(0.0, 0.0, 3.0, 1.0, 0.3, np.nextafter(0.1, 0.0), w) == -1
    assert orient_exact(0.0, 0.0, 1.0, 1.0, 2.0, 2.0, w) == 0
    # Outside the range products could underflow: the integer path must decide.
    tiny = EXACT_RANGE[0] / 10
    assert orient_exact(tiny, 0.0, 0.0, tiny, 0.0, 0.0, w) == UNDECIDED
    assert incircle_exact(1e60, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, -1.0, w) == UNDECIDED


def test_exact_signs_refuse_a_scratch_too_small():
    from topochannel.predicates import incircle_exact, orient_exact, orient_scratch

    with pytest.raises(ValueError, match="scratch"):
        incircle_exact(1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, -1.0, orient_scratch())
    with pytest.raises(ValueError, match="9 x 16"):
        orient_exact(0.0, 0.0, 1.0, 0.0, 0.0, 1.0, np.empty((4, 4)))
    assert orient_exact(0.0, 0.0, 1.0, 0.0, 0.0, 1.0, orient_scratch()) == 1


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_coordinates_are_refused_by_name(bad):
    """A NaN or an infinity has no orientation: each predicate refuses it with the library's error, where Python's
    integer conversion once raised its bare ``ValueError`` or ``OverflowError``."""
    from topochannel.errors import QueryError
    from topochannel.geometry import segments_cross
    from topochannel.predicates import incircle_of_circle, orient2d_exact

    cases = [
        lambda: orient2d([0, 0], [1, 0], [bad, 1]),
        lambda: orient2d_sign(np.array([[0, 0], [0, 0]]), [1, 0], [[0.5, 1], [1, bad]]),
        lambda: incircle([0, 0], [1, 0], [0, 1], [bad, 0.2]),
        lambda: incircle_sign([bad, 0], [1, 0], [0, 1], [0.2, 0.2]),
        lambda: incircle_of_circle([0, 0], [1, 0], [0, 1], np.array([[0.2, 0.2], [0.3, bad]])),
        lambda: orient2d_exact((0.0, 0.0), (1.0, bad), (0.0, 1.0)),
        lambda: segments_cross([0, 0], [1, 1], [bad, 1], [1, 0]),
    ]
    for case in cases:
        with pytest.raises(QueryError, match=r"finite coordinates, got (nan|inf|-inf)"):
            case()
    assert issubclass(QueryError, ValueError)
