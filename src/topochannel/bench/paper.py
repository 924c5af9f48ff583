"""The paper's reported results (its figure of results, as the method notes, ``../shared/docs/method.md``, give
it in text); rates as fractions, times in s."""

from __future__ import annotations

__all__ = ["PAPER_RESULTS"]

PAPER_RESULTS: dict[str, dict[str, dict[str, float]]] = {
    "synthetic": {
        "channel-sequence": {"completion_rate": 0.963, "mean_time_to_complete_s": 17.0,
                             "planning_success_rate": 0.987, "collision_rate": 0.148},
        "timed-astar": {"completion_rate": 0.786, "mean_time_to_complete_s": 21.0,
                        "planning_success_rate": 0.707, "collision_rate": 0.191},
        "astar": {"completion_rate": 0.955, "mean_time_to_complete_s": 16.3,
                  "planning_success_rate": 0.989, "collision_rate": 0.313},
    },
    "nuscenes": {
        "channel-sequence": {"completion_rate": 0.787, "mean_time_to_complete_s": 22.9,
                             "planning_success_rate": 0.97, "collision_rate": 0.05},
        "timed-astar": {"completion_rate": 0.713, "mean_time_to_complete_s": 23.9,
                        "planning_success_rate": 0.891, "collision_rate": 0.053},
        "astar": {"completion_rate": 0.741, "mean_time_to_complete_s": 23.25,
                  "planning_success_rate": 0.945, "collision_rate": 0.053},
    },
}
