"""What a kinetic update restricted to the plan's neighbourhood would save, one update at a time and over a plan.

Usage::

    python benchmarks/bench_restricted_region.py [--scenes district-5000,district-20000] [--seeds 0-4] [--rings 4]

A design measurement: the planner updates the whole mesh. For every kinetic update of every channel-sequence plan
(default configuration) the script takes the triangles the search on the update's source mesh reached, with
``--rings`` rings of neighbours, grows that set until every frontier edge stays Gabriel through the window
(:func:`topochannel.region.region_rows`), and updates those rows only (``kinetic_update(rows=...)``). It checks
that they come out as the whole update gives them the certificate way (``collapse_from=-1``: nodes, and neighbours
inside the region), and prints the
region's share of the mesh, the time of the growth and of the restricted update against the whole one (min of 3),
and whether the search on the updated mesh stayed inside (``inside``).

Then the chain (``chain``): a planner would update the next mesh from the restricted one, whose rows outside the
region are stale. The next region may take such a row only if none of its edges can have flipped since it was
last updated (``known``); the column says whether the update could be restricted in the chain (``yes``), or the
whole mesh would be needed (``left``: the next search left the region; ``blocked``: the region needs a stale row;
``large``: the region passes a third of the mesh).
"""

from __future__ import annotations

import argparse

import numpy as np

import topochannel as tc
from topochannel import mesh as mesh_module
from topochannel import search as search_module
from topochannel.kinetic import kinetic_update
from topochannel.mesh import _canonical
from topochannel.region import RegionStatus, region_rows
from topochannel.synthetic import parse_seeds

from _args import non_negative_int, run
from _timing import run_times
from scenes import make

MAX_SHARE = 1 / 3  # of the triangles: a larger region costs about what the whole update does


def with_rings(nbr, rows, rings: int):
    out = rows.copy()
    for _ in range(rings):
        nb = nbr[out]
        out[nb[nb >= 0]] = True
    return out


def best_of(f) -> float:
    return float(run_times(f, 3).min())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="district-5000,district-20000")
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--rings", type=non_negative_int, default=4,
                    help="rings of neighbours added around the searched triangles")
    args = ap.parse_args()
    updates, searches = [], []
    kinetic, kernel = mesh_module._update, search_module._astar_kernel

    def record_update(simp, nbr, base, vel, t0, t1, **bounds):
        out = kinetic(simp, nbr, base, vel, t0, t1, **bounds)
        updates.append((np.array(simp), np.array(nbr), base, vel, t0, t1, None if out is None else
                        (out[0].copy(), out[1].copy())))
        return out

    def record_search(nbrs, ok, pos, missing, simp, *rest):
        out = kernel(nbrs, ok, pos, missing, simp, *rest)
        searches.append((np.sort(simp, axis=1), ~missing))  # rows whose dual node the search computed
        return out

    mesh_module._update, search_module._astar_kernel = record_update, record_search
    print(f"{'scene':<15} {'seed':>4} {'window s':>13} {'share':>6} {'region ms':>9} {'restricted':>10} "
          f"{'whole ms':>8}  inside  chain")
    try:
        for name in args.scenes.split(","):
            summary = {"updates": 0, "ok": 0, "inside": 0, "same": 0, "region": 0.0, "part": 0.0, "whole": 0.0,
                       "whole_ok": 0.0, "chain": 0, "share": []}
            for seed in parse_seeds(args.seeds):
                scene, ego, goal = make(name, seed)
                updates.clear()
                searches.clear()
                # Every predicted mesh by flips of the whole mesh, the long windows too ("auto" rebuilds those, and
                # makes partial meshes from 2 000 nodes, with no whole update to restrict): the updates studied.
                tc.plan(scene, ego, goal, config=tc.PlannerConfig(mesh_updates="kinetic", predicted_meshes="whole"))
                chain = None  # (simplices, neighbors, known) of the restricted mesh the next update starts from
                for simp, nbr, base, vel, t0, t1, out in updates:
                    source = [touched for rows, touched in searches if np.array_equal(rows, np.sort(simp, axis=1))]
                    if out is None or not source:
                        chain = None
                        continue
                    seed_rows = with_rings(nbr, source[-1], args.rings)
                    limit = int(MAX_SHARE * len(simp))
                    rows, status = region_rows(simp, nbr, base, vel, t0, t1, seed_rows, max_rows=limit)
                    t_region = best_of(lambda: region_rows(simp, nbr, base, vel, t0, t1, seed_rows, max_rows=limit))
                    # The whole update the certificate way (the planner's may have followed the collapses: the
                    # same triangles in other rows), which the restricted rows are checked against.
                    whole = kinetic_update(simp, nbr, base, vel, t0, t1, collapse_from=-1)
                    t_whole = best_of(lambda: kinetic_update(simp, nbr, base, vel, t0, t1, collapse_from=-1))
                    summary["updates"] += 1
                    summary["whole"] += t_whole
                    whole_rows = np.sort(_canonical(*out)[0], axis=1)
                    later = [touched for r, touched in searches if np.array_equal(r, whole_rows)]
                    inside = "-" if not later else ("yes" if not (later[0] & ~rows).any() else "no")
                    part_ms = "-"
                    if status is RegionStatus.OK:
                        part = kinetic_update(simp, nbr, base, vel, t0, t1, rows=rows)
                        t_part = best_of(lambda: kinetic_update(simp, nbr, base, vel, t0, t1, rows=rows))
                        same = part is not None
                        same = same and whole is not None
                        if same:
                            (ps, pn), (ws, wn) = _canonical(*part), _canonical(*whole)
                            inner = rows[:, None] & (wn >= 0) & rows[np.maximum(wn, 0)]
                            same = np.array_equal(ps[rows], ws[rows]) and np.array_equal(pn[inner], wn[inner])
                        summary["ok"] += 1
                        summary["whole_ok"] += t_whole
                        summary["same"] += same
                        summary["region"] += t_region
                        summary["part"] += t_part
                        summary["share"].append(rows.mean())
                        summary["inside"] += inside == "yes"
                        part_ms = f"{t_part * 1e3:.2f}" + ("" if same else " DIFFERENT")
                    # The chain: from the previous restricted mesh where there is one, its stale rows as known.
                    verdict = "large" if status is RegionStatus.TOO_LARGE else "yes"
                    c_simp, c_nbr, c_rows = simp, nbr, rows
                    if chain is not None:
                        c_simp, c_nbr, known = chain
                        fresh = known >= t0
                        if (source[-1] & ~fresh).any():
                            verdict = "left"  # the search on the restricted mesh would have left its region
                        else:
                            c_rows, c_status = region_rows(c_simp, c_nbr, base, vel, t0, t1, seed_rows & fresh,
                                                           known=known, max_rows=limit)
                            verdict = {RegionStatus.OK: "yes", RegionStatus.BLOCKED: "blocked",
                                       RegionStatus.TOO_LARGE: "large"}[c_status]
                    chain = None
                    if verdict == "yes":
                        part = kinetic_update(c_simp, c_nbr, base, vel, t0, t1, rows=c_rows)
                        if part is not None:
                            before = np.full(len(c_rows), t0) if c_simp is simp else known
                            chain = (*_canonical(*part), np.where(c_rows, t1, before))
                            summary["chain"] += 1
                    print(f"{name:<15} {seed:>4} {t0:>6.2f}-{t1:<6.2f} {rows.mean():>6.1%} {t_region * 1e3:>9.2f} "
                          f"{part_ms:>10} {t_whole * 1e3:>8.2f}  {inside:<6}  {verdict}")
            s = summary
            if s["updates"]:
                print(f"{name}: {s['updates']} updates; {s['ok']} regions found (mean share "
                      f"{np.mean(s['share']) if s['share'] else 0:.1%}), {s['same']} of them the whole update's rows "
                      f"bit for bit, the next search inside {s['inside']}; for those, growth "
                      f"{s['region'] * 1e3:.1f} ms and restricted updates {s['part'] * 1e3:.1f} ms against "
                      f"{s['whole_ok'] * 1e3:.1f} ms whole "
                      f"({s['whole'] * 1e3:.1f} ms for all); {s['chain']} of {s['updates']} restricted in a chain")
    finally:
        mesh_module._update, search_module._astar_kernel = kinetic, kernel


if __name__ == "__main__":
    run(main, "bench_restricted_region.py")
