"""A plan on its mesh: nodes by kind with velocities, channel segments with their time windows, anchors, subgoals
and the path."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.figure import Figure

from ..mesh import Mesh
from ..planner import Plan
from ..scene import KINDS, Ego, Scene, read_floats
from ._common import KIND_COLOURS, TRANSMITTED_COLOUR, PlotError, disc, method_style, new_figure, set_view

if TYPE_CHECKING:
    from collections.abc import Sequence

    from matplotlib.lines import Line2D
    from numpy.typing import ArrayLike

    from ..channel import Segment

__all__ = ["plot_plan", "channel_collections", "draw_mesh", "draw_segments", "draw_nodes", "draw_path",
           "SEGMENT_GID", "ANCHOR_GID"]

SEGMENT_GID = "channel-segment-{}"
ANCHOR_GID = "anchor-{}"
SEGMENT_ALPHA = 0.35  # face opacity of a channel segment


def _segment_colours(n: int) -> list:
    from matplotlib import colormaps

    cmap = colormaps["tab10"]
    return [cmap(j % 10) for j in range(n)]


def plan_mesh(plan: Plan) -> Mesh:
    """The mesh of the plan's first segment, or (for a plan without segments) a triangulation of its points.

    Parameters
    ----------
    plan : Plan

    Returns
    -------
    Mesh
        The first segment's own mesh object; for a plan without segments a new mesh of ``plan.points`` (m) at
        zero radii.

    Raises
    ------
    MeshError
        For a plan without segments, where the backend cannot triangulate its points.
    """
    if plan.segments:
        return plan.segments[0].mesh
    return Mesh(plan.points, np.zeros(len(plan.points)))


def draw_mesh(ax: Axes, mesh: Mesh, color: str = "0.75", linewidth: float = 0.5) -> LineCollection:
    """Draw the mesh edges as light lines; returns the collection (gid ``mesh``).

    Parameters
    ----------
    ax : matplotlib Axes
    mesh : Mesh
        Drawn at its points, m.
    color : str
        A matplotlib colour.
    linewidth : float
        Line width in points.

    Returns
    -------
    LineCollection
        One line per mesh edge, added to ``ax``.
    """
    lines = LineCollection(mesh.points[mesh.edges], colors=color, linewidths=linewidth, zorder=1, gid="mesh")
    ax.add_collection(lines)
    return lines


def draw_segments(ax: Axes, segments: Sequence[Segment], colours: Sequence | None = None,
                  label: bool = True) -> tuple[list, list]:
    """Fill each segment's triangles (at its own mesh time) in its own colour and outline the anchor triangles.

    Parameters
    ----------
    ax : matplotlib Axes
    segments : sequence of Segment
        A plan's channel segments (``plan.segments``), each drawn at its mesh's points, m.
    colours : sequence of matplotlib colours, optional
        One per segment; default the ``tab10`` colours in turn.
    label : bool
        Give each segment a legend label with its time window (s), and the first anchor triangle one.

    Returns
    -------
    segments : list of PolyCollection
        One per segment, gid ``channel-segment-J``, vertices ``segment.mesh.points[segment.triangles]``.
    anchors : list of PolyCollection
        For each segment J >= 1 its first triangle (shared with segment J - 1), gid ``anchor-J``.
    """
    colours = _segment_colours(len(segments)) if colours is None else colours
    polys, anchors = [], []
    for j, seg in enumerate(segments):
        verts = seg.mesh.points[np.asarray(seg.triangles, dtype=np.intp)]
        lab = f"segment {j}: [{seg.t_start:.2f}, {seg.t_end:.2f}] s" if label else None
        pc = PolyCollection(verts, facecolors=[colours[j]], edgecolors=[colours[j]], alpha=SEGMENT_ALPHA,
                            linewidths=0.8, zorder=2, gid=SEGMENT_GID.format(j), label=lab)
        ax.add_collection(pc)
        polys.append(pc)
    for j, seg in enumerate(segments):
        if j > 0:
            verts = seg.mesh.points[np.asarray(seg.triangles[:1], dtype=np.intp)]
            a = PolyCollection(verts, facecolors="none", edgecolors="black", linewidths=1.4, hatch="/",
                               zorder=3, gid=ANCHOR_GID.format(j),
                               label="anchor triangle" if (label and j == 1) else None)
            ax.add_collection(a)
            anchors.append(a)
    return polys, anchors


def draw_nodes(ax: Axes, plan: Plan, scene: Scene | None = None, arrow_scale: float = 1.0) -> None:
    """Nodes at their present positions coloured by kind, own velocities as dark arrows and transmitted velocities
    (those the planner took from a neighbour) as light arrows. Helper corner nodes are not drawn.

    Parameters
    ----------
    ax : matplotlib Axes
    plan : Plan
        Its first ``n_scene_nodes`` points (m) and velocities (m/s) are drawn; nodes that received a velocity are
        circled.
    scene : Scene, optional
        The scene planned on, of the plan's node count: colours the nodes by kind and gives their own velocities.
        Without it all nodes share one grey and a node's own velocity is taken as the plan's, zero where it
        received one.
    arrow_scale : float, s
        An arrow reaches where its node would be after this long.

    Returns
    -------
    None
    """
    n = plan.n_scene_nodes or len(plan.points)
    pts = plan.points[:n]
    received = (plan.transmission.received[:n] if plan.transmission is not None else np.zeros(n, dtype=bool))
    if scene is not None:
        own = scene.velocities
        codes = scene.kind_codes
        for c, kind in enumerate(KINDS):
            sel = codes == c
            if sel.any():
                ax.scatter(*pts[sel].T, s=10, color=KIND_COLOURS[kind], zorder=5, label=f"{kind} node",
                           gid=f"nodes-{kind}")
    else:
        own = np.where(received[:, None], 0.0, plan.velocities[:n])
        ax.scatter(*pts.T, s=10, color="0.3", zorder=5, label="node", gid="nodes")
    moving = np.any(own != 0, axis=1)
    if moving.any():
        ax.quiver(*pts[moving].T, *own[moving].T, color="black", angles="xy", scale_units="xy",
                  scale=1.0 / arrow_scale, width=0.003, zorder=6, label="velocity", gid="velocity")
    if received.any():
        v = plan.velocities[:n][received]
        ax.scatter(*pts[received].T, s=40, facecolors="none", edgecolors=TRANSMITTED_COLOUR, linewidths=1.2,
                   zorder=6, gid="received")
        ax.quiver(*pts[received].T, *v.T, color=TRANSMITTED_COLOUR, angles="xy", scale_units="xy",
                  scale=1.0 / arrow_scale, width=0.0025, alpha=0.9, zorder=6, label="transmitted velocity",
                  gid="transmitted")


def draw_path(ax: Axes, path: np.ndarray | None, method: str, label: str | None = None, **kw) -> Line2D | None:
    """The funnel path in the method's style; returns the line or None.

    Parameters
    ----------
    ax : matplotlib Axes
    path : (K, 2) array_like or None, m
        The path; None draws nothing.
    method : str
        Picks the style (:func:`~._common.method_style`) and the gid ``path-METHOD``.
    label : str, optional
        Legend label; default (None or "") the method's label.
    **kw
        Line properties that replace the style's (``color``, ``linestyle``, ...).

    Returns
    -------
    matplotlib.lines.Line2D or None
        None where ``path`` is None.
    """
    if path is None:
        return None
    st = method_style(method)
    st.update(kw)
    st["label"] = label or st["label"]
    (line,) = ax.plot(*np.asarray(path).T, linewidth=2.0, zorder=7, gid=f"path-{method}", **st)
    return line


def _view_box(plan: Plan, scene: Scene | None) -> tuple[float, float, float, float]:
    if scene is not None:
        return tuple(scene.area)
    p = plan.points[: plan.n_scene_nodes or len(plan.points)]
    (x0, y0), (x1, y1) = p.min(axis=0) - 1.0, p.max(axis=0) + 1.0
    return x0, y0, x1, y1


def _view(ax: Axes, plan: Plan, scene: Scene | None) -> None:
    set_view(ax, *_view_box(plan, scene))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def plot_plan(plan: Plan, scene: Scene | None = None, ax: Axes | None = None, *, ego: Ego | None = None,
              goal: ArrayLike | None = None, size_px: tuple[int, int] = (900, 500), dpi: float = 100.0,
              show_mesh: bool = True, legend: bool = True, title: str | None = None,
              arrow_scale: float = 1.0) -> Figure:
    """Draw one plan.

    Parameters
    ----------
    plan : Plan
    scene : Scene, optional
        The scene that was planned on: colours nodes by kind, draws their own velocities and sets the view to its
        working area. Without it all nodes share one colour and the view fits the nodes.
    ax : matplotlib Axes, optional
        Draw into these axes; default a new figure of ``size_px`` pixels at ``dpi``.
    ego : Ego, optional
        Drawn as a disc of its radius at its position.
    goal : (2,) array_like, m, optional
    size_px : (int, int)
        Width and height of a new figure in pixels (not used with ``ax``).
    dpi : float
        Dots per inch of a new figure (not used with ``ax``).
    show_mesh : bool
        Draw the first segment's mesh (present positions) as light lines.
    legend : bool
        Draw a legend to the right of the axes.
    title : str, optional
        Default (None or "") the method, the plan's status and its number of segments.
    arrow_scale : float, s
        An arrow shows where a node would be after this long.

    Returns
    -------
    Figure
        ``ax``'s figure where ``ax`` is given. Channel segments are :class:`~matplotlib.collections.PolyCollection`
        artists with gid ``channel-segment-J`` (see :func:`channel_collections`); nodes are at present positions,
        each segment's triangles at its own mesh time (``segment.mesh.points``).

    Raises
    ------
    PlotError
        For a ``plan`` that is not a :class:`~topochannel.Plan`, a ``scene`` that is no Scene or whose node count is
        not the plan's, an ``ego`` that is no Ego, a ``goal`` that is not two numbers, or (for a new figure) a size
        or dpi out of range.
    MeshError
        As :func:`plan_mesh`, with ``show_mesh``.
    """
    if not isinstance(plan, Plan):
        raise PlotError(f"plan must be a topochannel Plan, got {type(plan).__name__}")
    for name, value, kind in (("scene", scene, Scene), ("ego", ego, Ego)):
        if value is not None and not isinstance(value, kind):
            raise PlotError(f"{name} must be a topochannel {kind.__name__}, got {type(value).__name__}")
    if scene is not None and scene.n != (plan.n_scene_nodes or scene.n):
        raise PlotError(f"scene has {scene.n} nodes but the plan was made on {plan.n_scene_nodes}")
    if goal is not None:
        goal = read_floats(goal, lambda what: PlotError(f"goal {what}, a point (x, y) in m"))
        if goal.shape != (2,):
            raise PlotError(f"goal must be a point (x, y) in m, got shape {goal.shape}")
    if ax is None:
        fig = new_figure(size_px, dpi)
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    if show_mesh:
        draw_mesh(ax, plan_mesh(plan))
    draw_segments(ax, plan.segments)
    draw_nodes(ax, plan, scene, arrow_scale)
    if plan.segments:
        sub = np.array([s.subgoal for s in plan.segments])
        ax.scatter(*sub.T, marker="*", s=90, color="gold", edgecolors="black", linewidths=0.6, zorder=8,
                   label="subgoals", gid="subgoals")
    draw_path(ax, plan.path, plan.method, label=f"path ({method_style(plan.method)['label']})")
    if ego is not None:
        ax.add_patch(disc(ego.position, ego.radius, _view_box(plan, scene), facecolor="none", edgecolor="black",
                          linewidth=1.5, zorder=9, label="ego", gid="ego"))
    if goal is not None:
        ax.scatter(*goal, marker="X", s=80, color="black", zorder=9, label="goal",
                   gid="goal")
    _view(ax, plan, scene)
    ax.set_title(title or f"{plan.method}: {plan.status.value}, {len(plan.segments)} segment(s)", fontsize=10)
    if legend:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    return fig


def channel_collections(fig_or_ax: Figure | Axes) -> list[PolyCollection]:
    """The channel-segment collections drawn by :func:`plot_plan` / :func:`draw_segments`, in segment order.

    Parameters
    ----------
    fig_or_ax : matplotlib Figure or Axes
        A figure's axes are all searched.

    Returns
    -------
    list of PolyCollection
        Those whose gid is ``channel-segment-J``, sorted by J (one per J: where several axes hold the same J, the
        last found).
    """
    axes = fig_or_ax.axes if isinstance(fig_or_ax, Figure) else [fig_or_ax]
    found = {}
    prefix = SEGMENT_GID.format("")
    for ax in axes:
        for c in ax.collections:
            gid = c.get_gid() or ""
            if gid.startswith(prefix):
                found[int(gid[len(prefix):])] = c
    return [found[k] for k in sorted(found)]
