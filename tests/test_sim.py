"""Closed-loop simulator: path following, footprint gaps, runs with known event times, and the metrics."""

import math
import re

import numpy as np
import pytest

from topochannel import InvalidConfigError, InvalidSceneError, TopochannelError
from topochannel.channel import polyline_point
from topochannel.scenario import Scenario, Track
from topochannel.sim import RunLog, SimConfig, footprint_gaps, simulate, summarize
from topochannel.sim.metrics import (
    collision_rate,
    completion_rate,
    latency_percentiles,
    mean_time_to_complete,
    planning_success_rate,
)
from topochannel.sim.simulator import RecordError
from topochannel.synthetic import synthetic_scenario

ROAD = [np.array([[-2.0, 0], [32, 0], [32, 7], [-2, 7], [-2, 0]])]


def road(objects, **kw):
    return Scenario("road", 0.1, kw.pop("time_limit", 25.0), [1, 3.5], [29, 3.5], 2.0, 1.0, [-2, -5, 32, 12],
                    ROAD, objects, **kw)


def test_the_ego_walks_the_path_polyline():
    def follow_path(path, d):
        return polyline_point(path, d)[0]

    path = np.array([[0.0, 0], [3, 0], [3, 4]])
    assert np.allclose(follow_path(path, 2.0), [2, 0])
    assert np.allclose(follow_path(path, 3.0), [3, 0])
    assert np.allclose(follow_path(path, 5.5), [3, 2.5])
    assert np.allclose(follow_path(path, 100.0), [3, 4])  # past the end: stop at the end
    assert np.allclose(follow_path(np.array([[1.0, 1.0]]), 1.0), [1, 1])


def test_footprint_gaps_disc_and_rotated_box():
    disc = Track("d", "static", 0.5, [0.0], [[10.0, 0.0]])
    # A 4 m x 2 m box at (0, 0) turned by 90 degrees: it spans x in [-1, 1], y in [-2, 2].
    box = Track("b", "static", 0.1, [0.0], [[0.0, 0.0]], length=4.0, width=2.0, yaw=[np.pi / 2])
    s = Scenario("g", 0.1, 1.0, [5, 5], [6, 6], 1.0, 1.0, [-20, -20, 20, 20], [], [disc, box])
    g = footprint_gaps(s, 0.0, np.array([13.0, 4.0]), 1.0)
    assert g[0] == pytest.approx(5.0 - 0.5 - 1.0)
    assert g[1] == pytest.approx(np.hypot(12.0, 2.0) - 1.0)  # nearest point of the box: corner (1, 2)
    g = footprint_gaps(s, 0.0, np.array([0.0, 3.5]), 1.0)
    assert g[1] == pytest.approx(1.5 - 1.0)  # above the box's short side (y = 2)
    g = footprint_gaps(s, 0.0, np.array([0.5, 0.0]), 1.0)
    assert g[1] == pytest.approx(-0.5 - 1.0)  # centre inside the box, 0.5 m from its long side
    # a point of three coordinates was numpy's broadcast error, a radius of text its UFuncTypeError, a negative
    # radius was taken (the disc's gaps grown by it)
    for point, radius, words in (([1.0, 2.0, 3.0], 1.0, "point: must be a point"), ([1.0, 2.0], "1", "radius: must"),
                                 ([1.0, 2.0], -1.0, "radius: must be >= 0, got -1.0"),
                                 ([np.nan, 2.0], 1.0, "point: must be finite")):
        with pytest.raises(InvalidSceneError, match=words):
            footprint_gaps(s, 0.0, point, radius)


def test_empty_road_reaches_goal_at_the_known_time():
    log = simulate(road([]), "astar")
    # 28 m at 2 m/s in 0.2 m steps; within 0.5 m of the goal after 138 steps (0.4 m left).
    assert log.status == "reached"
    assert log.time_to_complete == pytest.approx(13.8)
    assert len(log.cycle_status) == 138 and set(log.cycle_status) == {"success"}
    assert np.allclose(log.ego[:, 1], 3.5) and np.allclose(np.diff(log.ego[:, 0]), 0.2)
    assert log.driven_length == pytest.approx(27.6)
    assert np.all(np.isinf(log.gap)) and not log.collision


@pytest.mark.parametrize("limit, status, cycles", [(13.8, "reached", 138), (13.85, "reached", 138),
                                                   (13.79, "timeout", 137), (13.7, "timeout", 137)])
def test_a_run_reaches_its_goal_within_the_time_limit_or_not_at_all(limit, status, cycles):
    # The empty road's goal is reached at 13.8 s: the last cycle must end within the limit (a limit of 13.79 s ran
    # a 138th cycle, to 13.8 s, and counted the goal reached after the limit).
    log = simulate(road([], time_limit=limit), "astar")
    assert log.status == status and len(log.cycle_status) == cycles
    assert log.time_to_complete <= limit if status == "reached" else math.isnan(log.time_to_complete)


@pytest.mark.parametrize("tolerance, cycles", [(0.6, 137), (0.4, 138), (0.2, 139), (0.0, 140)])
def test_a_goal_tolerance_met_exactly_ends_the_run(tolerance, cycles):
    # 28 m in 0.2 m steps: 28 - 0.2 * k m are left after k steps. The ego's position is a sum of rounded steps, so
    # after 138 steps 0.40000000000006963 m are left, not 0.4; the tolerance must still be met there.
    log = simulate(road([]), "astar", sim=SimConfig(goal_tolerance=tolerance))
    assert log.status == "reached" and len(log.cycle_status) == cycles
    assert log.time_to_complete == pytest.approx(cycles * 0.1)
    assert np.hypot(*(log.ego[-1] - [29, 3.5])) == pytest.approx(max(28 - 0.2 * cycles, 0.0), abs=1e-9)


def test_collision_is_recorded_and_the_run_goes_on():
    # A pedestrian runs up from behind at 3 m/s along the ego's line: the gap closes at 1 m/s from 1.2 m.
    chaser = Track("p0", "dynamic", 0.3, [0.0, 1.0], [[-1.5, 3.5], [1.5, 3.5]])
    log = simulate(road([chaser]), "astar")
    assert np.allclose(log.gap[:12], 1.2 - 0.1 * np.arange(12))
    assert np.all(log.gap[13:16] < 0)
    assert log.collided == ["p0"] and log.collision
    assert log.status == "reached"  # the collision did not end the run


def test_failed_cycles_stop_the_ego_and_timeout_is_reported():
    # A static wall of pedestrians closes the road: no plan, the ego stands still until the time limit.
    wall = [Track(f"w{i}", "static", 0.3, [0.0], [[15.0, 0.5 + i]]) for i in range(7)]
    log = simulate(road(wall, time_limit=1.0), "astar")
    assert log.status == "timeout" and math.isnan(log.time_to_complete)
    assert len(log.cycle_status) == 10 and not log.cycle_ok.any()
    assert np.allclose(log.ego, [1, 3.5])


def test_sim_config_is_validated():
    with pytest.raises(InvalidConfigError, match="goal_tolerance"):
        SimConfig(goal_tolerance=-1)
    with pytest.raises(InvalidConfigError, match="max_cycles"):
        SimConfig(max_cycles=0)
    for bad in (dict(goal_tolerance=True), dict(goal_tolerance="0.5"), dict(max_cycles="ten"),
                dict(max_cycles=math.nan), dict(max_cycles=2.5), dict(max_cycles=10**100)):
        with pytest.raises(InvalidConfigError, match="must be a"):  # was: accepted, or Python's ValueError
            SimConfig(**bad)
    # a bound of its own: 2**62 cycles ran on past any scenario's time limit, with memory growing every cycle
    for bad in (1_000_001, 2**62):
        with pytest.raises(InvalidConfigError, match="max_cycles=.* must be a whole number from 1 to 1000000"):
            SimConfig(max_cycles=bad)
    assert SimConfig(max_cycles=1_000_000).max_cycles == 1_000_000
    assert SimConfig(goal_tolerance=np.float32(0.25), max_cycles=np.int64(3)).max_cycles == 3
    assert len(simulate(road([]), "astar", sim=SimConfig(max_cycles=3)).cycle_status) == 3


def hand_log(name, method, reached_at, ok, collided=(), gap=(1.0,), latency=None, segments=None, step=0.0):
    k = len(ok)
    return RunLog(name, method, "reached" if reached_at is not None else "timeout",
                  math.nan if reached_at is None else reached_at, 0.1, np.arange(k + 1) * 0.1,
                  np.column_stack([np.arange(k + 1) * step, np.zeros(k + 1)]),
                  ["success" if o else "no_channel" for o in ok], np.array(ok, dtype=bool),
                  np.array(latency if latency is not None else [0.01] * k, dtype=float),
                  np.array(segments if segments is not None else [1] * k), np.full(k, 1.0),
                  np.array(gap, dtype=float), list(collided))


def test_metrics_on_hand_made_logs():
    logs = [
        hand_log("a", "m", 10.0, [True, True, False, True], gap=[2.0, -0.1], collided=["p1"],
                 latency=[0.1, 0.2, 0.3, 0.4], segments=[2, 4, 0, 3], step=0.5),
        hand_log("b", "m", 20.0, [True, False], gap=[0.5], latency=[0.5, 0.6], segments=[1, 0], step=2.0),
        hand_log("c", "m", None, [False, False, False, True], gap=[3.0], latency=[0.7, 0.8, 0.9, 1.0],
                 segments=[0, 0, 0, 5], step=9.0),
    ]
    assert completion_rate(logs) == pytest.approx(2 / 3)
    assert mean_time_to_complete(logs) == pytest.approx(15.0)  # completed runs only
    assert planning_success_rate(logs) == pytest.approx(5 / 10)  # over all cycles, not per run
    assert collision_rate(logs) == pytest.approx(1 / 3)
    p50, p99 = latency_percentiles(logs)
    assert p50 == pytest.approx(0.55) and p99 == pytest.approx(0.991)
    s = summarize(logs + [hand_log("a", "other", None, [False])])["m"]
    assert s["runs"] == 3 and s["cycles"] == 10
    assert s["min_gap_m"] == pytest.approx(-0.1)
    assert s["mean_min_gap_m"] == pytest.approx((-0.1 + 0.5 + 3.0) / 3)
    assert s["mean_segments_per_plan"] == pytest.approx((2 + 4 + 3 + 1 + 5) / 5)
    assert s["mean_driven_length_m"] == pytest.approx((4 * 0.5 + 2 * 2.0 + 4 * 9.0) / 3)  # every run
    assert s["mean_path_length_m"] == pytest.approx((4 * 0.5 + 2 * 2.0) / 2)  # the completed runs only


def test_metrics_read_a_generator_once_and_refuse_what_is_no_run_log():
    """A generator was used up by summarize's first pass over the methods: it reported 0 runs, every metric NaN."""

    logs = [hand_log("a", "m", 10.0, [True, False]), hand_log("b", "m", None, [True]),
            hand_log("a", "other", 5.0, [True])]
    assert summarize(iter(logs)) == summarize(logs)
    assert summarize(g for g in logs)["m"]["runs"] == 2 and summarize(iter(logs))["m"]["cycles"] == 3
    assert completion_rate(g for g in logs) == pytest.approx(2 / 3)
    assert planning_success_rate(iter(logs)) == pytest.approx(3 / 4)
    assert latency_percentiles(iter(logs)) == latency_percentiles(logs)
    for bad, words in ((logs[0], "sequence of RunLog, got RunLog"), (None, "got NoneType"), ({"a": 1}, "got dict"),
                       ([logs[0], 1], "RunLog objects, got int"), ("ab", "got str")):
        for f in (summarize, completion_rate, mean_time_to_complete, collision_rate, latency_percentiles):
            with pytest.raises(RecordError, match=words):
                f(bad)


def test_latency_percentiles_refuse_what_is_no_sequence_of_percentiles():
    """Each was numpy's ValueError or TypeError, or Python's, and only where there were timed cycles."""
    logs = [hand_log("a", "m", 10.0, [True, False])]
    assert latency_percentiles(logs, q=np.array([50.0])) == latency_percentiles(logs, q=[50])
    for runs in (logs, []):
        for q in ((200,), (math.nan,), ("50",), "50", None, 50, (True,)):
            with pytest.raises(InvalidConfigError, match="must be a sequence of percentiles, numbers from 0 to 100"):
                latency_percentiles(runs, q=q)


def test_metrics_of_no_runs_are_nan_and_nothing_completed():
    assert math.isnan(completion_rate([]))
    assert math.isnan(mean_time_to_complete([hand_log("a", "m", None, [False])]))


def test_run_log_record_round_trip_is_exact():
    log = simulate(road([Track("p0", "dynamic", 0.3, [0.0, 1.0], [[10.0, -3.0], [10.0, -2.3]])],
                        time_limit=2.0), "channel-sequence")
    import json

    back = RunLog.from_record(json.loads(json.dumps(log.to_record())))
    for k, v in vars(log).items():
        w = getattr(back, k)
        if isinstance(v, np.ndarray):
            assert np.array_equal(v, w) and v.dtype.kind == w.dtype.kind, k
        elif isinstance(v, float) and math.isnan(v):
            assert math.isnan(w)
        else:
            assert v == w, k


def test_run_record_of_a_cycle_whose_planner_raised_is_strict_json():
    """Such a cycle has a NaN latency and plan length, a timed-out run a NaN time to complete, a run without objects
    infinite gaps: the record holds them as strings (it once wrote a bare NaN latency), and reads back to them."""
    import json

    log = hand_log("a", "astar", None, [True, False], gap=[1.0, 0.5, math.inf], latency=[0.01, math.nan])
    log.plan_length[1] = math.nan
    back = RunLog.from_record(json.loads(json.dumps(log.to_record(), allow_nan=False)))
    assert back.latency[0] == 0.01 and math.isnan(back.latency[1]) and math.isnan(back.plan_length[1])
    assert math.isnan(back.time_to_complete) and back.gap[2] == math.inf
    # A record of the earlier form, with the bare NaN that Python's json reads, still reads.
    old = {**log.to_record(), "latency": [0.01, math.nan]}
    assert math.isnan(RunLog.from_record(json.loads(json.dumps(old))).latency[1])


def test_a_record_no_run_makes_is_refused_with_the_librarys_error():
    import json

    rec = hand_log("a", "astar", None, [True], gap=[1.0, 1.0]).to_record()
    with pytest.raises(TopochannelError, match="must be among"):
        RunLog.from_record(json.loads(json.dumps({**rec, "method": "dijkstra"})))
    with pytest.raises(TopochannelError, match="1 cycles, but gap of another length"):
        RunLog.from_record({**rec, "gap": [1.0]})
    # each was Python's KeyError, TypeError or ValueError, or (the last two) taken
    rest = {k: v for k, v in rec.items() if k != "method"}
    for bad, words in ((rest, "needs the field 'method'"), ([rec], "must be a dict, got list"),
                       ({**rec, "latency": ["abc"]}, "do not read as their types"),
                       ({**rec, "times": None}, "times must be lists of numbers"),
                       ({**rec, "ego": [0.0, 0.0, 1.0]}, "do not read as their types"),
                       ({**rec, "cycle_status": ["sucess"]}, "cycle status 'sucess' is none a plan has"),
                       ({**rec, "dt": -0.1}, "dt=-0.1 must be > 0 s"),
                       # these three were taken: text read as numbers, a NaN position, a number as the name
                       ({**rec, "ego": [[str(v) for v in p] for p in rec["ego"]]}, "ego must be numbers, got text"),
                       ({**rec, "times": [str(v) for v in rec["times"]]}, "times must be numbers, got text"),
                       ({**rec, "ego": [[math.nan, 0.0]] * len(rec["ego"])}, "ego positions must be finite"),
                       ({**rec, "scenario": 5}, "scenario must be a name")):
        with pytest.raises(RecordError, match=words):
            RunLog.from_record(bad)
    assert RunLog.from_record({**rec, "cycle_status": ["error"]}).cycle_status == ["error"]


def test_simulate_refuses_a_bad_method_or_configuration_before_its_loop():
    # Each was once every cycle's error, and the run a 'timeout' of 250 cycles (or Python's AttributeError).
    sc = synthetic_scenario(1)
    for kwargs, what in (({"method": "foo"}, "method='foo' is not valid"),
                         ({"method": np.array(["astar", "x"])}, "is not valid; choose one of"),
                         ({"config": {"alpha": 1}}, "config must be a PlannerConfig, got dict"),
                         ({"sim": {}}, "sim must be a SimConfig, got dict"),
                         ({"observer": 5}, "observer must be callable, got int")):  # was TypeError, after a cycle
        with pytest.raises(InvalidConfigError, match=re.escape(what)):
            simulate(sc, **{"method": "astar", **kwargs})
    with pytest.raises(InvalidConfigError, match=r"unknown SimConfig field\(s\) \['foo'\]; valid: \['goal_tol"):
        SimConfig(foo=1)


def test_footprint_gaps_refuses_what_is_no_scenario():
    """``footprint_gaps('x', ...)`` was Python's AttributeError."""
    for bad in ("x", None, synthetic_scenario(0).scene_at(0.0)):
        with pytest.raises(InvalidSceneError, match=f"scenario: must be a Scenario, got {type(bad).__name__}"):
            footprint_gaps(bad, 0.0, [0.0, 0.0], 1.0)
