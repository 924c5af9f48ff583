"""The search stage alone: each channel-sequence plan's own searches re-run on their meshes, and its dual nodes.

Usage::

    python benchmarks/bench_search.py [--scenes synthetic,road,district-5000] [--seeds 0-4] [--repeat 15]

For every segment of every plan (default configuration) the script runs the segment's search again
(``search.find_channel`` on the segment's mesh, from its start triangle to the goal's, Timed A* at the ego's speed),
``--repeat`` times, and sums the fastest run of each search per plan: the compiled core with its dual nodes and
portal tests, warm, without the host's stalls that a plan's p50 takes in. It checks that each search finds the
plan's channel again. Then the Target Attraction Principle's dual node of every triangle of those meshes
(``Mesh.dual_positions``), fastest of ``--repeat``, in ns per triangle.
"""

from __future__ import annotations

import argparse

import numpy as np

import topochannel as tc
from topochannel.search import TimedStrategy, find_channel
from topochannel.synthetic import parse_seeds

from _args import positive_int, run
from _timing import run_times
from scenes import make


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="synthetic,road,district-5000")
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--repeat", type=positive_int, default=15,
                    help="runs of each search, and of each mesh's dual nodes")
    args = ap.parse_args()
    cfg = tc.PlannerConfig()
    print(f"{'scene':<16} {'plans':>5} {'searches':>8} {'expansions':>10} {'search ms/plan':>14} "
          f"{'dual ns/triangle':>16}")
    for name in args.scenes.split(","):
        plans = searches = expansions = 0
        search_s, dual_s, dual_n = 0.0, 0.0, 0
        for seed in parse_seeds(args.seeds):
            scene, ego, goal = make(name, seed)
            plan = tc.plan(scene, ego, goal, method="channel-sequence", config=cfg)
            plans += 1
            extra = ego.radius + cfg.padding
            strategy = TimedStrategy(2 * extra, ego.speed, plan.velocities)
            seen = set()
            for seg in plan.segments:
                if id(seg.channel) in seen:
                    continue
                seen.add(id(seg.channel))
                tris = seg.channel.triangles

                def run(seg=seg, tris=tris):
                    return find_channel(seg.mesh, seg.start, goal, int(tris[0]), int(tris[-1]), strategy,
                                        cfg.max_expansions, extra)

                again = run()
                if not np.array_equal(again.triangles, tris):
                    raise SystemExit(f"{name} seed {seed}: the search found another channel than the plan's")
                searches += 1
                expansions += again.expansions
                search_s += float(run_times(run, args.repeat).min())
                dual_s += float(run_times(lambda seg=seg: seg.mesh.dual_positions(goal, extra), args.repeat).min())
                dual_n += seg.mesh.n_triangles
        print(f"{name:<16} {plans:>5} {searches:>8} {expansions / max(searches, 1):>10.0f} "
              f"{1e3 * search_s / plans:>14.3f} {1e9 * dual_s / max(dual_n, 1):>16.0f}")


if __name__ == "__main__":
    run(main, "bench_search.py")
