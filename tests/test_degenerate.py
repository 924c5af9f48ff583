"""Catalogue of bad and degenerate inputs: each is answered by a result or a clear TopochannelError, in bounded
time. docs/reliability.md lists what the library does for each case."""

import json

import numpy as np
import pytest

import topochannel as tc
from topochannel.boundary import MAX_BOUNDARY_NODES, boundary_nodes
from topochannel.examples import road_scene
from topochannel.formats import load_scenario, scenario_from_dict, scenario_to_dict
from topochannel.mesh import Mesh, MeshError
from topochannel.synthetic import synthetic_scenario

METHODS = ("channel-sequence", "timed-astar", "astar")
AREA = [-1.0, -5.0, 11.0, 5.0]
EGO = tc.Ego([0.0, 0.0], 1.0, 0.2)
GOAL = np.array([10.0, 0.0])


def _static(pos, area=AREA, radii=None, **kw):
    pos = np.asarray(pos, dtype=float).reshape(-1, 2)
    r = np.zeros(len(pos)) if radii is None else radii
    return tc.Scene(pos, np.zeros_like(pos), r, ["static"] * len(pos), area=area, **kw)


# --- values ---------------------------------------------------------------------------------------------------

@pytest.mark.parametrize("field, bad", [("positions", np.nan), ("positions", np.inf), ("velocities", -np.inf),
                                        ("radii", np.nan)])
def test_nan_and_inf_name_field_and_index(field, bad):
    pos, vel, rad = np.array([[1.0, 1.0], [2.0, 3.0]]), np.zeros((2, 2)), np.zeros(2)
    arrays = {"positions": pos, "velocities": vel, "radii": rad}
    arrays[field].flat[-1] = bad
    with pytest.raises(tc.InvalidSceneError, match=rf"{field}\[1\]: must be finite"):
        tc.Scene(pos, vel, rad, ["dynamic", "dynamic"])


@pytest.mark.parametrize("args, field", [(([np.nan, 0.0], 1.0, 0.2), "ego.position"),
                                         (([0.0, 0.0], np.inf, 0.2), "ego.speed"),
                                         (([0.0, 0.0], 1.0, np.nan), "ego.radius"),
                                         (([0.0, 0.0], 0.0, 0.2), "ego.speed"),
                                         (([0.0, 0.0], -2.0, 0.2), "ego.speed")])
def test_bad_ego_values_and_zero_or_negative_speed(args, field):
    with pytest.raises(tc.InvalidSceneError, match=field):
        tc.Ego(*args)


def test_nan_goal_is_refused():
    with pytest.raises(tc.InvalidSceneError, match="goal: must be finite"):
        tc.plan(_static([[5.0, 1.0]]), EGO, [np.nan, 0.0])


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("mode", ["exact", "sampled"])
def test_a_creeping_ego_plans_in_bounded_work(method, mode):
    """A speed of 1e-9 m/s puts the goal 1e10 s away: events are predicted up to the horizon only, so the sampled
    mode tests 300 grid times, not 1e11 (before the fix this took minutes at 1e-3 m/s)."""
    scene, ego, goal = road_scene(0)
    slow = tc.Ego(ego.position, 1e-9, ego.radius)
    p = tc.plan(scene, slow, goal, method=method, config=tc.PlannerConfig(event_mode=mode))
    if method == "channel-sequence":
        assert p.status is not tc.PlanStatus.SUCCESS  # the goal cannot be reached within the horizon
        assert p.segments and all(s.t_end <= 30.0 for s in p.segments)
    else:
        # One channel at the present positions (pinned: A*'s has a path, Timed A*'s first portal closes), its end
        # time the length of its dual-node polyline at 1e-9 m/s: some 1e10 s, predicted by nobody.
        assert p.status is {"astar": tc.PlanStatus.SUCCESS, "timed-astar": tc.PlanStatus.FUNNEL_FAILED}[method]
        (seg,) = p.segments
        w = seg.channel.waypoints
        assert seg.t_end == pytest.approx(np.sum(np.hypot(*np.diff(w, axis=0).T)) / 1e-9, rel=1e-12)
        assert np.array_equal(w[0], ego.position) and np.array_equal(w[-1], goal)


@pytest.mark.filterwarnings("error")  # refused by name, without a RuntimeWarning on the way
def test_overflowing_predicted_positions_are_a_mesh_error():
    scene, ego, goal = road_scene(0)
    fast = tc.Scene(scene.positions, scene.velocities * 1e307, scene.radii, scene.kinds, area=scene.area,
                    walls=scene.walls)
    for mode in ("exact", "sampled"):  # the event prediction would read NaN as "no event": refused instead
        with pytest.raises(tc.InvalidSceneError, match="in-circle determinant overflows"):
            tc.plan(fast, ego, goal, config=tc.PlannerConfig(event_mode=mode))
    with pytest.raises(MeshError, match="point 1 is not finite"):
        Mesh(np.array([[0.0, 0.0], [np.inf, 0.0], [0.0, 1.0]]), np.zeros(3))


@pytest.mark.filterwarnings("error")
def test_area_so_large_that_the_helper_corners_overflow():
    scene = _static([[5.0, 1.0]], area=[-1e308, -1e308, 1e308, 1e308])
    with pytest.raises(MeshError, match="not finite"):
        tc.plan(scene, EGO, GOAL)


# --- node counts and arrangements ------------------------------------------------------------------------------

def test_empty_scene_is_refused():
    with pytest.raises(tc.InvalidSceneError, match="positions: a scene needs at least 1 node"):
        tc.Scene(np.empty((0, 2)), np.empty((0, 2)), np.empty(0), [])


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("pos", [[[5.0, 2.0]], [[5.0, 2.0], [5.0, -2.0]]], ids=["one", "two"])
def test_one_or_two_nodes_plan_straight_to_the_goal(method, pos):
    """With the four helper corners, the mesh exists; the open gap is wide, so the path is the straight line."""
    p = tc.plan(_static(pos, radii=np.full(len(pos), 0.3)), EGO, GOAL, method=method)
    assert p.status is tc.PlanStatus.SUCCESS
    assert np.allclose(p.path[[0, -1]], [EGO.position, GOAL]) and len(p.path) == 2


@pytest.mark.parametrize("method", METHODS)
def test_collinear_nodes_across_the_road_leave_the_gap_that_exists(method):
    """Nodes on x = 5, 0.5 m apart except one 3 m gap at y in (0, 3): the path must go through the gap."""
    ys = np.r_[np.arange(-4.5, 0.01, 0.5), np.arange(3.0, 4.51, 0.5)]  # 0.5 m gaps: too narrow for 0.8 m
    p = tc.plan(_static(np.column_stack([np.full(len(ys), 5.0), ys])), EGO, GOAL, method=method)
    assert p.ok
    x5 = np.interp(5.0, p.path[:, 0], p.path[:, 1])
    assert 0.4 <= x5 <= 2.6  # kept 0.2 m radius + 0.2 m padding clear of the gap's ends


def test_collinear_nodes_along_the_line_of_travel():
    p = tc.plan(_static(np.column_stack([np.arange(1.0, 10.0), np.full(9, 2.0)])), EGO, GOAL)
    assert p.status is tc.PlanStatus.SUCCESS and len(p.path) == 2


def test_duplicate_positions_are_refused_by_the_scene_and_separated_by_scenarios():
    with pytest.raises(tc.InvalidSceneError, match=r"positions\[1\]: duplicates the position of node 0"):
        _static([[1.0, 1.0], [1.0, 1.0]])
    d = scenario_to_dict(synthetic_scenario(0))
    d["objects"][1].update(t=d["objects"][0]["t"], x=d["objects"][0]["x"], y=d["objects"][0]["y"])
    view = scenario_from_dict(d).scene_at(0.0)  # two objects at one spot: moved 1e-6 m apart, none dropped
    assert view.scene.n == len(view.node_object)
    assert np.isclose(view.scene.positions[0, 0] + 1e-6, view.scene.positions[1, 0], atol=1e-9)


@pytest.mark.parametrize("x, step", [(12.0, 1e-6), (1e11, 2 * np.spacing(1e11))])
def test_many_objects_at_one_spot_are_separated_in_input_order(x, step):
    d = scenario_to_dict(synthetic_scenario(0))
    d["area"] = [-10.0, -10.0, 2e11, 20.0]
    d["objects"] = [{"id": f"o{i}", "kind": "dynamic", "radius": 0.3, "t": [0.0], "x": [x], "y": [3.0]}
                    for i in range(12)]
    view = scenario_from_dict(d).scene_at(0.0)
    xs = view.scene.positions[view.node_object >= 0, 0]
    assert len(xs) == 12 and np.array_equal(xs, x + np.arange(12) * step)


def test_four_cocircular_nodes_give_an_event_at_the_start_time():
    """A channel triangle whose opposite node is exactly on its circumcircle at t = 0 and moves inwards: the
    event is due at the start time. The plan does not loop; it looks again just after (rebuild_delay) and either
    goes on with consistent segments or stops ``stalled``."""
    # Square of side 2 centred at (5, 0): co-circular. The right node moves left (into the circle of the others).
    pos = np.array([[4.0, -1.0], [6.0, -1.0], [6.0, 1.0], [4.0, 1.0]])
    vel = np.array([[0.0, 0.0], [0.0, 0.0], [-0.5, 0.0], [0.0, 0.0]])
    scene = tc.Scene(pos, vel, np.zeros(4), ["static", "static", "dynamic", "static"], area=[-1, -3, 11, 3])
    for mode in ("exact", "sampled"):
        p = tc.plan(scene, tc.Ego([0.0, 0.0], 1.0, 0.1), GOAL, config=tc.PlannerConfig(event_mode=mode))
        assert p.ok and p.status in (tc.PlanStatus.SUCCESS, tc.PlanStatus.STALLED, tc.PlanStatus.ANCHOR_LOST,
                                     tc.PlanStatus.MAX_SEGMENTS)
        for a, b in zip(p.segments[:-1], p.segments[1:]):
            assert b.t_start > a.t_start and a.t_end == b.t_start
            assert sorted(a.triangles[-1].tolist()) == sorted(b.triangles[0].tolist())


def test_rows_of_still_boundary_nodes_give_no_event():
    """The road's two rows of still boundary nodes make nearly co-circular rectangles wherever no pedestrian is
    near (their x positions agree but for the last bits). Rounding once put the far corner of one inside the circle
    of the other three, an event at t = 0 that never happens: this plan stopped ``stalled`` with its whole channel
    as one segment, and its funnel failed. Every event of a plan now has a moving node among its four."""
    scene, ego, goal = road_scene(2, n_pedestrians=55, length=100.0, width=10.0, spacing=0.6)
    p = tc.plan(scene, ego, goal)
    assert p.ok and p.status != tc.PlanStatus.STALLED and len(p.segments) > 1
    for seg in p.segments:
        if seg.event is not None:
            tri = seg.mesh.simplices[seg.event.triangle]
            assert p.velocities[np.append(tri, seg.event.vertex)].any()


# --- the ego and the goal ---------------------------------------------------------------------------------------

def _pedestrian_on_road(scene):
    on = np.flatnonzero((scene.kind_codes == 1) & (scene.positions[:, 1] > 1.5) & (scene.positions[:, 1] < 5.5))
    return int(on[0])


@pytest.mark.parametrize("method", METHODS)
def test_ego_on_a_node_or_inside_an_object_still_plans(method):
    """In closed loop the ego can end up overlapping a pedestrian; plan() must answer with a status, not raise.
    Documented choice: the ego's position is located in the mesh like any point (a point on a node lies in the
    lowest-numbered triangle touching it); the plan usually fails (``funnel_failed``: the first portal is too
    close) or succeeds if a way out exists."""
    scene, ego, goal = road_scene(0)
    i = _pedestrian_on_road(scene)
    # Pinned outcomes of road seed 0's pedestrian 4, 3.4 m before the goal: on its node no channel leaves the
    # triangle the ego is put in; 0.1 m off it the baselines find a way out and the channel sequence loses its
    # first anchor triangle at once.
    inside = {"channel-sequence": tc.PlanStatus.ANCHOR_LOST, "timed-astar": tc.PlanStatus.SUCCESS,
              "astar": tc.PlanStatus.SUCCESS}[method]
    for where, status in ((scene.positions[i], tc.PlanStatus.NO_CHANNEL), (scene.positions[i] + [0.1, 0.05], inside)):
        p = tc.plan(scene, tc.Ego(where, ego.speed, ego.radius), goal, method=method)
        assert p.status is status
        if p.ok:
            assert np.array_equal(p.path[0], where)


def test_goal_on_a_node_plans_or_reports():
    scene, ego, _ = road_scene(0)
    i = _pedestrian_on_road(scene)
    p = tc.plan(scene, ego, scene.positions[i])
    # Pinned: a goal on the pedestrian's centre, which the ego's disc cannot reach clear of the pedestrian's.
    assert p.status is tc.PlanStatus.NO_CHANNEL and p.path is None


@pytest.mark.parametrize("which", ["ego", "goal"])
def test_start_or_goal_outside_the_working_area(which):
    scene, ego, goal = road_scene(0)
    far = np.array([100.0, 3.5])
    with pytest.raises(tc.InvalidSceneError, match="outside the working area"):
        if which == "ego":
            tc.plan(scene, tc.Ego(far, 2.0, 1.0), goal)
        else:
            tc.plan(scene, ego, far)


@pytest.mark.parametrize("method", METHODS)
def test_goal_sealed_off_by_boundaries_is_unreachable(method):
    """A goal in the working area but off the road (beyond the boundary ring) can never be reached."""
    scene, ego, _ = road_scene(0)
    p = tc.plan(scene, ego, [15.0, -3.0], method=method)
    assert p.status is tc.PlanStatus.UNREACHABLE and p.path is None


# --- map frames -------------------------------------------------------------------------------------------------

Q = 2.0 ** -20  # coordinates on this grid stay exact when 1e6 or 5e6 m is added


def _staggered_road(seed: int, offset):
    """Pedestrians and two road edges whose boundary nodes are staggered by random amounts, so no four nodes are
    co-circular (the built-in road's rectangles of boundary nodes are: Delaunay ties that may break differently
    after any change of rounding). All coordinates lie on a 2^-20 m grid so the shift by ``offset`` is exact."""
    rng = np.random.default_rng(seed)
    n = 12
    snap = lambda a: np.round(a / Q) * Q  # noqa: E731
    pos = snap(np.column_stack([rng.uniform(2, 28, n), rng.uniform(-4, 11, n)]))
    vel = snap(rng.uniform(-1, 1, (n, 2)))
    xs = np.arange(-2.0, 32.01, 1.0)
    jit = snap(rng.uniform(-0.1, 0.1, (2, len(xs))))
    edge = np.vstack([np.column_stack([xs, jit[0]]), np.column_stack([xs, 7.0 + jit[1]])])
    k = len(xs)
    chain = np.column_stack([np.arange(k - 1), np.arange(1, k)])
    walls = np.vstack([chain, chain + k]) + n
    off = np.asarray(offset, dtype=float)
    scene = tc.Scene(np.vstack([pos, edge]) + off, np.vstack([vel, np.zeros_like(edge)]),
                     np.r_[np.full(n, 0.3), np.zeros(len(edge))], ["dynamic"] * n + ["virtual"] * len(edge),
                     area=np.array([-2.0, -5.0, 32.0, 12.0]) + np.r_[off, off], walls=walls)
    return scene, tc.Ego(np.array([0.5, 3.5]) + off, 2.0, 1.0), np.array([29.0, 3.5]) + off


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("mode", ["exact", "sampled"])
def test_map_frame_offset_gives_the_same_plan(method, mode):
    off = np.array([1e6, 5e6])
    cfg = tc.PlannerConfig(event_mode=mode)
    for seed in range(6):
        a = tc.plan(*_staggered_road(seed, [0.0, 0.0]), method=method, config=cfg)
        b = tc.plan(*_staggered_road(seed, off), method=method, config=cfg)
        assert a.status is b.status, seed
        assert len(a.segments) == len(b.segments)
        for sa, sb in zip(a.segments, b.segments):
            assert np.array_equal(sa.triangles, sb.triangles)
            assert sa.t_end == pytest.approx(sb.t_end, abs=1e-6)
        assert (a.path is None) == (b.path is None)
        if a.path is not None:
            assert a.path.shape == b.path.shape
            assert np.abs(a.path - (b.path - off)).max() <= 1e-6


def test_nearest_clear_points_do_not_drift_in_a_map_frame():
    """Regression: the tolerances of nearest_clear_points scaled with the coordinates' size (1e-12 x 5e6 m puts
    candidates 5 um off, 1e-9 x 5e6 m accepted points 5 mm outside the triangle)."""
    from topochannel.geometry import nearest_clear_points

    tri = np.array([[[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]]])
    clr = np.array([[1.0, 1.0, 1.0]])
    target = np.array([0.5, 0.5])  # inside vertex 0's disc: the answer is on its arc
    here = nearest_clear_points(tri, clr, target)
    off = np.array([1e6, 5e6])
    there = nearest_clear_points(tri + off, clr, target + off) - off
    assert np.abs(here - there).max() <= 1e-8
    assert np.hypot(*here[0]) == pytest.approx(1.0, abs=1e-8)


# --- size -------------------------------------------------------------------------------------------------------

def test_large_scene_is_bounded_by_the_expansion_limit():
    """20 000 moving nodes (the 100 000-node figures are in docs/reliability.md, by benchmarks/large_scene.py):
    the search stops at max_expansions with status search_limit rather than running on."""
    rng = np.random.default_rng(0)
    n = 20_000
    side = np.sqrt(n) * 3.0
    pos = rng.uniform(0, side, (n, 2))
    scene = tc.Scene(pos, rng.normal(0, 0.5, (n, 2)), np.full(n, 0.3), ["dynamic"] * n, area=[0, 0, side, side])
    p = tc.plan(scene, tc.Ego([1.0, 1.0], 2.0, 0.5), [side - 1, side - 1], method="astar",
                config=tc.PlannerConfig(max_expansions=500))
    assert p.status is tc.PlanStatus.SEARCH_LIMIT and p.path is None
    assert "500 expansions" in p.reason


def test_absurdly_long_boundary_is_refused_before_placing_nodes(monkeypatch):
    placed = []
    monkeypatch.setattr(np, "arange", lambda *a, **k: placed.append(a) or np.array([]))  # no node is placed
    with pytest.raises(tc.InvalidSceneError, match=r"lines\[0\]: needs 4.63e\+08 boundary nodes"):
        boundary_nodes([np.array([[0.0, 0.0], [1e9, 0.0]])], 2.16)
    assert MAX_BOUNDARY_NODES == 1_000_000 and not placed


def test_the_boundary_node_bound_counts_each_lines_first_node():
    """The count left out each line's first node: 1 000 001 nodes were placed under a bound of 1 000 000."""
    pos, walls = boundary_nodes([np.array([[0.0, 0.0], [999_999.0, 0.0]])], 1.0)
    assert len(pos) == MAX_BOUNDARY_NODES and len(walls) == MAX_BOUNDARY_NODES - 1
    with pytest.raises(tc.InvalidSceneError, match=r"needs 1000001 boundary nodes at 1 m spacing, more than the "
                                                   r"1000000 allowed"):
        boundary_nodes([np.array([[0.0, 0.0], [1_000_000.0, 0.0]])], 1.0)
    with pytest.raises(tc.InvalidSceneError, match=r"needs 1000001 boundary nodes at 1e\+302 m"):
        boundary_nodes([np.array([[0.0, 0.0], [1e308, 0.0]])], 1e302)


# --- scenario files ---------------------------------------------------------------------------------------------

def _base():
    return scenario_to_dict(synthetic_scenario(0))


def _set(d, path, value):
    node = d
    for k in path[:-1]:
        node = node[k]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return d


@pytest.mark.parametrize("path, value, where", [
    (("ego",), KeyError, "ego: is missing"),
    (("ego", "goal"), KeyError, r"ego\.goal: is missing"),
    (("objects", 0, "t"), KeyError, r"objects\[0\]\.t: is missing"),
    (("dt",), "0.1", "dt: must be a finite number"),
    (("ego", "speed"), [2.0], r"ego\.speed: must be a finite number"),
    (("objects", 0, "id"), 7, r"objects\[0\]\.id: must be a string"),
    (("objects",), {}, "objects: must be a list"),
    (("version",), 2, "version 2 is not supported"),
    (("version",), "1", "version \"1\" is not supported"),
    (("format",), "other", "format: must be"),
    (("objects", 0, "x", 1), "NaN", r"objects\[0\]\.x\[1\]: must be a finite number, got \"NaN\""),
    (("ego", "radius"), "-Infinity", r"ego\.radius: must be a finite number"),
    (("objects", 0, "y"), [1.0], r"objects\[0\]\.y: must have 2 entries"),
    (("objects", 0, "t"), [5.0, 1.0], r"objects\[0\]\.t\[1\]: times must increase strictly"),
    (("time_limit",), 1e300, "more than 1000000 steps"),
    (("dt",), 1e-300, "more than 1000000 steps"),
    (("dt",), 30.0, r"time_limit: 25\.0 s is shorter than one step \(dt=30\.0 s\)"),
    (("ego", "speed"), -2.0, r"ego\.speed: must be > 0"),
    (("ego", "start"), [500.0, 0.0], "outside the area"),
])
def test_bad_scenario_fields_name_the_json_path(path, value, where):
    with pytest.raises(tc.TopochannelError, match=where):
        scenario_from_dict(_set(_base(), path, value))


def test_absurd_array_sizes_are_refused_without_reading_them():
    d = _base()
    d["objects"][0]["t"] = list(range(1_000_001))
    with pytest.raises(tc.TopochannelError, match=r"objects\[0\]\.t: has 1000001 entries, more than"):
        scenario_from_dict(d)


@pytest.mark.parametrize("change, where", [
    (lambda d: d.update(boundaries=[[[0, 0], [1e9, 0]]], area=[-1, -1, 1e9, 10]),
     r"boundaries\[0\]: needs 4\.63e\+08 boundary nodes"),
    (lambda d: d.update(boundaries=[[[0, 0], [1e9, 0]], [[0, 0], [0, 0], [0, 0]]]),
     r"boundaries\[0\]: needs 4\.63e\+08 boundary nodes"),
    (lambda d: d.update(boundaries=[[[0, 0], [5, 0]], [[0, 0], [0, 0], [0, 0]]]),
     r"boundaries\[1\]: needs at least 2 distinct points"),
    (lambda d: d["objects"][0].update(length=1e9, width=1.0), r"objects\['p0'\]: .* footprint nodes"),
    (lambda d: (d["ego"].update(radius=0.0), d.update(padding=0.0)), r"ego\.radius: with padding 0\.0 must be > 0"),
])
def test_absurd_geometry_is_refused_when_the_scenario_is_read(change, where):
    # Refused with the scenario (a file's name in the message), not at its first scene in a benchmark's worker.
    d = _base()
    change(d)
    with pytest.raises(tc.TopochannelError, match=where):
        scenario_from_dict(d)


def test_nan_strings_in_a_file_and_invalid_json(tmp_path):
    d = _base()
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(d).replace('"dt": 0.1', '"dt": NaN'))
    with pytest.raises(tc.TopochannelError, match=r'bad\.json: dt: must be a finite number, got "NaN"'):
        load_scenario(f)
    f.write_text("{\"format\": ")
    with pytest.raises(tc.TopochannelError, match="not valid JSON"):
        load_scenario(f)


def test_more_nodes_than_max_nodes_is_a_clear_error():
    """Found by the long fuzz run: a boundary running 2e6 m past the working area made 925 970 virtual nodes and
    a plan that ran for minutes (the wall check then tried to allocate 866 GiB); scenes are capped by max_nodes."""
    scene, ego, goal = road_scene(0)
    with pytest.raises(tc.InvalidSceneError, match=f"has {scene.n} nodes, more than PlannerConfig.max_nodes = 50"):
        tc.plan(scene, ego, goal, config=tc.PlannerConfig(max_nodes=50))
    at_limit = tc.plan(scene, ego, goal, config=tc.PlannerConfig(max_nodes=scene.n))
    assert at_limit.status is tc.plan(scene, ego, goal).status
