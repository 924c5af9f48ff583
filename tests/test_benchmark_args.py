"""The benchmark scripts' shared command-line pieces (benchmarks/_args.py, benchmarks/scenes.py): what no run can
use is refused in one line, without a traceback."""

import argparse
import subprocess
import sys
from pathlib import Path

import pytest

import topochannel as tc

BENCHMARKS = Path(__file__).parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))
_args = pytest.importorskip("_args", reason="benchmarks/_args.py is not beside the tests")
scenes = pytest.importorskip("scenes", reason="benchmarks/scenes.py is not beside the tests")


def test_argument_types_take_what_a_run_can_use_and_name_what_it_cannot():
    assert _args.positive_int("3") == 3 and _args.non_negative_int("0") == 0
    assert _args.positive_seconds("0.1") == 0.1
    for kind, text, word in ((_args.positive_int, "0", "must be at least 1"),
                             (_args.positive_int, "2.5", "is not a whole number"),
                             (_args.non_negative_int, "-1", "must be at least 0"),
                             (_args.positive_seconds, "-0.1", "must be a finite time > 0 s"),
                             (_args.positive_seconds, "nan", "must be a finite time > 0 s"),
                             (_args.positive_seconds, "inf", "must be a finite time > 0 s"),
                             (_args.positive_seconds, "x", "is not a number of seconds")):
        with pytest.raises(argparse.ArgumentTypeError, match=word):
            kind(text)


def test_scene_names_of_none_are_the_librarys_refusal():
    assert scenes.make("synthetic", 0)[0].n > 0
    for name in ("foo", "district-abc", "district-", "district-1e3", "road-2"):
        with pytest.raises(tc.InvalidConfigError, match="unknown scene"):
            scenes.make(name, 0)


def test_run_prints_a_refusal_as_one_line():
    def refuses():
        raise tc.InvalidConfigError("seeds: 'x' is not a seed")

    with pytest.raises(SystemExit, match="^bench_x.py: seeds: 'x' is not a seed$"):
        _args.run(refuses, "bench_x.py")

    def interrupted():
        raise KeyboardInterrupt

    with pytest.raises(SystemExit) as stop:
        _args.run(interrupted, "bench_x.py")
    assert stop.value.code == 130


@pytest.mark.parametrize("argv, status, line", [
    (["--repeat", "0"], 2, "bench_plan.py: error: argument --repeat: '0' must be at least 1"),
    (["--loop", "-0.1"], 2, "bench_plan.py: error: argument --loop: '-0.1' must be a finite time > 0 s"),
    (["--scenes", "foo", "--repeat", "1"], 1, "bench_plan.py: unknown scene 'foo'"),
])
def test_a_benchmark_script_refuses_bad_arguments_without_a_traceback(argv, status, line):
    done = subprocess.run([sys.executable, str(BENCHMARKS / "bench_plan.py"), *argv], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == status
    assert "Traceback" not in done.stderr and done.stderr.strip().splitlines()[-1].startswith(line)


def test_bench_compile_answers_help_without_compiling():
    # It takes no options; --help once ran the whole measurement (over a minute of compiling) instead.
    done = subprocess.run([sys.executable, str(BENCHMARKS / "bench_compile.py"), "--help"], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0 and done.stdout.startswith("usage: bench_compile.py")
    done = subprocess.run([sys.executable, str(BENCHMARKS / "bench_compile.py"), "--repeat", "2"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "unrecognized arguments: --repeat 2" in done.stderr
