"""Compile time of the compiled kernels, apart from planning time.

Usage::

    python benchmarks/bench_compile.py

The kernels are compiled by numba on first use and cached on disk next to the modules (``cache=True``). This script
runs one plan per method in a fresh process twice: first with an empty cache directory (``NUMBA_CACHE_DIR``), which
compiles every kernel a plan reaches, then with that cache filled, which only loads them. It prints both wall times,
import included, and their difference: the one-off compile cost a fresh install pays.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

SNIPPET = """
import topochannel as tc
from topochannel.examples import road_scene
scene, ego, goal = road_scene(1)  # on seed 0 two methods find no channel: their plans would skip most kernels
for method in tc.config.METHODS:
    tc.plan(scene, ego, goal, method=method)
"""


def run(cache: str) -> float:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", SNIPPET], check=True, env=env)
    return time.perf_counter() - t0


def main() -> None:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()  # no options; --help says so
    with tempfile.TemporaryDirectory() as cache:
        cold = run(cache)
        warm = run(cache)
    print(f"first plan per method, empty cache:  {cold:6.2f} s (import, compile, plan)")
    print(f"first plan per method, filled cache: {warm:6.2f} s (import, load, plan)")
    print(f"compile cost of a fresh install:     {cold - warm:6.2f} s")


if __name__ == "__main__":
    main()
