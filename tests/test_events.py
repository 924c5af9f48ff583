"""Topological event prediction: closed-form event times in both modes, the polynomial root finder, and the
loop order of Algorithm 1 on a hand-built strip of triangles."""

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from topochannel.errors import InvalidConfigError
from topochannel.events import (
    _circle_reach,
    channel_quads,
    first_inside_exact,
    incircle_polynomial,
    predict_event,
    quad_event_times,
    triangle_event_time,
)
from topochannel.mesh import Mesh
from topochannel.predicates import incircle

from helpers import exact_incircle

# --- one triangle, one node moving into its circumcircle ----------------------------------------------------
# Triangle a = (-1, 0), b = (1, 0), c = (0, 1): circumcentre (0, 0), radius 1. Node d starts at (2, -2) and
# moves at (-0.5, 0.3) m/s: |d(t)|^2 = 1 gives 0.34 t^2 - 3.2 t + 7 = 0, entering at t = (3.2 - sqrt(0.72)) /
# 0.68 and leaving at t = (3.2 + sqrt(0.72)) / 0.68. A common drift of all four nodes changes nothing.
T_IN = (3.2 - math.sqrt(0.72)) / 0.68
T_OUT = (3.2 + math.sqrt(0.72)) / 0.68
DRIFT = np.array([0.3, -0.7])


def _one_triangle(drift=DRIFT):
    pts = np.array([[-1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [2.0, -2.0]])
    vel = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [-0.5, 0.3]]) + drift
    mesh = Mesh(pts, np.zeros(4))
    t = mesh.find_triangle([0, 1, 2])
    assert t >= 0 and 3 in mesh.opposite[t]  # precondition: d lies across edge ab
    return mesh, vel, mesh.simplices[t][None], np.array([3])


def test_closed_form_entry_time_exact():
    assert 3.45 < T_IN < 3.46
    mesh, vel, tri, opp = _one_triangle()
    got = quad_event_times(mesh, tri, opp, np.array([10.0]), vel, mode="exact")
    assert got[0] == pytest.approx(T_IN, abs=1e-9)
    # Without the drift too.
    mesh, vel, tri, opp = _one_triangle(np.zeros(2))
    got = quad_event_times(mesh, tri, opp, np.array([10.0]), vel, "exact")[0]
    assert got == pytest.approx(T_IN, abs=1e-9)


@pytest.mark.parametrize("resolution", [0.1, 0.07, 0.25, 0.3, 0.5])
def test_closed_form_entry_time_sampled(resolution):
    mesh, vel, tri, opp = _one_triangle()
    got = quad_event_times(mesh, tri, opp, np.array([10.0]), vel, mode="sampled", resolution=resolution)[0]
    assert T_IN - 1e-12 <= got <= T_IN + resolution
    j = round(got / resolution)
    assert got == pytest.approx(j * resolution)  # a grid time


@pytest.mark.parametrize("mode", ["exact", "sampled"])
def test_event_outside_window_is_not_reported(mode):
    mesh, vel, tri, opp = _one_triangle()
    assert np.isinf(quad_event_times(mesh, tri, opp, np.array([T_IN - 0.05]), vel, mode, 0.01)[0])
    # Node d passing fully through the circle before the window ends is still an event at its entry.
    got = quad_event_times(mesh, tri, opp, np.array([T_OUT + 5]), vel, mode, 0.01)[0]
    assert T_IN - 1e-9 <= got <= T_IN + 0.01


def test_triangle_event_time_takes_first_over_opposites():
    mesh, vel, tri, opp = _one_triangle()
    t = mesh.find_triangle([0, 1, 2])
    assert triangle_event_time(mesh, t, 10.0, vel, "exact") == pytest.approx(T_IN, abs=1e-9)
    assert np.isinf(triangle_event_time(mesh, t, 3.0, vel, "exact"))


# --- first_inside_exact on polynomials with known roots -----------------------------------------------------

def _poly_from_roots(roots, lead=1.0, n=5):
    c = np.polynomial.polynomial.polyfromroots(roots) * lead
    return np.pad(c, (0, n - len(c)))[None]


@pytest.mark.parametrize(
    "coef, t_end, want",
    [
        (_poly_from_roots([1.0, 3.0], -1.0), 10.0, 1.0),  # -(t-1)(t-3): positive on (1, 3)
        (_poly_from_roots([1.0, 3.0], -1.0), 0.5, np.inf),  # root after the window
        (_poly_from_roots([2.0, 2.0], -1.0), 10.0, np.inf),  # tangency from below: double root, no event
        (_poly_from_roots([1.0, 1.0, 3.0]), 10.0, 3.0),  # (t-1)^2 (t-3): touches 0 at 1, positive after 3
        (_poly_from_roots([0.5, 1.5, 2.5, 4.0], -1.0), 10.0, 0.5),  # quartic, negative at 0
        (_poly_from_roots([0.5, 1.5, 2.5, 4.0], -1.0), 1.0, 0.5),
        (_poly_from_roots([0.5, 1.5, 2.5, 4.0]), 10.0, 0.0),  # positive from the start
        (np.array([[1.0, 1.0, 0, 0, 0]]), 10.0, 0.0),  # 1 + t
        (np.array([[0.0, 1.0, 0, 0, 0]]), 10.0, 0.0),  # t: zero at 0, positive after
        (np.array([[-2.0, 1.0, 0, 0, 0]]), 10.0, 2.0),  # degree 1 in a degree-4 slot
        (np.array([[-2.0, 1.0, 0, 0, 1e-30]]), 10.0, 2.0),  # negligible top coefficient dropped
        (np.array([[-6.0, 1.0, 1.0, 0, 0]]), 10.0, 2.0),  # t^2 + t - 6 = (t-2)(t+3)
        (np.array([[-1.0, 0, 0, 0, 0]]), 10.0, np.inf),  # negative constant
        (np.array([[2.0, 0, 0, 0, 0]]), 10.0, 0.0),  # positive constant: inside from the start
        (np.array([[2.0, 0, 0, 0, 1e-30]]), 10.0, 0.0),  # positive once the negligible top term is dropped
        (np.zeros((1, 5)), 10.0, np.inf),  # identically zero: co-circular throughout, no "inside"
        (np.array([[-1.0, 0, 0, 0, 1.0]]), 10.0, 1.0),  # t^4 - 1
    ],
)
def test_first_inside_exact_known_roots(coef, t_end, want):
    got = first_inside_exact(coef, np.array([t_end]))[0]
    if np.isinf(want):
        assert np.isinf(got)
    else:
        assert got == pytest.approx(want, abs=1e-9)


@settings(derandomize=True, max_examples=300, deadline=None)
@given(st.lists(st.floats(-6, 16), min_size=1, max_size=4, unique=True), st.sampled_from([-1.0, 1.0]),
       st.floats(0.1, 10))
def test_first_inside_exact_agrees_with_the_roots(roots, lead, t_end):
    # Distinct real roots, most of them outside the window in many examples: then the derivative often keeps one
    # sign on the window, where the derivative chain is skipped. The oracle: the polynomial's sign between its
    # sorted roots, read at the middle of each piece of [0, t_end].
    roots = sorted(roots)
    if min(np.diff([-1e9, *roots, 1e9])) < 0.3 or min(abs(r - e) for r in roots for e in (0.0, t_end)) < 1e-2:
        return  # close roots (the table's tangencies) and roots at a window end are ill-conditioned for this oracle
    coef = _poly_from_roots(roots, lead)
    cuts = [0.0, *[r for r in roots if 0.0 < r < t_end], t_end]
    want = np.inf
    for lo, hi in zip(cuts[:-1], cuts[1:]):
        if np.polynomial.polynomial.polyval(0.5 * (lo + hi), coef[0]) > 0:
            want = lo
            break
    got = first_inside_exact(coef, np.array([t_end]))[0]
    if np.isinf(want):
        assert np.isinf(got)
    else:
        assert got == pytest.approx(want, abs=1e-9 * (1 + abs(want)))


def test_first_inside_is_found_where_the_derivative_nearly_vanishes_at_the_window_end():
    # A near-triple root just inside the window: p(0) < 0 and p(T) > 0 exactly (checked in fractions), so the first
    # positive time is in (0, T]. The derivative's Bernstein coefficients come within the margin of 0 here: a skip
    # of the derivative chain without the margin would end with no root (inf).
    c = [-3.2304267425441635, 0.023446715289613115, 35.338452943123556, -63.7499990247785, 32.330363254547734]
    t_end = 0.7396021924916474
    assert sum(Fraction(v) * Fraction(t_end) ** j for j, v in enumerate(c)) > 0 > c[0]
    got = first_inside_exact(np.array([c]), np.array([t_end]))[0]
    assert 0.0 < got <= t_end


def _bernstein_exact(coef, t_end):
    """Exact Bernstein coefficients on [0, t_end] of the float polynomial ``coef`` (ascending), in fractions."""
    d = len(coef) - 1
    a = [Fraction(float(c)) * Fraction(t_end) ** j for j, c in enumerate(coef)]
    return [sum(Fraction(math.comb(k, j), math.comb(d, j)) * a[j] for j in range(k + 1)) for k in range(d + 1)], \
        sum(abs(v) for v in a)


@settings(derandomize=True, max_examples=300, deadline=None)
@given(st.integers(1, 3), st.lists(st.floats(-1, 1), min_size=4, max_size=4), st.floats(-30, 30),
       st.floats(0.01, 100), st.floats(1e-12, 1e-6))
def test_one_sign_is_the_sign_of_every_bernstein_coefficient(d, bern, log_scale, t_end, nudge):
    # Derivatives of degree d built from Bernstein coefficients on [0, t_end] of random signs (some within a nudge
    # of 0): "one sign" must hold exactly when every coefficient of the float polynomial, in fractions, lies beyond
    # the margin on one side of 0 (and the scale is within SCALE_RANGE); near the margin either answer is right.
    from topochannel.certificates import BERNSTEIN_MARGIN, SCALE_RANGE, _one_sign, workspace

    b = np.array(bern[: d + 1]) * 10.0 ** log_scale
    b[np.abs(b) < 0.05 * 10.0 ** log_scale] *= nudge
    power = np.array([math.comb(d, j) * sum((-1) ** (j - k) * math.comb(j, k) * b[k] for k in range(j + 1))
                      for j in range(d + 1)])
    coef = power / t_end ** np.arange(d + 1)
    ws = workspace()
    ws[1, :] = 0.0
    ws[1, : d + 1] = coef
    exact, scale = _bernstein_exact(coef, t_end)
    said = _one_sign(ws, d, t_end)
    if said:
        assert all(v > 0 for v in exact) or all(v < 0 for v in exact)
    margin = 2 * BERNSTEIN_MARGIN * scale
    if SCALE_RANGE[0] < scale < SCALE_RANGE[1] and (all(v > margin for v in exact) or all(v < -margin for v in exact)):
        assert said


def test_first_inside_exact_is_vectorised_rowwise():
    coef = np.vstack([_poly_from_roots([1.0, 3.0], -1.0), _poly_from_roots([2.0, 2.0], -1.0),
                      np.array([[-2.0, 1.0, 0, 0, 0]])])
    got = first_inside_exact(coef, np.array([10.0, 10.0, 1.0]))
    assert got[0] == pytest.approx(1.0) and np.isinf(got[1]) and np.isinf(got[2])


@settings(derandomize=True, max_examples=60, deadline=None)
@given(st.lists(st.floats(-5, 5, allow_nan=False), min_size=16, max_size=16), st.floats(0, 4))
def test_incircle_polynomial_matches_direct_evaluation(vals, t):
    v = np.array(vals).reshape(8, 2)
    p, vel = v[:4], v[4:]
    coef = incircle_polynomial(p[[0]], vel[[0]], p[[1]], vel[[1]], p[[2]], vel[[2]], p[[3]], vel[[3]])
    at = p + vel * t
    direct = incircle(at[0], at[1], at[2], at[3])
    poly = np.polynomial.polynomial.polyval(t, coef[0])
    scale = (1 + np.abs(at).max()) ** 4
    assert poly == pytest.approx(float(direct), abs=1e-9 * scale)


# --- Algorithm 1 on a hand-built strip ----------------------------------------------------------------------
# Bottom row B_k = (2k, 0), k = 0..4 (nodes 0-4); top row T_k = (2k + 1, 2), k = 0..3 (nodes 5-8). The strip
# triangles, in channel order, are (B0 B1 T0), (B1 T1 T0), (B1 B2 T1), (B2 T2 T1), (B2 B3 T2), (B3 T3 T2), (B3
# B4 T3). Each "upright" triangle (B_k B_k+1 T_k) has circumcentre (2k + 1, 0.75) and radius 1.25. Q (node 9)
# at (3, -3) lies across B1 B2 from channel triangle 2; Q2 (node 10) at (7, -3) lies across B3 B4 from channel
# triangle 6. Q moving up at 1 m/s enters triangle 2's circle at y = -0.5, t = 2.5 s; Q2 at 2.5 m/s enters
# triangle 6's at t = 1.0 s. Each moves on a vertical line 1 m from the centres (y = 1.25, radius 1.25) of the
# two inverted triangles beside its own, across whose edges it does not lie: it enters their circles at y = 0.5
# (Q at 3.5 s, Q2 at 1.4 s), which Algorithm 1 does not test and the all-nodes mode does.
STRIP_IDS = [(0, 1, 5), (1, 6, 5), (1, 2, 6), (2, 7, 6), (2, 3, 7), (3, 8, 7), (3, 4, 8)]


def _strip(q_speed=1.0, q2_speed=2.5):
    pts = np.array([(2.0 * k, 0.0) for k in range(5)] + [(2.0 * k + 1, 2.0) for k in range(4)]
                   + [(3.0, -3.0), (7.0, -3.0)])
    mesh = Mesh(pts, np.zeros(len(pts)))
    channel = np.array([mesh.find_triangle(ids) for ids in STRIP_IDS])
    assert np.all(channel >= 0)
    assert 9 in mesh.opposite[channel[2]] and 10 in mesh.opposite[channel[6]]
    vel = np.zeros_like(pts)
    vel[9] = (0.0, q_speed)
    vel[10] = (0.0, q2_speed)
    return mesh, channel, vel


@pytest.mark.parametrize("mode", ["exact", "sampled"])
def test_first_triangle_in_channel_order_wins_over_earlier_event(mode):
    mesh, channel, vel = _strip()
    etas = np.arange(7) * 2.0  # windows long enough for both events
    ev = predict_event(mesh, channel, etas, vel, mode, 0.1)
    assert ev.index == 2 and ev.triangle == channel[2] and ev.vertex == 9
    assert 2.5 - 1e-9 <= ev.time <= 2.5 + (1e-9 if mode == "exact" else 0.1)


@pytest.mark.parametrize("mode", ["exact", "sampled"])
def test_window_closing_before_event_passes_to_later_triangle(mode):
    mesh, channel, vel = _strip()
    etas = np.arange(7) * 1.0  # triangle 2 is reached at 2 s, before its 2.5 s event
    ev = predict_event(mesh, channel, etas, vel, mode, 0.1)
    assert ev.index == 6 and ev.vertex == 10
    assert 1.0 - 1e-9 <= ev.time <= 1.0 + (1e-9 if mode == "exact" else 0.1)


@pytest.mark.parametrize("mode", ["exact", "sampled"])
def test_ego_triangle_is_skipped(mode):
    mesh, channel, vel = _strip(q2_speed=0.0)
    sub = channel[2:]  # the ego starts in the triangle that Q enters
    assert predict_event(mesh, sub, np.arange(5) * 2.0, vel, mode, 0.1) is None
    # The same triangle later in the channel does see the event.
    assert predict_event(mesh, channel[1:], np.arange(6) * 3.0, vel, mode, 0.1).index == 1
    # With Q2 moving, the event found is Q2's, in the triangle at position 4 of the shortened channel.
    mesh, channel, vel = _strip()
    ev = predict_event(mesh, channel[2:], np.arange(5) * 2.0, vel, mode, 0.1)
    assert ev.index == 4 and ev.vertex == 10


def test_no_motion_no_event():
    mesh, channel, vel = _strip(0.0, 0.0)
    assert predict_event(mesh, channel, np.arange(7) * 5.0, vel, "exact") is None
    assert predict_event(mesh, channel[:1], np.zeros(1), vel, "exact") is None


def test_first_inside_exact_refuses_degrees_above_four():
    with pytest.raises(ValueError, match="degree 4"):
        first_inside_exact(np.array([[-1.0, 0, 0, 0, 0, 0, 1.0]]), np.array([5.0]))


@settings(derandomize=True, max_examples=300, deadline=None)
@given(st.lists(st.one_of(st.floats(-1e3, 1e3, allow_nan=False), st.sampled_from([0.0, 1e-30, -1e-30])),
                min_size=5, max_size=5),
       st.one_of(st.floats(0, 20), st.sampled_from([0.0, 1.0])))
def test_scalar_certificate_entry_gives_the_array_kernels_time(coef, t_end):
    # The kinetic update's bound test on five scalars must never settle a polynomial the array kernel would root.
    from topochannel.certificates import _first_inside, _first_inside_of, workspace

    c = np.array(coef)
    want = _first_inside(c.copy(), t_end, workspace())
    got = _first_inside_of(*coef, t_end, np.empty(5), workspace())
    assert got == want or (np.isinf(got) and np.isinf(want))


def test_bernstein_bound_settles_a_polynomial_the_crude_bound_cannot():
    # p(t) = -1 + 2t - 2t^2 = -(1/2 + 2 (t - 1/2)^2) <= -1/2 on [0, 1]. The crude bound, c0 plus the positive
    # terms at t = 1, is -1 + 2 = 1: no verdict. Its Bernstein coefficients on [0, 1] are -1, -1/2, -1/3, -1/2, -1.
    from topochannel.certificates import _first_positive, _settled, workspace

    assert _settled(-1.0, 2.0, -2.0, 0.0, 0.0, 1.0)
    assert _first_positive(np.array([-1.0, 2.0, -2.0, 0.0, 0.0]), 1.0, workspace()) == np.inf
    # On [0, 2] the same polynomial stays negative but its coefficients no longer show it (b_1 = -1 + 1 = 0).
    assert not _settled(-1.0, 2.0, -2.0, 0.0, 0.0, 2.0)
    # A polynomial that does turn positive is never settled: -(t - 1)^2 + 1e-6 has roots near 0.999 and 1.001.
    assert not _settled(-1.0 + 1e-6, 2.0, -1.0, 0.0, 0.0, 2.0)


@settings(derandomize=True, max_examples=400, deadline=None)
@given(st.lists(st.floats(-3, 3, allow_nan=False), min_size=4, max_size=4), st.floats(-1e3, 1e3, allow_nan=False),
       st.sampled_from([0.0, 1e-12, 1e-9, 1e-6, 1e-3, 1.0]), st.floats(0.01, 20))
def test_settled_polynomials_have_no_positive_time(factor, lead, gap, t_end):
    # Near-tangent quartics: lead * (q(t)^2 + gap) with q quadratic, negated, so they come within ``gap`` of zero.
    # Wherever _settled says "never positive", the root finding without it must say inf too (the kinetic update
    # skips it there, so the two must agree for the meshes to stay the same), and the polynomial is negative on a
    # fine grid.
    from topochannel.certificates import _first_positive, _settled, workspace

    q = np.polynomial.polynomial.Polynomial(factor[:3])
    p = -(q * q + gap) * abs(lead) + np.polynomial.polynomial.Polynomial([0.0, factor[3] * 1e-3])
    coef = np.pad(p.coef, (0, 5 - len(p.coef)))
    if _settled(*coef, t_end):
        assert _first_positive(coef.copy(), t_end, workspace()) == np.inf
        assert np.all(np.polynomial.polynomial.polyval(np.linspace(0, t_end, 2001), coef) < 0)


def test_a_polynomial_sure_to_end_positive_by_hand():
    # p(t) = -1 + t: positive at 2 by 1, far above the margin of |c0| + |c1| 2 = 3; zero at 1, so no verdict there.
    from topochannel.certificates import _ends_positive, _first_positive, workspace

    assert _ends_positive(-1.0, 1.0, 0.0, 0.0, 0.0, 2.0)
    assert _first_positive(np.array([-1.0, 1.0, 0.0, 0.0, 0.0]), 2.0, workspace()) == 1.0
    assert not _ends_positive(-1.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    assert not _ends_positive(-1.0, 1.0, 0.0, 0.0, 0.0, 0.0)  # no window
    # -(t - 1)^2 + 1e-6 turns positive near 0.999 and back near 1.001: negative at 2, so not sure either.
    assert not _ends_positive(-1.0 + 1e-6, 2.0, -1.0, 0.0, 0.0, 2.0)


@settings(derandomize=True, max_examples=400, deadline=None)
@given(st.lists(st.floats(-3, 3, allow_nan=False), min_size=4, max_size=4), st.floats(-1e3, 1e3, allow_nan=False),
       st.sampled_from([-1e-6, -1e-9, -1e-12, 0.0, 1e-12, 1e-6]), st.floats(0.01, 20))
def test_polynomials_sure_to_end_positive_have_a_root_in_the_window(factor, lead, end, t_end):
    # Quartics that end within ``end`` of zero at t_end: wherever _ends_positive says "positive at the end", the
    # root finding finds a first positive time in the window (the kinetic update counts such a certificate as due
    # without seeking its root, so the two must agree for max_due to stay a count of roots).
    from topochannel.certificates import _ends_positive, _first_positive, workspace

    poly = np.polynomial.polynomial.Polynomial
    q = poly(factor[:3]) * poly([-t_end, 1.0])  # zero at t_end
    p = q * poly([lead * 1e-3, factor[3]]) + poly([end * abs(lead)])
    coef = np.pad(p.coef, (0, 5 - len(p.coef)))[:5]
    if _ends_positive(*coef, t_end):
        assert np.polynomial.polynomial.polyval(t_end, coef) > 0
        assert _first_positive(coef.copy(), t_end, workspace()) <= t_end


def test_bernstein_bound_gives_no_verdict_where_the_powers_of_the_window_are_subnormal():
    # On a window of 1e-80 s, t^4 is subnormal and too coarse for the margin: this polynomial turns positive just
    # before the window ends (p(T) is about +1e-256), and only the root finding may say so.
    from topochannel.certificates import _first_positive, _settled, workspace

    t_end, u = 1e-80, 1e-250
    coef = np.array([-u, 2 * u * 1e80, -2 * u * 1e160, 0.0, (1 + 1e-6) * u * 1e160 * 1e160])
    assert not _settled(*coef, t_end)
    got = first_inside_exact(coef[None], np.array([t_end]))[0]
    assert np.isfinite(got) and got == _first_positive(coef.copy(), t_end, workspace())


# --- nearly co-circular quads of still nodes ----------------------------------------------------------------
# Two rows of still boundary nodes, 10 m apart, whose x positions agree but for the last bits (as the built-in
# road's rows come out of np.linspace): the rectangle is nearly co-circular. The exact in-circle value of the quad
# is -1.9e-14 (outside: the mesh is Delaunay), its float constant term +1.9e-14.
ROWS = np.array([[3.3793103448275863, 0.0], [3.9770114942528734, 0.0], [3.379310344827587, 10.0],
                 [3.977011494252878, 10.0]])


def _quad_channel(pts):
    """The mesh of four nodes and a channel of its two triangles: first the one with node 3 (the ego's, skipped),
    then the other, tested against the node across their shared edge."""
    mesh = Mesh(pts, np.zeros(len(pts)))
    far = int(np.flatnonzero((mesh.simplices == 3).any(axis=1))[0])  # a triangle with node 3
    other = int(mesh.neighbors[far][mesh.neighbors[far] >= 0][0])
    return mesh, np.array([far, other])


def test_a_still_quad_that_rounding_puts_inside_is_no_event():
    mesh, channel = _quad_channel(ROWS)
    tri = mesh.simplices[channel[1]]
    d = int(np.setdiff1d(mesh.simplices[channel[0]], tri)[0])
    a, b, c = (mesh.points[i] for i in tri)
    assert d == 3 and sorted(tri.tolist()) == [0, 1, 2]  # the diagonal 1-2: node 3 outside the circle of 0, 1, 2
    assert exact_incircle(a, b, c, mesh.points[d]) < 0  # Delaunay, exactly
    zero = np.zeros((1, 2))
    coef = incircle_polynomial(a[None], zero, b[None], zero, c[None], zero, mesh.points[d][None], zero)
    assert coef[0, 0] > 0 and not coef[0, 1:].any()  # rounding says inside, for ever
    vel = np.zeros_like(mesh.points)
    for mode in ("exact", "sampled"):
        assert predict_event(mesh, channel, np.array([0.0, 5.0]), vel, mode, 0.1) is None
        assert np.isinf(triangle_event_time(mesh, channel[1], 5.0, vel, mode))
    assert np.isinf(quad_event_times(mesh, tri[None], np.array([d]), np.array([5.0]), vel, mesh_quads=True)[0])


@pytest.mark.parametrize("outward, due", [(1.0, False), (-1.0, True)])
def test_a_nearly_cocircular_quad_moving_in_flips_at_once_and_moving_out_never(outward, due):
    """Node 3 of the rounded rectangle moves away from the circle of the other three (no event) or into it (an
    event at once: its exact in-circle value, -1.9e-14, is gone in femtoseconds)."""
    mesh, channel = _quad_channel(ROWS)
    vel = np.zeros_like(mesh.points)
    vel[3] = (0.0, 0.5 * outward)  # up, out of the circle through nodes 0-2; down, into it
    ev = predict_event(mesh, channel, np.array([0.0, 5.0]), vel, "exact")
    if due:
        assert ev is not None and ev.vertex == 3 and 0.0 <= ev.time <= 1e-9
    else:
        assert ev is None


def _walk(mesh: Mesh, rng, steps: int) -> np.ndarray:
    """A channel: a walk of up to ``steps`` steps through neighbouring triangles, from a random one."""
    walk = [int(rng.integers(mesh.n_triangles))]
    for _ in range(steps):
        nb = mesh.neighbors[walk[-1]]
        nb = nb[(nb >= 0) & ~np.isin(nb, walk)]
        if not len(nb):
            break
        walk.append(int(rng.choice(nb)))
    return np.array(walk)


@settings(derandomize=True, max_examples=150, deadline=None)
@given(st.integers(2, 12), st.floats(0.2, 2.0), st.floats(2.0, 20.0), st.floats(-1e3, 1e3),
       st.lists(st.integers(-3, 3), min_size=24, max_size=24), st.integers(0, 2**31 - 1))
def test_a_mesh_of_still_nodes_has_no_event_on_any_channel(n, spacing, width, offset, ulps, seed):
    """Two rows of still nodes whose x positions agree but for a few units in the last place (every quad across
    the rows nearly or exactly co-circular), plus scattered still nodes: nothing moves, so no channel through the
    mesh sees an event, in either mode."""
    x = offset + spacing * np.arange(n)
    rows = np.vstack([np.column_stack([x, np.zeros(n)]), np.column_stack([x, np.full(n, width)])])
    for i, k in enumerate(ulps[: 2 * n]):
        for _ in range(abs(k)):
            rows[i, 0] = np.nextafter(rows[i, 0], math.copysign(math.inf, k))
    rng = np.random.default_rng(seed)
    inner = np.column_stack([rng.uniform(x[0], x[-1], 3), rng.uniform(0.5, width - 0.5, 3)])
    mesh = Mesh(np.vstack([rows, inner]), np.zeros(2 * n + 3))
    walk = _walk(mesh, rng, 12)
    vel = np.zeros_like(mesh.points)
    for mode in ("exact", "sampled"):
        assert predict_event(mesh, walk, np.linspace(0.0, 8.0, len(walk)), vel, mode, 0.5) is None


# --- the all-nodes mode: every node against each channel triangle's circle -----------------------------------
# The strip with Q and Q2 still and a ceiling row C_k = (2k, 5), k = 0..4 (nodes 11-15), above its top row, and F
# (node 16) far above at (4.6, 20) coming straight down at 5 m/s. F is no channel triangle's opposite vertex: the
# ceiling row stands between. Its line x = 4.6 meets two channel circles: triangle 3's (B2 T2 T1), centre (4, 1.25)
# and radius 1.25, which F enters at y = 1.25 + sqrt(1.25^2 - 0.6^2), and triangle 4's (centre (5, 0.75)) lower down.
F_ENTERS_3 = (20.0 - (1.25 + math.sqrt(1.25 ** 2 - 0.6 ** 2))) / 5.0


def _strip_with_a_far_node(f_speed=5.0):
    pts = np.array([(2.0 * k, 0.0) for k in range(5)] + [(2.0 * k + 1, 2.0) for k in range(4)]
                   + [(3.0, -3.0), (7.0, -3.0)] + [(2.0 * k, 5.0) for k in range(5)] + [(4.6, 20.0)])
    mesh = Mesh(pts, np.zeros(len(pts)))
    channel = np.array([mesh.find_triangle(ids) for ids in STRIP_IDS])
    assert np.all(channel >= 0)
    assert not np.isin(16, mesh.opposite[channel]).any()  # precondition: F is no channel triangle's neighbour
    vel = np.zeros_like(pts)
    vel[16] = (0.0, -f_speed)
    return mesh, channel, vel


def test_all_nodes_mode_sees_a_far_node_that_algorithm_1_cannot():
    mesh, channel, vel = _strip_with_a_far_node()
    etas = np.full(len(channel), 10.0)
    assert predict_event(mesh, channel, etas, vel, "exact") is None
    assert predict_event(mesh, channel, etas, vel, "sampled", 0.1) is None
    ev = predict_event(mesh, channel, etas, vel, "all-nodes")
    assert 3.5 < F_ENTERS_3 < 3.6
    assert ev.index == 3 and ev.triangle == channel[3] and ev.vertex == 16
    assert ev.time == pytest.approx(F_ENTERS_3, abs=1e-9)
    # A window that closes before F arrives hides it; a slower F arrives after every window.
    assert predict_event(mesh, channel, np.full(len(channel), 3.5), vel, "all-nodes") is None
    mesh, channel, vel = _strip_with_a_far_node(f_speed=1.0)
    assert predict_event(mesh, channel, etas, vel, "all-nodes") is None


@pytest.mark.parametrize("etas, want", [(np.arange(7) * 2.0, (2, 9, 2.5)), (np.arange(7) * 1.0, (5, 10, 1.4)),
                                        (np.r_[0.0, 1.3, 2.0, 3.0, 3.0, 1.3, 1.3], (6, 10, 1.0))])
def test_all_nodes_mode_tests_the_nodes_beside_the_opposite_vertices(etas, want):
    """Q enters triangle 2's circle at 2.5 s, before triangles 1 and 3's at 3.5 s; with windows of 1 s a
    triangle, Q2 enters triangle 5's at 1.4 s (not its neighbour: Algorithm 1 gives triangle 6 at 1.0 s), and with
    triangle 5's window closing at 1.3 s the event is Algorithm 1's."""
    mesh, channel, vel = _strip()
    ev = predict_event(mesh, channel, etas, vel, "all-nodes")
    assert (ev.index, ev.vertex) == want[:2] and ev.time == pytest.approx(want[2], abs=1e-9)
    assert predict_event(mesh, channel[2:], np.arange(5) * 2.0, _strip(q2_speed=0.0)[2], "all-nodes") is None


def _every_quad_event(mesh: Mesh, channel: np.ndarray, etas: np.ndarray, v: np.ndarray):
    """The all-nodes event found by testing every (channel triangle, node) quad with the vectorised exact mode:
    (index, node, time) of the first triangle in channel order with an entry, the lowest node of the earliest."""
    for i in range(1, len(channel)):
        tri = mesh.simplices[channel[i]]
        others = np.setdiff1d(np.arange(len(mesh.points)), tri)
        times = quad_event_times(mesh, np.tile(tri, (len(others), 1)), others, np.full(len(others), etas[i]), v,
                                 "exact", mesh_quads=True)
        if np.isfinite(times).any():
            return i, int(others[np.argmin(times)]), float(times.min())
    return None


@settings(derandomize=True, max_examples=120, deadline=None)
@given(st.integers(6, 30), st.floats(0.0, 3.0), st.integers(0, 2**31 - 1))
def test_all_nodes_event_is_when_a_channel_triangle_stops_being_delaunay(n, speed, seed):
    """Random nodes, some still, and a channel through their mesh: before the all-nodes event no node is inside the
    circle of any channel triangle up to its window's end (sampled finely, the ego's own triangle aside), just
    after it the event's node is inside its triangle's; and Algorithm 1's event comes no sooner in channel order."""
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0.0, 20.0, (n, 2))
    vel = rng.normal(0.0, 1.0, (n, 2)) * speed * (rng.uniform(size=(n, 1)) < 0.6)  # some nodes still
    mesh = Mesh(pts, np.zeros(n))
    channel = _walk(mesh, rng, 10)
    etas = np.sort(rng.uniform(0.0, 4.0, len(channel)))
    p, v = mesh.points, np.zeros_like(mesh.points)
    v[:n] = vel  # the corner nodes stay
    ev = predict_event(mesh, channel, etas, v, "all-nodes")
    # Every (triangle, node) quad without the kernel's pruning by distance gives the same event, to the bit (on
    # inputs this well conditioned; where the float in-circle value is noise, a quad far off may come out
    # inside that never enters, and the pruning passes it by).
    assert _every_quad_event(mesh, channel, etas, v) == (None if ev is None else (ev.index, ev.vertex, ev.time))
    last = len(channel) if ev is None else ev.index + 1
    for i in range(1, last):
        tri = mesh.simplices[channel[i]]
        others = np.setdiff1d(np.arange(len(p)), tri)
        end = etas[i] if ev is None or i < ev.index else ev.time
        for t in np.linspace(0.0, end, 41)[:-1] if i == last - 1 and ev is not None else np.linspace(0.0, end, 41):
            at = p + v * t
            a, b, c = at[tri]
            scale = np.abs(at - a).max() ** 4 + 1e-300
            assert np.all(incircle(a, b, c, at[others]) <= 1e-9 * scale)
    if ev is not None:
        tri = mesh.simplices[ev.triangle]
        at = p + v * (ev.time + 1e-7 * max(ev.time, 1.0))
        assert incircle(*at[tri], at[ev.vertex]) > 0
        alg1 = predict_event(mesh, channel, etas, v, "exact")
        assert alg1 is None or alg1.index > ev.index or (alg1.index == ev.index and alg1.time >= ev.time - 1e-12)


def test_all_nodes_mode_of_one_triangle_and_the_modes_each_function_takes():
    mesh, channel, vel = _strip_with_a_far_node()
    assert triangle_event_time(mesh, int(channel[3]), 10.0, vel, "exact") == np.inf
    assert triangle_event_time(mesh, int(channel[3]), 10.0, vel, "all-nodes") == pytest.approx(F_ENTERS_3, abs=1e-9)
    tri, opp = mesh.simplices[channel[3]][None], np.array([16])
    with pytest.raises(InvalidConfigError, match="'exact', 'sampled'"):
        quad_event_times(mesh, tri, opp, np.array([10.0]), vel, "all-nodes")  # given quads: no nodes to choose
    assert quad_event_times(mesh, tri, opp, np.array([10.0]), vel, "exact")[0] == pytest.approx(F_ENTERS_3)
    with pytest.raises(InvalidConfigError, match="linear velocities"):
        predict_event(mesh, channel, np.full(7, 10.0), None, "all-nodes")
    with pytest.raises(InvalidConfigError, match="'exact', 'sampled', 'all-nodes'"):
        predict_event(mesh, channel, np.full(7, 10.0), vel, "kinetic")


@settings(derandomize=True, max_examples=80, deadline=None)
@given(st.integers(3, 60), st.sampled_from([1e-3, 1.0, 1e3]), st.floats(-1e6, 1e6), st.floats(0.0, 1.0),
       st.integers(0, 2**31 - 1))
def test_all_nodes_pruning_by_cells_drops_no_node_that_enters(n, scale, offset, still_share, seed):
    """The kernel looks only at the grid cells that a node entering a triangle's circle can start in: at these
    scales and offsets, and whatever share of the nodes is still, it finds the event that testing every (triangle,
    node) quad finds, to the bit. (Far more ill-conditioned inputs, a node 280 km off at 3.5 km/s against a 1 m
    triangle, can give a quad whose float in-circle value is noise and comes out inside; the pruning then passes
    by an entry that exact arithmetic shows never happens.)"""
    rng = np.random.default_rng(seed)
    pts = offset + scale * rng.uniform(0.0, 20.0, (n, 2))
    vel = scale * rng.normal(0.0, 1.0, (n, 2)) * (rng.uniform(size=(n, 1)) >= still_share)
    mesh = Mesh(pts, np.zeros(n))
    v = np.zeros_like(mesh.points)
    v[:n] = vel
    channel = _walk(mesh, rng, 12)
    etas = np.sort(rng.uniform(0.0, 6.0, len(channel)))
    ev = predict_event(mesh, channel, etas, v, "all-nodes")
    assert _every_quad_event(mesh, channel, etas, v) == (None if ev is None else (ev.index, ev.vertex, ev.time))


@pytest.mark.parametrize("axis", [0, 1])
def test_all_nodes_cells_allow_for_rounding_far_from_the_origin(axis):
    """A unit triangle near x = 2^30 slides left at 1 m/s onto a still node; the bound of the x the node can start
    at rounds up one unit in the last place (1.2e-7 m there) past it, and the four far still nodes put the still
    nodes' cell boundary between the two. The node is the triangle's opposite vertex, so the exact mode sees the
    entry, and the all-nodes mode must too (without the bounds' allowance for rounding it passes the cell by). The
    same along y, with the nodes' coordinates swapped."""
    lo, hi = 1073733823.6277206, 1073749823.6277208  # the boundary of the grid's two columns at (lo + hi) / 2
    pts = np.array([[1073741828.7055933, 0.0], [1073741827.7055922, 1.0000086203463197],
                    [1073741827.705584, -0.9999953598760869], [1073741823.6277206, 6.630221923082811e-06],
                    [lo, 3000.0], [lo, -3000.0], [hi, 3000.0], [hi, -3000.0]])
    v = np.zeros_like(pts)
    v[:3, 0] = -1.0
    if axis == 1:
        pts, v = pts[:, ::-1].copy(), v[:, ::-1].copy()
    mesh = Mesh(pts, np.zeros(len(pts)))
    abc = mesh.find_triangle([0, 1, 2])
    channel = np.array([next(i for i in range(mesh.n_triangles) if i != abc), abc])
    etas = np.array([0.0, 3.077868815244374])
    want = predict_event(mesh, channel, etas, v, "exact")
    assert want is not None and want.vertex == 3
    assert predict_event(mesh, channel, etas, v, "all-nodes") == want


def test_all_nodes_cells_of_spans_whose_product_underflows():
    """Two moving nodes 0.4 m apart in x and 5e-324 m in y: their grid's cell side (the root of the spans' product)
    rounds to 0, which once divided by zero; the cells then lie along the longer span, and the event is still
    every quad's."""
    pts = np.array([[0.0, -1.0], [4.0, -1.0], [4.0, 3.0], [0.0, 3.0], [1.0, 1.0], [3.0, 1.5], [2.0, 0.0],
                    [2.4, 5e-324]])
    mesh = Mesh(pts, np.zeros(len(pts)))
    v = np.zeros_like(mesh.points)
    v[6:8] = [1.0, 0.0]
    channel, etas = np.array([0, 5]), np.array([0.0, 1.0])
    ev = predict_event(mesh, channel, etas, v, "all-nodes")
    assert _every_quad_event(mesh, channel, etas, v) == (None if ev is None else (ev.index, ev.vertex, ev.time))


def test_circle_reach_bounds_a_slivers_circle_despite_the_cancelling_area():
    """A sliver (sides 0.2-0.8 m, circumradius 7.9e7 m) moving rigidly: its doubled area cancels to far below its
    terms, and the bound must still hold twice the circumradius, computed in rationals."""
    a, b, c = (-0.11995032960797607, 0.01507195655566987), (0.09464830081397856, 0.11501897994728234), \
        (-0.6593405416487389, -0.23614327854625447)
    v = (-0.08596968216115954, -0.12711021803293673)
    reach = _circle_reach(*a, *v, *b, *v, *c, *v, 3.7135207343949794)
    (ax, ay), (bx, by), (cx, cy) = ((Fraction(x), Fraction(y)) for x, y in (a, b, c))
    area2 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    sides2 = [(bx - ax) ** 2 + (by - ay) ** 2, (cx - ax) ** 2 + (cy - ay) ** 2, (cx - bx) ** 2 + (cy - by) ** 2]
    diameter = math.sqrt(sides2[0] * sides2[1] * sides2[2] / area2 ** 2)  # 2R = abc / (doubled area)
    assert 1.5e8 < diameter <= reach < diameter * (1 + 1e-5)


def test_an_event_mode_without_the_motion_it_needs_or_unknown_is_refused_by_name():
    """The sampled mode without velocities or positions once sampled NaN positions and said the determinant
    overflows; one triangle's event time once came out inf for a mode that is none, where the triangle has no
    opposite vertex."""
    mesh, channel, vel = _strip()
    for k in (7, 1):  # a channel of one triangle too, whose event is None in every mode
        with pytest.raises(InvalidConfigError, match="sampled event mode needs linear velocities or positions_at"):
            predict_event(mesh, channel[:k], np.full(k, 3.0), None, "sampled")
    one = Mesh(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), np.zeros(3))
    assert one.n_triangles == 1 and (one.opposite[0] < 0).all()  # no vertex opposite it
    assert triangle_event_time(one, 0, 1.0, np.zeros_like(one.points), "exact") == np.inf
    with pytest.raises(InvalidConfigError, match="'exact', 'sampled', 'all-nodes'"):
        triangle_event_time(one, 0, 1.0, np.zeros_like(one.points), "kinetic")


def test_event_arrays_of_the_wrong_shapes_are_refused():
    mesh, channel, vel = _strip()
    with pytest.raises(InvalidConfigError, match="velocities must be one per mesh node"):
        predict_event(mesh, channel, np.full(7, 3.0), vel[:5], "all-nodes")  # was read past its end
    with pytest.raises(InvalidConfigError, match="etas must hold one time per channel triangle"):
        predict_event(mesh, channel, np.zeros(1), vel, "exact")


def _small_mesh():
    pts = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0], [2.0, 1.0]])
    return Mesh(pts, np.zeros(len(pts)))


def test_channel_quads_refuses_triangles_out_of_range():
    # Was: a segfault (the compiled rows of the opposite vertices read past the mesh's triangles).
    mesh = _small_mesh()
    with pytest.raises(InvalidConfigError, match=r"triangles must be ids of the 4 mesh triangles, in \[0, 4\), got "
                                                 r"0\.\.99"):
        channel_quads(mesh, np.array([0, 99]))
    with pytest.raises(InvalidConfigError, match="triangles must be integer ids of the 4 mesh triangles"):
        channel_quads(mesh, np.array([0.0, 1.5]))
    idx, vertex = channel_quads(mesh, [0, 1])
    assert len(idx) == len(vertex) > 0


@pytest.mark.parametrize("mode", ["exact", "sampled", "all-nodes"])
def test_predict_event_refuses_triangles_out_of_range(mode):
    # Was: an IndexError for 99, and for -1 (the last triangle read) None, or an event of another triangle.
    mesh = _small_mesh()
    vel = np.ones_like(mesh.points)
    for bad, shown in ((99, "0..99"), (-1, "-1..0")):
        with pytest.raises(InvalidConfigError, match=rf"triangles must be ids of the 4 mesh triangles, in \[0, 4\), "
                                                     rf"got {shown}"):
            predict_event(mesh, np.array([0, bad]), np.array([0.0, 1.0]), vel, mode)
    with pytest.raises(InvalidConfigError, match=r"triangles must be a \(K,\) array"):
        predict_event(mesh, np.array([[0, 1]]), np.array([[0.0, 1.0]]), vel, mode)


@pytest.mark.parametrize("mode", ["exact", "sampled", "all-nodes"])
def test_triangle_event_time_refuses_a_triangle_that_is_not_one(mode):
    # Was: an IndexError for 99; for -1, the last triangle's time.
    mesh = _small_mesh()
    vel = np.ones_like(mesh.points)
    for bad in (99, -1, 1.0, "1", True):
        with pytest.raises(InvalidConfigError, match=r"triangle must be an integer id of the mesh's 4 triangles, "
                                                     r"in \[0, 4\), got"):
            triangle_event_time(mesh, bad, 1.0, vel, mode)
    with pytest.raises(InvalidConfigError, match="t_end must be a number of s, got 'soon'"):
        triangle_event_time(mesh, 0, "soon", vel, mode)
    assert triangle_event_time(mesh, np.int64(0), 1.0, vel, mode) == triangle_event_time(mesh, 0, 1.0, vel, mode)


def test_triangle_event_time_refuses_velocities_not_one_per_node():
    mesh = _small_mesh()
    inner = int(np.flatnonzero((mesh.opposite >= 0).any(axis=1))[0])
    with pytest.raises(InvalidConfigError, match="velocities must be one per mesh node"):  # was: an IndexError
        triangle_event_time(mesh, inner, 1.0, np.ones((2, 2)), "exact")


@pytest.mark.parametrize("mode", ["exact", "sampled"])
def test_quad_event_times_refuses_quads_of_other_shapes_or_nodes(mode):
    # Was: an IndexError for a short opposite, or the times of numpy's broadcast of a one-element one; node 99 was
    # read past the points.
    mesh = _small_mesh()
    vel = np.ones_like(mesh.points)
    tri = mesh.simplices[:2]
    with pytest.raises(InvalidConfigError, match=r"tri \(Q, 3\), opp \(Q,\) and t_end \(Q,\) must be of one length Q"):
        quad_event_times(mesh, tri, np.array([4]), np.ones(2), vel, mode)
    with pytest.raises(InvalidConfigError, match=r"tri \(Q, 3\), opp \(Q,\) and t_end \(Q,\) must be of one length Q"):
        quad_event_times(mesh, tri, np.array([4, 4, 4]), np.ones(2), vel, mode)
    with pytest.raises(InvalidConfigError, match=r"tri \(Q, 3\), opp \(Q,\) and t_end \(Q,\) must be of one length Q"):
        quad_event_times(mesh, tri, np.array([4, 4]), np.ones(3), vel, mode)
    with pytest.raises(InvalidConfigError, match=r"opp must be ids of the 5 mesh nodes, in \[0, 5\), got 4\.\.99"):
        quad_event_times(mesh, tri, np.array([4, 99]), np.ones(2), vel, mode)
    with pytest.raises(InvalidConfigError, match=r"tri must be ids of the 5 mesh nodes, in \[0, 5\), got -1\.\.2"):
        quad_event_times(mesh, np.array([[0, 1, -1], [0, 1, 2]]), np.array([3, 4]), np.ones(2), vel, mode)
    with pytest.raises(InvalidConfigError, match="velocities must be one per mesh node"):
        quad_event_times(mesh, tri, np.array([3, 4]), np.ones(2), vel[:3], mode)


def test_sampled_positions_of_another_shape_are_refused():
    # Was: numpy's IndexError from deep inside the sampling loop.
    mesh = _small_mesh()
    with pytest.raises(InvalidConfigError, match=r"positions_at\(0.0\) must give an \(M, 2\) array of at least 5 rows"):
        quad_event_times(mesh, mesh.simplices[:1], np.array([4]), np.ones(1), None, "sampled",
                         positions_at=lambda t: mesh.points[:3])


def test_the_certificate_functions_refuse_arrays_they_cannot_read():
    # Was: numpy's reshape and broadcast errors, and text read as numbers.
    from topochannel.certificates import first_inside_exact, incircle_polynomial
    from topochannel.errors import QueryError

    one = np.zeros(2)
    with pytest.raises(QueryError, match=r"a must be a \(2,\) or \(K, 2\) array, got shape \(3,\)"):
        incircle_polynomial(np.zeros(3), *[one] * 7)
    with pytest.raises(QueryError, match="vd must be numbers, got text"):
        incircle_polynomial(*[one] * 7, ["0", "1"])
    with pytest.raises(QueryError, match="must each be one row or K rows, got 3, 2, 1, 1, 1, 1, 1, 1"):
        incircle_polynomial(np.zeros((3, 2)), np.zeros((2, 2)), *[one] * 6)
    with pytest.raises(QueryError, match=r"coef must be \(K, n\) with n <= 5"):
        first_inside_exact(np.zeros((2, 7)), 1.0)
    with pytest.raises(QueryError, match="coef must be numbers, got text"):
        first_inside_exact([["1", "2"]], 1.0)
    with pytest.raises(QueryError, match=r"t_end must be one time or one per row \(2,\), got shape \(5,\)"):
        first_inside_exact(np.zeros((2, 3)), np.ones(5))
    # One row broadcast to every K, one end time or one per row: as before.
    polys = incircle_polynomial([[0.0, 0.0], [0.0, 0.0]], one, [4.0, 0.0], one, [0.0, 4.0], one, [8.0, 8.0],
                                [-1.0, -1.0])
    assert polys.shape == (2, 5)
    times = first_inside_exact(polys, [10.0])
    assert np.array_equal(times, first_inside_exact(polys, np.array([10.0, 10.0])))
    assert times[0] == pytest.approx(4.0)  # (8, 8) - t (1, 1) meets the circle through (0, 0), (4, 0), (0, 4) at (4, 4)
