"""Benchmark runner: identical figures whatever the number of processes, resuming, outputs, Dask."""

import csv
import json
import pickle
import re
import socket
from dataclasses import replace

import numpy as np
import pytest

import topochannel as tc
from topochannel.bench import PAPER_RESULTS, run_benchmark, runner
from topochannel.bench.runner import BenchOutputError, BenchRunError
from topochannel.config import METHODS, PlannerConfig
from topochannel.errors import InvalidConfigError
from topochannel.formats import save_scenario
from topochannel.sim import SimConfig
from topochannel.synthetic import synthetic_scenarios

SIM = SimConfig(max_cycles=8)  # 0.8 s of each run: enough to exercise every path, short enough for CI


def without_timing(logs):
    out = []
    for g in logs:
        rec = g.to_record()
        rec.pop("latency")
        out.append(rec)
    return out


def drop_latency(summary):
    return {m: {k: v for k, v in s.items() if not k.startswith("latency")} for m, s in summary["methods"].items()}


@pytest.fixture(scope="module")
def scenarios():
    return synthetic_scenarios([10002, 10006])  # cheap first cycles for every method


@pytest.fixture(scope="module")
def serial(tmp_path_factory, scenarios):
    return run_benchmark(scenarios, METHODS, out=tmp_path_factory.mktemp("serial"), jobs=1, sim=SIM,
                         paper=PAPER_RESULTS["synthetic"], progress=False)


def test_same_figures_bit_for_bit_with_one_or_two_processes(tmp_path, scenarios, serial):
    two = run_benchmark(scenarios, METHODS, out=tmp_path, jobs=2, sim=SIM, progress=False, chart=False)
    assert without_timing(two.logs) == without_timing(serial.logs)
    assert drop_latency(two.summary) == drop_latency(serial.summary)
    assert two.ran == 6 and two.resumed == 0


def test_outputs_are_written_and_readable(serial):
    out = serial.out
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["methods"]) == set(METHODS)
    for s in summary["methods"].values():
        assert s["runs"] == 2 and s["cycles"] == 16  # 2 scenarios x 8 cycles
        for key in ("completion_rate", "planning_success_rate", "collision_rate"):
            assert 0.0 <= s[key] <= 1.0
        assert s["latency_p50_s"] > 0 and s["latency_p99_s"] >= s["latency_p50_s"]
        assert s["completion_rate"] == 0.0 and s["mean_time_to_complete_s"] is None  # 0.8 s cannot reach 28 m
    rows = list(csv.DictReader(open(out / "runs.csv")))
    assert {(r["scenario"], r["method"]) for r in rows} == {(f"synthetic-{s}", m) for s in (10002, 10006)
                                                            for m in METHODS}
    assert all(int(r["cycles"]) == 8 for r in rows)
    table = (out / "results.md").read_text()
    assert "| channel-sequence | paper | - | 96.3% | 17.00 | 98.7% | 14.8% |" in table
    rows = [r for r in table.splitlines() if r.startswith("|")]
    assert "| collision | path (m) | min gap (m) |" in rows[0] and len({r.count("|") for r in rows}) == 1
    png = (out / "chart.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    assert len((out / "runs.jsonl").read_text().splitlines()) == 6


def test_interrupted_run_resumes_without_redoing_finished_pairs(tmp_path, scenarios, serial):
    lines = (serial.out / "runs.jsonl").read_text().splitlines(keepends=True)
    (tmp_path / "bench.json").write_text((serial.out / "bench.json").read_text())
    # Two runs finished, then the process died in the middle of writing the third.
    (tmp_path / "runs.jsonl").write_text("".join(lines[:2]) + lines[2][:50])
    res = run_benchmark(scenarios, METHODS, out=tmp_path, jobs=1, sim=SIM, progress=False, chart=False)
    assert res.resumed == 2 and res.ran == 4
    assert without_timing(res.logs) == without_timing(serial.logs)
    assert len((tmp_path / "runs.jsonl").read_text().splitlines()) == 6
    again = run_benchmark(scenarios, METHODS, out=tmp_path, jobs=1, sim=SIM, progress=False, chart=False)
    assert again.ran == 0 and again.resumed == 6


@pytest.mark.parametrize("damage, words", [
    (lambda rec: json.dumps({"scenario": rec["scenario"], "method": rec["method"]}), r"line 2 is not a run record"),
    (lambda rec: json.dumps(dict(rec, times="soon")), r"line 2 is not a run record"),
    (lambda rec: "[1]", r"line 2 is not a run record"),
    # Records no run makes, once read as runs and reported (completion 0 %, planning success 50 %).
    (lambda rec: json.dumps(dict(rec, status="success", times=[], ego=[], gap=[])),
     r"line 2 is not a run record \(method .* and status 'success' must be among"),
    (lambda rec: json.dumps(dict(rec, method="foo")), r"line 2 is not a run record \(method 'foo'"),
    (lambda rec: json.dumps(dict(rec, times=[], ego=[], gap=[])),
     r"line 2 is not a run record \(\d+ cycles, but times, ego, gap of another length\)"),
    (lambda rec: "[" * 100_000 + "]" * 100_000, r"line 2 is not a run record"),  # was Python's RecursionError
])
def test_a_damaged_run_record_is_refused_by_its_line(tmp_path, scenarios, serial, damage, words):
    lines = (serial.out / "runs.jsonl").read_text().splitlines(keepends=True)
    (tmp_path / "bench.json").write_text((serial.out / "bench.json").read_text())
    (tmp_path / "runs.jsonl").write_text(lines[0] + damage(json.loads(lines[1])) + "\n" + lines[2])
    with pytest.raises(BenchOutputError, match=f"runs.jsonl: {words}"):
        run_benchmark(scenarios, METHODS, out=tmp_path, jobs=1, sim=SIM, progress=False, chart=False)
    (tmp_path / "runs.jsonl").write_bytes(lines[0].encode() + "é\n".encode("latin-1"))
    with pytest.raises(BenchOutputError, match=r"runs.jsonl: line 2 is not a run record"):
        run_benchmark(scenarios, METHODS, out=tmp_path, jobs=1, sim=SIM, progress=False, chart=False)


@pytest.mark.parametrize("text, words", [("[1]", r"a JSON list"), ("{1", r"Expecting property name"),
                                         ("\udcff", r"can't decode byte 0xff"),
                                         ("[" * 100_000 + "]" * 100_000, r"maximum recursion depth")])
def test_a_settings_file_that_is_not_one_is_refused_by_name(tmp_path, scenarios, text, words):
    (tmp_path / "bench.json").write_bytes(text.encode("utf-8", "surrogateescape"))
    with pytest.raises(BenchOutputError, match=rf"bench\.json: not a benchmark's settings .*{words}"):
        run_benchmark(scenarios[:1], ["astar"], out=tmp_path, jobs=1, sim=SIM, progress=False, chart=False)


def test_a_run_that_raises_names_its_scenario_and_reaches_the_parent_process(monkeypatch, scenarios):
    def refuse(scenario, method, config, sim):
        raise tc.InvalidSceneError("positions", "duplicates the position of node 0", index=3)

    monkeypatch.setattr(runner, "simulate", refuse)
    with pytest.raises(BenchRunError) as info:
        runner._run_one(scenarios[0], "astar", PlannerConfig(), SIM)
    back = pickle.loads(pickle.dumps(info.value))  # as a worker process hands it over
    assert str(back) == f"scenario {scenarios[0].name!r}, astar: positions[3]: duplicates the position of node 0"
    assert isinstance(info.value.__cause__, tc.InvalidSceneError)


def test_other_settings_in_the_same_directory_are_refused(tmp_path, scenarios, serial):
    (tmp_path / "bench.json").write_text((serial.out / "bench.json").read_text())
    with pytest.raises(BenchOutputError, match="alpha"):
        run_benchmark(scenarios[:1], ["astar"], PlannerConfig(alpha=2.0), out=tmp_path, jobs=1, sim=SIM,
                      progress=False)


def test_other_scenarios_by_the_same_names_are_refused(tmp_path, scenarios):
    first = run_benchmark(scenarios, ["astar"], out=tmp_path, jobs=1, sim=SIM, progress=False, chart=False)
    digests = json.loads((tmp_path / "scenarios.json").read_text())
    assert sorted(digests) == sorted(s.name for s in scenarios) and len(set(digests.values())) == 2
    # The same name, another scenario: the post moved by a millimetre, or a presence bound added.
    moved = replace(scenarios[1], objects=(replace(scenarios[1].objects[0],
                                                   xy=scenarios[1].objects[0].xy + [0.001, 0.0]),
                                           *scenarios[1].objects[1:]))
    bounded = replace(scenarios[1], objects=(replace(scenarios[1].objects[0], present_until=100.0),
                                             *scenarios[1].objects[1:]))
    for other in (moved, bounded):
        with pytest.raises(BenchOutputError, match=rf"holds runs of other scenarios by the names '{other.name}'"):
            run_benchmark([scenarios[0], other], ["astar"], out=tmp_path, jobs=1, sim=SIM, progress=False)
    # The same scenarios again resume; a new one is run and noted.
    again = run_benchmark([*scenarios, replace(moved, name="moved")], ["astar"], out=tmp_path, jobs=1, sim=SIM,
                          progress=False, chart=False)
    assert (again.resumed, again.ran) == (2, 1) and first.ran == 2
    assert set(json.loads((tmp_path / "scenarios.json").read_text())) == {*digests, "moved"}
    for text in ("[1, 2]", "[" * 100_000 + "]" * 100_000):  # the second was Python's RecursionError
        (tmp_path / "scenarios.json").write_text(text)
        with pytest.raises(BenchOutputError, match="scenarios.json: not a benchmark's scenario digests"):
            run_benchmark(scenarios, ["astar"], out=tmp_path, jobs=1, sim=SIM, progress=False)


def test_a_folder_from_before_a_new_setting_resumes_at_its_default(tmp_path, scenarios, serial):
    settings = json.loads((serial.out / "bench.json").read_text())
    del settings["sim"]["goal_tolerance"]  # as if written before the setting existed: its runs used the default
    (tmp_path / "bench.json").write_text(json.dumps(settings))
    res = run_benchmark(scenarios[:1], ["astar"], out=tmp_path, jobs=1, sim=SIM, progress=False, chart=False)
    assert res.ran == 1
    with pytest.raises(BenchOutputError, match="sim.goal_tolerance"):
        run_benchmark(scenarios[:1], ["astar"], out=tmp_path, jobs=1, sim=replace(SIM, goal_tolerance=0.25),
                      progress=False, chart=False)


def test_a_folder_from_before_the_warm_start_resumes_cold_only(tmp_path, scenarios, serial):
    # Written before ``sim.warm_start`` existed, its runs triangulated every cycle anew: the setting's first
    # default, not today's.
    settings = json.loads((serial.out / "bench.json").read_text())
    del settings["sim"]["warm_start"]
    (tmp_path / "bench.json").write_text(json.dumps(settings))
    with pytest.raises(BenchOutputError, match="sim.warm_start"):
        run_benchmark(scenarios[:1], ["astar"], out=tmp_path, jobs=1, sim=SIM, progress=False, chart=False)
    res = run_benchmark(scenarios[:1], ["astar"], out=tmp_path, jobs=1, sim=replace(SIM, warm_start=False),
                        progress=False, chart=False)
    assert res.ran == 1


def test_a_warm_start_changes_no_figure_but_its_folder_is_its_own(tmp_path, scenarios, serial):
    # ``serial`` is warm-started (the default); every cycle triangulated anew gives the same runs. Their latencies
    # differ, so a folder of one is not resumed with the other.
    cold = run_benchmark(scenarios, METHODS, out=tmp_path, jobs=1, sim=replace(SIM, warm_start=False),
                         progress=False, chart=False)
    assert without_timing(cold.logs) == without_timing(serial.logs)
    with pytest.raises(BenchOutputError, match="sim.warm_start"):
        run_benchmark(scenarios, METHODS, out=tmp_path, jobs=1, sim=SIM, progress=False, chart=False)


def test_scenario_files_are_accepted_and_bad_arguments_refused(tmp_path, scenarios, serial):
    files = [save_scenario(s, tmp_path / f"{s.name}.json") for s in scenarios]
    res = run_benchmark(files, ["astar"], out=tmp_path / "out", jobs=1, sim=SIM, progress=False, chart=False)
    assert without_timing(res.logs) == [r for r in without_timing(serial.logs) if r["method"] == "astar"]
    with pytest.raises(InvalidConfigError, match="dijkstra"):
        run_benchmark(files, ["dijkstra"], out=tmp_path / "x", progress=False)
    with pytest.raises(InvalidConfigError, match="each method once, got astar, astar"):  # was: dropped silently
        run_benchmark(files, "astar,astar", out=tmp_path / "x", progress=False)
    with pytest.raises(InvalidConfigError, match="used twice"):
        run_benchmark([scenarios[0], scenarios[0]], ["astar"], out=tmp_path / "x", progress=False)
    with pytest.raises(InvalidConfigError, match="jobs"):
        run_benchmark(files, ["astar"], out=tmp_path / "x", jobs=0, progress=False)


def test_dask_local_cluster_gives_the_same_figures(tmp_path, scenarios, serial):
    distributed = pytest.importorskip("distributed", reason="dask.distributed is not installed (extra 'dask')")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        res = run_benchmark(scenarios, ["astar", "timed-astar"], out=tmp_path, scheduler=c.scheduler_address,
                            sim=SIM, progress=False, chart=False)
    assert res.ran == 4
    assert without_timing(res.logs) == [r for r in without_timing(serial.logs) if r["method"] != "channel-sequence"]
    assert np.all([g.latency.size == 8 for g in res.logs])


def test_a_scheduler_address_that_is_none_is_refused_by_name(tmp_path, scenarios):
    for address in ("bogus", "tcp://bogus", "tcp://127.0.0.1/"):  # was dask's ValueError, after the folder was made
        with pytest.raises(InvalidConfigError, match=rf"scheduler '{re.escape(address)}': cannot connect \(no port"):
            run_benchmark(scenarios, ["astar"], out=tmp_path / "o", scheduler=address, progress=False, chart=False)
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("over, words", [
    ({"config": {}}, "config must be a PlannerConfig, got dict"),  # each was Python's error, the folder made
    ({"sim": {}}, "sim must be a SimConfig, got dict"),
    ({"scenarios": "x.json"}, "a sequence of Scenario objects or paths, got one str"),  # read as 'x', '.', ...
    ({"scenarios": [5]}, "Scenario objects or paths, got int"),
    ({"paper": {"astar": 5}}, r"paper\['astar'\] must be a dict of metric names to numbers, got 5"),  # after the runs
    ({"paper": [1]}, "paper must be a dict of methods' figures, got list"),
    ({"paper_name": 5}, "paper_name must be a str, got int"),
    ({"jobs": "abc"}, "jobs='abc' must be a whole number >= 1"),
    ({"jobs": 1.7}, "jobs=1.7 must be a whole number >= 1"),  # was truncated to 1
    ({"jobs": 0}, "jobs=0 must be a whole number >= 1"),
    ({"methods": None}, "methods must be a str or a sequence of str"),  # Python's TypeError
    ({"out": None}, "out must be a folder's path, a str or a path, got None"),  # Python's TypeError
    ({"out": 5}, "out must be a folder's path, a str or a path, got 5"),
    ({"scheduler": 5}, r"scheduler must be a Dask scheduler's address \(tcp://HOST:PORT\) or None, got 5"),  # dask's
    ({"scheduler": " "}, "scheduler must be a Dask scheduler's address"),  # ran locally
    ({"progress": "no"}, "progress must be True or False, got 'no'"),  # taken as a flag, True
    ({"chart": 0}, "chart must be True or False, got 0"),
])
def test_arguments_of_other_types_are_refused_before_anything_is_written(tmp_path, scenarios, over, words):
    args = {"scenarios": scenarios[:1], "methods": ["astar"], "out": tmp_path / "o", "progress": False,
            "chart": False, **over}
    with pytest.raises(InvalidConfigError, match=words):
        run_benchmark(**args)
    assert not (tmp_path / "o").exists()
    with pytest.raises(InvalidConfigError, match="got one Scenario"):
        run_benchmark(scenarios[0], ["astar"], out=tmp_path / "o", progress=False, chart=False)


def test_an_output_folder_that_is_a_file_is_refused_before_anything_is_written(tmp_path, scenarios):
    """An ``out`` that is a file was Python's FileExistsError (one under a file its NotADirectoryError)."""
    (tmp_path / "f").write_text("kept\n")
    for out in (tmp_path / "f", tmp_path / "f" / "o"):
        with pytest.raises(InvalidConfigError, match=f"out='{out}': '{tmp_path / 'f'}' is a file, not a folder"):
            run_benchmark(scenarios[:1], ["astar"], out=out, progress=False, chart=False)
    assert [p.name for p in tmp_path.iterdir()] == ["f"] and (tmp_path / "f").read_text() == "kept\n"


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:99999", "tcp://127.0.0.1:0", "127.0.0.1:70000/"])
def test_a_scheduler_port_out_of_range_is_refused_before_connecting(tmp_path, scenarios, address):
    """dask tried such an address until its 30 s timeout; the port is refused first, and nothing is written."""
    with pytest.raises(InvalidConfigError, match=r"port \d+ is not in 1-65535"):
        run_benchmark(scenarios, ["astar"], out=tmp_path / "o", scheduler=address, progress=False, chart=False)
    assert not (tmp_path / "o").exists()


def _closed_port() -> int:
    """A local TCP port that nothing listens at: bound by the OS, then released."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("form", ["tcp://127.0.0.1:{}", "127.0.0.1:{}", "tcp://localhost:{}/"])
def test_a_scheduler_address_nothing_listens_at_is_refused_before_anything_is_written(tmp_path, scenarios, form):
    """A refused connection was retried by dask for its whole 30 s timeout, after the output folder was made."""
    address = form.format(_closed_port())
    with pytest.raises(InvalidConfigError, match=rf"scheduler '{re.escape(address)}': cannot connect to "
                                                 r"(127\.0\.0\.1|localhost):\d+ \(Connection refused\)"):
        run_benchmark(scenarios, ["astar"], out=tmp_path / "o", scheduler=address, progress=False, chart=False)
    assert not (tmp_path / "o").exists()


def test_a_scheduler_address_of_another_scheme_is_left_to_dask(monkeypatch):
    """Only TCP addresses are probed: tls:// and inproc:// need dask's own handshake."""
    tried = []

    class Connection:
        def close(self):
            tried.append("closed")

    monkeypatch.setattr(runner.socket, "create_connection", lambda *a, **k: tried.append(a) or Connection())
    for address in ("tls://127.0.0.1:8786", "inproc://10.0.0.1/1234/1", "ucx://10.0.0.1:8786"):
        runner._probe_scheduler(address)
    assert tried == []
    runner._probe_scheduler("tcp://10.0.0.1:8786")
    assert tried == [(("10.0.0.1", 8786),), "closed"]


def test_each_process_warms_up_once_per_method_before_its_first_timed_cycle(monkeypatch):
    from topochannel.bench import runner

    runs = []

    def fake_simulate(sc, method, cfg, sim):
        runs.append((sc.name, method, cfg, sim.max_cycles))
        if sim.max_cycles is not None and method == "astar":
            raise RuntimeError("a warm-up that fails must not stop the benchmark")
        return type("Log", (), {"to_record": lambda self: {"ran": sc.name}})()

    monkeypatch.setattr(runner, "_WARM", set())
    monkeypatch.setattr(runner, "simulate", fake_simulate)
    scenario = synthetic_scenarios([3])[0]
    cfg, other = PlannerConfig(), PlannerConfig(hops=0)
    for method, c in (("channel-sequence", cfg), ("channel-sequence", cfg), ("astar", cfg), ("astar", other)):
        assert runner._run_one(scenario, method, c, SimConfig()) == {"ran": scenario.name}
    warm = f"synthetic-{runner.WARM_UP_SEED}"
    assert runs == [(warm, "channel-sequence", cfg, runner.WARM_UP_CYCLES),
                    (scenario.name, "channel-sequence", cfg, None), (scenario.name, "channel-sequence", cfg, None),
                    (warm, "astar", cfg, runner.WARM_UP_CYCLES), (scenario.name, "astar", cfg, None),
                    (warm, "astar", other, runner.WARM_UP_CYCLES), (scenario.name, "astar", other, None)]


def test_warm_up_refuses_a_method_or_configuration_that_is_none():
    from topochannel.bench import warm_up

    with pytest.raises(InvalidConfigError, match="method='chanel-sequence' is not valid"):
        warm_up("chanel-sequence", PlannerConfig())
    with pytest.raises(InvalidConfigError, match="config must be a PlannerConfig, got NoneType"):
        warm_up("astar", None)


def test_the_warm_up_scenario_reaches_the_kinetic_update_its_exact_rounds_and_a_carried_mesh(monkeypatch):
    # The warm-up is there to load every kernel a run's first cycle would: its cycles must go through the kinetic
    # update and the exact rounds after it (the last kernels a plan reaches, only where four nodes are co-circular).
    from topochannel import kinetic
    from topochannel.bench import runner
    from topochannel.mesh import Mesh

    calls = {"_kinetic_update": 0, "_exact_rounds": 0, "carried": 0}
    for name in ("_kinetic_update", "_exact_rounds"):
        real = getattr(kinetic, name)

        def spy(*args, _real=real, _name=name):
            calls[_name] += 1
            return _real(*args)

        monkeypatch.setattr(kinetic, name, spy)
    real_carry = Mesh.carried_to

    def carry(self, *args, **kw):  # the warm start's path (a --warm-start run's cycles after the first)
        out = real_carry(self, *args, **kw)
        calls["carried"] += out is not None
        return out

    monkeypatch.setattr(Mesh, "carried_to", carry)
    monkeypatch.setattr(runner, "_WARM", set())
    runner.warm_up("channel-sequence", PlannerConfig())
    assert calls["_kinetic_update"] > 0 and calls["_exact_rounds"] > 0 and calls["carried"] > 0


def test_a_scenario_whose_meta_cannot_be_digested_is_refused_by_name(tmp_path):
    # Was: Python's TypeError (keys of text beside numbers cannot be sorted) and RecursionError, from json.
    from dataclasses import replace

    deep: list = []
    for _ in range(100_000):
        deep = [deep]
    base = synthetic_scenarios([0])[0]
    assert len(runner.scenario_digest(base)) == 32
    assert runner.scenario_digest(replace(base, meta={"ids": {1, 2}})) != runner.scenario_digest(base)  # as str
    for meta in ({1: "a", "b": 2}, {"deep": deep}):
        with pytest.raises(InvalidConfigError, match=rf"scenario {base.name!r}: its meta cannot be read for its "):
            runner.scenario_digest(replace(base, meta=meta))
        with pytest.raises(InvalidConfigError, match="its meta cannot be read"):
            run_benchmark([replace(base, meta=meta)], ["astar"], out=tmp_path / "out", jobs=1)
        assert not (tmp_path / "out").exists()
