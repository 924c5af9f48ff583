"""Ctrl-C during a benchmark: the finished runs stay on disk, the command exits with one line, and the same command
resumes where it stopped."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

# Enough work that the signal lands while runs remain, however fast one run is or however late a loaded machine lets
# this test see the first: 30 scenarios for each of two methods, about 5 s here, 4 of them after the first run (with
# A* alone it was 1 s, and the signal once came after the command had finished and was exiting).
RUNS = 30
METHODS = ("astar", "channel-sequence")
TOTAL = RUNS * len(METHODS)
CMD = [sys.executable, "-m", "topochannel.cli", "bench", "synthetic", "--seeds", f"0-{RUNS - 1}", "--methods",
       ",".join(METHODS), "--jobs", "1", "--max-cycles", "100", "--no-progress"]


@pytest.mark.skipif(sys.platform == "win32", reason="SIGINT to a child process is POSIX")
def test_ctrl_c_keeps_finished_runs_and_the_command_resumes(tmp_path):
    out = tmp_path / "bench"
    runs = out / "runs.jsonl"
    # The command starts with Ctrl-C's default action, as from a terminal: a shell without job control starts its
    # background jobs with SIGINT ignored, and a Python started so keeps ignoring it (the test run from one did).
    proc = subprocess.Popen(CMD + ["--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONUNBUFFERED": "1"},
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if runs.exists() and runs.read_text().count("\n") >= 1:
            break
        time.sleep(0.05)
    at_signal = runs.read_text().count("\n")
    assert proc.poll() is None and at_signal < TOTAL, "the run finished before it could be interrupted"
    proc.send_signal(signal.SIGINT)
    out_text, err = proc.communicate(timeout=60)
    lines_kept = runs.read_text().count("\n")
    assert proc.returncode == 130, (f"exit {proc.returncode}: {at_signal} run(s) done at the signal, {lines_kept} "
                                    f"kept; {out_text!r}, {err!r}")
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and "interrupted" in lines[0] and "Traceback" not in err
    kept = [json.loads(ln) for ln in runs.read_text().splitlines()]
    assert 1 <= len(kept) < TOTAL
    # The same command finishes the rest without redoing what was kept.
    done = subprocess.run(CMD + ["--out", str(out)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"{TOTAL - len(kept)} run(s) done, {len(kept)} found done" in done.stdout
    final = [json.loads(ln) for ln in runs.read_text().splitlines()]
    assert sorted((r["scenario"], r["method"]) for r in final) == sorted(
        (f"synthetic-{i}", m) for i in range(RUNS) for m in METHODS)
