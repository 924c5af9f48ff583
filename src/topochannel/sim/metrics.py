"""Metrics of closed-loop runs, after the paper's evaluation: per method over a set of runs.

All rates are fractions in [0, 1]. Runs are taken in the order given; :func:`summarize` sorts them by scenario
name first so that the figures do not depend on the order in which runs finished.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

from ..config import is_finite_number
from ..errors import InvalidConfigError
from .simulator import RecordError, RunLog

__all__ = ["completion_rate", "mean_time_to_complete", "planning_success_rate", "collision_rate",
           "latency_percentiles", "summarize", "METRIC_KEYS", "PAPER_KEYS"]

PAPER_KEYS = ("completion_rate", "mean_time_to_complete_s", "planning_success_rate", "collision_rate")
"""The four metrics the paper reports, in its order."""

METRIC_KEYS = ("runs", *PAPER_KEYS, "cycles", "min_gap_m", "mean_min_gap_m", "mean_driven_length_m",
               "mean_path_length_m", "mean_segments_per_plan", "latency_p50_s", "latency_p99_s")


def _checked_logs(logs: Iterable[RunLog]) -> list[RunLog]:
    """``logs`` as a list, read once (a generator was used up by :func:`summarize`'s first pass, and its runs went
    uncounted), or :class:`RecordError` where it is not an iterable of :class:`RunLog` (one alone, a str, a dict)."""
    if isinstance(logs, (RunLog, str, bytes, dict)) or not isinstance(logs, Iterable):
        raise RecordError(f"logs must be a sequence of RunLog, got {type(logs).__name__}")
    logs = list(logs)
    bad = next((g for g in logs if not isinstance(g, RunLog)), None)
    if bad is not None:
        raise RecordError(f"logs must be RunLog objects, got {type(bad).__name__}")
    return logs


def completion_rate(logs: Iterable[RunLog]) -> float:
    """Fraction of runs that reached the goal within the time limit (NaN for no runs).

    Parameters
    ----------
    logs : iterable of RunLog

    Returns
    -------
    float, dimensionless
        In [0, 1].

    Raises
    ------
    RecordError
        Where ``logs`` is not an iterable of :class:`RunLog`.
    """
    logs = _checked_logs(logs)
    return float(np.mean([g.completed for g in logs])) if len(logs) else math.nan


def mean_time_to_complete(logs: Iterable[RunLog]) -> float:
    """Mean time to reach the goal over the completed runs, s (NaN if none completed).

    Parameters
    ----------
    logs : iterable of RunLog

    Returns
    -------
    float, s
        The mean of the completed runs' ``time_to_complete``.

    Raises
    ------
    RecordError
        Where ``logs`` is not an iterable of :class:`RunLog`.
    """
    logs = _checked_logs(logs)
    done = [g.time_to_complete for g in logs if g.completed]
    return float(np.mean(done)) if done else math.nan


def planning_success_rate(logs: Iterable[RunLog]) -> float:
    """Fraction of all planning cycles, over all runs, whose plan gave a path to drive (NaN for no cycles).

    Parameters
    ----------
    logs : iterable of RunLog

    Returns
    -------
    float, dimensionless
        In [0, 1]: cycles with ``cycle_ok`` over all cycles, so a run of many cycles weighs more than a short one.

    Raises
    ------
    RecordError
        Where ``logs`` is not an iterable of :class:`RunLog`.
    """
    logs = _checked_logs(logs)
    ok = sum(int(np.count_nonzero(g.cycle_ok)) for g in logs)
    n = sum(len(g.cycle_ok) for g in logs)
    return ok / n if n else math.nan


def collision_rate(logs: Iterable[RunLog]) -> float:
    """Fraction of runs with at least one collision (NaN for no runs).

    Parameters
    ----------
    logs : iterable of RunLog

    Returns
    -------
    float, dimensionless
        In [0, 1].

    Raises
    ------
    RecordError
        Where ``logs`` is not an iterable of :class:`RunLog`.
    """
    logs = _checked_logs(logs)
    return float(np.mean([g.collision for g in logs])) if len(logs) else math.nan


def latency_percentiles(logs: Iterable[RunLog], q: Sequence[float] = (50, 99)) -> tuple[float, ...]:
    """Percentiles of the planning latency over all cycles of all runs, s (NaN for no timed cycles).

    Parameters
    ----------
    logs : iterable of RunLog
    q : sequence of float, dimensionless
        Percentiles, each in [0, 100].

    Returns
    -------
    tuple of float, s
        One per ``q``, over the cycles with a finite latency (those whose planner raised have none), as
        :func:`numpy.percentile` gives them (linear interpolation).

    Raises
    ------
    InvalidConfigError
        For ``q`` that is not a sequence of numbers each in [0, 100] (a ``ValueError`` too, as numpy's was; it
        was raised only where there were timed cycles, and text, ``None`` or a bare number were Python's errors).
    RecordError
        Where ``logs`` is not an iterable of :class:`RunLog`.
    """
    if isinstance(q, (str, bytes)) or not isinstance(q, (Sequence, np.ndarray)) \
            or not all(is_finite_number(v) and 0 <= v <= 100 for v in q):
        raise InvalidConfigError(f"q={q!r:.60} must be a sequence of percentiles, numbers from 0 to 100")
    logs = _checked_logs(logs)
    lat = np.concatenate([g.latency for g in logs]) if len(logs) else np.empty(0)
    lat = lat[np.isfinite(lat)]
    return tuple(float(np.percentile(lat, v)) if len(lat) else math.nan for v in q)


def summarize(logs: Iterable[RunLog]) -> dict:
    """Per-method metrics: ``{method: {key: value}}`` with the keys of :data:`METRIC_KEYS`.

    ``min_gap_m`` is the smallest ego-to-footprint gap over all runs (negative: overlap), ``mean_min_gap_m`` the
    mean of each run's smallest gap (runs in which no object was ever present left out, for both),
    ``mean_driven_length_m`` the mean distance driven per run, ``mean_path_length_m`` the mean distance driven to the
    goal over the completed runs (the path length of method.md's metrics, beside the time to complete; NaN if none
    completed), ``mean_segments_per_plan`` the mean number of channel segments over successful cycles.

    Parameters
    ----------
    logs : iterable of RunLog

    Returns
    -------
    dict of str to dict
        By method, in name order: ``runs`` and ``cycles`` (int), rates as fractions in [0, 1], keys ending ``_s``
        in s and ``_m`` in m; NaN where a value has nothing to be computed from.

    Raises
    ------
    RecordError
        Where ``logs`` is not an iterable of :class:`RunLog` (one RunLog alone, None, a dict, other objects).
    """
    logs = _checked_logs(logs)
    out = {}
    for method in sorted({g.method for g in logs}):
        runs = sorted((g for g in logs if g.method == method), key=lambda g: g.scenario)
        gaps = [g.min_gap for g in runs if math.isfinite(g.min_gap)]
        segs = np.concatenate([g.segments[g.cycle_ok] for g in runs]) if runs else np.empty(0)
        p50, p99 = latency_percentiles(runs)
        out[method] = {
            "runs": len(runs),
            "completion_rate": completion_rate(runs),
            "mean_time_to_complete_s": mean_time_to_complete(runs),
            "planning_success_rate": planning_success_rate(runs),
            "collision_rate": collision_rate(runs),
            "cycles": int(sum(len(g.cycle_ok) for g in runs)),
            "min_gap_m": float(min(gaps)) if gaps else math.nan,
            "mean_min_gap_m": float(np.mean(gaps)) if gaps else math.nan,
            "mean_driven_length_m": float(np.mean([g.driven_length for g in runs])) if runs else math.nan,
            "mean_path_length_m": float(np.mean(done)) if (done := [g.driven_length for g in runs if g.completed])
            else math.nan,
            "mean_segments_per_plan": float(np.mean(segs)) if len(segs) else math.nan,
            "latency_p50_s": p50,
            "latency_p99_s": p99,
        }
    return out
