"""Time per plan for each method, beside the triangulation floor, from the synthetic road to 20 000 nodes.

Usage::

    python benchmarks/bench_plan.py [--scenes synthetic,road,district-1000,district-5000,district-20000]
                                    [--seeds 0-4] [--repeat 5] [--event-mode exact] [--backend incremental]
                                    [--planner KEY=VALUE ...] [--loop PERIOD] [--warm-start]

Scenes are described in ``benchmarks/scenes.py``. For each scene and method it prints p50 and p99 of the wall time
per plan, ``min`` (each seed's fastest plan, averaged over the seeds: the figure a busy host moves least, for
comparing two versions of the code), the ratio of channel-sequence's p50 to A*'s, the floor (the median time of one
Delaunay triangulation of the same points by the same backend, measured in the same run) and the ratio p50 / floor,
the segments per plan, the share of plans with a path the ego can drive (``ok``: a plan that finds no channel is
fast and fails) and the mean time per stage. Under each scene, channel-sequence's present mesh and searches (a
search per segment, each mesh's wall tests included) over A*'s mean plan: the ratio to A* it would have if its
transmission, events, predicted meshes, anchors and funnel cost nothing; and its mean plan over its mean number of
segments, against the same (a plan of K segments makes K searches where A* makes one). Then, per method, the
exponent of a power-law fit of p50 against the node count over the district scenes, and the peak memory
(tracemalloc) of one channel-sequence plan on the largest scene. Compile time of the kernels is measured apart, by
``benchmarks/bench_compile.py``.

``--loop 0.1`` times a planner in a 10 Hz loop instead: plan k is on the scene advanced by k periods (each node
moved by its velocity); ``--warm-start`` gives each plan the last one (``plan(..., previous=...)``), so that the
present mesh is carried on by flips where it can be. The floor stays one triangulation of the first scene's points.
"""

from __future__ import annotations

import argparse
import tracemalloc

import numpy as np

import topochannel as tc
from topochannel.synthetic import parse_seeds

from _args import positive_int, positive_seconds, run
from _timing import floor_time, stage_text, time_plans
from scenes import make


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="synthetic,road,district-1000,district-5000,district-20000")
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--repeat", type=positive_int, default=5, help="plans per scene and method")
    ap.add_argument("--event-mode", default="exact", choices=tc.config.EVENT_MODES)
    ap.add_argument("--backend", default=tc.PlannerConfig().mesh_backend, choices=tc.config.MESH_BACKENDS,
                    help="triangulation backend of every method and of the floor (default incremental, the built-in "
                         "Bowyer-Watson; scipy: Qhull; triangle: optional package)")
    ap.add_argument("--planner", action="append", metavar="KEY=VALUE",
                    help="another PlannerConfig field, e.g. --planner max_segments=4 (repeatable)")
    ap.add_argument("--loop", type=positive_seconds, metavar="PERIOD", default=None,
                    help="plan as a loop at this period (s): each plan on the scene advanced by one more period, "
                         "e.g. 0.1 for 10 Hz")
    ap.add_argument("--warm-start", action="store_true",
                    help="give each plan the last one (plan(..., previous=...)): with --loop, a warm-started loop; "
                         "alone, the same scene again, with nothing to flip")
    args = ap.parse_args()
    cfg = tc.PlannerConfig.from_strings(args.planner).replace(event_mode=args.event_mode, mesh_backend=args.backend)
    seeds = parse_seeds(args.seeds)
    print(f"{'scene':<15} {'nodes':>6} {'method':<17} {'p50 ms':>8} {'p99 ms':>8} {'min ms':>8} {'vs A*':>6} "
          f"{'floor ms':>8} {'ratio':>6} {'segs':>5} {'ok':>5}  stages (mean ms)")
    p50s: dict[str, list[tuple[int, float]]] = {}
    largest = None
    for name in args.scenes.split(","):
        items = [make(name, s) for s in seeds]
        nodes = int(np.mean([s.n for s, _, _ in items]))
        floor = float(np.mean([floor_time(s, cfg, args.repeat) for s, _, _ in items]))
        rows = {}
        for method in tc.config.METHODS:
            rows[method] = time_plans(items, method, cfg, args.repeat, args.loop, args.warm_start)
        base = np.percentile(rows["astar"][0], 50)
        for method, (t, segs, stages, usable) in rows.items():
            p50 = np.percentile(t, 50)
            if name.startswith("district-"):
                p50s.setdefault(method, []).append((nodes, p50))
            fastest = t.reshape(len(items), args.repeat).min(axis=1).mean()
            print(f"{name:<15} {nodes:>6} {method:<17} {p50 * 1e3:8.2f} {np.percentile(t, 99) * 1e3:8.2f} "
                  f"{fastest * 1e3:8.2f} {p50 / base:6.2f} {floor * 1e3:8.2f} {p50 / floor:6.1f} "
                  f"{np.mean(segs):5.1f} {np.mean(usable):5.0%}  {stage_text(stages)}")
        cs, astar = rows["channel-sequence"][2], rows["astar"][2]
        searched = (np.mean(cs["triangulation"]) + np.mean(cs.get("search", 0.0))) / np.mean(astar["total"])
        per_segment = np.mean(cs["total"]) / max(np.mean(rows["channel-sequence"][1]), 1.0) / np.mean(astar["total"])
        print(f"{'':<22} channel-sequence's present mesh and searches alone: {searched:.2f} times A*'s mean plan; "
              f"its mean plan per segment: {per_segment:.2f} times")
        if largest is None or nodes > largest[0]:
            largest = (nodes, items[0])
    for method, pts in p50s.items():
        if len(pts) >= 2:
            x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
            print(f"{method}: p50 grows as N^{np.polyfit(x, y, 1)[0]:.2f} from {pts[0][0]} to {pts[-1][0]} nodes")
    nodes, (scene, ego, goal) = largest
    tracemalloc.start()
    tc.plan(scene, ego, goal, config=cfg)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    print(f"peak memory of one channel-sequence plan at {scene.n} nodes: {peak / 2**20:.1f} MiB (tracemalloc)")


if __name__ == "__main__":
    run(main, "bench_plan.py")
