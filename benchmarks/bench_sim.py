"""What a closed-loop cycle costs besides planning: the scene view and the collision check, beside the plan.

Usage::

    python benchmarks/bench_sim.py [--seeds 0-19] [--cycles 40] [--data-root DIR] [--repeat 5]

For the synthetic scenarios of ``--seeds`` and, where the data root holds them, every nuScenes, ETH/UCY and CITR
scenario, the script takes the first ``--cycles`` cycle times of each scenario (``t = k dt``, the ego at its start)
and times what the simulator does there (``topochannel.sim.simulate``): the scene view (``Scenario.scene_at``), the
collision check (``footprint_gaps``) and, for comparison, one channel-sequence plan on that view, made anew
(``plan``) and with the last cycle's plan given (``plan(..., previous=...)``, as ``topochannel bench --warm-start``
runs: the present mesh carried on by flips where it can be, the share of cycles where it was in ``carried``). Each
is the fastest of ``--repeat`` calls; the table gives the mean over all cycles in us (the warm plan from the second
cycle on), with the objects and nodes per scenario. The closed-loop benchmark's own wall time is printed by
``topochannel bench``.
"""

from __future__ import annotations

import argparse

import numpy as np

import topochannel as tc
from topochannel.datasets import DATASETS, DatasetError, load_dataset
from topochannel.sim import footprint_gaps
from topochannel.synthetic import parse_seeds, synthetic_scenarios

from _args import positive_int, run
from _timing import fastest


def measure(scenarios, cycles: int, repeat: int) -> dict:
    view_s, gap_s, plan_s, warm_s, carried, objects, nodes = [], [], [], [], [], [], []
    for sc in scenarios:
        objects.append(len(sc.objects))
        last = None
        for k in range(min(cycles, int(np.ceil(sc.time_limit / sc.dt - 1e-9)))):
            t = k * sc.dt
            view_s.append(fastest(lambda: sc.scene_at(t, sc.start), repeat))
            gap_s.append(fastest(lambda: footprint_gaps(sc, t, sc.start, sc.radius), repeat))
            view = sc.scene_at(t, sc.start)
            nodes.append(view.scene.n)
            try:
                plan_s.append(fastest(lambda: tc.plan(view.scene, view.ego, sc.goal), repeat))
                if last is not None:
                    warm_s.append(fastest(lambda: tc.plan(view.scene, view.ego, sc.goal, previous=last), repeat))
                p = tc.plan(view.scene, view.ego, sc.goal, previous=last)
                if last is not None:
                    carried.append(p.carried)
                last = p
            except tc.TopochannelError:  # a scene the planner refuses: the simulator logs it, so does this
                last = None
    return {"scenarios": len(scenarios), "objects": np.mean(objects), "nodes": np.mean(nodes),
            "view": np.mean(view_s), "gaps": np.mean(gap_s), "plan": np.mean(plan_s) if plan_s else np.nan,
            "warm": np.mean(warm_s) if warm_s else np.nan, "carried": np.mean(carried) if carried else np.nan}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-19", help="synthetic scenarios")
    ap.add_argument("--cycles", type=positive_int, default=40, help="cycle times per scenario, from the first")
    ap.add_argument("--data-root", help="folder with nuscenes/, ethucy/, citr/ (default: as the CLI finds it)")
    ap.add_argument("--repeat", type=positive_int, default=5, help="calls of each, the fastest kept")
    args = ap.parse_args()
    sources = [("synthetic", synthetic_scenarios(parse_seeds(args.seeds)))]
    for name in DATASETS:
        try:
            sources.append((name, list(load_dataset(name, args.data_root))))
        except DatasetError as exc:  # no data root, no such folder, or no nuscenes-devkit
            print(f"{name}: skipped ({exc})")
    warm = sources[0][1][0].scene_at(0.0)
    tc.plan(warm.scene, warm.ego, sources[0][1][0].goal)  # kernels loaded before any timing
    print(f"{'source':<10} {'scenarios':>9} {'objects':>8} {'nodes':>6} {'scene view us':>13} "
          f"{'collision us':>12} {'plan us':>8} {'warm plan us':>12} {'carried':>7} {'view + check / plan':>19}")
    for name, scenarios in sources:
        r = measure(scenarios, args.cycles, args.repeat)
        print(f"{name:<10} {r['scenarios']:>9} {r['objects']:>8.1f} {r['nodes']:>6.0f} {r['view'] * 1e6:>13.1f} "
              f"{r['gaps'] * 1e6:>12.1f} {r['plan'] * 1e6:>8.0f} {r['warm'] * 1e6:>12.0f} {r['carried']:>7.2f} "
              f"{(r['view'] + r['gaps']) / r['plan']:>19.2f}")


if __name__ == "__main__":
    run(main, "bench_sim.py")
