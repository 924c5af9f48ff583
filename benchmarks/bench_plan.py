"""Time per plan for each method on built-in road scenes.

Usage::

    python benchmarks/bench_plan.py [--repeat 20] [--seeds 0-9] [--event-mode exact]

Scenes: the synthetic road (30 m, 10-20 pedestrians, ~40 nodes) and a ~400-node road (100 m long, 55 pedestrians,
boundary nodes every 0.6 m, about the paper's nuScenes scene size). Prints p50 and p99 of the wall time per plan
and the mean time per stage.
"""

from __future__ import annotations

import argparse

import numpy as np

import topochannel as tc
from topochannel.examples import road_scene

from _timing import stage_text, time_plans


def parse_seeds(text: str) -> list[int]:
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def scenes(kind: str, seeds: list[int]):
    for s in seeds:
        if kind == "synthetic":
            yield road_scene(s)
        else:
            yield road_scene(s, n_pedestrians=55, length=100.0, width=10.0, spacing=0.6)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=10, help="plans per scene and method")
    ap.add_argument("--seeds", default="0-9")
    ap.add_argument("--event-mode", default="exact", choices=tc.config.EVENT_MODES)
    args = ap.parse_args()
    cfg = tc.PlannerConfig(event_mode=args.event_mode)
    seeds = parse_seeds(args.seeds)
    print(f"{'scene':<10} {'nodes':>6} {'method':<17} {'p50 ms':>8} {'p99 ms':>8} {'segs':>5}  stages (mean ms)")
    for kind in ("synthetic", "road-400"):
        items = list(scenes(kind, seeds))
        nodes = int(np.mean([s.n for s, _, _ in items]))
        for method in tc.config.METHODS:
            t, segs, stages = time_plans(items, method, cfg, args.repeat)
            t = t * 1e3
            st = stage_text(stages)
            print(f"{kind:<10} {nodes:>6} {method:<17} {np.percentile(t, 50):8.2f} {np.percentile(t, 99):8.2f} "
                  f"{np.mean(segs):5.1f}  {st}")


if __name__ == "__main__":
    main()
