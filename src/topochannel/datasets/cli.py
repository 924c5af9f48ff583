"""``topochannel scenarios|bench nuscenes|ethucy|citr``: a data set as scenario files, or benchmarked."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from tqdm import tqdm

from ..scenario import repeated_name
from . import DATASETS, load_dataset, node_counts
from .root import DatasetError

if TYPE_CHECKING:
    from collections.abc import Callable

__all__ = ["register", "dataset_options"]


def dataset_options(args: argparse.Namespace) -> dict:
    """The loader options given on the command line (only those the user set).

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of ``scenarios DATASET`` or ``bench DATASET``.

    Returns
    -------
    dict
        ``scenes`` (list of str, from ``--scene``), ``seed``, ``tasks``, ``fps`` (1/s) where given, and
        ``recorded_only=False`` for ``--always-present``: keyword arguments of :func:`load_dataset`.
    """
    opts = {}
    if args.scene:
        opts["scenes"] = args.scene
    for name in ("seed", "tasks", "fps"):
        v = getattr(args, name, None)
        if v is not None:
            opts[name] = v
    if getattr(args, "always_present", False):
        opts["recorded_only"] = False
    return opts


def _scenarios(args: argparse.Namespace) -> int:
    from ..formats import save_scenario

    opts = dataset_options(args)
    scenarios = load_dataset(args.dataset, args.data_root, **opts)
    twice = repeated_name(scenarios)
    if twice is not None:  # the second file replaced the first, and the count said both were written
        raise DatasetError(f"{args.dataset}: {twice[1]} scenarios are named {twice[0]!r}, so their files "
                           "would replace one another; none written (scenes or objects of one name, or of names that "
                           "differ only in characters other than letters, digits, '.', '_' and '-')")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    # The bar shows on a terminal only (tqdm's disable=None), so piped output stays the summary alone.
    for sc in tqdm(scenarios, desc="files", unit="file", disable=None, leave=False):
        save_scenario(sc, out / f"{sc.name}.json")
    print(f"wrote {len(scenarios)} scenario file(s) to {out}")
    for name, why in scenarios.skipped.items():
        print(f"skipped {name}: {why}")
    if args.dataset == "nuscenes" or args.node_counts:
        rows = [node_counts(sc) for sc in scenarios]
        print(f"{'scenario':<40} {'nodes':>6} {'objects':>8} {'present':>8} {'object nodes':>13} {'virtual':>8}")
        for r in rows:
            print(f"{r['scenario']:<40} {r['nodes']:>6} {r['objects']:>8} {r['present']:>8} {r['object_nodes']:>13}"
                  f" {r['virtual']:>8}")
        if rows:
            n = len(rows)
            print(f"{'mean':<40} {sum(r['nodes'] for r in rows) / n:>6.0f} {sum(r['objects'] for r in rows) / n:>8.1f}"
                  f" {sum(r['present'] for r in rows) / n:>8.1f} {sum(r['object_nodes'] for r in rows) / n:>13.0f}"
                  f" {sum(r['virtual'] for r in rows) / n:>8.0f}")
    return 0


def _dataset_arguments(p: argparse.ArgumentParser, dataset: str) -> None:
    p.add_argument("--data-root", help="folder holding nuscenes/, ethucy/, citr/ (default: $TOPOCHANNEL_DATA_ROOT, "
                                       "else ../shared/data)")
    p.add_argument("--scene", action="append", help="load only this scene (repeatable)")
    if dataset == "ethucy":
        p.add_argument("--seed", type=int, help="seed of the task rule (default 0)")
        p.add_argument("--tasks", type=int, help="tasks per scene (default 4)")
    if dataset in ("ethucy", "citr"):
        p.add_argument("--fps", type=float, help="frame rate of the frame numbers (ethucy 25, citr 29.97)")
        p.add_argument("--always-present", action="store_true",
                       help="every object in the scene for the whole task, its track extrapolated before its first "
                            "sample and after its last (default: only while recorded)")


def _bench_dataset(args: argparse.Namespace) -> int:
    scenarios = load_dataset(args.dataset, args.data_root, **dataset_options(args))
    for name, why in scenarios.skipped.items():
        print(f"skipped {name}: {why}")
    return args.run_bench(args, list(scenarios), "nuscenes" if args.dataset == "nuscenes" else "none")


def register(scenarios_sub: argparse._SubParsersAction, bench_sub: argparse._SubParsersAction,
             bench_options: Callable[[argparse.ArgumentParser], None],
             run_bench: Callable[[argparse.Namespace, list, str], int]) -> None:
    """Add ``scenarios DATASET`` and ``bench DATASET`` for every data set.

    Parameters
    ----------
    scenarios_sub, bench_sub : argparse._SubParsersAction
        The sub-parser actions of the ``scenarios`` and ``bench`` commands.
    bench_options : callable(parser)
        Adds the benchmark options to a parser.
    run_bench : callable(args, scenarios, paper_set) -> int
        Runs the benchmark on a list of scenarios and returns the exit status; ``paper_set`` is ``"nuscenes"`` for
        nuScenes, else ``"none"``.
    """
    for name in DATASETS:
        p = scenarios_sub.add_parser(name, help=f"write the {name} scenarios as scenario files")
        _dataset_arguments(p, name)
        p.add_argument("--out", required=True, help="folder to write <scenario>.json files into")
        p.add_argument("--node-counts", action="store_true", help="print node counts (always for nuscenes)")
        p.set_defaults(func=_scenarios, dataset=name)
        b = bench_sub.add_parser(name, help=f"run the methods in closed loop on the {name} scenarios")
        _dataset_arguments(b, name)
        bench_options(b)
        b.set_defaults(func=_bench_dataset, dataset=name, run_bench=run_bench)
