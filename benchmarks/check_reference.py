"""How well a tracked reference keeps to the corridor in force: `Plan.reference_at` against the path at speed.

Usage::

    python benchmarks/check_reference.py [--scenes synthetic,road] [--seeds 0-39] [--samples 60]

For each scene and seed the script makes one channel-sequence plan and takes ``--samples`` times from 0 to the last
``t_end`` of a segment with a piece of path (at most 30 s). At each it asks for the corridor in force
(``plan.corridor(plan.segment_at(t), t)``) and tests two points: ``plan.reference_at(t)``, and the point
``speed * t`` along ``plan.path`` (a local planner driving the path at the ego's speed). It prints the share of
samples each leaves the corridor (beyond 1e-6 m), the reference's largest distance out, and the pieces' speeds
(length over window) against the ego's. No timing: the figures are geometry, the same on every machine.
"""

from __future__ import annotations

import argparse

import numpy as np
import shapely

import topochannel as tc
from topochannel.geometry import polyline_length
from topochannel.synthetic import parse_seeds

from _args import positive_int, run
from scenes import make


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", default="synthetic,road")
    ap.add_argument("--seeds", default="0-39")
    ap.add_argument("--samples", type=positive_int, default=60, help="times per plan")
    args = ap.parse_args()
    print(f"{'scene':<15} {'plans':>5} {'samples':>7} {'reference out':>13} {'worst m':>8} {'path at speed out':>17} "
          f"{'piece speed / ego speed (median, max)':>38}")
    for name in args.scenes.split(","):
        plans = samples = ref_out = path_out = 0
        worst, speeds = 0.0, []
        for seed in parse_seeds(args.seeds):
            scene, ego, goal = make(name, seed)
            p = tc.plan(scene, ego, goal)
            if not p.segment_paths:
                continue
            plans += 1
            for seg, piece in zip(p.segments, p.segment_paths):
                if seg.t_end > seg.t_start:
                    speeds.append(polyline_length(piece) / (seg.t_end - seg.t_start) / ego.speed)
            times = np.linspace(0.0, min(p.segments[len(p.segment_paths) - 1].t_end, 30.0), args.samples)
            along = np.r_[0.0, np.cumsum(np.hypot(*np.diff(p.path, axis=0).T))]
            for t, ref in zip(times, p.reference_at(times)):
                corridor = p.corridor(p.segment_at(t), t)
                samples += 1
                if not corridor.contains(ref, tol=1e-6)[0]:
                    ref_out += 1
                    worst = max(worst, corridor.polygon().distance(shapely.Point(ref)))
                d = min(ego.speed * t, along[-1])
                ahead = [np.interp(d, along, p.path[:, 0]), np.interp(d, along, p.path[:, 1])]
                path_out += int(not corridor.contains(ahead, tol=1e-6)[0])
        n = max(samples, 1)
        print(f"{name:<15} {plans:>5} {samples:>7} {ref_out / n:>13.1%} {worst:>8.3f} {path_out / n:>17.1%} "
              f"{np.median(speeds):>30.2f}, {np.max(speeds):.2f}")


if __name__ == "__main__":
    run(main, "check_reference.py")
