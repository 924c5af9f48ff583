"""The scenarios and bench commands end to end, and their one-line errors."""

import json

import pytest

from topochannel.cli import main


def test_scenarios_then_bench_run_end_to_end(tmp_path, capsys):
    assert main(["scenarios", "synthetic", "--seeds", "10002,10006,10007", "--out", str(tmp_path / "sc")]) == 0
    files = sorted(str(p) for p in (tmp_path / "sc").glob("*.json"))
    assert [p.rsplit("/", 1)[1] for p in files] == ["synthetic-10002.json", "synthetic-10006.json",
                                                    "synthetic-10007.json"]
    out = tmp_path / "bench"
    assert main(["bench", "run", *files, "--out", str(out), "--max-cycles", "6", "--jobs", "2", "--no-progress",
                 "--paper", "synthetic"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert sorted(summary["methods"]) == ["astar", "channel-sequence", "timed-astar"]
    assert all(s["runs"] == 3 and s["cycles"] == 18 for s in summary["methods"].values())
    assert summary["paper"]["methods"]["astar"]["collision_rate"] == pytest.approx(0.313)
    assert "| astar | paper (synthetic) |" in capsys.readouterr().out
    assert (out / "chart.png").exists() and (out / "runs.csv").exists()


def test_bench_synthetic_with_planner_option(tmp_path):
    out = tmp_path / "b"
    assert main(["bench", "synthetic", "--seeds", "10006", "--methods", "astar", "--out", str(out), "--jobs", "1",
                 "--max-cycles", "3", "--planner", "alpha=0.5", "--no-progress"]) == 0
    assert json.loads((out / "summary.json").read_text())["config"]["alpha"] == 0.5


def test_bench_warns_on_one_line_where_every_cycle_of_a_run_raised(tmp_path, capsys):
    out = tmp_path / "b"
    argv = ["bench", "synthetic", "--seeds", "10006", "--methods", "astar", "--jobs", "1", "--max-cycles", "3",
            "--no-progress"]
    assert main([*argv, "--out", str(out), "--planner", "max_nodes=10"]) == 0  # the outputs are written
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "warning: every cycle of 1 of 1 run(s) raised an error" in err
    assert "synthetic-10006 (astar) at t=0.000 s" in err and "more than PlannerConfig.max_nodes = 10" in err
    assert main([*argv, "--out", str(tmp_path / "c")]) == 0
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("flag, warm", [([], True), (["--warm-start"], True), (["--no-warm-start"], False)])
def test_bench_warm_starts_by_default(tmp_path, flag, warm):
    out = tmp_path / "b"
    assert main(["bench", "synthetic", "--seeds", "10006", "--methods", "astar", "--out", str(out), "--jobs", "1",
                 "--max-cycles", "3", "--no-progress", *flag]) == 0
    assert json.loads((out / "bench.json").read_text())["sim"]["warm_start"] is warm


@pytest.mark.parametrize("argv, message", [
    (["bench", "synthetic", "--seeds", "3-1"], "seeds: '3-1'"),
    (["bench", "synthetic", "--seeds", "1", "--methods", "dijkstra"], "method='dijkstra' is not valid"),
    (["bench", "synthetic", "--seeds", "1", "--planner", "gamma=1"], "'gamma' is not a planner field"),
    (["bench", "synthetic", "--seeds", "1", "--planner", "alpha=-1"], "alpha=-1.0 must be >= 0"),
    (["bench", "run", "missing.json"], "No such file"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, argv, message):
    assert main([*argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and "Traceback" not in err


def test_malformed_scenario_file_is_one_line_and_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"format": "topochannel.scenario", "version": 1, "name": "x", "dt": 0.1,
                               "time_limit": 5.0, "ego": {"start": [0, 0], "goal": [1, 1], "speed": 1.0},
                               "area": [-1, -1, 2, 2]}))
    assert main(["bench", "run", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "bad.json: ego.radius: is missing" in err and err.count("\n") == 1
