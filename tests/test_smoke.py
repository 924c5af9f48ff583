"""End-to-end: every method plans on the built-in road scene and reports a known status."""

from pathlib import Path

import numpy as np
import pytest

import topochannel as tc
from topochannel.examples import road_scene


# Road seed 3's statuses, pinned (the plans themselves are pinned in tests/regression.py): a crossing crowd lets
# the channel sequence plan its 8 segments, closes the first segment's funnel for Timed A* and every channel for A*.
@pytest.mark.parametrize("method, status, segments, reason", [
    ("channel-sequence", tc.PlanStatus.MAX_SEGMENTS, 8, "stopped after 8 segment(s)"),
    ("timed-astar", tc.PlanStatus.FUNNEL_FAILED, 1, "of segment 0 (nodes 49-6) is too narrow for the ego at t=0.000"),
    ("astar", tc.PlanStatus.NO_CHANNEL, 0, "no channel of passable portals reaches the goal"),
])
def test_plan_on_road_scene_reports_status(method, status, segments, reason):
    scene, ego, goal = road_scene(3)
    p = tc.plan(scene, ego, goal, method=method)
    assert p.status is status and len(p.segments) == segments and reason in p.reason
    if p.ok:  # a partial plan: the path runs from the ego through the subgoals to the last one
        assert np.array_equal(p.path[0], ego.position)
        assert np.allclose(p.path[-1], p.segments[-1].subgoal)
        p.raise_for_status()  # partial is usable: no error
    else:
        assert p.path is None
        with pytest.raises(tc.PlanningError, match=status.value):
            p.raise_for_status()


def test_astar_on_empty_road_drives_straight():
    scene, ego, goal = road_scene(0, n_pedestrians=0)
    p = tc.plan(scene, ego, goal, method="astar")
    assert p.status is tc.PlanStatus.SUCCESS
    # Nothing on the road: the funnel path is the straight segment from start to goal.
    assert p.path.shape == (2, 2)
    assert np.allclose(p.path, [ego.position, goal])


def test_unknown_method_lists_valid_ones():
    scene, ego, goal = road_scene(0)
    with pytest.raises(tc.InvalidConfigError, match="channel-sequence.*timed-astar.*astar"):
        tc.plan(scene, ego, goal, method="dijkstra")


def test_cli_demo_writes_json(tmp_path):
    from topochannel.cli import main

    out = tmp_path / "plans.json"
    assert main(["demo", "--seed", "1", "--out", str(out)]) == 0
    import json

    data = json.loads(out.read_text())
    assert [p["method"] for p in data["plans"]] == ["channel-sequence", "timed-astar", "astar"]


def test_cli_demo_reports_the_second_plan_of_each_method(tmp_path, monkeypatch, capsys):
    import topochannel.planner as planner_module
    from topochannel.cli import main

    calls = []
    real = planner_module.plan

    def spy(scene, ego, goal, method, config):
        calls.append(method)
        p = real(scene, ego, goal, method=method, config=config)
        p.timings["total"] = 1e-3 * calls.count(method)  # 1 ms for the first plan, 2 ms for the second
        return p

    monkeypatch.setattr(planner_module, "plan", spy)
    assert main(["demo"]) == 0
    assert calls == ["channel-sequence"] * 2 + ["timed-astar"] * 2 + ["astar"] * 2
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 3 and all("   2.00 ms" in line for line in lines)
    assert lines[0].split()[1] != "no_channel"  # the default scene plans a channel


def test_cli_demo_backend_option_reaches_the_planner(tmp_path, monkeypatch):
    import topochannel.mesh as mesh_module
    from topochannel.cli import main

    calls = []
    real = mesh_module._qhull_backend

    def spy(points):
        calls.append(len(points))
        return real(points)

    monkeypatch.setattr(mesh_module, "_qhull_backend", spy)
    out = tmp_path / "plans.json"
    assert main(["demo", "--seed", "1", "--method", "astar", "--out", str(out)]) == 0
    assert calls == []  # the incremental backend by default
    assert main(["demo", "--seed", "1", "--method", "astar", "--backend", "scipy", "--out", str(out)]) == 0
    assert calls == [road_scene(1)[0].n + 4] * 2  # the scene's nodes and the four corners, for the warm plan too


def test_timings_name_each_stage_once_and_add_up_to_at_most_the_total():
    scene, ego, goal = road_scene(2)
    plan = tc.plan(scene, ego, goal)
    assert len(plan.segments) >= 2  # predicted meshes were made
    assert {"triangulation", "transmission", "search", "events", "prediction", "funnel", "total"} <= set(plan.timings)
    assert set(plan.timings) <= {"triangulation", "transmission", "search", "events", "prediction", "anchors",
                                 "funnel", "total"}
    stages = [v for k, v in plan.timings.items() if k != "total"]
    assert min(stages) >= 0.0 and sum(stages) <= plan.timings["total"]  # the stages' intervals do not overlap
    base = tc.plan(scene, ego, goal, method="astar")
    assert set(base.timings) == {"triangulation", "search", "funnel", "total"}


def test_the_readme_python_example_runs(capsys):
    # The README's "Using it from Python" block, run as written: it plans, and its corridor is the first segment's.
    text = (Path(__file__).parents[1] / "README.md").read_text(encoding="utf-8")
    block = text.split("```python\n", 1)[1].split("```", 1)[0]
    space: dict = {}
    exec(compile(block, "README.md", "exec"), space)
    plan, corridor, A, b = space["plan"], space["corridor"], space["A"], space["b"]
    assert plan.ok and plan.status.value in capsys.readouterr().out
    assert A.shape == (len(plan.segments[0].triangles), 3, 2) and b.shape == A.shape[:2]
    assert corridor.contains(plan.segments[0].start)[0] and space["free"].area > 0


def test_every_configuration_field_is_described_in_its_help():
    # help() shows a config's fields with their types, defaults and units, read from each field's docstring or the
    # comment beside it; a field added without either would show a bare name.
    import pydoc
    import re
    from dataclasses import fields

    from topochannel.datasets.citr import CitrConfig
    from topochannel.datasets.ethucy import EthUcyConfig
    from topochannel.datasets.nuscenes import NuScenesConfig
    from topochannel.sim.simulator import SimConfig
    from topochannel.synthetic import SyntheticConfig

    for cls in (tc.PlannerConfig, SimConfig, SyntheticConfig, EthUcyConfig, CitrConfig, NuScenesConfig):
        doc = cls.__doc__
        assert "\nAttributes\n----------\n" in doc and cls().__doc__ == doc
        for f in fields(cls):
            entry = re.search(rf"^{f.name} : (.+)\n((?:    .+\n)+)", doc, flags=re.M)
            assert entry, f"{cls.__name__}.{f.name} has no description"
            assert f"default {getattr(cls(), f.name)!r}" in entry.group(1)
        first = fields(cls)[0]
        assert f"{first.name} : " in pydoc.render_doc(cls, renderer=pydoc.plaintext)  # what help() prints
    assert "m. A node i moving at ``v_i``" in tc.PlannerConfig.__doc__  # alpha's unit and formula
