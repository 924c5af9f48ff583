"""Objects that come and go: Track.present_from / present_until bound an object's presence in the scene."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from topochannel import InvalidSceneError
from topochannel.formats import ScenarioFormatError, load_scenario, save_scenario, scenario_to_dict
from topochannel.scenario import Scenario, Track
from topochannel.sim import SimConfig, footprint_gaps, simulate

ROAD = [np.array([[-2.0, 0], [32, 0], [32, 7], [-2, 7], [-2, 0]])]


def scenario(objects, boundaries=ROAD, time_limit=25.0):
    return Scenario("s", 0.1, time_limit, [1, 3.5], [29, 3.5], 2.0, 1.0, [-2, -5, 32, 12], boundaries, objects)


def test_present_objects_only_in_the_scene_by_hand():
    walker = Track("w", "dynamic", 0.3, [1.0, 3.0], [[2.0, 1.0], [6.0, 1.0]], present_from=1.0, present_until=3.0)
    car = Track("car", "dynamic", 0.1, [0.0, 1.0], [[10.0, 3.0], [10.0, 5.0]], length=4.0, width=2.0,
                yaw=[np.pi / 2, np.pi / 2], present_from=2.0)
    post = Track("p", "static", 0.4, [0.0], [[20.0, 2.0]])
    sc = scenario([walker, car, post])
    full = sc.scene_at(2.5)  # all three
    k = int((full.node_object == 1).sum())
    assert full.node_object[:k + 2].tolist() == [0] + [1] * k + [2]
    assert sc.present(0.5).tolist() == [False, False, True]
    early = sc.scene_at(0.5)  # the post and the virtual nodes only
    assert early.node_object[0] == 2 and (early.node_object[1:] == -1).all()
    assert early.scene.positions[0].tolist() == [20.0, 2.0] and early.scene.radii[0] == 0.4
    assert early.scene.n == full.scene.n - k - 1
    assert np.array_equal(early.scene.positions[1:], full.scene.positions[k + 2:])  # the same virtual nodes
    assert len(early.scene.walls) == len(full.scene.walls) - k  # the car's ring is gone, the road's stays
    # Both ends are included; just past the end the walker is gone.
    assert sc.present(1.0).tolist() == [True, False, True] and sc.present(3.0).tolist() == [True, True, True]
    assert sc.present(np.nextafter(3.0, 4.0)).tolist() == [False, True, True]
    mid = sc.scene_at(1.5)
    assert mid.node_object[:2].tolist() == [0, 2] and mid.scene.positions[0].tolist() == [3.0, 1.0]
    assert mid.scene.velocities[0].tolist() == [2.0, 0.0]
    # Collisions: an absent object is never hit, however near its extrapolated track passes.
    gaps = footprint_gaps(sc, 0.5, np.array([0.0, 1.0]), 1.0)  # the walker's track extrapolated back is at x = 0
    assert math.isinf(gaps[0]) and math.isinf(gaps[1]) and gaps[2] == pytest.approx(20.0 - 0.4 - 1.0, abs=0.1)
    assert footprint_gaps(sc, 1.0, np.array([2.0, 1.0]), 1.0)[0] == pytest.approx(-1.3)


@st.composite
def bounded_tracks(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    objects = []
    for k in range(draw(st.integers(0, 6))):
        n = draw(st.integers(1, 4))
        t = np.cumsum(rng.uniform(0.1, 3.0, n)) - 2.0
        size = dict(length=rng.uniform(0.5, 5), width=rng.uniform(0.5, 2.5)) if draw(st.booleans()) else {}
        lo, hi = np.sort(rng.uniform(-3, 8, 2))
        bounds = draw(st.sampled_from([{}, {"present_from": lo}, {"present_until": hi},
                                       {"present_from": lo, "present_until": hi}]))
        objects.append(Track(f"o{k}", draw(st.sampled_from(["static", "dynamic"])), rng.uniform(0, 1), t,
                             rng.uniform([-2, -5], [32, 12], (n, 2)), **size, **bounds))
    return objects


@settings(derandomize=True, max_examples=150, deadline=None)
@given(bounded_tracks(), st.lists(st.floats(-4, 10), min_size=1, max_size=4))
def test_a_scene_is_that_of_the_present_objects_alone(objects, times):
    # Oracle: a scenario made of only the objects present at t, which are always there.
    sc = scenario(objects)
    for t in times:
        present = [i for i, o in enumerate(objects) if o.present_from <= t <= o.present_until]
        assert np.flatnonzero(sc.present(t)).tolist() == present == [i for i, o in enumerate(objects) if o.present(t)]
        alone = scenario([Track(o.id, o.kind, o.radius, o.t, o.xy, o.length, o.width, o.yaw)
                          for o in (objects[i] for i in present)])
        a, b = sc.scene_at(t), alone.scene_at(t)
        for f in ("positions", "velocities", "radii", "kind_codes", "walls"):
            assert getattr(a.scene, f).tobytes() == getattr(b.scene, f).tobytes(), (f, t)
        mapped = np.where(b.node_object >= 0, np.asarray(present + [-1])[b.node_object], -1)
        assert a.node_object.tolist() == mapped.tolist()
        gaps = footprint_gaps(sc, t, np.array([5.0, 3.0]), 1.0)
        assert np.isinf(np.delete(gaps, present)).all()
        assert gaps[present].tobytes() == footprint_gaps(alone, t, np.array([5.0, 3.0]), 1.0).tobytes()


def test_a_track_and_its_scenario_read_a_time_alike():
    from fractions import Fraction

    third = Track("w", "dynamic", 0.3, [0.0], [[1.0, 1.0]], present_until=1 / 3)
    sc = scenario([third])
    for t in (Fraction(1, 3), np.float32(1 / 3), np.longdouble(1) / 3, 1 / 3, np.nextafter(1 / 3, 1)):
        assert third.present(t) == bool(sc.present(t)[0]), t
    assert third.present(Fraction(1, 3)) and not third.present(np.nextafter(1 / 3, 1))
    for bad in (math.nan, "0", None):
        with pytest.raises(InvalidSceneError, match="time"):
            third.present(bad)
        with pytest.raises(InvalidSceneError, match="time"):
            sc.present(bad)


def test_an_object_gone_is_not_avoided_and_not_hit():
    # A post on the road's centre line at x = 15, gone after 2 s (the ego, at 2 m/s from x = 1, is then at x = 5).
    def run(**bounds):
        post = Track("post", "static", 0.5, [0.0], [[15.0, 3.5]], **bounds)
        return simulate(scenario([post]), "astar")

    gone, there = run(present_until=2.0), run()
    assert gone.status == there.status == "reached"
    # Once it is gone the ego heads straight for the goal, across where it stood: every later position lies on
    # the line from the first of them to the goal.
    after = gone.ego[gone.times > 2.0 + 1e-9]
    d = np.array([29.0, 3.5]) - after[0]
    cross = d[0] * (after[:, 1] - after[0, 1]) - d[1] * (after[:, 0] - after[0, 0])
    assert np.abs(cross).max() < 1e-9 and after[0, 0] < 15.0 and not gone.collided
    assert np.abs(there.ego[np.abs(there.ego[:, 0] - 15.0) < 0.5, 1] - 3.5).min() > 1.5 - 1e-9  # around it
    assert np.isinf(gone.gap[gone.times > 2.0]).all()
    # One that comes: a pedestrian stepping out at 3 s onto the spot the ego is about to reach.
    ped = Track("ped", "dynamic", 0.3, [3.0, 4.0], [[8.0, 3.5], [8.0, 3.6]], present_from=3.0)
    log = simulate(scenario([ped]), "astar")
    before = log.times < 3.0
    assert np.isinf(log.gap[before]).all() and np.isfinite(log.gap[~before]).all()
    # At 3 s the ego (x = 7) meets it 1 m off, its radius 1 m and the pedestrian's 0.3: a collision, as it comes.
    assert log.gap[log.times == 3.0][0] == pytest.approx(-0.3) and log.collided == ["ped"]


@pytest.mark.parametrize("until, cycles", [(0.3, 3), (0.6, 6), (0.7, 7), (0.5, 6)])
def test_a_cycle_plans_among_the_objects_its_check_counted(until, cycles):
    # 3 * 0.1 is 0.30000000000000004, past a bound of 0.3 (and 6 * 0.1, 7 * 0.1 past 0.6, 0.7; 5 * 0.1 is 0.5):
    # the cycle that plans then does not see the post, so the check that ends the cycle before must not count it.
    sc = scenario([Track("post", "static", 0.3, [0.0], [[6.0, 3.5]], present_until=until)])
    seen = []
    log = simulate(sc, "astar", observer=lambda k, t, ego, p: seen.append(bool(sc.present(t)[0])))
    assert len(seen) == len(log.gap) - 1
    assert [bool(np.isfinite(g)) for g in log.gap[:len(seen)]] == seen  # gap k: at the time cycle k plans
    assert seen == [True] * cycles + [False] * (len(seen) - cycles)


def test_warm_start_only_over_the_same_objects_and_the_same_runs_either_way():
    rng = np.random.default_rng(5)
    peds = []
    for k in range(12):
        x0, y0 = rng.uniform(3, 27), rng.uniform(-1, 8)
        t0 = rng.uniform(-2, 10)
        v = rng.uniform(-1, 1, 2)
        peds.append(Track(f"p{k}", "dynamic", 0.3, [t0, t0 + 4.0], [[x0, y0], [x0 + 4 * v[0], y0 + 4 * v[1]]],
                          present_from=t0, present_until=t0 + 4.0))
    # One leaves as another comes, between 0.9 s and 1 s: the same node count, so the rows are of other objects
    # with nothing else to tell.
    peds += [Track("gone", "dynamic", 0.3, [0.0, 1.0], [[10.0, 2.0], [10.0, 2.5]], present_until=0.95),
             Track("come", "dynamic", 0.3, [0.0, 1.0], [[20.0, 5.0], [20.0, 4.5]], present_from=0.95)]
    sc = scenario(peds)
    seen = []

    def observe(k, t, ego, p):
        seen.append((np.flatnonzero(sc.present(t)).tolist(), None if p is None else p.carried))

    warm = simulate(sc, "channel-sequence", observer=observe)
    cold = simulate(sc, "channel-sequence", sim=SimConfig(warm_start=False))
    assert warm.status == cold.status and np.array_equal(warm.ego, cold.ego)
    assert warm.cycle_status == cold.cycle_status and warm.collided == cold.collided
    changed = [k for k in range(1, len(seen)) if seen[k][0] != seen[k - 1][0]]
    assert changed and all(seen[k][1] is False for k in changed)  # a new set of objects: meshes anew
    assert any(seen[k][1] for k in range(1, len(seen)) if k not in changed)  # otherwise carried
    assert 10 in changed and len(seen[10][0]) == len(seen[9][0])  # the swap


def test_nobody_present_and_no_boundaries_is_a_cycle_error_and_the_run_goes_on():
    ped = Track("ped", "dynamic", 0.3, [0.0, 1.0], [[20.0, 10.0], [20.0, 11.0]], present_from=0.5)
    sc = scenario([ped], boundaries=[], time_limit=3.0)
    with pytest.raises(InvalidSceneError, match="at least 1 node"):
        sc.scene_at(0.2)
    log = simulate(sc, "astar")
    assert log.cycle_status[:5] == ["error"] * 5 and set(log.cycle_status[5:]) == {"success"}
    assert np.allclose(log.ego[:6], [1.0, 3.5]) and log.ego[-1, 0] > 1.0 and "t=0.000 s" in log.errors[0]


@pytest.mark.parametrize("bounds, where", [
    ({"present_from": math.nan}, r"present_from: must be a number of seconds"),
    ({"present_until": True}, r"present_until: must be a number of seconds"),
    ({"present_from": "0"}, r"present_from: must be a number of seconds"),
    ({"present_from": 10**400}, r"present_from: must be a number of seconds"),
    ({"present_from": 2.0, "present_until": 1.0}, r"present_from: 2\.0 s is after present_until, 1\.0 s"),
    ({"present_from": math.inf}, r"present_from: inf leaves the object never present"),
    ({"present_until": -math.inf}, r"present_until: -inf leaves the object never present"),
])
def test_bad_presence_bounds_are_refused(bounds, where):
    with pytest.raises(InvalidSceneError, match=r"objects\['w'\]\." + where):
        Track("w", "dynamic", 0.3, [0.0], [[1.0, 1.0]], **bounds)


def test_presence_bounds_in_a_scenario_file(tmp_path):
    objects = [Track("a", "dynamic", 0.3, [0.0, 1.0], [[5.0, 1.0], [6.0, 1.0]], present_from=0.0, present_until=1.0),
               Track("b", "dynamic", 0.3, [0.0, 1.0], [[5.0, 5.0], [6.0, 5.0]], present_until=4.5),
               Track("c", "static", 0.3, [0.0], [[9.0, 5.0]])]
    sc = scenario(objects)
    d = scenario_to_dict(sc)
    assert [sorted(k for k in o if k.startswith("present")) for o in d["objects"]] == [
        ["present_from", "present_until"], ["present_until"], []]  # unbounded ends are left out
    back = load_scenario(save_scenario(sc, tmp_path / "s.json"))
    assert scenario_to_dict(back) == d
    assert [(o.present_from, o.present_until) for o in back.objects] == [(0.0, 1.0), (-math.inf, 4.5),
                                                                         (-math.inf, math.inf)]
    d["objects"][0]["present_until"] = -1.0
    (tmp_path / "bad.json").write_text(json.dumps(d))
    with pytest.raises(ScenarioFormatError, match=r"bad\.json: objects\[0\]\.present_from: 0\.0 s is after"):
        load_scenario(tmp_path / "bad.json")
    d["objects"][0]["present_until"] = "later"
    with pytest.raises(ScenarioFormatError, match=r"objects\[0\]\.present_until: must be a finite number"):
        load_scenario(save_json(tmp_path / "bad.json", d))


def save_json(path, d):
    path.write_text(json.dumps(d))
    return path


def test_a_pickled_scenario_keeps_its_bounds_and_not_its_layouts():
    import pickle

    sc = scenario([Track("a", "dynamic", 0.3, [0.0, 1.0], [[5.0, 1.0], [6.0, 1.0]], present_from=0.5),
                   Track("b", "static", 0.3, [0.0], [[9.0, 5.0]], present_until=2.0)])
    views = [sc.scene_at(t) for t in (0.0, 1.0, 3.0)]
    assert len(sc._layouts) == 2  # {b} and {a}; at 1 s both are there, the whole layout
    copy = pickle.loads(pickle.dumps(sc))
    assert "_layouts" not in copy.__dict__
    for t, v in zip((0.0, 1.0, 3.0), views):
        w = copy.scene_at(t)
        assert w.node_object.tolist() == v.node_object.tolist()
        assert w.scene.positions.tobytes() == v.scene.positions.tobytes()
    assert [v.node_object[0] for v in views] == [1, 0, 0]
