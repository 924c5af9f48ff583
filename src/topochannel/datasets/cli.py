"""``topochannel scenarios nuscenes|ethucy|citr``: turn a data set into scenario files."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..errors import InvalidConfigError
from . import DATASETS, load_dataset, node_counts

__all__ = ["register", "dataset_options"]


def dataset_options(args: argparse.Namespace) -> dict:
    """The loader options given on the command line (only those the user set)."""
    opts = {}
    if args.scene:
        opts["scenes"] = args.scene
    for name in ("seed", "tasks", "fps"):
        v = getattr(args, name, None)
        if v is not None:
            opts[name] = v
    return opts


def _scenarios(args: argparse.Namespace) -> int:
    from ..formats import save_scenario

    opts = dataset_options(args)
    if args.dataset != "ethucy" and ("seed" in opts or "tasks" in opts):
        raise InvalidConfigError("--seed and --tasks apply to ethucy only")
    if args.dataset == "nuscenes" and "fps" in opts:
        raise InvalidConfigError("--fps applies to ethucy and citr only")
    scenarios = load_dataset(args.dataset, args.data_root, **opts)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for sc in scenarios:
        save_scenario(sc, out / f"{sc.name}.json")
    print(f"wrote {len(scenarios)} scenario file(s) to {out}")
    for name, why in scenarios.skipped.items():
        print(f"skipped {name}: {why}")
    if args.dataset == "nuscenes" or args.node_counts:
        rows = [node_counts(sc) for sc in scenarios]
        print(f"{'scenario':<40} {'nodes':>6} {'objects':>8} {'object nodes':>13} {'virtual':>8}")
        for r in rows:
            print(f"{r['scenario']:<40} {r['nodes']:>6} {r['objects']:>8} {r['object_nodes']:>13} {r['virtual']:>8}")
        if rows:
            n = len(rows)
            print(f"{'mean':<40} {sum(r['nodes'] for r in rows) / n:>6.0f} {sum(r['objects'] for r in rows) / n:>8.1f}"
                  f" {sum(r['object_nodes'] for r in rows) / n:>13.0f} {sum(r['virtual'] for r in rows) / n:>8.0f}")
    return 0


def register(subparsers) -> None:
    """Add the ``scenarios`` command to the ``topochannel`` parser's subparsers."""
    p = subparsers.add_parser("scenarios", help="write a real data set's scenarios as scenario files")
    p.add_argument("dataset", choices=DATASETS)
    p.add_argument("--data-root", help="folder holding nuscenes/, ethucy/, citr/ (default: $TOPOCHANNEL_DATA_ROOT, "
                                       "else ../shared/data)")
    p.add_argument("--out", required=True, help="folder to write <scenario>.json files into")
    p.add_argument("--scene", action="append", help="load only this scene (repeatable)")
    p.add_argument("--seed", type=int, help="ethucy: seed of the task rule (default 0)")
    p.add_argument("--tasks", type=int, help="ethucy: tasks per scene (default 4)")
    p.add_argument("--fps", type=float, help="frame rate of the frame numbers (ethucy 25, citr 29.97)")
    p.add_argument("--node-counts", action="store_true", help="print node counts (always for nuscenes)")
    p.set_defaults(func=_scenarios)
