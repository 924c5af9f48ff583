"""Closed-loop simulation of a planner in a scenario, and the metrics of its runs."""

from .metrics import METRIC_KEYS, summarize
from .simulator import CycleStatus, RunLog, RunStatus, SimConfig, footprint_gaps, simulate

__all__ = ["SimConfig", "RunLog", "RunStatus", "CycleStatus", "simulate", "footprint_gaps",
           "summarize", "METRIC_KEYS"]
