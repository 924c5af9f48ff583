"""Shared measurement loop of the benchmark scripts."""

from __future__ import annotations

import time

import numpy as np

import topochannel as tc


def time_plans(items, method: str, cfg: tc.PlannerConfig, repeat: int) -> tuple[np.ndarray, list[int], dict]:
    """Plan ``repeat`` times on each (scene, ego, goal) after one warm-up plan.

    Returns the wall times (s), the segment counts and the per-stage times (s) of every plan.
    """
    times, segs, stages = [], [], {}
    for scene, ego, goal in items:
        tc.plan(scene, ego, goal, method=method, config=cfg)
        for _ in range(repeat):
            t0 = time.perf_counter()
            p = tc.plan(scene, ego, goal, method=method, config=cfg)
            times.append(time.perf_counter() - t0)
            segs.append(len(p.segments))
            for k, v in p.timings.items():
                stages.setdefault(k, []).append(v)
    return np.array(times), segs, stages


def stage_text(stages: dict) -> str:
    """Mean time per stage in ms, as ``name=value`` pairs."""
    return " ".join(f"{k}={np.mean(v) * 1e3:.2f}" for k, v in stages.items() if k != "total")
