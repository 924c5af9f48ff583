"""Shared measurement loop of the benchmark scripts."""

from __future__ import annotations

import time

import numpy as np
from scipy.spatial import Delaunay

import topochannel as tc
from topochannel import delaunay
from topochannel.bench import warm_up
from topochannel.planner import plan_points


def time_plans(items, method: str, cfg: tc.PlannerConfig, repeat: int, loop: float | None = None,
               warm: bool = False) -> tuple[np.ndarray, list[int], dict, list[bool]]:
    """Plan ``repeat`` times on each (scene, ego, goal) after one warm-up plan.

    With ``loop`` (s), plan k is on the scene advanced by ``k * loop`` s (each node at its position plus its velocity
    times that): a planner in a loop at that period; with ``warm`` too, each plan is given the last as ``previous``.
    Before any timing, the harness's warm-up runs (:func:`topochannel.bench.warm_up`: closed-loop cycles that reach
    every kernel, the exact rounds included) and every scene is planned once as the timed plans will be (given a
    plan, where ``warm``), so that each compiled kernel they use is loaded from its cache outside the timed plans (a
    first use costs 10-30 ms: a warm-up plan that finds no channel runs no kinetic update, the first carried mesh
    would load it, and a scene's exact rounds may first be needed in its fourth carry).

    Returns the wall times (s), the segment counts and the per-stage times (s) of every plan (a stage a plan did
    not reach, no predicted mesh or no anchor check, counts 0 there, so that the means add up to the mean plan), and
    whether each plan has a path the ego can drive (:attr:`topochannel.Plan.ok`).
    """
    times, segs, timings, usable = [], [], [], []
    warm_up(method, cfg)  # kernels a scene's own plans may reach only in a timed one (the exact rounds, say)
    firsts = [tc.plan(scene, ego, goal, method=method, config=cfg) for scene, ego, goal in items]
    if warm:
        for (scene, ego, goal), first in zip(items, firsts):
            tc.plan(scene if loop is None else advanced(scene, loop), ego, goal, method=method, config=cfg,
                    previous=first)
    for (scene, ego, goal), last in zip(items, firsts):
        for k in range(1, repeat + 1):
            here = scene if loop is None else advanced(scene, k * loop)
            previous = last if warm else None
            t0 = time.perf_counter()
            p = tc.plan(here, ego, goal, method=method, config=cfg, previous=previous)
            times.append(time.perf_counter() - t0)
            segs.append(len(p.segments))
            timings.append(p.timings)
            usable.append(p.ok)
            last = p
    names = {k for t in timings for k in t}
    return np.array(times), segs, {k: [t.get(k, 0.0) for t in timings] for k in names}, usable


def advanced(scene: tc.Scene, t: float) -> tc.Scene:
    """The scene ``t`` s on: every node at its position plus its velocity times ``t``, velocities kept."""
    return tc.Scene(scene.positions_at(t), scene.velocities, scene.radii, scene.kind_codes, area=scene.area,
                    walls=scene.walls)


def triangulator(pts: np.ndarray, backend: str):
    """A function of no arguments that triangulates ``pts`` once with ``backend``'s own call (no Mesh wrapper)."""
    if backend == "triangle":
        import triangle

        return lambda: triangle.triangulate({"vertices": pts}, "Qz")
    if backend == "incremental":
        return lambda: delaunay.triangulate(pts)
    return lambda: Delaunay(pts)


def run_times(fn, repeat: int) -> np.ndarray:
    """Wall times (s) of ``repeat`` calls of ``fn``."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return np.array(times)


def fastest(fn, repeat: int) -> float:
    """The fastest of ``repeat`` calls of ``fn``, s."""
    return float(run_times(fn, repeat).min())


def floor_time(scene: tc.Scene, cfg: tc.PlannerConfig, repeat: int) -> float:
    """Median time (s) of one triangulation, by the configured backend (``cfg.mesh_backend``), of the points a plan
    triangulates (scene and helper corners), after one call untimed: the first loads the compiled kernels (or
    warms the caches), which at ``repeat`` 2 was half the median."""
    run = triangulator(plan_points(scene, cfg), cfg.mesh_backend)
    run()
    return float(np.median(run_times(run, repeat)))


def row_triangles(simplices: np.ndarray) -> set:
    """The triangles of (T, 3) rows as sorted node-id triples, whichever rows hold them and in whatever order."""
    return set(map(tuple, np.sort(np.asarray(simplices), axis=1).tolist()))


STAGES = ("triangulation", "transmission", "search", "events", "anchors", "prediction", "funnel")


def stage_text(stages: dict) -> str:
    """Mean time per stage in ms, as ``name=value`` pairs, in the order of the pipeline."""
    names = [k for k in STAGES if k in stages] + sorted(k for k in stages if k not in STAGES and k != "total")
    return " ".join(f"{k}={np.mean(stages[k]) * 1e3:.2f}" for k in names)
