"""Co-circular ties: every way of making a mesh (each backend, a given triangulation, a kinetic update, a carried
mesh) takes the diagonal that avoids the highest node id of four co-circular nodes, so that the mesh, and the plan,
depend on the node positions and their numbering only."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import topochannel as tc
from topochannel.errors import MeshError
from topochannel.examples import road_scene
from topochannel.kinetic import settle, tie_flips
from topochannel.mesh import Mesh

from helpers import check_valid_mesh, mesh_triangles
from regression import digest

try:
    import triangle  # noqa: F401

    BACKENDS = ("scipy", "incremental", "triangle")
except ImportError:
    BACKENDS = ("scipy", "incremental")

# The twelve integer points on the circle of radius 5 about the origin: exactly co-circular in floats, in order
# around it.
CIRCLE = np.array([[5, 0], [4, 3], [3, 4], [0, 5], [-3, 4], [-4, 3], [-5, 0], [-4, -3], [-3, -4], [0, -5], [3, -4],
                   [4, -3]], dtype=float)


def _ear_clipped(ids: list[int]) -> set:
    """The tie rule's triangulation of a convex co-circular polygon whose nodes are ``ids`` in order around it, by
    hand: the highest id gets no diagonal, so its triangle with its two neighbours is cut off, and so on."""
    ring = list(ids)
    out = set()
    while len(ring) > 3:
        k = ring.index(max(ring))
        out.add(tuple(sorted((ring[k - 1], ring[k], ring[(k + 1) % len(ring)]))))
        ring.pop(k)
    out.add(tuple(sorted(ring)))
    return out


def test_tie_rule_by_hand():
    # Edge b-c between (a, b, c) and (d, c, b) gives way where b or c holds the highest id.
    assert tie_flips(0, 3, 1, 2) and tie_flips(0, 1, 3, 2)
    assert not tie_flips(3, 1, 2, 0) and not tie_flips(0, 1, 2, 3)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("labels", list(itertools.permutations(range(4))))
def test_a_square_takes_the_diagonal_away_from_its_highest_node(backend, labels):
    # Corners (0, 0), (2, 0), (2, 2), (0, 2) carry the ids ``labels``: id 3 and the corner across from it are not
    # joined, so no triangle holds both.
    corners = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    pts = np.empty((4, 2))
    pts[list(labels)] = corners
    mesh = Mesh(pts, np.zeros(4), backend=backend)
    check_valid_mesh(mesh)
    top = labels.index(3)  # the corner holding id 3
    across = labels[(top + 2) % 4]
    assert mesh_triangles(mesh) == _ear_clipped(list(labels))
    assert not any({3, across} <= set(t) for t in mesh_triangles(mesh))


@settings(derandomize=True, max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(4, 12), st.sampled_from([1.0, 2.0**-30, 2.0**150, 2.0**-150, 2.0**-270]))
def test_a_cocircular_polygon_is_cut_from_its_highest_node_down(seed, k, scale):
    # 2**150 and 2**-150 put the coordinates past EXACT_RANGE: the signs then come from integers; at 2**-270 the
    # float filter's products underflow.
    rng = np.random.default_rng(seed)
    around = np.sort(rng.choice(len(CIRCLE), k, replace=False))  # k corners, in order around the circle
    ids = rng.permutation(k)  # the node id of each corner
    pts = np.empty((k, 2))
    pts[ids] = CIRCLE[around] * scale
    want = _ear_clipped(ids.tolist())
    for backend in BACKENDS:
        mesh = Mesh(pts, np.zeros(k), backend=backend)
        check_valid_mesh(mesh)
        assert mesh_triangles(mesh) == want, backend


def _lattice(seed: int) -> np.ndarray:
    """Distinct nodes of a 7 x 7 integer grid in a random order, with four corner nodes last: co-circular quads
    everywhere."""
    rng = np.random.default_rng(seed)
    grid = np.stack(np.meshgrid(np.arange(7.0), np.arange(7.0)), -1).reshape(-1, 2)
    pts = grid[rng.choice(len(grid), int(rng.integers(6, len(grid) + 1)), replace=False)]
    return np.vstack([pts, [[-20.0, -20.0], [30.0, -20.0], [30.0, 30.0], [-20.0, 30.0]]])


@settings(derandomize=True, max_examples=40, deadline=None)
@given(st.integers(0, 10_000))
def test_every_backend_and_a_given_triangulation_give_one_mesh(seed):
    pts = _lattice(seed)
    meshes = [Mesh(pts, np.zeros(len(pts)), backend=b) for b in BACKENDS]
    for m in meshes:
        check_valid_mesh(m)
    assert all(mesh_triangles(m) == mesh_triangles(meshes[0]) for m in meshes[1:])
    # Any triangulation given as Delaunay is settled the same way: here Qhull's rows, unsettled.
    from scipy.spatial import Delaunay

    q = Delaunay(pts)
    given_mesh = Mesh(pts, np.zeros(len(pts)), triangulation=(q.simplices, q.neighbors))
    check_valid_mesh(given_mesh)
    assert mesh_triangles(given_mesh) == mesh_triangles(meshes[0])


@settings(derandomize=True, max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from([0.5, 1.0]))
def test_a_kinetic_update_onto_a_lattice_gives_the_fresh_mesh(seed, t):
    _onto_a_lattice(seed, t)


def test_kinetic_updates_and_carries_onto_lattices_mostly_apply():
    # The test above accepts None (triangulate anew); here such cases must mostly be carried by flips: all 30 over
    # half a step, 14 of 30 over a whole one (where more nodes pass each other on one spot).
    half = np.array([_onto_a_lattice(seed, 0.5) for seed in range(30)])
    whole = np.array([_onto_a_lattice(seed, 1.0) for seed in range(30)])
    assert half.sum(axis=0).min() >= 25 and whole.sum(axis=0).min() >= 10


def _onto_a_lattice(seed: int, t: float) -> tuple[bool, bool]:
    """Nodes that reach integer-grid positions at ``t`` from half-integer ones, at half-integer velocities: the
    update meets co-circular quads on the way and at its end. Whether the update and the carry applied."""
    rng = np.random.default_rng(seed)
    end = _lattice(seed)
    vel = rng.integers(-2, 3, end.shape) * 0.5
    vel[-4:] = 0.0
    base = end - vel * t  # exact: small multiples of 1/4
    for _ in range(len(end)):  # nodes that would start on one spot stay still (every node still: no clash)
        _, inverse, counts = np.unique(base, axis=0, return_inverse=True, return_counts=True)
        clash = counts[inverse.ravel()] > 1
        if not clash.any():
            break
        vel[clash] = 0.0
        base = end - vel * t
    start = Mesh(base, np.zeros(len(base)))
    moved = start.moved(base, vel, 0.0, t)
    fresh = Mesh(end, np.zeros(len(end)))
    if moved is not None:
        check_valid_mesh(moved)
        assert mesh_triangles(moved) == mesh_triangles(fresh)
    carried = start.carried_to(end)
    if carried is not None:
        check_valid_mesh(carried)
        assert mesh_triangles(carried) == mesh_triangles(fresh)
    return moved is not None, carried is not None


def test_a_small_jitter_carried_onto_a_lattice_needs_tie_flips():
    # The jittered grid's mesh takes either diagonal of each square as its jitter says; carried back onto the grid,
    # every square must take the tie rule's diagonal, which needs flips of exact ties.
    rng = np.random.default_rng(5)
    grid = np.stack(np.meshgrid(np.arange(4.0), np.arange(4.0)), -1).reshape(-1, 2)
    grid = np.vstack([grid, [[-20.0, -20.0], [30.0, -20.0], [30.0, 30.0], [-20.0, 30.0]]])
    jitter = grid + np.vstack([rng.uniform(-1e-3, 1e-3, (16, 2)), np.zeros((4, 2))])
    old = Mesh(jitter, np.zeros(len(grid)))
    fresh = Mesh(grid, np.zeros(len(grid)))
    assert mesh_triangles(old) != mesh_triangles(fresh)
    carried = old.carried_to(grid)
    assert carried is not None
    check_valid_mesh(carried)
    assert mesh_triangles(carried) == mesh_triangles(fresh)


@pytest.mark.parametrize("mode", ["exact", "sampled"])
def test_plans_do_not_depend_on_the_backend(mode):
    # The built-in road's boundary rows make co-circular rectangles, where Qhull, the incremental backend and
    # Triangle each had their own diagonal before the tie rule (seeds 1 and 6 planned otherwise with Qhull).
    found = 0
    for seed in range(1, 9):
        scene, ego, goal = road_scene(seed)
        want = digest(tc.plan(scene, ego, goal, config=tc.PlannerConfig(event_mode=mode)))
        found += bool(want["segments"])
        for backend in ("scipy", "triangle") if "triangle" in BACKENDS else ("scipy",):
            cfg = tc.PlannerConfig(event_mode=mode, mesh_backend=backend)
            assert digest(tc.plan(scene, ego, goal, config=cfg)) == want
    assert found >= 6


def test_locate_on_an_edge_does_not_depend_on_the_row_order():
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [1.0, 5.0]])
    mesh = Mesh(pts, np.zeros(5))
    on_edge = np.array([[1.0, 1.0], [1.0, 2.0], [2.0, 2.0]])  # the diagonal's midpoint, the top side, a corner
    want = [tuple(mesh.simplices[t]) for t in mesh.locate(on_edge)]
    flipped = Mesh(pts, np.zeros(5), triangulation=(mesh.simplices[::-1], _reversed_neighbours(mesh.neighbors)))
    assert [tuple(flipped.simplices[t]) for t in flipped.locate(on_edge)] == want
    # Of the triangles holding each point, the one of lowest node ids in order.
    for q, tri in zip(on_edge, want):
        holders = [tuple(s) for s in mesh.simplices if _holds(pts[s], q)]
        assert len(holders) >= 2 and tri == min(holders)


def _reversed_neighbours(nbr: np.ndarray) -> np.ndarray:
    n = len(nbr)
    return np.where(nbr >= 0, n - 1 - nbr, -1)[::-1]


def _holds(tri: np.ndarray, q: np.ndarray) -> bool:
    def cross(u, w):  # of 2-D vectors (numpy 2 deprecates np.cross of them)
        return u[0] * w[1] - u[1] * w[0]

    return all(cross(tri[(i + 1) % 3] - tri[i], q - tri[i]) >= 0 for i in range(3))


def test_settle_refuses_neighbours_out_of_step():
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
    simp = np.array([[0, 1, 2], [0, 2, 3]])
    nbr = np.array([[-1, 1, -1], [-1, -1, -1]])  # triangle 1 does not name triangle 0 back
    assert settle(simp.copy(), nbr.copy(), pts) == -1
    with pytest.raises(MeshError, match="neighbour entries do not answer each other"):
        Mesh(pts, np.zeros(4), triangulation=(simp, nbr))


SQUARE = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])


@pytest.mark.parametrize("simp, nbr, message", [
    ([[0, 1, 2], [0, 2, 3]], [[-1, 10**6, -1], [-1, -1, 0]], r"neighbors must hold triangle ids in \[0, 2\)"),
    ([[0, 1, 2], [0, 2, 9]], [[-1, 1, -1], [-1, -1, 0]], r"simplices must hold node ids in \[0, 4\), got 0..9"),
    ([[0, 2, 1], [0, 3, 2]], [[-1, -1, 1], [-1, 0, -1]], "triangle \\[0, 2, 1\\] is clockwise"),
    ([[0, 1, 2]], [[-1, -1, -1]], "node 3 is in no triangle"),
    ([[0, 1, 2], [0, 2, 3]], [[-1, 1, -1]], "two \\(T, 3\\) int arrays of one shape"),
    ([[0.0, 1, 2], [0, 2, 3]], [[-1, 1, -1], [-1, -1, 0]], "must be int arrays"),
])
def test_a_given_triangulation_is_checked_before_it_is_read(simp, nbr, message):
    with pytest.raises(MeshError, match=message):
        Mesh(SQUARE, np.zeros(4), triangulation=(np.array(simp), np.array(nbr)))


def _without(mesh: Mesh, tri: int) -> tuple[np.ndarray, np.ndarray]:
    """The mesh's rows without triangle ``tri``, its neighbours there made boundary edges."""
    keep = np.arange(mesh.n_triangles) != tri
    remap = np.cumsum(keep) - 1
    nbr = np.where(mesh.neighbors >= 0, remap[np.maximum(mesh.neighbors, 0)], -1)
    nbr[mesh.neighbors == tri] = -1
    return mesh.simplices[keep], nbr[keep]


def test_a_given_triangulation_with_a_hole_or_a_dent_is_refused():
    # A square with its centre: four triangles round the centre; without one of them the boundary dents in to the
    # centre.
    pts = np.vstack([SQUARE, [[1.0, 1.0]]])
    mesh = Mesh(pts, np.zeros(5))
    with pytest.raises(MeshError, match="hull is not convex at node 4"):
        Mesh(pts, np.zeros(5), triangulation=_without(mesh, 1))
    # A jittered grid without a triangle that touches no hull edge: a hole, a second boundary loop.
    rng = np.random.default_rng(3)
    grid = np.stack(np.meshgrid(np.arange(5.0), np.arange(5.0)), -1).reshape(-1, 2) + rng.uniform(-0.1, 0.1, (25, 2))
    mesh = Mesh(grid, np.zeros(25))
    inner = int(np.flatnonzero((mesh.neighbors >= 0).all(axis=1) & (mesh.simplices.min(axis=1) > 5))[0])
    with pytest.raises(MeshError, match="boundary is not one loop"):
        Mesh(grid, np.zeros(25), triangulation=_without(mesh, inner))
    line = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 1.0]])
    with pytest.raises(MeshError, match="triangle \\[0, 1, 2\\] is flat"):
        Mesh(line, np.zeros(4), triangulation=(np.array([[0, 1, 2], [0, 2, 3]]), np.array([[-1, 1, -1],
                                                                                            [-1, -1, 0]])))


@pytest.mark.parametrize("pts", [
    [[0, 0], [0.1, 1e-17], [0.2, 0], [0, 1]],  # a node 1e-17 m inside the hull: Qhull and Triangle drop its sliver
    [[0, 0], [0.1, 0.1], [0.2, 0.2], [0.30000000000000004, 0.30000000000000004], [0, 1]],  # nearly collinear
])
def test_rounding_backends_meshes_of_nearly_collinear_hull_nodes_are_checked(pts):
    # Their own meshes are not triangulations of the points as given (a dent in the hull, a flat triangle); the
    # exact backend makes the mesh instead.
    pts = np.array(pts, dtype=float)
    want = Mesh(pts, np.zeros(len(pts)), backend="incremental")
    check_valid_mesh(want)
    for backend in BACKENDS:
        mesh = Mesh(pts, np.zeros(len(pts)), backend=backend)
        check_valid_mesh(mesh)
        assert mesh_triangles(mesh) == mesh_triangles(want)


def test_the_float_filter_leaves_underflowing_signs_to_the_exact_path():
    from topochannel.predicates import UNDECIDED, incircle, incircle_filter

    # At 2**-274 m the in-circle products underflow; the float determinant has the wrong sign.
    quad = np.array([[-60, 25], [60, 25], [63, -16], [56, -32]], dtype=float) * 2.0**-274
    assert incircle_filter(*quad.ravel()) == UNDECIDED
    assert incircle(quad[0], quad[1], quad[2], quad[3]) < 0
    assert incircle(*(quad * 2.0**274)) < 0
    # Mixed magnitudes: one product is subnormal and a lift of 1e74 m^2 carries its error (the exact sign is +1).
    mixed = [(1e37, 0.0), (1.7503831484265465e-228, 5.9444256594734305e-96), (0.0, 3.6693985552305124e-96),
             (0.0, 0.0)]
    assert incircle_filter(*np.ravel(mixed)) == UNDECIDED
    assert incircle(*mixed) > 0


@pytest.mark.skipif("triangle" not in BACKENDS, reason="the optional backend's package triangle is not installed")
def test_triangles_broken_meshes_of_tiny_coordinates_go_to_qhull():
    # Near 1e-80 m Triangle's own mesh is broken (a boundary that winds twice) and the exact backend cannot decide
    # the signs: Qhull makes the mesh, settled by integer signs.
    pts = np.random.default_rng(4).random((40, 2)) * 1e-80
    mesh = Mesh(pts, np.zeros(40), backend="triangle")
    check_valid_mesh(mesh)
    assert mesh_triangles(mesh) == mesh_triangles(Mesh(pts, np.zeros(40), backend="scipy"))


def test_products_that_underflow_harmlessly_still_decide():
    # y offsets of 1e-300 m: their squares underflow, but beside lifts of about 1 m^2 that changes no sign; the
    # default backend decides every sign and keeps the sliver triangles (before the allowance it gave up).
    pts = np.array([[0, 0], [1, 1e-300], [2, 0], [3, -1e-300], [1.5, 1]])
    from topochannel import delaunay

    assert delaunay.triangulate(pts)[0] == delaunay.OK
    mesh = Mesh(pts, np.zeros(5))
    check_valid_mesh(mesh)
    assert mesh.n_triangles == 5


def test_overflowing_signs_are_exact_and_finite():
    from topochannel.predicates import incircle, orient2d

    o = orient2d((-1e300, -1e300), (1e300, 5e299), (0.0, 0.0))
    assert np.isfinite(o) and o > 0
    i = incircle((0.0, 0.0), (1e300, 1e300), (-1e300, 1e300), (0.0, 1e300))
    assert np.isfinite(i) and i > 0
    # A valid triangulation of points near the float range's end is accepted as given.
    pts = np.random.default_rng(0).random((50, 2)) - 0.5
    mesh = Mesh(pts, np.zeros(50))
    big = Mesh(pts * 2.0**520, np.zeros(50), triangulation=(mesh.simplices, mesh.neighbors))
    assert mesh_triangles(big) == mesh_triangles(mesh)


@pytest.mark.parametrize("shape", [(4, 3), (4, 1), (4,)])
def test_points_of_another_shape_are_a_mesh_error(shape):
    with pytest.raises(MeshError, match=r"points must be an \(M, 2\) array"):
        Mesh(np.zeros(shape), np.zeros(4), triangulation=(np.array([[0, 1, 2]]), np.array([[-1, -1, -1]])))


def test_tie_rule_refuses_ids_that_are_not_node_ids():
    # Was: numba's TypingError for a string; a fraction or a bool was compared as a number.
    from topochannel.errors import QueryError

    for bad in ("a", 1.5, None, True, -1):
        with pytest.raises(QueryError, match=r"d must be a node id, an integer >= 0, got"):
            tie_flips(1, 2, 3, bad)
    with pytest.raises(QueryError, match=r"a must be a node id, an integer >= 0, got"):
        tie_flips(np.float64(0.0), 2, 3, 1)
    assert tie_flips(np.int64(0), np.int32(3), 1, 2) is True and tie_flips(0, 1, 2, 2**70) is False
