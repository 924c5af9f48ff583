"""Channel sequence: the k rule, the ego's estimated position, arrival times, and the termination statuses."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import topochannel as tc
from topochannel.channel import arrival_times, cut_index, ego_channel_index, polyline_point
from topochannel.errors import QueryError
from topochannel.examples import road_scene
from topochannel.synthetic import synthetic_scenario


@pytest.mark.parametrize("e, m, k", [
    (0, 3, 0), (2, 3, 2),  # e < m: the segment ends at the ego's triangle
    (3, 3, 2),  # e = m: one before the affected triangle
    (4, 3, 2), (9, 3, 2),  # e > m: the same
    (1, 1, 0),
])
def test_k_rule(e, m, k):
    assert cut_index(e, m) == k


def test_polyline_point_and_arrival_times_by_hand():
    way = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]])
    p, leg = polyline_point(way, 1.5)
    assert np.allclose(p, [1.5, 0.0]) and leg == 0
    p, leg = polyline_point(way, 5.0)
    assert np.allclose(p, [3.0, 2.0]) and leg == 1
    p, leg = polyline_point(way, 10.0)
    assert np.allclose(p, [3.0, 4.0]) and leg == 2
    assert np.allclose(arrival_times(way, 2.0, 3), [0.0, 1.5, 3.5])
    # One triangle holding start and goal: its one time is the arrival at the goal, 1 m at 2 m/s (it was 0, and a
    # last segment of one triangle ended where it began).
    assert np.allclose(arrival_times(np.array([[0.0, 0.0], [1.0, 0.0]]), 2.0, 1), [0.5])


def test_ego_channel_index_by_hand():
    # Three triangles in a row along x: [0, 2], [2, 4], [4, 6] (as two-triangle strips, one per cell here).
    tri = np.array([
        [[0.0, 0.0], [2.0, 0.0], [1.0, 2.0]],
        [[2.0, 0.0], [3.0, 2.0], [1.0, 2.0]],
        [[2.0, 0.0], [4.0, 0.0], [3.0, 2.0]],
    ])
    assert ego_channel_index(tri, np.array([1.0, 0.5]), leg=0) == 0
    assert ego_channel_index(tri, np.array([2.0, 1.5]), leg=0) == 1
    assert ego_channel_index(tri, np.array([3.0, 0.5]), leg=1) == 2
    # On the shared edge of 1 and 2, on leg 1 (between them): the later one.
    assert ego_channel_index(tri, np.array([2.5, 1.0]), leg=1) == 2
    # Outside every triangle: the leg.
    assert ego_channel_index(tri, np.array([9.0, 9.0]), leg=1) == 1
    # Was: a NaN point in no triangle, so the leg; complex numbers cut to their real parts, text read as numbers.
    for point, word in (([np.nan, 0.5], "must be finite"), ([1.0 + 0j, 0.5], "point must be real numbers"),
                        (["1", "0.5"], "point must be numbers, got text")):
        with pytest.raises(QueryError, match=word):
            ego_channel_index(tri, point, leg=1)
    with pytest.raises(QueryError, match="tri_pts must be real numbers"):
        ego_channel_index(tri + 0j, [1.0, 0.5], leg=0)


def _event_plan(seed=3, **cfg):
    scene, ego, goal = road_scene(seed)
    return tc.plan(scene, ego, goal, config=tc.PlannerConfig(**cfg))


def test_max_segments_stops_with_status():
    full = _event_plan()
    assert len(full.segments) >= 3 and full.segments[0].event is not None  # precondition: events happen
    p = _event_plan(max_segments=2)
    assert p.status is tc.PlanStatus.MAX_SEGMENTS and len(p.segments) == 2
    assert p.ok and p.status.partial
    assert np.allclose(p.path[0], road_scene(3)[1].position)
    assert np.allclose(p.path[-1], p.segments[-1].subgoal)
    one = _event_plan(max_segments=1)
    assert one.status is tc.PlanStatus.MAX_SEGMENTS and len(one.segments) == 1


def test_horizon_stops_with_status():
    full = _event_plan()
    t_first = full.segments[0].t_end
    # Events are predicted up to the horizon only: the first one, after it, is not seen; the segment ends at the
    # horizon, at the ego's estimated position then (the ego drives at 2 m/s from x = 1 along the road's middle).
    h = t_first / 2
    p = _event_plan(horizon=h)
    assert p.status is tc.PlanStatus.HORIZON and len(p.segments) == 1
    seg = p.segments[0]
    assert seg.t_end == h and seg.event is None
    assert np.allclose(p.path[-1], seg.subgoal)
    est_dist = np.hypot(*(seg.subgoal - road_scene(3)[1].position))
    assert est_dist <= 2.0 * h + 1e-9
    # A horizon past the first event: that event cuts the first segment as before.
    q = _event_plan(horizon=t_first * 1.01, max_segments=20)
    assert q.segments[0].t_end == pytest.approx(t_first) and q.segments[0].event is not None
    assert q.status is tc.PlanStatus.HORIZON and q.segments[-1].t_end <= t_first * 1.01


def test_segments_carry_their_cut():
    p = _event_plan()
    for seg in p.segments:
        if seg.cut is None:
            continue
        e, m, k = seg.cut
        assert seg.event is not None and seg.event.index == m
        assert len(seg.triangles) == k + 1
        assert 0 <= k <= cut_index(e, m)  # the anchor may step back from the rule's k, never forward
        # At the event, or earlier where the anchor flips first.
        assert seg.t_end <= seg.mesh_time + seg.event.time + 1e-9



def _loop_state_plan(seed: int, t: float, ego: tuple[float, float], mode: str) -> tc.Plan:
    """A fresh plan in the synthetic scenario of ``seed`` at ``t`` s, the ego where a closed loop had driven it."""
    sc = synthetic_scenario(seed)
    view = sc.scene_at(t, np.array(ego))
    return tc.plan(view.scene, view.ego, sc.goal, config=tc.PlannerConfig(event_mode=mode))


@pytest.mark.parametrize("seed, t, ego", [
    (79, 2.8, (5.401279163004959, 3.0587401187297054)),  # the anchor lost 0.52 s on, the goal 23 m away
    (94, 5.1, (8.20261928967236, 3.266711143171981)),  # 0.03 s on
])
def test_a_first_segment_that_loses_its_anchor_ends_where_the_ego_is_then(seed, t, ego):
    p = _loop_state_plan(seed, t, ego, "exact")
    assert p.status is tc.PlanStatus.ANCHOR_LOST and "segment 0 " in p.reason  # precondition
    (seg,) = p.segments
    e, m, k = seg.cut
    assert len(seg.triangles) == k + 1 and k <= cut_index(e, m)
    assert 0.0 < seg.t_end <= seg.mesh_time + seg.event.time + 1e-9
    assert np.array_equal(p.path[-1], seg.subgoal)
    # The window and the piece agree: the reference moves at about the ego's speed, not the whole way to the goal
    # in the window (45 and 760 m/s).
    speed = 2.0  # m/s, the synthetic ego's
    piece = p.segment_paths[0]
    assert np.hypot(*np.diff(piece, axis=0).T).sum() <= 1.5 * speed * seg.t_end
    ref = p.reference_at(np.linspace(0.0, seg.t_end, 11))
    assert np.hypot(*np.diff(ref, axis=0).T).max() <= 1.5 * speed * seg.t_end / 10
    assert np.hypot(*(p.path[-1] - p.path[0])) < np.hypot(*(p.path[0] - synthetic_scenario(seed).goal)) / 10


def test_a_first_segment_without_room_at_the_lost_anchors_time_keeps_its_channel():
    # Sampled mode: the only kept triangle, the ego's, is too small for it at that time: the segment keeps the
    # whole channel, and the plan a path to drive.
    p = _loop_state_plan(5, 14.9, (16.212283643449723, 6.267320351303034), "sampled")
    assert p.status is tc.PlanStatus.ANCHOR_LOST and "segment 0 " in p.reason
    (seg,) = p.segments
    assert p.ok and p.path is not None
    assert seg.cut is None and len(seg.triangles) == len(seg.channel.triangles)
    assert np.allclose(p.path[-1], seg.channel.waypoints[-1])

def test_baselines_give_one_segment_over_the_whole_channel():
    scene, ego, goal = road_scene(1, n_pedestrians=0)
    for method in ("astar", "timed-astar"):
        p = tc.plan(scene, ego, goal, method=method)
        assert p.status is tc.PlanStatus.SUCCESS and len(p.segments) == 1
        seg = p.segments[0]
        # The ego's time along the dual-node polyline: at least the straight-line time.
        length = np.hypot(*np.diff(seg.channel.waypoints, axis=0).T).sum()
        assert seg.t_start == 0.0 and seg.t_end == pytest.approx(length / ego.speed)
        assert seg.t_end >= np.linalg.norm(goal - ego.position) / ego.speed
        assert np.allclose(seg.subgoal, goal)


@pytest.mark.parametrize("seed", [1, 3, 4])
def test_event_modes_agree_on_a_road_scene(seed):
    # On one channel, Algorithm 1 in both modes. Sampling can miss an event whose inside-window is shorter than a
    # step (then it reports a later triangle, or none), but never one that does not happen: its triangle is never
    # before the exact one, and for the same triangle its time lies in [exact, exact + step].
    from topochannel.channel import arrival_times
    from topochannel.events import predict_event

    h = 0.05
    p = _event_plan(seed=seed)
    checked = 0
    for seg in p.segments:
        ch = seg.channel
        etas = arrival_times(ch.waypoints, road_scene(seed)[1].speed, len(ch.triangles))
        ex = predict_event(seg.mesh, ch.triangles, etas, p.velocities, "exact")
        sa = predict_event(seg.mesh, ch.triangles, etas, p.velocities, "sampled", h)
        if ex is None:
            continue
        checked += 1
        assert sa is None or sa.index >= ex.index
        if sa is not None and sa.index == ex.index:
            assert ex.time - 1e-9 <= sa.time <= ex.time + h + 1e-9
    assert checked >= 1


def test_reachability_follows_arcs_one_way():
    # A triangle split by a wall blocks its own edges but not its neighbours' edges into it: entering it does not
    # lead through it. Here every arc is closed except the two into a middle triangle t from its neighbours s and g.
    from topochannel.channel import _reachable
    from topochannel.mesh import Mesh

    rng = np.random.default_rng(3)
    mesh = Mesh(rng.uniform(0, 10, (30, 2)), np.zeros(30))
    t = next(k for k in range(mesh.n_triangles) if (mesh.neighbors[k] >= 0).sum() >= 2)
    s, g = [int(n) for n in mesh.neighbors[t] if n >= 0][:2]
    blocked = np.ones((mesh.n_triangles, 3), dtype=bool)
    for u in (s, g):
        blocked[u, list(mesh.neighbors[u]).index(t)] = False
    mesh.__dict__["blocked"] = blocked
    assert _reachable(mesh, s, t) and _reachable(mesh, g, t)
    assert not _reachable(mesh, s, g) and not _reachable(mesh, t, s)


def _polyline_point_by_cumsum(waypoints, distance):
    """The oracle: cumulative lengths and a sorted search."""
    seg = np.hypot(*np.diff(waypoints, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    if distance >= cum[-1]:
        return waypoints[-1], len(waypoints) - 1
    leg = max(int(np.searchsorted(cum, distance, side="right") - 1), 0)
    s = (distance - cum[leg]) / seg[leg] if seg[leg] > 0 else 0.0
    return waypoints[leg] + s * (waypoints[leg + 1] - waypoints[leg]), leg


@given(st.integers(0, 10_000), st.integers(2, 12), st.floats(-1.0, 40.0))
@settings(derandomize=True, max_examples=200, deadline=None)
def test_polyline_point_matches_cumulative_lengths(seed, n, distance):
    rng = np.random.default_rng(seed)
    way = np.cumsum(rng.normal(0, 2, (n, 2)), axis=0)
    way[rng.random(n) < 0.2] = way[0]  # some legs of zero length, some repeated points
    p, leg = polyline_point(way, distance)
    q, want = _polyline_point_by_cumsum(way, distance)
    assert leg == want and np.array_equal(p, q)


@given(st.integers(0, 10_000), st.integers(1, 8))
@settings(derandomize=True, max_examples=100, deadline=None)
def test_ego_channel_index_takes_the_holder_nearest_the_leg(seed, k):
    from topochannel.geometry import in_triangles

    rng = np.random.default_rng(seed)
    tri = rng.uniform(0, 3, (k, 3, 2))
    u, w = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
    ccw = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0] > 0  # the 2-D cross product (numpy 2 deprecates np.cross of 2-D)
    tri[~ccw] = tri[~ccw][:, [0, 2, 1]]
    point = rng.uniform(0, 3, 2)
    leg = int(rng.integers(0, k + 2))
    inside = np.flatnonzero(in_triangles(tri, point))
    got = ego_channel_index(tri, point, leg)
    if len(inside) == 0:
        assert got == min(leg, k - 1)
    else:
        dist = np.abs(inside - (min(leg, k - 1) + 0.5))
        assert got == inside[np.flatnonzero(dist == dist.min())[-1]]


def test_polyline_length_by_hand():
    from topochannel.geometry import polyline_length

    assert polyline_length([[0.0, 0.0], [3.0, 4.0], [3.0, 6.0]]) == 7.0  # 5 + 2
    assert polyline_length([[1.0, 1.0]]) == 0.0
    assert polyline_length(np.empty((0, 2))) == 0.0
    # The plan summary and the simulator's metrics measure paths with it.
    p = next(q for q in (tc.plan(*road_scene(seed)) for seed in range(8)) if q.path is not None and len(q.path) > 2)
    assert p.summary()["path_length_m"] == round(float(np.hypot(*np.diff(p.path, axis=0).T).sum()), 4)


def test_polylines_arrival_times_and_ego_indices_of_bad_input_are_a_query_error():
    """polyline_point(np.zeros((0, 2)), 1) returned uninitialised memory and arrival_times of no waypoints wrote
    past its array; 1-D waypoints were a numba TypingError; text Python's ValueError; a NaN distance a NaN point;
    ego_channel_index of no triangle gave -1, and of a one-coordinate point Python's IndexError."""
    way = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]])
    shape = r"waypoints must be an \(n, 2\) array of at least one point, m, got shape "
    for bad, match in ((np.zeros((0, 2)), shape + r"\(0, 2\)"), (np.zeros(4), shape + r"\(4,\)"),
                       (0.0, shape + r"\(\)"), ("ab", "waypoints must be numbers, got text")):
        with pytest.raises(tc.QueryError, match=match):
            polyline_point(bad, 1.0)
        with pytest.raises(tc.QueryError, match=match):
            arrival_times(bad, 1.0, 2)
    for d, match in ((np.nan, r"distance must be a number \(m\), not NaN"),
                     ("x", r"distance must be a real number \(m\), got 'x'"), ([1.0], "distance must be a real")):
        with pytest.raises(tc.QueryError, match=match):
            polyline_point(way, d)
    for n, match in ((0, "n_triangles must be a whole number >= 1, got 0"), (2.0, "n_triangles must be a whole"),
                     (2, r"waypoints must be a \(2, 2\) array for a channel of 2 triangle\(s\), got shape \(3, 2\)"),
                     (1, r"waypoints must be a \(2, 2\) array for a channel of 1 triangle\(s\)")):
        with pytest.raises(tc.QueryError, match=match):
            arrival_times(way, 1.0, n)
    for speed, match in ((0.0, "speed must be > 0 m/s, got 0.0"), (np.nan, "speed must be > 0 m/s, got nan"),
                         ("a", r"speed must be a real number \(m/s\), got 'a'")):
        with pytest.raises(tc.QueryError, match=match):
            arrival_times(way, speed, 3)
    tri = np.array([[[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]], [[2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]])
    for args, match in (((np.zeros((0, 3, 2)), [0.5, 0.5], 0), r"tri_pts must be a \(K, 3, 2\) array of at least "
                                                               r"one triangle, m, got shape \(0, 3, 2\)"),
                        ((tri.reshape(2, 6), [0.5, 0.5], 0), r"got shape \(2, 6\)"),
                        ((tri, [0.5], 0), r"point must be one point, a \(2,\) array in m, got shape \(1,\)"),
                        ((tri, [0.5, 0.5], -1), "leg must be a whole number >= 0, got -1"),
                        ((tri, [0.5, 0.5], "x"), "leg must be a whole number >= 0, got 'x'")):
        with pytest.raises(tc.QueryError, match=match):
            ego_channel_index(*args)
    # Good input answers as before: one waypoint, numpy numbers, a distance past the end.
    assert polyline_point([[1.0, 2.0]], 5.0)[1] == 0 and np.array_equal(polyline_point([[1.0, 2.0]], 5.0)[0], [1, 2])
    assert np.allclose(polyline_point(way, np.float32(1.5))[0], [1.5, 0.0])
    assert np.allclose(arrival_times(way.tolist(), np.float64(2.0), np.int64(3)), [0.0, 1.5, 3.5])
    assert ego_channel_index(tri, np.array([1.5, 1.5]), np.int64(0)) == 1
