"""Kinetic mesh updates: flips in time order give the Delaunay mesh a new triangulation gives."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numba import njit

import topochannel as tc
from topochannel.certificates import (
    BERNSTEIN_MARGIN,
    SCALE_RANGE,
    _end_reach,
    first_inside_exact,
    incircle_polynomial,
)
from topochannel.errors import MeshError, QueryError
from topochannel.examples import road_scene
from topochannel.kinetic import kinetic_update
from topochannel.mesh import Mesh, corner_nodes, delaunay_contains

from helpers import check_valid_mesh as _check_valid
from helpers import mesh_triangles as _triangles
from helpers import row_triangles as _row_triangles
from regression import digest


def test_one_flip_by_hand():
    # Static helper corners far out and four nodes; node 2 moves down at 1 m/s. At t = 0 the quad (0, 1, 2, 3) =
    # (0,0), (2,0), (2,2.1), (0,2) has diagonal 1-3 (node 2 is outside the circle through 0, 1, 3, centre (1, 1),
    # radius sqrt 2); node 2 reaches that circle at (2, 2) at t = 0.1 s, and the diagonal becomes 0-2.
    inner = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.1], [0.0, 2.0]])
    pts = np.vstack([inner, corner_nodes(np.array([0.0, 0.0, 2.0, 2.0]), 5.0)])
    vel = np.zeros_like(pts)
    vel[2] = (0.0, -1.0)
    mesh = Mesh(pts, np.zeros(len(pts)))
    assert mesh.find_triangle([0, 1, 3]) >= 0 and mesh.find_triangle([0, 1, 2]) < 0
    before = mesh.moved(pts, vel, 0.0, 0.09)
    assert before.find_triangle([0, 1, 3]) >= 0
    after = mesh.moved(pts, vel, 0.0, 0.11)
    assert after.find_triangle([0, 1, 2]) >= 0 and after.find_triangle([0, 2, 3]) >= 0
    assert after.find_triangle([0, 1, 3]) < 0
    assert np.allclose(after.points, pts + vel * 0.11)
    _check_valid(after)


def test_max_due_counts_the_certificates_failing_in_the_window_by_hand():
    # The quad of test_one_flip_by_hand, its corners 6 m out on each side of its centre (1, 1). Node 2 reaches
    # (2, 2) at t = 0.1 s, and there lies on three circles at once: through 0, 1, 3 (centre (1, 1), r^2 = 2),
    # through 6, 7, 3 = (7, 7), (-5, 7), (0, 2) (centre (1, 8), r^2 = 37: 1 + 36) and through 1, 6, 5 = (2, 0),
    # (7, 7), (7, -5) (centre (8, 1), r^2 = 37: 36 + 1). So three certificates fail at 0.1 s, none before.
    inner = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.1], [0.0, 2.0]])
    pts = np.vstack([inner, corner_nodes(np.array([0.0, 0.0, 2.0, 2.0]), 5.0)])
    assert np.array_equal(pts[4:], [[-5.0, -5.0], [7.0, -5.0], [7.0, 7.0], [-5.0, 7.0]])
    vel = np.zeros_like(pts)
    vel[2] = (0.0, -1.0)
    mesh = Mesh(pts, np.zeros(len(pts)))
    assert mesh.moved(pts, vel, 0.0, 0.11, max_due=2) is None
    three = mesh.moved(pts, vel, 0.0, 0.11, max_due=3)
    assert three is not None and _triangles(three) == _triangles(mesh.moved(pts, vel, 0.0, 0.11))
    assert three.find_triangle([0, 1, 2]) >= 0
    assert mesh.moved(pts, vel, 0.0, 0.09, max_due=0) is not None  # none before the event


def _due_edges(mesh, vel, t_from, t_to):
    """Interior edges whose in-circle certificate fails in (t_from, t_to], by the public kernels."""
    quads = []
    for t, tri in enumerate(mesh.simplices):
        for i in range(3):
            n = mesh.neighbors[t, i]
            if n > t:
                d = mesh.simplices[n][list(mesh.neighbors[n]).index(t)]
                quads.append((tri[i], tri[(i + 1) % 3], tri[(i + 2) % 3], d))
    q = np.array(quads)
    p = mesh.points
    coef = incircle_polynomial(*(x for k in range(4) for x in (p[q[:, k]], vel[q[:, k]])))
    return int((first_inside_exact(coef, np.full(len(q), t_to - t_from)) <= t_to - t_from).sum())


@settings(derandomize=True, max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.integers(5, 40), st.floats(0.05, 2.0))
def test_max_due_is_the_count_of_certificates_failing_in_the_window(seed, n, t):
    rng = np.random.default_rng(seed)
    pts = np.vstack([rng.uniform(0.0, 10.0, (n, 2)), corner_nodes(np.array([0.0, 0.0, 10.0, 10.0]), 30.0)])
    vel = np.vstack([rng.normal(0.0, 1.0, (n, 2)), np.zeros((4, 2))])
    mesh = Mesh(pts, np.zeros(len(pts)))
    full = mesh.moved(pts, vel, 0.0, t)
    assert full is not None  # 30 m of margin: no node leaves the hull within 2 s at these speeds
    due = _due_edges(mesh, vel, 0.0, t)
    kept = mesh.moved(pts, vel, 0.0, t, max_due=due)
    assert kept is not None and _triangles(kept) == _triangles(full)
    if due:
        assert mesh.moved(pts, vel, 0.0, t, max_due=due - 1) is None


def test_negative_max_due_is_refused():
    mesh = Mesh(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.2]]), np.zeros(4))
    with pytest.raises(ValueError, match="max_due must be >= 0, got -1"):
        mesh.moved(mesh.points, np.zeros((4, 2)), 0.0, 1.0, max_due=-1)


def test_max_due_of_each_setting():
    assert tc.PlannerConfig().max_due(441) == 220  # the incremental backend: 0.5 per node
    assert tc.PlannerConfig(mesh_backend="scipy").max_due(441) == 882  # Qhull triangulates slower: 2 per node
    assert tc.PlannerConfig(mesh_updates="kinetic").max_due(441) is None
    assert tc.PlannerConfig(mesh_updates="rebuild").max_due(441) is None


def test_auto_triangulates_anew_where_many_certificates_fall_due(monkeypatch):
    # Whichever way each predicted mesh is made, it is the same mesh, and the plans are the same; "auto" takes a new
    # triangulation where more than half a certificate per node falls due (the synthetic road's long windows).
    calls = []
    moved = Mesh._moved  # what the planner calls, on its own checked motion

    def recording(self, base, velocities, t_from, t_to, max_due):
        out = moved(self, base, velocities, t_from, t_to, max_due)
        unbounded = moved(self, base, velocities, t_from, t_to, None)
        calls.append((len(self.points), max_due, out is None, unbounded is None))
        return out

    monkeypatch.setattr(Mesh, "_moved", recording)
    plans = {}
    for updates in ("auto", "kinetic", "rebuild"):
        calls.clear()
        plans[updates] = [digest(tc.plan(*road_scene(seed), config=tc.PlannerConfig(mesh_updates=updates)))
                          for seed in (2, 3, 4, 5, 8, 9)]
        if updates == "auto":
            assert calls and all(due == int(0.5 * m) for m, due, _, _ in calls)
            rebuilt = sum(short and not unbounded for _, _, short, unbounded in calls)
            assert rebuilt >= 4
            assert rebuilt < len(calls)  # the short windows stay kinetic
        else:
            assert all(due is None for _, due, _, _ in calls)
            assert bool(calls) == (updates == "kinetic")
    assert plans["auto"] == plans["kinetic"] == plans["rebuild"]
    assert sum(len(p["segments"]) for p in plans["auto"]) >= 20


def test_moving_hull_or_leaving_it_falls_back():
    pts = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0], [2.0, 2.0]])
    mesh = Mesh(pts, np.zeros(5))
    vel = np.zeros_like(pts)
    vel[4] = (5.0, 0.0)  # leaves the square before t = 1
    assert mesh.moved(pts, vel, 0.0, 1.0) is None
    assert mesh.moved(pts, vel, 0.0, 0.1) is not None
    vel = np.zeros_like(pts)
    vel[0] = (0.1, 0.0)  # a hull node moves
    assert mesh.moved(pts, vel, 0.0, 0.1) is None


@settings(derandomize=True, max_examples=80, deadline=None)
@given(st.integers(0, 10_000), st.integers(5, 60), st.floats(0.05, 4.0))
def test_kinetic_update_equals_a_new_triangulation(seed, n, t):
    rng = np.random.default_rng(seed)
    inner = rng.uniform(0.0, 10.0, (n, 2))
    pts = np.vstack([inner, corner_nodes(np.array([0.0, 0.0, 10.0, 10.0]), 5.0)])
    vel = np.vstack([rng.normal(0.0, 1.0, (n, 2)), np.zeros((4, 2))])
    mesh = Mesh(pts, np.zeros(len(pts)))
    moved = mesh.moved(pts, vel, 0.0, t)
    fresh = Mesh(pts + vel * t, np.zeros(len(pts)))
    box = corner_nodes(np.array([0.0, 0.0, 10.0, 10.0]), 5.0)
    inside = np.all((pts[:n] + vel[:n] * t > box.min(axis=0)) & (pts[:n] + vel[:n] * t < box.max(axis=0)))
    if not inside:
        assert moved is None  # a node leaves the hull of static corners: triangulate anew
        return
    # Random positions are in general position: the Delaunay mesh is unique, and the update finds it.
    assert moved is not None
    _check_valid(moved)
    assert _triangles(moved) == _triangles(fresh)


@settings(derandomize=True, max_examples=80, deadline=None)
@given(st.integers(0, 10_000), st.integers(5, 60), st.sampled_from([0.0, 0.3, 0.8]), st.sampled_from([0.5, 1.0, 3.0]))
def test_an_update_from_a_delaunay_mesh_skips_nothing_it_needs(seed, n, moving, t):
    # Integer-grid nodes, some still and some moving by half-integer steps: co-circular quads of still nodes
    # (skipped), of moving ones, and flips next to still ones; the rows, the neighbours and the None where the update
    # gives up (a node leaving the hull, nodes meeting) are those of the update that tests every edge.
    rng = np.random.default_rng(seed)
    pts = np.unique(rng.integers(0, 8, (n, 2)).astype(float), axis=0)
    k = len(pts)
    pts = np.vstack([pts, corner_nodes(np.array([0.0, 0.0, 7.0, 7.0]), 3.0)])
    vel = np.where(rng.random((len(pts), 1)) < moving, rng.integers(-2, 3, pts.shape) * 0.5, 0.0)
    vel[k:] = 0.0
    mesh = Mesh(pts, np.zeros(len(pts)))
    for t_from, t_to in ((0.0, t), (t, 1.5 * t)):  # the second from the first's mesh, as a plan chains them
        every = kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, t_from, t_to)
        skip = kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, t_from, t_to, delaunay_on=mesh.points)
        assert (every is None) == (skip is None)
        if every is None:
            return
        assert np.array_equal(every[0], skip[0]) and np.array_equal(every[1], skip[1])
        mesh = mesh.moved(pts, vel, t_from, t_to)
        assert mesh is not None  # its rows rotated in place: the same triangles, row for row
        assert np.array_equal(np.sort(mesh.simplices, axis=1), np.sort(skip[0], axis=1))


def test_entries_out_of_step_after_flips_lie_in_the_rows_marked():
    # Flips of random interior edges, convex quads or not (a flip where the quad is not convex, as where two nodes
    # meet, leaves entries out of step): the rows marked are checked alone, and find what the full check finds.
    from topochannel.kinetic import _consistent, _consistent_rows, _flip, _mark_flip

    outcomes = []
    for seed in range(120):
        rng = np.random.default_rng(seed)
        pts = np.vstack([rng.uniform(0.0, 10.0, (int(rng.integers(4, 30)), 2)),
                         corner_nodes(np.array([0.0, 0.0, 10.0, 10.0]), 2.0)])
        mesh = Mesh(pts, np.zeros(len(pts)))
        simp, nbr = mesh.simplices.copy(), mesh.neighbors.copy()
        moved = np.zeros(len(simp), dtype=np.bool_)
        for _ in range(int(rng.integers(1, 6))):
            t, i = int(rng.integers(len(simp))), int(rng.integers(3))
            if nbr[t, i] < 0 or not _consistent(simp, nbr):
                continue
            _flip(simp, nbr, t, i)
            _mark_flip(nbr, t, int(nbr[t, 1]), moved)  # after the flip, row t's edge 1 is the new diagonal
            outcomes.append(bool(_consistent(simp, nbr)))
            assert _consistent_rows(simp, nbr, moved) == outcomes[-1], seed
    assert True in outcomes and False in outcomes


@settings(derandomize=True, max_examples=120, deadline=None)
@given(st.integers(0, 10_000), st.integers(5, 60), st.sampled_from([0.05, 0.3, 1.0]), st.sampled_from([0.25, 0.5]),
       st.booleans())
def test_an_update_with_no_node_moving_from_a_mesh_visits_what_moved(seed, n, share, step, corners):
    # As a warm start carries a mesh (Mesh.carried_to): no node moves in the window, but some nodes are given
    # elsewhere than the mesh's points (a lattice's half and quarter steps: co-circular quads; with `corners`, the
    # hull's corners too). From the mesh, the update reads no quad and visits the edges of the rows that hold a
    # node given elsewhere: the rows, the neighbours and the None where it gives up are those of the update that
    # tests every edge.
    rng = np.random.default_rng(seed)
    pts = np.unique(rng.integers(0, 8, (n, 2)).astype(float), axis=0)
    k = len(pts)
    pts = np.vstack([pts, corner_nodes(np.array([0.0, 0.0, 7.0, 7.0]), 3.0)])
    mesh = Mesh(pts, np.zeros(len(pts)))
    moved = pts.copy()
    pick = rng.random(k) < share
    moved[:k][pick] += rng.integers(-1, 2, (int(pick.sum()), 2)) * step
    if corners:
        moved[k:] += rng.integers(-1, 2, (4, 2)) * 0.5
    still = np.zeros_like(pts)
    every = kinetic_update(mesh.simplices, mesh.neighbors, moved, still, 0.0, 0.0)
    skip = kinetic_update(mesh.simplices, mesh.neighbors, moved, still, 0.0, 0.0, delaunay_on=mesh.points)
    assert (every is None) == (skip is None)
    if every is not None:
        assert np.array_equal(every[0], skip[0]) and np.array_equal(every[1], skip[1])


def test_an_update_from_a_delaunay_mesh_trusts_its_still_quads():
    # A square's corners and a node outside, triangulated with the wrong diagonal (not Delaunay) and nothing
    # moving: the update that tests every edge flips the diagonal; told the rows are Delaunay, it leaves it.
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [2.1, 2.0], [0.0, 2.1]])
    simp = np.array([[0, 1, 2], [0, 2, 3]])  # diagonal 0-2: node 3 lies inside the circle through 0, 1, 2
    nbr = np.array([[-1, 1, -1], [-1, -1, 0]])
    from topochannel.predicates import incircle

    assert incircle(pts[0], pts[1], pts[2], pts[3]) > 0
    still = np.zeros_like(pts)
    every = kinetic_update(simp, nbr, pts, still, 0.0, 1.0)
    trusted = kinetic_update(simp, nbr, pts, still, 0.0, 1.0, delaunay_on=pts)
    assert sorted(map(sorted, every[0].tolist())) == [[0, 1, 3], [1, 2, 3]]
    assert np.array_equal(trusted[0], simp)
    # A still node that is not where the rows are Delaunay (a caller's base out of step with its mesh) is tested.
    elsewhere = pts.copy()
    elsewhere[3, 0] += 1e-9
    assert np.array_equal(kinetic_update(simp, nbr, pts, still, 0.0, 1.0, delaunay_on=elsewhere)[0], every[0])
    with pytest.raises(ValueError, match="delaunay_on"):
        kinetic_update(simp, nbr, pts, still, 0.0, 1.0, delaunay_on=pts[:3])


def test_road_scenes_update_without_fallback_and_stay_delaunay():
    # Motion transmission moves every scene node, boundary nodes included; the boundary's rectangles are exactly
    # co-circular, where the update and Qhull take the tie rule's diagonal.
    for seed in range(3):
        scene, ego, goal = road_scene(seed, n_pedestrians=55, length=100.0, width=10.0, spacing=0.6)
        p = tc.plan(scene, ego, goal)
        mesh = Mesh(p.points, np.concatenate([scene.radii, np.zeros(4)]), scene.walls)
        for t in (0.5, 2.0):
            moved = mesh.moved(p.points, p.velocities, 0.0, t)
            assert moved is not None
            _check_valid(moved)
            fresh = Mesh(p.points + p.velocities * t, mesh.radii, mesh.walls)
            assert _triangles(moved) == _triangles(fresh)


def test_chained_updates_match_one_update():
    scene, ego, goal = road_scene(1)
    p = tc.plan(scene, ego, goal)
    mesh = p.segments[0].mesh
    one = mesh.moved(p.points, p.velocities, 0.0, 2.0)
    two = mesh.moved(p.points, p.velocities, 0.0, 0.7).moved(p.points, p.velocities, 0.7, 2.0)
    assert _triangles(one) == _triangles(two)
    assert np.allclose(one.points, two.points)


@pytest.mark.parametrize("t", [0.0, 1e-12])
def test_no_time_no_change(t):
    scene, ego, goal = road_scene(2)
    p = tc.plan(scene, ego, goal)
    mesh = p.segments[0].mesh
    assert _triangles(mesh.moved(p.points, p.velocities, 0.0, t)) == _triangles(mesh)


@settings(derandomize=True, max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.integers(4, 40))
def test_delaunay_contains_agrees_with_a_triangulation(seed, n):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0.0, 10.0, (n, 2))
    mesh = Mesh(pts, np.zeros(n))
    for tri in mesh.simplices[:10]:
        assert delaunay_contains(pts, tri[::-1]) is True  # any vertex order
    # Three points whose triangle is not in the mesh: a vertex and two nodes of a far triangle.
    far = mesh.simplices[-1]
    other = next(v for v in range(n) if v not in far)
    cand = np.array([other, far[0], far[1]])
    assert delaunay_contains(pts, cand) == (mesh.find_triangle(cand) >= 0)


def test_delaunay_contains_by_hand():
    square = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [1.0, 5.0]])
    # The square's corners are co-circular: either diagonal is Delaunay, so the test leaves it to the tie rule (of a
    # mesh: see tests/test_ties.py).
    assert delaunay_contains(square, [0, 1, 2]) is None
    assert delaunay_contains(square, [2, 1, 0]) is None
    # Collinear nodes make no triangle; a circle holding node 4 is not empty.
    assert delaunay_contains(np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]), [0, 1, 2]) is False
    assert delaunay_contains(np.array([[0.0, 0.0], [4.0, 0.0], [2.0, 3.0], [2.0, 1.0]]), [0, 1, 2]) is False
    assert delaunay_contains(np.array([[0.0, 0.0], [4.0, 0.0], [2.0, 3.0], [2.0, -5.0]]), [0, 1, 2]) is True


def test_delaunay_contains_of_moving_points_by_hand():
    # The circle through (-5, 0), (5, 0), (3, 4) is centred at the origin, radius 5. Node 3 starts at (0, -8) and
    # moves up at 1 m/s: on the circle at t = 3, inside until t = 13, on it again then, outside after.
    pts = np.array([[-5.0, 0.0], [5.0, 0.0], [3.0, 4.0], [0.0, -8.0]])
    vel = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 1.0]])
    want = {2.0: True, 3.0: None, 4.0: False, 12.5: False, 13.0: None, 14.0: True}
    assert {t: delaunay_contains(pts, [0, 1, 2], vel, t) for t in want} == want


def _contains_oracle(points, nodes):
    """The empty-circle test written plainly with the exact vectorised predicates."""
    from topochannel.predicates import incircle, orient2d

    a, b, c = points[nodes]
    o = np.sign(orient2d(a, b, c))
    if o == 0:
        return False
    if o < 0:
        b, c = c, b
    others = np.delete(np.arange(len(points)), nodes)
    ins = np.sign(incircle(np.broadcast_to(a, (len(others), 2)), np.broadcast_to(b, (len(others), 2)),
                           np.broadcast_to(c, (len(others), 2)), points[others]))
    if (ins > 0).any():
        return False
    return None if (ins == 0).any() else True


@settings(derandomize=True, max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(4, 30), st.floats(0.0, 5.0))
def test_delaunay_contains_of_moving_points_is_that_of_their_positions(seed, n, t):
    # Integer grid positions and half-integer velocities make co-circular, collinear and coincident cases common.
    rng = np.random.default_rng(seed)
    pts = rng.integers(0, 6, (n, 2)).astype(float)
    vel = rng.integers(-2, 3, (n, 2)) * 0.5
    t = round(t * 2) / 2
    for tri in rng.integers(0, n, (8, 3)):
        if len(set(tri.tolist())) == 3:
            want = _contains_oracle(pts + vel * t, tri)
            assert delaunay_contains(pts, tri, vel, t) is want
            assert delaunay_contains(pts + vel * t, tri) is want


def test_delaunay_contains_near_a_mesh_by_hand():
    # The circle through (-5, 0), (5, 0), (3, 4): centre the origin, radius 5. Node 3 starts 40 m below it and
    # rises at 10 m/s: on the circle at t = 3.5 s, inside at t = 4 s. The mesh at t0 = 0 has the triangle (node 3
    # is far outside); with the nodes' top speed the walk out from it reaches node 3, 35 m off; with a top speed of
    # 0 (a wrong bound) node 3 is out of reach and the test says the triangle survives: the nodes tested are those
    # in reach, not all.
    pts = np.array([[-5.0, 0.0], [5.0, 0.0], [3.0, 4.0], [0.0, -40.0], [-20.0, 10.0], [20.0, 10.0]])
    pts = np.vstack([pts, corner_nodes(np.array([-20.0, -40.0, 20.0, 10.0]), 5.0)])
    vel = np.zeros_like(pts)
    vel[3] = (0.0, 10.0)
    mesh = Mesh(pts, np.zeros(len(pts)), backend="incremental")
    k = mesh.find_triangle([0, 1, 2])
    assert k >= 0
    for t, want in ((3.0, True), (3.5, None), (4.0, False)):
        assert delaunay_contains(pts, [0, 1, 2], vel, t) is want
        assert delaunay_contains(pts, [0, 1, 2], vel, t, near=(mesh, k, 0.0, 10.0)) is want
    # A bound below node 3's 10 m/s would leave it out of the walk (the answer was True here): refused.
    for top in (0.0, 9.99, np.nan, "10"):
        with pytest.raises(MeshError, match="near's top_speed must be a finite number no less than the fastest "
                                            "node's 10 m/s"):
            delaunay_contains(pts, [0, 1, 2], vel, 4.0, near=(mesh, k, 0.0, top))
    for near, word in (((mesh, k), "near must be .mesh, triangle, t0, top_speed."),
                       ((None, k, 0.0, 10.0), "near's mesh must be a Mesh, got NoneType"),
                       ((mesh, 1.0, 0.0, 10.0), "near's triangle must be a triangle id"),
                       ((mesh, k, np.inf, 10.0), "near's t0 must be a finite number")):
        with pytest.raises(MeshError, match=word):
            delaunay_contains(pts, [0, 1, 2], vel, 4.0, near=near)


@pytest.mark.parametrize("backend", ["scipy", "incremental"])
def test_delaunay_contains_near_a_mesh_keeps_a_node_on_the_circle(backend):
    # (0, 0), (4, 1), (6, 6) and (5, 2) lie on one circle (centre (5/6, 31/6), radius^2 493/18); in float the fourth
    # lies 9e-16 m outside the rounded radius, so a walk without its margin would leave it out and call the
    # triangle certain, where it is not decided (None).
    pts = np.vstack([[[0.0, 0.0], [4.0, 1.0], [6.0, 6.0], [5.0, 2.0]], corner_nodes(np.array([0, 0, 6, 6.0]), 5.0)])
    vel = np.zeros_like(pts)
    mesh = Mesh(pts, np.zeros(len(pts)), backend=backend)
    tried = 0
    for k, tri in enumerate(mesh.simplices):
        if set(tri.tolist()) <= {0, 1, 2, 3}:
            tried += 1
            assert delaunay_contains(pts, tri, vel, 0.0) is None
            assert delaunay_contains(pts, tri, vel, 0.0, near=(mesh, k, 0.0, 0.0)) is None
    assert tried == 2


def test_delaunay_contains_near_a_mesh_refuses_another_triangle():
    pts = np.vstack([[[0.0, 0.0], [4.0, 1.0], [6.0, 6.0]], corner_nodes(np.array([0, 0, 6, 6.0]), 5.0)])
    mesh = Mesh(pts, np.zeros(len(pts)))
    k = mesh.find_triangle([0, 1, 2])
    other = (k + 1) % mesh.n_triangles
    for near in ((mesh, other, 0.0, 1.0), (mesh, -1, 0.0, 1.0), (Mesh(pts[1:], np.zeros(6)), 0, 0.0, 1.0)):
        with pytest.raises(MeshError, match="near: the mesh's triangle"):
            delaunay_contains(pts, [0, 1, 2], np.zeros_like(pts), 1.0, near=near)


@settings(derandomize=True, max_examples=80, deadline=None)
@given(st.integers(0, 10_000), st.integers(4, 40), st.sampled_from([8, 24]), st.integers(0, 2), st.integers(0, 10),
       st.sampled_from(["scipy", "incremental"]))
def test_delaunay_contains_near_a_mesh_is_the_full_test(seed, n, side, t0_half, t_half, backend):
    # Distinct nodes of a side x side grid with half-integer velocities: co-circular and collinear quads, and nodes
    # meeting, are common at the half-second times; on the larger grid the walk leaves most nodes out of reach.
    # Every triangle of the mesh at t0, tested at t (before or after t0) with and without the walk, and against the
    # plain oracle.
    rng = np.random.default_rng(seed)
    cells = rng.choice(side * side, n, replace=False)
    pts = np.stack([cells % side, cells // side], axis=1).astype(float)
    vel = rng.integers(-2, 3, (n, 2)) * 0.5
    t0, t = t0_half / 2, t_half / 2
    if len(np.unique(pts + vel * t0, axis=0)) < n:
        t0 = 0.0
    try:
        mesh = Mesh(pts + vel * t0, np.zeros(n), backend=backend)
    except tc.MeshError:
        return  # all on one line: no mesh to walk
    top = float(np.hypot(vel[:, 0], vel[:, 1]).max())
    for k, tri in enumerate(mesh.simplices):
        want = _contains_oracle(pts + vel * t, tri)
        assert delaunay_contains(pts, tri, vel, t, near=(mesh, k, t0, top)) is want
        assert delaunay_contains(pts, tri, vel, t) is want


def test_delaunay_contains_where_a_sign_needs_more_than_floats():
    # Three nodes on a line of decimal slope, rounded off it: the float orientation is undecided, the exact one
    # says clockwise; their circle is vast, and a fourth node beside the middle one lies inside it on one side of
    # the line, outside on the other.
    from topochannel.mesh import _NO_BOX, _NO_ROWS, _NO_VEL, _ORIENT_UNDECIDED, _contains_kernel

    a, d = np.array([0.5, 0.9]), np.array([0.6, -1.0])
    line = np.array([a, a + 0.1 * d, a + 0.3 * d])
    assert _contains_kernel(line, _NO_VEL, False, 0.0, 0, 1, 2, 0, _NO_VEL, _NO_ROWS, _NO_ROWS, -1,
                            0.0, _NO_BOX) == _ORIENT_UNDECIDED
    normal = np.array([1.0, 0.6])  # across the line
    for side in (1.0, -1.0):
        pts = np.vstack([line, line[1] + side * 0.01 * normal])
        assert delaunay_contains(pts, [0, 1, 2]) is _contains_oracle(pts, [0, 1, 2])
    assert {delaunay_contains(np.vstack([line, line[1] + s * 0.01 * normal]), [0, 1, 2]) for s in (1, -1)} == \
        {True, False}
    # On the line y = x exactly, but with rounding in the float orientation: no triangle.
    on_line = np.array([[0.1, 0.1], [0.2, 0.2], [0.7, 0.7], [0.0, 1.0]])
    assert _contains_kernel(on_line, _NO_VEL, False, 0.0, 0, 1, 2, 0, _NO_VEL, _NO_ROWS, _NO_ROWS, -1,
                            0.0, _NO_BOX) == _ORIENT_UNDECIDED
    assert delaunay_contains(on_line, [0, 1, 2]) is False
    # Far outside EXACT_RANGE a sign too close for the float filter needs integers: a square's corners, and the
    # fourth one nudged by one ulp out of the circle through the other three (then the triangle is Delaunay) or in.
    for scale in (1e45, 1e-45):
        square = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]) * scale
        assert _contains_kernel(square, _NO_VEL, False, 0.0, 0, 1, 2, 0, _NO_VEL, _NO_ROWS, _NO_ROWS, -1, 0.0,
                                _NO_BOX) == 2
        assert delaunay_contains(square, [2, 1, 0]) is None
        for towards, want in ((np.inf, True), (-np.inf, False)):
            nudged = square.copy()
            nudged[3, 1] = np.nextafter(nudged[3, 1], towards)
            assert delaunay_contains(nudged, [0, 1, 2]) is want
            assert delaunay_contains(nudged, [2, 1, 0]) is want  # clockwise


def test_delaunay_contains_with_a_node_on_a_vertex():
    # Node 3 sits on vertex 0: it lies on the circle, so the triangle is not decided; negative ids count from the end.
    pts = np.array([[0.0, 0.0], [4.0, 0.0], [2.0, 3.0], [0.0, 0.0]])
    assert delaunay_contains(pts, [0, 1, 2]) is None
    assert delaunay_contains(pts, [-4, -3, -2]) is None
    for bad in ([0, 1, 4], [0, -5, 1], [0, 1]):
        with pytest.raises(MeshError, match="3 ids of the 4 points"):
            delaunay_contains(pts, bad)


def _lawson_one_stack(simp, nbr, p, max_flips, unsure):
    """Lawson's flips as first written: every interior edge pushed on one stack, the four around a flip pushed on
    top of it. The compiled pass must visit edges in this order: with co-circular quads the order decides."""
    from topochannel.kinetic import _flip
    from topochannel.predicates import UNDECIDED, incircle_filter

    stack = [(t, i) for t in range(len(simp)) for i in range(3) if nbr[t, i] > t]
    flips = 0
    while stack:
        t, i = stack.pop()
        n = nbr[t, i]
        j = max((k for k in range(3) if nbr[n, k] == t), default=-1) if n >= 0 else None
        if j is None:
            continue
        quad = [simp[t, (i + k) % 3] for k in range(3)] + [simp[n, j]]
        if j < 0 or [simp[n, (j + 2) % 3], simp[n, (j + 1) % 3]] != quad[1:3]:
            return -1
        verdict = incircle_filter(*p[quad].ravel())
        unsure[t, i] |= verdict == UNDECIDED
        if verdict == 1:
            _flip(simp, nbr, t, i)
            stack += [(t, 0), (t, 2), (n, 0), (n, 1)]
            flips += 1
            if flips > max_flips:
                return -1
    return flips


@settings(derandomize=True, max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from([0.5, 1.0, 2.0]), st.sampled_from([3, 10, 10**6]))
def test_lawson_visits_edges_in_the_one_stack_order(seed, t, max_flips):
    # A stale mesh of integer-grid nodes moved by half-integer steps: many co-circular quads, many flips.
    from topochannel.kinetic import _every_slot, _lawson

    rng = np.random.default_rng(seed)
    pts = np.unique(rng.integers(0, 7, (int(rng.integers(5, 40)), 2)).astype(float), axis=0)
    pts = np.vstack([pts, [[-10.0, -10.0], [20.0, -10.0], [20.0, 20.0], [-10.0, 20.0]]])
    mesh = Mesh(pts, np.zeros(len(pts)))
    vel = rng.integers(-2, 3, pts.shape) * 0.5
    vel[-4:] = 0.0
    p = pts + vel * t
    got, want = [], []
    every = np.ones(len(mesh.simplices), dtype=np.bool_)
    for f, out in ((lambda *a: _lawson(*a, every, _every_slot(a[1], every)), got), (_lawson_one_stack, want)):
        simp, nbr = mesh.simplices.astype(np.int64), mesh.neighbors.astype(np.int64)
        unsure = np.zeros(simp.shape, dtype=np.bool_)
        out.extend([f(simp, nbr, p, max_flips, unsure), simp, nbr, unsure])
    assert got[0] == want[0]
    assert all(np.array_equal(g, w) for g, w in zip(got[1:], want[1:]))


def _sure_at(pts, vel, quad, t_from, t_to):
    """What the kinetic update's first pass finds of edge b-c of (a, b, c) against d: (due, sure)."""
    from topochannel.kinetic import SURE_MARGIN, _open_certificate, _sure_delaunay

    bv = np.zeros((len(pts), 5))
    bv[:, :2], bv[:, 2:4] = pts, vel
    bv[:, 4] = (vel != 0).any(axis=1)
    due, c0, c1, c2, c3, c4, s0, s2 = _open_certificate(bv, *quad, t_from, t_to)
    big = np.abs(pts).max() + np.abs(vel).max() * max(abs(t_from), abs(t_to))
    return due, (not due) and _sure_delaunay(c0, c1, c2, c3, c4, t_to - t_from, s0, s2, big, SURE_MARGIN)


def _block_verdicts(pts, vel, quads, t_from, t_to):
    """The first pass's block of ``quads`` (K, 4: a, b, c, d as a slot reads them): its columns (``_gather_quad``),
    polynomials (``_quad_polys``) and verdicts (``_quad_verdicts``), and each quad's scalar certificate
    (``_open_certificate``) with the window's constants as the pass makes them."""
    from topochannel.kinetic import (
        SURE_AHEAD,
        SURE_MARGIN,
        _gather_quad,
        _node_motion,
        _open_certificate,
        _quad_polys,
        _quad_verdicts,
    )

    bv = _node_motion(pts, vel)
    big_base, big_vel = np.abs(pts).max(), np.abs(vel).max()
    big = big_base + big_vel * max(abs(t_from), abs(t_to))
    w = t_to - t_from + SURE_AHEAD
    ahead = (t_from + w, w, w * w, w * w * w, w * w * w * w, big_base + big_vel * max(abs(t_from), abs(t_from + w)))
    cols, polys = np.empty((12, len(quads))), np.empty((7, len(quads)))
    for k, q in enumerate(quads):
        _gather_quad(bv, *q, t_from, cols, k)
    _quad_polys(cols, polys, len(quads))
    verdicts = np.empty(len(quads), dtype=np.int64)
    _quad_verdicts(polys, len(quads), t_to - t_from, ahead, big, SURE_MARGIN, verdicts)
    scalar = [_open_certificate(bv, *q, t_from, t_to) for q in quads]
    return polys, verdicts, scalar, (big, ahead)


# The first pass's tests as they were written with early returns, compiled alike: the branch-free forms the pass
# uses (certificates._settles, _below; kinetic._sure_bound, _claim_tests) must answer as these do.
@njit
def _ref_settled(c0, c1, c2, c3, c4, t_end):
    if not t_end > 0:
        return False
    t2 = t_end * t_end
    t3 = t2 * t_end
    t4 = t3 * t_end
    if not _end_reach(c0, c1, c2, c3, c4, t_end, t2, t3, t4) >= 0:
        return True
    if not (c0 < 0 and t4 >= 2.3e-308):
        return False
    a1, a2, a3, a4 = c1 * t_end, c2 * t2, c3 * t3, c4 * t4
    b = c0 + 0.25 * a1
    if not b < 0:
        return False
    b_2 = c0 + 0.5 * a1 + a2 / 6.0
    b_3 = c0 + 0.75 * a1 + 0.5 * a2 + 0.25 * a3
    b_4 = c0 + a1 + a2 + a3 + a4
    scale = abs(c0) + abs(a1) + abs(a2) + abs(a3) + abs(a4)
    if not SCALE_RANGE[0] < scale < SCALE_RANGE[1]:
        return False
    return max(c0, b, b_2, b_3, b_4) < -BERNSTEIN_MARGIN * scale


@njit
def _ref_below(c0, c1, c2, c3, c4, t_end, margin):
    if not (t_end > 0 and margin >= 0 and abs(c0) + abs(c1) + abs(c2) + abs(c3) + abs(c4) < np.inf):
        return False
    t2 = t_end * t_end
    t3 = t2 * t_end
    t4 = t3 * t_end
    if _end_reach(c0, c1, c2, c3, c4, t_end, t2, t3, t4) < -margin:
        return True
    a1, a2, a3, a4 = c1 * t_end, c2 * t2, c3 * t3, c4 * t4
    return max(c0, c0 + 0.25 * a1, c0 + 0.5 * a1 + a2 / 6.0, c0 + 0.75 * a1 + 0.5 * a2 + 0.25 * a3,
               c0 + a1 + a2 + a3 + a4) < -margin


@njit
def _ref_sure_bound(w, s0, s2, big, margin):
    if not w > 0:
        return -1.0
    l2 = 2.0 * (s0 + s2 * w * w)
    if not (1e-60 < l2 < 1e60 and big < 1e60):
        return -1.0
    l4 = l2 * l2
    return margin * (12.0 * l4 + 24.0 * big * max(l2, l4))


@njit
def _ref_claims(c0, c1, c2, c3, c4, w, s0, s2, big, margin, ahead):
    far = False
    bound = _ref_sure_bound(ahead[1], s0, s2, ahead[5], margin)
    if bound >= 0 and abs(c0) + abs(c1) + abs(c2) + abs(c3) + abs(c4) < np.inf:
        far = _end_reach(c0, c1, c2, c3, c4, ahead[1], ahead[2], ahead[3], ahead[4]) < -bound
    bound = _ref_sure_bound(w, s0, s2, big, margin)
    return far, bound >= 0 and _ref_below(c0, c1, c2, c3, c4, w, bound)


_odd = st.sampled_from([0.0, -0.0, 1e-300, -1e-300, 1e-160, 1e300, -1e300, np.inf, -np.inf, np.nan])
_coef = st.one_of(_odd, st.floats(-1e6, 1e6), st.floats(allow_nan=True, allow_infinity=True))
_time = st.one_of(st.sampled_from([0.0, -1.0, 1e-80, 1e-77, 1e-300, np.nan, np.inf, 1e160]), st.floats(0.0, 10.0))


@settings(derandomize=True, max_examples=2000, deadline=None)
@given(st.tuples(_coef, _coef, _coef, _coef, _coef), _time, _time,
       st.tuples(st.one_of(_odd, st.floats(0.0, 1e4)), st.one_of(_odd, st.floats(0.0, 1e2))),
       st.sampled_from([1.0, 1e3, 1e6, 1e61, np.inf]), st.sampled_from([0.0, 1e-12, 1e-3, 1.0, np.nan]))
def test_the_branch_free_first_tests_answer_as_the_early_return_ones(coef, w, later, reach, big, margin):
    from topochannel.certificates import _below, _settles
    from topochannel.kinetic import _claim_tests, _sure_bound

    s0, s2 = reach
    assert _settles(*coef, w) == _ref_settled(*coef, w)
    assert _below(*coef, w, margin) == _ref_below(*coef, w, margin)
    want, got = _ref_sure_bound(w, s0, s2, big, margin), _sure_bound(w, s0, s2, big, margin)
    assert want == got or (np.isnan(want) and np.isnan(got))
    with np.errstate(over="ignore", invalid="ignore"):
        x = np.float64(later)
        ahead = (later, later, float(x * x), float(x * x * x), float(x * x * x * x), big)
    assert tuple(_claim_tests(*coef, w, s0, s2, big, margin, ahead)) == _ref_claims(*coef, w, s0, s2, big, margin,
                                                                                    ahead)


@settings(derandomize=True, max_examples=300, deadline=None)
@given(st.integers(0, 10**6), st.sampled_from([1e-3, 1.0, 1e3]), st.sampled_from([0.0, 1e3, 1e6]),
       st.floats(0.0, 3.0), st.floats(0.0, 3.0))
def test_a_block_of_the_first_pass_gives_each_quad_its_scalar_verdict(seed, size, offset, t_from, window):
    # The first pass reads a block of quads, then computes their polynomials and tests in loops over the block:
    # each polynomial is the scalar certificate's bit for bit, and each verdict is what the tests written with early
    # returns answer (not due; sure through the claim's reach; sure through the window).
    from topochannel.kinetic import _NEVER_DUE, _SURE_AHEAD, _SURE_WINDOW, SURE_MARGIN

    rng = np.random.default_rng(seed)
    n = 40
    ang = rng.uniform(0, 2 * np.pi, n)
    pts = offset + size * np.column_stack([np.cos(ang), np.sin(ang)]) * rng.uniform(0.5, 1.5, (n, 1))
    vel = rng.normal(0.0, 0.5, (n, 2)) * size * (rng.random((n, 1)) < 0.6)
    quads = np.array([rng.choice(n, 4, replace=False) for _ in range(150)])
    quads = quads[(vel[quads] != 0).any(axis=(1, 2))]  # the pass takes a quad with a moving node only
    t_to = t_from + window
    polys, verdicts, scalar, (big, ahead) = _block_verdicts(pts, vel, quads, t_from, t_to)
    w = t_to - t_from
    for k, (due, *cert) in enumerate(scalar):
        assert np.array_equal(polys[:, k], cert)
        c0, c1, c2, c3, c4, s0, s2 = cert
        assert bool(verdicts[k] & _NEVER_DUE) == _ref_settled(c0, c1, c2, c3, c4, w) == (not due)
        far, near = _ref_claims(c0, c1, c2, c3, c4, w, s0, s2, big, SURE_MARGIN, ahead)
        assert bool(verdicts[k] & _SURE_AHEAD) == far and bool(verdicts[k] & _SURE_WINDOW) == near


def _ref_block_reading(simp, nbr, bv, valid, still, t_to, sure_in, rows_in, carry_out):
    """The first pass's reading of the rows as it was written edge by edge, with a branch per test: the slots it
    takes (row, slot, other row) with their quads (a, b, c, d), the visits it marks and the claims it carries."""
    from_mesh, carry_in = len(still) > 0, len(sure_in) > 0
    taken, visit = [], np.zeros(simp.shape, dtype=bool)
    sure_out = np.full(simp.shape, -np.inf)
    for t in range(len(simp)):
        for i in range(3):
            n = nbr[t, i]
            if not valid[t] or n <= t or not valid[n]:
                continue
            if carry_in and sure_in[t, i] >= t_to and rows_in[t] and rows_in[n]:
                sure_out[t, i] = sure_in[t, i]
                continue
            a, b, c = simp[t, i], simp[t, (i + 1) % 3], simp[t, (i + 2) % 3]
            d = next((simp[n, k] for k in range(3) if nbr[n, k] == t), -1)
            if d < 0:
                visit[t, i] = True
            elif not bv[[a, b, c, d], 4].any():
                visit[t, i] = not (from_mesh and still[[a, b, c, d]].all())
            else:
                taken.append((t, i, n, a, b, c, d))
    return taken, visit, (sure_out if carry_out else np.empty((0, 3)))


@settings(derandomize=True, max_examples=200, deadline=None)
@given(st.integers(0, 10**6), st.sampled_from([0.0, 0.2, 0.6, 1.0]), st.booleans(), st.booleans(), st.booleans(),
       st.booleans(), st.sampled_from([0, 1, 5]))
def test_the_first_pass_reads_a_block_as_edge_by_edge(seed, moving, from_mesh, carry_in, carry_out, some_invalid,
                                                       broken):
    # The pass reads each block of rows without branches on their contents (which edges have a moving node, from
    # flags per row; a quad's fourth node only for those), then gathers their quads: the same slots in the same
    # order, the same quads bit for bit, the same visits and carried claims as the reading edge by edge. Rows given
    # as a mesh's (``still``) are in step; elsewhere some back entries are removed (the other row no longer names
    # the row), which both readings leave to Lawson's visit. (A back entry pointing at a third row makes the rows'
    # flags other than the quad's nodes', and the slots read may differ: the updates' results were the same in a
    # review's 25 000 such cases without a mesh's points.)
    from topochannel.kinetic import QUAD_BLOCK, _block_slots, _gather_block, _gather_quad, _node_motion, _row_flags

    rng = np.random.default_rng(seed)
    n = 150
    pts = rng.uniform(0.0, 10.0, (n, 2))
    mesh = Mesh(pts, np.zeros(n))
    simp, nbr = mesh.simplices.astype(np.int64), mesh.neighbors.astype(np.int64)
    vel = rng.normal(0.0, 1.0, (n, 2)) * (rng.random((n, 1)) < moving)
    bv = _node_motion(pts, vel)
    T = len(simp)
    valid = rng.random(T) < 0.9 if some_invalid else np.ones(T, dtype=bool)
    still = ((vel == 0).all(axis=1) & (rng.random(n) < 0.8)) if from_mesh else np.empty(0, dtype=bool)
    if not from_mesh:
        for t in rng.choice(T, broken, replace=False):
            i = rng.integers(3)
            other = nbr[t, i]
            if other >= 0:
                nbr[other, list(nbr[other]).index(t)] = -1
    t_from, t_to = 0.5, 1.5
    sure_in = np.where(rng.random((T, 3)) < 0.5, rng.uniform(1.0, 2.0, (T, 3)), -np.inf) if carry_in \
        else np.empty((0, 3))
    rows_in = rng.random(T) < 0.8 if carry_in else np.empty(0, dtype=bool)
    want, want_visit, want_out = _ref_block_reading(simp, nbr, bv, valid, still, t_to, sure_in, rows_in, carry_out)

    mov, stl = _row_flags(simp, bv, still)
    visit = np.zeros(simp.shape, dtype=np.bool_)
    sure_out = np.full((T, 3) if carry_out else (0, 3), 7.0)
    slots = np.empty((3, 3 * QUAD_BLOCK), dtype=np.int64)
    quads = np.empty((12, 3 * QUAD_BLOCK))
    got = []
    for first in range(0, T, QUAD_BLOCK):
        m = _block_slots(simp, nbr, valid, first, min(first + QUAD_BLOCK, T), t_to, sure_in, rows_in, sure_out, mov,
                         stl, visit, slots)
        m = _gather_block(simp, nbr, bv, t_from, slots, m, quads, visit)
        for k in range(m):
            got.append((tuple(int(v) for v in slots[:, k]), quads[:, k].copy()))
    assert [g[0] for g in got] == [w[:3] for w in want]
    for (_, cols), (*_, a, b, c, d) in zip(got, want):
        one = np.empty((12, 1))
        _gather_quad(bv, a, b, c, d, t_from, one, 0)
        assert np.array_equal(cols, one[:, 0])
    assert np.array_equal(visit, want_visit)  # a taken slot's visit is its verdict's, later in the pass
    assert np.array_equal(sure_out, want_out)
    assert len(want) > 0 or moving == 0.0


@settings(derandomize=True, max_examples=200, deadline=None)
@given(st.integers(0, 10**6), st.sampled_from([1e-3, 1.0, 1e3]), st.sampled_from([0.0, 1e6]),
       st.sampled_from([0.0, 0.3, 1.0]), st.floats(0.0, 3.0), st.sampled_from([0.0, 1e-9, 0.1, 1.0, 5.0]))
def test_the_collapse_prefilter_leaves_every_row_that_may_collapse(seed, size, offset, moving, start, window):
    # Before the collapse flips seek roots, one loop over every row without branches (``_may_collapse``) sets aside
    # the rows whose root finder (``_collapse_time``) would answer inf at once: no node moving, or upright by the
    # bound through the window. Wherever it sets a row aside, the root finder says inf there; and it leaves rows
    # that do collapse (a node crossing the line of the other two), and some that the bound cannot clear.
    from topochannel.kinetic import _collapse_time, _may_collapse, _node_motion

    rng = np.random.default_rng(seed)
    n = 30
    pts = offset + size * rng.uniform(0.0, 1.0, (n, 2))
    vel = size * rng.normal(0.0, 1.0, (n, 2)) * (rng.random((n, 1)) < moving)
    rows = np.array([rng.choice(n, 3, replace=False) for _ in range(300)], dtype=np.int64)
    at = pts + vel * start
    area = ((at[rows[:, 1], 0] - at[rows[:, 0], 0]) * (at[rows[:, 2], 1] - at[rows[:, 0], 1])
            - (at[rows[:, 1], 1] - at[rows[:, 0], 1]) * (at[rows[:, 2], 0] - at[rows[:, 0], 0]))
    rows[area < 0] = rows[area < 0][:, [0, 2, 1]]  # counter-clockwise at the start, as a triangulation's rows
    bv = _node_motion(pts, vel)
    may = _may_collapse(rows, bv, start, window)
    times = np.array([_collapse_time(bv, *r, start, window) for r in rows])
    assert np.all(times[~may] == np.inf)
    static = ~(vel[rows] != 0).any(axis=(1, 2))
    assert not may[static].any()
    if moving > 0 and window >= 1.0:
        assert (times[may] <= window).any()  # some row collapses in the window, and the filter kept it


def test_the_collapse_prefilter_by_hand():
    # Triangle (0, 1, 2) = (0, 0), (2, 0), (1, 1): node 2 moves down at 1 m/s and reaches the line of the other two
    # at 1 s. Twice its area is 2 - 2 s, so the bound over a window of w s is 2 - 2 w: positive over 0.5 s (upright,
    # set aside), not over 2 s (kept, and the collapse found at 1 s). With node 2 moving up, never.
    from topochannel.kinetic import _collapse_time, _may_collapse, _node_motion

    pts = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 1.0]])
    rows = np.array([[0, 1, 2]], dtype=np.int64)
    for vy, window, may, when in ((-1.0, 0.5, False, np.inf), (-1.0, 2.0, True, 1.0), (1.0, 2.0, False, np.inf)):
        vel = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, vy]])
        bv = _node_motion(pts, vel)
        assert bool(_may_collapse(rows, bv, 0.0, window)[0]) is may
        assert _collapse_time(bv, 0, 1, 2, 0.0, window) == when
    # A flat row of static nodes (node 3 on the line of 0 and 1): no node moves, so it is set aside as the root
    # finder sets it aside, whatever its orientation.
    pts = np.vstack([pts, [1.0, 0.0]])
    bv = _node_motion(pts, np.zeros_like(pts))
    assert not _may_collapse(np.array([[0, 1, 3]], dtype=np.int64), bv, 0.0, 2.0)[0]
    assert _collapse_time(bv, 0, 1, 3, 0.0, 2.0) == np.inf


def test_block_verdicts_by_hand():
    # The quad of test_sure_certificates_by_hand: node 2 reaches the circle through 0, 1, 3 at t = 0.1 s. Over
    # [0, 0.05] it stays 0.05 m outside: not due, and sure through the window; over [0, 0.2] it goes inside: neither.
    # Claims reach a second past the window (to 1.05 s), and by then the node is inside: sure through no claim.
    from topochannel.kinetic import _NEVER_DUE, _SURE_AHEAD, _SURE_WINDOW

    pts = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.1], [0.0, 2.0]])
    vel = np.zeros_like(pts)
    vel[2] = (0.0, -1.0)
    quads = np.array([[0, 1, 3, 2]])
    assert _block_verdicts(pts, vel, quads, 0.0, 0.05)[1][0] == _NEVER_DUE | _SURE_WINDOW
    assert _block_verdicts(pts, vel, quads, 0.0, 0.2)[1][0] == 0
    vel[2] = (0.0, -0.01)  # 0.0895 m outside at 1.05 s: sure through the claim too
    assert _block_verdicts(pts, vel, quads, 0.0, 0.05)[1][0] == _NEVER_DUE | _SURE_AHEAD | _SURE_WINDOW


def test_sure_certificates_by_hand():
    # The quad of test_one_flip_by_hand: (a, b, c) = (0, 1, 3) = (0,0), (2,0), (0,2) and d = node 2 at (2, 2.1),
    # moving down at 1 m/s onto their circle (centre (1, 1), radius sqrt 2), which it reaches at t = 0.1 s.
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.1], [0.0, 2.0]])
    vel = np.zeros_like(pts)
    vel[2] = (0.0, -1.0)
    quad = (0, 1, 3, 2)
    assert _sure_at(pts, vel, quad, 0.0, 0.05) == (False, True)  # 0.05 m outside the circle at the end: sure
    assert _sure_at(pts, vel, quad, 0.0, 0.1)[1] is False  # on the circle at the end: never sure
    assert _sure_at(pts, vel, quad, 0.0, 0.1 - 1e-12)[1] is False  # 1e-12 m outside: within the margin
    assert _sure_at(pts, vel, quad, 0.0, 0.2)[0] is True  # inside by the end: due
    # The same 1e6 m off (a map frame): 0.05 m is still far beyond every rounding; 1e-7 m is not.
    far = pts + 1e6
    assert _sure_at(far, vel, quad, 0.0, 0.05)[1] is True
    assert _sure_at(far, vel, quad, 0.0, 0.1 - 1e-7)[1] is False


def _check_sure_case(seed, gap, side, offset, size, pace, t_from, window) -> bool:
    """Four nodes near one circle at the end of the window (the fourth off it by ``gap`` of the radius, either
    side), moving (``pace`` 1e-6: hardly, so that the certificate is sure right up to the circle): wherever the first
    pass calls the edge sure, the float filter finds it Delaunay there (-1), and so does the exact sign: Lawson's
    flips may pass it by. Returns whether the edge was sure."""
    from topochannel.predicates import incircle_exact, incircle_filter, scratch

    rng = np.random.default_rng(seed)
    t_to = t_from + window
    ang = np.sort(rng.uniform(0, 2 * np.pi, 4))
    rad = size * np.array([1.0, 1.0, 1.0, 1.0 + side * gap])
    end = offset + rad[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])
    vel = rng.normal(0.0, 0.5, (4, 2)) * size * pace
    vel[rng.random(4) < 0.3] = 0.0
    pts = end - vel * t_to
    # (a, b, c) counter-clockwise on the circle, d between c and a: edge c-a... as the first pass reads a slot.
    a, b, c, d = 0, 1, 2, 3
    quad = (b, c, a, d)  # edge c-a of (b, c, a), opposite d
    due, sure = _sure_at(pts, vel, quad, t_from, t_to)
    if sure:
        p = pts + vel * t_to
        args = (*p[b], *p[c], *p[a], *p[d])
        assert incircle_filter(*args) == -1
        assert incircle_exact(*args, scratch()) < 0
    return bool(sure)


@settings(derandomize=True, max_examples=600, deadline=None)
@given(st.integers(0, 10**6), st.sampled_from([0.0, 1e-16, 1e-15, 3e-15, 1e-14, 1e-13, 1e-12, 1e-9, 1e-6, 0.1]),
       st.sampled_from([-1.0, 1.0]), st.sampled_from([0.0, 1e3, 1e6]), st.sampled_from([1e-3, 1.0, 1e3]),
       st.sampled_from([1e-6, 1.0]), st.floats(0.0, 3.0), st.floats(1e-3, 3.0))
def test_a_sure_certificate_is_one_the_filter_decides_outside(seed, gap, side, offset, size, pace, t_from, window):
    _check_sure_case(seed, gap, side, offset, size, pace, t_from, window)


def test_the_sure_certificate_property_reaches_its_assertions():
    # The property above reaches its assertions in few of its cases (13 of 600): these reach them in most. The
    # fourth node outside its circle by 1e-6 to 0.1 of the radius, the nodes hardly moving.
    cases = [(seed, gap, 1.0, offset, 1.0, 1e-6, 0.5, 1.0) for seed in range(10) for gap in (1e-6, 1e-3, 0.1)
             for offset in (0.0, 1e3)]
    assert sum(_check_sure_case(*case) for case in cases) >= 0.5 * len(cases)


def test_no_claim_of_a_certificate_whose_coefficients_overflow():
    # The quad of test_one_flip_by_hand in static corners, three nodes moving well under a metre in a window of
    # 1e-79 s (speeds near 1e79 m/s): the quartic coefficient is inf - inf = NaN, which `max` passes by, so the
    # bound alone would call an edge sure that is not Delaunay at the end. The update gives the mesh a new
    # triangulation gives.
    from topochannel.certificates import _below

    assert not _below(-1.0, 0.0, 0.0, 0.0, np.nan, 1.0, 0.0) and not _below(-1.0, np.inf, 0.0, 0.0, 0.0, 1.0, 0.0)
    assert _below(-1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.5) and not _below(-1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0)
    inner = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.1], [0.0, 2.0]])
    base = np.vstack([inner, corner_nodes(np.array([0.0, 0.0, 2.0, 2.0]), 6.0)])
    w = 1e-79
    vel = np.zeros_like(base)
    vel[:3] = np.array([[-0.5866634883537357, -0.6634159164631348], [0.15194500374349937, 0.6739034886529983],
                        [-0.1820673801823607, -0.6342798082951565]]) / w
    mesh = Mesh(base, np.zeros(len(base)))
    got = mesh.moved(base, vel, 0.0, w)
    want = Mesh(base + vel * w, np.zeros(len(base)))
    assert got is not None and _triangles(got) == _triangles(want)


def _lattice_case(rng, scale, offset):
    """Up to 90 nodes of a lattice of ``scale`` m (4 to 11 on a side), a fifth to all of them moving by half steps,
    in four static corners, ``offset`` m off the origin: many co-circular quads at the window's end, and rounding."""
    side = int(rng.integers(4, 12))
    pts = np.unique(rng.integers(0, side, (int(rng.integers(8, 90)), 2)).astype(float), axis=0)
    k = len(pts)
    pts = np.vstack([pts, corner_nodes(np.array([0.0, 0.0, side - 1.0, side - 1.0]), 3.0)])
    vel = np.where(rng.random((len(pts), 1)) < rng.choice([0.2, 0.5, 1.0]), rng.integers(-2, 3, pts.shape) * 0.5, 0.0)
    vel[k:] = 0.0
    return pts * scale + offset, vel * scale


@settings(derandomize=True, max_examples=400, deadline=None)
@given(st.integers(0, 10**6), st.sampled_from([1e-4, 1e-3, 1e-2, 1.0]), st.sampled_from([0.0, 1e2, 1e3, 1e4, 1e5]),
       st.sampled_from([0.5, 1.0, 1.5, 2.0]), st.booleans())
def test_passing_by_sure_edges_changes_no_bit(seed, scale, offset, t_to, on_mesh):
    # Lawson's pass with and without passing by the sure edges (sure_margin=inf visits every edge): the same rows,
    # rotations and neighbour entries, bit for bit. (A mark left from a flip on a slot since read from its other row
    # once made Lawson visit an edge from the higher row, and rotate rows differently.)
    base, vel = _lattice_case(np.random.default_rng(seed), scale, offset)
    mesh = Mesh(base, np.zeros(len(base)))
    on = mesh.points if on_mesh else None
    # The certificate way (collapse_from=-1): Lawson's pass then starts from a Delaunay mesh but for rounding. The
    # collapse way's Lawson pass makes most of the flips, in an order the visits left out change, so it gives the
    # same triangles in other rows (the test after this one).
    got = kinetic_update(mesh.simplices, mesh.neighbors, base, vel, 0.0, t_to, delaunay_on=on, collapse_from=-1)
    want = kinetic_update(mesh.simplices, mesh.neighbors, base, vel, 0.0, t_to, delaunay_on=on, sure_margin=np.inf,
                          collapse_from=-1)
    assert (got is None) == (want is None)
    if got is not None:
        assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])


def _road_case(rng):
    """Two rows of static nodes in line 0.6 m apart (a road's edges) and 5 to 40 nodes walking at 0.5-2 m/s in any
    direction, across the rows too, in four static corners 20 m out."""
    xs = np.arange(0.0, 30.0, 0.6)
    rows = np.vstack([np.c_[xs, np.zeros_like(xs)], np.c_[xs, np.full_like(xs, 8.0)]])
    k = int(rng.integers(5, 41))
    walkers = np.c_[rng.uniform(0.0, 30.0, k), rng.uniform(-4.0, 12.0, k)]
    pts = np.vstack([rows, walkers, corner_nodes(np.array([0.0, -4.0, 30.0, 12.0]), 20.0)])
    heading = rng.uniform(0.0, 2 * np.pi, k)
    vel = np.zeros_like(pts)
    vel[len(rows):len(rows) + k] = np.c_[np.cos(heading), np.sin(heading)] * rng.uniform(0.5, 2.0, (k, 1))
    return pts, vel


def _collapse_only(mesh, base, vel, t_from, t_to):
    """The collapse flips of a kinetic update alone, from ``mesh``: their count (-1 where they cannot follow a
    collapse) and the rows."""
    from topochannel.kinetic import FLIP_GUARD, _collapse_flips, _node_motion

    simp, nbr = mesh.simplices.copy(), mesh.neighbors.copy()
    bv = _node_motion(np.ascontiguousarray(base, dtype=float), np.ascontiguousarray(vel, dtype=float))
    n = len(simp)
    flips = _collapse_flips(simp, nbr, bv, float(t_from), float(t_to), 20 * n + 100, FLIP_GUARD * max(1.0, t_to),
                            np.zeros(n, dtype=np.int64), np.zeros(n, dtype=bool), np.ones(n, dtype=bool),
                            np.zeros((n, 3), dtype=bool))
    return flips, simp, nbr


@settings(derandomize=True, max_examples=150, deadline=None)
@given(st.integers(0, 10**6), st.sampled_from([0.5, 1.0, 2.0, 4.0]), st.booleans())
def test_the_collapse_way_gives_the_triangles_of_the_certificate_way(seed, t_to, lattice):
    # Every way of taking a mesh to t_to gives the one exactly Delaunay mesh (ties by the rule): the collapse way
    # wherever a certificate falls due (collapse_from=0), the default, and the certificate way.
    # Lattices: many co-circular quads at t_to, and nodes that meet on the way (then an update may refuse).
    rng = np.random.default_rng(seed)
    base, vel = _lattice_case(rng, 1.0, 0.0) if lattice else _road_case(rng)
    mesh = Mesh(base, np.zeros(len(base)))
    end = base + vel * t_to
    assume(len(np.unique(end, axis=0)) == len(end))
    want = _triangles(Mesh(end, np.zeros(len(base))))
    for way in (0, None, -1):
        got = kinetic_update(mesh.simplices, mesh.neighbors, base, vel, 0.0, t_to, delaunay_on=mesh.points,
                             collapse_from=way)
        assert got is not None or lattice
        if got is not None:  # the rows as they come (a Mesh made from them would settle them first)
            assert _row_triangles(got[0]) == want


def _near_pairs_case(seed):
    """5 to 59 nodes in 10 m, half of them 1e-15 to 1e-8 m from another node and moving as it does (to 1e-3 m/s),
    in four static corners 30 m out."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(5, 60))
    base = np.vstack([rng.uniform(0.0, 10.0, (n, 2)), corner_nodes(np.array([0.0, 0.0, 10.0, 10.0]), 30.0)])
    vel = np.vstack([rng.normal(0.0, 1.0, (n, 2)), np.zeros((4, 2))])
    k = n // 2
    base[:k] = base[k:2 * k] + rng.normal(0.0, 1.0, (k, 2)) * float(rng.choice([1e-15, 1e-12, 1e-8]))
    vel[:k] = vel[k:2 * k] + rng.normal(0.0, 1.0, (k, 2)) * float(rng.choice([0.0, 1e-12, 1e-3]))
    return base, vel


@settings(derandomize=True, max_examples=150, deadline=None)
@given(st.integers(0, 10**6), st.sampled_from([0.5, 2.0, 8.0]))
def test_updates_of_nearly_coinciding_nodes_give_the_triangles_of_a_new_triangulation(seed, t_to):
    # Where two nodes nearly coincide the float filter may decide an edge read from one of its rows and not from
    # the other; Lawson's pass may leave it undecided from the one, and the exact rounds read it from the other.
    # Seed 2263 over 2 s was such a case: the exact rounds took the filter's decided "flip" for "keep", and the
    # collapse way (whose Lawson pass makes most flips) returned a mesh that is not Delaunay.
    base, vel = _near_pairs_case(seed)
    end = base + vel * t_to
    assume(len(np.unique(base, axis=0)) == len(base) and len(np.unique(end, axis=0)) == len(end))
    mesh = Mesh(base, np.zeros(len(base)))
    want = _triangles(Mesh(end, np.zeros(len(base))))
    for way in (0, -1):
        got = kinetic_update(mesh.simplices, mesh.neighbors, base, vel, 0.0, t_to, collapse_from=way)
        assert got is None or _row_triangles(got[0]) == want
    carried = mesh.carried_to(end)
    assert carried is None or _row_triangles(carried.simplices) == want


@pytest.mark.parametrize("seed, t_to", [(2263, 2.0)])
def test_an_edge_the_filter_decides_from_its_lower_row_is_flipped_by_the_exact_rounds(seed, t_to):
    base, vel = _near_pairs_case(seed)
    mesh = Mesh(base, np.zeros(len(base)))
    want = _triangles(Mesh(base + vel * t_to, np.zeros(len(base))))
    for way in (0, None, -1):
        got = kinetic_update(mesh.simplices, mesh.neighbors, base, vel, 0.0, t_to, collapse_from=way)
        assert got is not None and _row_triangles(got[0]) == want


@settings(derandomize=True, max_examples=100, deadline=None)
@given(st.integers(0, 10**6), st.sampled_from([0.5, 1.0, 2.0, 4.0]))
def test_collapse_flips_keep_every_triangle_upright_where_walkers_cross_rows_in_line(seed, t_to):
    # A node reaching a row of nodes in line flattens every triangle it has on that row at once; the flip of one
    # waits for those beside it (COLLAPSE_TRIES). With 3 tries a fifth of these cases gave up (then the update
    # goes the certificate way); each follows its collapses here, and leaves every triangle upright at t_to with
    # its neighbour entries in step.
    rng = np.random.default_rng(seed)
    base, vel = _road_case(rng)
    mesh = Mesh(base, np.zeros(len(base)))
    flips, simp, nbr = _collapse_only(mesh, base, vel, 0.0, t_to)
    assert flips >= 0
    p = base + vel * t_to
    a, b, c = p[simp[:, 0]], p[simp[:, 1]], p[simp[:, 2]]
    assert (((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]) > 0).all()
    assert not np.array_equal(simp, mesh.simplices) or flips == 0
    for t in range(len(simp)):
        for i in range(3):
            n = nbr[t, i]
            if n >= 0:
                assert list(nbr[n]).count(t) == 1


def test_a_collapse_flips_the_edge_across_its_middle_node_by_hand():
    # Nodes 0 = (0, 0) and 1 = (2, 0) static, 3 = (1, -1.5) static below, 2 = (1, 1) moving down at 1 m/s: it
    # reaches edge 0-1 at t = 1 s, its middle. Triangle (0, 1, 2) collapses there and edge 0-1 gives way to 2-3.
    # (The certificate way flips that edge at 1/3 s, where node 2 enters the circle through 0, 1, 3: centre
    # (1, -5/12), radius 13/12, top at 2/3 m.)
    inner = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [1.0, -1.5]])
    pts = np.vstack([inner, corner_nodes(np.array([0.0, -1.5, 2.0, 1.0]), 6.0)])
    vel = np.zeros_like(pts)
    vel[2] = (0.0, -1.0)
    mesh = Mesh(pts, np.zeros(len(pts)))
    assert mesh.find_triangle([0, 1, 2]) >= 0 and mesh.find_triangle([0, 1, 3]) >= 0
    flips, simp, _ = _collapse_only(mesh, pts, vel, 0.0, 0.9)
    assert flips == 0 and np.array_equal(simp, mesh.simplices)
    flips, simp, _ = _collapse_only(mesh, pts, vel, 0.0, 1.2)
    assert flips == 1
    assert _row_triangles(simp) - _triangles(mesh) == {(0, 2, 3), (1, 2, 3)}
    for way in (0, -1):  # both ways, the mesh at 0.5 s and at 1.2 s
        for t in (0.5, 1.2):
            rows = kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, 0.0, t, collapse_from=way)
            got = Mesh(pts + vel * t, np.zeros(len(pts)), triangulation=rows)
            assert got.find_triangle([0, 2, 3]) >= 0 and got.find_triangle([1, 2, 3]) >= 0


def test_collapse_from_not_an_integer_from_minus_one_is_refused():
    mesh = Mesh(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.2]]), np.zeros(4))
    for bad in (-2, 0.5, True):
        with pytest.raises(ValueError, match="collapse_from must be an integer >= -1"):
            kinetic_update(mesh.simplices, mesh.neighbors, mesh.points, np.zeros((4, 2)), 0.0, 1.0,
                           collapse_from=bad)


def test_exact_rounds_run_out_after_the_collapse_way_go_the_certificate_way():
    # A road-like scene over 8 s: the collapse way leaves 39 undecided edges, more than the exact rounds take
    # (EXACT_ROUNDS, 32); the certificate way settles in 15 rounds. The update then goes that way.
    rng = np.random.default_rng(4261)
    rng.choice([0.5, 1.0, 2.0, 4.0, 8.0])
    base, vel = _road_case(rng)
    mesh = Mesh(base, np.zeros(len(base)))
    want = _triangles(Mesh(base + vel * 8.0, np.zeros(len(base))))
    for way in (0, None, -1):
        got = kinetic_update(mesh.simplices, mesh.neighbors, base, vel, 0.0, 8.0, collapse_from=way)
        assert got is not None and _row_triangles(got[0]) == want


def test_sure_margin_below_the_rounding_is_refused():
    mesh = Mesh(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.2]]), np.zeros(4))
    still = np.zeros((4, 2))
    for bad in (0.0, 1e-13, np.nan):
        with pytest.raises(ValueError, match="sure_margin"):
            kinetic_update(mesh.simplices, mesh.neighbors, mesh.points, still, 0.0, 1.0, sure_margin=bad)


def test_a_node_on_a_hull_edge_line_fails_the_hull_check_from_a_mesh_too():
    # Corners of a square, the midpoint of its bottom side (a hull node in line with two others) and a node inside
    # moving: the update gives up (the caller triangulates), with the mesh's points given or not.
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [1.0, 0.0], [1.0, 1.0], [0.5, 1.5]])
    mesh = Mesh(pts, np.zeros(len(pts)))
    vel = np.zeros_like(pts)
    vel[5] = (0.1, 0.0)
    for on in (None, mesh.points):
        assert kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 1.0, delaunay_on=on) is None
    # Without the midpoint the same motion goes through, and gives the mesh a new triangulation gives.
    keep = [0, 1, 2, 3, 5, 6]
    mesh = Mesh(pts[keep], np.zeros(len(keep)))
    got = mesh.moved(pts[keep], vel[keep], 0.0, 1.0)
    assert got is not None and _triangles(got) == _triangles(Mesh(pts[keep] + vel[keep], np.zeros(len(keep))))


# Claims on sure edges carried along a chain of moves (Mesh.moved, SureEdges)


def _flip_quad() -> np.ndarray:
    """The nodes of test_one_flip_by_hand: the quad (0, 0), (2, 0), (2, 2.1), (0, 2) in static corners 5 m out."""
    inner = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.1], [0.0, 2.0]])
    return np.vstack([inner, corner_nodes(np.array([0.0, 0.0, 2.0, 2.0]), 5.0)])


def _chain(base, vel, times, carry: bool):
    """The meshes of a chain of moves from the mesh of ``base`` through ``times``, with claims carried (from any
    size) or none; a move that gives up ends the chain."""
    from unittest import mock

    import topochannel.mesh as mesh_module

    out = []
    with mock.patch.object(mesh_module, "SURE_CARRY_MIN_NODES", 0 if carry else 10**9):
        mesh, t_from = Mesh(base, np.zeros(len(base))), 0.0
        for t in times:
            mesh = mesh.moved(base, vel, t_from, t)
            if mesh is None:
                break
            out.append(mesh)
            t_from = t
    return out


@settings(derandomize=True, max_examples=250, deadline=None)
@given(st.integers(0, 10**6), st.sampled_from([1e-3, 1e-2, 1.0]), st.sampled_from([0.0, 1e3, 1e5]),
       st.lists(st.sampled_from([1e-4, 0.01, 0.3, 0.9, 1.2, 2.5]), min_size=2, max_size=5), st.booleans())
def test_claims_carried_along_a_chain_change_no_bit(seed, scale, offset, gaps, lattice):
    # A chain of moves with each mesh's claims handed to the next and without them: the same rows, rotations and
    # neighbour entries at every step, bit for bit, on lattices (co-circular quads, Lawson's flips after the
    # certificates') and on scattered nodes.
    rng = np.random.default_rng(seed)
    if lattice:
        base, vel = _lattice_case(rng, scale, offset)
    else:
        k = int(rng.integers(10, 80))
        inner = rng.uniform(0.0, 10.0, (k, 2))
        base = np.vstack([inner, corner_nodes(np.array([0.0, 0.0, 10.0, 10.0]), 4.0)]) * scale + offset
        vel = np.where(rng.random((len(base), 1)) < 0.5, rng.normal(0.0, 0.4, base.shape), 0.0) * scale
        vel[k:] = 0.0
    times = np.cumsum(gaps) / max(scale, 1e-2) * scale
    got, want = _chain(base, vel, times, True), _chain(base, vel, times, False)
    assert len(got) == len(want)
    for a, b in zip(got, want):
        assert np.array_equal(a.simplices, b.simplices) and np.array_equal(a.neighbors, b.neighbors)


def test_chain_claims_are_used_unread_and_held_to_their_motion():
    # The quad of test_one_flip_by_hand: under `slow` node 0 creeps (every quad with it moves, and stays Delaunay
    # for seconds), under `fast` node 2 also moves down at 1 m/s and edge 1-3 gives way to 0-2 at 0.1 s.
    from unittest import mock

    import topochannel.mesh as mesh_module
    from topochannel.kinetic import SureEdges

    base = _flip_quad()
    slow = np.zeros_like(base)
    slow[0] = (1e-3, 0.0)
    with mock.patch.object(mesh_module, "SURE_CARRY_MIN_NODES", 0):
        mesh = Mesh(base, np.zeros(len(base)))
        first = mesh.moved(base, slow, 0.0, 0.05)
        (_, _), t_mesh, sure = first.__dict__["_sure"]
        edge = first.find_triangle([0, 1, 3])
        assert t_mesh == 0.05 and edge >= 0
        # Edge 1-3 is claimed sure for the second after the move (its slot in the lower of its two rows).
        slot = [(t, i) for t in range(len(first.simplices)) for i in range(3)
                if set(first.simplices[t]) - {first.simplices[t, i]} == {1, 3} and first.neighbors[t, i] > t]
        (t13, i13), = slot
        assert sure.times[t13, i13] == 0.05 + tc.kinetic.SURE_AHEAD
        assert sure.rows[t13] and sure.rows[first.neighbors[t13, i13]]
        # A claim is taken unread: a false one keeps edge 1-3 past the time it gives way (not Delaunay).
        fast = slow.copy()
        fast[2] = (0.0, -1.0)
        lie = SureEdges(np.full(first.simplices.shape, 10.0), np.ones(len(first.simplices), dtype=np.bool_))
        shifted = first.points - fast * 0.05  # positions at time 0 under `fast`, so that `first` is at 0.05
        held = kinetic_update(first.simplices, first.neighbors, shifted, fast, 0.05, 0.2, sure_in=lie)
        assert held is not None and (0, 1, 3) in {tuple(sorted(r)) for r in held[0]}
        # Through Mesh.moved the claims are held to the motion that made them: under `fast` they are not read, nor
        # under `slow` changed in place since.
        want = Mesh(shifted + fast * 0.2, np.zeros(len(base)))
        got = first.moved(shifted, fast, 0.05, 0.2)
        assert got is not None and _triangles(got) == _triangles(want) and got.find_triangle([0, 1, 2]) >= 0
        slow[2] = (0.0, -1.0)  # in place: now `fast`
        got = first.moved(shifted, slow, 0.05, 0.2)
        assert got is not None and _triangles(got) == _triangles(want)
        first.end_chain()
        assert "_sure" not in first.__dict__
        assert _triangles(first.moved(shifted, fast, 0.05, 0.2)) == _triangles(want)


def test_sure_edges_of_the_wrong_shape_are_refused_and_a_restricted_update_claims_nothing():
    from topochannel.kinetic import SureEdges

    pts = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [1.0, 1.1]])
    mesh = Mesh(pts, np.zeros(len(pts)))
    vel = np.zeros_like(pts)
    vel[4] = (0.1, 0.0)
    t = len(mesh.simplices)
    bad = [SureEdges(np.zeros((t + 1, 3)), np.zeros(t + 1, dtype=np.bool_)),
           SureEdges(np.zeros((t, 3), dtype=np.float32), np.zeros(t, dtype=np.bool_)),
           SureEdges(np.zeros((t, 3)), np.zeros(t, dtype=np.int8))]
    for sure in bad:
        for key in ("sure_in", "sure_out"):
            with pytest.raises(ValueError, match=key):
                kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 1.0, **{key: sure})
    out = SureEdges(np.zeros((t, 3)), np.ones(t, dtype=np.bool_))
    with pytest.raises(ValueError, match="share memory"):
        kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 1.0, sure_in=out, sure_out=out)
    full = kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 1.0, sure_out=out)
    assert full is not None and np.isfinite(out.times).any()
    part = kinetic_update(mesh.simplices, mesh.neighbors, pts, vel, 0.0, 1.0, rows=np.ones(t, dtype=np.bool_),
                          sure_out=out)
    assert part is not None and np.all(out.times == -np.inf) and not out.rows.any()


def test_a_plan_is_the_same_with_and_without_chain_claims():
    # A road among scattered nodes, past the size from which plans carry claims: the same channels, events and path
    # either way (the regression tests' scenes are below that size).
    from unittest import mock

    import topochannel.mesh as mesh_module

    scene, ego, goal = road_scene(3, n_pedestrians=55, length=100.0, width=10.0, spacing=0.6)
    rng = np.random.default_rng(7)
    extra = rng.uniform([-20.0, -30.0], [120.0, -4.0], (700, 2))
    extra = np.vstack([extra, extra[:300] * [1.0, -1.0] + [0.0, 10.0]])
    vel = np.where(rng.random((len(extra), 1)) < 0.2, rng.normal(0.0, 0.5, extra.shape), 0.0)
    big = tc.Scene(np.vstack([scene.positions, extra]), np.vstack([scene.velocities, vel]),
                   np.concatenate([scene.radii, np.full(len(extra), 0.3)]),
                   list(scene.kinds) + ["dynamic"] * len(extra), area=np.array([-25.0, -35.0, 125.0, 45.0]),
                   walls=scene.walls)
    assert big.n >= mesh_module.SURE_CARRY_MIN_NODES
    in_force = []  # per move, the claims it was given that reach its end (so the plan below does read some)
    update = mesh_module._update

    def counted(*args, **kw):
        sure = kw.get("sure_in")
        in_force.append(0 if sure is None else int(((sure.times >= args[5]) & sure.rows[:, None]).sum()))
        return update(*args, **kw)

    with mock.patch.object(mesh_module, "_update", counted):
        with_claims = tc.plan(big, ego, goal)
    assert max(in_force) > 0
    with mock.patch.object(mesh_module, "SURE_CARRY_MIN_NODES", 10**9):
        without = tc.plan(big, ego, goal)
    assert len(with_claims.segments) >= 2
    assert digest(with_claims) == digest(without)


@settings(derandomize=True, max_examples=200, deadline=None)
@given(st.integers(0, 10**6), st.sampled_from([1e-3, 1.0]), st.sampled_from([0.0, 1e4]),
       st.lists(st.sampled_from([1e-4, 0.3, 1.0, 1.5]), min_size=2, max_size=4), st.booleans())
def test_every_claim_holds_through_its_time_between_rows_as_they_were(seed, scale, offset, gaps, from_mesh):
    # Along a chain of kinetic updates handing on their claims: a row marked as no flip's is the row the update
    # started from, and every claimed edge (between two marked rows) is found Delaunay by the float filter at the
    # update's end, at its claimed time and halfway, on lattices (many co-circular quads: Lawson's and the
    # exact rounds' flips after the certificates').
    from topochannel.kinetic import SureEdges
    from topochannel.predicates import incircle_filter

    base, vel = _lattice_case(np.random.default_rng(seed), scale, offset)
    mesh = Mesh(base, np.zeros(len(base)))
    simp, nbr = mesh.simplices.copy(), mesh.neighbors.copy()
    sure, t_from = None, 0.0
    for t_to in np.cumsum(gaps):
        out = SureEdges.empty(len(simp))
        on = base + vel * t_from if from_mesh else None
        res = kinetic_update(simp, nbr, base, vel, t_from, t_to, delaunay_on=on, sure_in=sure, sure_out=out)
        if res is None:
            break
        assert np.array_equal(res[0][out.rows], simp[out.rows])
        claimed = 0
        for t, i in zip(*np.nonzero(out.times >= t_to)):
            n = res[1][t, i]
            if not (out.rows[t] and out.rows[n]):
                continue  # a claim of an edge a flip changed: out of force
            claimed += 1
            assert n > t
            a, b, c = res[0][t, i], res[0][t, (i + 1) % 3], res[0][t, (i + 2) % 3]
            d = (set(res[0][n]) - {b, c}).pop()
            for when in (t_to, 0.5 * (t_to + out.times[t, i]), out.times[t, i]):
                p = base + vel * when
                assert incircle_filter(*p[a], *p[b], *p[c], *p[d]) == -1
        simp, nbr, sure, t_from = res[0], res[1], out, t_to


def test_rows_lawson_rewrites_lose_their_claims():
    # A triangulation with one static edge turned the wrong way (not Delaunay) and a node moving elsewhere: no
    # certificate flips that edge (four static nodes), Lawson's pass does. Its two rows are not marked, the rows
    # around the moving node are, and the claims in force are on rows as they were.
    from topochannel.kinetic import SureEdges, _flip

    rng = np.random.default_rng(3)
    inner = rng.uniform(0.0, 10.0, (40, 2))
    pts = np.vstack([inner, corner_nodes(np.array([0.0, 0.0, 10.0, 10.0]), 4.0)])
    mesh = Mesh(pts, np.zeros(len(pts)))
    vel = np.zeros_like(pts)
    vel[0] = (0.05, 0.0)
    simp, nbr = mesh.simplices.copy(), mesh.neighbors.copy()
    moving = int((simp == 0).any(axis=1).sum())  # rows of node 0
    far = [(t, i) for t in range(len(simp)) for i in range(3)
           if nbr[t, i] > t and not np.isin(simp[[t, nbr[t, i]]], [0, 40, 41, 42, 43]).any()]
    t, i = far[0]
    n = int(nbr[t, i])
    _flip(simp, nbr, t, i)
    out = SureEdges.empty(len(simp))
    res = kinetic_update(simp, nbr, pts, vel, 0.0, 0.5, sure_out=out)
    assert res is not None and _triangles(Mesh(pts + vel * 0.5, np.zeros(len(pts)))) == {
        tuple(sorted(r)) for r in res[0]}
    assert not out.rows[t] and not out.rows[n]
    assert np.array_equal(res[0][out.rows], simp[out.rows]) and out.rows.sum() >= len(simp) - 2 - moving
    assert np.isfinite(out.times[out.rows]).any()


def _planted(mesh):
    """``mesh`` (made by a move) with every claim it keeps for the next move made false: every edge sure for ever."""
    sure = mesh.__dict__["_sure"][2]
    sure.times[:] = 1e9
    sure.rows[:] = True
    return mesh


def test_claims_are_not_read_under_another_motion_time_or_direction():
    # Claims planted false on a mesh made by a zero-length move (the mesh at 0 under either motion) of the quad of
    # test_one_flip_by_hand: each move that must not read them still gives the mesh a new triangulation gives, and
    # the one move that reads them (the same motion, from the mesh's own time on) keeps edge 1-3 past its flip.
    from unittest import mock

    import topochannel.mesh as mesh_module
    from topochannel.kinetic import SureEdges

    base = _flip_quad()
    slow = np.zeros_like(base)
    slow[0] = (1e-3, 0.0)
    fast = slow.copy()
    fast[2] = (0.0, -1.0)  # edge 1-3 gives way to 0-2 at 0.1 s
    with mock.patch.object(mesh_module, "SURE_CARRY_MIN_NODES", 0):
        start = Mesh(base, np.zeros(len(base)))

        def at(vel, t):
            return _triangles(Mesh(base + vel * t, np.zeros(len(base))))

        held = _planted(start.moved(base, fast, 0.0, 0.0)).moved(base, fast, 0.0, 0.2)
        assert (0, 1, 3) in _triangles(held) and (0, 1, 3) not in at(fast, 0.2)  # read: the lie is kept
        assert _triangles(_planted(start.moved(base, slow, 0.0, 0.0)).moved(base, fast, 0.0, 0.2)) == at(fast, 0.2)
        vel = slow.copy()
        first = _planted(start.moved(base, vel, 0.0, 0.0))
        vel[2] = (0.0, -1.0)  # the caller's array changed in place since the move
        assert _triangles(first.moved(base, vel, 0.0, 0.2)) == at(fast, 0.2)
        # From another time than the mesh's own (a move whose start the caller misstates): as with no claims.
        later = _planted(start.moved(base, fast, 0.0, 0.0))
        plain = start.moved(base, fast, 0.0, 0.0)
        plain.end_chain()
        assert _triangles(later.moved(base, fast, 0.05, 0.2)) == _triangles(plain.moved(base, fast, 0.05, 0.2))
        assert (0, 1, 3) not in _triangles(plain.moved(base, fast, 0.05, 0.2))
        # Back in time: node 2 moving up from below the circle (edge 0-2 until 0.1 s, 1-3 after), the mesh at
        # 0.2 s moved back to 0 (a claim holds from its update's start on).
        up = np.zeros_like(base)
        up[2] = (0.0, 1.0)
        low = base.copy()
        low[2] = (2.0, 1.9)
        mid = _planted(Mesh(low, np.zeros(len(base))).moved(low, up, 0.0, 0.2))
        assert (0, 1, 3) in _triangles(mid)
        got = mid.moved(low, up, 0.2, 0.0)
        assert got is not None and _triangles(got) == _triangles(Mesh(low, np.zeros(len(base))))
        assert (0, 1, 2) in _triangles(got)
        # The same by kinetic_update itself, given the false claims: not read back in time, and none made.
        out = SureEdges.empty(len(mid.simplices))
        res = kinetic_update(mid.simplices, mid.neighbors, low, up, 0.2, 0.0, sure_in=mid.__dict__["_sure"][2],
                             sure_out=out)
        assert res is not None and {tuple(sorted(r)) for r in res[0]} == _triangles(got)
        assert np.all(out.times == -np.inf) and not out.rows.any()


def test_a_claims_buffer_comes_out_as_the_update_finds_it_whatever_it_held():
    # sure_out given full of claims that are false for these rows: every slot the update does not claim comes out
    # with none, and the rows mark only rows no flip rewrote.
    from topochannel.kinetic import SureEdges

    base = _flip_quad()
    vel = np.zeros_like(base)
    vel[2] = (0.0, -1.0)
    mesh = Mesh(base, np.zeros(len(base)))
    t = len(mesh.simplices)
    clean = SureEdges.empty(t)
    dirty = SureEdges(np.full((t, 3), np.inf), np.ones(t, dtype=np.bool_))
    a = kinetic_update(mesh.simplices, mesh.neighbors, base, vel, 0.0, 0.2, sure_out=clean)
    b = kinetic_update(mesh.simplices, mesh.neighbors, base, vel, 0.0, 0.2, sure_out=dirty)
    assert a is not None and b is not None and np.array_equal(a[0], b[0])
    assert np.array_equal(clean.times, dirty.times) and np.array_equal(clean.rows, dirty.rows)
    assert not clean.rows.all() and not np.isinf(clean.times).all() and not (clean.times == np.inf).any()


@pytest.mark.parametrize("why", ["max_due", "hull"])
def test_an_update_that_gives_up_claims_nothing(why):
    # An update that returns None (more certificates fall due than max_due allows; a hull node moves) leaves
    # sure_out claiming nothing, whatever it held and whatever claims it was given: no rows of a result to claim.
    from topochannel.kinetic import SureEdges

    rng = np.random.default_rng(3)
    inner = rng.uniform(0.0, 10.0, (200, 2))
    base = np.vstack([inner, corner_nodes(np.array([0.0, 0.0, 10.0, 10.0]), 3.0)])
    vel = np.zeros_like(base)
    vel[:200] = rng.normal(0.0, 1.0, (200, 2))
    mesh = Mesh(base, np.zeros(len(base)))
    t = len(mesh.simplices)
    given = SureEdges(np.full((t, 3), np.inf), np.ones(t, dtype=np.bool_))  # every edge claimed: all read unread
    given.rows[: t // 2] = False  # but the first half of the rows, whose edges the pass reads
    out = SureEdges(np.full((t, 3), 7.0), np.ones(t, dtype=np.bool_))
    if why == "hull":
        vel[-1] = (0.1, 0.0)
        got = kinetic_update(mesh.simplices, mesh.neighbors, base, vel, 0.0, 0.5, sure_in=given, sure_out=out)
    else:
        got = kinetic_update(mesh.simplices, mesh.neighbors, base, vel, 0.0, 0.5, max_due=0, collapse_from=-1,
                             sure_in=given, sure_out=out)
    assert got is None
    assert np.all(out.times == -np.inf) and not out.rows.any()
    # The same update allowed to go on claims edges (so the buffer is one it writes to).
    assert kinetic_update(mesh.simplices, mesh.neighbors, base, vel * (why == "max_due"), 0.0, 0.5,
                          sure_out=out) is not None
    assert out.rows.any()


@settings(derandomize=True, max_examples=300, deadline=None)
@given(st.lists(st.tuples(_coef, _coef), min_size=1, max_size=12))
def test_the_coordinate_bound_is_numpys(rows):
    # kinetic._abs_max stands for np.abs(a).max() in the update's coordinate bound: the same value, NaN included.
    from topochannel.kinetic import _abs_max

    a = np.array(rows, dtype=float)
    want, got = np.abs(a).max(), _abs_max(a)
    assert want == got or (np.isnan(want) and np.isnan(got))


def test_kinetic_update_and_settle_refuse_rows_and_points_they_cannot_read():
    # Was: ids past the arrays read by the compiled flips (garbage, or a crash), (T, 2) rows taken, text read as
    # numbers, fractions truncated, NaN times making no update, and numba's own errors for settle's dtypes.
    pts = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 4.0], [4.0, 4.0], [2.0, 2.1]])
    mesh = Mesh(pts, np.zeros(len(pts)))
    simp, nbr, still = mesh.simplices, mesh.neighbors, np.zeros_like(pts)
    t = len(simp)
    far, lost = simp.copy(), nbr.copy()
    far[0, 0], lost[0, 0] = 5, t
    cases = [
        ((far, nbr, pts, still), {}, r"simplices must be ids of the 5 nodes, in \[0, 5\), got 0..5"),
        ((simp, lost, pts, still), {}, rf"neighbors must be ids of the {t} triangles or -1, in \[-1, {t}\)"),
        ((simp[:, :2], nbr, pts, still), {}, r"simplices must be a \(K, 3\) array"),
        ((simp, nbr[:1], pts, still), {}, rf"neighbors must be a \({t}, 3\) array"),
        ((simp + 0.5, nbr, pts, still), {}, "simplices must be integer ids"),
        ((simp, nbr, pts.astype(str), still), {}, "base must be numbers, got text"),
        ((simp, nbr, pts * np.nan, still), {}, "base must be finite"),
        ((simp, nbr, pts, still[:2]), {}, r"velocities must be a \(5, 2\) array"),
        ((simp, nbr, pts, still), {"delaunay_on": pts[:3]}, r"delaunay_on must be a \(5, 2\) array"),
        ((simp, nbr, pts, still), {"max_flips": "9"}, "max_flips must be None or a whole number >= 0"),
        ((simp, nbr, pts, still), {"max_due": -1}, "max_due must be None or a whole number >= 0, got -1"),
        ((simp, nbr, pts, still), {"rows": np.full(t, 0.5)}, rf"rows must be a \({t},\) bool mask of the triangles, "
                                                               "got float64"),
    ]
    for args, kw, word in cases:
        with pytest.raises(QueryError, match=word):
            kinetic_update(*args, 0.0, 1.0, **kw)
    for t_to in (np.nan, "1", None):
        with pytest.raises(QueryError, match="t_to must be a finite number"):
            kinetic_update(simp, nbr, pts, still, 0.0, t_to)
    from topochannel.kinetic import SureEdges, settle

    with pytest.raises(QueryError, match="n_triangles must be a whole number >= 0, got -1"):
        SureEdges.empty(-1)
    fixed = simp.copy()
    fixed.flags.writeable = False
    for rows, word in ((simp.astype(float), "got a float64 array"), (fixed, "got a read-only int64 array"),
                       (simp.tolist(), "got list")):
        with pytest.raises(QueryError, match="simplices must be a writable C-contiguous int64 array .* " + word):
            settle(rows, nbr.copy(), pts)
    for rows, links, points, word in ((far, nbr.copy(), pts, "simplices must be ids of the 5 nodes"),
                                      (simp.copy(), lost, pts, "neighbors must be ids of"),
                                      (simp.copy(), nbr.copy(), pts[:3], "simplices must be ids of the 3 nodes"),
                                      (simp.copy(), nbr.copy(), pts * np.nan, "points must be finite")):
        with pytest.raises(QueryError, match=word):
            settle(rows, links, points)
    # What they take, they do as before: the mesh's own rows settle with no flip and update to themselves.
    rows, links = simp.copy(), nbr.copy()
    assert settle(rows, links, pts) == 0 and np.array_equal(rows, simp)
    same = kinetic_update(simp.tolist(), nbr.astype(np.int32), pts.tolist(), still, 0.0, 1.0)
    assert same is not None and np.array_equal(same[0], simp) and np.array_equal(same[1], nbr)
