"""Virtual nodes: spacing, placement along polylines and rings, walls, and add_boundaries."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import topochannel as tc
from topochannel.boundary import add_boundaries, boundary_nodes, boundary_spacing


def test_boundary_spacing_by_hand():
    # The portal between neighbours s apart is s - 2 r wide; passable from 2 (ego + padding).
    assert boundary_spacing(1.0, 0.2) == pytest.approx(0.9 * 2.4)
    assert boundary_spacing(0.5, 0.1, node_radius=0.2, factor=0.5) == pytest.approx(0.5 * 2 * 0.8)
    s = boundary_spacing(1.0, 0.2, node_radius=0.1)
    assert s - 2 * 0.1 < 2 * (1.0 + 0.2)


@pytest.mark.parametrize("kwargs, field", [
    (dict(ego_radius=1.0, padding=0.2, factor=1.0), "factor"),
    (dict(ego_radius=1.0, padding=0.2, factor=0.0), "factor"),
    (dict(ego_radius=0.0, padding=0.0), "ego_radius"),
    (dict(ego_radius=float("nan"), padding=0.2), "ego_radius"),
    (dict(ego_radius="one", padding=0.2), "ego_radius"),
    (dict(ego_radius=None, padding=0.2), "ego_radius"),
    (dict(ego_radius=1.0, padding=[0.2]), "padding"),
    (dict(ego_radius=1.0, padding=0.2, node_radius=-5.0), "node_radius"),
    (dict(ego_radius=1e308, padding=1e308), "ego_radius"),  # the sum overflows
])
def test_boundary_spacing_bad_input(kwargs, field):
    with pytest.raises(tc.InvalidSceneError) as info:
        boundary_spacing(**kwargs)
    assert info.value.field == field


def test_boundary_spacing_names_the_overflowing_sum():
    with pytest.raises(tc.InvalidSceneError, match=r"2 \* \(ego_radius \+ padding \+ node_radius\) must be finite"):
        boundary_spacing(1e308, 1e308)


def test_polyline_nodes_and_walls_by_hand():
    pos, walls = boundary_nodes([np.array([[0.0, 0.0], [10.0, 0.0]])], spacing=3.0)
    # ceil(10 / 3) = 4 equal pieces of 2.5 m.
    assert np.allclose(pos, [[0, 0], [2.5, 0], [5, 0], [7.5, 0], [10, 0]])
    assert walls.tolist() == [[0, 1], [1, 2], [2, 3], [3, 4]]
    # A spacing that divides the length exactly gives no extra node.
    pos, _ = boundary_nodes([np.array([[0.0, 0.0], [10.0, 0.0]])], spacing=2.5)
    assert len(pos) == 5


def test_ring_closes_and_shared_points_merge():
    square = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0], [0.0, 0.0]])
    pos, walls = boundary_nodes([square], spacing=2.0)
    assert len(pos) == 8 and len(walls) == 8
    assert sorted(np.bincount(walls.ravel()).tolist()) == [2] * 8  # every node on two walls: a closed loop
    pos, walls = boundary_nodes([square[:4]], spacing=2.0, closed=True)
    assert len(pos) == 8 and len(walls) == 8
    pos, walls = boundary_nodes([square[:4]], spacing=2.0, closed=False)
    assert len(pos) == 7 and len(walls) == 6
    # Two lines meeting at (4, 0) share that node.
    pos, walls = boundary_nodes([np.array([[0.0, 0.0], [4.0, 0.0]]), np.array([[4.0, 0.0], [4.0, 4.0]])], 2.0)
    assert len(pos) == 5 and len(walls) == 4


@settings(derandomize=True, max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(-20, 20), st.floats(-20, 20)), min_size=2, max_size=6),
       st.floats(0.3, 5.0))
def test_gaps_never_exceed_spacing(points, spacing):
    line = np.array(points)
    if not np.any(np.diff(line, axis=0) != 0):
        return
    pos, walls = boundary_nodes([line], spacing, closed=False)
    gaps = np.linalg.norm(pos[walls[:, 0]] - pos[walls[:, 1]], axis=1)
    assert np.all(gaps <= spacing * (1 + 1e-9))
    assert np.all(np.any(pos[walls[:, 0]] != pos[walls[:, 1]], axis=1))  # no wall joins a node to itself
    # Every input vertex is a node.
    for p in line:
        assert np.min(np.linalg.norm(pos - p, axis=1)) == 0.0


def test_bad_lines():
    with pytest.raises(tc.InvalidSceneError, match=r"lines\[1\]"):
        boundary_nodes([np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([[2.0, 2.0], [2.0, 2.0]])], 1.0)
    with pytest.raises(tc.InvalidSceneError, match="spacing"):
        boundary_nodes([np.array([[0.0, 0.0], [1.0, 0.0]])], 0.0)
    with pytest.raises(tc.InvalidSceneError, match="closed"):
        boundary_nodes([np.array([[0.0, 0.0], [1.0, 0.0]])], 1.0, closed=[True, False])
    with pytest.raises(tc.InvalidSceneError, match=r"lines\[0\]"):
        boundary_nodes([np.array([[0.0, np.nan], [1.0, 0.0]])], 1.0)
    line = np.array([[0.0, 0.0], [1.0, 0.0]])
    for args, field in [(([line], "one"), "spacing"), (([line], None), "spacing"), (([line], [1.0]), "spacing"),
                        ((None, 1.0), "lines"), (((x for x in [line]), 1.0), "lines"), (("abc", 1.0), "lines"),
                        (([line], 1.0, "yes"), "closed")]:
        with pytest.raises(tc.InvalidSceneError) as info:
            boundary_nodes(*args)
        assert info.value.field == field, args
    ring = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])  # closed=True needs three points
    assert np.array_equal(boundary_nodes([ring], 0.5, closed=np.True_)[1], boundary_nodes([ring], 0.5, True)[1])


def test_lines_past_the_floats_are_refused_without_a_warning():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # each once warned of an overflow before its error
        for lines, spacing in (([[[-1e308, 0.0], [1e308, 0.0]]], 1.0), ([[[0.0, 0.0], [1.0, 0.0]]], 5e-324)):
            with pytest.raises(tc.InvalidSceneError, match=r"lines\[0\]: needs inf boundary nodes"):
                boundary_nodes(lines, spacing)


def test_add_boundaries_bad_input():
    scene = tc.Scene([[1.0, 1.0]], [[0.5, 0.0]], [0.3], ["dynamic"], area=[-1, -1, 11, 3])
    line = [np.array([[0.0, 0.0], [10.0, 0.0]])]
    with pytest.raises(tc.InvalidSceneError, match="scene: must be a Scene, got str"):
        add_boundaries("x", line, 3.0)
    with pytest.raises(tc.InvalidSceneError, match="radius"):
        add_boundaries(scene, line, 3.0, radius="a")


class _Swerve(tc.MotionModel):
    def positions_at(self, t):
        return np.array([[1.0 + np.sin(t), 1.0]])


def test_add_boundaries_keeps_the_scenes_motion():
    pos, vel = np.array([[1.0, 1.0]]), np.array([[0.5, 0.0]])
    line = [np.array([[0.0, 0.0], [10.0, 0.0]])]
    # A linear motion model whose velocities are not the scene's: the planners read the model's, and so after.
    scene = tc.Scene(pos, vel, [0.3], ["dynamic"], area=[-1, -1, 11, 3],
                     motion=tc.LinearMotion(pos, [[0.0, 0.7]]))
    out = add_boundaries(scene, line, spacing=3.0)
    assert out.linear_velocities.tolist() == [[0.0, 0.7]] + [[0.0, 0.0]] * 5
    assert np.array_equal(out.positions_at(2.0)[0], [1.0, 2.4])
    curved = tc.Scene(pos, vel, [0.3], ["dynamic"], area=[-1, -1, 11, 3], motion=_Swerve())
    with pytest.raises(tc.InvalidSceneError, match="scene.motion: a _Swerve is not linear"):
        add_boundaries(curved, line, spacing=3.0)


def test_add_boundaries_appends_virtual_nodes_and_offset_walls():
    scene = tc.Scene([[1.0, 1.0], [2.0, 1.0]], [[0.5, 0.0], [0.0, 0.0]], [0.3, 0.3], ["dynamic", "static"],
                     area=[-1, -1, 11, 3])
    out = add_boundaries(scene, [np.array([[0.0, 0.0], [10.0, 0.0]])], spacing=3.0, radius=0.1)
    assert out.n == 7
    assert out.kinds[:2] == ("dynamic", "static") and set(out.kinds[2:]) == {"virtual"}
    assert np.allclose(out.positions[:2], scene.positions) and np.all(out.velocities[2:] == 0)
    assert np.allclose(out.radii[2:], 0.1)
    assert out.walls.tolist() == [[2, 3], [3, 4], [4, 5], [5, 6]]
    assert np.array_equal(out.area, scene.area)


def test_a_ring_that_closed_marks_needs_three_distinct_points():
    """``closed=True`` on two points gave a wall list run there and back (0-1 ... 1-0) as if it were a ring."""
    for line in ([[0.0, 0.0], [5.0, 0.0]], [[0.0, 0.0], [5.0, 0.0], [0.0, 0.0]], [[0.0, 0.0], [0.0, 0.0], [5.0, 0.0]]):
        with pytest.raises(tc.InvalidSceneError, match=r"lines\[1\]: closed=True needs at least 3 distinct points "
                                                       "for a ring, got 2"):
            boundary_nodes([[[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]], line], 1.0, closed=[True, True])
    pos, walls = boundary_nodes([[[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]]], 10.0, closed=True)  # three make a ring
    assert len(pos) == 3 and len(walls) == 3
    pos, walls = boundary_nodes([[[0.0, 0.0], [5.0, 0.0]]], 5.0, closed=False)  # a line of two stays one
    assert len(pos) == 2 and walls.tolist() == [[0, 1]]
