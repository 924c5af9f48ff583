"""Time and peak memory of one plan per method on a large random scene (default 100 000 moving nodes).

    python benchmarks/large_scene.py [N] [--max-expansions K] [--backend incremental]

Prints one line per method: status, segments, expansions, seconds per stage, and the process's peak resident
memory. Figures depend on the machine and its load.
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

import topochannel as tc
from topochannel.examples import road_scene

from _args import non_negative_int, positive_int, run


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", type=positive_int, nargs="?", default=100_000, help="number of nodes (default 100000)")
    ap.add_argument("--max-expansions", type=non_negative_int, default=tc.PlannerConfig().max_expansions)
    ap.add_argument("--seed", type=non_negative_int, default=0)
    ap.add_argument("--backend", default=tc.PlannerConfig().mesh_backend, choices=tc.config.MESH_BACKENDS,
                    help="triangulation backend")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    side = np.sqrt(args.n) * 3.0  # about 9 m^2 per node
    scene = tc.Scene(rng.uniform(0, side, (args.n, 2)), rng.normal(0, 0.5, (args.n, 2)), np.full(args.n, 0.3),
                     ["dynamic"] * args.n, area=[0, 0, side, side])
    ego, goal = tc.Ego([1.0, 1.0], 2.0, 0.5), [side - 1, side - 1]
    cfg = tc.PlannerConfig(max_expansions=args.max_expansions, mesh_backend=args.backend)
    print(f"{args.n} nodes, {side:.0f} m square, max_expansions={args.max_expansions}, backend {args.backend}")
    for method in tc.config.METHODS:  # untimed, on a small scene: a process's first plan loads the kernels
        tc.plan(*road_scene(1), method=method, config=cfg)
    for method in tc.config.METHODS:
        t0 = time.perf_counter()
        p = tc.plan(scene, ego, goal, method=method, config=cfg)
        stages = ", ".join(f"{k} {v:.2f}" for k, v in p.timings.items())
        print(f"{method:>16}: {p.status.value:<14} segments {len(p.segments)} expansions {p.expansions:>6} "
              f"wall {time.perf_counter() - t0:6.2f} s ({stages})")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak resident memory {peak:.0f} MB")


if __name__ == "__main__":
    run(main, "large_scene.py")
