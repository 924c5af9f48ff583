"""Fuzzing: random scenes and mutated scenario files either plan or raise TopochannelError, never anything else.

The default run is short and deterministic (CI). The long run draws fresh random examples::

    TOPOCHANNEL_FUZZ_EXAMPLES=20000 python -m pytest tests/test_fuzz.py -m fuzz -q

(see docs/reliability.md). ``TOPOCHANNEL_FUZZ_EXAMPLES`` is the number of examples per test.
"""

import copy
import json
import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import topochannel as tc
from topochannel.corridor import GEOMETRY_RANGE
from topochannel.formats import scenario_from_dict, scenario_to_dict
from topochannel.synthetic import synthetic_scenario

_LONG = os.environ.get("TOPOCHANNEL_FUZZ_EXAMPLES")
FUZZ = settings(max_examples=int(_LONG) if _LONG else 60, derandomize=not _LONG, deadline=None, database=None,
                suppress_health_check=list(HealthCheck), print_blob=True)
pytestmark = pytest.mark.fuzz

METHODS = st.sampled_from(tc.config.METHODS)
BAD = st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 1e-320, 0.0, -1.0])


def _check_plan(p: tc.Plan, ego: tc.Ego, cfg: tc.PlannerConfig) -> None:
    assert isinstance(p.status, tc.PlanStatus)
    assert len(p.segments) <= cfg.max_segments
    if p.ok:
        assert p.path is not None and np.isfinite(p.path).all()
        assert np.array_equal(p.path[0], ego.position)
    else:
        assert p.path is None
    for a, b in zip(p.segments[:-1], p.segments[1:]):
        assert a.t_end == b.t_start and b.t_start > a.t_start
    for s in p.segments:
        assert s.t_end >= s.t_start and np.isfinite(s.t_start)
    # Every segment's corridor, at its window's ends and its mesh's time, in each of its forms (an ego too slow to
    # arrive has windows that end at inf).
    for j, s in enumerate(p.segments):
        ends = (s.t_start, None) + ((s.t_end,) if np.isfinite(s.t_end) else ())
        assert p.segment_at(s.t_start) <= j <= (p.segment_at(s.t_end) if np.isfinite(s.t_end) else j)
        for t in ends:
            # Nodes predicted past GEOMETRY_RANGE (a track running to 1e308 m) give no corridor, or no shapely one,
            # then: a QueryError that says so, and only there.
            with np.errstate(over="ignore", invalid="ignore"):
                far = np.abs(p.positions_at(s.mesh_time if t is None else t)[np.asarray(s.triangles)]).max()
            try:
                c = p.corridor(j, t)
            except tc.QueryError as exc:
                assert not np.isfinite(far) and "predicted past the floats" in str(exc)
                continue
            A, b = c.halfplanes()
            assert np.isfinite(A).all() and A.shape == (len(s.triangles), 3, 2)
            # (That the start lies in the first triangle is checked in general position, tests/test_corridor.py:
            # here an anchor can be a sliver at the event's time, the subgoal placed in it as it flattened.)
            assert c.contains(s.start).shape == (1,) and c.upright.shape == (len(s.triangles),)
            ids, centres, radii = c.discs(ego.radius + cfg.padding)
            assert len(ids) == len(centres) == len(radii) and np.isfinite(centres).all()
            try:
                assert c.polygon().area >= 0 and c.free_space(ego.radius + cfg.padding).area >= 0
            except tc.QueryError as exc:
                assert "that shapely's geometry holds" in str(exc)
                _, centres, radii = c.discs(ego.radius + cfg.padding)
                assert far > GEOMETRY_RANGE or (np.abs(centres).max(axis=1) + radii).max() > GEOMETRY_RANGE


@st.composite
def scenes(draw):
    """Small scenes: integer grids (collinear, co-circular and duplicate points), random floats, map-frame offsets,
    with one value possibly corrupted (NaN, inf, huge, tiny, negative)."""
    n = draw(st.integers(0, 10))
    layout = draw(st.sampled_from(["grid", "float", "line", "offset"]))
    if layout == "grid":
        pos = np.array(draw(st.lists(st.tuples(st.integers(-3, 3), st.integers(-3, 3)), min_size=n, max_size=n)),
                       dtype=float).reshape(-1, 2)
    elif layout == "line":
        pos = np.column_stack([np.arange(n, dtype=float) - n / 2, np.full(n, draw(st.floats(-3, 3)))])
    else:
        pos = np.array(draw(st.lists(st.tuples(st.floats(-10, 10), st.floats(-10, 10)), min_size=n, max_size=n)),
                       dtype=float).reshape(-1, 2)
    off = np.array([1e6, 5e6]) if layout == "offset" else np.zeros(2)
    kinds = draw(st.lists(st.sampled_from(["static", "dynamic", "virtual"]), min_size=n, max_size=n))
    vel = np.array(draw(st.lists(st.tuples(st.floats(-2, 2), st.floats(-2, 2)), min_size=n, max_size=n)),
                   dtype=float).reshape(-1, 2)
    vel[np.array(kinds) != "dynamic"] = 0.0
    radii = np.array(draw(st.lists(st.floats(0, 1), min_size=n, max_size=n)), dtype=float)
    walls = None
    virt = np.flatnonzero(np.array(kinds) == "virtual")
    if len(virt) >= 2 and draw(st.booleans()):
        walls = np.column_stack([virt[:-1], virt[1:]])
    ego = np.array([draw(st.floats(-12, 12)), draw(st.floats(-12, 12))])
    if n and draw(st.integers(0, 5)) == 0:
        ego = pos[draw(st.integers(0, n - 1))].copy()  # the ego on a node
    goal = np.array([draw(st.floats(-12, 12)), draw(st.floats(-12, 12))])
    speed, eradius = draw(st.floats(0.05, 5)), draw(st.floats(0, 1.5))
    fields = {"pos": pos, "vel": vel, "radii": radii, "ego": ego, "goal": goal}
    if draw(st.integers(0, 3)) == 0:  # corrupt one value
        name = draw(st.sampled_from(sorted(fields) + ["speed", "eradius"]))
        bad = draw(BAD)
        if name == "speed":
            speed = bad
        elif name == "eradius":
            eradius = bad
        elif fields[name].size:
            fields[name].flat[draw(st.integers(0, fields[name].size - 1))] = bad
    return (fields["pos"] + off, fields["vel"], fields["radii"], kinds, walls, fields["ego"] + off,
            fields["goal"] + off, speed, eradius)


@FUZZ
@given(scenes(), METHODS, st.sampled_from(tc.config.EVENT_MODES), st.integers(1, 400), st.integers(1, 4),
       st.sampled_from([0.5, 5.0, 30.0]), st.sampled_from(["scipy", "incremental"]))
def test_random_scenes_plan_or_raise_library_errors(params, method, mode, max_expansions, max_segments, horizon,
                                                    backend):
    pos, vel, radii, kinds, walls, ego_pos, goal, speed, eradius = params
    cfg = tc.PlannerConfig(event_mode=mode, max_expansions=max_expansions, max_segments=max_segments,
                           horizon=horizon, mesh_backend=backend)
    try:
        scene = tc.Scene(pos, vel, radii, kinds, walls=walls)
        ego = tc.Ego(ego_pos, speed, eradius)
        p = tc.plan(scene, ego, goal, method=method, config=cfg)
    except tc.TopochannelError as exc:
        event(f"refused: {type(exc).__name__}")
        return
    event(f"planned: {p.status.value}")
    _check_plan(p, ego, cfg)


# --- scenario files ------------------------------------------------------------------------------------------

_BASE = scenario_to_dict(synthetic_scenario(0))
_BASE["objects"] = _BASE["objects"][:4]
_BASE["objects"][1].update(length=4.0, width=1.8, yaw=[0.0, 0.3])  # one box with a footprint
_BASE["meta"] = {}

JUNK = st.one_of(st.sampled_from(["NaN", "Infinity", "-Infinity", "", "1.5", None, True, [], {}, [1.0], [[0, 0]]]),
                 BAD, st.integers(-10**12, 10**12), st.floats(allow_nan=False, allow_infinity=False))


def _paths(node, prefix=()):
    """Every (container path, key) in a JSON tree."""
    out = []
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for k, v in items:
        out.append(prefix + (k,))
        out.extend(_paths(v, prefix + (k,)))
    return out


@st.composite
def mutated_scenarios(draw):
    d = copy.deepcopy(_BASE)
    for _ in range(draw(st.integers(1, 3))):
        paths = _paths(d)
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = d
        for k in path[:-1]:
            parent = parent[k]
        key = path[-1]
        op = draw(st.sampled_from(["remove", "replace", "truncate", "scale"]))
        if op == "remove":
            del parent[key]
        elif op == "replace":
            # A copy: sampled_from hands out the same list object each time, and a later mutation would change it.
            parent[key] = copy.deepcopy(draw(JUNK))
        elif op == "truncate" and isinstance(parent[key], list):
            parent[key] = parent[key][: draw(st.integers(0, max(0, len(parent[key]) - 1)))]
        elif op == "scale" and isinstance(parent[key], (int, float)) and not isinstance(parent[key], bool):
            parent[key] = parent[key] * draw(st.sampled_from([-1.0, 0.0, 1e-9, 1e6, 1e300]))
    # Through JSON text, as a file would come: NaN and Infinity stay strings, as load_scenario reads them.
    text = json.dumps(d, allow_nan=True)
    return json.loads(text, parse_constant=lambda c: c)


@FUZZ
@given(mutated_scenarios(), METHODS, st.floats(0, 30))
def test_mutated_scenario_files_load_and_plan_or_raise_library_errors(d, method, t):
    try:
        sc = scenario_from_dict(d)
        view = sc.scene_at(t)
        cfg = tc.PlannerConfig(padding=sc.padding, max_segments=3)
        p = tc.plan(view.scene, view.ego, sc.goal, method=method, config=cfg)
    except tc.TopochannelError as exc:
        event(f"refused: {type(exc).__name__}")
        return
    event(f"planned: {p.status.value}")
    _check_plan(p, view.ego, cfg)


def test_the_mutations_reach_both_outcomes():
    """The fuzz tests are only as good as their examples: valid files plan and broken ones are refused."""
    assert scenario_from_dict(copy.deepcopy(_BASE)).objects[1].is_box
    broken = copy.deepcopy(_BASE)
    broken["objects"][0]["x"] = ["NaN", 1.0]
    with pytest.raises(tc.TopochannelError, match=r"objects\[0\]\.x\[0\]"):
        scenario_from_dict(broken)
