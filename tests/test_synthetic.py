"""The synthetic road scenarios: seeded, inside the documented spawn region, and the built-in scene at t = 0."""

import re

import numpy as np
import pytest

from topochannel import InvalidConfigError
from topochannel.examples import district_scene, road_scene
from topochannel.synthetic import SyntheticConfig, parse_seeds, synthetic_scenario, synthetic_scenarios


def test_same_seed_same_scenario_other_seed_other_scenario():
    a, b, c = synthetic_scenario(5), synthetic_scenario(5), synthetic_scenario(6)
    assert a.name == "synthetic-5" and a.meta["seed"] == 5
    assert [o.id for o in a.objects] == [o.id for o in b.objects]
    assert all(np.array_equal(o.xy, p.xy) for o, p in zip(a.objects, b.objects))
    assert len(a.objects) != len(c.objects) or any(not np.array_equal(o.xy, p.xy) for o, p in zip(a.objects, c.objects))


@pytest.mark.parametrize("seed", range(0, 200, 13))
def test_pedestrians_follow_the_documented_layout(seed):
    c = SyntheticConfig()
    s = synthetic_scenario(seed)
    assert c.min_pedestrians <= len(s.objects) <= c.max_pedestrians
    pos, vel, _ = s.object_states(0.0)
    assert np.all((pos[:, 0] >= 5.0) & (pos[:, 0] <= c.length - 2.0))
    assert np.all((pos[:, 1] >= -4.0) & (pos[:, 1] <= c.width + 4.0))
    assert np.allclose(vel[:, 0], 0.0)  # perpendicular to the road
    speed = np.abs(vel[:, 1])
    assert np.all((speed >= 0.25 - 1e-12) & (speed <= 1.0 + 1e-12))
    # Straight lines at constant speed: the position at 10 s is 10 s of that velocity on.
    pos10, vel10, _ = s.object_states(10.0)
    assert np.allclose(pos10, pos + 10.0 * vel) and np.allclose(vel10, vel)
    assert s.speed == 2.0 and s.radius == 1.0 and s.time_limit == 25.0 and s.dt == 0.1
    assert np.allclose(s.start, [1.0, 3.5]) and np.allclose(s.goal, [29.0, 3.5])


def test_pedestrian_counts_cover_the_range():
    counts = {len(synthetic_scenario(i).objects) for i in range(200)}
    assert counts == set(range(10, 21))


def test_road_scene_is_the_scenario_at_time_zero():
    scene, ego, goal = road_scene(7)
    view = synthetic_scenario(7).scene_at(0.0)
    assert np.array_equal(scene.positions, view.scene.positions)
    assert np.array_equal(scene.walls, view.scene.walls)
    n = len(synthetic_scenario(7).objects)
    assert np.all(scene.kind_codes[:n] == view.scene.kind_codes[0]) and scene.n > n
    assert np.allclose(ego.position, [1, 3.5]) and np.allclose(goal, [29, 3.5])
    assert road_scene(7, n_pedestrians=0)[0].n == scene.n - n


@pytest.mark.parametrize("seed", [-1, 1.5, "3", True, None])
def test_a_synthetic_seed_is_a_whole_number_of_at_least_0(seed):
    with pytest.raises(InvalidConfigError, match=f"synthetic seed must be a whole number >= 0, got {seed!r}"):
        synthetic_scenario(seed)


def test_parse_seeds():
    assert parse_seeds("0-3") == [0, 1, 2, 3]
    assert parse_seeds("7") == [7]
    assert parse_seeds("3,10-11, 5") == [3, 10, 11, 5]
    for bad in ("a", "5-2", "1,1", "-3", "1-", ""):
        with pytest.raises(InvalidConfigError, match="seeds"):
            parse_seeds(bad)
    assert len(parse_seeds("0-999999")) == 1_000_000
    for many in ("0-99999999999", "0-999998,5000000-5000001"):  # a list of 1e11 seeds ran out of memory
        with pytest.raises(InvalidConfigError, match=f"seeds: '{many}' names more than 1000000 seeds"):
            parse_seeds(many)


@pytest.mark.parametrize("make, what", [
    (lambda: SyntheticConfig(width=-1.0), "width=-1.0 must be > 0"),
    (lambda: SyntheticConfig(length=0.0), "length=0.0 must be > 0"),
    (lambda: SyntheticConfig(dt=float("nan")), "dt=nan must be a finite number"),
    (lambda: SyntheticConfig(padding=-0.1), "padding=-0.1 must be >= 0"),
    (lambda: SyntheticConfig(min_pedestrians=2.5), "min_pedestrians=2.5 must be a whole number"),
    (lambda: SyntheticConfig(min_pedestrians=5, max_pedestrians=4), "max_pedestrians=4 must be at least min_pe"),
    (lambda: SyntheticConfig(max_speed=0.1), "max_speed=0.1 must be at least min_speed=0.25"),
    (lambda: SyntheticConfig(spawn_x_start=40.0), "spawn_x_start=40.0 must be at most length - spawn_x_end_"),
    (lambda: road_scene(0, width=-1.0), "width=-1.0 must be > 0"),  # once a scenario of a road turned inside out
    (lambda: road_scene(0, n_pedestrians=-2), "n_pedestrians must be a whole number from 0 to 100000, got -2"),
    # more objects than a scenario holds: 10**7 ran for minutes and ran out of memory
    (lambda: synthetic_scenario(1, n_pedestrians=100_001), "n_pedestrians must be a whole number from 0 to 100000"),
    (lambda: SyntheticConfig(max_pedestrians=10**6), "max_pedestrians=1000000 must be a whole number at most 1000"),
    (lambda: district_scene(10**9, 1), "n_nodes must be a whole number from 0 to 200000, got 1000000000"),  # 30 GB
    (lambda: district_scene(1000.5, 1), "n_nodes must be a whole number from 0 to 200000, got 1000.5"),
    (lambda: synthetic_scenarios([1.7]), "seed must be a whole number >= 0, got 1.7"),  # once truncated to seed 1
    # Python's TypeError; text was read seed by character
    (lambda: synthetic_scenarios(None), "seeds must be an iterable of seeds, whole numbers >= 0, got NoneType"),
    (lambda: synthetic_scenarios(5), "seeds must be an iterable of seeds, whole numbers >= 0, got int"),
    (lambda: synthetic_scenarios("0-3"), "got str: parse_seeds reads text like '0-199'"),
    (lambda: parse_seeds(5), "seeds: parse_seeds reads text like '0-199' or '3,5', got int"),  # once read as "5"
    (lambda: parse_seeds(None), "seeds: parse_seeds reads text like '0-199' or '3,5', got NoneType"),
    (lambda: synthetic_scenario(1, config={"width": 3.0}), "config must be a SyntheticConfig, got dict"),
])
def test_a_synthetic_configuration_that_makes_no_road_is_refused_by_name(make, what):
    with pytest.raises(InvalidConfigError, match=re.escape(what)):
        make()


def test_the_edges_of_a_synthetic_configuration_still_make_scenarios():
    c = SyntheticConfig(min_pedestrians=0, max_pedestrians=0, min_speed=0.0, max_speed=0.0, spawn_y_margin=0.0,
                        spawn_x_start=28.0)
    s = synthetic_scenario(3, config=c)
    assert len(s.objects) == 0 and s.name == "synthetic-3"
    assert [len(x.objects) for x in synthetic_scenarios(np.arange(2))] == [len(synthetic_scenario(i).objects)
                                                                           for i in range(2)]
