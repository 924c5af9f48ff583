"""Shared measurement loop of the benchmark scripts."""

from __future__ import annotations

import time

import numpy as np
from scipy.spatial import Delaunay

import topochannel as tc
from topochannel import delaunay
from topochannel.mesh import corner_nodes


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


def floor_time(scene: tc.Scene, cfg: tc.PlannerConfig, repeat: int) -> float:
    """Median time (s) of one triangulation, by the configured backend (``cfg.mesh_backend``), of the points a plan
    triangulates (scene and helper corners)."""
    lo = np.minimum(scene.area[:2], scene.positions.min(axis=0))
    hi = np.maximum(scene.area[2:], scene.positions.max(axis=0))
    pts = np.vstack([scene.positions, corner_nodes(np.concatenate([lo, hi]), cfg.corner_margin)])
    if cfg.mesh_backend == "triangle":
        import triangle

        def triangulate():
            triangle.triangulate({"vertices": pts}, "Qz")
    elif cfg.mesh_backend == "incremental":
        def triangulate():
            delaunay.triangulate(pts)
    else:
        def triangulate():
            Delaunay(pts)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        triangulate()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def stage_text(stages: dict) -> str:
    """Mean time per stage in ms, as ``name=value`` pairs."""
    return " ".join(f"{k}={np.mean(v) * 1e3:.2f}" for k, v in stages.items() if k != "total")
