"""Command-line part of the closed loop: ``topochannel scenarios ...`` and ``topochannel bench ...`` for the
synthetic scenarios, scenario files and the data sets."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .config import METHODS, PlannerConfig, check_methods
from .errors import check_option

__all__ = ["register"]

PAPER_SETS = ("none", "synthetic", "nuscenes")


def _sim_config(args):
    from .sim import SimConfig

    return SimConfig(goal_tolerance=args.goal_tolerance, max_cycles=args.max_cycles, warm_start=args.warm_start)


def _scenarios_synthetic(args) -> int:
    from .formats import save_scenario
    from .synthetic import parse_seeds, synthetic_scenario

    out = Path(args.out)
    seeds = parse_seeds(args.seeds)
    for s in seeds:
        save_scenario(synthetic_scenario(s), out / f"synthetic-{s:04d}.json")
    print(f"wrote {len(seeds)} scenario files to {out}")
    return 0


def _bench(args, scenarios, paper_set: str) -> int:
    from .bench import PAPER_RESULTS, run_benchmark

    check_option("--paper", paper_set, PAPER_SETS)
    paper = None if paper_set == "none" else PAPER_RESULTS[paper_set]
    res = run_benchmark(scenarios, check_methods(args.methods), PlannerConfig.from_strings(args.planner), out=args.out,
                        jobs=args.jobs, sim=_sim_config(args), scheduler=args.scheduler, paper=paper,
                        paper_name=f"paper ({paper_set})", progress=not args.no_progress)
    print((Path(args.out) / "results.md").read_text(encoding="utf-8"), end="")
    print(f"{res.ran} run(s) done, {res.resumed} found done, in {res.wall_time_s:.1f} s; outputs in {res.out}")
    failed = [log for log in res.logs if log.errors and len(log.errors) == len(log.cycle_status)]
    if failed:  # a setting or a scenario every cycle refuses: the table alone shows only 0% planning success
        print(f"topochannel: warning: every cycle of {len(failed)} of {len(res.logs)} run(s) raised an error, the "
              f"first in {failed[0].scenario} ({failed[0].method}) at {failed[0].errors[0]}", file=sys.stderr)
    return 0


def _bench_synthetic(args) -> int:
    from .synthetic import parse_seeds, synthetic_scenarios

    return _bench(args, synthetic_scenarios(parse_seeds(args.seeds)), "synthetic")


def _bench_run(args) -> int:
    return _bench(args, [Path(f) for f in args.files], args.paper)


def _bench_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--methods", default=",".join(METHODS), help=f"comma-separated (default {','.join(METHODS)})")
    p.add_argument("--out", required=True, help="output directory; runs already recorded there are skipped")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    p.add_argument("--scheduler", help="run on a Dask cluster at this address, e.g. tcp://HOST:8786")
    p.add_argument("--planner", action="append", metavar="KEY=VALUE",
                   help="a PlannerConfig field, e.g. --planner alpha=0.5 (repeatable)")
    p.add_argument("--max-cycles", type=int, default=None, help="cycles per run at most (default: time limit)")
    p.add_argument("--goal-tolerance", type=float, default=0.5,
                   help="goal reached within this distance, m (default 0.5)")
    p.add_argument("--warm-start", action=argparse.BooleanOptionalAction, default=True,
                   help="give each cycle's plan to the next, which carries its mesh on by flips: the same plans, "
                        "faster (default); --no-warm-start triangulates every cycle anew")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``scenarios`` and ``bench`` commands to the ``topochannel`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``topochannel`` parser's subcommands; the data sets' ``scenarios DATASET`` and ``bench DATASET`` are
        added too (:func:`topochannel.datasets.cli.register`).
    """
    sc = subparsers.add_parser("scenarios", help="write scenario files")
    sc_sub = sc.add_subparsers(dest="scenarios_command", required=True)
    syn = sc_sub.add_parser("synthetic", help="the paper's synthetic road scenarios, one file per seed")
    syn.add_argument("--seeds", default="0-199", help="seeds, e.g. 0-199 or 3,5,10-12 (default 0-199)")
    syn.add_argument("--out", required=True, help="output directory")
    syn.set_defaults(func=_scenarios_synthetic)

    b = subparsers.add_parser("bench", help="run methods in closed loop over scenarios and report metrics")
    b_sub = b.add_subparsers(dest="bench_command", required=True)
    bs = b_sub.add_parser("synthetic", help="the paper's synthetic experiment")
    bs.add_argument("--seeds", default="0-199", help="seeds, e.g. 0-199 (default 0-199)")
    _bench_options(bs)
    bs.set_defaults(func=_bench_synthetic)
    br = b_sub.add_parser("run", help="scenario files")
    br.add_argument("files", nargs="+", metavar="FILE", help="scenario JSON files (docs/scenario-format.md)")
    br.add_argument("--paper", default="none", help=f"paper figures to show beside ours: {', '.join(PAPER_SETS)}")
    _bench_options(br)
    br.set_defaults(func=_bench_run)
    from .datasets.cli import register as register_datasets

    register_datasets(sc_sub, b_sub, _bench_options, _bench)
