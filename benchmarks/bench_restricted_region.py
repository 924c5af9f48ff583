"""How much of each predicted mesh a kinetic update restricted to the plan's neighbourhood would have to process.

Usage::

    python benchmarks/bench_restricted_region.py [--scenes district-5000] [--seeds 0-4] [--rings 2]

A design measurement for a restricted mesh update; the planner does not use one. An edge whose diametral circle
holds no node at any time of an update's window is Delaunay whatever its neighbours do (both opposite angles stay
below 90 degrees), so the update of the whole mesh never flips it. A set of triangles whose frontier edges are all
such edges evolves under the whole update exactly as it would alone: the rows inside would come out the same, bit
for bit, from an update of those rows only.

For every kinetic update of every channel-sequence plan (default configuration) this script takes the triangles the
search on the update's source mesh reached, with ``--rings`` rings of neighbours around them, and grows that set
across every frontier edge that does not stay Gabriel through the window. It prints the rows before and after the
growth against the mesh's, and whether the search on the updated mesh stays inside the grown set (``inside``): the
share of the mesh a restricted update would touch, and how often the next search would need more. The Gabriel test
here is in floats with a margin of 1e-9 m^2 (a measurement, not a certificate).
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.spatial import cKDTree

import topochannel as tc
from topochannel import mesh as mesh_module
from topochannel import search as search_module
from topochannel.synthetic import parse_seeds

from scenes import make


def stays_gabriel(b: int, c: int, base, vel, t0: float, t1: float, tree: cKDTree, reach: float) -> bool:
    """Whether no node enters the diametral circle of nodes b, c at any time in [t0, t1] (positions
    ``base + vel * t``): ``(p - b) . (p - c) > 0`` for every other node p, a quadratic in t per node."""
    pb, pc = base[b] + vel[b] * t0, base[c] + vel[c] * t0
    span = t1 - t0
    near = np.array([q for q in tree.query_ball_point(0.5 * (pb + pc), 0.5 * np.hypot(*(pb - pc)) + reach)
                     if q != b and q != c], dtype=int)
    if len(near) == 0:
        return True
    p0, vp = base[near] + vel[near] * t0, vel[near]
    u0, uv, w0, wv = p0 - pb, vp - vel[b], p0 - pc, vp - vel[c]
    a2, a1, a0 = (uv * wv).sum(1), (u0 * wv + uv * w0).sum(1), (u0 * w0).sum(1)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(a2 > 0, -a1 / (2 * a2), -1.0)
    low = np.minimum(a0, a2 * span * span + a1 * span + a0)
    inner = (s > 0) & (s < span)
    low[inner] = np.minimum(low[inner], (a2 * s * s + a1 * s + a0)[inner])
    return bool((low > 1e-9).all())


def grown_region(simp, nbr, seed_rows, base, vel, t0: float, t1: float, max_rounds: int = 1000):
    """``seed_rows`` (T,) bool grown across every frontier edge that does not stay Gabriel in [t0, t1]; the rows
    and the number of rounds it took."""
    pos = base + vel * t0
    tree = cKDTree(pos)
    reach = 2.0 * float(np.hypot(vel[:, 0], vel[:, 1]).max()) * (t1 - t0) + 1e-6
    rows = seed_rows.copy()
    verdict: dict[tuple[int, int], bool] = {}
    for rounds in range(1, max_rounds + 1):
        ts, sides = np.nonzero(rows[:, None] & (nbr >= 0) & ~rows[np.maximum(nbr, 0)])
        grow = []
        for t, i in zip(ts, sides):
            b, c = int(simp[t, (i + 1) % 3]), int(simp[t, (i + 2) % 3])
            key = (min(b, c), max(b, c))
            if key not in verdict:
                verdict[key] = stays_gabriel(b, c, base, vel, t0, t1, tree, reach)
            if not verdict[key]:
                grow.append(nbr[t, i])
        if not grow:
            return rows, rounds
        rows[np.array(grow)] = True
    return rows, max_rounds


def with_rings(nbr, rows, rings: int):
    out = rows.copy()
    for _ in range(rings):
        nb = nbr[out]
        out[nb[nb >= 0]] = True
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="district-5000")
    ap.add_argument("--seeds", default="0-4")
    ap.add_argument("--rings", type=int, default=2, help="rings of neighbours added around the searched triangles")
    args = ap.parse_args()
    updates, searches = [], []
    kinetic, kernel = mesh_module.kinetic_update, search_module._astar_kernel

    def record_update(simp, nbr, base, vel, t0, t1):
        out = kinetic(simp, nbr, base, vel, t0, t1)
        updates.append((np.array(simp), np.array(nbr), base, vel, t0, t1, out))
        return out

    def record_search(nbrs, ok, pos, missing, simp, *rest):
        out = kernel(nbrs, ok, pos, missing, simp, *rest)
        searches.append((np.sort(simp, axis=1), ~missing))  # rows whose dual node the search computed
        return out

    mesh_module.kinetic_update, search_module._astar_kernel = record_update, record_search
    print(f"{'scene':<15} {'seed':>4} {'window s':>13} {'rows':>6} {'searched':>8} {'region':>7} {'share':>6} "
          f"{'rounds':>6}  inside")
    try:
        for name in args.scenes.split(","):
            shares, inside_count, total = [], 0, 0
            for seed in parse_seeds(args.seeds):
                scene, ego, goal = make(name, seed)
                updates.clear()
                searches.clear()
                tc.plan(scene, ego, goal)
                for simp, nbr, base, vel, t0, t1, out in updates:
                    key = np.sort(simp, axis=1)
                    source = [touched for rows, touched in searches if np.array_equal(rows, key)]
                    if out is None or not source:
                        continue
                    seed_rows = with_rings(nbr, source[-1], args.rings)
                    region, rounds = grown_region(simp, nbr, seed_rows, base, vel, t0, t1)
                    after = np.sort(out[0], axis=1)
                    later = [touched for rows, touched in searches if np.array_equal(rows, after)]
                    inside = "-" if not later else ("yes" if not (later[0] & ~region).any() else "no")
                    inside_count += inside == "yes"
                    total += inside != "-"
                    shares.append(region.mean())
                    print(f"{name:<15} {seed:>4} {t0:>6.2f}-{t1:<6.2f} {len(simp):>6} {int(seed_rows.sum()):>8} "
                          f"{int(region.sum()):>7} {region.mean():>6.1%} {rounds:>6}  {inside}")
            if shares:
                print(f"{name}: {len(shares)} updates, region {np.mean(shares):.1%} of the mesh on average "
                      f"({np.min(shares):.1%}-{np.max(shares):.1%}); the next search stayed inside in "
                      f"{inside_count} of {total}")
    finally:
        mesh_module.kinetic_update, search_module._astar_kernel = kinetic, kernel


if __name__ == "__main__":
    main()
