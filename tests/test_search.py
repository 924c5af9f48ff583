"""Search: the A* core, exact passable intervals of a moving portal, Timed A* against A* on built gates."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import topochannel as tc
from topochannel.errors import NoPathError, QueryError, SearchLimitError
from topochannel.planner import segment_portals
from topochannel.search import Portals, astar, passable_intervals, portal_width_at

from helpers import gate_scene

# --- the A* core --------------------------------------------------------------------------------------------


# Graphs of bounded degree with node positions: step costs are the distances between positions.
_S, _A, _B, _C, _G = range(5)
_POS = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 4.0], [1.5, 2.0], [3.0, 4.0]])
_NBRS = np.array([[_A, _B, _C], [_S, _G, -1], [_S, _G, -1], [_S, _G, -1], [_A, _B, _C]])


def test_astar_finds_cheapest_path_and_costs():
    # s-a-g and s-b-g are 3 + 4 = 7 m; s-c-g is 2.5 + 2.5 = 5 m.
    res = astar(_NBRS, _POS, _S, _G, 100)
    assert res.path.tolist() == [_S, _C, _G]
    assert np.allclose(res.costs, [0.0, 2.5, 5.0])
    assert res.arcs.tolist() == [2, 1]  # slot of c in s's row, of g in c's row
    # In s at 2 m/s.
    assert np.allclose(astar(_NBRS, _POS, _S, _G, 100, speed=2.0).costs, [0.0, 1.25, 2.5])


def test_astar_raises_no_path():
    nbrs = np.array([[1, -1], [0, -1], [-1, -1]])
    with pytest.raises(NoPathError) as info:
        astar(nbrs, np.zeros((3, 2)), 0, 2, 100)
    assert not isinstance(info.value, SearchLimitError)
    assert isinstance(info.value, tc.TopochannelError)
    assert info.value.expansions == 2


def test_astar_raises_search_limit():
    chain = np.array([[i + 1 if i < 50 else -1] for i in range(51)])
    pos = np.stack([np.arange(51.0), np.zeros(51)], axis=1)
    with pytest.raises(SearchLimitError):
        astar(chain, pos, 0, 50, 10)
    assert astar(chain, pos, 0, 50, 50).path.tolist() == list(range(51))


def test_allowed_forbids_a_step():
    allowed = np.ones_like(_NBRS, dtype=bool)
    allowed[_S, 2] = False  # s -> c closed: the 7 m detours remain
    res = astar(_NBRS, _POS, _S, _G, 100, allowed=allowed)
    assert res.path.tolist() in ([_S, _A, _G], [_S, _B, _G])
    assert res.costs[-1] == pytest.approx(7.0)


def test_counter_breaks_ties_deterministically():
    pos = np.array([[0.0, 0.0], [1.0, 1.0], [1.0, -1.0], [2.0, 0.0]])
    for first, second in ((1, 2), (2, 1)):
        nbrs = np.array([[first, second], [3, -1], [3, -1], [-1, -1]])
        # Equal f everywhere: the node pushed first is expanded first and keeps the goal.
        assert astar(nbrs, pos, 0, 3, 100).path.tolist() == [0, first, 3]


def _gate_portals(velocity: float) -> Portals:
    # Every arc crosses a portal between two of the far-apart discs 2, 3, 4, except s -> c (slot 2 of s), which
    # crosses the portal from disc 1 (left) at (2, 0), moving at ``velocity`` along x, to disc 0 (right) at the
    # origin: 2 m wide, at least 1 m needed.
    points = np.array([[0.0, 0.0], [2.0, 0.0], [-100.0, 50.0], [100.0, 50.0], [0.0, -100.0]])
    velocities = np.zeros_like(points)
    velocities[1] = (velocity, 0.0)
    triangles = np.array([[0, 1, 4], [2, 3, 4], [2, 3, 4], [2, 3, 4], [2, 3, 4]])
    return Portals(triangles, points, np.zeros(5), 1.0, velocities)


def test_gate_closes_before_arrival():
    # The s -> c portal closes at 1 m/s (open while 2 - t >= 1, t <= 1 s). At 1 m/s the search reaches it halfway
    # along the 2.5 m step, at 1.25 s: closed, so the 7 m detour. At 4 m/s it gets there at 0.3125 s: open.
    slow = astar(_NBRS, _POS, _S, _G, 100, speed=1.0, portals=_gate_portals(-1.0))
    assert slow.path.tolist() != [_S, _C, _G] and slow.costs[-1] == pytest.approx(7.0)
    fast = astar(_NBRS, _POS, _S, _G, 100, speed=4.0, portals=_gate_portals(-1.0))
    assert fast.path.tolist() == [_S, _C, _G]
    # Without velocities the portal is read as it is now, 2 m wide: open whatever the speed.
    static = _gate_portals(-1.0)
    static = Portals(static.triangles, static.points, static.radii, static.min_width)
    assert astar(_NBRS, _POS, _S, _G, 100, speed=1.0, portals=static).path.tolist() == [_S, _C, _G]
    # A portal narrower than min_width is closed even now.
    narrow = Portals(static.triangles, static.points, static.radii, 2.5)
    assert astar(_NBRS, _POS, _S, _G, 100, portals=narrow).path.tolist() != [_S, _C, _G]


def test_lazy_positions_are_nearest_clear_points():
    from topochannel.geometry import nearest_clear_points

    points = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [2.0, 2.0]])
    radii = np.full(4, 0.25)
    triangles = np.array([[0, 1, 2], [1, 3, 2]])
    goal = np.array([3.0, 3.0])
    nbrs = np.array([[-1, 1, -1], [-1, -1, 0]])
    pos = np.full((2, 2), np.nan)
    pos[1] = goal
    res = astar(nbrs, pos, 0, 1, 10, portals=Portals(triangles, points, radii, 0.0), lazy=(goal, 0.25))
    assert res.path.tolist() == [0, 1]
    want = nearest_clear_points(points[triangles[:1]], np.full((1, 3), 0.5), goal)[0]
    assert np.allclose(res.positions[0], want)
    assert res.costs[1] == pytest.approx(np.hypot(*(want - goal)))
    with pytest.raises(ValueError, match="NaN"):
        astar(nbrs, pos, 0, 1, 10)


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
    # An empty window holds no interval, whichever branch answers (it once gave the inverted window back).
    cases = (([2.0, 0.0], [0.0, 0.0], 1.0), ([4.0, 3.0], [-1.0, 0.0], 1.0), ([4.0, 0.0], [-1.0, 0.0], 1.0),
             ([1.0, 0.0], [1.0, 0.0], -1.0))
    for dp, dv, width in cases:
        assert passable_intervals(dp, dv, 0.0, width, 5.0, 2.0) == []
        assert passable_intervals(dp, dv, 0.0, width, np.nan, 2.0) == []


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


def test_astar_refuses_bad_indices_and_moving_portals_without_speed():
    with pytest.raises(ValueError, match="source"):
        astar(_NBRS, _POS, -1, _G, 10)
    with pytest.raises(ValueError, match="source"):
        astar(_NBRS, _POS, _S, 5, 10)
    with pytest.raises(ValueError, match="speed"):
        astar(_NBRS, _POS, _S, _G, 10, portals=_gate_portals(-1.0))


def test_find_channel_refuses_bad_triangles_and_strategies_without_portals():
    from topochannel.mesh import Mesh
    from topochannel.search import DistanceStrategy, Strategy, find_channel

    pts = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 4.0], [4.0, 4.0], [2.0, 1.0]])
    mesh = Mesh(pts, np.zeros(len(pts)))
    start, goal = np.array([0.5, 0.5]), np.array([3.5, 3.5])
    s, g = (int(v) for v in mesh.locate(np.vstack([start, goal])))
    ch = find_channel(mesh, start, goal, s, g, DistanceStrategy(0.1), 100, 0.0)
    assert ch.triangles[0] == s and ch.triangles[-1] == g
    with pytest.raises(ValueError, match="triangle indices"):
        find_channel(mesh, start, goal, s, -1, DistanceStrategy(0.1), 100, 0.0)
    with pytest.raises(ValueError, match="triangle indices"):
        find_channel(mesh, start, goal, mesh.n_triangles, g, DistanceStrategy(0.1), 100, 0.0)

    class NoPortals(Strategy):
        min_width = 0.1

        def search_args(self, mesh):
            return {}

    class Misspelt(DistanceStrategy):
        def search_args(self, mesh):
            return {**super().search_args(mesh), "portal": None}

    with pytest.raises(ValueError, match="no portals"):
        find_channel(mesh, start, goal, s, g, NoPortals(), 100, 0.0)
    with pytest.raises(TypeError, match="portal"):
        find_channel(mesh, start, goal, s, g, Misspelt(0.1), 100, 0.0)
    # The open arcs are shared by every search on the mesh: read-only.
    with pytest.raises(ValueError):
        mesh.open_arcs[0, 0] = True


# --- bad input: the library's QueryError (a ValueError) naming the argument -------------------------------------


def _mesh5():
    from topochannel.mesh import Mesh

    pts = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0], [2.0, 1.0]])
    return Mesh(pts, np.zeros(len(pts)))


def test_astar_refuses_neighbour_ids_out_of_range():
    # Was: read past the arrays' ends in the compiled loop (a segfault, or a node of whatever lay there).
    pos = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    with pytest.raises(QueryError, match=r"neighbors must hold node ids in \[0, 3\) or -1 for none, got -1\.\.99"):
        astar(np.array([[1, -1], [0, 99], [1, -1]]), pos, 0, 2, 100)
    with pytest.raises(QueryError, match=r"neighbors must hold node ids in \[0, 3\) or -1 for none, got -5\.\.1"):
        astar(np.array([[1, -1], [0, -5], [1, -1]]), pos, 0, 2, 100)
    with pytest.raises(QueryError, match="neighbors must be an int array of ids, got dtype float64"):
        astar(np.array([[1.5, -1], [0, 2], [1, -1]]), pos, 0, 2, 100)
    with pytest.raises(QueryError, match="allowed must be a bool array of the neighbors' shape"):
        astar(_NBRS, _POS, _S, _G, 100, allowed=np.ones((6, 3), dtype=bool))


def test_astar_refuses_portals_not_of_the_points():
    m = _mesh5()
    nan = np.full((m.n_triangles, 2), np.nan)
    lazy = (np.array([2.0, 2.0]), 0.0)
    far = np.where(m.simplices == 4, 99, m.simplices)  # was: read past the points (a path or NoPathError)
    with pytest.raises(QueryError, match=r"portals.triangles must hold ids of the 5 points, in \[0, 5\), got 0\.\.99"):
        astar(m.neighbors, nan, 0, 3, 100, portals=Portals(far, m.points, m.radii, 0.0), lazy=lazy)
    # Was: a path, the radii of the other nodes read past the one given.
    with pytest.raises(QueryError, match=r"portals.radii must be \(5,\), one finite radius >= 0 per point"):
        astar(m.neighbors, nan, 0, 3, 100, portals=Portals(m.simplices, m.points, np.zeros(1), 0.0), lazy=lazy)
    with pytest.raises(QueryError, match=r"portals.velocities must be finite \(5, 2\), one per point"):
        astar(m.neighbors, nan, 0, 3, 100, speed=1.0, lazy=lazy,
              portals=Portals(m.simplices, m.points, m.radii, 0.0, np.zeros((2, 2))))
    with pytest.raises(QueryError, match="portals.min_width must be a finite number"):
        astar(m.neighbors, nan, 0, 3, 100, portals=Portals(m.simplices, m.points, m.radii, np.nan), lazy=lazy)


@pytest.mark.parametrize("speed", [0, -2.0, np.nan, np.inf, "2", True])
def test_astar_refuses_a_speed_that_is_not_positive(speed):
    # Was: 0, -2 and NaN switched silently to costs in m; "2" was taken.
    with pytest.raises(QueryError, match="speed must be a finite number > 0 m/s"):
        astar(_NBRS, _POS, _S, _G, 100, speed=speed)


@pytest.mark.parametrize("source", [0.9, "0", None, True, np.float64(0.0)])
def test_astar_refuses_a_source_that_is_not_an_integer(source):
    # Was: 0.9 read as 0, "0" taken, None a TypeError.
    with pytest.raises(QueryError, match="source must be an integer, got"):
        astar(_NBRS, _POS, source, _G, 100)
    with pytest.raises(QueryError, match="target must be an integer, got"):
        astar(_NBRS, _POS, _S, source, 100)
    assert astar(_NBRS, _POS, np.int64(_S), np.int32(_G), 100).path.tolist() == [_S, _C, _G]


@pytest.mark.parametrize("limit", [2**70, np.nan, np.inf, -1, 10.0, "10", None])
def test_astar_refuses_an_expansion_limit_that_is_not_a_count(limit):
    # Was: numba's TypingError for 2**70, Python's ValueError / OverflowError for NaN and inf, 10.0 taken.
    with pytest.raises(QueryError, match=r"max_expansions must be a whole number of expansions in \[0, 2\*\*63\)"):
        astar(_NBRS, _POS, _S, _G, limit)
    assert astar(_NBRS, _POS, _S, _G, np.int64(100)).path.tolist() == [_S, _C, _G]


def test_astar_refuses_a_lazy_goal_that_is_not_a_point():
    m = _mesh5()
    nan = np.full((m.n_triangles, 2), np.nan)
    portals = Portals(m.simplices, m.points, m.radii, 0.0)
    # Was: an IndexError from deep inside for the one-element goal.
    with pytest.raises(QueryError, match=r"lazy goal must be a finite \(2,\) point"):
        astar(m.neighbors, nan, 0, 3, 100, portals=portals, lazy=(np.array([2.0]), 0.0))
    with pytest.raises(QueryError, match=r"lazy goal must be a finite \(2,\) point"):
        astar(m.neighbors, nan, 0, 3, 100, portals=portals, lazy=(np.array([2.0, np.nan]), 0.0))
    with pytest.raises(QueryError, match="lazy clearance_extra must be a finite number >= 0"):
        astar(m.neighbors, nan, 0, 3, 100, portals=portals, lazy=(np.array([2.0, 2.0]), -1.0))
    with pytest.raises(QueryError, match="lazy must be a pair"):
        astar(m.neighbors, nan, 0, 3, 100, portals=portals, lazy=np.array([2.0, 2.0, 0.0]))


def test_find_channel_refuses_bad_arguments_by_name():
    from topochannel.search import DistanceStrategy, Strategy, TimedStrategy, find_channel

    m = _mesh5()
    start, goal = np.array([0.5, 0.5]), np.array([3.5, 3.5])
    s, g = (int(v) for v in m.locate(np.vstack([start, goal])))
    strategy = DistanceStrategy(0.1)
    with pytest.raises(QueryError, match="start_tri must be an integer, got 0.9"):  # was: read as triangle 0
        find_channel(m, start, goal, s + 0.9, g, strategy, 100, 0.0)
    with pytest.raises(QueryError, match=r"start_tri 0 and goal_tri 9 must be triangle indices in \[0, 4\)"):
        find_channel(m, start, goal, 0, 9, strategy, 100, 0.0)
    with pytest.raises(QueryError, match="max_expansions must be a whole number"):  # was: Python's ValueError
        find_channel(m, start, goal, s, g, strategy, np.nan, 0.0)
    with pytest.raises(QueryError, match="clearance_extra must be a finite number >= 0"):
        find_channel(m, start, goal, s, g, strategy, 100, np.nan)
    with pytest.raises(QueryError, match=r"goal must be a finite \(2,\) point"):  # was: a NaN cost
        find_channel(m, start, np.array([np.nan, 1.0]), s, g, strategy, 100, 0.0)
    # Strategies: a speed of 0 was read as costs in m, velocities of another shape past their end.
    with pytest.raises(QueryError, match="speed must be a finite number > 0 m/s"):
        TimedStrategy(0.1, 0.0, np.zeros((5, 2)))
    with pytest.raises(QueryError, match=r"velocities must be a finite \(M, 2\) array"):
        TimedStrategy(0.1, 1.0, np.full((5, 2), np.nan))
    with pytest.raises(QueryError, match="min_width must be a finite number"):
        DistanceStrategy(np.nan)
    with pytest.raises(QueryError, match=r"portals.velocities must be finite \(5, 2\), one per mesh point"):
        find_channel(m, start, goal, s, g, TimedStrategy(0.1, 1.0, np.zeros((2, 2))), 100, 0.0)

    class NanMotion(Strategy):  # the mesh's own arrays, velocities of its own: was a NaN one closing every portal
        min_width = 0.1

        def __init__(self, vel):
            self.vel = vel

        def search_args(self, mesh):
            return {"speed": 1.0, "portals": Portals(mesh.simplices, mesh.points, mesh.radii, 0.1, self.vel)}

    vel = np.zeros((5, 2))
    vel[2, 0] = np.nan
    for bad, word in ((vel, "must be finite"), (np.zeros((5, 2)).astype(str), "velocities must be numbers, got text")):
        with pytest.raises(QueryError, match=word):
            find_channel(m, start, goal, s, g, NanMotion(bad), 100, 0.0)
    assert find_channel(m, start, goal, s, g, NanMotion(np.zeros((5, 2))), 100, 0.0).triangles[-1] == g

    class OwnPortals(Strategy):
        min_width = 0.1

        def search_args(self, mesh):
            return {"speed": -1.0, "portals": Portals(mesh.simplices.copy(), mesh.points, mesh.radii, 0.1)}

    with pytest.raises(QueryError, match="speed must be a finite number > 0 m/s"):
        find_channel(m, start, goal, s, g, OwnPortals(), 100, 0.0)

    class FarPortals(Strategy):
        min_width = 0.1

        def search_args(self, mesh):
            return {"portals": Portals(np.where(mesh.simplices == 4, 99, mesh.simplices), mesh.points, mesh.radii,
                                       0.1)}

    with pytest.raises(QueryError, match=r"portals.triangles must hold ids of the 5 points"):  # was: read past
        find_channel(m, start, goal, s, g, FarPortals(), 100, 0.0)
