"""Mesh: orientation and adjacency of the triangulation, portals by hand, point location, corner nodes, dual
positions by the Target Attraction Principle, and walls."""

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from topochannel.examples import road_scene
from topochannel.geometry import in_triangles, nearest_clear_points
from topochannel.mesh import Mesh, MeshError, corner_nodes
from topochannel.predicates import orient2d, orient2d_float


def _random_mesh(seed=3, n=60):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0, 20, (n, 2))
    return Mesh(pts, rng.uniform(0, 0.5, n))


def test_simplices_counter_clockwise():
    mesh = _random_mesh()
    p = mesh.triangle_points()
    assert np.all(orient2d(p[:, 0], p[:, 1], p[:, 2]) > 0)


def test_neighbors_share_edge_i_and_opposite_vertices():
    mesh = _random_mesh()
    simp, nbr, opp = mesh.simplices, mesh.neighbors, mesh.opposite
    hull = 0
    for t in range(mesh.n_triangles):
        for i in range(3):
            n = nbr[t, i]
            edge = {simp[t, (i + 1) % 3], simp[t, (i + 2) % 3]}
            if n < 0:
                hull += 1
                assert opp[t, i] == -1
                continue
            assert edge <= set(simp[n])
            j = int(np.flatnonzero(nbr[n] == t)[0])
            assert {simp[n, (j + 1) % 3], simp[n, (j + 2) % 3]} == edge  # n's edge j is the same edge
            assert opp[t, i] == simp[n, j] and opp[t, i] not in simp[t]
    assert hull >= 3
    # Each interior edge appears twice, each hull edge once.
    assert 2 * len(mesh.edges) == 3 * mesh.n_triangles + hull


@settings(derandomize=True, max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 300), st.booleans())
def test_edges_are_every_triangle_side_once_in_order(seed, n, lattice):
    # Against numpy's own derivation: each triangle's three sides as (lower, higher) ids, made unique and sorted.
    # Random node ids (a permutation), so that row order and id order have nothing to do with each other; lattices
    # give nodes of high degree (many higher ids to order) and co-circular quads.
    rng = np.random.default_rng(seed)
    pts = rng.integers(0, 12, (n, 2)).astype(float) if lattice else rng.uniform(0, 10, (n, 2))
    pts = rng.permutation(np.unique(pts, axis=0))
    mesh = Mesh(np.vstack([pts, corner_nodes(np.array([0.0, 0.0, 12.0, 12.0]), 2.0)]), np.zeros(len(pts) + 4))
    s = mesh.simplices
    sides = np.concatenate([s[:, [1, 2]], s[:, [2, 0]], s[:, [0, 1]]])
    expected = np.unique(np.sort(sides, axis=1), axis=0)
    assert mesh.edges.dtype == np.int64 and np.array_equal(mesh.edges, expected)


def test_portal_widths_ends_and_locate_by_hand():
    # Right triangle with legs 3 and 4; radii 0.1, 0.2, 0.3.
    pts = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 4.0]])
    mesh = Mesh(pts, np.array([0.1, 0.2, 0.3]))
    assert mesh.n_triangles == 1
    t = 0
    want = {0: 5 - 0.5, 1: 4 - 0.4, 2: 3 - 0.3}  # edge opposite node v: hypotenuse, vertical leg, bottom leg
    for i in range(3):
        assert mesh.portal_widths[t, i] == pytest.approx(want[int(mesh.simplices[t, i])])
    # Leaving through the hypotenuse (towards +x+y), the node at (0, 4) is on the left, (3, 0) on the right.
    side = int(np.flatnonzero(mesh.simplices[t] == 0)[0])
    left, right = mesh.portal_ends([t], [side])
    assert (int(left[0]), int(right[0])) == (2, 1)
    assert mesh.locate([0.5, 0.5]) == 0
    assert mesh.locate([3.0, 3.0]) == -1
    assert mesh.locate(np.array([[0.5, 0.5], [10.0, 0.0]])).tolist() == [0, -1]
    assert mesh.find_triangle([2, 0, 1]) == 0 and mesh.find_triangle([0, 1, 1]) == -1
    assert mesh.find_triangle(np.array([2.0, 0.0, 1.0])) == 0
    # Not three ids: refused by name (two gave Python's unpacking error, four were read as their first three).
    for bad in ([0, 1], [2, 0, 1, 3], [0.5, 1, 2], [np.inf, 1, 2], [1e20, 1, 2], [np.nan, 1, 2], ["a", "b", "c"],
                None):
        with pytest.raises(MeshError, match="nodes must be three node ids"):
            mesh.find_triangle(bad)


@settings(derandomize=True, max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 80), st.sampled_from([1e-3, 1.0, 1e4]))
def test_locate_by_walking_gives_the_scan_of_every_row(seed, n, scale):
    # Random nodes, some on a grid (rows in line, co-circular quads); points inside, on edges and nodes, a hair off
    # them, and outside: the walk (or the scan it falls back to) gives what reading every row gives.
    from topochannel.mesh import _locate_scan

    rng = np.random.default_rng(seed)
    pts = np.vstack([rng.uniform(0, 10, (n, 2)), rng.integers(0, 4, (n // 2, 2)) * 2.5])
    pts = np.unique(pts, axis=0) * scale
    assume(len(pts) >= 3 and abs(np.linalg.matrix_rank(pts - pts[0])) == 2)
    mesh = Mesh(pts, np.zeros(len(pts)))
    e = mesh.edges[rng.integers(0, len(mesh.edges), 20)]
    w = rng.uniform(0, 1, (20, 1))
    on_edges = pts[e[:, 0]] * w + pts[e[:, 1]] * (1 - w)
    q = np.vstack([rng.uniform(-1, 11, (40, 2)) * scale, on_edges, on_edges + rng.normal(0, 1e-12 * scale, (20, 2)),
                   pts[rng.integers(0, len(pts), 10)]])
    got = mesh.locate(q)
    want = [_locate_scan(mesh.points, mesh.simplices, x, y) for x, y in q]
    assert got.tolist() == want
    assert (got >= 0).sum() > 0


def test_corner_nodes_by_hand_and_outside_area():
    area = np.array([0.0, 0.0, 40.0, 10.0])
    c = corner_nodes(area, 5.0)  # 25% of the larger side is 10 m > 5 m
    assert np.allclose(c, [[-10, -10], [50, -10], [50, 20], [-10, 20]])
    c = corner_nodes(np.array([0.0, 0.0, 4.0, 4.0]), 5.0)
    assert np.allclose(c, [[-5, -5], [9, -5], [9, 9], [-5, 9]])


def test_corner_nodes_put_every_area_point_in_the_mesh():
    scene, ego, goal = road_scene(2)
    pts = np.vstack([scene.positions, corner_nodes(scene.area, 5.0)])
    mesh = Mesh(pts, np.zeros(len(pts)))
    a = scene.area
    gx, gy = np.meshgrid(np.linspace(a[0], a[2], 15), np.linspace(a[1], a[3], 9))
    assert np.all(mesh.locate(np.column_stack([gx.ravel(), gy.ravel()])) >= 0)
    c = pts[-4:]
    assert np.all((c[:, 0] < a[0]) | (c[:, 0] > a[2])) and np.all((c[:, 1] < a[1]) | (c[:, 1] > a[3]))


def test_nearest_clear_point_by_hand():
    tri = np.array([[[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]]])
    clr = np.full((1, 3), 0.5)
    # Goal inside and clear: the goal itself.
    assert np.allclose(nearest_clear_points(tri, clr, np.array([1.0, 1.0])), [[1.0, 1.0]])
    # Goal beyond the vertex (4, 0): the disc of 0.5 around it pushes the point to (3.5, 0) on the bottom
    # edge.
    assert np.allclose(nearest_clear_points(tri, clr, np.array([5.0, -1.0])), [[3.5, 0.0]], atol=1e-9)
    # Goal straight below the bottom edge: its foot.
    assert np.allclose(nearest_clear_points(tri, clr, np.array([2.0, -3.0])), [[2.0, 0.0]])
    # A triangle too small for the clearance has no clear point.
    assert np.all(np.isnan(nearest_clear_points(tri * 0.1, clr, np.array([0.1, 0.1]))))


@settings(derandomize=True, max_examples=120, deadline=None)
@given(st.lists(st.floats(-3, 3), min_size=6, max_size=6), st.lists(st.floats(0, 1.5), min_size=3, max_size=3),
       st.floats(-5, 5), st.floats(-5, 5))
def test_nearest_clear_point_beats_every_clear_sample(coords, clearance, qx, qy):
    tri = np.array(coords).reshape(1, 3, 2)
    area = orient2d_float(tri[:, 0], tri[:, 1], tri[:, 2])[0]
    assume(abs(area) > 0.5)
    if area < 0:
        tri = tri[:, [0, 2, 1]]
    clr, q = np.array([clearance]), np.array([qx, qy])
    got = nearest_clear_points(tri, clr, q)[0]
    # Clear samples of the triangle on a barycentric grid.
    u, v = np.meshgrid(np.linspace(0, 1, 61), np.linspace(0, 1, 61))
    keep = u + v <= 1
    w = np.stack([1 - u[keep] - v[keep], u[keep], v[keep]], axis=1)
    pts = w @ tri[0]
    ok = np.all(np.linalg.norm(pts[:, None] - tri[0][None], axis=2) >= clr[0] + 1e-9, axis=1)
    if np.isnan(got).any():
        assert not ok.any()
        return
    assert in_triangles(tri, got, tol=1e-7)[0]
    assert np.all(np.linalg.norm(tri[0] - got, axis=1) >= clr[0] - 1e-7)
    if ok.any():
        assert np.linalg.norm(got - q) <= np.linalg.norm(pts[ok] - q, axis=1).min() + 1e-9


def test_dual_positions_inside_clear_and_goal_in_goal_triangle():
    scene, ego, goal = road_scene(4)
    pts = np.vstack([scene.positions, corner_nodes(scene.area, 5.0)])
    radii = np.concatenate([scene.radii, np.zeros(4)])
    mesh = Mesh(pts, radii, scene.walls)
    extra = ego.radius + 0.2
    duals = mesh.dual_positions(goal, extra)
    tp = mesh.triangle_points()
    assert np.all(in_triangles(tp, duals, tol=1e-7))
    clear = np.isfinite(mesh.clear_points(np.arange(mesh.n_triangles), goal, extra)[:, 0])
    assert clear.sum() > 10
    d = np.linalg.norm(tp - duals[:, None, :], axis=2)
    need = radii[mesh.simplices] + extra
    assert np.all(d[clear] >= need[clear] - 1e-9)
    g = int(mesh.locate(goal))
    assert np.allclose(duals[g], goal)
    # No clear point of any triangle is nearer the goal than its dual node (brute force on a grid of each).
    for t in np.flatnonzero(clear)[:20]:
        w = np.random.default_rng(int(t)).dirichlet(np.ones(3), 400)
        cand = w @ tp[t]
        ok = np.all(np.linalg.norm(cand[:, None] - tp[t][None], axis=2) >= need[t], axis=1)
        if ok.any():
            assert np.linalg.norm(duals[t] - goal) <= np.linalg.norm(cand[ok] - goal, axis=1).min() + 1e-9


# --- walls --------------------------------------------------------------------------------------------------


def test_edge_crossing_a_wall_is_blocked():
    # Rhombus a(0,0) b(1,-0.5) c(2,0) d(1,0.5): the Delaunay diagonal is b-d; the wall a-c crosses it.
    pts = np.array([[0.0, 0.0], [1.0, -0.5], [2.0, 0.0], [1.0, 0.5]])
    mesh = Mesh(pts, np.zeros(4), walls=np.array([[0, 2]]))
    edges = [tuple(e) for e in mesh.edges.tolist()]
    assert (1, 3) in edges and (0, 2) not in edges
    blocked = {e: bool(b) for e, b in zip(edges, mesh.blocked_edges)}
    assert blocked[(1, 3)]
    assert not any(v for e, v in blocked.items() if e != (1, 3))  # edges that end on the wall do not cross it
    # Per triangle, edge i blocked exactly where it is b-d.
    for t in range(mesh.n_triangles):
        for i in range(3):
            e = {int(mesh.simplices[t, (i + 1) % 3]), int(mesh.simplices[t, (i + 2) % 3])}
            assert mesh.blocked[t, i] == (e == {1, 3})
    # Without the wall nothing is blocked.
    assert not Mesh(pts, np.zeros(4)).blocked.any()


@pytest.mark.parametrize("walls, message", [
    ([[0, 10**6]], r"wall 0 names node \[0, 1000000\] outside 0..3"),
    ([[0, 2], [-1, 2]], r"wall 1 names node \[-1, 2\] outside 0..3"),
    ([[1, 1]], "wall 0 joins node 1 to itself"),
    ([[0.0, 2.0]], r"walls must be an integer array of shape \(W, 2\), got float64 \(1, 2\)"),
    ([0, 2], r"walls must be an integer array of shape \(W, 2\), got int64 \(2,\)"),
])
def test_walls_that_name_no_nodes_are_a_mesh_error(walls, message):
    # Compiled code indexes the nodes with the wall ids: an id out of range read past the arrays.
    pts = np.array([[0.0, 0.0], [1.0, -0.5], [2.0, 0.0], [1.0, 0.5]])
    with pytest.raises(MeshError, match=message):
        Mesh(pts, np.zeros(4), walls=np.array(walls))


def test_radii_and_motion_of_another_shape_are_a_mesh_error():
    # Compiled code reads a radius and a velocity per point: a shorter array was read past its end (IndexError or
    # garbage) when portals or a kinetic update needed it.
    pts = np.array([[0.0, 0.0], [1.0, -0.5], [2.0, 0.0], [1.0, 0.5]])
    for radii in (np.zeros(3), np.zeros((4, 1)), 0.0):
        with pytest.raises(MeshError, match=r"radii must be an \(4,\) array, one per point"):
            Mesh(pts, radii)
    mesh = Mesh(pts, np.zeros(4))
    with pytest.raises(MeshError, match=r"base and velocities must be \(4, 2\) arrays .* got \(4, 2\) and \(3, 2\)"):
        mesh.moved(pts, np.zeros((3, 2)), 0.0, 1.0)
    with pytest.raises(MeshError, match=r"got \(2, 2\) and \(4, 2\)"):
        mesh.moved(pts[:2], np.zeros((4, 2)), 0.0, 1.0)


def test_points_and_radii_that_are_not_numbers_are_a_mesh_error():
    # Each was numpy's ValueError, or (negative or NaN radii) accepted, with every portal width wrong.
    pts = np.array([[0.0, 0.0], [1.0, -0.5], [2.0, 0.0], [1.0, 0.5]])
    for bad, match in ((("abc", np.zeros(4)), "points must be numbers, got text"),
                       ((pts, ["a", 0, 0, 0]), "radii must be numbers, got text"),
                       ((pts, ["0.1", "0", "0", "0"]), "radii must be numbers, got text"),  # numpy read "0.1"
                       ((pts + 1j, np.zeros(4)), "points must be real numbers"),
                       ((pts, np.array([0.0, -0.1, 0.0, 0.0])), "radius 1 must be a finite number >= 0 m, got -0.1"),
                       ((pts, np.array([0.0, 0.0, np.nan, 0.0])), "radius 2 must be a finite number >= 0 m, got nan")):
        with pytest.raises(MeshError, match=match):
            Mesh(*bad)
    mesh = Mesh(pts, np.zeros(4))
    with pytest.raises(MeshError, match="points must be numbers, got text"):
        mesh.locate("ab")
    with pytest.raises(MeshError, match=r"points must be \(P, 2\) or \(2,\), got shape \(3,\)"):
        mesh.locate([1.0, 0.0, 0.0])
    assert mesh.locate([1.0, 0.0]) >= 0 and mesh.locate([[1.0, 0.0], [9.0, 9.0]]).shape == (2,)


def test_wall_that_is_a_mesh_edge_is_blocked():
    pts = np.array([[0.0, 0.0], [1.0, -0.5], [2.0, 0.0], [1.0, 0.5]])
    mesh = Mesh(pts, np.zeros(4), walls=np.array([[3, 1]]))
    edges = [tuple(e) for e in mesh.edges.tolist()]
    assert mesh.blocked_edges[edges.index((1, 3))] and mesh.blocked_edges.sum() == 1


def _steps_across(mesh, pts, x0, x1):
    """Unblocked steps between triangles on opposite sides of the segment y = 0, x0 < x < x1."""
    cen = mesh.triangle_points().mean(axis=1)
    bad = 0
    for t in range(mesh.n_triangles):
        for i in range(3):
            n = mesh.neighbors[t, i]
            if n < 0 or mesh.blocked[t, i]:
                continue
            a, b = pts[mesh.simplices[t, (i + 1) % 3]], pts[mesh.simplices[t, (i + 2) % 3]]
            if min(a[0], b[0]) < x1 and max(a[0], b[0]) > x0 and np.sign(cen[t, 1]) != np.sign(cen[n, 1]):
                bad += 1
    return bad


def test_wall_through_a_node_blocks_every_step_across():
    # Wall from (0, 0) to (4, 0) passing through node 4 at (2, 0): the edges along it are blocked.
    pts = np.array([[0.0, 0.0], [4.0, 0.0], [2.0, 3.0], [2.0, -3.0], [2.0, 0.0], [1.0, 1.0]])
    assert _steps_across(Mesh(pts, np.zeros(len(pts))), pts, 0, 4) > 0
    assert _steps_across(Mesh(pts, np.zeros(len(pts)), walls=np.array([[0, 1]])), pts, 0, 4) == 0


def test_road_walls_are_blocked_and_never_passable():
    scene, ego, goal = road_scene(5)
    pts = np.vstack([scene.positions, corner_nodes(scene.area, 5.0)])
    radii = np.concatenate([scene.radii, np.zeros(4)])
    mesh = Mesh(pts, radii, scene.walls)
    n = len(pts)
    wkey = set((np.sort(scene.walls, axis=1) @ [n, 1]).tolist())
    ekey = mesh.edges @ [n, 1]
    is_wall = np.isin(ekey, list(wkey))
    assert is_wall.sum() > 0.8 * len(scene.walls)  # most walls are mesh edges
    assert np.all(mesh.blocked_edges[is_wall])
    d = np.linalg.norm(pts[mesh.edges[is_wall, 0]] - pts[mesh.edges[is_wall, 1]], axis=1)
    assert np.all(d - radii[mesh.edges[is_wall, 0]] - radii[mesh.edges[is_wall, 1]] < 2 * (ego.radius + 0.2))


def test_covering_radius_by_hand():
    from topochannel.geometry import covering_radius

    tri = np.array([
        [[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]],  # right angle: half the hypotenuse, sqrt 2
        [[0.0, 0.0], [1.0, 0.0], [0.5, np.sqrt(3) / 2]],  # equilateral, side 1: circumradius 1 / sqrt 3
        [[0.0, 0.0], [4.0, 0.0], [2.0, 0.5]],  # obtuse at (2, 0.5): half the longest edge, 2
        [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]],  # degenerate: half the longest edge, 1
    ])
    assert np.allclose(covering_radius(tri), [np.sqrt(2), 1 / np.sqrt(3), 2.0, 1.0])


def test_oblique_wall_through_a_node_that_floats_cannot_place():
    # Node r lies exactly on the wall p-q (checked in rationals), but the float filter cannot tell its side: the
    # exact sign decides that r is on the wall, so each triangle at r whose opposite edge the wall crosses is split.
    from fractions import Fraction

    from topochannel.predicates import UNDECIDED, orient_sign

    p, q, r = (1.9, 8.0), (-1.9, 3.0), (0.0, 5.5)
    det = ((Fraction(q[0]) - Fraction(p[0])) * (Fraction(r[1]) - Fraction(p[1]))
           - (Fraction(q[1]) - Fraction(p[1])) * (Fraction(r[0]) - Fraction(p[0])))
    assert det == 0 and orient_sign(*p, *q, *r) == UNDECIDED
    normal = np.array([5.0, -3.8]) / np.hypot(5.0, -3.8)
    along = np.array([3.8, 5.0]) / np.hypot(3.8, 5.0)
    pts = np.array([p, q, r, *(np.add(r, s * normal + d * along) for s in (-1, 1) for d in (-1.2, 1.2))])
    line = np.array(q) - np.array(p)
    side = np.sign(line[0] * (pts[:, 1] - p[1]) - line[1] * (pts[:, 0] - p[0]))
    walled = Mesh(pts, np.zeros(len(pts)), walls=np.array([[0, 1]]))
    free = Mesh(pts, np.zeros(len(pts)))
    at_r = [t for t in range(walled.n_triangles) if 2 in walled.simplices[t]]
    straddling = [t for t in at_r if side[[v for v in walled.simplices[t] if v != 2]].prod() < 0]
    assert len(straddling) == 2  # the wall leaves r through two triangles, one towards p and one towards q
    for t in at_r:
        assert walled.blocked[t].all() == (t in straddling)
    assert not free.blocked.any()


def test_wall_through_a_node_next_to_its_end_splits_the_triangle():
    # The wall runs down x = 1 from (1, 4) to (1, 1 - 2^-53); node 2 at (1, 1) lies on it, one ulp of y inside its
    # end. The triangle (2, 3, 4) has 2 as a vertex and the wall leaves it through edge 3-4 at y = 2.5: split.
    # (A float test along the wall, (r - p).(q - p) < |q - p|^2, rounds to equality there and missed the node.)
    pts = np.array([[1, 4], [1, 0.9999999999999999], [1, 1], [0, 2.5], [2, 2.5], [-1, 0], [3, 0], [-1, 5],
                    [3, 5]], dtype=float)
    mesh = Mesh(pts, np.zeros(9), walls=np.array([[0, 1]]))
    t = mesh.find_triangle([2, 3, 4])
    assert t >= 0 and mesh.blocked[t].all()
    # Without node 2's closeness to the end, the same: the wall's end a little lower.
    lower = pts.copy()
    lower[1, 1] = 0.5
    mesh = Mesh(lower, np.zeros(9), walls=np.array([[0, 1]]))
    assert mesh.blocked[mesh.find_triangle([2, 3, 4])].all()


def test_oblique_wall_beyond_the_expansions_range_is_decided_in_integers(monkeypatch):
    # The oblique wall through node r above, scaled by 2^150 (about 1.4e45 m: exactly, so r stays on the wall):
    # the float filter still cannot tell r's side, and the expansions stop at 1e40, so the sweep leaves those signs
    # to the integer path, which blocks the same triangles.
    import topochannel.walls as walls_module

    calls = []
    real = walls_module.orient2d

    def spy(*args):
        calls.append(1)
        return real(*args)

    p, q, r = (1.9, 8.0), (-1.9, 3.0), (0.0, 5.5)
    normal = np.array([5.0, -3.8]) / np.hypot(5.0, -3.8)
    along = np.array([3.8, 5.0]) / np.hypot(3.8, 5.0)
    pts = np.array([p, q, r, *(np.add(r, s * normal + d * along) for s in (-1, 1) for d in (-1.2, 1.2))])
    here = Mesh(pts, np.zeros(len(pts)), walls=np.array([[0, 1]]))
    monkeypatch.setattr(walls_module, "orient2d", spy)
    far = Mesh(pts * 2.0 ** 150, np.zeros(len(pts)), walls=np.array([[0, 1]]))
    blocked_here = {tuple(sorted(here.simplices[t].tolist())): here.blocked[t].all() for t in range(here.n_triangles)}
    blocked_far = {tuple(sorted(far.simplices[t].tolist())): far.blocked[t].all() for t in range(far.n_triangles)}
    assert calls  # the integer path decided some sign
    assert blocked_far == blocked_here and sum(blocked_here.values()) == 2


def test_portal_ends_are_the_rows_of_portal_nodes():
    rng = np.random.default_rng(5)
    pts = rng.uniform(0, 10, (40, 2))
    mesh = Mesh(pts, np.zeros(40))
    tris = rng.integers(0, mesh.n_triangles, 25)
    sides = rng.integers(0, 3, 25)
    left, right = mesh.portal_ends(tris, sides)
    all_left, all_right = mesh.portal_nodes
    assert np.array_equal(left, all_left[tris, sides]) and np.array_equal(right, all_right[tris, sides])
    # Seen leaving through the edge, the triangle is behind: its third vertex lies left of the line from the right
    # end to the left end.
    from topochannel.predicates import orient2d

    third = mesh.simplices[tris, sides]
    assert np.all(orient2d(pts[right], pts[left], pts[third]) > 0)


def test_wall_pair_bound_is_a_mesh_error(monkeypatch):
    from topochannel import walls

    pts = np.array([[0.0, 0.0], [1.0, -0.5], [2.0, 0.0], [1.0, 0.5]])
    assert Mesh(pts, np.zeros(4), walls=np.array([[0, 2]])).blocked.any()  # the wall 0-2 crosses edge 1-3
    # The walk from node 0 examines two pairs: the triangle (0, 1, 3) at node 0, whose edge 1-3 the wall crosses,
    # and the step across it into (1, 2, 3), whose third node is the wall's far end.
    monkeypatch.setattr(walls, "MAX_WALL_PAIRS", 2)
    assert Mesh(pts, np.zeros(4), walls=np.array([[0, 2]])).blocked.any()
    monkeypatch.setattr(walls, "MAX_WALL_PAIRS", 1)
    with pytest.raises(MeshError, match="more than 1 \\(wall, edge\\) pairs"):
        _ = Mesh(pts, np.zeros(4), walls=np.array([[0, 2]])).blocked


def test_wall_sweep_counts_the_pairs_whose_boxes_meet():
    # The sweep (the walk's fallback) pairs wall 0-2, the box [0, 2] x [0, 0], with the five edges of the rhombus:
    # every edge's box reaches y = 0.
    from topochannel.walls import _sweep_walls

    pts = np.array([[0.0, 0.0], [1.0, -0.5], [2.0, 0.0], [1.0, 0.5]])
    mesh = Mesh(pts, np.zeros(4))
    wall = np.array([[0, 2]])
    assert not _sweep_walls(mesh.points, mesh.simplices, mesh.neighbors, wall, 4)[0]
    ok, crossings, on_walls = _sweep_walls(mesh.points, mesh.simplices, mesh.neighbors, wall, 5)
    assert ok and len(crossings) == 1 and len(on_walls) == 0
    t, i = crossings[0, 1:3]
    assert {int(v) for v in mesh.simplices[t, [(i + 1) % 3, (i + 2) % 3]]} == {1, 3}


@settings(derandomize=True, max_examples=150, deadline=None)
@given(st.integers(0, 10_000), st.integers(4, 40), st.sampled_from(["lattice", "uniform", "rows"]),
       st.integers(1, 12))
def test_wall_walk_finds_the_rows_the_sweep_finds(seed, n, layout, n_walls):
    # The walk along each wall against the sweep over every edge, on layouts full of walls through nodes and along
    # edges (lattice points, collinear rows).
    from topochannel.walls import _DONE, _sweep_walls, _walk_walls

    rng = np.random.default_rng(seed)
    if layout == "lattice":
        pts = np.unique(rng.integers(0, 6, (n, 2)), axis=0).astype(float)
    elif layout == "rows":
        pts = np.unique(np.column_stack([rng.integers(0, 12, n), rng.integers(0, 3, n) * 2.0]), axis=0).astype(float)
    else:
        pts = rng.uniform(0.0, 10.0, (n, 2))
    pts = np.vstack([pts, corner_nodes(np.array([-1.0, -1.0, 12.0, 12.0]), 3.0)])
    mesh = Mesh(pts, np.zeros(len(pts)))
    m = len(pts) - 4
    walls = rng.integers(0, m, (n_walls, 2))
    walls = walls[walls[:, 0] != walls[:, 1]]
    edges = {tuple(e) for e in mesh.edges.tolist()}
    missing = np.array([w for w in walls if tuple(sorted(w)) not in edges], dtype=np.int64).reshape(-1, 2)
    if len(missing) == 0:
        return
    ok, c_sweep, n_sweep = _sweep_walls(mesh.points, mesh.simplices, mesh.neighbors, missing, 10**9)
    state, c_walk, n_walk = _walk_walls(mesh.points, mesh.simplices, mesh.neighbors, missing, 10**9)
    assert ok and state == _DONE
    assert sorted(map(tuple, c_walk.tolist())) == sorted(map(tuple, c_sweep.tolist()))
    assert sorted(map(tuple, n_walk.tolist())) == sorted(map(tuple, n_sweep.tolist()))
    assert len(c_walk) >= len(missing)  # a wall that is not a mesh edge crosses an edge or runs along one


def _hard_both(coords, clearance, q):
    from topochannel.geometry import _nearest_clear_hard

    x = (0.0, coords[2] - coords[0], coords[4] - coords[0])
    y = (0.0, coords[3] - coords[1], coords[5] - coords[1])
    args = (x, y, tuple(clearance), q[0] - coords[0], q[1] - coords[1])
    return _nearest_clear_hard(*args, True), _nearest_clear_hard(*args, False)


def _same_bits(a, b):
    return all(u == v or (np.isnan(u) and np.isnan(v)) for u, v in zip(a, b))


def test_pruned_candidates_keep_the_point_on_a_short_edge_with_a_far_target():
    # An edge of 1e-9 m and a target 100 m away: a bound through both ends of the short edge lost enough digits to
    # skip the group holding the nearest candidate.
    coords = [0.0, 0.0, 0.8, 0.0, -5e-10, -8e-10]
    pruned, full = _hard_both(coords, [9.1e-10, 0.8, 6.6e-10], (85.0, -53.0))
    assert _same_bits(pruned, full) and np.isfinite(pruned).all()


def test_pruned_candidates_keep_a_point_pushed_through_a_vertex_by_a_negative_clearance():
    # Clearances -1.25 and -0.75 m: a candidate on such a circle lies 1.25 m from its vertex on the far side, so the
    # bound on its distance from the target must take the clearance's size, not its sign (it skipped this one).
    pruned, full = _hard_both([1.0, 0.0, 0.0, 1.0, 0.0, 0.0], [0.0, -1.25, -0.75], (0.0, 0.0))
    assert _same_bits(pruned, full)
    assert full == pytest.approx((-0.25, 0.0), abs=1e-8)


@settings(derandomize=True, max_examples=400, deadline=None)
@given(st.lists(st.floats(-3, 3), min_size=6, max_size=6), st.lists(st.floats(0, 1.5), min_size=3, max_size=3),
       st.sampled_from([0.0, 1e-12, 1e-9, 1e-6]), st.integers(0, 2), st.floats(-1, 1), st.floats(-1, 1),
       st.sampled_from([1.0, 10.0, 1e3, 1e5, 1e7]))
def test_pruning_nearest_clear_candidates_changes_no_bit(coords, clearance, short, j, ux, uy, far):
    # Needle triangles (one edge shortened to ``short``) and targets up to 1e7 m away, where bounds lose digits.
    coords = list(coords)
    if short:
        k = (j + 1) % 3
        coords[2 * k], coords[2 * k + 1] = coords[2 * j] + short * 0.6, coords[2 * j + 1] - short * 0.8
    pruned, full = _hard_both(coords, clearance, (ux * far, uy * far))
    assert _same_bits(pruned, full)


@settings(derandomize=True, max_examples=400, deadline=None)
@given(st.lists(st.floats(-3, 3), min_size=6, max_size=6), st.lists(st.floats(-1.5, 1.5), min_size=3, max_size=3),
       st.sampled_from([1.0, 1e-4, 1e-8, 1e-10]), st.floats(-1, 1), st.floats(-1, 1),
       st.sampled_from([1.0, 1.0001, 10.0, 1e4]))
def test_pruning_with_negative_and_tiny_clearances_changes_no_bit(coords, clearance, size, ux, uy, far):
    # Clearances below zero, and discs down to 1e-10 of the triangle, whose edge-circle crossings are mostly
    # rounding: the bounds must hold for the candidates as computed.
    pruned, full = _hard_both(coords, [v * size for v in clearance], (ux * far, uy * far))
    assert _same_bits(pruned, full)


@settings(derandomize=True, max_examples=300, deadline=None)
@given(st.lists(st.floats(-3, 3), min_size=6, max_size=6), st.floats(0.3, 1.3), st.lists(st.floats(0.98, 1.02),
       min_size=3, max_size=3), st.floats(-1, 1), st.floats(-1, 1), st.sampled_from([0.5, 3.0, 50.0, 1e4]))
def test_covered_triangles_and_their_neighbours_keep_every_bit(coords, factor, jitter, ux, uy, far):
    # Clearances around the size at which the discs start to cover the triangle (its covering radius), where the
    # covered-triangle shortcut says yes or no: either way the answer is the full enumeration's.
    from topochannel.geometry import _covering_radius

    x = (0.0, coords[2] - coords[0], coords[4] - coords[0])
    y = (0.0, coords[3] - coords[1], coords[5] - coords[1])
    if x[1] * y[2] - x[2] * y[1] < 0:
        coords = coords[:2] + coords[4:] + coords[2:4]
        x, y = (x[0], x[2], x[1]), (y[0], y[2], y[1])
    size = _covering_radius(x, y)
    assume(np.isfinite(size) and size > 1e-3)
    pruned, full = _hard_both(coords, [factor * size * j for j in jitter], (ux * far, uy * far))
    assert _same_bits(pruned, full)


def test_covered_by_hand():
    from topochannel.geometry import _covered, _nearest_clear_hard

    # An equilateral triangle of side 1: its centre is 1/sqrt(3) = 0.577 m from each vertex.
    x, y = (0.0, 1.0, 0.5), (0.0, 0.0, np.sqrt(3) / 2)
    lens = (1.0, 1.0, 1.0)
    assert _covered(x, y, (0.6, 0.6, 0.6), lens, 1.0)
    # The edges are covered at 0.55, the centre is not: a clear point is there, and the full enumeration finds it.
    assert not _covered(x, y, (0.55, 0.55, 0.55), lens, 1.0)
    assert np.isfinite(_nearest_clear_hard(x, y, (0.55, 0.55, 0.55), 0.5, 0.3, False)).all()
    # An edge its end discs do not cover (0.4 + 0.55 < 1) is left to the enumeration, though here the third disc
    # covers the triangle.
    assert not _covered(x, y, (0.4, 0.55, 2.0), lens, 1.0)
    # 0.57737 m covers the centre by 2e-5 m: more than the slack at scale 1 (1e-5 m per m of scale), less at 3.
    assert _covered(x, y, (0.57737, 0.57737, 0.57737), lens, 1.0)
    assert not _covered(x, y, (0.57737, 0.57737, 0.57737), lens, 3.0)
    # A sliver (smallest angle's sine 2e-4) is left to the enumeration, however large the discs.
    assert not _covered((0.0, 1.0, 0.5), (0.0, 0.0, 1e-4), (5.0, 5.0, 5.0), (1.0, 0.5, 0.5), 1.0)


def test_equal_candidates_go_to_the_first_in_order():
    # The circle of 2.5 m around the apex (3, 4) cuts the two sloping edges at their midpoints, (4.5, 2) and
    # (1.5, 2), as near the target (3, 10) as each other: the first in the enumeration's order wins (edge 1, from
    # (6, 0) to the apex, before edge 2), pruned or not. The clearances are a hair below 2.5, so that the
    # candidates, pushed out to 2.5 m, are clear.
    coords = [0.0, 0.0, 6.0, 0.0, 3.0, 4.0]
    pruned, full = _hard_both(coords, [2.4999999974929996] * 3, (3.0, 10.0))
    assert pruned == full == (4.5, 2.0)


def test_pruning_keeps_badly_conditioned_and_negative_clearances():
    # A tiny disc at the end of a long edge (its crossings are mostly rounding, well off its circle), and a negative
    # clearance (crossings at |c|): a bound through the circle would skip the winner in both.
    pruned, full = _hard_both([0.0, 0.0, 1.0, 0.0, 0.3, 0.02], [1.0000000085513256, 7.4493256102850155e-09, 0.0],
                              (1.0001, 0.0))
    assert _same_bits(pruned, full) and np.isfinite(full).all()
    coords = [1.8008278870611165, 2.103131286097438, 0.9982550730392412, 0.4569350945708029, 2.0588150580811186,
              0.4533281535836518]
    pruned, full = _hard_both(coords, [0.10707725562762158, 0.33308887476272525, -1.0],
                              (0.9982550713755152, 0.45693509988553493))
    assert _same_bits(pruned, full) and np.isfinite(full).all()
    # A radical centre just inside an edge of a small triangle: not covered, a clear point exists.
    coords = [0.0, 0.0, 0.00027317257643272037, -0.0005681499468695456, 0.0006422090740420006, 8.60987840905085e-05]
    clearance = [0.0004036875349827247, 0.00035232765680345753, 0.00042505639759690575]
    pruned, full = _hard_both(coords, clearance, (0.0002719120794981008, -0.0005668855995277948))
    assert _same_bits(pruned, full) and np.isfinite(full).all()


@settings(derandomize=True, max_examples=400, deadline=None)
@given(st.floats(allow_nan=True, allow_infinity=True, width=64), st.floats(allow_nan=True, allow_infinity=True),
       st.sampled_from([None, -3, -1, 0, 1, 3]), st.floats(-1e3, 1e3), st.sampled_from([1.0, 1e-160, 1e-300, 1e150,
                                                                                         1e200]))
def test_hypot_shortcut_is_np_hypot(gx, gy, ulps, r, size):
    # Against ``np.hypot(gx, gy) >= r`` itself: radii a few ulps either side of the length, radii of any size, and
    # lengths that overflow or underflow their squares.
    from topochannel.geometry import hypot_at_least

    gx, gy = gx * size if np.isfinite(gx) else gx, gy
    if ulps is not None:
        r = float(np.hypot(gx, gy))
        with np.errstate(over="ignore"):
            for _ in range(abs(ulps)):
                r = float(np.nextafter(r, np.inf if ulps > 0 else -np.inf))
    assert hypot_at_least(gx, gy, r) == bool(np.hypot(gx, gy) >= r)


@settings(derandomize=True, max_examples=400, deadline=None)
@given(st.floats(allow_nan=True, allow_infinity=True), st.floats(allow_nan=True, allow_infinity=True),
       st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([1.0, 1e-300, 1e-320, 1e300]))
def test_inside_line_shortcut_is_the_quotient(o, dx, dy, size):
    # Against ``o / max(np.hypot(dx, dy), 1e-300) >= 0``: orientations that underflow the quotient to -0, edges
    # that overflow, NaN.
    from topochannel.geometry import _inside_line

    o = o * size if np.isfinite(o) else o
    with np.errstate(all="ignore"):
        want = bool(np.float64(o) / max(np.hypot(dx, dy), 1e-300) >= 0.0)
    assert _inside_line(o, dx, dy) == want


def test_hypot_shortcut_one_ulp_from_the_circle():
    # A radius one ulp above or below the length: the squares alone would get about 1% of these wrong.
    from topochannel.geometry import hypot_at_least

    g = np.random.default_rng(5).uniform(-10, 10, (20_000, 2))
    h = np.hypot(g[:, 0], g[:, 1])
    for r in (np.nextafter(h, np.inf), np.nextafter(h, -np.inf), h):
        got = [hypot_at_least(a, b, s) for (a, b), s in zip(g.tolist(), r.tolist())]
        assert got == (h >= r).tolist()


def test_gap_shortcut_is_the_hypot_expression():
    # Against ``np.hypot(dx, dy) - ra - rb >= w`` itself, with ``w`` at that width and one or two ulps either side,
    # radii of any sign, zero and infinite, lengths whose squares overflow or underflow, and NaN.
    from topochannel.geometry import gap_at_least

    rng = np.random.default_rng(11)
    d = rng.uniform(-10, 10, (6_000, 2)) * rng.choice([1.0, 1e-160, 1e160, 1e300], (6_000, 1))
    r = rng.uniform(-1, 3, (6_000, 2)) * rng.choice([1.0, 1e-3, 1e3], (6_000, 1))
    d[::997] = np.nan
    d[1::50] *= 1e-200  # squares that underflow
    r[2::61] = np.inf
    r[3::67] = -np.inf
    r[1::100] = 0.0  # with the underflowing lengths above: widths of 1e-200 m
    with np.errstate(all="ignore"):
        width = np.hypot(d[:, 0], d[:, 1]) - r[:, 0] - r[:, 1]
        for w in (width, np.nextafter(width, np.inf), np.nextafter(width, -np.inf),
                  np.nextafter(np.nextafter(width, np.inf), np.inf), width + rng.normal(0, 1, len(width))):
            got = [gap_at_least(a, b, ra, rb, v) for (a, b), (ra, rb), v in zip(d.tolist(), r.tolist(), w.tolist())]
            assert got == (width >= w).tolist()


@settings(derandomize=True, max_examples=300, deadline=None)
@given(st.integers(1, 60), st.lists(st.tuples(st.integers(0, 59), st.integers(0, 59)), max_size=40), st.booleans())
def test_wall_keys_are_the_distinct_sorted_pairs_and_their_runs(m, pairs, doubled):
    from topochannel.walls import wall_keys

    w = np.array([(a % m, b % m) for a, b in pairs], dtype=np.intp).reshape(-1, 2)
    if doubled:  # each wall again, the other way round: the same walls
        w = np.vstack([w, w[:, ::-1]]).astype(np.int32)
    keys, pair, runs = wall_keys(w, m)
    want = sorted({(min(a, b), max(a, b)) for a, b in w.tolist()})
    assert pair.tolist() == [list(p) for p in want] and keys.tolist() == [a * m + b for a, b in want]
    assert keys.dtype == pair.dtype == runs.dtype == np.int64 and runs.shape == (m + 1,)
    for v in range(m + 1):  # where node v's run of keys (those with lower node v) starts
        assert runs[v] == sum(1 for a, _ in want if a < v)


def test_negative_or_nan_clearances_are_refused():
    # A distance to keep from a vertex cannot be negative: the public functions say so rather than answer.
    from topochannel.geometry import dual_points, nearest_clear_points

    tri = np.array([[[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]]])
    for bad in ([1.0, -3.5, 0.0], [np.nan, 0.0, 0.0]):
        for f in (nearest_clear_points, dual_points):
            with pytest.raises(ValueError, match="clearances must be >= 0"):
                f(tri, np.array([bad]), np.array([0.5, 0.0]))
    mesh = Mesh(np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]]), np.array([0.1, 0.2, 0.3]))
    with pytest.raises(ValueError, match="clearances must be >= 0"):
        mesh.dual_positions([0.5, 0.0], -0.15)
    assert np.isfinite(mesh.dual_positions([0.5, 0.0], 0.0)).all()


def test_points_beyond_what_the_exact_backend_decides_name_their_size_when_qhull_fails():
    # A node 1e300 m out among nodes near the origin: the exact backend cannot give a sign, Qhull cannot scale.
    rng = np.random.default_rng(3)
    pts = np.vstack([rng.uniform(0, 10, (20, 2)), [[1e300, 1e300]]])
    with pytest.raises(MeshError, match=r"QH\d+ .*\(coordinates reach 1e\+300 m, where the exact backend cannot "
                                        r"decide and Qhull is the last resort\)"):
        Mesh(pts, np.zeros(len(pts)))


def _five_point_mesh():
    # Four triangles round an inner node.
    return Mesh(np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0], [2.0, 1.0]]), np.zeros(5))


def test_triangle_ids_outside_the_mesh_or_not_whole_are_a_mesh_error():
    """opposite_of([4]) (and 99, 10**6) read past the rows in compiled code: a segfault; [-5] gave [[-1, -1, -1]];
    [-1] wrapped to the last triangle and [0.9] was truncated to 0, here and in triangle_points, portal_ends and
    clear_points; 99 was numpy's IndexError, "a" its ValueError."""
    mesh = _five_point_mesh()
    assert mesh.n_triangles == 4
    ids = r"tris must be triangle ids in \[0, 4\), got "
    whole = r"tris must be triangle ids, integers in \[0, 4\), got "
    calls = (mesh.opposite_of, mesh.triangle_points, lambda t: mesh.portal_ends(t, np.zeros(len(t), dtype=int)),
             lambda t: mesh.clear_points(t, [1.0, 1.0], 0.1))
    for opposite_cached in (False, True):
        if opposite_cached:
            assert mesh.opposite.shape == (4, 3)  # opposite_of reads the cached rows from now on
        for f in calls:
            for bad, match in (([4], ids + "4"), ([99], ids + "99"), ([10**6], ids + "1000000"),
                               (np.array([1, 2**63], dtype=np.uint64), ids + "9223372036854775808"),
                               ([-1], ids + r"-1 \(a negative id does not count from the end\)"), ([-5], ids + "-5"),
                               (np.array([0, -1], dtype=np.int32), ids + "-1"), ([0.9], whole + r"\[0.9\]"),
                               ([1.7], whole + r"\[1.7\]"), ([np.nan], whole + r"\[nan\]"), (["a"], whole + r"\['a'\]"),
                               ([True], whole + r"\[True\]"), ([[1], [2, 3]], whole + r"\[\[1\], \[2, 3\]\]")):
                with pytest.raises(MeshError, match=match):
                    f(bad)
    # Ids in range still answer, whole floats and the empty sequence among them.
    assert mesh.opposite_of([]).shape == (0, 3) and mesh.triangle_points([]).shape == (0, 3, 2)
    assert np.array_equal(mesh.opposite_of([3.0, 0]), mesh.opposite[[3, 0]])
    assert np.array_equal(mesh.triangle_points(np.array([2], dtype=np.uint8)), mesh.points[mesh.simplices[[2]]])
    fresh = _five_point_mesh()
    assert np.array_equal(fresh.opposite_of(np.array([[0, 1], [2, 3]])), fresh.opposite.reshape(2, 2, 3))


def test_portal_sides_outside_0_2_or_not_one_per_triangle_are_a_mesh_error():
    """portal_ends([0], [-1]) wrapped to edge 2; [3] was numpy's IndexError; a side per triangle was broadcast."""
    mesh = _five_point_mesh()
    for bad, match in (([-1], r"-1 \(a negative id does not count from the end\)"), ([3], "3"), ([0.5], r"\[0.5\]")):
        with pytest.raises(MeshError, match=r"sides must be edge numbers(, integers)? in \[0, 3\), got " + match):
            mesh.portal_ends([0], bad)
    with pytest.raises(MeshError, match=r"tris and sides must be of one shape, a side per triangle, got \(2,\) and "
                                        r"\(1,\)"):
        mesh.portal_ends([0, 1], [2])
    left, right = mesh.portal_ends([0, 1, 2], [0, 1, 2])
    assert left.tolist() == [mesh.portal_nodes[0][t, t] for t in range(3)]
    assert right.tolist() == [mesh.portal_nodes[1][t, t] for t in range(3)]


def test_positions_of_another_shape_for_a_mesh_are_a_mesh_error():
    # triangle_points and clear_points read the vertices from ``points``: a shorter array was read as far as it went.
    mesh = _five_point_mesh()
    for f in (lambda p: mesh.triangle_points([0], p), lambda p: mesh.clear_points([0], [1.0, 1.0], 0.1, p)):
        with pytest.raises(MeshError, match=r"points must be a \(5, 2\) array like the mesh's points, got shape "
                                            r"\(3, 2\)"):
            f(mesh.points[:3])
        with pytest.raises(MeshError, match="points must be numbers, got text"):
            f("abc")
    assert np.array_equal(mesh.triangle_points([1], mesh.points + 1.0), mesh.triangle_points([1]) + 1.0)


def test_find_triangle_of_ids_past_int64_is_a_mesh_error():
    # An unsigned id past int64's range: Python's OverflowError from the compiled scan.
    mesh = _five_point_mesh()
    with pytest.raises(MeshError, match=r"nodes must be three node ids, got \[0, 1, 18446744073709551615\]"):
        mesh.find_triangle(np.array([0, 1, 2**64 - 1], dtype=np.uint64))
    t = mesh.find_triangle(np.array([0, 1, 4], dtype=np.uint64))
    assert t >= 0 and sorted(mesh.simplices[t].tolist()) == [0, 1, 4]


def test_a_goal_or_target_that_is_not_one_finite_point_is_refused():
    """dual_positions([1, 2, 3]) dropped the third coordinate; a NaN or infinite goal gave every triangle its
    centroid (dual_points too); clear_points' 3-coordinate target was numpy's broadcast ValueError, a text
    clearance its UFuncTypeError."""
    from topochannel.errors import QueryError
    from topochannel.geometry import dual_points, nearest_clear_points

    mesh = _five_point_mesh()
    tri, clr = mesh.triangle_points(), np.full((4, 3), 0.1)
    for goal, match in (([1.0, 2.0, 3.0], r"must be one point \(2,\), m, got shape \(3,\)"),
                        ([[1.0, 2.0]], r"must be one point \(2,\), m, got shape \(1, 2\)"),
                        ([np.nan, 2.0], r"must be finite, got \[nan, 2.0\]"),
                        ([1.0, np.inf], r"must be finite, got \[1.0, inf\]"), ("ab", "must be numbers, got text"),
                        (np.array([1.0, 2.0]) + 1j, "must be real numbers, got a complex128 array")):
        with pytest.raises(QueryError, match="goal " + match):
            mesh.dual_positions(goal, 0.1)
        with pytest.raises(QueryError, match="target " + match):
            dual_points(tri, clr, goal)
    for target, match in (([1.0, 1.0, 1.0], r"must be one point \(2,\) or one per triangle \(1, 2\), m, got shape "
                                            r"\(3,\)"),
                          ([[1.0, 1.0], [2.0, 2.0]], r"must be .* one per triangle \(1, 2\), m, got shape \(2, 2\)"),
                          ([np.nan, 1.0], r"must be finite, got \[nan, 1.0\]")):
        with pytest.raises(QueryError, match="target " + match):
            mesh.clear_points([0], target, 0.1)
    with pytest.raises(QueryError, match=r"target must be one point \(2,\) or one per triangle \(4, 2\), m, got "
                                         r"shape \(2, 1\)"):
        nearest_clear_points(tri, clr, [[1.0], [2.0]])
    for extra in ("a", None, [0.1], 1j, 10**400):
        for f in (lambda: mesh.clear_points([0], [1.0, 1.0], extra), lambda: mesh.dual_positions([1.0, 1.0], extra)):
            with pytest.raises(QueryError, match="clearance_extra must be a real number"):
                f()
    # A negative or NaN clearance is refused as before, a ValueError still.
    with pytest.raises(ValueError, match="clearances must be >= 0"):
        mesh.clear_points([0], [1.0, 1.0], np.nan)
    # What is one point still answers: a target per triangle, numpy numbers.
    assert np.array_equal(mesh.clear_points([0, 1], [[1.0, 1.0], [3.0, 1.0]], np.float32(0.1)),
                          nearest_clear_points(tri[:2], clr[:2], [[1.0, 1.0], [3.0, 1.0]]))
    assert np.array_equal(mesh.dual_positions(np.array([1.0, 1.0]), 0), dual_points(tri, 0.0, [1.0, 1.0]))


def test_delaunay_contains_given_points_or_velocities_of_another_shape_is_a_mesh_error():
    """velocities=np.ones((1, 2)) for 5 points was read past its end (and the answer True); 1-D points or velocities
    were a numba TypingError; a NaN time or text numpy's errors; a fraction of a node id was truncated."""
    from topochannel.mesh import delaunay_contains

    pts = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0], [2.0, 1.0]])
    still = np.zeros((5, 2))
    with pytest.raises(MeshError, match=r"velocities must be a \(5, 2\) array like the points, got shape \(1, 2\)"):
        delaunay_contains(pts, [0, 1, 4], velocities=np.ones((1, 2)), t=1.0)
    with pytest.raises(MeshError, match=r"velocities must be a \(5, 2\) array like the points, got shape \(10,\)"):
        delaunay_contains(pts, [0, 1, 4], velocities=np.ones(10), t=1.0)
    with pytest.raises(MeshError, match=r"points must be an \(M, 2\) array, got shape \(10,\)"):
        delaunay_contains(pts.ravel(), [0, 1, 4])
    with pytest.raises(MeshError, match="point 2 is not finite"):
        delaunay_contains(np.where(np.arange(5)[:, None] == 2, np.nan, pts), [0, 1, 4])
    with pytest.raises(MeshError, match="velocity 3 is not finite"):
        delaunay_contains(pts, [0, 1, 4], velocities=np.where(np.arange(5)[:, None] == 3, np.inf, still), t=1.0)
    with pytest.raises(MeshError, match="velocities must be numbers, got text"):
        delaunay_contains(pts, [0, 1, 4], velocities="abc", t=1.0)
    for t in (np.nan, "1", None):
        with pytest.raises(MeshError, match=r"t must be a finite number \(s\)"):
            delaunay_contains(pts, [0, 1, 4], velocities=np.zeros((5, 2)), t=t)
    for nodes in ([0.9, 1, 4], [0, 1, 5], "abc", [[0], [1], [4]], [[0], [1, 2], 3]):
        with pytest.raises(MeshError, match="nodes must be 3 ids of the 5 points"):
            delaunay_contains(pts, nodes)
    assert delaunay_contains(pts, [0.0, 1, -1]) is True  # whole floats, an id from the end
    assert delaunay_contains(pts, [0, 1, 4], velocities=np.zeros((5, 2)), t=np.float32(2.0)) is True


def test_kinetic_moves_given_times_or_bounds_that_are_not_numbers_are_refused():
    """moved(..., t_to=nan) gave None silently and t_to="1" numpy's UFuncTypeError; max_due="x" Python's
    ValueError and -1 a ValueError outside the library's errors; carried_to("abc") numpy's ValueError."""
    from topochannel.errors import InvalidConfigError

    mesh = _five_point_mesh()
    still = np.zeros((5, 2))
    for name, t_from, t_to in (("t_to", 0.0, np.nan), ("t_to", 0.0, "1"), ("t_from", np.inf, 1.0),
                               ("t_from", None, 1.0), ("t_to", 0.0, [1.0])):
        with pytest.raises(MeshError, match=rf"{name} must be a finite number \(s\)"):
            mesh.moved(mesh.points, still, t_from, t_to)
    with pytest.raises(InvalidConfigError, match="max_due must be >= 0, got -1"):
        mesh.moved(mesh.points, still, 0.0, 1.0, max_due=-1)
    assert issubclass(InvalidConfigError, ValueError)
    for bad in ("x", 2.5, True):
        with pytest.raises(InvalidConfigError, match="max_due must be None or a whole number >= 0"):
            mesh.moved(mesh.points, still, 0.0, 1.0, max_due=bad)
    with pytest.raises(MeshError, match="base must be numbers, got text"):
        mesh.moved("abc", still, 0.0, 1.0)
    # Was: None, as for a mesh the flips cannot carry, where the fault was the motion's.
    for row in (0, 4):
        nan = still.copy()
        nan[row, 1] = np.nan
        with pytest.raises(MeshError, match=f"must be finite, got a NaN or infinite one in row {row}$"):
            mesh.moved(mesh.points, nan, 0.0, 1.0)
    far = mesh.points.copy()
    far[2, 0] = np.inf
    with pytest.raises(MeshError, match="must be finite, got a NaN or infinite one in row 2"):
        mesh.moved(far, still, 0.0, 1.0)
    with pytest.raises(MeshError, match="points must be numbers, got text"):
        mesh.carried_to("abc")
    moved = mesh.moved(mesh.points, still, np.float32(0.0), 1, max_due=np.int64(3))
    assert moved is not None and np.array_equal(moved.simplices, mesh.simplices)
    assert mesh.carried_to(mesh.points[:3]) is None  # of another shape: None, as documented
