"""Search: the A* core, exact passable intervals of a moving portal, Timed A* against A* on built gates."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import topochannel as tc
from topochannel.errors import NoPathError, SearchLimitError
from topochannel.planner import segment_portals
from topochannel.search import astar, passable_intervals, portal_width_at

from helpers import gate_scene

# --- the A* core --------------------------------------------------------------------------------------------


def _graph_search(graph, source, goal, h=None, max_expansions=100):
    return astar(source, lambda n: n == goal, lambda n: ((m, w) for m, w in graph.get(n, [])),
                 lambda n, m, w, g: w, h or (lambda n: 0.0), max_expansions)


def test_astar_finds_cheapest_path_and_costs():
    graph = {"s": [("a", 1.0), ("b", 4.0)], "a": [("b", 1.0), ("g", 5.0)], "b": [("g", 1.0)]}
    res = _graph_search(graph, "s", "g")
    assert res.path == ["s", "a", "b", "g"]
    assert res.costs == [0.0, 1.0, 2.0, 3.0]


def test_astar_raises_no_path():
    graph = {"s": [("a", 1.0)], "a": [("s", 1.0)], "g": []}
    with pytest.raises(NoPathError) as info:
        _graph_search(graph, "s", "g")
    assert not isinstance(info.value, SearchLimitError)
    assert isinstance(info.value, tc.TopochannelError)


def test_astar_raises_search_limit():
    chain = {i: [(i + 1, 1.0)] for i in range(50)}
    with pytest.raises(SearchLimitError):
        _graph_search(chain, 0, 50, max_expansions=10)
    assert _graph_search(chain, 0, 50, max_expansions=50).path == list(range(51))


def test_weight_none_forbids_a_step():
    graph = {"s": [("a", 1.0), ("b", 2.0)], "a": [("g", 1.0)], "b": [("g", 1.0)]}
    res = astar("s", lambda n: n == "g", lambda n: graph.get(n, []),
                lambda n, m, w, g: None if m == "a" else w, lambda n: 0.0, 100)
    assert res.path == ["s", "b", "g"]


class _Node:
    """A hashable node without an order: a heap that compared nodes on ties would raise TypeError."""

    def __init__(self, name):
        self.name = name

    def __repr__(self):
        return self.name


def test_counter_breaks_ties_deterministically():
    s, a, b, g = (_Node(x) for x in "sabg")
    for first, second in ((a, b), (b, a)):
        graph = {s: [(first, 1.0), (second, 1.0)], a: [(g, 1.0)], b: [(g, 1.0)]}
        res = _graph_search(graph, s, g)
        # Equal f everywhere: the node pushed first is expanded first and keeps the goal.
        assert res.path == [s, first, g]


# --- passable intervals -------------------------------------------------------------------------------------


def test_passable_intervals_by_hand():
    # Ends 4 m apart closing at 1 m/s and passing through each other: |4 - t| >= 1 for t <= 3 or t >= 5.
    got = passable_intervals([4.0, 0.0], [-1.0, 0.0], 0.0, 1.0)
    assert got == [(0.0, pytest.approx(3.0)), (pytest.approx(5.0), np.inf)]
    # Radii count: |4 - t| - 0.5 >= 1 for t <= 2.5 or t >= 5.5; restricted to [1, 6].
    got = passable_intervals([4.0, 0.0], [-1.0, 0.0], 0.5, 1.0, 1.0, 6.0)
    assert got == [(1.0, pytest.approx(2.5)), (pytest.approx(5.5), 6.0)]
    # Never narrow enough: closest approach |(0, 3)| = 3 >= 1.
    assert passable_intervals([4.0, 3.0], [-1.0, 0.0], 0.0, 1.0) == [(0.0, np.inf)]
    # Static and too narrow: never passable; static and wide: always.
    assert passable_intervals([0.5, 0.0], [0.0, 0.0], 0.0, 1.0) == []
    assert passable_intervals([2.0, 0.0], [0.0, 0.0], 0.0, 1.0, 0.0, 7.0) == [(0.0, 7.0)]
    # Opening: 1 m apart, separating at 0.5 m/s, passable from t = 2 for min_width 2.
    got = passable_intervals([1.0, 0.0], [0.5, 0.0], 0.0, 2.0)
    assert len(got) == 1 and got[0][0] == pytest.approx(2.0) and got[0][1] == np.inf


coord = st.floats(-10, 10, allow_nan=False)


@settings(derandomize=True, max_examples=150, deadline=None)
@given(coord, coord, coord, coord, st.floats(0, 2), st.floats(0, 5), st.floats(0, 5), st.floats(0, 10))
def test_passable_intervals_match_direct_width(dx, dy, vx, vy, radii, min_width, t0, span):
    t1 = t0 + span
    dp, dv = np.array([dx, dy]), np.array([vx, vy])
    ivs = passable_intervals(dp, dv, radii, min_width, t0, t1)
    assert len(ivs) <= 2
    for s, e in ivs:
        assert t0 <= s <= e <= t1
    ts = np.linspace(t0, t1, 101)
    w = portal_width_at(np.broadcast_to(dp, (101, 2)), np.broadcast_to(dv, (101, 2)), np.full(101, radii), ts)
    inside = np.array([any(s <= t <= e for s, e in ivs) for t in ts])
    clear = np.abs(w - min_width) > 1e-6 * (1 + np.hypot(dx, dy) + np.hypot(vx, vy) * t1)
    assert np.array_equal(inside[clear], (w >= min_width)[clear])
    # Finite interval ends strictly inside (t0, t1) sit where the width equals min_width.
    for s, e in ivs:
        for t in (s, e):
            if t0 < t < t1:
                wt = portal_width_at(dp, dv, radii, t)
                tol = 1e-6 * (1 + np.hypot(dx, dy) + np.hypot(vx, vy) * t)
                assert wt == pytest.approx(min_width, abs=tol)


# --- Timed A* against A* on hand-built gates ----------------------------------------------------------------
# A column of posts (radius 0) on x = 10, 1 m apart (gaps too narrow for an ego of radius 0.5 with 0.2 m
# padding, which needs 1.4 m). Gate A near y = 0 between a lower group (L) and an upper group (U) of posts
# that move vertically; gate B, 3.5 m wide, between U's top post (y = 5.5) and a static group T from y = 9.
# Start (0, 0), goal (20, 0), ego speed 2 m/s: the ego reaches x = 10 after about 5 s. closing: gate A is 3 m
# wide, closing at 0.5 m/s: width 3 - 0.5 t < 1.4 from t = 3.2 s. opening: gate A is 1 m wide, opening at 0.5
# m/s: width 1 + 0.5 t >= 1.4 from t = 0.8 s.


def _gate_used(p):
    """The y of the two post ends of the portal the first segment crosses on x = 10."""
    seg = p.segments[0]
    left, right = segment_portals(seg)
    pts = seg.mesh.points
    on = [(pts[a, 1], pts[b, 1]) for a, b in zip(left, right) if pts[a, 0] == 10 and pts[b, 0] == 10]
    assert len(on) == 1
    return tuple(sorted(on[0]))


def test_timed_astar_refuses_gate_that_closes_before_arrival():
    scene, ego, goal = gate_scene(opening=False)
    a = tc.plan(scene, ego, goal, method="astar")
    t = tc.plan(scene, ego, goal, method="timed-astar")
    assert a.status is tc.PlanStatus.SUCCESS and t.status is tc.PlanStatus.SUCCESS
    assert _gate_used(a) == (-1.5, 1.5)  # A* sees gate A open now and drives straight through it
    assert np.allclose(a.path, [[0, 0], [20, 0]])
    assert _gate_used(t) == (5.5, 9.0)  # Timed A* knows gate A is shut by the time it gets there
    assert t.path[:, 1].max() > 5.5


def test_timed_astar_takes_gate_that_opens_in_time():
    scene, ego, goal = gate_scene(opening=True)
    a = tc.plan(scene, ego, goal, method="astar")
    t = tc.plan(scene, ego, goal, method="timed-astar")
    assert a.status is tc.PlanStatus.SUCCESS
    assert _gate_used(a) == (5.5, 9.0)  # gate A is 1 m wide now: A* detours
    assert _gate_used(t) == (-0.5, 0.5)  # open by the ego's arrival
    # The baselines are funnelled at the present positions, where gate A is still too narrow.
    assert t.status is tc.PlanStatus.FUNNEL_FAILED and t.path is None
    assert "too narrow" in t.reason
    with pytest.raises(tc.PlanningError):
        t.raise_for_status()


def test_channel_sides_lead_to_next_triangle():
    scene, ego, goal = gate_scene(opening=False)
    for method in ("astar", "timed-astar"):
        seg = tc.plan(scene, ego, goal, method=method).segments[0]
        tris, sides = seg.mesh_triangles, seg.exit_sides
        assert np.array_equal(seg.mesh.neighbors[tris[:-1], sides], tris[1:])
        assert seg.mesh.locate(ego.position) == tris[0] and seg.mesh.locate(goal) == tris[-1]
        assert math.isclose(seg.channel.costs[0], 0.0)
        assert np.all(np.diff(seg.channel.costs) > 0)
