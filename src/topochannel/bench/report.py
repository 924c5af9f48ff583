"""Benchmark outputs that are text: the per-run CSV row, ``summary.json`` and the Markdown table."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..sim.metrics import PAPER_KEYS
from ..sim.simulator import RunLog

if TYPE_CHECKING:
    from typing import Any

__all__ = ["CSV_FIELDS", "csv_row", "markdown_table", "json_safe"]

CSV_FIELDS = ("scenario", "method", "status", "time_to_complete_s", "cycles", "cycles_ok", "planning_success_rate",
              "collision", "collided", "min_gap_m", "driven_length_m", "mean_segments_per_plan", "latency_p50_s",
              "latency_max_s", "errors")

_LABELS = {"completion_rate": "completion", "mean_time_to_complete_s": "time to complete (s)",
           "planning_success_rate": "planning success", "collision_rate": "collision"}


def csv_row(log: RunLog) -> dict:
    """One run as a flat row of :data:`CSV_FIELDS`.

    Parameters
    ----------
    log : RunLog

    Returns
    -------
    dict
        By field: ``time_to_complete_s`` (s, NaN unless reached), ``cycles`` and ``cycles_ok`` (int),
        ``planning_success_rate`` (fraction), ``collision`` (0 or 1), ``collided`` (object ids joined by ``;``),
        ``min_gap_m`` and ``driven_length_m`` (m), ``mean_segments_per_plan`` (over the cycles that gave a path),
        ``latency_p50_s`` and ``latency_max_s`` (s, over the cycles with a finite latency), ``errors`` (count of
        cycles whose planner raised); NaN where there is nothing to compute a value from.
    """
    lat = log.latency[np.isfinite(log.latency)]
    ok = log.segments[log.cycle_ok]
    n = len(log.cycle_ok)
    return {
        "scenario": log.scenario, "method": log.method, "status": log.status,
        "time_to_complete_s": log.time_to_complete, "cycles": n, "cycles_ok": int(np.count_nonzero(log.cycle_ok)),
        "planning_success_rate": np.count_nonzero(log.cycle_ok) / n if n else math.nan,
        "collision": int(log.collision), "collided": ";".join(log.collided), "min_gap_m": log.min_gap,
        "driven_length_m": log.driven_length, "mean_segments_per_plan": float(np.mean(ok)) if len(ok) else math.nan,
        "latency_p50_s": float(np.median(lat)) if len(lat) else math.nan,
        "latency_max_s": float(lat.max()) if len(lat) else math.nan, "errors": len(log.errors),
    }


def json_safe(v: Any) -> Any:
    """``v`` with non-finite floats replaced by None (strict JSON).

    Parameters
    ----------
    v : object
        A value, or dicts, lists and tuples of values nested to any depth.

    Returns
    -------
    object
        A copy of the dicts and lists (tuples become lists), with every NaN or infinite float (``numpy.float64``
        too) replaced by None; other values as they are.
    """
    if isinstance(v, dict):
        return {k: json_safe(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [json_safe(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def _fmt(key: str, v) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if key.endswith("_rate"):
        return f"{100 * v:.1f}%"
    if key.startswith("latency"):
        return f"{1e3 * v:.1f} ms"
    if isinstance(v, float):
        return f"{v:.2f}"
    return str(v)


def markdown_table(methods: dict, paper: dict | None = None, paper_name: str = "paper") -> str:
    """A Markdown table of the per-method metrics, with the paper's four figures in rows beside ours.

    Parameters
    ----------
    methods : dict
        ``{method: {metric: value}}`` as :func:`topochannel.sim.summarize` gives; rows in its order.
    paper : dict, optional
        Reference figures in the same shape; a row under each method it has.
    paper_name : str
        The reference rows' ``source``.

    Returns
    -------
    str
        The table's lines, each ending in a newline: rates in percent, latencies in ms, other floats with two
        decimals, ``-`` for a value that is missing, None or NaN.
    """
    cols = ("runs", *PAPER_KEYS, "mean_path_length_m", "min_gap_m", "mean_segments_per_plan", "latency_p50_s",
            "latency_p99_s")
    head = ["method", "source", "runs", *(_LABELS[k] for k in PAPER_KEYS), "path (m)", "min gap (m)",
            "segments/plan", "latency p50", "latency p99"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for m, s in methods.items():
        lines.append("| " + " | ".join([m, "ours", *(_fmt(k, s.get(k)) for k in cols)]) + " |")
        if paper and m in paper:
            p = paper[m]
            lines.append("| " + " | ".join([m, paper_name, "-", *(_fmt(k, p.get(k)) for k in PAPER_KEYS),
                                            *["-"] * (len(cols) - 1 - len(PAPER_KEYS))]) + " |")
    return "\n".join(lines) + "\n"
