"""Corridors: a segment's triangles at a time of its window, as half-planes, portals and shapely geometry; checked by
hand on two triangles and against the plans of the synthetic road."""

import math

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import topochannel as tc
from topochannel.corridor import Corridor
from topochannel.examples import district_scene
from topochannel.synthetic import synthetic_scenario

# Two triangles sharing the edge (4, 0)-(0, 3): a 3-4-5 right triangle and its mirror through that edge's midpoint.
NODES = np.array([[0, 1, 2], [3, 2, 1]])
POS = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 3.0], [4.0, 3.0]])
RADII = np.array([0.5, 0.25, 0.25, 0.5])


def _two_triangles(radii=RADII) -> Corridor:
    ends = np.array([[2, 1]])  # left, right, moving from the first triangle to the second
    return Corridor(0, 1.0, 0.0, 2.0, NODES, POS[NODES], radii[NODES], ends, POS[ends], radii[ends],
                    np.array([1.0, 1.0]), np.array([3.0, 2.0]))


def test_halfplanes_of_a_right_triangle_by_hand():
    A, b = _two_triangles().halfplanes()
    # Edges 0->1 (the x axis), 1->2 (the hypotenuse 3x + 4y = 12), 2->0 (the y axis); outward unit normals.
    assert np.allclose(A[0], [[0, -1], [0.6, 0.8], [-1, 0]]) and np.allclose(b[0], [0, 2.4, 0])
    # The mirror triangle (4, 3), (0, 3), (4, 0): the same normals turned round.
    assert np.allclose(A[1], [[0, 1], [-0.6, -0.8], [1, 0]]) and np.allclose(b[1], [3, -2.4, 4])


def test_contains_the_rectangle_and_nothing_outside():
    c = _two_triangles()
    inside = [[0.1, 0.1], [3.9, 2.9], [2.0, 1.5], [4.0, 3.0], [0.0, 0.0]]
    outside = [[-0.01, 1.0], [2.0, 3.01], [4.01, 1.0], [2.0, -1e-6]]
    assert c.contains(inside).all() and not c.contains(outside).any()
    assert c.contains([2.0, -1e-10]).all()  # within the default tolerance of 1e-9 m
    with pytest.raises(tc.InvalidConfigError, match="points must be"):
        c.contains(np.zeros((3, 3)))


def test_polygon_and_free_space_areas_by_hand():
    c = _two_triangles()
    poly = c.polygon()
    assert poly.geom_type == "Polygon" and poly.area == pytest.approx(12.0)
    assert poly.bounds == pytest.approx((0.0, 0.0, 4.0, 3.0))
    # Each corner of the rectangle loses a quarter disc of its node's radius plus the clearance.
    clearance = 0.25
    free = c.free_space(clearance, quad_segs=256)
    quarter = sum(math.pi * (r + clearance) ** 2 / 4 for r in RADII)
    assert free.area == pytest.approx(12.0 - quarter, abs=1e-4)
    assert not free.contains(shapely.Point(0.7, 0.0 + 1e-3)) and free.contains(shapely.Point(2.0, 1.5))
    with pytest.raises(tc.InvalidConfigError, match="clearance"):
        c.free_space(-1.0)
    with pytest.raises(tc.InvalidConfigError, match="clearance"):
        c.free_space(math.nan)


def test_portal_width_by_hand():
    c = _two_triangles()
    assert c.portal_widths() == pytest.approx([5.0 - 0.25 - 0.25])


def _plans(seed: int, t: float):
    sc = synthetic_scenario(seed)
    scene = sc.scene_at(t).scene
    ego = tc.Ego(position=sc.start + [sc.speed * t, 0.0], speed=sc.speed, radius=sc.radius)
    return [tc.plan(scene, ego, sc.goal, method=m) for m in tc.config.METHODS]


@settings(derandomize=True, max_examples=12, deadline=None)
@given(seed=st.integers(0, 199), t=st.sampled_from([0.0, 2.0, 4.0]), at=st.floats(0.0, 1.0))
def test_corridors_of_planned_segments(seed, t, at):
    for p in _plans(seed, t):
        for j, seg in enumerate(p.segments):
            c = p.corridor(j)
            assert c.t == seg.mesh_time and np.array_equal(c.nodes, seg.triangles)
            # At the mesh's time its triangles are the mesh's, bit for bit.
            assert np.array_equal(c.vertices, seg.mesh.points[seg.mesh.simplices[seg.mesh_triangles]])
            # Disjoint triangles, each sharing its portal with the next: one polygon of their summed area.
            v = c.vertices
            areas = 0.5 * np.abs(np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]))
            poly = c.polygon()
            assert poly.geom_type == "Polygon" and poly.area == pytest.approx(areas.sum(), rel=1e-9)
            for q, (left, right) in enumerate(c.portals):
                assert {left, right} == set(c.nodes[q]) & set(c.nodes[q + 1])
                a, b = v[q].mean(axis=0), v[q + 1].mean(axis=0)
                side = lambda x: (b[0] - a[0]) * (x[1] - a[1]) - (b[1] - a[1]) * (x[0] - a[0])  # noqa: E731
                assert side(c.portal_points[q, 0]) > 0 > side(c.portal_points[q, 1])  # left, then right
            # The segment starts in its first triangle at its start; a cut segment ends in its last triangle (the
            # anchor the next segment starts from) at its end, the last segment at the goal its mesh holds.
            assert p.corridor(j, seg.t_start).contains(seg.start)[0]
            assert p.corridor(j, seg.t_end if seg.cut is not None else seg.mesh_time).contains(seg.subgoal)[0]
            # Anywhere in the window the nodes are where the plan predicted them.
            when = seg.t_start + at * (seg.t_end - seg.t_start)
            c = p.corridor(j, when)
            assert np.array_equal(c.vertices, p.positions_at(when)[seg.triangles])
            widths = np.hypot(*(c.portal_points[:, 0] - c.portal_points[:, 1]).T) - c.portal_radii.sum(axis=1)
            assert np.allclose(c.portal_widths(), widths)


def test_corridor_errors_name_what_is_wrong():
    p = next(p for p in _plans(3, 0.0) if p.method == "channel-sequence")
    seg = p.segments[1]
    with pytest.raises(tc.InvalidConfigError, match=r"segment 1's window"):
        p.corridor(1, seg.t_end + 1e-6)
    with pytest.raises(tc.InvalidConfigError, match=r"segment 1's window"):
        p.corridor(1, math.nan)
    for bad in (len(p.segments), -1, 1.0, True, "0"):
        with pytest.raises(tc.InvalidConfigError, match="must be an index from 0"):
            p.corridor(bad)
    failed = next(p for p in _plans(0, 0.0) if p.method == "channel-sequence")
    assert not failed.segments
    with pytest.raises(tc.InvalidConfigError, match="the plan has no segment"):
        failed.corridor(0)


def test_corridors_in_partial_meshes_are_the_whole_meshs_triangles():
    # At 5 000 nodes the later segments are found in partial meshes, whose rows are node ids of the whole scene.
    scene, ego, goal = district_scene(5000, 0)
    p = tc.plan(scene, ego, goal)
    partial = [j for j, s in enumerate(p.segments) if isinstance(s.mesh, tc.PartialMesh)]
    assert partial
    for j in partial:
        seg, c = p.segments[j], p.corridor(j)
        assert np.array_equal(c.vertices, seg.mesh.points[seg.mesh.simplices[seg.mesh_triangles]])
        assert np.array_equal(c.vertices, p.positions_at(seg.mesh_time)[seg.triangles])
        assert p.corridor(j, seg.t_start).contains(seg.start)[0]
