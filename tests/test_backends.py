"""The optional Triangle backend gives the Delaunay mesh Qhull gives, in the same form, and fails clearly."""

import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import topochannel as tc
from topochannel.errors import InvalidConfigError, MeshError
from topochannel.examples import road_scene
from topochannel.mesh import Mesh, corner_nodes

from helpers import check_valid_mesh, mesh_triangles

triangle = pytest.importorskip("triangle", reason="the optional backend's package triangle is not installed")


def test_hand_checked_square_with_a_centre():
    # A unit square with its centre: four triangles around the centre, whatever the backend.
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]])
    mesh = Mesh(pts, np.zeros(5), backend="triangle")
    check_valid_mesh(mesh)
    assert mesh_triangles(mesh) == {(0, 1, 4), (1, 2, 4), (2, 3, 4), (0, 3, 4)}
    assert (mesh.neighbors == -1).sum() == 4  # the square's four sides are the hull


@settings(derandomize=True, max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 200), st.sampled_from([1.0, 1e-3, 1e6]))
def test_same_mesh_as_qhull_on_points_in_general_position(seed, n, scale):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0.0, 10.0, (n, 2)) * scale + (5e5 if scale == 1e6 else 0.0)
    ours = Mesh(pts, np.zeros(n), backend="triangle")
    check_valid_mesh(ours)
    assert mesh_triangles(ours) == mesh_triangles(Mesh(pts, np.zeros(n), backend="scipy"))


def test_road_scene_is_exactly_delaunay_and_qhulls():
    scene, ego, goal = road_scene(3, n_pedestrians=55, length=100.0, width=10.0, spacing=0.6)
    pts = np.vstack([scene.positions, corner_nodes(scene.area, 5.0)])
    ours = Mesh(pts, np.zeros(len(pts)), backend="triangle")
    qhull = Mesh(pts, np.zeros(len(pts)), backend="scipy")
    check_valid_mesh(ours)
    # The boundary rows' rectangles are co-circular, where Triangle and Qhull each choose their own diagonal (28 of
    # 876 triangles differed here); both meshes are settled by the tie rule.
    assert mesh_triangles(ours) == mesh_triangles(qhull)


def test_plans_match_the_default_backend_on_the_synthetic_road():
    # The meshes are the same (the tie rule settles co-circular nodes): so are the plans, segment by segment.
    cfg = tc.PlannerConfig(mesh_backend="triangle")
    succeeded = 0
    for seed in range(1, 7):
        scene, ego, goal = road_scene(seed)
        ours, default = tc.plan(scene, ego, goal, config=cfg), tc.plan(scene, ego, goal)
        assert ours.status == default.status
        assert len(ours.segments) == len(default.segments)
        for a, b in zip(ours.segments, default.segments):
            assert np.array_equal(a.triangles, b.triangles)
            assert a.t_end == pytest.approx(b.t_end, abs=1e-9)
        succeeded += ours.ok
    assert succeeded >= 3


def test_bad_inputs_raise_mesh_errors():
    with pytest.raises(MeshError, match="at least 3"):
        Mesh(np.zeros((2, 2)) + [[0, 0], [1, 0]], np.zeros(2), backend="triangle")
    with pytest.raises(MeshError, match="collinear"):
        Mesh(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]), np.zeros(3), backend="triangle")
    with pytest.raises(MeshError, match="points 2 and 3 coincide"):  # Triangle leaves one out; the exact backend
        Mesh(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 1.0]]), np.zeros(4), backend="triangle")


def test_points_centring_merges_go_to_the_exact_backend():
    # Centred on (5, 5), 3e-17 and the next double are one point to Triangle, which leaves one out: the mesh is then
    # the incremental backend's, on the points as given, with every point.
    x = 3e-17
    pts = np.array([[0, 0], [10, 0], [0, 10], [10, 10], [x, 5], [np.nextafter(x, 1.0), 5], [5, 5]], dtype=float)
    mesh = Mesh(pts, np.zeros(7), backend="triangle")
    check_valid_mesh(mesh)
    assert np.array_equal(mesh.simplices, Mesh(pts, np.zeros(7), backend="incremental").simplices)


def test_missing_package_and_unknown_backend_are_named(monkeypatch):
    monkeypatch.setitem(sys.modules, "triangle", None)  # import triangle now raises ImportError
    with pytest.raises(MeshError, match=r"pip install 'topochannel\[triangle\]'"):
        Mesh(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]), np.zeros(3), backend="triangle")
    with pytest.raises(InvalidConfigError, match="scipy.*triangle"):
        tc.PlannerConfig(mesh_backend="cgal")


@pytest.mark.parametrize("backend, updates, kinetic", [
    ("scipy", "auto", True), ("triangle", "auto", True), ("scipy", "rebuild", False), ("triangle", "rebuild", False),
    ("triangle", "kinetic", True),
])
def test_mesh_updates_choose_how_predicted_meshes_are_made(monkeypatch, backend, updates, kinetic):
    calls = []
    moved = Mesh._moved  # what the planner calls

    def counting(self, *args, **kwargs):
        calls.append(args)
        return moved(self, *args, **kwargs)

    monkeypatch.setattr(Mesh, "_moved", counting)
    cfg = tc.PlannerConfig(mesh_backend=backend, mesh_updates=updates)
    assert cfg.kinetic_updates == kinetic
    scene, ego, goal = road_scene(2)
    plan = tc.plan(scene, ego, goal, config=cfg)
    assert len(plan.segments) >= 2  # at least one predicted mesh was made
    assert bool(calls) == kinetic


def test_unknown_mesh_updates_lists_the_valid_ones():
    with pytest.raises(InvalidConfigError, match="'auto', 'kinetic', 'rebuild'"):
        tc.PlannerConfig(mesh_updates="lazy")


def test_inputs_triangle_cannot_take_are_refused_before_it_runs():
    rng = np.random.default_rng(3)
    with pytest.raises(MeshError, match="beyond the 1e\\+70 m"):
        Mesh(rng.random((30, 2)) * 1e80, np.zeros(30), backend="triangle")
    with pytest.raises(MeshError, match="collinear"):
        Mesh(np.zeros((3, 2)), np.zeros(3), backend="triangle")  # Triangle itself would crash on these
    with pytest.raises(MeshError, match="collinear"):
        Mesh(np.array([[1.0, 0.0], [1.0, 2.0], [1.0, 5.0]]), np.zeros(3), backend="triangle")
    # Far from the origin but small in extent is fine: coordinates are taken relative to their centre.
    pts = rng.random((30, 2)) * 10 + 4e6  # a map frame (UTM northing)
    assert Mesh(pts, np.zeros(30), backend="triangle").n_triangles > 0
