"""Whether plans and the ego keep to the walls: crossing walls in the scenes, paths and steps across a wall.

Usage::

    python benchmarks/check_walls.py [--seeds 0-39] [--methods channel-sequence,timed-astar,astar]
                                     [--data-root DIR] [--sets synthetic,nuscenes,ethucy,citr] [--samples 9]
                                     [--planner KEY=VALUE ...]

Every scenario of each set (the synthetic ones of ``--seeds``; nuScenes, ETH/UCY and CITR where the data root holds
them) is run in closed loop by each method (``topochannel.sim.simulate``, the default configuration but for
``--planner``). Three figures:

- ``scenes``: the cycles whose present scene has two walls that meet away from their nodes (not sharing a node,
  yet sharing a point: crossing, touching or overlapping). The planner takes walls as given and does not refuse
  these (docs/design.md, known limits).
- ``paths``: the plans (of all methods' cycles with a path) whose reference (``plan.reference_at``) crosses a
  wall as the plan predicts the walls' nodes (``plan.positions_at``: with the transmitted velocities for
  channel-sequence). The reference is followed in steps, between ``--samples`` times over each segment's window
  and the times it passes the vertices of the segment's piece of path; within a step the reference and the walls'
  ends move linearly, and the reference crosses a wall where its side of the wall changes within the wall's
  length. A piece of path is string-pulled among the nodes at its segment's ``mesh_time`` and fixed there, while
  walls move with their nodes (a vehicle's footprint; boundary nodes that transmission set moving).
- ``steps``: the ego's steps, from one cycle's position to the next, that cross or touch a boundary wall (one
  between virtual nodes) of the scene at the step's start: the ego leaving the road, which the collision count
  does not see. A step is the straight chord between the positions the log keeps, one a cycle; the ego drives
  along its plan's path within it, so a crossing out and back within one step would not show. Walls of objects'
  footprints are left to the collision count.

No timing: the figures are geometry, the same on every machine.
"""

from __future__ import annotations

import argparse

import numpy as np
import shapely
from tqdm import tqdm

import topochannel as tc
from topochannel.config import METHODS, check_methods
from topochannel.datasets import DATASETS, DatasetError, load_dataset
from topochannel.geometry import segments_cross
from topochannel.predicates import orient2d
from topochannel.scene import VIRTUAL
from topochannel.sim import simulate
from topochannel.synthetic import parse_seeds, synthetic_scenarios

from _args import positive_int, run


def walls_meeting(points: np.ndarray, walls: np.ndarray) -> int:
    """How many pairs of ``walls`` (W, 2) not sharing a node share a point, with nodes at ``points`` (M, 2)."""
    if len(walls) < 2:
        return 0
    a, b = points[walls[:, 0]], points[walls[:, 1]]
    lines = shapely.linestrings(np.stack([a, b], axis=1))
    i, j = shapely.STRtree(lines).query(lines)  # pairs whose boxes meet; decided exactly below
    wi, wj = walls[i], walls[j]
    keep = (i < j) & (wi[:, :1] != wj).all(axis=1) & (wi[:, 1:] != wj).all(axis=1)
    i, j = i[keep], j[keep]
    return int(segments_cross(a[i], b[i], a[j], b[j]).sum())


def crossed(points: np.ndarray, walls: np.ndarray, p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Which of ``walls`` (W, 2), with nodes at ``points`` (M, 2), segment ``p``-``q`` crosses or touches, (W,)."""
    return segments_cross(p, q, points[walls[:, 0]], points[walls[:, 1]])


def steps_across(a0: np.ndarray, b0: np.ndarray, a1: np.ndarray, b1: np.ndarray, r0: np.ndarray, r1: np.ndarray
                 ) -> np.ndarray:
    """Which walls (W,) a point crosses as it moves from ``r0`` to ``r1`` (2,) while each wall's ends move from
    ``a0``, ``b0`` to ``a1``, ``b1`` (W, 2), all linearly over the step.

    The point crosses a wall where its side of the wall's line changes (first order in the step: where the
    orientation, from one sign at the start to the other at the end, interpolates to zero) and it then lies within
    the wall's length. A point that ends on a wall's line counts; one that starts on it does not.
    """
    o0 = orient2d(a0, b0, r0)
    o1 = orient2d(a1, b1, r1)
    change = ((o0 > 0) & (o1 <= 0)) | ((o0 < 0) & (o1 >= 0))
    s = np.where(change, o0 / np.where(change, o0 - o1, 1.0), 0.0)[:, None]
    a, b, r = a0 + s * (a1 - a0), b0 + s * (b1 - b0), r0 + s * (r1 - r0)
    d = b - a
    u = np.einsum("ij,ij->i", r - a, d) / np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
    return change & (u >= 0.0) & (u <= 1.0)


def reference_crosses(p: tc.Plan, samples: int) -> bool:
    """Whether ``p``'s reference crosses one of its walls as the plan moves the walls' nodes.

    The steps run between ``samples`` times over each segment's window and the times the reference passes the
    vertices of the segment's piece of path, so that each step lies along one straight part of the piece.
    """
    walls = p.mesh.walls
    if len(walls) == 0:
        return False
    for seg, piece in zip(p.segments, p.segment_paths):
        along = np.r_[0.0, np.cumsum(np.hypot(*np.diff(piece, axis=0).T))]
        at_vertices = np.clip(seg.t_start + (seg.t_end - seg.t_start) * along / max(along[-1], 1e-300),
                              seg.t_start, seg.t_end)
        times = np.unique(np.r_[np.linspace(seg.t_start, seg.t_end, samples), at_vertices])
        ref = p.reference_at(times)
        ends = [p.positions_at(t)[walls] for t in times]  # (W, 2, 2) each: the walls' two ends
        for k in range(len(times) - 1):
            if steps_across(ends[k][:, 0], ends[k][:, 1], ends[k + 1][:, 0], ends[k + 1][:, 1], ref[k],
                            ref[k + 1]).any():
                return True
    return False


def check(scenario: tc.Scenario, method: str, scenes: bool, samples: int, cfg: tc.PlannerConfig) -> dict:
    """The counts for one closed-loop run (``scenes`` only if asked), with its cycles and its plans with a path."""
    out = {"cycles": 0, "scenes": 0, "plans": 0, "paths": 0, "steps": 0}

    def observer(cycle: int, t: float, ego: np.ndarray, p: tc.Plan | None) -> None:
        out["cycles"] += 1
        if scenes:
            view = scenario.scene_at(t, ego)
            out["scenes"] += walls_meeting(view.scene.positions, view.scene.walls) > 0
        if p is None or p.path is None:
            return
        out["plans"] += 1
        out["paths"] += reference_crosses(p, samples)

    log = simulate(scenario, method, cfg, observer=observer)
    for t, p, q in zip(log.times[:-1], log.ego[:-1], log.ego[1:]):
        scene = scenario.scene_at(float(t), p).scene
        w = scene.walls
        w = w[(scene.kind_codes[w[:, 0]] == VIRTUAL) & (scene.kind_codes[w[:, 1]] == VIRTUAL)]
        out["steps"] += bool(len(w)) and bool(crossed(scene.positions, w, p, q).any())
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-39", help="synthetic scenarios")
    ap.add_argument("--methods", default=",".join(METHODS))
    ap.add_argument("--data-root", help="folder with nuscenes/, ethucy/, citr/ (default: as the CLI finds it)")
    ap.add_argument("--sets", default="synthetic," + ",".join(DATASETS))
    ap.add_argument("--samples", type=positive_int, default=9, help="reference times per segment window")
    ap.add_argument("--planner", action="append", metavar="KEY=VALUE",
                    help="a PlannerConfig field, e.g. --planner event_mode=all-nodes (repeatable)")
    args = ap.parse_args()
    methods = check_methods(args.methods)
    cfg = tc.PlannerConfig.from_strings(args.planner)
    sources = []
    for name in args.sets.split(","):
        if name == "synthetic":
            sources.append((name, synthetic_scenarios(parse_seeds(args.seeds))))
            continue
        try:
            sources.append((name, list(load_dataset(name, args.data_root))))
        except DatasetError as exc:  # no data root, no such folder, or no nuscenes-devkit
            print(f"{name}: skipped ({exc})")
    print(f"{'set':<10} {'method':<17} {'runs':>5} {'cycles':>7} {'scenes':>7} {'plans':>7} {'paths':>6} "
          f"{'steps':>6}")
    for name, scenarios in sources:
        for method in methods:
            tot = {"cycles": 0, "scenes": 0, "plans": 0, "paths": 0, "steps": 0}
            first = method == methods[0]  # the scenes differ between methods only by the ego's position
            for sc in tqdm(scenarios, desc=f"{name} {method}", leave=False, disable=None):
                for k, v in check(sc, method, first, args.samples, cfg).items():
                    tot[k] += v
            scenes = f"{tot['scenes']:>7}" if first else f"{'':>7}"
            print(f"{name:<10} {method:<17} {len(scenarios):>5} {tot['cycles']:>7} {scenes} {tot['plans']:>7} "
                  f"{tot['paths']:>6} {tot['steps']:>6}", flush=True)


if __name__ == "__main__":
    run(main, "check_walls.py")
