"""Pictures: plans, closed-loop animations and benchmark charts (matplotlib, headless). Nothing in the core
imports this subpackage.

Every function returns a :class:`matplotlib.figure.Figure` drawn on an Agg canvas (no display needed, no pyplot
state), so it works the same in scripts, tests and notebooks (``display(fig)`` or ``fig`` as a cell's last line).

- :func:`plot_plan`: one plan on its mesh, with its channel segments, anchors, subgoals and path.
- :func:`plot_corridor`: one segment's corridor at a time of its window: its triangles, the free space, the nodes'
  grown discs, the portals with their widths.
- :func:`plot_latency`: planning latency per cycle for several methods.
- :func:`closed_loop_frames`, :func:`render_animation`, :func:`draw_frame`: a closed-loop run of several methods
  overlaid, as a GIF or MP4.

Submodules are imported on first use, so that ``topochannel`` commands that draw nothing do not load matplotlib.
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "PlotError": "._common",
    "METHOD_STYLES": "._common",
    "new_figure": "._common",
    "save_figure": "._common",
    "plot_plan": ".plan_figure",
    "channel_collections": ".plan_figure",
    "plot_corridor": ".corridor_figure",
    "plot_latency": ".latency",
    "Frame": ".animation",
    "MethodState": ".animation",
    "closed_loop_frames": ".animation",
    "colliding_objects": ".animation",
    "draw_frame": ".animation",
    "render_animation": ".animation",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(_EXPORTS[name], __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
