"""Planning latency against scene size, with the triangulation floor.

Usage::

    python benchmarks/bench_scaling.py [--sizes 390,1000,5000,20000] [--repeat 5] [--methods ...]

For each size the ~440-node road of ``bench_plan.py`` is set in a district of that many nodes (the ego's route does
not grow with the size, see :func:`scaled_scene`). Prints, per method: p50 and p99 of the time per plan, mean time per stage, segments per plan,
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
    """The ~440-node road of ``bench_plan.py`` (100 m, 10 m wide, 55 pedestrians, boundary nodes every 0.6 m) in a
    district of about ``n_nodes`` nodes: the rest are scattered beside the road at about 4 m^2 each, 14% of them
    walking (0.5 m/s standard deviation per axis), the others static. The ego's route stays the same 98 m, so what
    grows with N is the mesh, not the search."""
    scene, ego, goal = road_scene(seed, n_pedestrians=55, length=100.0, width=10.0, spacing=0.6)
    extra = n_nodes - scene.n
    if extra <= 0:
        return scene, ego, goal
    rng = np.random.default_rng(10_000 + seed)
    side = max(130.0, float(np.sqrt(4.0 * (extra + scene.n) + 130.0 * 40.0)))
    cx, cy = 50.0, 5.0
    pos = np.empty((0, 2))
    while len(pos) < extra:
        cand = rng.uniform([cx - side / 2, cy - side / 2], [cx + side / 2, cy + side / 2], (2 * extra, 2))
        off_road = (cand[:, 1] < -3.0) | (cand[:, 1] > 13.0) | (cand[:, 0] < -5.0) | (cand[:, 0] > 105.0)
        pos = np.vstack([pos, cand[off_road]])
    pos = pos[:extra]
    vel = np.where(rng.random((extra, 1)) < 0.14, rng.normal(0.0, 0.5, (extra, 2)), 0.0)
    lo = np.minimum(scene.area[:2], pos.min(axis=0))
    hi = np.maximum(scene.area[2:], pos.max(axis=0))
    big = tc.Scene(np.vstack([scene.positions, pos]), np.vstack([scene.velocities, vel]),
                   np.concatenate([scene.radii, np.full(extra, 0.3)]),
                   list(scene.kinds) + ["dynamic"] * extra, area=np.concatenate([lo, hi]), walls=scene.walls)
    return big, ego, goal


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
    ap.add_argument("--sizes", default="440,1000,5000,20000")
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
