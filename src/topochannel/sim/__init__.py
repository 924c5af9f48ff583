"""Closed-loop simulation of a planner in a scenario, and the metrics of its runs."""

from .metrics import METRIC_KEYS, summarize
from .simulator import CycleStatus, RunLog, RunStatus, SimConfig, follow_path, footprint_gaps, simulate

__all__ = ["SimConfig", "RunLog", "RunStatus", "CycleStatus", "simulate", "follow_path", "footprint_gaps",
           "summarize", "METRIC_KEYS"]
