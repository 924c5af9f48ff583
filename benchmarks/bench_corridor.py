"""What a local planner pays for its constraints: a corridor of each plan's segments, and each of its forms.

Usage::

    python benchmarks/bench_corridor.py [--scenes synthetic,road,district-5000,district-20000] [--seeds 0-4]
                                        [--steps 20] [--repeat 5] [--method channel-sequence]

For each scene and seed the script makes one plan (channel-sequence, or ``--method``), then times, at ``--steps``
times spread over its segments' windows (as an MPC over the plan's horizon would ask,
``plan.corridor(plan.segment_at(t), t)``): the corridor itself, its half-planes, a point test of 100 points, the
discs that reach into it, the shapely polygon and the free space (the ego's radius plus padding as clearance; a new
corridor each time, so that nothing cached counts). Each is the fastest of ``--repeat`` calls; the table gives the
mean over all the times in us (the discs, polygon and free space with the corridor's own time), with the triangles
per corridor, and a plan's own time for comparison.
"""

from __future__ import annotations

import argparse

import numpy as np

import topochannel as tc
from topochannel.synthetic import parse_seeds

from _args import positive_int, run
from _timing import fastest
from scenes import make


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="synthetic,road,district-5000,district-20000")
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--steps", type=positive_int, default=20, help="times per plan, spread over its windows")
    ap.add_argument("--repeat", type=positive_int, default=5, help="calls of each (the fastest counts)")
    ap.add_argument("--method", default="channel-sequence", choices=tc.config.METHODS,
                    help="the planner (astar: one segment along the whole route, the longest corridors)")
    args = ap.parse_args()
    cfg = tc.PlannerConfig()
    print(f"{'scene':<16} {'nodes':>6} {'corridors':>9} {'triangles':>9} {'corridor us':>11} {'halfplanes us':>13} "
          f"{'contains us':>11} {'discs us':>8} {'polygon us':>10} {'free space us':>13} {'plan us':>9}")
    rng = np.random.default_rng(0)
    for name in args.scenes.split(","):
        rows, plan_s = [], []
        for seed in parse_seeds(args.seeds):
            scene, ego, goal = make(name, seed)
            tc.plan(scene, ego, goal, method=args.method, config=cfg)  # kernels loaded outside the timing
            plan_s.append(fastest(lambda: tc.plan(scene, ego, goal, method=args.method, config=cfg), args.repeat))
            p = tc.plan(scene, ego, goal, method=args.method, config=cfg)
            if not p.segments:
                continue
            end = p.segments[-1].t_end if np.isfinite(p.segments[-1].t_end) else p.segments[-1].t_start
            for t in np.linspace(0.0, end, args.steps):
                j = p.segment_at(t)
                c = p.corridor(j, t)
                lo, hi = c.vertices.reshape(-1, 2).min(0), c.vertices.reshape(-1, 2).max(0)
                probe = rng.uniform(lo, hi, size=(100, 2))
                clearance = ego.radius + cfg.padding
                rows.append((len(c.nodes),
                             fastest(lambda: p.corridor(j, t), args.repeat),
                             fastest(c.halfplanes, args.repeat),
                             fastest(lambda: c.contains(probe), args.repeat),
                             fastest(lambda: p.corridor(j, t).discs(clearance), args.repeat),
                             fastest(lambda: p.corridor(j, t).polygon(), args.repeat),
                             fastest(lambda: p.corridor(j, t).free_space(clearance), args.repeat)))
        if not rows:
            print(f"{name:<16} no plan with segments")
            continue
        a = np.array(rows)
        m = a.mean(axis=0)
        print(f"{name:<16} {scene.n:>6} {len(a):>9} {m[0]:>9.1f} {1e6 * m[1]:>11.1f} {1e6 * m[2]:>13.1f} "
              f"{1e6 * m[3]:>11.1f} {1e6 * m[4]:>8.1f} {1e6 * m[5]:>10.1f} {1e6 * m[6]:>13.1f} "
              f"{1e6 * np.mean(plan_s):>9.0f}")


if __name__ == "__main__":
    run(main, "bench_corridor.py")
