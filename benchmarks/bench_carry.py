"""Time of a warm start's carry: the last cycle's present mesh carried to the next cycle's positions by flips
(``Mesh.carried_to``), against a new triangulation of the same points.

Usage::

    python benchmarks/bench_carry.py [--scenes road,district-1000,district-5000,district-20000] [--seeds 0-4]
                                     [--cycles 5] [--period 0.1] [--repeat 5]

For each (scene, seed) it plans once, then for each of ``--cycles`` cycles carries the last plan's present mesh to
the scene advanced by one more period (each node moved by its velocity, as ``bench_plan.py --loop`` does) and plans
there with it. Each carry runs ``--repeat`` times; its fastest run counts. It prints, per scene, the carries timed,
the triangles per mesh, the share of carries whose old triangles turned over at the new positions (then the
motion is followed by certificate flips, the hull's nodes first: ``followed``), the mean and largest time of a
carry, the mean time of a new mesh of the same points by the same backend (``Mesh``, its settling included) and the
ratio of the two, and the carries that gave None (a node left the hull, a triangle turned over in the hull's move,
the flips passed their bound: the planner then triangulates; their time is counted too); and checks that every other
carry gives the new mesh's triangles.
"""

from __future__ import annotations

import argparse

import numpy as np

import topochannel as tc
from topochannel.planner import plan_points
from topochannel.predicates import orient2d
from topochannel.synthetic import parse_seeds

from _args import positive_int, positive_seconds, run
from _timing import advanced, row_triangles, run_times
from scenes import make


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="road,district-1000,district-5000,district-20000")
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--cycles", type=positive_int, default=5, help="carries per seed")
    ap.add_argument("--period", type=positive_seconds, default=0.1, help="s between cycles (0.1: a 10 Hz loop)")
    ap.add_argument("--repeat", type=positive_int, default=5,
                    help="runs of each carry and each new mesh (the fastest counts)")
    args = ap.parse_args()
    cfg = tc.PlannerConfig()
    print(f"{'scene':<15} {'carries':>7} {'triangles':>9} {'followed':>8} {'carry ms':>8} {'max ms':>7} "
          f"{'new mesh ms':>11} {'carry / new':>11} {'gave None':>9}")
    for name in args.scenes.split(","):
        carry, fresh, followed, tris, none = [], [], [], [], 0
        for seed in parse_seeds(args.seeds):
            scene, ego, goal = make(name, seed)
            last = tc.plan(scene, ego, goal, config=cfg)
            for k in range(1, args.cycles + 1):
                here = advanced(scene, k * args.period)
                points = plan_points(here, cfg)
                old = last.mesh
                s = old.simplices
                followed.append(not np.all(orient2d(points[s[:, 0]], points[s[:, 1]], points[s[:, 2]]) > 0))
                carried = old.carried_to(points)
                new = tc.Mesh(points, old.radii, old.walls, backend=cfg.mesh_backend)
                none += carried is None
                if carried is not None and row_triangles(carried.simplices) != row_triangles(new.simplices):
                    raise SystemExit(f"{name} seed {seed} cycle {k}: the carry did not give the new mesh")
                carry.append(run_times(lambda: old.carried_to(points), args.repeat).min())
                fresh.append(run_times(lambda: tc.Mesh(points, old.radii, old.walls, backend=cfg.mesh_backend),
                                       args.repeat).min())
                tris.append(len(s))
                last = tc.plan(here, ego, goal, config=cfg, previous=last)
        c, f = np.array(carry), np.array(fresh)
        print(f"{name:<15} {len(c):>7} {np.mean(tris):>9.0f} {np.mean(followed):>8.0%} {c.mean() * 1e3:>8.2f} "
              f"{c.max() * 1e3:>7.2f} {f.mean() * 1e3:>11.2f} {c.mean() / f.mean():>11.2f} {none:>9}")


if __name__ == "__main__":
    run(main, "bench_carry.py")
