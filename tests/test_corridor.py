"""Corridors: a segment's triangles at a time of its window, as half-planes, portals and shapely geometry; checked by
hand on a few triangles and against the plans of the synthetic road and a district."""

import math
import warnings

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

import topochannel as tc
from topochannel.corridor import Corridor
from topochannel.examples import district_scene, road_scene
from topochannel.predicates import orient2d, orient2d_float
from topochannel.synthetic import synthetic_scenario

# Two triangles sharing the edge (4, 0)-(0, 3): a 3-4-5 right triangle and its mirror through that edge's midpoint;
# node 4 (radius 0.5 m) stands outside them, 0.5 m beyond the rectangle's top edge.
NODES = np.array([[0, 1, 2], [3, 2, 1]])
POS = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 3.0], [4.0, 3.0], [2.0, 3.5]])
RADII = np.array([0.5, 0.25, 0.25, 0.5, 0.5])


def _corridor(nodes=NODES, pos=POS, radii=RADII, portals=((2, 1),)) -> Corridor:
    return Corridor(0, 1.0, 0.0, 2.0, np.array(nodes), np.array(portals, dtype=int).reshape(-1, 2), pos, radii,
                    np.array([1.0, 1.0]), np.array([3.0, 2.0]))


def test_halfplanes_of_a_right_triangle_by_hand():
    A, b = _corridor().halfplanes()
    # Edges 0->1 (the x axis), 1->2 (the hypotenuse 3x + 4y = 12), 2->0 (the y axis); outward unit normals.
    assert np.allclose(A[0], [[0, -1], [0.6, 0.8], [-1, 0]]) and np.allclose(b[0], [0, 2.4, 0])
    # The mirror triangle (4, 3), (0, 3), (4, 0): the same normals turned round.
    assert np.allclose(A[1], [[0, 1], [-0.6, -0.8], [1, 0]]) and np.allclose(b[1], [3, -2.4, 4])
    assert _corridor().upright.tolist() == [True, True]


def test_a_triangle_turned_over_keeps_its_points_and_a_flat_one_has_none():
    cw = _corridor(nodes=[[0, 2, 1]], portals=np.empty((0, 2)))  # the first triangle, listed clockwise
    A, b = cw.halfplanes()
    assert cw.upright.tolist() == [False]
    assert np.allclose(A[0], [[-1, 0], [0.6, 0.8], [0, -1]]) and np.allclose(b[0], [0, 2.4, 0])
    assert cw.contains([[1.0, 1.0], [0.0, 0.0]]).tolist() == [True, True]
    assert not cw.contains([[3.0, 2.0], [-0.1, 1.0]]).any()
    flat = _corridor(nodes=[[0, 1, 4]], pos=np.array([[0.0, 0], [2, 0], [9, 9], [9, 9], [1, 0]]),
                     portals=np.empty((0, 2)))
    A, b = flat.halfplanes()
    assert flat.upright.tolist() == [False] and np.all(A == 0) and np.all(b == -1)
    assert not flat.contains([[1.0, 0.0], [5.0, 0.0], [0.0, 0.0]]).any()
    assert not flat.contains([[1.0, 0.0], [50.0, 50.0]], tol=2.0).any()  # whatever the tolerance
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # shapely measured distances to the flat polygon as NaN, with a warning
        assert flat.polygon().is_empty and flat.discs(0.5)[0].size == 0 and flat.free_space(0.5).is_empty
    # Beside an upright triangle, a flat one adds nothing to the polygon.
    both = _corridor(nodes=[[0, 1, 2], [0, 1, 4]], pos=np.array([[0.0, 0], [2, 0], [0, 2], [9, 9], [1, 0]]),
                     portals=np.array([[0, 1]]))
    assert both.polygon().area == pytest.approx(2.0) and both.upright.tolist() == [True, False]


def test_contains_the_rectangle_and_nothing_outside():
    c = _corridor()
    inside = [[0.1, 0.1], [3.9, 2.9], [2.0, 1.5], [4.0, 3.0], [0.0, 0.0]]
    outside = [[-0.01, 1.0], [2.0, 3.01], [4.01, 1.0], [2.0, -1e-6]]
    assert c.contains(inside).all() and not c.contains(outside).any()
    assert c.contains([2.0, -1e-10]).all()  # each half-plane loosened by the default 1e-9 m
    assert c.contains([2.0, -0.05], tol=0.1).all() and not c.contains([2.0, -1e-10], tol=0.0).any()
    for bad, what in [(np.zeros((3, 3)), "points must be"), ("ab", "points must be"), ([np.nan, 1.0], "finite"),
                      (["2", "1"], "points must be numbers, got text"), ([1 + 1j, 1.0], "points must be real"),
                      ([[2.0, 1.0], [1.0]], "points cannot be read as numbers")]:
        with pytest.raises(tc.QueryError, match=what):
            c.contains(bad)
    for tol in (-1.0, math.nan, "a"):
        with pytest.raises(tc.QueryError, match="tol="):
            c.contains([1.0, 1.0], tol=tol)


def test_polygon_and_free_space_areas_by_hand():
    c = _corridor()
    poly = c.polygon()
    assert poly.geom_type == "Polygon" and poly.area == pytest.approx(12.0)
    assert poly.bounds == pytest.approx((0.0, 0.0, 4.0, 3.0))
    # Each corner of the rectangle loses a quarter disc of its node's radius plus the clearance; node 4, outside
    # the corridor, a cap of its grown disc (radius 0.75, 0.5 m from the top edge).
    clearance = 0.25
    free = c.free_space(clearance, quad_segs=256)
    quarters = sum(math.pi * (r + clearance) ** 2 / 4 for r in RADII[:4])
    cap = 0.75**2 * math.acos(0.5 / 0.75) - 0.5 * math.sqrt(0.75**2 - 0.5**2)
    assert free.area == pytest.approx(12.0 - quarters - cap, abs=1e-4)
    assert not free.contains(shapely.Point(0.7, 1e-3)) and free.contains(shapely.Point(2.0, 1.5))
    assert not free.contains(shapely.Point(2.0, 2.9)) and free.contains(shapely.Point(1.0, 2.9))
    for bad in (-1.0, math.nan):
        with pytest.raises(tc.QueryError, match="clearance"):
            c.free_space(bad)
    for bad in (0, -1, 2.5, "x", True, 257, 2**70):  # 10**7 once took 45 s, 2**70 was shapely's OverflowError
        with pytest.raises(tc.QueryError, match="quad_segs.*must be a whole number from 1 to 256"):
            c.free_space(0.1, quad_segs=bad)
    assert c.free_space(0.1, quad_segs=256).area > 0


def test_geometry_past_the_range_shapely_holds_is_refused_by_name():
    """Nodes predicted 1e160 m out (a track running off to 1e308 m): the half-planes and point tests work, the
    shapely forms would overflow GEOS's products of coordinates (with numpy's overflow warning) and refuse."""
    far = POS * 1e160
    c = _corridor(pos=far)
    assert c.contains(far[[0, 1, 2]].mean(axis=0))[0]
    for form in (c.polygon, lambda: c.free_space(0.1)):
        with pytest.raises(tc.QueryError, match="triangles reach 4e\\+160 m from the origin, past the 1e\\+150 m"):
            form()
    # A disc whose centre lies that far, of a radius that reaches in: free_space refuses, polygon does not.
    pos = POS.copy()
    pos[4] = (2.0, 1e160)
    radii = RADII.copy()
    radii[4] = 2e160
    c = _corridor(pos=pos, radii=radii)
    assert c.polygon().area == pytest.approx(12.0)
    with pytest.raises(tc.QueryError, match="its discs reach"):
        c.free_space(0.1)


def test_the_discs_that_reach_into_the_corridor_by_hand():
    c = _corridor()
    ids, centres, radii = c.discs(0.25)
    # The four corners' discs, and node 4's (0.5 + 0.25 m, 0.5 m beyond the top edge).
    assert ids.tolist() == [0, 1, 2, 3, 4] and np.array_equal(centres, POS) and np.allclose(radii, RADII + 0.25)
    assert c.discs(0.0)[0].tolist() == [0, 1, 2, 3]  # node 4's bare disc only touches the edge
    bare = _corridor(radii=np.zeros(5))
    assert bare.discs(0.0)[0].tolist() == [] and bare.free_space(0.0).area == pytest.approx(12.0)
    with pytest.raises(tc.QueryError, match="clearance"):
        c.discs(-0.1)


def test_a_disc_that_reaches_in_by_a_rounding_is_counted_as_shapely_counts_it():
    # The bottom edge at y = 1 and a node at (2, 0.9) of radius 0.1: shapely's distance, 0.09999999999999998, is
    # below the radius; a box test on 1 - 0.1 = 0.9 < 0.9 said it was not.
    c = _corridor(nodes=[[0, 1, 2]], pos=np.array([[0.0, 1.0], [4.0, 1.0], [0.0, 4.0], [2.0, 0.9]]),
                  radii=np.array([0.0, 0.0, 0.0, 0.1]), portals=np.empty((0, 2)))
    assert shapely.distance(c.polygon(), shapely.Point(2.0, 0.9)) < 0.1
    assert c.discs(0.0)[0].tolist() == [3]


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), near_edge=st.booleans())
def test_the_discs_are_those_shapely_finds_within_their_radii(seed, near_edge):
    # A strip of triangles, some turned over, slivers or flat, and nodes around it whose grown discs reach in or
    # not; with ``near_edge`` each radius is the node's distance to the triangles within a few ulps, the cases the
    # compiled distances leave to shapely. A disc reaches in where shapely's distance to the nearest triangle that
    # is not flat is below its radius.
    rng = np.random.default_rng(seed)
    k = int(rng.integers(1, 12))
    pos = np.vstack([rng.normal(0.0, 5.0, size=(k + 2, 2)), rng.uniform(-15.0, 15.0, size=(30, 2))])
    if rng.uniform() < 0.3:
        pos[2] = pos[0] + rng.choice([0.5, 1.0 / 3.0]) * (pos[1] - pos[0])  # flat, or a sliver of rounding
    nodes = np.array([[i, i + 1, i + 2] for i in range(k)])
    v = pos[nodes]
    solid = orient2d(v[:, 0], v[:, 1], v[:, 2]) != 0
    dist = np.full(len(pos), np.inf)
    if solid.any():
        dist = shapely.distance(shapely.polygons(v[solid])[None, :], shapely.points(pos)[:, None]).min(axis=1)
    if near_edge:
        radii = np.where(np.isfinite(dist), dist * (1.0 + rng.integers(-3, 4, size=len(pos)) * 2.0**-52), 1.0)
        clearance = 0.0
    else:
        radii, clearance = rng.uniform(0.0, 4.0, size=len(pos)), 0.25
    c = Corridor(0, 0.0, 0.0, 1.0, nodes, np.empty((0, 2), dtype=int), pos, radii, pos[0], pos[1])
    grown = radii + clearance
    want = np.flatnonzero((grown > 0) & (dist < grown))
    ids, centres, r = c.discs(clearance)
    assert ids.tolist() == want.tolist()
    assert np.array_equal(centres, pos[want]) and np.array_equal(r, grown[want])


def test_a_disc_far_along_a_slivers_line_does_not_reach_it():
    # A sliver of area 1e-16 m^2 (exactly not flat) and a point 16.6 m past its end, on its line: the three rounded
    # cross products once agreed in sign there, so the point was "inside" at distance 0 and its 14 m disc reached in.
    tri = [[0.3147051902474736, -1.2439250847809251], [-0.8126122230827395, -2.8305858484420163],
           [1.316063584418104, 0.1654526606578579]]
    pos = np.array(tri + [[10.9493197396234, 13.723931742967354]])
    c = Corridor(0, 0.0, 0.0, 1.0, np.array([[0, 1, 2]]), np.empty((0, 2), dtype=int), pos, np.zeros(4), pos[0],
                 pos[1])
    assert c._turn[0] != 0 and shapely.distance(shapely.Polygon(tri), shapely.Point(pos[3])) > 16.6
    assert c.discs(14.0)[0].tolist() == [0, 1, 2] and c.discs(16.7)[0].tolist() == [0, 1, 2, 3]


def test_the_discs_of_a_triangle_past_1e300_m_without_overflow():
    # A vertex 1.6e301 m up: the edge from (4, 0) to it is x = 4 less 2.5e-301 y. GEOS measured (5, 3) 3.16 m from
    # the triangle (its squares overflow) with a warning; it is 1 m, inside the 1.5 m disc, and (6, 3) 2 m, out.
    pos = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 1.6e301], [2.0, 1e300], [5.0, 3.0], [6.0, 3.0]])
    c = Corridor(0, 1.0, 0.0, 2.0, np.array([[0, 1, 2]]), np.empty((0, 2), dtype=int), pos, np.full(6, 0.3), pos[0],
                 pos[1])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert c.discs(1.2)[0].tolist() == [0, 1, 2, 3, 4]


def test_a_disc_of_1e300_m_covers_the_corridor_without_overflow():
    # Node 4's radius would overflow shapely's buffer; a disc that covers the corridor's box by far is drawn as one
    # that still covers it, so the free space is empty, as it is for a radius of 10 m.
    huge = RADII.copy()
    huge[4] = 1e300
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert _corridor(radii=huge).free_space(1e308).is_empty
        assert _corridor(radii=huge).free_space(0.25, quad_segs=1).is_empty
    big = RADII.copy()
    big[4] = 10.0
    assert _corridor(radii=big).free_space(0.25).is_empty
    # Just short of the farthest corner (4, 0), sqrt(4 + 12.25) m away: a sliver there stays free.
    near = RADII.copy()
    near[4] = math.hypot(2.0, 3.5) - 0.26
    assert not _corridor(radii=near).free_space(0.0, quad_segs=64).is_empty


def test_portal_width_by_hand():
    c = _corridor()
    assert c.portal_points.tolist() == [[[0.0, 3.0], [4.0, 0.0]]]
    assert c.portal_widths() == pytest.approx([5.0 - 0.25 - 0.25])


def _plans(seed: int, t: float):
    sc = synthetic_scenario(seed)
    scene = sc.scene_at(t).scene
    ego = tc.Ego(position=sc.start + [sc.speed * t, 0.0], speed=sc.speed, radius=sc.radius)
    return [tc.plan(scene, ego, sc.goal, method=m) for m in tc.config.METHODS]


@settings(derandomize=True, max_examples=12, deadline=None)
@given(seed=st.integers(0, 199), t=st.sampled_from([0.0, 2.0, 4.0]), at=st.floats(0.0, 1.0))
def test_corridors_of_planned_segments(seed, t, at):
    rng = np.random.default_rng(seed)
    for p in _plans(seed, t):
        for j, seg in enumerate(p.segments):
            c = p.corridor(j)
            assert c.t == seg.mesh_time and np.array_equal(c.nodes, seg.triangles)
            # At the mesh's time its triangles are the mesh's, bit for bit, and upright.
            assert np.array_equal(c.vertices, seg.mesh.points[seg.mesh.simplices[seg.mesh_triangles]])
            assert c.upright.all()
            # Disjoint triangles, each sharing its portal with the next: one polygon of their summed area.
            v = c.vertices
            u, w = v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]
            areas = 0.5 * np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])  # the 2-D cross product
            poly = c.polygon()
            assert poly.geom_type == "Polygon" and poly.area == pytest.approx(areas.sum(), rel=1e-9)
            for q, (left, right) in enumerate(c.portals):
                assert {left, right} == set(c.nodes[q]) & set(c.nodes[q + 1])
                # Crossing from triangle q into q + 1 with the left end on the left: q's third node lies left of
                # the portal run from right to left, q + 1's right of it.
                here, there = (v[k][~np.isin(c.nodes[k], (left, right))][0] for k in (q, q + 1))
                lp, rp = c.portal_points[q]
                assert orient2d_float(rp, lp, here) > 0 > orient2d_float(rp, lp, there)
            # The segment starts in its first triangle at its start; a cut segment ends in its last triangle (the
            # anchor the next segment starts from) at its end, the last segment at the goal its mesh holds.
            assert p.corridor(j, seg.t_start).contains(seg.start)[0]
            assert p.corridor(j, seg.t_end if seg.cut is not None else seg.mesh_time).contains(seg.subgoal)[0]
            # Anywhere in the window: the nodes where the plan predicted them, the half-planes' points the
            # polygon's, and no point of the free space inside a node's grown disc.
            when = seg.t_start + at * (seg.t_end - seg.t_start)
            c = p.corridor(j, when)
            assert np.array_equal(c.vertices, p.positions_at(when)[seg.triangles])
            lo, hi = c.vertices.reshape(-1, 2).min(0), c.vertices.reshape(-1, 2).max(0)
            probe = rng.uniform(lo - 1, hi + 1, size=(200, 2))
            poly = c.polygon()
            clear = shapely.distance(poly.boundary, shapely.points(probe)) > 1e-7
            assert np.array_equal(c.contains(probe[clear], tol=0.0), shapely.covers(poly, shapely.points(probe[clear])))
            free = c.free_space(1.2, quad_segs=8)
            reach = shapely.distance(poly, shapely.points(c.node_points)) < c.node_radii + 1.2
            assert c.discs(1.2)[0].tolist() == np.flatnonzero(reach).tolist()
            every = shapely.buffer(shapely.points(c.node_points), c.node_radii + 1.2, quad_segs=8)
            assert free.symmetric_difference(poly.difference(shapely.union_all(every))).area < 1e-9
            inner = shapely.buffer(shapely.points(c.node_points), (c.node_radii + 1.2) * math.cos(math.pi / 32)
                                   - 1e-9, quad_segs=8)
            assert free.intersection(shapely.union_all(inner)).area < 1e-9


def test_the_baselines_triangles_may_turn_over_before_their_window_ends():
    # A baseline's one segment spans the whole path on the present mesh: walking nodes turn some of its triangles
    # over before the ego gets there.
    turned = 0
    for seed in range(6):
        for p in _plans(seed, 0.0):
            if p.method != "channel-sequence" and p.segments:
                seg = p.segments[0]
                assert seg.t_start == 0.0 and p.corridor(0).upright.all()
                turned += int(not p.corridor(0, seg.t_end).upright.all())
    assert turned >= 2


def test_the_default_time_lies_in_a_window_the_horizon_cut_short():
    sc = synthetic_scenario(1)
    scene, ego = sc.scene_at(0.0).scene, tc.Ego(position=sc.start, speed=sc.speed, radius=sc.radius)
    tau = tc.plan(scene, ego, sc.goal).segments[0].t_end
    p = tc.plan(scene, ego, sc.goal, config=tc.PlannerConfig(horizon=tau + 1e-5))
    seg = p.segments[-1]
    assert p.status is tc.PlanStatus.HORIZON and seg.mesh_time > seg.t_end  # the mesh is made just past the event
    assert p.corridor(len(p.segments) - 1).t == seg.t_end
    # By the horizon the ego has not gone on from the segment's start (it was put 0.18 mm behind it).
    assert np.array_equal(seg.subgoal, seg.start)


def test_a_corridor_is_read_only_and_its_own():
    p = next(p for p in _plans(3, 0.0) if p.method == "channel-sequence")
    c = p.corridor(1, np.array(p.segments[1].t_start))  # a 0-d array is a time too
    for a in (c.nodes, c.portals, c.node_points, c.node_radii, c.start, c.subgoal, c.vertices, c.upright):
        assert not a.flags.writeable
    assert not np.shares_memory(c.nodes, p.segments[1].triangles) and c.start is not p.segments[1].start
    assert c != p.corridor(1, p.segments[1].t_start) and c == c  # compared as objects, not array by array


def test_corridor_errors_name_what_is_wrong():
    p = next(p for p in _plans(3, 0.0) if p.method == "channel-sequence")
    seg = p.segments[1]
    with pytest.raises(tc.QueryError, match=r"segment 1's window \[" + str(seg.t_start)):
        p.corridor(1, seg.t_end + 1e-6)
    for bad in (math.nan, "1", np.array([1.0])):
        with pytest.raises(tc.QueryError, match="must be a finite number of seconds"):
            p.corridor(1, bad)
    for bad in (len(p.segments), -1, 1.0, True, "0"):
        with pytest.raises(tc.QueryError, match="must be an index from 0"):
            p.corridor(bad)
    failed = next(p for p in _plans(0, 0.0) if p.method == "channel-sequence")
    assert not failed.segments
    with pytest.raises(tc.QueryError, match="the plan has no segment"):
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


def test_the_segment_in_force_at_a_time():
    p = next(p for p in _plans(3, 0.0) if p.method == "channel-sequence")
    segs = p.segments
    assert p.segment_at(0.0) == 0 and p.segment_at(segs[-1].t_end) == len(segs) - 1
    for j, seg in enumerate(segs):
        assert p.segment_at(0.5 * (seg.t_start + seg.t_end)) == j
        if j:
            assert p.segment_at(seg.t_start) == j  # at a cut, the segment that begins there
            assert p.segment_at(np.array(seg.t_start)) == j  # a 0-d array is a time too
    for bad in (-1e-9, segs[-1].t_end + 1e-9):
        with pytest.raises(tc.QueryError, match="must be a time in the plan's segments' windows"):
            p.segment_at(bad)
    for bad in (math.nan, math.inf, "1"):
        with pytest.raises(tc.QueryError, match="must be a finite number of seconds"):
            p.segment_at(bad)
    failed = next(p for p in _plans(0, 0.0) if p.method == "channel-sequence")
    with pytest.raises(tc.QueryError, match="the plan has no segment"):
        failed.segment_at(0.0)


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_each_segment_has_its_piece_of_the_path(seed):
    for p in _plans(seed, 0.0):
        if p.path is None:
            assert p.segment_paths == ()
            continue
        pieces = p.segment_paths
        n = len(pieces)
        assert n == len(p.segments) if p.status is not tc.PlanStatus.FUNNEL_PARTIAL else 1 <= n < len(p.segments)
        joined = np.vstack([pieces[0]] + [q[1:] for q in pieces[1:]])
        assert np.array_equal(joined, p.path)
        for seg, piece in zip(p.segments, pieces):
            assert np.array_equal(piece[0], seg.start) and np.array_equal(piece[-1], seg.subgoal)
            assert not piece.flags.writeable
        for a, b in zip(pieces, pieces[1:]):
            assert np.array_equal(a[-1], b[0])  # a subgoal is where the next segment starts


def test_a_partial_funnel_keeps_the_pieces_before_the_narrow_portal():
    scene, ego, goal = road_scene(0, n_pedestrians=55, length=100.0, width=10.0, spacing=0.6)
    p = tc.plan(scene, ego, goal)
    assert p.status is tc.PlanStatus.FUNNEL_PARTIAL
    narrow = int(p.reason.split("of segment ")[1].split()[0])
    assert len(p.segment_paths) == narrow >= 1
    assert np.array_equal(p.path[-1], p.segments[narrow - 1].subgoal)
    # The reference ends where the path does, at that segment's t_end; the segment past it has none.
    assert np.array_equal(p.reference_at(p.segments[narrow - 1].t_end), p.path[-1])
    with pytest.raises(tc.QueryError, match=f"falls in segment {narrow}, past the path's end"):
        p.reference_at(0.5 * (p.segments[narrow].t_start + p.segments[narrow].t_end))


def test_the_reference_in_time_by_hand():
    # Nothing between the start and the goal: A*'s one segment is the straight line from (2, 0) to (8, 0), its
    # window the 3 s of the 6 m at 2 m/s (the dual nodes are the goal's nearest points, on the line too).
    far = np.array([[0.0, -9.0], [10.0, -9.0], [10.0, 9.0], [0.0, 9.0]])
    scene = tc.Scene(far, np.zeros((4, 2)), np.zeros(4), ["static"] * 4, area=[-1, -10, 11, 10])
    p = tc.plan(scene, tc.Ego([2.0, 0.0], 2.0, 0.5), [8.0, 0.0], method="astar")
    (seg,) = p.segments
    assert p.ok and seg.t_end == pytest.approx(3.0)
    assert np.allclose(p.reference_at([0.0, 0.75, 1.5, 3.0]), [[2.0, 0.0], [3.5, 0.0], [5.0, 0.0], [8.0, 0.0]])
    assert p.reference_at(1.5).shape == (2,) and p.reference_at(np.zeros((2, 3))).shape == (2, 3, 2)
    with pytest.raises(tc.QueryError, match="must be a time or an array of times"):
        p.reference_at([[0.0], [0.0, 1.0]])  # ragged: numpy's ValueError
    assert np.array_equal(p.reference_at(seg.t_end), seg.subgoal)
    for bad, what in ((3.0 + 1e-9, "must be a time in the plan's segments' windows"), (math.nan, "finite number"),
                      ("1", "finite number")):
        with pytest.raises(tc.QueryError, match=what):
            p.reference_at(bad)


@pytest.mark.parametrize("seed", [1, 3, 4])
def test_the_reference_keeps_to_each_segments_piece_and_window(seed):
    for p in _plans(seed, 0.0):
        if not p.segment_paths:
            with pytest.raises(tc.QueryError, match="no path"):
                p.reference_at(0.0)
            continue
        for seg, piece in zip(p.segments, p.segment_paths):
            # At the window's ends the segment's start and subgoal (at a cut, t_start is the next segment's).
            assert np.array_equal(p.reference_at(seg.t_end), seg.subgoal)
            inside = np.linspace(seg.t_start, seg.t_end, 9)[1:-1]
            ref = p.reference_at(inside)
            along = [shapely.LineString(piece).project(shapely.Point(r)) for r in ref]
            assert np.all(np.diff(along) > 0)  # forward along the piece, at a constant speed
            assert np.allclose(np.diff(along), along[0], rtol=1e-6)  # the piece starts at the segment's start
            assert shapely.LineString(piece).distance(shapely.MultiPoint(ref)) < 1e-9


def test_a_node_predicted_past_the_floats():
    # A* plans on the present mesh alone; a walker of 1e307 m/s is past the floats 18 s on, and the ego at 0.1 m/s
    # takes 20 s across the one triangle (0, 1, 2). Where the walker is one of its nodes the corridor at the window's
    # end is refused, naming it; elsewhere its disc is left out of the free space.
    pos = np.array([[0.0, -5.0], [10.0, -5.0], [5.0, 5.0], [5.0, -60.0]])
    for fast, in_corridor in ((2, True), (3, False)):
        vel = np.zeros_like(pos)
        vel[fast] = [1e307, 0.0]
        scene = tc.Scene(pos, vel, np.full(4, 0.1), ["static", "static", "dynamic", "dynamic"], area=[-1, -70, 11, 9])
        p = tc.plan(scene, tc.Ego([4.0, -2.0], 0.1, 0.2), [6.0, -2.0], method="astar")
        seg = p.segments[0]
        assert seg.triangles.tolist() == [[0, 1, 2]] and seg.t_end == pytest.approx(20.0)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            if in_corridor:
                with pytest.raises(tc.QueryError, match=f"node {fast} of segment 0's corridor is predicted "
                                                                 "past the floats"):
                    p.corridor(0, seg.t_end)
            else:
                free = p.corridor(0, seg.t_end).free_space(0.3)
                assert free.area == pytest.approx(p.corridor(0, 0.0).free_space(0.3).area, rel=1e-9)
        assert p.corridor(0, 0.0).upright.all()


def test_positions_at_a_time_that_is_not_a_number_is_a_query_error():
    p = tc.plan(*road_scene(3))
    assert np.array_equal(p.positions_at(2.0), p.points + 2.0 * p.velocities)
    for bad in ("x", [1, 2], math.nan, math.inf):  # "x" and [1, 2] were numpy's errors, nan NaN positions
        with pytest.raises(tc.QueryError, match="must be a finite number of seconds"):
            p.positions_at(bad)


def test_a_plan_is_read_only_where_its_corridors_read_it():
    scene, ego, goal = road_scene(3)
    goal = np.array(goal, dtype=float)
    p = tc.plan(scene, ego, goal)
    assert p.ok and len(p.segments) > 1
    arrays = [p.points, p.velocities, p.path] + [a for s in p.segments for a in (s.triangles, s.start, s.subgoal)]
    for a in arrays:
        with pytest.raises(ValueError, match="read-only"):
            a += 1
    # A pickle or a deep copy keeps them so, and a corridor and the scene too.
    import copy
    import pickle

    for again in (copy.deepcopy(p), pickle.loads(pickle.dumps(p))):
        for a in [again.points, again.velocities, again.path] + [s.start for s in again.segments]:
            assert not a.flags.writeable
        assert not copy.deepcopy(again.corridor(0)).node_points.flags.writeable
    assert not pickle.loads(pickle.dumps(scene)).positions.flags.writeable
    assert not copy.deepcopy(ego).position.flags.writeable and copy.deepcopy(ego).speed == ego.speed


def test_segment_corridor_and_portals_refuse_arguments_they_cannot_read():
    """A segment that is no Segment was Python's AttributeError; short points or velocities numpy's broadcast error,
    text its type error; radii of another length or negative were taken."""
    from topochannel.corridor import segment_corridor, segment_portals

    sc = synthetic_scenario(1)
    p = tc.plan(sc.scene_at(0.0).scene, tc.Ego(sc.start, sc.speed, sc.radius), sc.goal)
    seg, P, V, R = p.segments[0], p.points, p.velocities, p.mesh.radii
    ref = p.corridor(0)
    same = segment_corridor(seg, 0, P.tolist(), V.tolist(), R.tolist())  # lists are read as arrays
    assert np.array_equal(same.node_points, ref.node_points) and np.array_equal(same.portals, ref.portals)
    for bad in ("x", None, p):
        with pytest.raises(tc.QueryError, match=f"seg must be a Segment .*, got {type(bad).__name__}"):
            segment_portals(bad)
        with pytest.raises(tc.QueryError, match=f"segment must be a Segment .*, got {type(bad).__name__}"):
            segment_corridor(bad, 0, P, V, R)
    m = len(P)
    for args, words in (
            ((seg, "0", P, V, R), "index must be the segment's index in its plan, an integer >= 0, got '0'"),
            ((seg, True, P, V, R), "index must be .*, got True"),
            ((seg, -1, P, V, R), "index must be .*, got -1"),
            ((seg, 0, "abc", V, R), "points must be numbers, got text"),
            ((seg, 0, P[:3], V[:3], R[:3]), f"points must hold every node of the segment's triangles, node "
                                            f"{seg.triangles.max()} among them, got 3 points"),
            ((seg, 0, P[:, :1], V, R), r"points must be a finite \(M, 2\) array, .* got shape"),
            ((seg, 0, np.full_like(P, np.nan), V, R), r"points must be a finite \(M, 2\) array, .* got NaN or inf"),
            ((seg, 0, P, V[:3], R), rf"velocities must be a finite \({m}, 2\) array like the points, m/s, got shape"),
            ((seg, 0, P, np.ones((m, 3)), R), r"velocities .* got shape \(\d+, 3\)"),
            ((seg, 0, P, V * np.nan, R), "velocities .* got NaN or inf"),
            ((seg, 0, P, V, R[:3]), rf"radii must be \({m},\) finite numbers >= 0, one per point, m, got shape \(3,\)"),
            ((seg, 0, P, V, -R - 1), "radii .* got a negative or NaN")):
        with pytest.raises(tc.QueryError, match=words):
            segment_corridor(*args)
