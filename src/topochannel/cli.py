"""Command-line interface: ``topochannel COMMAND ...``.

Errors the library raises on purpose print one line on stderr and exit with status 2; no traceback.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys

from .config import EVENT_MODES, MESH_BACKENDS, METHODS, PlannerConfig, ascii_float, ascii_int
from .errors import InvalidConfigError, TopochannelError
from .plot.commands import register as register_pictures

__all__ = ["main", "build_parser"]


def _demo(args: argparse.Namespace) -> int:
    from .examples import road_scene
    from .planner import plan

    if args.seed < 0:
        raise InvalidConfigError(f"--seed must be >= 0, got {args.seed}")
    scene, ego, goal = road_scene(args.seed)
    cfg = PlannerConfig(event_mode=args.event_mode, mesh_backend=args.backend)
    methods = METHODS if args.method == "all" else (args.method,)
    report = {"scene": {"seed": args.seed, "nodes": scene.n, "ego": ego.position.tolist(), "goal": goal.tolist()},
              "plans": []}
    for m in methods:
        plan(scene, ego, goal, method=m, config=cfg)  # untimed: a process's first plan loads the compiled kernels
        report["plans"].append(plan(scene, ego, goal, method=m, config=cfg).summary())
    text = json.dumps(report, indent=2)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            fh.write(text + "\n")
        print(f"wrote {args.out}")
    if not args.out or args.verbose:
        for p in report["plans"]:
            segs = ", ".join(f"[{s['t_start']:.2f}, {s['t_end']:.2f}] s" for s in p["segments"])
            length = "-" if p["path_length_m"] is None else f"{p['path_length_m']:.2f} m"
            print(f"{p['method']:>16}: {p['status']:<14} path {length:>9}  "
                  f"{p['timings_ms']['total']:7.2f} ms  segments {segs}")
    return 0


_NEGATIVE_NUMBER = re.compile(r"^-(?:(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|inf|infinity|nan)$", re.IGNORECASE)
class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line on stderr (exit status 2); ``--help`` shows the usage.

    A value that starts with ``-`` and reads as a number (``-1e6``, ``-inf``) is taken as the option's value, as
    ``-1`` is: argparse's own test knows only digits and a point, and said ``--time -1e6`` "expected one argument".
    No value may be empty: ``--out ""`` wrote into the current folder, and ``--scheduler ""`` ran locally. Whole
    and decimal numbers are read in ASCII digits only (``--max-cycles 1_0`` was 10, ``--synthetic ٣`` seed 3).
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER
        # ``type=int`` and ``type=float`` of every option (subcommands' parsers are of this class too) read ASCII
        # decimal only; a value that is not one is argparse's usage error, "invalid int value: '1_0'"
        self.register("type", int, ascii_int)
        self.register("type", float, ascii_float)

    def parse_args(self, args=None, namespace=None):
        ns, extras = self.parse_known_args(args, namespace)
        if extras:  # named by the subcommand that was given them, whose --help lists what it takes
            self._chosen(ns).error(f"unrecognized arguments: {' '.join(extras)}")
        chosen = self._chosen(ns)
        for action in chosen._actions:  # an empty path meant the current folder, an empty address no cluster
            if getattr(ns, action.dest, None) == "" and action.dest != argparse.SUPPRESS:
                name = "/".join(action.option_strings) or action.metavar or action.dest
                chosen.error(f"argument {name}: must not be empty")
        return ns

    def _chosen(self, ns: argparse.Namespace) -> argparse.ArgumentParser:
        """The innermost subcommand's parser that ``ns`` chose (this one where it has no subcommands)."""
        for action in self._actions:
            if isinstance(action, argparse._SubParsersAction):
                sub = action.choices.get(getattr(ns, action.dest, None))
                if sub is not None:
                    return sub._chosen(ns) if isinstance(sub, _Parser) else sub
        return self

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``topochannel`` command.

    Returns
    -------
    argparse.ArgumentParser
        With the subcommands ``demo``, ``show``, ``animate``, ``scenarios`` and ``bench``; a usage error prints one
        line on stderr and exits with status 2. Each subcommand sets ``func``, its handler.
    """
    parser = _Parser(prog="topochannel", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="plan on the built-in synthetic road scene and print the result, with the "
                          "time of a warm plan (each method plans twice: a process's first plan loads the kernels)")
    demo.add_argument("--seed", type=int, default=1,
                      help="scene seed (default 1, whose plans reach every stage; on seed 0 channel-sequence and "
                      "Timed A* find no channel)")
    demo.add_argument("--method", choices=(*METHODS, "all"), default="all")
    demo.add_argument("--event-mode", choices=EVENT_MODES, default="exact")
    demo.add_argument("--backend", choices=MESH_BACKENDS, default=PlannerConfig().mesh_backend,
                      help="triangulation backend (default incremental, the built-in one; scipy: Qhull; triangle: "
                           "optional package); the plans are the same with each")
    demo.add_argument("--out", help="write the plans as JSON to this file")
    demo.add_argument("--verbose", action="store_true", help="print the table even with --out")
    demo.set_defaults(func=_demo)
    register_pictures(sub)
    from .cli_closed_loop import register as register_closed_loop

    register_closed_loop(sub)
    return parser



def main(argv: list[str] | None = None) -> int:
    """Run the command line; returns the exit status.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        The handler's status (0 on success); 2 for a usage error, or for one of the library's errors, an
        :class:`OSError` or a :class:`ValueError`, each printed as one line on stderr; 130 on Ctrl-C; 141 (a
        shell's status for SIGPIPE) when the reader of stdout has closed it, printing nothing; 0 after ``--help``.
        Other exceptions propagate.
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse already printed its one-line usage error
        return int(exc.code or 0)
    try:
        status = int(args.func(args) or 0)
        if sys.stdout is not None:  # None where the command was started with stdout closed (``>&-``)
            sys.stdout.flush()  # here, not at exit, where a reader gone away is Python's "Exception ignored"
        return status
    except TopochannelError as exc:
        print(f"topochannel: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader left (``| head``): no error to print, and none at exit's flush
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except (OSError, ValueError) as exc:
        print(f"topochannel: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("topochannel: interrupted; finished benchmark runs are kept, and the same command resumes",
              file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
