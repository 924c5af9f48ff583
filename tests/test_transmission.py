"""Motion information transmission, equations (1) and (2), on small examples computed by hand."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from topochannel.errors import InvalidConfigError, QueryError
from topochannel.transmission import projected_velocities, transmit, transmit_mesh


def _one(p_i, p_j, v_i, alpha=1.0, beta=1.0):
    return projected_velocities(np.array([p_i], float), np.array([p_j], float), np.array([v_i], float),
                                alpha, beta)[0]


def test_equation_one_by_hand():
    # Straight ahead at distance 1: theta = 0, gain = 1/(1+1) * (pi/2) * 1 = pi/4.
    assert _one((0, 0), (1, 0), (1, 0)) == pytest.approx([math.pi / 4, 0])
    # theta = pi/4 at distance sqrt 2: gain = 1/(sqrt2 + 1) * (pi/4) * cos(pi/4).
    g = 1 / (math.sqrt(2) + 1) * (math.pi / 4) * math.cos(math.pi / 4)
    assert _one((0, 0), (1, 1), (2, 0)) == pytest.approx([2 * g, 0])
    # alpha = 3 at distance 1: 3/4 * pi/2.
    assert _one((0, 0), (1, 0), (1, 0), alpha=3.0) == pytest.approx([0.75 * math.pi / 2, 0])
    # beta = 2 at theta = pi/4: (pi/4)^2.
    g2 = 1 / (math.sqrt(2) + 1) * (math.pi / 4) ** 2 * math.cos(math.pi / 4)
    assert _one((0, 0), (1, 1), (1, 0), beta=2.0) == pytest.approx([g2, 0])


@pytest.mark.parametrize("p_j", [(0, 1), (0, -1), (-1, 0), (-1, 0.2), (-1, -3)])
def test_perpendicular_or_behind_transmits_nothing(p_j):
    # theta >= pi/2: nothing is transmitted.
    assert np.all(_one((0, 0), p_j, (1, 0)) == 0.0)


def test_zero_velocity_or_coincident_points_transmit_nothing():
    assert np.all(_one((0, 0), (1, 0), (0, 0)) == 0.0)
    assert np.all(_one((0, 0), (0, 0), (1, 0)) == 0.0)


# Four nodes: i at the origin moving (1, 0); j ahead at (1, 0); k beside at (0, 1); l behind at (-1, 0);
# n at (3, 0) moving (-2, 0) towards j. Mesh edges: i-j, i-k, i-l, j-n.
PTS = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [3.0, 0.0]])
EDGES = np.array([[0, 1], [0, 2], [0, 3], [1, 4]])


def test_largest_incoming_wins_and_sideways_gets_nothing():
    vel = np.array([[1.0, 0.0], [0, 0], [0, 0], [0, 0], [-2.0, 0.0]])
    out = transmit(PTS, vel, EDGES, alpha=1.0, beta=1.0, hops=1)
    # j hears i: pi/4 * (1, 0) (0.785 m/s), and n: 1/(2+1) * pi/2 * (-2, 0) = (-pi/3, 0) (1.047 m/s): n wins.
    assert out.velocities[1] == pytest.approx([-math.pi / 3, 0])
    assert out.source[1] == 4
    assert np.all(out.velocities[2] == 0) and out.source[2] == 2  # theta = pi/2
    assert np.all(out.velocities[3] == 0) and out.source[3] == 3  # behind
    # Senders keep their own velocities (nothing moves ahead of them towards them fast enough).
    assert out.velocities[0] == pytest.approx([1, 0]) and out.velocities[4] == pytest.approx([-2, 0])
    assert out.received.tolist() == [False, True, False, False, False]


def test_node_already_faster_keeps_its_velocity():
    vel = np.array([[1.0, 0.0], [0.0, 1.1], [0, 0], [0, 0], [-2.0, 0.0]])
    out = transmit(PTS, vel, EDGES, alpha=1.0, beta=1.0, hops=1)
    assert out.velocities[1] == pytest.approx([0.0, 1.1])  # 1.1 > pi/3
    assert out.source[1] == 1
    vel[1] = (0.0, 1.0)  # 1.0 < pi/3: takes n's
    assert transmit(PTS, vel, EDGES, 1.0, 1.0, 1).velocities[1] == pytest.approx([-math.pi / 3, 0])


def test_hops_propagate_further():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    edges = np.array([[0, 1], [1, 2]])
    vel = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    one = transmit(pts, vel, edges, 1.0, 1.0, hops=1)
    assert one.velocities[1] == pytest.approx([math.pi / 4, 0])
    assert np.all(one.velocities[2] == 0)
    two = transmit(pts, vel, edges, 1.0, 1.0, hops=2)
    assert two.velocities[1] == pytest.approx([math.pi / 4, 0])
    assert two.velocities[2] == pytest.approx([(math.pi / 4) ** 2, 0])
    assert two.source.tolist() == [0, 0, 0]  # node 2 carries node 0's motion
    zero = transmit(pts, vel, edges, 1.0, 1.0, hops=0)
    assert np.array_equal(zero.velocities, vel)


def test_alpha_and_beta_change_the_gain():
    pts = np.array([[0.0, 0.0], [1.0, 1.0]])
    edges = np.array([[0, 1]])
    vel = np.array([[1.0, 0.0], [0.0, 0.0]])
    base = transmit(pts, vel, edges, 1.0, 1.0).velocities[1, 0]
    far = transmit(pts, vel, edges, 3.0, 1.0).velocities[1, 0]
    sharp = transmit(pts, vel, edges, 1.0, 2.0).velocities[1, 0]
    d = math.sqrt(2)
    assert base == pytest.approx(1 / (d + 1) * (math.pi / 4) * math.cos(math.pi / 4))
    assert far == pytest.approx(3 / (d + 3) * (math.pi / 4) * math.cos(math.pi / 4))
    assert sharp == pytest.approx(1 / (d + 1) * (math.pi / 4) ** 2 * math.cos(math.pi / 4))
    assert far > base > sharp  # larger alpha reaches further; larger beta narrows the cone (pi/4 < 1)


def test_can_receive_mask():
    vel = np.array([[1.0, 0.0], [0, 0], [0, 0], [0, 0], [-2.0, 0.0]])
    mask = np.array([True, False, True, True, True])
    out = transmit(PTS, vel, EDGES, 1.0, 1.0, hops=1, can_receive=mask)
    assert np.all(out.velocities[1] == 0)


def _transmit_by_sorting(points, velocities, edges, alpha, beta, hops, receive):
    """Equation (2) written with a sort: each receiver's entries (every pair along an edge whose sender moves and
    whose receiver may receive) ordered by speed and then by sender id, the last taken (on a tie, the higher
    sender's). The oracle for the compiled selection: velocities and sources."""
    vel = np.array(velocities, dtype=float)
    source = np.arange(len(vel))
    senders = np.concatenate([edges[:, 0], edges[:, 1]])
    receivers = np.concatenate([edges[:, 1], edges[:, 0]])
    for _ in range(hops):
        moving = np.any(vel[senders] != 0, axis=1) & receive[receivers]
        s, r = senders[moving], receivers[moving]
        if len(s) == 0:
            break
        vp = projected_velocities(points[s], points[r], vel[s], alpha, beta)
        norm = np.hypot(vp[:, 0], vp[:, 1])
        order = np.lexsort((s, norm, r))
        cand = order[np.flatnonzero(np.append(r[order][1:] != r[order][:-1], True))]
        idx = r[cand]
        take = np.hypot(vel[idx, 0], vel[idx, 1]) < norm[cand]
        new, new_src = vel.copy(), source.copy()
        new[idx[take]] = vp[cand[take]]
        new_src[idx[take]] = source[s[cand[take]]]
        vel, source = new, new_src
    return vel, source


def _grid_case(rng, n, jitter=True):
    """n nodes of a unit grid (with ``jitter``, half the time moved by 1e-3 m), half of them moving by -1, 0 or 1
    m/s per axis: on the grid, many exact ties between the speeds two senders give one receiver."""
    side = int(np.ceil(np.sqrt(n)))
    pts = np.stack(np.meshgrid(np.arange(side), np.arange(side)), axis=-1).reshape(-1, 2)[:n].astype(float)
    if jitter:
        pts += rng.normal(0, 1e-3, pts.shape) * (rng.random() < 0.5)
    return pts, rng.choice([-1.0, 0.0, 1.0], (n, 2)) * (rng.random((n, 1)) < 0.5)


@given(st.integers(0, 10_000), st.integers(4, 60), st.integers(1, 3))
@settings(derandomize=True, max_examples=60, deadline=None)
def test_selection_matches_a_sort_ties_included(seed, n, hops):
    from topochannel.mesh import Mesh

    rng = np.random.default_rng(seed)
    pts, vel = _grid_case(rng, n)
    receive = rng.random(n) < 0.8
    edges = Mesh(pts, np.zeros(n)).edges
    got = transmit(pts, vel, edges, 1.5, 0.5, hops, can_receive=receive)
    want_vel, want_src = _transmit_by_sorting(pts, vel, edges, 1.5, 0.5, hops, receive)
    assert np.array_equal(got.velocities, want_vel) and np.array_equal(got.source, want_src)


@given(st.integers(0, 10_000), st.integers(4, 60), st.integers(1, 3))
@settings(derandomize=True, max_examples=60, deadline=None)
def test_the_order_of_the_edges_and_of_their_ends_changes_nothing(seed, n, hops):
    # The grid's exact ties included (_grid_case): the edges shuffled and half of them turned round give the same
    # velocities and sources, and so do the mesh's rows (transmit_mesh).
    from topochannel.mesh import Mesh

    rng = np.random.default_rng(seed)
    pts, vel = _grid_case(rng, n, jitter=False)
    receive = rng.random(n) < 0.8
    mesh = Mesh(pts, np.zeros(n))
    want = transmit(pts, vel, mesh.edges, 1.5, 0.5, hops, can_receive=receive)
    mixed = mesh.edges[rng.permutation(len(mesh.edges))]
    turn = rng.random(len(mixed)) < 0.5
    mixed[turn] = mixed[turn][:, ::-1]
    for got in (transmit(pts, vel, mixed, 1.5, 0.5, hops, can_receive=receive),
                transmit_mesh(pts, vel, mesh.simplices, mesh.neighbors, 1.5, 0.5, hops, can_receive=receive)):
        assert np.array_equal(got.velocities, want.velocities)
        assert np.array_equal(got.source, want.source)


def test_a_tie_goes_to_the_higher_sender_by_hand():
    # Receiver 0 at the origin; senders 1 at (-1, 0) and 2 at (0, -1), each 1 m away, moving towards it at 1 m/s:
    # each transmits pi/4 m/s (test_equation_one_by_hand), exactly. Node 2 wins, in either edge order.
    pts = np.array([[0.0, 0.0], [-1.0, 0.0], [0.0, -1.0]])
    vel = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    for edges in ([[0, 1], [0, 2]], [[2, 0], [1, 0]]):
        out = transmit(pts, vel, np.array(edges), 1.0, 1.0)
        assert out.source[0] == 2 and out.velocities[0] == pytest.approx([0.0, math.pi / 4])


def test_bad_rows_or_motion_are_refused():
    # Rows of another shape or type, node or triangle ids out of range; points and velocities not alike or not
    # finite (an id past the velocities would read beyond them).
    pts, vel = np.zeros((3, 2)), np.zeros((3, 2))
    tri, hull = np.array([[0, 1, 2]]), np.array([[-1, -1, -1]])
    for simp, nbr, word in ((tri, np.array([[-1, -1]]), r"neighbors must be a \(1, 3\) array"),
                            (np.array([[0, 1, 3]]), hull, r"simplices must be ids of the 3 nodes, in \[0, 3\)"),
                            (tri, np.array([[-1, 1, -1]]), r"ids of the 1 triangles or -1, in \[-1, 1\)"),
                            (tri, np.array([[-2, -1, -1]]), r"ids of the 1 triangles or -1, in \[-1, 1\)"),
                            (tri + 0.5, hull, "simplices must be integer ids"),
                            (tri, hull * 1.0, "neighbors must be integer ids")):
        with pytest.raises(QueryError, match=word):
            transmit_mesh(pts, vel, simp, nbr, 1.0, 1.0)
    for p, v in ((pts, vel[:2]), (pts, np.zeros((3, 3))), (pts, np.array([[np.nan, 0.0], [0, 0], [0, 0]])),
                 (np.array([[0.0, np.inf], [1, 0], [0, 1]]), vel)):
        with pytest.raises(QueryError, match="points and velocities"):
            transmit_mesh(p, v, tri, hull, 1.0, 1.0)
        with pytest.raises(QueryError, match="points and velocities"):
            transmit(p, v, np.array([[0, 1], [1, 2]]), 1.0, 1.0)


@given(st.integers(0, 10_000), st.integers(3, 80))
@settings(derandomize=True, max_examples=40, deadline=None)
def test_mesh_edges_are_the_unique_half_edges(seed, n):
    from topochannel.mesh import Mesh

    pts = np.random.default_rng(seed).uniform(0, 10, (n, 2))
    mesh = Mesh(pts, np.zeros(n))
    a, b = mesh.simplices[:, [1, 2, 0]], mesh.simplices[:, [2, 0, 1]]
    key = np.minimum(a, b) * n + np.maximum(a, b)
    uniq, inv = np.unique(key, return_inverse=True)
    assert np.array_equal(mesh.edges, np.stack([uniq // n, uniq % n], axis=1))
    assert np.array_equal(mesh.triangle_edges, inv.reshape(key.shape))


def test_one_sender_broadcasts_to_many_targets():
    # p_i and v_i given once, three targets: each row is that pair's own transmission.
    targets = np.array([[1.0, 0.0], [1.0, 1.0], [-1.0, 0.0]])
    got = projected_velocities(np.array([[0.0, 0.0]]), targets, np.array([[1.0, 0.0]]), 1.0, 1.0)
    assert got.shape == (3, 2)
    for row, target in zip(got, targets):
        assert np.array_equal(row, _one((0, 0), target, (1, 0)))
    assert got[0] == pytest.approx([math.pi / 4, 0]) and np.all(got[2] == 0)


def test_projected_velocities_refuse_rows_that_are_not_pairs():
    one = np.zeros(2)
    with pytest.raises(QueryError, match=r"p_i must be a \(2,\) or \(K, 2\) array, got shape \(3,\)"):
        projected_velocities(np.zeros(3), one, one, 1.0, 1.0)
    with pytest.raises(QueryError, match="v_i must be numbers, got text"):
        projected_velocities(one, one, ["1", "0"], 1.0, 1.0)
    with pytest.raises(QueryError, match="must broadcast together, got .3, 2., .2, 2. and .1, 2. rows"):
        projected_velocities(np.zeros((3, 2)), np.ones((2, 2)), one, 1.0, 1.0)


def test_bad_edges_or_receive_mask_are_refused():
    vel = np.array([[1.0, 0.0], [0, 0], [0, 0], [0, 0], [-2.0, 0.0]])
    with pytest.raises(QueryError, match=r"edges must be ids of the 5 nodes, in \[0, 5\), got 0..5"):
        transmit(PTS, vel, np.array([[0, 5]]), 1.0, 1.0)
    with pytest.raises(QueryError, match="edges must be integer ids of the 5 nodes, got dtype float64"):
        transmit(PTS, vel, np.array([[0.0, 1.0]]), 1.0, 1.0)
    with pytest.raises(QueryError, match=r"edges must be a \(K, 2\) array"):
        transmit(PTS, vel, np.array([0, 1]), 1.0, 1.0)
    with pytest.raises(QueryError, match="points must be numbers, got text"):
        transmit(PTS.astype(str), vel, EDGES, 1.0, 1.0)
    with pytest.raises(QueryError, match="points cannot be read as numbers"):
        transmit([[0.0, 1.0], [2.0]], vel, EDGES, 1.0, 1.0)
    assert np.array_equal(transmit(PTS, vel, [], 1.0, 1.0).velocities, vel)  # no edge, nothing passed on
    with pytest.raises(QueryError, match="can_receive"):
        transmit(PTS, vel, EDGES, 1.0, 1.0, can_receive=np.ones(3, dtype=bool))
    # a negative alpha passed on reversed velocities (the share alpha / (|p| + alpha) < 0), a NaN one nothing
    for alpha, beta, hops in ((-0.3, 1.0, 1), (math.nan, 1.0, 1), (1.0, -1.0, 1), (1.0, math.inf, 1), (1.0, 1.0, 1.5),
                              (1.0, 1.0, "1")):
        with pytest.raises(InvalidConfigError, match="alpha and beta must be finite numbers >= 0|hops must be a whole"):
            transmit(PTS, vel, EDGES, alpha, beta, hops=hops)


@pytest.mark.parametrize("beta", [1.0, 2.0, 0.5, 0.0, -1.0])
def test_heading_term_is_the_power_of_the_angle_gap(beta):
    # max(pi/2 - arccos(cos), 0) ** beta against libm's pow: bit for bit for the default beta = 1, which skips
    # np.power (pow(x, 1) is x; np.power's SIMD loop moves the last bit of about 0.5% of these), and to a few ulps
    # for the others, which go through np.power.
    from topochannel.transmission import _heading

    rng = np.random.default_rng(7)
    cos = np.concatenate([rng.uniform(-1, 1, 4000), rng.uniform(-1e-9, 1e-9, 500), [-1.0, -0.0, 0.0, 1e-300, 1.0]])
    gap = np.maximum(np.pi / 2 - np.arccos(cos), 0.0)
    want = np.array([math.inf if g == 0 and beta < 0 else math.pow(float(g), beta) for g in gap])
    got = _heading(cos, beta)
    assert got.dtype == want.dtype and got.shape == want.shape
    if beta == 1.0:
        assert np.array_equal(got, want)
    else:
        assert np.allclose(got, want, rtol=1e-14, atol=0.0)
    assert np.all(got[cos < 0] == (np.inf if beta < 0 else 0.0 if beta > 0 else 1.0))
    assert np.all(got[cos > 1e-6] > 0)
