"""Bounded work and determinism: every plan stops within its configured limits and says why; the same inputs give
bit-identical outputs. Also the event polynomial on exactly co-circular quads."""

import math
import time
import warnings

import numpy as np
import pytest

import topochannel as tc
from topochannel import channel as channel_module
from topochannel.events import first_inside_exact, incircle_polynomial
from topochannel.examples import road_scene
from topochannel.planner import plan_points
from topochannel.predicates import incircle_sign

from helpers import gate_scene

# --- limits -----------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("method", ["channel-sequence", "timed-astar", "astar"])
def test_search_limit_is_hit_and_reported(method):
    scene, ego, goal = gate_scene(opening=False)
    p = tc.plan(scene, ego, goal, method=method, config=tc.PlannerConfig(max_expansions=3))
    assert p.status is tc.PlanStatus.SEARCH_LIMIT and not p.ok and p.path is None
    assert p.expansions == 3  # the failed search's work is counted
    assert "after 3 expansions" in p.reason
    with pytest.raises(tc.PlanningError, match="search_limit"):
        p.raise_for_status()


def test_max_segments_is_hit_on_the_closing_gate():
    """The closing gate: the first event (a flip at the gate) is at 8 s, so the full plan has two segments."""
    scene, ego, goal = gate_scene(opening=False)
    full = tc.plan(scene, ego, goal)
    assert full.status is tc.PlanStatus.SUCCESS and len(full.segments) == 2
    p = tc.plan(scene, ego, goal, config=tc.PlannerConfig(max_segments=1))
    assert p.status is tc.PlanStatus.MAX_SEGMENTS and len(p.segments) == 1 and p.ok
    assert p.segments[0].t_end == full.segments[0].t_end
    assert np.array_equal(p.path[-1], p.segments[0].subgoal)


def _segments(p: tc.Plan) -> list:
    return [(s.triangles.tobytes(), s.t_start, s.t_end, s.subgoal.tobytes(), s.cut) for s in p.segments]


def _stop_after(monkeypatch, k: int) -> list:
    """A stand-in clock on which the plan reaches its first segment's end 10 s after it starts and each later
    segment takes 10 s: with a budget of 10 k + 5 s, a k + 1-th segment would end past it. Returns the list its
    reads go to."""
    start, reads = time.perf_counter(), []

    def clock():
        reads.append(None)
        return start + 10.0 * len(reads)

    monkeypatch.setattr(channel_module, "_now", clock)
    return reads


def test_time_budget_ends_the_plan_where_the_next_segment_would_pass_it(monkeypatch):
    """On the stand-in clock with a budget of 10 k + 5 s the plan stops after k segments, and is the one
    ``max_segments=k`` gives, segment for segment and path, with status ``time_budget``. The clock is read once
    per segment."""
    scene, ego, goal = road_scene(1)
    full = tc.plan(scene, ego, goal)
    assert full.status is tc.PlanStatus.MAX_SEGMENTS and len(full.segments) == 8
    for k in range(1, 8):
        reads = _stop_after(monkeypatch, k)
        p = tc.plan(scene, ego, goal, config=tc.PlannerConfig(time_budget=10.0 * k + 5.0))
        capped = tc.plan(scene, ego, goal, config=tc.PlannerConfig(max_segments=k))
        assert p.status is tc.PlanStatus.TIME_BUDGET and p.ok and p.status.partial
        assert len(reads) == k and len(p.segments) == k
        assert f"after {k} segment(s)" in p.reason
        assert _segments(p) == _segments(capped) and np.array_equal(p.path, capped.path)


@pytest.mark.parametrize("seed, cfg", [(1, dict(max_segments=3)), (3, dict(max_segments=5)), (1, dict(horizon=4.0)),
                                       (6, dict(horizon=9.0)), (3, dict(horizon=2.0, event_mode="sampled"))])
def test_a_budget_that_ends_where_the_plan_ends_changes_nothing(monkeypatch, seed, cfg):
    """Where ``max_segments`` or the horizon ends the plan at the segment the budget would end it, they name the
    status, and the plan is the one without a budget."""
    scene, ego, goal = road_scene(seed)
    plain = tc.plan(scene, ego, goal, config=tc.PlannerConfig(**cfg))
    assert plain.status in (tc.PlanStatus.MAX_SEGMENTS, tc.PlanStatus.HORIZON)
    k = len(plain.segments)
    _stop_after(monkeypatch, k)
    p = tc.plan(scene, ego, goal, config=tc.PlannerConfig(time_budget=10.0 * k + 5.0, **cfg))
    assert p.status is plain.status and p.reason == plain.reason
    assert _segments(p) == _segments(plain) and np.array_equal(p.path, plain.path)


def test_time_budget_in_a_warm_started_loop_and_on_channel_sequence_itself(monkeypatch):
    """A plan given the last one stops as a fresh one does; ``channel_sequence`` takes the budget as the plan's
    start and deadline."""
    scene, ego, goal = road_scene(1)
    last = tc.plan(scene, ego, goal)
    nxt = tc.Scene(scene.positions_at(0.1), scene.velocities, scene.radii, scene.kinds, area=scene.area,
                   walls=scene.walls)
    capped = tc.plan(nxt, ego, goal, config=tc.PlannerConfig(max_segments=3), previous=last)
    reads = _stop_after(monkeypatch, 3)
    p = tc.plan(nxt, ego, goal, config=tc.PlannerConfig(time_budget=35.0), previous=last)
    assert p.carried and p.status is tc.PlanStatus.TIME_BUDGET and len(reads) == 3
    assert _segments(p) == _segments(capped) and np.array_equal(p.path, capped.path)
    monkeypatch.undo()

    cfg = tc.PlannerConfig()
    points = plan_points(scene, cfg)
    velocities = np.vstack([scene.velocities, np.zeros((4, 2))])
    radii = np.concatenate([scene.radii, np.zeros(4)])
    args = (points, velocities, radii, scene.walls, ego.position, np.asarray(goal, float), ego.speed, ego.radius, cfg)
    full = channel_module.channel_sequence(*args)
    assert len(full.segments) > 1
    now = time.perf_counter()
    one = channel_module.channel_sequence(*args, budget=(now, now))  # already past: the first segment only
    assert one.status is tc.PlanStatus.TIME_BUDGET and len(one.segments) == 1
    assert one.segments[0].t_start == full.segments[0].t_start and one.segments[0].mesh_time == 0.0
    late = channel_module.channel_sequence(*args, budget=(now, now + 1e6))
    assert late.status is full.status and len(late.segments) == len(full.segments)


def test_time_budget_on_the_real_clock():
    """A nanosecond's budget leaves the first segment only; a budget no plan reaches changes nothing; the
    baselines, one channel each, ignore it."""
    scene, ego, goal = road_scene(3)
    full = tc.plan(scene, ego, goal)
    first = tc.plan(scene, ego, goal, config=tc.PlannerConfig(max_segments=1))
    short = tc.plan(scene, ego, goal, config=tc.PlannerConfig(time_budget=1e-9))
    assert short.status is tc.PlanStatus.TIME_BUDGET and _segments(short) == _segments(first)
    assert np.array_equal(short.path, first.path)
    long = tc.plan(scene, ego, goal, config=tc.PlannerConfig(time_budget=1e6))
    assert long.status is full.status and _segments(long) == _segments(full) and np.array_equal(long.path, full.path)
    for method in ("timed-astar", "astar"):
        a = tc.plan(scene, ego, goal, method=method)
        b = tc.plan(scene, ego, goal, method=method, config=tc.PlannerConfig(time_budget=1e-9))
        assert b.status is a.status and _segments(b) == _segments(a)


@pytest.mark.parametrize("horizon, n_segments", [(0.5, 1), (10.0, 2)])
def test_horizon_is_hit_before_and_after_the_first_event(horizon, n_segments):
    scene, ego, goal = gate_scene(opening=False)
    t_event = tc.plan(scene, ego, goal).segments[0].t_end
    assert t_event < 10.0
    p = tc.plan(scene, ego, goal, config=tc.PlannerConfig(horizon=horizon))
    assert p.status is tc.PlanStatus.HORIZON and p.ok and len(p.segments) == n_segments
    assert p.segments[-1].t_end == horizon
    assert p.segments[0].t_end == min(horizon, t_event)
    # The ego drives at 2 m/s: it cannot be further from the start than 2 m/s x horizon.
    assert np.hypot(*(p.path[-1] - ego.position)) <= 2.0 * horizon + 1e-9


def test_a_stalled_plan_keeps_its_channel_up_to_the_horizon_only():
    # An event within min_event_gap of its mesh's time does not move time forward: with 0.5 s, seed 1's second
    # segment stalls and is kept whole, to the goal at 23.8 s. With a 4 s horizon it ends there, cut where the ego
    # is then, as a plan that reaches the horizon does (its window once ran on to the goal's 23.8 s).
    scene, ego, goal = road_scene(1)
    whole = tc.plan(scene, ego, goal, config=tc.PlannerConfig(min_event_gap=0.5))
    assert whole.status is tc.PlanStatus.STALLED and "horizon" not in whole.reason
    assert whole.segments[-1].t_end > 20.0 and np.array_equal(whole.segments[-1].subgoal, goal)
    cut = tc.plan(scene, ego, goal, config=tc.PlannerConfig(min_event_gap=0.5, horizon=4.0))
    assert cut.status is tc.PlanStatus.STALLED and "past the 4.0 s horizon" in cut.reason
    assert len(cut.segments) == len(whole.segments) and cut.segments[-1].t_end == 4.0
    assert cut.segments[0].t_end == whole.segments[0].t_end
    last = cut.segments[-1]
    assert len(last.triangles) < len(whole.segments[-1].triangles)
    assert np.array_equal(cut.path[-1], last.subgoal)
    # The ego drives at 2 m/s: by the horizon it is at most 2 m/s x 4 s from the start.
    assert np.hypot(*(last.subgoal - ego.position)) <= 2.0 * 4.0
    # A funnel that fails in a later segment keeps the segments' own ending in its reason.
    partial = tc.plan(*road_scene(4), config=tc.PlannerConfig(min_event_gap=0.5))
    assert partial.status is tc.PlanStatus.FUNNEL_PARTIAL
    assert partial.reason.endswith("the segments ended stalled: event at t=5.312767 s does not move time forward")


@pytest.mark.parametrize("seed", range(6))
def test_every_plan_stays_within_its_limits(seed):
    scene, ego, goal = road_scene(seed)
    for cfg in (tc.PlannerConfig(max_segments=2, max_expansions=200, horizon=4.0),
                tc.PlannerConfig(max_segments=3, max_expansions=50, horizon=30.0, event_mode="sampled")):
        p = tc.plan(scene, ego, goal, config=cfg)
        assert isinstance(p.status, tc.PlanStatus) and p.reason
        assert len(p.segments) <= cfg.max_segments
        assert all(s.t_end <= cfg.horizon for s in p.segments)
        # Each segment is one search; with the lost-anchor retries a segment needs no more than one more.
        assert p.expansions <= 2 * cfg.max_segments * cfg.max_expansions


def test_anchor_bisections_stop_at_adjacent_floats():
    # Seed 1 loses an anchor and bisects for the last time it exists: past some 1 100 halvings the interval is two
    # adjacent floats, so 10**9 bisections plan as 2 000 do (the loop once halved on, 2.9 s for 10**6, for 2**62
    # without end).
    scene, ego, goal = road_scene(1)
    few = tc.plan(scene, ego, goal, config=tc.PlannerConfig(anchor_bisections=2000))
    many = tc.plan(scene, ego, goal, config=tc.PlannerConfig(anchor_bisections=10**9))
    assert _digest(few) == _digest(many) and len(few.predicted) == len(many.predicted)
    assert _digest(few) != _digest(tc.plan(scene, ego, goal))  # the default 4 bisect less far


# --- determinism ----------------------------------------------------------------------------------------------

def _digest(p: tc.Plan) -> list:
    out = [p.status.value, p.reason, p.expansions, p.points.tobytes(), p.velocities.tobytes(),
           None if p.path is None else p.path.tobytes()]
    for s in p.segments:
        out += [s.triangles.tobytes(), s.t_start, s.t_end, s.start.tobytes(), s.subgoal.tobytes(), s.mesh_time,
                s.channel.triangles.tobytes(), s.channel.waypoints.tobytes(), s.mesh.simplices.tobytes(), s.cut,
                None if s.event is None else (s.event.time, s.event.index, s.event.vertex)]
    return out


@pytest.mark.parametrize("method", ["channel-sequence", "timed-astar", "astar"])
@pytest.mark.parametrize("mode", ["exact", "sampled"])
def test_the_same_inputs_give_bit_identical_plans(method, mode):
    cfg = tc.PlannerConfig(event_mode=mode)
    for seed in (0, 3, 5):
        scene, ego, goal = road_scene(seed)
        first = _digest(tc.plan(scene, ego, goal, method=method, config=cfg))
        again = _digest(tc.plan(*road_scene(seed), method=method, config=cfg))  # rebuilt from the seed
        assert first == again
        assert json_equal(tc.plan(scene, ego, goal, method=method, config=cfg).summary(),
                          tc.plan(scene, ego, goal, method=method, config=cfg).summary())


def json_equal(a: dict, b: dict) -> bool:
    a, b = dict(a), dict(b)
    a.pop("timings_ms"), b.pop("timings_ms")  # wall-clock times are the one thing that may differ
    return a == b


# --- the event polynomial on exactly co-circular quads ----------------------------------------------------------

SQUARE = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])  # on the unit circle, counter-clockwise


def _poly(vd, d=SQUARE[3]):
    a, b, c = (SQUARE[i][None] for i in range(3))
    z = np.zeros((1, 2))
    return incircle_polynomial(a, z, b, z, c, z, np.asarray(d, dtype=float)[None], np.asarray(vd, dtype=float)[None])


def test_cocircular_and_still_is_never_inside():
    coef = _poly([0.0, 0.0])
    assert incircle_sign(*SQUARE) == 0
    assert np.all(coef == 0.0)  # exactly zero: every coefficient cancels
    assert first_inside_exact(coef, np.array([5.0]))[0] == np.inf


def test_cocircular_moving_inwards_is_an_event_at_zero():
    # d = (0, -1) moving up enters the unit circle at once: D(t) = 2t - t^2 ... > 0 for small t.
    coef = _poly([0.0, 1.0])
    assert coef[0, 0] == 0.0 and coef[0, 1] > 0
    assert first_inside_exact(coef, np.array([5.0]))[0] == 0.0


def test_cocircular_moving_outwards_then_back_in():
    # d = (0, -1) moving down leaves the circle; it never comes back in on a straight line.
    assert first_inside_exact(_poly([0.0, -1.0]), np.array([5.0]))[0] == np.inf
    # Moving along the tangent (x direction) it leaves the circle too: D = -t^2 < 0, a double root at 0.
    coef = _poly([1.0, 0.0])
    assert coef[0, 1] == 0.0 and coef[0, 2] < 0
    assert first_inside_exact(coef, np.array([5.0]))[0] == np.inf


def test_cocircular_moving_across_the_circle_exits_and_the_event_is_at_zero():
    # From (0, -1) at velocity (0, 1) it crosses the disc and leaves at (0, 1) at t = 2: inside on (0, 2).
    coef = _poly([0.0, 1.0])
    t = np.array([1.0, 2.0, 3.0])
    vals = np.polynomial.polynomial.polyval(t, coef[0])
    assert vals[0] > 0 and vals[1] == 0.0 and vals[2] < 0
    # Starting on the circle at (0, 1) and leaving it upwards: no event.
    assert first_inside_exact(_poly([0.0, 1.0], d=[0.0, 1.0]), np.array([5.0]))[0] == np.inf


def test_incircle_on_the_classic_grid_near_a_circle():
    """Near-co-circular points in the style of Kettner et al.'s orientation grids: d on a grid of spacing 2^-52
    round (1, 1), which lies exactly on the circle through (0, 0), (1, 0), (0, 1); the exact sign changes inside
    the grid and is checked against rational arithmetic."""
    u = 2.0 ** -53
    a, b, c = np.array([0.0, 0.0]), np.array([1.0, 0.0]), np.array([0.0, 1.0])
    i, j = np.meshgrid(np.arange(-8, 8), np.arange(-8, 8), indexing="ij")
    d = np.stack([1.0 + i.ravel() * 2 * u, 1.0 + j.ravel() * 2 * u], axis=1)
    got = incircle_sign(a, b, c, d)
    # The circle is (x - 1/2)^2 + (y - 1/2)^2 = 1/2; exact sign of 1/2 - that, in rationals.
    from fractions import Fraction
    want = []
    for x, y in d:
        fx, fy = Fraction(x) - Fraction(1, 2), Fraction(y) - Fraction(1, 2)
        v = Fraction(1, 2) - fx * fx - fy * fy
        want.append((v > 0) - (v < 0))
    assert got.tolist() == want
    assert {-1, 0, 1} <= set(want)


@pytest.mark.parametrize("speed", [1e-320, 1e-300, 1e300])
def test_extreme_ego_speeds_plan_without_warnings(speed):
    # At 1e-320 m/s the arrival times overflow to inf (an arrival past every horizon): a status, not a warning.
    scene, ego, goal = road_scene(1)
    fast = tc.Ego(position=ego.position, speed=speed, radius=ego.radius)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        plans = [tc.plan(scene, fast, goal, method=m) for m in tc.config.METHODS]
    assert all(isinstance(p.status, tc.PlanStatus) and (p.path is None) != p.ok for p in plans)
    times = channel_module.arrival_times(np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]]), speed, 3)
    assert times[0] == 0.0 and times[2] == (math.inf if speed < 1e-308 else pytest.approx(3.0 / speed))


def test_a_channel_of_one_triangle_meets_the_horizon_as_a_longer_one_does():
    # Start and goal in one triangle, 2 m apart at 0.1 m/s: the goal is 20 s away. Within a 30 s horizon the one
    # segment lasts the 20 s; a 5 s horizon cuts it where the ego is then, 0.5 m on.
    pos = np.array([[0.0, -5.0], [10.0, -5.0], [5.0, 5.0], [5.0, -60.0]])
    scene = tc.Scene(pos, np.zeros_like(pos), np.full(4, 0.1), ["static"] * 4, area=[-1, -70, 11, 9])
    ego = tc.Ego([4.0, -2.0], 0.1, 0.2)
    whole = tc.plan(scene, ego, [6.0, -2.0], config=tc.PlannerConfig(horizon=30.0))
    assert whole.status is tc.PlanStatus.SUCCESS and len(whole.segments[0].triangles) == 1
    assert (whole.segments[0].t_start, whole.segments[0].t_end) == (0.0, pytest.approx(20.0))
    cut = tc.plan(scene, ego, [6.0, -2.0], config=tc.PlannerConfig(horizon=5.0))
    assert cut.status is tc.PlanStatus.HORIZON and "reached at t=20.000 s" in cut.reason
    assert cut.segments[0].t_end == 5.0 and cut.path[-1] == pytest.approx([4.5, -2.0])
    for method in ("astar", "timed-astar"):
        assert tc.plan(scene, ego, [6.0, -2.0], method=method).segments[0].t_end == pytest.approx(20.0)
