"""Time of one triangulation by each backend, from the synthetic road to 100 000 nodes.

Usage::

    python benchmarks/bench_triangulate.py [--seeds 0-2] [--repeat 7]
        [--scenes synthetic,road,district-1000,district-5000,district-20000,random-100000,parabola-20000]

For each scene (``benchmarks/scenes.py``; ``random-N`` is N points uniform in a square of 4 m^2 per point,
``parabola-N`` N points on y = x^2 / 100 for x uniform in [-100, 100] m, all on the hull) and
backend it prints the minimum and the median time of the backend's own call on the points a plan triangulates
(the scene's nodes and the four helper corners; no ``Mesh`` wrapper), the speed-up over scipy's Qhull at the
median, and how many of the backend's own triangles differ from Qhull's (co-circular quads, where each backend has
its own diagonal, and nearly co-circular ones, where Qhull rounds); a ``Mesh`` settles both, so that its triangles
are the same whichever backend made them.
The triangle backend is left out when its optional package is not installed.
"""

from __future__ import annotations

import argparse
import importlib.util
import re

import numpy as np

import topochannel as tc
from topochannel.mesh import _backend_mesh
from topochannel.planner import plan_points
from topochannel.synthetic import parse_seeds

from _args import positive_int, run
from _timing import row_triangles, run_times, triangulator
from scenes import make


def points_of(name: str, seed: int, cfg: tc.PlannerConfig) -> np.ndarray:
    if re.fullmatch(r"random-[0-9]+", name):
        n = int(name.split("-", 1)[1])
        side = float(np.sqrt(4.0 * n))
        return np.random.default_rng(seed).uniform(0.0, side, (n, 2))
    if re.fullmatch(r"parabola-[0-9]+", name):
        x = np.random.default_rng(seed).uniform(-100.0, 100.0, int(name.split("-", 1)[1]))
        return np.column_stack([x, x * x / 100.0])
    if name.startswith(("random-", "parabola-")):
        raise tc.InvalidConfigError(f"unknown scene {name!r}: random-N and parabola-N take N, a whole number")
    return plan_points(make(name, seed)[0], cfg)


def triangles(points: np.ndarray, backend: str) -> set:
    """The backend's own triangles (before a ``Mesh`` settles them), as sorted node-id triples."""
    return row_triangles(_backend_mesh(points, backend)[0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="synthetic,road,district-1000,district-5000,district-20000,random-100000,"
                                        "parabola-20000")
    ap.add_argument("--seeds", default="0-2")
    ap.add_argument("--repeat", type=positive_int, default=7, help="triangulations per scene, seed and backend")
    args = ap.parse_args()
    cfg = tc.PlannerConfig()
    backends = [b for b in tc.config.MESH_BACKENDS if b != "triangle" or importlib.util.find_spec("triangle")]
    for b in backends:  # warm-up: compile and load
        triangulator(points_of("synthetic", 0, cfg), b)()
    print(f"{'scene':<15} {'nodes':>7} {'backend':<12} {'min ms':>9} {'median ms':>10} {'vs scipy':>9} "
          f"{'differ from Qhull':>18}")
    for name in args.scenes.split(","):
        sets = [points_of(name, s, cfg) for s in parse_seeds(args.seeds)]
        qhull = [triangles(p, "scipy") for p in sets]
        medians = {}
        for b in backends:
            times = np.array([run_times(triangulator(p, b), args.repeat) for p in sets])
            medians[b] = float(np.median(times, axis=1).mean())
            differ = [len(triangles(p, b) ^ q) // 2 for p, q in zip(sets, qhull)]
            print(f"{name:<15} {len(sets[0]):>7} {b:<12} {times.min(axis=1).mean() * 1e3:9.2f} "
                  f"{medians[b] * 1e3:10.2f} {medians['scipy'] / medians[b]:9.2f} "
                  f"{np.mean(differ):8.1f} of {len(qhull[0]):<7}")


if __name__ == "__main__":
    run(main, "bench_triangulate.py")
