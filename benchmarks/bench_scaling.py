"""Planning latency against scene size, with the triangulation floor.

Usage::

    python benchmarks/bench_scaling.py [--sizes 390,1000,5000,20000] [--repeat 5] [--methods ...]

For each size a road scene is built with about 55 objects per 400 nodes and the rest boundary nodes (road length
grows with the size). Prints, per method: p50 and p99 of the time per plan, mean time per stage, segments per plan,
the floor (one scipy Delaunay triangulation of the same points, measured in the same run) and the ratio
plan / floor; then the exponent of a power-law fit of channel-sequence p50 from 1 000 nodes up, and peak memory
(tracemalloc) of one plan at the largest size.
"""

from __future__ import annotations

import argparse
import time
import tracemalloc

import numpy as np
from scipy.spatial import Delaunay

import topochannel as tc
from topochannel.examples import road_scene
from topochannel.mesh import corner_nodes

from _timing import stage_text, time_plans


def scaled_scene(n_nodes: int, seed: int):
    """A road scene with about ``n_nodes`` nodes: 14% pedestrians, the rest on the two road edges."""
    n_ped = max(10, int(round(0.14 * n_nodes)))
    spacing = 0.6
    length = max(30.0, (n_nodes - n_ped) * spacing / 2.0 - 4.0)
    return road_scene(seed, n_pedestrians=n_ped, length=length, width=10.0, spacing=spacing)


def floor_time(scene, repeat: int) -> float:
    pts = np.vstack([scene.positions, corner_nodes(scene.area, tc.PlannerConfig().corner_margin)])
    best = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        Delaunay(pts)
        best.append(time.perf_counter() - t0)
    return float(np.median(best))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="390,1000,5000,20000")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--seeds", type=int, default=3, help="scenes per size")
    ap.add_argument("--methods", default=",".join(tc.config.METHODS))
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    methods = args.methods.split(",")
    cfg = tc.PlannerConfig()
    print(f"{'nodes':>6} {'method':<17} {'p50 ms':>8} {'p99 ms':>8} {'floor ms':>8} {'ratio':>6} {'segs':>5}  stages")
    p50s = {}
    for n in sizes:
        items = [scaled_scene(n, s) for s in range(args.seeds)]
        floor = np.mean([floor_time(s, args.repeat) for s, _, _ in items])
        nodes = int(np.mean([s.n for s, _, _ in items]))
        for m in methods:
            t, segs, stages = time_plans(items, m, cfg, args.repeat)
            p50s[(m, nodes)] = np.percentile(t, 50)
            st = stage_text(stages)
            print(f"{nodes:>6} {m:<17} {np.percentile(t, 50) * 1e3:8.2f} {np.percentile(t, 99) * 1e3:8.2f} "
                  f"{floor * 1e3:8.2f} {np.percentile(t, 50) / floor:6.1f} {np.mean(segs):5.1f}  {st}")
    for m in methods:
        pts = sorted((n, v) for (mm, n), v in p50s.items() if mm == m and n >= 900)
        if len(pts) >= 2:
            x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
            print(f"{m}: p50 grows as N^{np.polyfit(x, y, 1)[0]:.2f} from {pts[0][0]} to {pts[-1][0]} nodes")
    scene, ego, goal = scaled_scene(sizes[-1], 0)
    tracemalloc.start()
    tc.plan(scene, ego, goal, config=cfg)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    print(f"peak memory of one channel-sequence plan at {scene.n} nodes: {peak / 2**20:.1f} MiB (tracemalloc)")


if __name__ == "__main__":
    main()
