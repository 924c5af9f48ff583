"""Bad input raises the library's own errors, naming the field (and the index where one element is wrong)."""

import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import topochannel as tc
from topochannel.boundary import add_boundaries
from topochannel.config import METHODS

POS = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]
VEL = [[0.0, 0.0], [0.5, 0.0], [0.0, 0.0]]
RAD = [0.1, 0.2, 0.3]
KINDS = ["static", "dynamic", "virtual"]


def _scene(**over):
    args = dict(positions=POS, velocities=VEL, radii=RAD, kinds=KINDS)
    kw = {k: over.pop(k) for k in ("area", "walls", "motion") if k in over}
    args.update(over)
    return tc.Scene(args["positions"], args["velocities"], args["radii"], args["kinds"], **kw)


class _Unhashed:
    """Not a kind name, and its hash fails with an error of its own."""

    def __hash__(self):
        raise ValueError("no hash")


def _with(arr, i, j, v):
    out = np.array(arr, dtype=float)
    out[i, j] = v
    return out


def test_valid_scene_is_read_only_and_complete():
    s = _scene()
    assert s.n == 3 and s.kinds == tuple(KINDS)
    with pytest.raises(ValueError):
        s.positions[0, 0] = 5.0


def test_the_scene_copies_the_callers_arrays_and_leaves_them_writable():
    given = dict(positions=np.array(POS), velocities=np.array(VEL), radii=np.array(RAD),
                 area=np.array([-1.0, -1, 2, 2]), walls=np.array([[0, 2]], dtype=np.intp))
    s = _scene(**given)
    for name, arr in given.items():
        assert arr.flags.writeable, name
        arr[...] = 7  # the caller goes on with its arrays (the next cycle's positions, say)
    assert np.array_equal(s.positions, POS) and np.array_equal(s.velocities, VEL) and np.array_equal(s.radii, RAD)
    assert s.area.tolist() == [-1, -1, 2, 2] and s.walls.tolist() == [[0, 2]]


def test_plans_read_the_motion_models_velocities_as_the_scene_checked_them():
    scene, ego, goal = _road()
    motion = tc.LinearMotion(np.array(scene.positions), np.array(scene.velocities))
    moved = tc.Scene(scene.positions, scene.velocities, scene.radii, scene.kind_codes, area=scene.area,
                     walls=scene.walls, motion=motion)
    before = {m: tc.plan(moved, ego, goal, method=m) for m in METHODS}
    motion.velocities[np.flatnonzero(scene.kind_codes == 1)[0]] = math.nan  # changed after the scene was made
    assert np.all(np.isfinite(moved.linear_velocities))
    for m in METHODS:
        after = tc.plan(moved, ego, goal, method=m)
        assert after.status is before[m].status and np.array_equal(after.path, before[m].path), m


@pytest.mark.parametrize("over, field, index", [
    (dict(positions=_with(POS, 1, 0, math.nan)), "positions", 1),
    (dict(positions=_with(POS, 2, 1, math.inf)), "positions", 2),
    (dict(velocities=_with(VEL, 1, 1, -math.inf)), "velocities", 1),
    (dict(velocities=_with(VEL, 1, 0, math.nan)), "velocities", 1),
    (dict(radii=[0.1, math.nan, 0.3]), "radii", 1),
    (dict(radii=[0.1, 0.2, math.inf]), "radii", 2),
    (dict(radii=[0.1, 0.2, -0.01]), "radii", 2),
    (dict(kinds=["static", "dynamic", "car"]), "kinds", 2),
    (dict(kinds=["static", ["dynamic"], "virtual"]), "kinds", 1),  # not a name (unhashable)
    (dict(kinds=[None, "dynamic", "virtual"]), "kinds", 0),
    (dict(kinds=["static", "dynamic", b"virtual"]), "kinds", 2),  # bytes, not str
    (dict(kinds=["static", "car", "bike"]), "kinds", 1),  # the first of two
    (dict(kinds=["static", "dynamic", np.str_("lorry")]), "kinds", 2),
    (dict(kinds=["static", _Unhashed(), "virtual"]), "kinds", 1),  # read by equality, as every name not a str
    (dict(kinds=np.array([0, 3, 2])), "kinds", 1),  # codes: an index into scene.KINDS
    (dict(kinds=np.array([0, 1, -1], dtype=np.int64)), "kinds", 2),
    (dict(kinds=np.array([0, 0, 2], dtype=np.uint8)), "velocities", 1),  # node 1 a moving static node, by code
    (dict(velocities=_with(VEL, 0, 0, 0.1)), "velocities", 0),  # a moving static node
    (dict(velocities=_with(VEL, 2, 1, -0.2)), "velocities", 2),  # a moving virtual node
    (dict(positions=[[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]), "positions", 2),  # duplicate of node 0
    (dict(walls=[[0, 3]]), "walls", 0),
    (dict(walls=[[0, 1], [2, 2]]), "walls", 1),
    (dict(walls=[[0, 1], [-1, 2]]), "walls", 1),
    # A motion model's velocities are what the planner predicts with: held to the same rules.
    (dict(motion=tc.LinearMotion(POS, _with(VEL, 1, 0, math.nan))), "motion.linear_velocities", 1),
    (dict(motion=tc.LinearMotion(POS, _with(VEL, 0, 0, 0.1))), "motion.linear_velocities", 0),
])
def test_bad_element_names_field_and_index(over, field, index):
    with pytest.raises(tc.InvalidSceneError) as info:
        _scene(**over)
    err = info.value
    assert isinstance(err, ValueError) and isinstance(err, tc.TopochannelError)
    assert err.field == field and err.index == index
    assert str(err).startswith(f"{field}[{index}]")


@settings(derandomize=True, max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.integers(-2, 2), st.integers(-2, 2), st.booleans()), min_size=1, max_size=30))
def test_of_duplicate_positions_the_first_in_x_y_order_is_named(cells):
    # A small grid: many nodes share an x (and -0.0 and 0.0 are one position). Of the positions held twice or more,
    # the lowest in (x, y) order is named, by its two lowest node indices.
    pos = np.array([[-0.0 if x == 0 and neg else 0.5 * x, 0.25 * y] for x, y, neg in cells])
    n = len(pos)
    held = {}
    for i, p in enumerate(pos.tolist()):
        held.setdefault((p[0] + 0.0, p[1] + 0.0), []).append(i)
    twice = sorted(k for k, ids in held.items() if len(ids) > 1)
    args = (pos, np.zeros((n, 2)), np.zeros(n), ["static"] * n)
    if not twice:
        assert tc.Scene(*args).n == n
        return
    a, b = held[twice[0]][:2]
    with pytest.raises(tc.InvalidSceneError) as info:
        tc.Scene(*args)
    assert info.value.field == "positions" and info.value.index == b
    assert f"duplicates the position of node {a}:" in str(info.value)


@pytest.mark.parametrize("over, field", [
    (dict(positions=[[0.0, 0.0], [1.0, 0.0]]), "velocities"),  # 2 positions, 3 velocities
    (dict(positions=[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]), "positions"),
    (dict(velocities=[[0.0, 0.0], [0.0, 0.0]]), "velocities"),
    (dict(radii=[0.1, 0.2]), "radii"),
    (dict(radii=[[0.1, 0.2, 0.3]]), "radii"),
    (dict(kinds=["static", "dynamic"]), "kinds"),
    (dict(kinds="static"), "kinds"),
    (dict(positions=np.empty((0, 2)), velocities=np.empty((0, 2)), radii=[], kinds=[]), "positions"),
    (dict(positions=[], velocities=[], radii=[], kinds=[]), "positions"),
    (dict(positions=[["a", "b"], [1, 0], [0, 1]]), "positions"),
    (dict(walls=[[0.0, 1.0]]), "walls"),
    (dict(walls=[0, 1]), "walls"),
    (dict(area=[0, 0, 1]), "area"),
    (dict(area=[0, 0, -1, 1]), "area"),
    (dict(area=[0, 0, math.nan, 1]), "area"),
    (dict(motion=tc.LinearMotion(POS, [[0.0, 0.0], [0.0, 0.0]])), "motion.linear_velocities"),
    (dict(motion="linear"), "motion"),
    (dict(kinds=None), "kinds"),
    (dict(kinds=3), "kinds"),
    (dict(walls=[[0, 1], [2]]), "walls"),  # ragged
    (dict(positions=[[10**400, 0.0], [1.0, 0.0], [0.0, 1.0]]), "positions"),  # too large for a float
    (dict(velocities=[[0.0, 0.0], [10**400, 0.0], [0.0, 0.0]]), "velocities"),
    (dict(radii=[10**400, 0.2, 0.3]), "radii"),
    (dict(area=[0, 0, 10**400, 1]), "area"),
    (dict(positions=np.array(POS) + 1j), "positions"),  # complex: its imaginary part would be dropped
    (dict(radii=np.array(RAD, dtype=complex)), "radii"),
    (dict(area=np.array([-1, -1, 2, 2], dtype=np.complex64)), "area"),
    # numbers written as text: numpy read "0.5" as 0.5, and the scene took them
    (dict(positions=[["0", "0"], ["1", "0"], ["0", "1"]]), "positions"),
    (dict(radii=np.array(["0.1", "0.2", "0.3"])), "radii"),
    (dict(velocities=[[0.0, 0.0], [b"0.5", 0.0], [0.0, 0.0]]), "velocities"),
    # text in an object array: numpy read it as numbers too
    (dict(positions=np.array([["0", "0"], ["1", "0"], ["0", "1"]], dtype=object)), "positions"),
    (dict(radii=np.array([0.1, "0.2", 0.3], dtype=object)), "radii"),
    (dict(area=np.array([-1, -1, b"2", 2], dtype=object)), "area"),
    # bools: numpy read True as 1.0, also mixed into a list of floats, which numpy makes a float array
    (dict(radii=[True, True, True]), "radii"),
    (dict(radii=np.ones(3, dtype=bool)), "radii"),
    (dict(area=[False, False, True, True]), "area"),
    (dict(positions=[[0.0, 0.0], [True, 0.0], [0.0, 1.0]]), "positions"),
    (dict(velocities=np.array([[0.0, 0.0], [np.True_, 0.0], [0.0, 0.0]], dtype=object)), "velocities"),
])
def test_bad_shape_or_value_names_field(over, field):
    with pytest.raises(tc.InvalidSceneError) as info:
        _scene(**over)
    assert info.value.field == field
    assert field in str(info.value)


@pytest.mark.parametrize("args, field", [
    (([0.0, math.nan], 1.0, 0.5), "ego.position"),
    (([0.0, 0.0, 0.0], 1.0, 0.5), "ego.position"),
    (([0.0, 0.0], 0.0, 0.5), "ego.speed"),
    (([0.0, 0.0], -1.0, 0.5), "ego.speed"),
    (([0.0, 0.0], math.inf, 0.5), "ego.speed"),
    (([0.0, 0.0], "fast", 0.5), "ego.speed"),
    (([0.0, 0.0], 1.0, -0.5), "ego.radius"),
    (([0.0, 0.0], 10**400, 0.5), "ego.speed"),
    (([10**400, 0.0], 1.0, 0.5), "ego.position"),
    ((np.array([0.0, 0.0]) + 1j, 1.0, 0.5), "ego.position"),
    (([0.0, 0.0], np.complex128(1.0), 0.5), "ego.speed"),
    (([0.0, 0.0], np.array([1.0]), 0.5), "ego.speed"),
    (([0.0, 0.0], "2.0", 0.5), "ego.speed"),  # float() read it as 2.0
    (([0.0, 0.0], 1.0, np.str_("0.5")), "ego.radius"),
    ((["0", "0"], 1.0, 0.5), "ego.position"),
    (([0.0, 0.0], True, 0.5), "ego.speed"),  # read as 1 m/s
    (([0.0, 0.0], 1.0, np.False_), "ego.radius"),
    (([True, 2], 1.0, 0.5), "ego.position"),
])
def test_bad_ego(args, field):
    with pytest.raises(tc.InvalidSceneError) as info:
        tc.Ego(*args)
    assert info.value.field == field
    # The same values set on an ego that exists are refused at the update, and it keeps its values.
    ego = tc.Ego([1.0, 2.0], 3.0, 0.5)
    name = field.split(".")[1]
    with pytest.raises(tc.InvalidSceneError) as info:
        setattr(ego, name, args[("position", "speed", "radius").index(name)])
    assert info.value.field == field
    assert ego.position.tolist() == [1.0, 2.0] and (ego.speed, ego.radius) == (3.0, 0.5)


def test_an_ego_keeps_a_copy_of_its_position_and_no_new_fields():
    where = np.array([1.0, 2.0])
    ego = tc.Ego(where, 3.0, 0.5)
    where[0] = math.nan
    assert ego.position.tolist() == [1.0, 2.0]
    with pytest.raises(ValueError, match="read-only"):
        ego.position[0] = math.nan
    ego.speed = 0.5  # a valid update from odometry
    assert ego.speed == 0.5
    with pytest.raises(AttributeError):
        ego.sped = 1.0  # a misspelt field would otherwise be set and ignored


def _road():
    from topochannel.examples import road_scene
    return road_scene(1)


def test_a_default_area_past_the_floats_is_refused_without_a_warning():
    """Nodes at +-1e308 m grew a bounding box of inf m, taken as the area with numpy's overflow warning."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(tc.InvalidSceneError, match="area: the default, .* is past the floats"):
            _scene(positions=[[1e308, 0.0], [1.0, 1.0], [-1e308, 0.0]], area=None)
        assert _scene(positions=[[1e300, 0.0], [1.0, 1.0], [-1e300, 0.0]], area=None).area[2] == pytest.approx(1.1e300)


@pytest.mark.parametrize("which", ["start", "goal"])
def test_start_or_goal_outside_area(which):
    scene, ego, goal = _road()
    outside = [scene.area[2] + 1.0, 0.0]
    if which == "start":
        ego, field = tc.Ego(outside, 2.0, 1.0), "ego.position"
    else:
        goal, field = outside, "goal"
    with pytest.raises(tc.InvalidSceneError) as info:
        tc.plan(scene, ego, goal)
    assert info.value.field == field and "outside the working area" in str(info.value)


def test_non_finite_goal():
    scene, ego, goal = _road()
    with pytest.raises(tc.InvalidSceneError, match="goal"):
        tc.plan(scene, ego, [math.nan, 1.0])


@pytest.mark.parametrize("kwargs, word", [
    (dict(padding=-0.1), "padding"),
    (dict(alpha=math.nan), "alpha"),
    (dict(beta=-1.0), "beta"),
    (dict(hops=1.5), "hops"),
    (dict(hops=-1), "hops"),
    (dict(hops=True), "hops"),
    (dict(event_resolution=0.0), "event_resolution"),
    (dict(horizon=-5.0), "horizon"),
    (dict(max_segments=0), "max_segments"),
    (dict(max_expansions=0), "max_expansions"),
    (dict(corner_margin=0.0), "corner_margin"),
    (dict(min_event_gap=math.inf), "min_event_gap"),
    (dict(time_budget=-0.05), "time_budget"),
    (dict(time_budget=math.nan), "time_budget"),
    (dict(time_budget=math.inf), "time_budget"),
    (dict(event_mode="fast"), "exact"),
    (dict(mesh_backend="cgal"), "'scipy', 'incremental', 'triangle'"),
    (dict(horizon=10**400), "horizon=1000.* must be a finite number"),  # too large for a float
    (dict(max_expansions=10**100), "max_expansions=1000.* must be at most 2\\*\\*62"),
    (dict(max_segments=np.bool_(True)), "max_segments"),
    (dict(padding="0.2"), "padding='0.2' must be a finite number"),
    (dict(event_mode="sampled", event_resolution=1e-4), "event_resolution=0.0001 s with horizon=30.0 s .* 100000"),
    (dict(event_mode="sampled", event_resolution=1e-19), "event_resolution=1e-19"),
    (dict(event_mode="sampled", horizon=1e6), "horizon=1000000.0 s"),
])
def test_bad_config_values(kwargs, word):
    with pytest.raises(tc.InvalidConfigError, match=word):
        tc.PlannerConfig(**kwargs)


def test_contains_takes_two_real_numbers():
    """Each was Python's ValueError or TypeError (numpy's UFuncTypeError for text); a complex point was compared by
    its real part."""
    scene = _scene(area=[0, 0, 2, 2])
    assert scene.contains([1, 1]) and scene.contains(np.array([2.0, 0.0])) and not scene.contains([3, 1])
    assert not scene.contains([math.nan, 1.0])  # a NaN coordinate lies in no area
    for bad in ([1, 2, 3], "ab", None, ["1", "1"], [1 + 2j, 0.0], 5):
        with pytest.raises(tc.InvalidSceneError, match="point: must be two real numbers"):
            scene.contains(bad)


def test_max_due_takes_a_count_of_nodes():
    """``max_due("a")`` was Python's TypeError, and ``max_due(-5)`` a bound of -2 certificates."""
    cfg = tc.PlannerConfig(mesh_updates="auto")
    assert cfg.max_due(1001) == 500 and cfg.max_due(np.int64(0)) == 0  # 0.5 a node for the default backend, down
    for bad in ("a", -5, 2.5, True, math.nan):
        with pytest.raises(tc.InvalidConfigError, match=r"n_nodes=.* must be a whole number >= 0"):
            cfg.max_due(bad)


def test_numpy_numbers_are_config_values_and_become_python_numbers():
    cfg = tc.PlannerConfig(max_segments=np.int64(4), padding=np.float32(0.5), hops=2.0, horizon=20)
    assert (cfg.max_segments, cfg.padding, cfg.hops, cfg.horizon) == (4, 0.5, 2, 20.0)
    assert [type(v) for v in (cfg.max_segments, cfg.padding, cfg.hops, cfg.horizon)] == [int, float, int, float]
    assert cfg == tc.PlannerConfig(max_segments=4, padding=0.5, hops=2, horizon=20.0)


def test_the_sampled_mode_at_its_finest_grid_is_accepted():
    # 30 s / 4e-4 s = 75 000 sample times, within the bound; the exact mode has no grid to bound
    assert tc.PlannerConfig(event_mode="sampled", event_resolution=4e-4).event_resolution == 4e-4
    assert tc.PlannerConfig(event_resolution=1e-19).event_mode == "exact"


def test_the_sampled_event_search_refuses_a_grid_past_its_bound():
    from topochannel.events import first_inside_sampled

    tri, opp = np.array([[0, 1, 2]]), np.array([3])
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.5]])
    walk = lambda t: pts + np.array([[0.0, 0.0]] * 3 + [[0.0, -1.0]]) * t  # noqa: E731
    assert first_inside_sampled(tri, opp, walk, np.array([1.0]), 0.1)[0] == pytest.approx(0.6)
    for t_end, res in [(1.0, 1e-6), (np.inf, 0.1), (1.0, 0.0)]:
        with pytest.raises(tc.InvalidConfigError, match="sampled event mode"):
            first_inside_sampled(tri, opp, walk, np.array([t_end]), res)


@pytest.mark.parametrize("codes", [np.array([0, 1, 2]), np.array([0, 1, 2], dtype=np.uint8),
                                   np.array([0, 1, 2], dtype=np.int8)])
def test_kinds_given_as_codes_make_the_scene_names_make(codes):
    by_name, by_code = _scene(), _scene(kinds=codes)
    assert by_code.kinds == by_name.kinds == tuple(KINDS)
    assert by_code.kind_codes.dtype == np.int8 and np.array_equal(by_code.kind_codes, by_name.kind_codes)
    assert by_name.kinds is by_name.kinds  # made once, then kept
    codes[0] = 2  # the scene keeps its own copy
    assert by_code.kinds[0] == "static"


@pytest.mark.parametrize("codes", [[0, 1, 2], (0, 1, 2), [np.int64(0), 1, np.uint8(2)]])
def test_kinds_given_as_a_list_of_codes_are_read_as_codes(codes):
    # README: a loop "can give the kinds as integer codes"; a list of them was read as names and refused.
    assert _scene(kinds=codes).kinds == tuple(KINDS)
    with pytest.raises(tc.InvalidSceneError, match=r"kinds\[1\]: code 5 is not one of 0 \(static\)"):
        _scene(kinds=[0, 5, 2])
    with pytest.raises(tc.InvalidSceneError, match=r"kinds\[0\]: 0 is not one of .* \(codes 0-2 are read where"):
        _scene(kinds=[0, True, 2])  # a bool is no code, so the list is read as names
    with pytest.raises(tc.InvalidSceneError, match=r"kinds\[1\]: 1 is not one of .* \(codes 0-2 are read where"):
        _scene(kinds=["static", 1, 2])


@pytest.mark.parametrize("codes", [np.array([0, 1]), np.array([[0], [1], [2]]), np.array([0, 1, 2, 1])])
def test_kind_codes_of_the_wrong_shape(codes):
    with pytest.raises(tc.InvalidSceneError, match=r"kinds.*shape \(3,\)"):
        _scene(kinds=codes)


def test_config_rejects_unknown_fields_listing_the_valid_ones():
    for make in (lambda: tc.PlannerConfig(hop=2), lambda: tc.PlannerConfig().replace(hop=2)):
        with pytest.raises(tc.InvalidConfigError, match=r"unknown PlannerConfig field\(s\) \['hop'\]; valid: .*'hops'"):
            make()
    with pytest.raises(tc.InvalidConfigError, match="at most 18 fields, got 19"):
        tc.PlannerConfig(*range(19))
    assert tc.PlannerConfig(0.3, 0.5).alpha == 0.5  # by position, in the order of the fields


def test_config_replace_validates_and_rejects_unknown_fields():
    cfg = tc.PlannerConfig()
    assert cfg.replace(hops=2).hops == 2 and cfg.hops == 1
    with pytest.raises(tc.InvalidConfigError, match="hop"):
        cfg.replace(hop=2)
    with pytest.raises(tc.InvalidConfigError, match="padding"):
        cfg.replace(padding=-1.0)


def test_config_replace_takes_fields_by_name_only():
    """A dict passed by position was Python's TypeError (replace takes keywords)."""
    with pytest.raises(tc.InvalidConfigError, match=r"replace takes fields by name .* got \{'hops': 2\} by position"):
        tc.PlannerConfig().replace({"hops": 2})
    assert tc.PlannerConfig().replace(**{"hops": 2}).hops == 2


def test_check_methods_refuses_what_is_no_str_or_sequence_of_them():
    """None and a number were Python's TypeError; bytes were read as the numbers of their characters."""
    from topochannel.config import check_methods

    for bad in (None, 5, b"astar", {"astar": 1}):
        with pytest.raises(tc.InvalidConfigError, match=f"methods must be a str or a sequence of str .*, got "
                                                        f"{type(bad).__name__}"):
            check_methods(bad)
    assert check_methods(iter(["astar", "timed-astar"])) == ("astar", "timed-astar")
    assert check_methods(" astar, ") == ("astar",)


def test_config_from_key_value_strings():
    cfg = tc.PlannerConfig.from_strings(["max_segments=4", "alpha=0.5", "mesh-backend=incremental",
                                         "time_budget=0.05"])
    assert (cfg.max_segments, cfg.alpha, cfg.mesh_backend, cfg.time_budget) == (4, 0.5, "incremental", 0.05)
    assert isinstance(cfg.max_segments, int) and cfg.horizon == tc.PlannerConfig().horizon
    assert tc.PlannerConfig.from_strings(None) == tc.PlannerConfig()
    for items, words in [(["alpha"], "write KEY=VALUE"),
                         (["gamma=1"], "'gamma' is not a planner field; valid: padding"),
                         (["max_segments=2.5"], r"max_segments='2.5': must be a whole number \(ASCII digits\)"),
                         (["hops=1_0"], "hops='1_0': must be a whole number"),  # Python's int read 10
                         (["alpha=٣"], "alpha='٣': must be a number"),  # and float 3.0
                         (["alpha=-1"], "must be >= 0"),
                         (["mesh_backend=cgal"], "'scipy', 'incremental', 'triangle'")]:
        with pytest.raises(tc.InvalidConfigError, match=words):
            tc.PlannerConfig.from_strings(items, flag="--planner")


@pytest.mark.parametrize("field, value", [("beta", 400.0), ("beta", 1e300), ("rebuild_delay", 1e300),
                                          ("min_event_gap", 2.0), ("corner_margin", 1e300)])
def test_values_with_no_use_that_break_far_from_the_option_are_refused(field, value):
    # beta=400 made transmitted speeds of 1e78 m/s and a Qhull error of coordinates past 1e73 m; 1e300 an overflow
    # warning, or a triangulation of corner nodes past the floats.
    with pytest.raises(tc.InvalidConfigError, match=re.escape(f"{field}={value!r} must be at most")):
        tc.PlannerConfig(**{field: value})
    assert getattr(tc.PlannerConfig(**{field: tc.config.AT_MOST[field]}), field) == tc.config.AT_MOST[field]


def test_bad_event_mode_lists_valid_ones():
    with pytest.raises(tc.InvalidConfigError, match="'exact', 'sampled'"):
        tc.PlannerConfig(event_mode="Exact")


def test_unknown_method_lists_valid_ones():
    scene, ego, goal = _road()
    with pytest.raises(tc.InvalidConfigError) as info:
        tc.plan(scene, ego, goal, method="rrt")
    for name in ("channel-sequence", "timed-astar", "astar"):
        assert repr(name) in str(info.value)


def test_wrong_argument_types():
    scene, ego, goal = _road()
    with pytest.raises(tc.InvalidConfigError, match="PlannerConfig"):
        tc.plan(scene, ego, goal, config={"padding": 0.2})
    with pytest.raises(tc.InvalidConfigError, match="Ego"):
        tc.plan(scene, (1.0, 3.5), goal)


# --- unreachable and blocked goals --------------------------------------------------------------------------


def _sealed(walls: bool):
    """A goal at (10, 0) inside a ring of radius 3 of virtual nodes; start at (0, 0)."""
    base = tc.Scene([[-5.0, -5.0]], [[0.0, 0.0]], [0.3], ["static"], area=[-8, -8, 16, 8])
    ang = np.linspace(0, 2 * np.pi, 41)
    ring = np.column_stack([10 + 3 * np.cos(ang), 3 * np.sin(ang)])
    ring[-1] = ring[0]
    scene = add_boundaries(base, [ring], spacing=0.5)
    if not walls:
        scene = tc.Scene(scene.positions, scene.velocities, scene.radii, scene.kinds, area=scene.area)
    return scene, tc.Ego([0.0, 0.0], 1.0, 0.5), np.array([10.0, 0.0])


@pytest.mark.parametrize("method", ["channel-sequence", "timed-astar", "astar"])
def test_sealed_off_goal_is_unreachable(method):
    scene, ego, goal = _sealed(walls=True)
    p = tc.plan(scene, ego, goal, method=method)
    assert p.status is tc.PlanStatus.UNREACHABLE
    assert p.path is None and p.segments == []
    with pytest.raises(tc.PlanningError) as info:
        p.raise_for_status()
    assert info.value.status == "unreachable"


def test_ring_without_walls_is_no_channel_not_unreachable():
    # The same ring as plain nodes: its gaps are too narrow, but no wall seals it, so the failure is
    # no_channel.
    scene, ego, goal = _sealed(walls=False)
    p = tc.plan(scene, ego, goal, method="astar")
    assert p.status is tc.PlanStatus.NO_CHANNEL and p.path is None


def _all_subclasses(cls):
    for sub in cls.__subclasses__():
        yield sub
        yield from _all_subclasses(sub)


def test_every_library_error_pickles_with_its_message_and_attributes():
    # A benchmark's worker process hands its error to the parent by pickling it; an error whose constructor takes
    # other arguments than its message could not be rebuilt, and the pool broke with a traceback.
    import pickle

    import topochannel.bench.runner  # noqa: F401 - every module that defines an error
    import topochannel.datasets.root  # noqa: F401
    import topochannel.plot._common  # noqa: F401
    from topochannel.formats import ScenarioFormatError

    made = [tc.InvalidSceneError("positions", "must be finite", index=2), tc.PlanningError("no_channel", "why"),
            tc.NoPathError("no path", expansions=7), tc.SearchLimitError("limit", 9), tc.SearchStopped(4, 5),
            ScenarioFormatError("dt", "must be > 0", "a.json")]
    made += [cls("a message") for cls in _all_subclasses(tc.TopochannelError)
             if cls not in {type(e) for e in made}
             and not any("__init__" in vars(k) for k in cls.__mro__ if issubclass(k, tc.TopochannelError))]
    assert {type(e) for e in made} == set(_all_subclasses(tc.TopochannelError))  # every class is tried
    for err in made:
        back = pickle.loads(pickle.dumps(err))
        assert type(back) is type(err) and str(back) == str(err) and vars(back) == vars(err)


@pytest.mark.parametrize("t", ["1", math.nan, math.inf, True, np.array([1.0, 2.0]), None])
def test_scene_positions_at_takes_a_finite_time(t):
    # Text was read as 1 s, NaN gave NaN positions, an array numpy's TypeError.
    scene = _scene()
    with pytest.raises(tc.QueryError, match="must be a finite number of seconds"):
        scene.positions_at(t)
    assert np.allclose(scene.positions_at(np.array(2.0)), np.array(POS) + 2.0 * np.array(VEL))
    assert np.allclose(scene.positions_at(-1), np.array(POS) - np.array(VEL))
