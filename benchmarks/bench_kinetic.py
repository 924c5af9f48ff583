"""Time of the kinetic updates that plans make, each timed alone: every edge tested, and from a Delaunay mesh.

Usage::

    python benchmarks/bench_kinetic.py [--scenes road,district-1000,district-5000,nuscenes] [--seeds 0-4]
                                       [--repeat 7] [--updates 60]

Plans each (scene, seed) once with channel-sequence (a data set's scenarios: their first cycles in closed loop,
with the warm start) and records the input of every predicted mesh's kinetic
update (``Mesh.moved``). Then each recorded update (at most ``--updates`` per scene, spread over the plans) is run
``--repeat`` times both ways, alternately: with every edge tested (``kinetic_update``'s default, as for rows of
unknown quality) and from a Delaunay mesh (``delaunay_on=mesh.points``, as ``Mesh.moved`` runs it: Lawson's pass
leaves out the edges between untouched triangles of static nodes, and the neighbour check reads the rows flips
changed). Each update's fastest run counts, the figure a busy host moves least. It prints, per scene, the updates
timed, the triangles per mesh, the share of moving nodes (after motion transmission), the mean time of an update
both ways, and the mean time of the same update with no node moving, from the mesh's own points, both ways (every
edge tested: the fixed passes over every edge; from a mesh: what is left of them), and checks that both ways give
the same rows.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import topochannel as tc
from topochannel.datasets import DATASETS
from topochannel.kinetic import kinetic_update
from topochannel.mesh import Mesh
from topochannel.synthetic import parse_seeds

from scenes import make


def recorded_updates(name: str, seeds: list[int]) -> list[tuple]:
    """The inputs (simplices, neighbors, the mesh's points, base, velocities, t_from, t_to, max_due) of every
    kinetic update that channel-sequence plans on the scene's seeds make; for a data set (``nuscenes``, ``ethucy``,
    ``citr``, found as ``topochannel bench`` finds it), those of the first :data:`CYCLES` closed-loop cycles of each
    scenario."""
    out = []
    moved = Mesh.moved

    def record(mesh, base, velocities, t_from, t_to, max_due=None):
        out.append((mesh.simplices.copy(), mesh.neighbors.copy(), mesh.points.copy(), np.array(base),
                    np.array(velocities), t_from, t_to, max_due))
        return moved(mesh, base, velocities, t_from, t_to, max_due)

    Mesh.moved = record
    try:
        if name in DATASETS:
            from topochannel.datasets import load_dataset
            from topochannel.sim import SimConfig, simulate

            for scenario in load_dataset(name):
                simulate(scenario, "channel-sequence", tc.PlannerConfig(), SimConfig(max_cycles=CYCLES))
        else:
            for seed in seeds:
                scene, ego, goal = make(name, seed)
                tc.plan(scene, ego, goal)
    finally:
        Mesh.moved = moved
    return out


CYCLES = 15  # closed-loop cycles per recorded scenario of a data set


def fastest(fn, repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="road,district-1000,district-5000,nuscenes",
                    help="benchmark scenes (benchmarks/scenes.py) or data sets: nuscenes, ethucy, citr")
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--repeat", type=int, default=7, help="runs of each update each way (the fastest counts)")
    ap.add_argument("--updates", type=int, default=60, help="updates timed per scene at most")
    args = ap.parse_args()
    print(f"{'scene':<15} {'updates':>7} {'triangles':>9} {'moving':>6} {'every edge ms':>13} "
          f"{'from a mesh ms':>14} {'less':>5} {'still, every edge':>17} {'still, from a mesh':>18}")
    for name in args.scenes.split(","):
        try:
            updates = recorded_updates(name, parse_seeds(args.seeds))
        except tc.TopochannelError as exc:  # a data set that is not there
            print(f"{name:<15} skipped: {exc}")
            continue
        if not updates:
            print(f"{name:<15} no kinetic updates")
            continue
        updates = updates[:: max(1, -(-len(updates) // args.updates))]
        every = trusted = still_every = still_trusted = 0.0
        for simp, nbr, points, base, vel, t0, t1, max_due in updates:
            def run(b=base, v=vel, on=None, m=max_due):
                return kinetic_update(simp, nbr, b, v, t0, t1, max_due=m, delaunay_on=on)

            a, b = run(), run(on=points)
            if (a is None) != (b is None) or (a is not None and not (np.array_equal(a[0], b[0])
                                                                    and np.array_equal(a[1], b[1]))):
                raise SystemExit(f"{name}: the two ways gave different rows (t {t0} -> {t1})")
            best_every = best_trusted = np.inf
            for _ in range(args.repeat):  # alternately, so that a slow spell of the host hits both
                best_every = min(best_every, fastest(run, 1))
                best_trusted = min(best_trusted, fastest(lambda: run(on=points), 1))
            every += best_every
            trusted += best_trusted
            zero = np.zeros_like(vel)
            still_every += fastest(lambda: run(points, zero, m=None), args.repeat)
            still_trusted += fastest(lambda: run(points, zero, points, None), args.repeat)
        n = len(updates)
        moving = np.mean([(u[4] != 0).any(axis=1).mean() for u in updates])
        tris = np.mean([len(u[0]) for u in updates])
        print(f"{name:<15} {n:>7} {tris:>9.0f} {moving:>6.0%} {every / n * 1e3:>13.3f} "
              f"{trusted / n * 1e3:>14.3f} {1 - trusted / every:>5.0%} {still_every / n * 1e3:>17.3f} "
              f"{still_trusted / n * 1e3:>18.3f}")


if __name__ == "__main__":
    main()
