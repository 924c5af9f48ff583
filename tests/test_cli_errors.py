"""The command line: malformed input gives one line on stderr and exit status 2, never a traceback."""

import json
import os
import subprocess
import sys

import pytest

from topochannel.cli import main


@pytest.mark.parametrize("argv, words", [
    (["demo", "--seed", "abc"], "invalid int value: 'abc'"),
    (["demo", "--seed", "-5"], "--seed must be >= 0"),
    (["demo", "--method", "bogus"], "invalid choice: 'bogus'"),
    (["demo", "--event-mode", "fast"], "invalid choice: 'fast'"),
    (["demo", "--backend", "cgal"], "invalid choice: 'cgal'"),
    (["bogus"], "invalid choice: 'bogus'"),
    (["show", "NOFILE.json", "--out", "x.png"], "No such file or directory"),
    (["show", "--synthetic", "0", "--time", "nan", "--out", "x.png"], "time: must be finite"),
    (["show", "--synthetic", "0", "--method", "nope", "--out", "x.png"], "method='nope' is not valid"),
    (["scenarios", "ethucy", "--data-root", "/nonexistent", "--out", "out"], "/nonexistent"),
    (["bench", "synthetic", "--seeds", "0", "--methods", "astar,astar", "--out", "o"], "each method once"),
    (["bench", "synthetic", "--seeds", "0", "--methods", ",", "--out", "o"], "methods: give at least one of"),
    (["show", "--synthetic", "-1", "--out", "x.png"], "--synthetic must be a seed >= 0, got -1"),
    (["animate", "--synthetic", "0", "--duration", "0", "--out", "x.gif"], "duration must be a finite number > 0 s"),
    # Agg died of SIGFPE below about 1 dpi, fonts failed below 5 and memory ran out at 1e5
    (["show", "--synthetic", "0", "--dpi", "0.5", "--out", "x.png"], "dpi must be between 20 and 2000, got 0.5"),
    (["show", "--synthetic", "0", "--dpi", "1e5", "--out", "x.png"], "dpi must be between 20 and 2000"),
    (["show", "--synthetic", "0", "--dpi", "inf", "--out", "x.png"], "dpi must be between 20 and 2000, got inf"),
    # a value that reads as a negative number is the option's value (argparse said "expected one argument")
    (["show", "--synthetic", "0", "--dpi", "-inf", "--out", "x.png"], "dpi must be between 20 and 2000, got -inf"),
    (["show", "--synthetic", "0", "--dpi", "-1e3", "--out", "x.png"], "dpi must be between 20 and 2000, got -1000"),
    (["show", "--synthetic", "0", "--time", "-NaN", "--out", "x.png"], "time: must be finite"),
    # an option the subcommand does not take points to that subcommand's help (it pointed to the top level's)
    (["bench", "nuscenes", "--fps", "3", "--out", "o"],
     "unrecognized arguments: --fps 3 (see topochannel bench nuscenes --help)"),
    (["demo", "--bogus"], "unrecognized arguments: --bogus (see topochannel demo --help)"),
    # a GIF holds a frame's time in centiseconds, to 655 s: PIL's OverflowError past it
    (["animate", "--synthetic", "0", "--duration", "0.2", "--fps", "0.001", "--no-progress", "--out", "x.gif"],
     "fps must be between 1/600 and 1000 frames per second, got 0.001"),
    # checked before the simulation, which ran first and then said fps
    (["animate", "--synthetic", "0", "--every", "7000", "--no-progress", "--out", "x.gif"],
     "every=7000 steps of 0.1 s is a frame every 700 s in real time"),
    # the step count (a 300-digit number was printed), and a duration under a step (it said max_cycles=0)
    (["animate", "--synthetic", "0", "--duration", "1e300", "--out", "x.gif"],
     "duration 1e+300 s is 1e+301 steps of 0.1 s; at most 100000"),
    (["animate", "--synthetic", "0", "--duration", "1e-320", "--out", "x.gif"],
     "duration 9.99989e-321 s is shorter than one step of 0.1 s"),
    # Python's int reads 1_0 as 10
    (["bench", "synthetic", "--seeds", "1_0", "--out", "o"], "seeds: '1_0' is not a seed or a range"),
    # an empty path wrote into the current folder, an empty address ran locally
    (["bench", "synthetic", "--seeds", "0", "--out", ""], "argument --out: must not be empty"),
    (["bench", "synthetic", "--seeds", "0", "--scheduler", "", "--out", "o"],
     "argument --scheduler: must not be empty"),
    (["show", "", "--out", "x.png"], "argument scenario: must not be empty"),
])
def test_bad_arguments_give_one_line_and_status_2(argv, words, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "error" in err and words in err
    assert "Traceback" not in err
    assert not (tmp_path / "x.png").exists()


@pytest.mark.parametrize("content, words", [
    ("{", "not valid JSON"),
    ("[]", "$: must be a JSON object"),
    ('{"format": "topochannel.scenario", "version": 9}', "version 9 is not supported"),
])
def test_bad_scenario_files_give_one_line_naming_the_file(content, words, capsys, tmp_path):
    f = tmp_path / "BADFILE.json"
    f.write_text(content)
    assert main(["show", str(f), "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "BADFILE.json" in err and words in err


@pytest.mark.skipif(not os.path.exists("/proc/self/mem"), reason="needs /proc/self/mem, whose read fails")
def test_a_read_that_fails_after_the_open_names_the_file(capsys, tmp_path):
    """/proc/self/mem opens, and its first read fails with EIO: Python's error then names no file, and the line
    said only "[Errno 5] Input/output error"."""
    assert main(["show", "/proc/self/mem", "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err == "topochannel: error: [Errno 5] Input/output error: '/proc/self/mem'\n"


@pytest.mark.skipif(sys.platform == "win32", reason="named pipes, /dev/zero and rlimits are POSIX")
def test_a_scenario_path_that_is_a_pipe_or_a_device_is_refused_before_it_is_read(tmp_path):
    """A named pipe once blocked `show` until killed, and /dev/zero read until memory ran out: run in a process of
    its own, with a time limit and 2 GiB of memory, so that either would fail the test rather than stop the run."""
    import resource

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))

    fifo = tmp_path / "PIPE.json"
    os.mkfifo(fifo)
    for path in (fifo, "/dev/zero"):
        out = subprocess.run([sys.executable, "-m", "topochannel.cli", "show", str(path), "--out",
                              str(tmp_path / "x.png")], capture_output=True, text=True, timeout=120,
                             preexec_fn=limit)
        assert out.returncode == 2, out.stderr
        assert out.stderr.count("\n") == 1 and str(path) in out.stderr and "not a regular file" in out.stderr


def test_nan_field_in_a_scenario_file_names_its_json_path(capsys, tmp_path):
    from topochannel.formats import scenario_to_dict
    from topochannel.synthetic import synthetic_scenario

    d = scenario_to_dict(synthetic_scenario(0))
    f = tmp_path / "nan.json"
    f.write_text(json.dumps(d).replace('"radius": 1.0', '"radius": NaN', 1))
    assert main(["show", str(f), "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "ego.radius: must be a finite number" in err


def test_the_installed_command_prints_no_traceback(tmp_path):
    r = subprocess.run([sys.executable, "-m", "topochannel.cli", "demo", "--seed", "x"], capture_output=True,
                       text=True, cwd=tmp_path, timeout=120)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr


def test_a_scene_past_the_exact_range_names_qhull_without_its_options(capsys, tmp_path):
    """Qhull's message advised "Use option 'Qz'", an option no one calling the command can give."""
    assert main(["show", "--synthetic", "1", "--time=1e300", "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "triangulation of 59 points failed: QH6019" in err
    assert "Use option" not in err and "Qhull is the last resort" in err


def test_a_reader_that_closes_stdout_gets_no_error_line(tmp_path):
    """``topochannel ... | head``: the closed pipe was printed as ``topochannel: error: [Errno 32] Broken pipe``."""
    proc = subprocess.Popen([sys.executable, "-m", "topochannel.cli", "scenarios", "synthetic", "--seeds", "0",
                             "--out", str(tmp_path / "s")], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # before the first line: the child's write finds no reader
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141
    assert err == ""
    assert (tmp_path / "s").is_dir()  # the command ran; only its printing had nowhere to go


def test_a_command_started_with_stdout_closed_runs_without_a_traceback(tmp_path):
    """``topochannel ... >&-``: Python sets ``sys.stdout`` to None, and the final flush was an AttributeError
    traceback with exit status 1 after the command had done its work."""
    proc = subprocess.run([sys.executable, "-m", "topochannel.cli", "scenarios", "synthetic", "--seeds", "0",
                           "--out", str(tmp_path / "s")], stderr=subprocess.PIPE, timeout=120,
                          preexec_fn=lambda: os.close(1))  # the child starts without a stdout
    assert proc.returncode == 0, proc.stderr.decode()
    assert proc.stderr == b""
    assert (tmp_path / "s" / "synthetic-0000.json").is_file()


@pytest.mark.parametrize("argv, words", [
    (["demo", "--seed", "1_0"], "argument --seed: invalid int value: '1_0'"),
    (["show", "--synthetic", "\u0663", "--out", "x.png"], "argument --synthetic: invalid int value: '\u0663'"),
    (["show", "--synthetic", "0", "--dpi", "1_00", "--out", "x.png"], "argument --dpi: invalid float value: '1_00'"),
    (["bench", "synthetic", "--seeds", "0", "--max-cycles", "1_0", "--out", "o"],
     "argument --max-cycles: invalid int value: '1_0'"),
    (["scenarios", "ethucy", "--tasks", "\uff13", "--out", "o"], "argument --tasks: invalid int value"),
])
def test_numbers_on_the_command_line_are_ascii_decimal(argv, words, capsys):
    """Python's int and float read ``1_0`` as 10 and other scripts' digits as numbers: ``--max-cycles 1_0`` ran
    10 cycles, ``--synthetic \u0663`` drew seed 3 (``--seeds`` alone refused them)."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err
