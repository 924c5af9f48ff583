"""The incremental backend (Bowyer-Watson, exact predicates): exactly Delaunay, every point kept, Qhull's mesh in
general position, clear failures."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import topochannel as tc
from topochannel import delaunay
from topochannel.errors import MeshError
from topochannel.examples import road_scene
from topochannel.kinetic import settle
from topochannel.mesh import Mesh, corner_nodes
from topochannel.predicates import orient2d

from helpers import check_valid_mesh, mesh_triangles


def incremental(points) -> Mesh:
    mesh = Mesh(np.asarray(points, dtype=float), np.zeros(len(points)), backend="incremental")
    check_valid_mesh(mesh)  # exactly Delaunay on the points themselves
    return mesh


def hull_vertices(points) -> int:
    """Points on the convex hull's boundary, those inside its edges included (Andrew's monotone chain, exact for
    small integers)."""
    pts = sorted(map(tuple, np.asarray(points, dtype=float)))

    def chain(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and orient2d(np.array(out[-2]), np.array(out[-1]), np.array(p)) < 0:
                out.pop()
            out.append(p)
        return out

    return len(chain(pts)) + len(chain(pts[::-1])) - 2


def test_hand_checked_square_with_a_centre():
    mesh = incremental([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]])
    assert mesh_triangles(mesh) == {(0, 1, 4), (1, 2, 4), (2, 3, 4), (0, 3, 4)}
    assert (mesh.neighbors == -1).sum() == 4


def test_co_circular_square_gets_one_diagonal():
    mesh = incremental([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    # Both diagonals are Delaunay; the tie rule (kinetic.tie_flips) leaves the highest node, 3, without one: 0-2.
    assert mesh_triangles(mesh) == {(0, 1, 2), (0, 2, 3)}
    turned = incremental([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])  # now node 3 is (1, 1): diagonal 1-2
    assert mesh_triangles(turned) == {(0, 1, 2), (1, 2, 3)}


def test_grid_keeps_the_points_on_its_hull_edges():
    # 7 x 5 unit grid: 35 points, 20 of them on the hull (collinear runs), 2 n - 2 - h = 48 triangles.
    pts = np.array([[x, y] for x in range(7) for y in range(5)], dtype=float)
    mesh = incremental(pts)
    assert mesh.n_triangles == 48
    assert (mesh.neighbors == -1).sum() == 20
    assert np.array_equal(np.unique(mesh.simplices), np.arange(35))


def test_hilbert_order_steps_one_cell_at_a_time_on_a_16_by_16_grid():
    # Each grid coordinate falls in its own cell of the curve at every level, so the order is the level-4 Hilbert
    # curve: consecutive points one grid step apart, every point once.
    pts = np.array([[x, y] for x in range(16) for y in range(16)], dtype=float)
    order = delaunay.hilbert_order(pts)
    assert sorted(order.tolist()) == list(range(256))
    steps = np.abs(np.diff(pts[order], axis=0)).sum(axis=1)
    assert np.all(steps == 1.0)
    assert pts[order[0]].tolist() == [0.0, 0.0]


def _hilbert_index(x: int, y: int, levels: int) -> int:
    """The Hilbert curve's index of cell (x, y) of a 2**levels grid, one level at a time (the curve's definition,
    as a reference for the compiled keys, which read two levels at once from a table)."""
    side = 1 << levels
    d, s = 0, side >> 1
    while s > 0:
        rx, ry = int(bool(x & s)), int(bool(y & s))
        d += s * s * ((3 * rx) ^ ry)
        if ry == 0:
            if rx == 1:
                x, y = side - 1 - x, side - 1 - y
            x, y = y, x
        s >>= 1
    return d


@settings(derandomize=True, max_examples=80, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 200), st.sampled_from([1, 2, 3, 4, 7, 8, 12, 16]),
       st.sampled_from(["uniform", "grid", "thin", "line"]))
def test_hilbert_keys_are_the_curves_index_cell_by_cell(seed, n, levels, layout):
    rng = np.random.default_rng(seed)
    pts = {"uniform": lambda: rng.uniform(-1e3, 1e3, (n, 2)),
           "grid": lambda: rng.integers(0, 6, (n, 2)).astype(float),
           "thin": lambda: rng.normal(0.0, 1.0, (n, 2)) * [1.0, 1e-9],
           "line": lambda: np.column_stack([rng.uniform(0.0, 1.0, n), np.full(n, 0.5)])}[layout]()
    side = 1 << levels
    lo = pts.min(axis=0)
    span = float((pts.max(axis=0) - lo).max())
    scale = (side - 1) / span if span > 0 else 0.0
    cells = np.minimum(((pts - lo) * scale).astype(np.int64), side - 1)
    expected = [_hilbert_index(int(x), int(y), levels) * n + k for k, (x, y) in enumerate(cells)]
    assert delaunay._hilbert_keys(pts, levels).tolist() == expected


def test_insertion_order_is_one_hilbert_round_for_small_sets_and_spread_rounds_for_large_ones():
    rng = np.random.default_rng(7)
    small = rng.uniform(0.0, 10.0, (400, 2))
    assert np.array_equal(delaunay.insertion_order(small), delaunay.hilbert_order(small))
    big = rng.uniform(0.0, 10.0, (4096, 2))
    order = delaunay.insertion_order(big)
    assert sorted(order.tolist()) == list(range(4096))
    assert np.array_equal(order, delaunay.insertion_order(big))  # a fixed seed: one order, one mesh
    # The first round is about 4096 / 16 points spread over the box: its first 100 along the curve cover about
    # 40% of the curve, half the box or more on each side. Along the curve alone the first 100 of all 4096 points
    # (2.4% of it) fill one corner.
    assert np.ptp(big[order[:100]], axis=0).min() > 4.0
    assert np.ptp(big[delaunay.hilbert_order(big)[:100]], axis=0).max() < 3.0


def test_points_in_convex_position():
    # All on a parabola: every point is on the hull, the case that makes cavities large in plain Hilbert order.
    x = np.random.default_rng(3).uniform(-1.0, 1.0, 3000)
    pts = np.column_stack([x, x * x])
    mesh = incremental(pts)
    assert (mesh.neighbors == -1).sum() == 3000
    assert mesh_triangles(mesh) == mesh_triangles(Mesh(pts, np.zeros(3000)))


@settings(derandomize=True, max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 300), st.sampled_from([1.0, 1e-3, 1e6]))
def test_same_mesh_as_qhull_in_general_position(seed, n, scale):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0.0, 10.0, (n, 2)) * scale + (5e5 if scale == 1e6 else 0.0)
    assert mesh_triangles(incremental(pts)) == mesh_triangles(Mesh(pts, np.zeros(n), backend="scipy"))


@settings(derandomize=True, max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.integers(-4, 4), st.integers(-4, 4)), min_size=3, max_size=60, unique=True))
def test_integer_points_are_exactly_delaunay_with_every_point_kept(cells):
    # Small integer sets: collinear runs, co-circular quads, points on hull edges, all common.
    pts = np.array(cells, dtype=float)
    status, simp, _, _ = delaunay.triangulate(pts)
    if np.all(orient2d(pts[0], pts[1], pts[2:]) == 0):
        assert status == delaunay.COLLINEAR
        return
    assert status == delaunay.OK
    mesh = incremental(pts)
    assert np.array_equal(np.unique(mesh.simplices), np.arange(len(pts)))
    h = hull_vertices(pts)
    assert mesh.n_triangles == 2 * len(pts) - 2 - h
    assert (mesh.neighbors == -1).sum() == h


CIRCLE_25 = [(5, 0), (4, 3), (3, 4), (0, 5), (-3, 4), (-4, 3), (-5, 0), (-4, -3), (-3, -4), (0, -5), (3, -4),
             (4, -3)]  # every integer point of x^2 + y^2 = 25: all co-circular


@settings(derandomize=True, max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.integers(-4, 4), st.integers(-4, 4)), min_size=3, max_size=60, unique=True),
       st.integers(0, 2**32 - 1), st.booleans())
def test_ties_come_out_broken_by_the_mesh_rule_whatever_the_insertion_order(cells, seed, circle):
    # Integer grids (co-circular quads everywhere) and points all on one circle, inserted in any order: the tie
    # rule leaves Lawson's flips nothing to do, so the mesh needs no settling.
    pts = np.array(CIRCLE_25 if circle else cells, dtype=float)
    rng = np.random.default_rng(seed)
    pts = pts[rng.permutation(len(pts))]  # the ids the rule reads, shuffled
    status, simp, nbr, _, _ = delaunay._bowyer_watson(pts, rng.permutation(len(pts)).astype(np.int64))
    if status == delaunay.COLLINEAR:
        assert np.all(orient2d(pts[0], pts[1], pts[2:]) == 0)
        return
    assert status == delaunay.OK
    assert settle(simp.copy(), nbr.copy(), pts) == 0
    mesh = Mesh(pts, np.zeros(len(pts)), triangulation=(simp, nbr))  # checked and settled as given
    check_valid_mesh(mesh)
    assert mesh_triangles(mesh) == {tuple(sorted(r)) for r in simp.tolist()}


def test_scene_meshes_match_qhull_once_settled():
    # The road's regular boundary rows make quads Qhull rounds one way and the exact sign another, and co-circular
    # ones where the insertion order decides; settled by the tie rule, the triangles are the same.
    from topochannel.mesh import _backend_mesh

    scene, _, _ = road_scene(3, n_pedestrians=55, length=100.0, width=10.0, spacing=0.6)
    pts = np.vstack([scene.positions, corner_nodes(scene.area, 5.0)])
    ours, qhull = incremental(pts), Mesh(pts, np.zeros(len(pts)), backend="scipy")
    raw = [_backend_mesh(pts, b)[0] for b in ("incremental", "scipy")]
    assert len(set(map(tuple, np.sort(raw[0], axis=1).tolist())) ^ set(map(tuple, np.sort(raw[1], axis=1).tolist())))
    assert mesh_triangles(ours) == mesh_triangles(qhull)


def test_points_a_last_bit_apart_are_both_kept():
    # 3e-17 and the next double: distinct nodes 6e-33 m apart. Centred on (5, 5), as Qhull sees them, they are one
    # point, and Qhull leaves one out (a node would go missing): the scipy backend then hands the points to the
    # exact one, which works on them as given and keeps both.
    x = 3e-17
    pts = np.array([[0, 0], [10, 0], [0, 10], [10, 10], [x, 5], [np.nextafter(x, 1.0), 5], [5, 5]], dtype=float)
    mesh = incremental(pts)
    assert np.array_equal(np.unique(mesh.simplices), np.arange(7))
    assert mesh.n_triangles == 2 * 7 - 2 - 4
    qhull = Mesh(pts, np.zeros(7), backend="scipy")
    assert np.array_equal(qhull.simplices, mesh.simplices)
    check_valid_mesh(qhull)


def test_exact_rows_are_not_turned_by_the_float_orientation():
    # Qhull leaves point 5 out, so the exact backend makes the mesh; its rows are counter-clockwise exactly, and
    # the near-collinear points along y = x / 10 make triangles that the float orientation would misjudge and turn.
    pts = np.array([[0, 0], [10, 1], [0, 10], [10, 10], [3e-17, 5], [3.0000000000000007e-17, 5],
                    [1.5127642046524108, 0.1512764204652411], [3.1559482297027577, 0.3155948229702759],
                    [9.396764581944991, 0.9396764581944992], [9.414544223994167, 0.9414544223994166]])
    mesh = Mesh(pts, np.zeros(10), backend="scipy")
    check_valid_mesh(mesh)
    assert np.array_equal(np.unique(mesh.simplices), np.arange(10))


def test_points_neither_backend_can_separate_are_an_error(monkeypatch):
    # Beyond the expansions' range (1e45 m) the exact backend, which is asked, cannot help where Qhull merges two
    # points.
    pts = np.array([[x, y] for x in range(4) for y in range(3)] + [[1.0, 1.0]], dtype=float) * 1e45
    pts[-1, 0] = np.nextafter(pts[-1, 0], np.inf)
    asked = []
    real = delaunay.triangulate
    monkeypatch.setattr(delaunay, "triangulate", lambda p: asked.append(len(p)) or real(p))
    with pytest.raises(MeshError, match="left point 4 out: neither Qhull nor the exact backend can separate it "
                                        "from point 12"):
        Mesh(pts, np.zeros(13), backend="scipy")
    assert asked == [13]


def test_bad_inputs_raise_mesh_errors_naming_what_is_wrong():
    with pytest.raises(MeshError, match="at least 3"):
        Mesh(np.array([[0.0, 0.0], [1.0, 0.0]]), np.zeros(2), backend="incremental")
    with pytest.raises(MeshError, match="collinear"):
        Mesh(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [5.0, 5.0]]), np.zeros(4), backend="incremental")
    with pytest.raises(MeshError, match="points 1 and 3 coincide"):
        Mesh(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 0.0]]), np.zeros(4), backend="incremental")
    with pytest.raises(MeshError, match="points 0 and 2 coincide"):  # on a line: the duplicate is named first
        Mesh(np.array([[0.0, 0.0], [1.0, 1.0], [0.0, 0.0]]), np.zeros(3), backend="incremental")


def test_signs_beyond_the_expansions_hand_over_to_qhull():
    # A grid of 1e45 m steps: its collinear and co-circular signs are too close for the float filter and its
    # coordinates lie outside predicates.EXACT_RANGE, so the backend cannot give exact signs there, and hands the
    # points to Qhull instead of guessing.
    pts = np.array([[x, y] for x in range(5) for y in range(4)], dtype=float) * 1e45
    status, *_ = delaunay.triangulate(pts)
    assert status == delaunay.UNDECIDABLE
    ours, qhull = Mesh(pts, np.zeros(20), backend="incremental"), Mesh(pts, np.zeros(20), backend="scipy")
    assert np.array_equal(ours.simplices, qhull.simplices)
    assert np.array_equal(ours.neighbors, qhull.neighbors)


def test_plans_with_the_incremental_backend_are_valid_and_qhulls():
    cfg = tc.PlannerConfig(mesh_backend="scipy")
    for seed in range(6):
        scene, ego, goal = road_scene(seed)
        ours, qhull = tc.plan(scene, ego, goal), tc.plan(scene, ego, goal, config=cfg)
        for seg in ours.segments:
            check_valid_mesh(seg.mesh)
        assert ours.status == qhull.status and len(ours.segments) == len(qhull.segments)
        assert np.array_equal(ours.path, qhull.path) if ours.path is not None else qhull.path is None


@pytest.mark.parametrize("call", [delaunay.triangulate, delaunay.insertion_order, delaunay.hilbert_order])
def test_points_that_are_not_an_n_by_2_array_are_refused(call):
    # Was: numba's TypingError for a 1-D array; an (N, 3) array read as its first two columns, row by row (a
    # duplicate of points 0 and 1 for four rows of zeros).
    with pytest.raises(MeshError, match=r"points must be an \(N, 2\) array, got shape \(3,\)"):
        call(np.array([0.0, 1.0, 2.0]))
    with pytest.raises(MeshError, match=r"points must be an \(N, 2\) array, got shape \(4, 3\)"):
        call(np.zeros((4, 3)))
    with pytest.raises(MeshError, match="points must be numbers, got text"):
        call([["a", "b"]] * 3)
    with pytest.raises(MeshError, match="points must be real numbers, got a complex128 array"):
        call(np.zeros((3, 2), dtype=complex))
    assert len(call([])) in (0, 4)  # no points: no order, or the COLLINEAR status and its empty arrays
