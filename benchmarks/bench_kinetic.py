"""Time of the kinetic updates that plans make, each timed alone: every edge tested, from a Delaunay mesh, and as
the plan's chain ran it (from a mesh, with the claims on sure edges the last update handed on).

Usage::

    python benchmarks/bench_kinetic.py [--scenes road,district-1000,district-5000,nuscenes] [--seeds 0-4]
                                       [--repeat 7] [--updates 60]

Plans each (scene, seed) once with channel-sequence (a data set's scenarios: their first cycles in closed loop,
with the warm start) and records the input of every predicted mesh's kinetic
update (``Mesh.moved``). Then each recorded update (at most ``--updates`` per scene, spread over the plans) is run
``--repeat`` times both ways, alternately: with every edge tested (``kinetic_update``'s default, as for rows of
unknown quality) and from a Delaunay mesh (``delaunay_on=mesh.points``, as ``Mesh.moved`` runs it: Lawson's pass
leaves out the edges between untouched triangles of static nodes, and the neighbour check reads the rows flips
changed), and then as ``Mesh.moved`` ran it in the plan: from a mesh, given the claims on sure edges that the
update before it in the chain handed on (``sure_in``, from 600 nodes, where there was one) and making its own
(``sure_out``); and that last way again with every update going the certificate way (``collapse_from=-1``: a flip
per failing certificate, where by default an update with many falling due follows the collapses instead). Each
update's fastest run counts, the figure a busy host moves least. It prints, per scene, the updates timed, the
triangles per mesh, the share of moving nodes (after motion transmission), the mean time of an update each way, the
share of the updates given claims, and the mean time of the same update with no node moving, from the mesh's own
points, the first two ways (every edge tested: the fixed passes over every edge; from a mesh: what is left of
them), and checks that every way gives the same triangles.
"""

from __future__ import annotations

import argparse

import numpy as np

import topochannel as tc
import topochannel.mesh as mesh_module
from topochannel.datasets import DATASETS
from topochannel.kinetic import SureEdges, kinetic_update
from topochannel.synthetic import parse_seeds

from _args import positive_int, run
from _timing import fastest, row_triangles
from scenes import make


def recorded_updates(name: str, seeds: list[int]) -> list[tuple]:
    """The inputs (simplices, neighbors, the mesh's points, base, velocities, t_from, t_to, max_due, the claims
    handed on or None, whether it made claims) of every kinetic update that channel-sequence plans on the scene's
    seeds make; for a data set (``nuscenes``, ``ethucy``, ``citr``, found as ``topochannel bench`` finds it), those
    of the first :data:`CYCLES` closed-loop cycles of each scenario."""
    out = []
    update = mesh_module._update

    def record(simp, nbr, base, velocities, t_from, t_to, **kw):
        if "sure_out" in kw:  # Mesh.moved's call (a warm start's carried_to makes others)
            sure_in = kw.get("sure_in")
            claims = None if sure_in is None else SureEdges(sure_in.times.copy(), sure_in.rows.copy())
            out.append((simp.copy(), nbr.copy(), kw["delaunay_on"].copy(), np.array(base), np.array(velocities),
                        t_from, t_to, kw.get("max_due"), claims, kw["sure_out"] is not None))
        return update(simp, nbr, base, velocities, t_from, t_to, **kw)

    mesh_module._update = record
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
        mesh_module._update = update
    return out


CYCLES = 15  # closed-loop cycles per recorded scenario of a data set


def triangles(rows: tuple[np.ndarray, np.ndarray] | None) -> set | None:
    """The triangles of an update's rows as sets of node ids (None for none): the ways may store them in other
    rows."""
    return None if rows is None else row_triangles(rows[0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="road,district-1000,district-5000,nuscenes",
                    help="benchmark scenes (benchmarks/scenes.py) or data sets: nuscenes, ethucy, citr")
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--repeat", type=positive_int, default=7, help="runs of each update each way (the fastest counts)")
    ap.add_argument("--updates", type=positive_int, default=60, help="updates timed per scene at most")
    args = ap.parse_args()
    print(f"{'scene':<15} {'updates':>7} {'triangles':>9} {'moving':>6} {'every edge ms':>13} "
          f"{'from a mesh ms':>14} {'less':>5} {'chained ms':>10} {'claims':>6} {'certificate way ms':>18} "
          f"{'still, every edge':>17} {'still, from a mesh':>18}")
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
        every = trusted = chained = certificates = still_every = still_trusted = 0.0
        for simp, nbr, points, base, vel, t0, t1, max_due, claims, makes in updates:
            def run(b=base, v=vel, on=None, m=max_due, sure_in=None, make=False, collapse_from=None):
                out = SureEdges.empty(len(simp)) if make else None
                return kinetic_update(simp, nbr, b, v, t0, t1, max_due=m, delaunay_on=on, sure_in=sure_in,
                                      sure_out=out, collapse_from=collapse_from)

            def chain(collapse_from=None):
                return run(on=points, sure_in=claims, make=makes, collapse_from=collapse_from)

            a = triangles(run())
            for other in (run(on=points), chain(), chain(-1)):
                if a != triangles(other):
                    raise SystemExit(f"{name}: the ways gave different triangles (t {t0} -> {t1})")
            best = [np.inf] * 4
            for _ in range(args.repeat):  # alternately, so that a slow spell of the host hits every way
                for k, way in enumerate((run, lambda: run(on=points), chain, lambda: chain(-1))):
                    best[k] = min(best[k], fastest(way, 1))
            every += best[0]
            trusted += best[1]
            chained += best[2]
            certificates += best[3]
            zero = np.zeros_like(vel)
            still_every += fastest(lambda: run(points, zero, m=None), args.repeat)
            still_trusted += fastest(lambda: run(points, zero, points, None), args.repeat)
        n = len(updates)
        moving = np.mean([(u[4] != 0).any(axis=1).mean() for u in updates])
        tris = np.mean([len(u[0]) for u in updates])
        given = np.mean([u[8] is not None for u in updates])
        print(f"{name:<15} {n:>7} {tris:>9.0f} {moving:>6.0%} {every / n * 1e3:>13.3f} "
              f"{trusted / n * 1e3:>14.3f} {1 - trusted / every:>5.0%} {chained / n * 1e3:>10.3f} {given:>6.0%} "
              f"{certificates / n * 1e3:>18.3f} {still_every / n * 1e3:>17.3f} {still_trusted / n * 1e3:>18.3f}")


if __name__ == "__main__":
    run(main, "bench_kinetic.py")
