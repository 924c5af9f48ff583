"""``topochannel show`` and ``topochannel animate``: pictures from the command line.

Importing this module does not import matplotlib; the handlers do, when they run.
"""

from __future__ import annotations

import argparse

from ..config import EVENT_MODES

__all__ = ["register", "parse_size"]

def parse_size(text: str) -> tuple[int, int]:
    """``"WIDTHxHEIGHT"`` in pixels, for example ``"900x500"``.

    Parameters
    ----------
    text : str
        Two whole numbers joined by ``x`` or ``X``.

    Returns
    -------
    (int, int)
        Width and height in pixels; their range is checked where the figure is made
        (:func:`~._common.new_figure`).

    Raises
    ------
    PlotError
        For text that is not two whole numbers joined by ``x``.
    """
    from ._common import PlotError

    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise PlotError(f"--size must be WIDTHxHEIGHT in pixels (for example 900x500), got {text!r}") from None
    return w, h


def _scenario(args: argparse.Namespace):
    if args.synthetic is not None:
        from ..synthetic import synthetic_scenario
        from ._common import PlotError

        if args.synthetic < 0:
            raise PlotError(f"--synthetic must be a seed >= 0, got {args.synthetic}")
        return synthetic_scenario(args.synthetic)
    from ..formats import load_scenario

    return load_scenario(args.scenario)


def _show(args: argparse.Namespace) -> int:
    from ..config import METHODS, PlannerConfig
    from ..errors import check_option
    from ..planner import plan
    from ._common import FIGURE_FORMATS, PlotError, check_output, save_figure
    from .plan_figure import plot_plan

    check_option("method", args.method, METHODS)
    if args.at is not None and args.corridor is None:
        raise PlotError("--at is the time of a corridor: give --corridor SEGMENT too")
    size = parse_size(args.size)
    check_output(args.out, FIGURE_FORMATS)
    scenario = _scenario(args)
    view = scenario.scene_at(args.time)
    cfg = PlannerConfig(event_mode=args.event_mode)
    p = plan(view.scene, view.ego, scenario.goal, method=args.method, config=cfg)
    if args.corridor is not None:
        from .corridor_figure import plot_corridor

        c = p.corridor(args.corridor, args.at)
        clearance = view.ego.radius + cfg.padding
        fig = plot_corridor(c, clearance, size_px=size, dpi=args.dpi,
                            title=f"{scenario.name} at {view.time:g} s, {args.method}: segment {c.segment} at "
                                  f"+{c.t:.2f} s (window {c.t_start:.2f}-{c.t_end:.2f} s)")
        save_figure(fig, args.out)
        turned = int((~c.upright).sum())
        print(f"wrote {args.out} ({args.method}: segment {c.segment} of {len(p.segments)}, {len(c.nodes)} "
              f"triangle(s) at t = {c.t:.3f} s after the plan" + (f", {turned} turned over" if turned else "")
              + f"; free space at clearance {clearance:g} m)")
        return 0
    fig = plot_plan(p, view.scene, ego=view.ego, goal=scenario.goal, size_px=size, dpi=args.dpi,
                    title=f"{scenario.name} at t = {view.time:g} s: {args.method}, {p.status.value}, "
                          f"{len(p.segments)} segment(s)")
    save_figure(fig, args.out)
    print(f"wrote {args.out} ({args.method}: {p.status.value}, {len(p.segments)} segment(s))")
    return 0


def _animate(args: argparse.Namespace) -> int:
    from ..config import PlannerConfig, check_methods
    from ._common import PlotError
    from .animation import check_animation_output, closed_loop_frames, frame_rate, render_animation

    methods = check_methods(args.methods)
    if args.select is not None and args.select not in methods:
        raise PlotError(f"--select {args.select!r} is not one of --methods: {', '.join(methods)}")
    size = parse_size(args.size)
    check_animation_output(args.out)
    if args.every < 1:
        raise PlotError(f"--every must be >= 1, got {args.every}")
    scenario = _scenario(args)
    frame_rate(scenario.dt, args.every, args.fps)  # before the simulation, which can take a while
    progress = not args.no_progress
    frames = closed_loop_frames(scenario, methods, PlannerConfig(event_mode=args.event_mode), args.duration,
                                progress=progress)
    n = render_animation(scenario, frames, args.out, args.select, every=args.every, size_px=size, dpi=args.dpi,
                         fps=args.fps, show_mesh=not args.no_mesh, progress=progress)
    last = frames[-1]
    summary = ", ".join(
        f"{m}: {'arrived' if s.reached else 'not arrived'}, "
        f"{sum(f.methods[m].collision for f in frames)} colliding step(s)" for m, s in last.methods.items())
    print(f"wrote {args.out}: {n} frames, t = 0 to {last.t:g} s ({summary})")
    return 0


def _source(p: argparse.ArgumentParser) -> None:
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("scenario", nargs="?", help="scenario file (JSON, see topochannel.formats)")
    src.add_argument("--synthetic", type=int, metavar="SEED", help="the built-in synthetic road of this seed")
    p.add_argument("--event-mode", default="exact", help=f"topological event prediction: {', '.join(EVENT_MODES)}")
    p.add_argument("--dpi", type=float, default=100.0, help="dots per inch (default 100)")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``show`` and ``animate`` subcommands.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``topochannel`` parser's subcommands.
    """
    show = subparsers.add_parser("show", help="draw one plan (mesh, nodes, channel segments, anchors, path), or one "
                                              "segment's corridor")
    _source(show)
    show.add_argument("--method", default="channel-sequence", help="channel-sequence (default), timed-astar or astar")
    show.add_argument("--time", type=float, default=0.0, help="scenario time to plan at, s (default 0)")
    show.add_argument("--size", default="900x500", help="picture size WIDTHxHEIGHT in pixels (default 900x500)")
    show.add_argument("--corridor", type=int, metavar="SEGMENT",
                      help="draw this channel segment's corridor (its triangles, free space and portals) instead")
    show.add_argument("--at", type=float, metavar="SECONDS",
                      help="with --corridor: the time after the plan, in the segment's window (default the time of "
                           "the mesh it was found in)")
    show.add_argument("--out", required=True, help="picture file: .png, .svg or .pdf")
    show.set_defaults(func=_show)

    anim = subparsers.add_parser("animate", help="animate a closed-loop run of several methods, overlaid")
    _source(anim)
    anim.add_argument("--methods", default="channel-sequence,timed-astar,astar",
                      help="comma-separated methods to run (default all three)")
    anim.add_argument("--select", help="method whose channel segments are drawn (default channel-sequence)")
    anim.add_argument("--duration", type=float, help="seconds to simulate (default the scenario's time limit)")
    anim.add_argument("--every", type=int, default=1, help="draw every N-th simulation step (default 1)")
    anim.add_argument("--fps", type=float, help="frames per second of the file (default real time)")
    anim.add_argument("--size", default="800x400", help="frame size WIDTHxHEIGHT in pixels (default 800x400)")
    anim.add_argument("--no-mesh", action="store_true", help="do not draw the selected method's mesh")
    anim.add_argument("--no-progress", action="store_true", help="no progress bars")
    anim.add_argument("--out", required=True, help="animation file: .gif, or .mp4 where ffmpeg is installed")
    anim.set_defaults(func=_animate)
