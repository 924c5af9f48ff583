"""A corridor (:class:`topochannel.corridor.Corridor`) at its time: the segment's triangles, the free space a local
planner may put the ego's centre in, the nodes' grown discs, the portals with their widths, start and subgoal."""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.figure import Figure

from ..config import is_finite_number
from ..corridor import Corridor
from ._common import PlotError, disc, new_figure, set_view

__all__ = ["plot_corridor", "FREE_SPACE_GID", "TRIANGLES_GID", "TURNED_GID", "PORTALS_GID"]

FREE_SPACE_GID = "free-space"
TRIANGLES_GID = "corridor-triangles"
TURNED_GID = "turned-triangles"
PORTALS_GID = "portals"
FREE_COLOUR = "tab:green"
TURNED_COLOUR = "tab:red"


def _patches(geometry) -> list:
    """Matplotlib path patches of a shapely (multi)polygon's pieces, holes kept."""
    import shapely
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path

    out = []
    for poly in shapely.get_parts(geometry):
        if poly.geom_type != "Polygon" or poly.is_empty:
            continue
        rings = [np.asarray(poly.exterior.coords)] + [np.asarray(r.coords) for r in poly.interiors]
        out.append(PathPatch(Path.make_compound_path(*(Path(r, closed=True) for r in rings))))
    return out


def plot_corridor(corridor: Corridor, clearance: float, ax: Axes | None = None, *,
                  size_px: tuple[int, int] = (900, 500), dpi: float = 100.0, margin: float = 2.0, legend: bool = True,
                  title: str | None = None) -> Figure:
    """Draw one corridor.

    Parameters
    ----------
    corridor : Corridor
        From :meth:`topochannel.Plan.corridor`.
    clearance : float, m
        The ego's radius plus its padding: the nodes' discs are grown by it, and the free space is what is left.
    ax : matplotlib Axes, optional
        Draw into these axes; default a new figure of ``size_px`` pixels at ``dpi``.
    size_px : (int, int)
        Width and height of a new figure in pixels (not used with ``ax``).
    dpi : float
        Dots per inch of a new figure (not used with ``ax``).
    margin : float, m
        Room around the corridor's triangles in the view.
    legend : bool
        Draw a legend to the right of the axes.
    title : str, optional
        Default the segment, its time and window; "" for none. A count of the triangles turned over is added.

    Returns
    -------
    Figure
        The free space is a :class:`~matplotlib.collections.PatchCollection` with gid ``free-space``, the triangles
        a :class:`~matplotlib.collections.PolyCollection` with gid ``corridor-triangles`` (those turned over or flat
        at ``t`` hatched in red too, gid ``turned-triangles``), the portals a
        :class:`~matplotlib.collections.LineCollection` with gid ``portals``. ``ax``'s figure where ``ax`` is
        given.

    Raises
    ------
    PlotError
        For a ``corridor`` that is not a :class:`~topochannel.corridor.Corridor`, a margin that is not a finite
        number >= 0, or (for a new figure) a size or dpi out of range.
    QueryError
        As :meth:`Corridor.free_space <topochannel.corridor.Corridor.free_space>`: a clearance that is not a finite
        number >= 0, or geometry past its range.
    """
    from matplotlib.collections import PatchCollection

    if not isinstance(corridor, Corridor):
        raise PlotError(f"corridor must be a topochannel Corridor, got {type(corridor).__name__}")
    if not (is_finite_number(margin) and margin >= 0):
        raise PlotError(f"margin={margin!r} must be a finite number >= 0 (m)")
    free = corridor.free_space(clearance)
    if ax is None:
        fig = new_figure(size_px, dpi)
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    v = corridor.vertices
    (x0, y0), (x1, y1) = v.reshape(-1, 2).min(axis=0) - margin, v.reshape(-1, 2).max(axis=0) + margin
    ax.add_collection(PolyCollection(v, facecolors="0.92", edgecolors="0.55", linewidths=0.8, zorder=1,
                                     gid=TRIANGLES_GID, label="corridor triangles"))
    turned = ~corridor.upright
    if turned.any():
        ax.add_collection(PolyCollection(v[turned], facecolors="none", edgecolors=TURNED_COLOUR, linewidths=1.2,
                                         hatch="xx", zorder=2.5, gid=TURNED_GID,
                                         label="turned over or flat"))
    ax.add_collection(PatchCollection(_patches(free), facecolors=FREE_COLOUR, edgecolors=FREE_COLOUR, alpha=0.35,
                                      zorder=2, gid=FREE_SPACE_GID, label=f"free space (clearance {clearance:g} m)"))
    p, r = corridor.node_points, corridor.node_radii
    with np.errstate(over="ignore"):
        seen = (p[:, 0] + r + clearance > x0) & (p[:, 0] - r - clearance < x1) & \
               (p[:, 1] + r + clearance > y0) & (p[:, 1] - r - clearance < y1)
    for k, i in enumerate(np.flatnonzero(seen)):
        ax.add_patch(disc(p[i], r[i] + clearance, (x0, y0, x1, y1), facecolor="none", edgecolor="0.4",
                          linestyle="--", linewidth=0.6, zorder=3, label="node disc + clearance" if k == 0 else None))
    ax.scatter(*p[seen].T, s=10, color="0.2", zorder=4)
    if len(corridor.portals):
        ax.add_collection(LineCollection(corridor.portal_points, colors="black", linewidths=1.4, zorder=5,
                                         gid=PORTALS_GID, label="portals (width, m)"))
        for mid, w in zip(corridor.portal_points.mean(axis=1), corridor.portal_widths()):
            ax.annotate(f"{w:.2f}", mid, fontsize=7, ha="center", va="bottom", zorder=6)
    ax.scatter(*corridor.start, marker="o", s=50, color="black", zorder=7, label="start")
    ax.scatter(*corridor.subgoal, marker="*", s=110, color="gold", edgecolors="black", linewidths=0.6, zorder=7,
               label="subgoal")
    set_view(ax, x0, y0, x1, y1)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    if title is None:
        title = (f"segment {corridor.segment} at t = {corridor.t:.2f} s (window [{corridor.t_start:.2f}, "
                 f"{corridor.t_end:.2f}] s)")
    n_turned = int(turned.sum())
    ax.set_title(title + (f", {n_turned} turned over" if n_turned and title else ""), fontsize=10)
    if legend:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    return fig
