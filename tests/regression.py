"""Pinned plans: channels, events and paths of fixed seeds, to keep optimisations from changing results.

Run ``python tests/regression.py`` to rewrite ``tests/data/regression_plans.json`` after a deliberate change of
behaviour, and add a line to its ``history`` saying what changed and why.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import topochannel as tc
from topochannel.examples import road_scene

PATH = Path(__file__).parent / "data" / "regression_plans.json"
SEEDS = (0, 1, 2, 3, 4, 5, 6, 7, 110, 403)  # 110 and 403: a subgoal in an earlier triangle of its segment
CONFIGS = {"exact": {}, "sampled": {"event_mode": "sampled"}}


def digest(p: tc.Plan) -> dict:
    """What a plan pins: status, each segment's node ids, window, subgoal and event, and the path."""
    return {
        "status": p.status.value,
        "segments": [
            {
                "triangles": s.triangles.tolist(),
                "t": [s.t_start, s.t_end],
                "subgoal": s.subgoal.tolist(),
                "event": None if s.event is None else [s.event.index, s.event.vertex, s.event.time],
            }
            for s in p.segments
        ],
        "path": None if p.path is None else p.path.tolist(),
    }


def compute() -> dict:
    out = {}
    for seed in SEEDS:
        scene, ego, goal = road_scene(seed)
        for name, cfg in CONFIGS.items():
            for method in tc.config.METHODS:
                if name != "exact" and method != "channel-sequence":
                    continue
                p = tc.plan(scene, ego, goal, method=method, config=tc.PlannerConfig(**cfg))
                out[f"{seed}/{method}/{name}"] = digest(p)
    return out


if __name__ == "__main__":
    old = json.loads(PATH.read_text()) if PATH.exists() else {"history": []}
    note = " ".join(sys.argv[1:]) or "regenerated"
    doc = {"history": old.get("history", []) + [note], "plans": compute()}
    PATH.write_text(json.dumps(doc, indent=None, separators=(",", ":")) + "\n")
    print(f"wrote {PATH} ({len(doc['plans'])} plans)")
