"""Benchmark harness: many scenarios, several methods, in parallel, with a resumable record of every run."""

from .paper import PAPER_RESULTS
from .runner import BenchResult, run_benchmark, warm_up

__all__ = ["run_benchmark", "BenchResult", "PAPER_RESULTS", "warm_up"]
