"""Channel sequence: segments of channels on predicted meshes, each valid for its own time window.

From the present mesh a Timed A* channel is searched; Algorithm 1 finds the first channel triangle ``m`` whose
Delaunay condition breaks before the ego arrives, at ``tau_{t+1}``; the channel is cut at ``k`` (``k = e`` if
``e < m``, else ``m - 1``, with ``e`` the channel triangle holding the ego's estimated position at ``tau_{t+1}``);
the subgoal is the clear point of triangle ``k`` nearest that estimate; and the next segment is searched on the mesh
of the positions predicted at ``tau_{t+1}``, starting from triangle ``k`` again (the anchor). Every stop is a status.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from ._jit import jit
from .config import PlannerConfig, is_whole_number
from .errors import NoPathError, QueryError, SearchLimitError, SearchStopped
from .events import Event, _predict_event
from .geometry import _in_triangle, nearest_clear_xy
from .mesh import Mesh, _contains, _inside_by, _real, _short
from .partial import (
    MARGIN,
    MAX_SHARE,
    MIN_NODES,
    SPAN,
    Neighbourhood,
    PartialMesh,
    circumcircles,
    neighbourhood,
    reused,
)
from .scene import read_floats
from .search import _NO_STOP, Channel, Strategy, TimedStrategy, _find_channel

__all__ = [
    "PlanStatus",
    "Segment",
    "SequenceResult",
    "cut_index",
    "polyline_point",
    "arrival_times",
    "ego_channel_index",
    "channel_sequence",
    "single_channel",
]


WALK_MIN_NODES = 1500  # nodes: from here the anchor checks test the nodes in reach (a walk), below it every node,
# which is as fast there (about 25 us per check at 1 000 nodes either way)
WARM_GAP = 0.5  # s: a warm mesh (the last cycle's) is carried to a predicted mesh at most this far from its time
MAX_GROWTHS = 2  # times a plan's neighbourhood grows around a search that left it, at most, before a whole mesh
REUSE_SLACK = 1.0  # m: the last cycle's neighbourhood is kept where this one's box passes its box by at most this
_FLOAT = np.dtype(np.float64)


class PlanStatus(str, Enum):
    """How a plan ended. :attr:`ok` plans carry a path the ego can drive now."""

    SUCCESS = "success"
    """Every segment found; the last one reaches the goal."""
    MAX_SEGMENTS = "max_segments"
    """Partial: stopped after ``max_segments`` segments; the path ends at the last subgoal."""
    TIME_BUDGET = "time_budget"
    """Partial: another segment would have taken the plan past ``time_budget``; the path ends at the last
    subgoal."""
    HORIZON = "horizon"
    """Partial: the plan reaches the horizon (events are predicted up to it only); the last segment ends there, at
    the ego's estimated position then (or at an event exactly at the horizon); the path ends at its subgoal."""
    STALLED = "stalled"
    """Partial: an event did not move time forward (co-circular nodes); the last channel is kept whole, to the goal
    or, where the goal lies past the horizon, to the ego's estimated position then (as for ``horizon``)."""
    ANCHOR_LOST = "anchor_lost"
    """Partial: no triangle of the cut channel survives into the predicted mesh; the path ends at the last subgoal, or
    where the first segment's channel is cut, at the clear point nearest the ego's estimated position at the time its
    anchor is lost (as for ``max_segments``)."""
    SEGMENT_FAILED = "segment_failed"
    """Partial: no channel from a later subgoal on its predicted mesh."""
    FUNNEL_PARTIAL = "funnel_partial"
    """Partial: a later segment's portals are too narrow for the funnel; the path ends before it."""
    NO_CHANNEL = "no_channel"
    """Failure: no channel of passable portals reaches the goal now."""
    UNREACHABLE = "unreachable"
    """Failure: the goal is sealed off by walls whatever the nodes do."""
    SEARCH_LIMIT = "search_limit"
    """Failure: the search reached ``max_expansions``."""
    FUNNEL_FAILED = "funnel_failed"
    """Failure: a portal of the first segment is too narrow for the ego at the present positions."""

    @property
    def ok(self) -> bool:
        """Whether a plan of this status has a path the ego can drive now: success or a partial result."""
        return self not in _FAILURES

    @property
    def partial(self) -> bool:
        """Whether this is a partial result: a path to drive now that stops short of the goal or of the sequence
        (``max_segments``, ``horizon``, ``stalled``, ...)."""
        return self.ok and self is not PlanStatus.SUCCESS


_FAILURES = {PlanStatus.NO_CHANNEL, PlanStatus.UNREACHABLE, PlanStatus.SEARCH_LIMIT, PlanStatus.FUNNEL_FAILED}
_now = time.perf_counter  # the time budget's clock, its own name so that a test can put a clock of its own there


@dataclass(frozen=True)
class Segment:
    """One channel segment, valid from ``t_start`` to ``t_end``.

    Attributes
    ----------
    triangles : (K, 3) int ndarray
        Node ids of the segment's triangles, from the one holding ``start``.
    t_start, t_end : float, s after the present
    start : (2,) ndarray, m
        Where the segment begins (the ego, or the previous segment's subgoal).
    subgoal : (2,) ndarray, m
        Where it ends: the goal for the last segment of a successful plan.
    mesh : Mesh
        The mesh the segment was found in, at positions predicted for ``mesh_time``: for a later segment of a large
        scene a :class:`topochannel.partial.PartialMesh`, of the nodes near the route (its certified triangles, the
        segment's and its channel's among them, are the whole mesh's).
    mesh_time : float, s
    channel : Channel
        The full channel searched in that mesh (the segment is its first K triangles).
    event : Event or None
        The event that cut the segment (time relative to ``mesh_time``).
    cut : (e, m, k) tuple of int, or None
    """

    triangles: np.ndarray
    t_start: float
    t_end: float
    start: np.ndarray
    subgoal: np.ndarray
    mesh: Mesh = field(repr=False)
    mesh_time: float
    channel: Channel = field(repr=False)
    event: Event | None = None
    cut: tuple[int, int, int] | None = None

    def __post_init__(self):
        for a in (self.triangles, self.start, self.subgoal):  # arrays of the plan's own: read by its corridors
            a.flags.writeable = False

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self.__post_init__()  # a pickle or a deep copy brings the arrays back writeable

    @property
    def mesh_triangles(self) -> np.ndarray:
        """The segment's triangles as indices into :attr:`mesh`."""
        return self.channel.triangles[: len(self.triangles)]

    @property
    def exit_sides(self) -> np.ndarray:
        """Edge of each triangle (but the last) through which the segment leaves it."""
        return self.channel.sides[: len(self.triangles) - 1]


@dataclass
class SequenceResult:
    """What :func:`channel_sequence` returns, before the funnel: the planner's :class:`~topochannel.Plan` is made
    from it.

    Attributes
    ----------
    segments : list of Segment
        In time order; empty on failure.
    status : PlanStatus
    reason : str
    expansions : int
        Search expansions over every search made.
    meshes : int
        Predicted meshes made.
    timings : dict of str to float, s
        Time per stage, as :attr:`topochannel.Plan.timings`.
    predicted : list of (float, Mesh)
        Every predicted mesh made, with its time in s.
    """

    segments: list[Segment]
    status: PlanStatus
    reason: str
    expansions: int = 0
    meshes: int = 0
    timings: dict = field(default_factory=dict)
    predicted: list = field(default_factory=list)  # (time in s, Mesh) of every predicted mesh made


def cut_index(e: int, m: int) -> int:
    """The k rule: the segment's last triangle is ``e`` if ``e < m``, else ``m - 1``.

    Parameters
    ----------
    e : int
        Channel position of the triangle holding the ego's estimated position at the event time.
    m : int
        Channel position of the first triangle whose Delaunay condition breaks (the event's).

    Returns
    -------
    int
        Channel position ``k``; -1 where ``m`` is 0 and ``e >= 0``.
    """
    return int(e) if e < m else int(m) - 1


def arrival_times(waypoints: np.ndarray, speed: float, n_triangles: int) -> np.ndarray:
    """Ego arrival time at each channel triangle's dual node along the waypoint polyline, (K,) in s: 0 at the
    start's triangle, and at the goal's, the goal's. A channel of one triangle, whose waypoints are the start and
    the goal, arrives at the goal: its one time is the straight walk's.

    Parameters
    ----------
    waypoints : (K, 2) array, m
        The channel's waypoints (:attr:`topochannel.search.Channel.waypoints`); (2, 2) for a channel of one
        triangle.
    speed : float, m/s
        The ego's, > 0; a speed so small that a time overflows gives ``inf`` there.
    n_triangles : int
        K, the channel's length.

    Returns
    -------
    (K,) ndarray of float64, s
        Non-decreasing, the first 0 (but for a channel of one triangle).

    Raises
    ------
    QueryError
        For ``n_triangles`` that is not a whole number >= 1, ``waypoints`` that are not a (K, 2) array of numbers
        (a (2, 2) one for K = 1), or a ``speed`` that is not a number > 0.
    """
    if not is_whole_number(n_triangles) or n_triangles < 1:
        raise QueryError(f"n_triangles must be a whole number >= 1, got {_short(n_triangles)}")
    w = _waypoints(waypoints, "waypoints")
    rows = 2 if n_triangles == 1 else int(n_triangles)
    if len(w) != rows:
        raise QueryError(f"waypoints must be a ({rows}, 2) array for a channel of {n_triangles} triangle(s), got "
                         f"shape {w.shape}")
    speed = _number(speed, "speed", "m/s")
    if not speed > 0:
        raise QueryError(f"speed must be > 0 m/s, got {speed}")
    return _arrival_times(w, speed, int(n_triangles))


def _arrival_times(waypoints: np.ndarray, speed: float, n_triangles: int) -> np.ndarray:
    """:func:`arrival_times` of checked input: a channel's own waypoints (float64, (K, 2) or (2, 2) for one
    triangle), a speed > 0."""
    with np.errstate(over="ignore"):  # a speed near the smallest float: inf, an arrival past every horizon
        cum = _cumulative_lengths(np.ascontiguousarray(waypoints, dtype=float)) / speed
    return cum[-1:] if n_triangles == 1 else cum


def _waypoints(value, name: str) -> np.ndarray:
    """``value`` as a contiguous (n, 2) float array of at least one row, or :class:`QueryError` naming ``name``
    (the compiled walk along it reads row 0 and writes a length per row: an empty array was written past its
    end)."""
    w = value if type(value) is np.ndarray and value.dtype is _FLOAT else read_floats(
        value, lambda what: QueryError(f"{name} {what}"))
    if w.ndim != 2 or w.shape[1] != 2 or len(w) == 0:
        raise QueryError(f"{name} must be an (n, 2) array of at least one point, m, got shape {w.shape}")
    return np.ascontiguousarray(w)


def _number(value, name: str, unit: str) -> float:
    """``value`` as a float, or :class:`QueryError` naming ``name`` where it is not one real number (NaN kept)."""
    x = _real(value)
    if x is None:
        raise QueryError(f"{name} must be a real number ({unit}), got {_short(value)}")
    return x


@jit
def _cumulative_lengths(w):
    """Length along the polyline ``w`` (n, 2) up to each of its points, (n,) in m."""
    cum = np.empty(w.shape[0])
    cum[0] = 0.0
    for j in range(1, w.shape[0]):
        cum[j] = cum[j - 1] + np.hypot(w[j, 0] - w[j - 1, 0], w[j, 1] - w[j - 1, 1])
    return cum


def polyline_point(waypoints: np.ndarray, distance: float) -> tuple[np.ndarray, int]:
    """The point ``distance`` m along a polyline, and the index of the leg it lies on (the end if past it).

    Parameters
    ----------
    waypoints : (n, 2) array, m
        At least one point.
    distance : float, m
        Along the polyline from its first point, >= 0 (a negative one extrapolates back along the first leg).

    Returns
    -------
    point : (2,) ndarray of float64, m
        The last waypoint at or past the polyline's length.
    leg : int
        The leg ``j`` (from waypoint ``j`` to ``j + 1``) holding the point, the later one at a waypoint; ``n - 1``,
        the last waypoint's index, at or past the length.

    Raises
    ------
    QueryError
        For ``waypoints`` that are not an (n, 2) array of numbers with n >= 1, or a ``distance`` that is not a
        number (NaN included).
    """
    w = _waypoints(waypoints, "waypoints")
    d = _number(distance, "distance", "m")
    if np.isnan(d):
        raise QueryError("distance must be a number (m), not NaN")
    x, y, leg = _polyline_point(w, d)
    return np.array([x, y]), int(leg)


@jit
def _polyline_point(w, distance):
    n = w.shape[0]
    cum = _cumulative_lengths(w)
    if n == 1 or distance >= cum[n - 1]:
        return w[n - 1, 0], w[n - 1, 1], n - 1
    leg = 0  # the last leg starting at or before ``distance``
    while leg + 1 < n and cum[leg + 1] <= distance:
        leg += 1
    seg = np.hypot(w[leg + 1, 0] - w[leg, 0], w[leg + 1, 1] - w[leg, 1])
    s = (distance - cum[leg]) / seg if seg > 0 else 0.0
    return w[leg, 0] + s * (w[leg + 1, 0] - w[leg, 0]), w[leg, 1] + s * (w[leg + 1, 1] - w[leg, 1]), leg


def ego_channel_index(tri_pts: np.ndarray, point: np.ndarray, leg: int) -> int:
    """``e``: the channel position of the triangle holding ``point``.

    ``tri_pts`` (K, 3, 2) are the channel triangles at the time of the estimate. The point lies on leg ``leg`` of
    the dual-node polyline, between triangles ``leg`` and ``leg + 1``; of the triangles that hold it (within a
    tolerance of 1e-9), the one nearest that leg (the later on a tie) is taken, and ``leg`` itself, at most
    ``K - 1``, where none does.

    Parameters
    ----------
    tri_pts : (K, 3, 2) array, m
        The channel's triangles' vertices at the time of the estimate.
    point : (2,) array, m
        The ego's estimated position.
    leg : int
        Leg of the dual-node polyline the point lies on (:func:`polyline_point`).

    Returns
    -------
    int
        Channel position ``e``, in [0, K).

    Raises
    ------
    QueryError
        For ``tri_pts`` that are not a (K, 3, 2) array of finite numbers with K >= 1, a ``point`` that is not one
        finite point (2,), or a ``leg`` that is not a whole number >= 0.
    """
    tri = read_floats(tri_pts, lambda what: QueryError(f"tri_pts {what}"))
    p = read_floats(point, lambda what: QueryError(f"point {what}"))
    if tri.ndim != 3 or tri.shape[1:] != (3, 2) or len(tri) == 0:
        raise QueryError(f"tri_pts must be a (K, 3, 2) array of at least one triangle, m, got shape {tri.shape}")
    if p.shape != (2,):
        raise QueryError(f"point must be one point, a (2,) array in m, got shape {p.shape}")
    if not (np.isfinite(tri).all() and np.isfinite(p).all()):  # a NaN point lay in no triangle: the leg, silently
        raise QueryError("tri_pts and point must be finite")
    if not is_whole_number(leg) or leg < 0:
        raise QueryError(f"leg must be a whole number >= 0, got {_short(leg)}")
    return int(_ego_index(tri, float(p[0]), float(p[1]), int(leg)))


@jit
def _ego_index(tri, px, py, leg):
    leg = min(leg, tri.shape[0] - 1)
    best, where = np.inf, -1
    for t in range(tri.shape[0]):
        if _in_triangle(tri, t, px, py, 1e-9):
            d = abs(t - (leg + 0.5))
            if d <= best:  # the later on a tie
                best, where = d, t
    return leg if where < 0 else where


def _cut(ch: Channel, ids: np.ndarray, ev: Event, tau: float, mesh_time: float, points, velocities, radii,
         extra: float, speed: float, exists):
    """Cut a channel at ``tau``: returns e, k (-1 if no anchor survives, by ``exists(k)`` of the channel position;
    any k survives when ``exists`` is None), the k the rule gave, and the subgoal."""
    # Not before the segment's start: a horizon can fall between an event and the mesh just after it.
    ex, ey, e = _ego_at(points, velocities, ids, tau, ch.waypoints, speed * max(tau - mesh_time, 0.0))
    k = k0 = cut_index(e, ev.index)
    while k >= 0:
        if exists is None or exists(k):
            sx, sy = _clear_point_at(points, velocities, radii, ids, k, tau, extra, ex, ey)
            if np.isfinite(sx) and np.isfinite(sy):
                return e, k, k0, np.array([sx, sy])
        k -= 1
    return e, -1, k0, None


@jit
def _ego_at(points, velocities, ids, tau, waypoints, distance):
    """The ego's estimated position ``distance`` m along ``waypoints``, and ``e``, the position in the channel
    (node ids ``ids`` (K, 3)) of the triangle holding it, at ``tau`` s (:func:`ego_channel_index`)."""
    ex, ey, leg = _polyline_point(waypoints, distance)
    tri = np.empty((ids.shape[0], 3, 2))
    for r in range(ids.shape[0]):
        for j in range(3):
            v = ids[r, j]
            tri[r, j, 0] = points[v, 0] + velocities[v, 0] * tau
            tri[r, j, 1] = points[v, 1] + velocities[v, 1] * tau
    return ex, ey, _ego_index(tri, ex, ey, leg)


@jit
def _clear_point_at(points, velocities, radii, ids, k, tau, extra, qx, qy):
    """The nearest clear point to (qx, qy) of channel triangle ``k`` (node ids ``ids[k]``) at ``tau`` s, keeping
    ``radius + extra`` m from each vertex."""
    a, b, c = ids[k, 0], ids[k, 1], ids[k, 2]
    return nearest_clear_xy((points[a, 0] + velocities[a, 0] * tau, points[b, 0] + velocities[b, 0] * tau,
                             points[c, 0] + velocities[c, 0] * tau),
                            (points[a, 1] + velocities[a, 1] * tau, points[b, 1] + velocities[b, 1] * tau,
                             points[c, 1] + velocities[c, 1] * tau),
                            (radii[a] + extra, radii[b] + extra, radii[c] + extra), qx, qy)


class _Clock:
    def __init__(self, timings: dict):
        self.t = timings

    def add(self, stage: str, since: float) -> float:
        now = time.perf_counter()
        self.t[stage] = self.t.get(stage, 0.0) + now - since
        return now


def _reachable(mesh: Mesh, start_tri: int, goal_tri: int) -> bool | None:
    """Whether the goal triangle can be reached through edges that are not walls, whatever their width; on a
    partial mesh, None where the flood would pass a triangle the mesh does not vouch for before it can tell."""
    # Directed: a triangle split by a wall blocks its own edges, not its neighbours' edges into it.
    partial = isinstance(mesh, PartialMesh)
    stop = ~mesh.certified if partial else _NO_STOP
    found = _flood(np.asarray(mesh.neighbors, dtype=np.int64), mesh.blocked, int(start_tri), int(goal_tri), stop,
                   partial)
    return None if found == _FLOOD_STOPPED else bool(found)


_FLOOD_STOPPED = 2


@jit
def _flood(nbr, blocked, source, target, stop, stops):
    """1 where ``target`` is reached from ``source`` through unblocked edges, else 0; with ``stops``,
    :data:`_FLOOD_STOPPED` as soon as it would reach a triangle of ``stop``."""
    seen = np.zeros(nbr.shape[0], dtype=np.bool_)
    stack = np.empty(nbr.shape[0], dtype=np.int64)
    stack[0] = source
    seen[source] = True
    top = 1
    while top > 0:
        top -= 1
        u = stack[top]
        if u == target:
            return 1
        for i in range(3):
            v = nbr[u, i]
            if v >= 0 and not blocked[u, i] and not seen[v]:
                if stops and stop[v]:
                    return _FLOOD_STOPPED
                seen[v] = True
                stack[top] = v
                top += 1
    return 0


def _nearest_warm(warm: tuple[tuple[float, Mesh], ...], t: float) -> Mesh | None:
    """The warm mesh nearest ``t`` s (the first of those as near); None where none is within :data:`WARM_GAP`."""
    if not warm:
        return None
    when, src = min(warm, key=lambda w: abs(w[0] - t))
    return src if abs(when - t) <= WARM_GAP else None


def _warm_carry(warm: tuple[tuple[float, Mesh], ...], t: float, at: np.ndarray, radii: np.ndarray) -> Mesh | None:
    """The warm mesh nearest ``t`` s carried to the positions ``at``; None where none is within :data:`WARM_GAP` or
    the carry does not apply."""
    src = _nearest_warm(warm, t)
    return None if src is None else src.carried_to(at, radii)


def _warm_hood(warm: tuple[tuple[float, PartialMesh], ...], lo: np.ndarray, hi: np.ndarray, points: np.ndarray,
               velocities: np.ndarray, since: float, until: float, at: float | None = None) -> Neighbourhood | None:
    """The first of the last cycle's neighbourhoods (those of the partial meshes ``warm``, in the order it made
    them) whose box holds the box from ``lo`` to ``hi`` (m) but for :data:`REUSE_SLACK` and whose nodes hold every
    node whose path meets it over [``since``, ``until``] s (:func:`topochannel.partial.reused`), as one of this
    plan's: its partial meshes can be carried into this plan's. With ``at`` (s), only those with a mesh within
    :data:`WARM_GAP` of it, held over the whole span (not a shorter one). None where none does."""
    tried: set[int] = set()
    for when, m in warm:
        last = m.neighbourhood
        if id(last.nodes) in tried or (at is not None and abs(when - at) > WARM_GAP):
            continue
        tried.add(id(last.nodes))
        if (lo >= last.box[:2] - REUSE_SLACK).all() and (hi <= last.box[2:] + REUSE_SLACK).all():
            again = reused(last, points, velocities, since, until)
            if again is not None and (at is None or again.until >= until):
                return again
    return None


def _worth(hood: Neighbourhood, n_points: int) -> Neighbourhood | None:
    """``hood`` where it holds at most :data:`topochannel.partial.MAX_SHARE` of the ``n_points`` nodes, else None."""
    return hood if len(hood.nodes) <= MAX_SHARE * n_points else None


def _neighbourhood(mesh: Mesh, ch: Channel, start: np.ndarray, goal: np.ndarray, points: np.ndarray,
                   velocities: np.ndarray, cfg: PlannerConfig,
                   warm: tuple[tuple[float, PartialMesh], ...] = ()) -> Neighbourhood | None:
    """The neighbourhood of the route the first search found on the present mesh ``mesh``: a box
    :data:`topochannel.partial.MARGIN` m around the triangles it reached, the start and the goal, for predicted
    meshes up to :data:`topochannel.partial.SPAN` s (or the horizon), with the walls' nodes and the hull's; None in
    scenes of fewer than :data:`topochannel.partial.MIN_NODES` nodes, or where it would hold more than
    :data:`topochannel.partial.MAX_SHARE` of them. The last cycle's (of a partial mesh in ``warm``) where its box
    holds this one but for :data:`REUSE_SLACK` and its nodes every node whose path meets it: its meshes can then be
    carried to this cycle's (:meth:`topochannel.partial.PartialMesh.carried`)."""
    if len(points) < MIN_NODES or ch.reached is None:
        return None
    until = min(SPAN, cfg.horizon)
    near = mesh.points[np.unique(mesh.simplices[ch.reached])]
    lo = np.minimum(near.min(axis=0), np.minimum(start, goal)) - MARGIN
    hi = np.maximum(near.max(axis=0), np.maximum(start, goal)) + MARGIN
    again = _warm_hood(warm, lo, hi, points, velocities, 0.0, until)
    if again is not None:
        return again
    nbr = mesh.neighbors  # the hull's rows, column by column (``any(axis=1)`` on (T, 3) is 8 times slower)
    hull = (nbr[:, 0] < 0) | (nbr[:, 1] < 0) | (nbr[:, 2] < 0)
    keep = np.concatenate([mesh.walls.ravel(), mesh.simplices[hull].ravel()])
    return _worth(neighbourhood(points, velocities, np.concatenate([lo, hi]), 0.0, until, keep), len(points))


def _grown(hood: Neighbourhood, mesh: PartialMesh, rows: np.ndarray, points: np.ndarray,
           velocities: np.ndarray, warm: tuple[tuple[float, PartialMesh], ...] = ()) -> Neighbourhood | None:
    """``hood`` grown toward the triangles ``rows`` of its partial mesh ``mesh`` (-1 for none) that a search would
    have read and the mesh does not vouch for: each side of the box past which such a triangle's centroid lies
    (its circumcircle, for a triangle inside the box) moves out by twice :data:`topochannel.partial.MARGIN` (every
    side, where none lies past one): the last cycle's of those in ``warm`` that holds that box over the span, where
    one does (:func:`_warm_hood`). None where no row is such, or where the neighbourhood would hold more than
    :data:`topochannel.partial.MAX_SHARE` of the nodes."""
    rows = rows[rows >= 0]
    rows = rows[~mesh.certified[rows]]
    if not len(rows):
        return None
    mid = mesh.points[mesh.simplices[rows]].mean(axis=1)
    box = hood.box.copy()
    inside = ((mid >= box[:2]) & (mid <= box[2:])).all(axis=1)
    # A triangle inside the box is not vouched for because its circumcircle pokes out: toward where it does.
    circle = circumcircles(mesh.points, mesh.simplices[rows])
    lo = np.where(inside[:, None], circle[:, :2] - circle[:, 2:], mid)
    hi = np.where(inside[:, None], circle[:, :2] + circle[:, 2:], mid)
    step = 2.0 * MARGIN
    box[:2] -= step * (np.nanmin(lo, axis=0) < box[:2])
    box[2:] += step * (np.nanmax(hi, axis=0) > box[2:])
    if np.array_equal(box, hood.box):  # nothing past a side (flat triangles): grow every way
        box += np.array([-step, -step, step, step])
    again = _warm_hood(warm, box[:2], box[2:], points, velocities, hood.since, hood.until, mesh.time)
    if again is not None:
        return again
    return _worth(neighbourhood(points, velocities, box, hood.since, hood.until, hood.keep, hood.nodes), len(points))


def _later(hood: Neighbourhood, t: float, points: np.ndarray, velocities: np.ndarray, cfg: PlannerConfig,
           warm: tuple[tuple[float, PartialMesh], ...] = ()) -> Neighbourhood | None:
    """``hood``'s box and kept nodes for the span from ``t`` s on (:data:`topochannel.partial.SPAN` more, or to
    the horizon), for the predicted meshes past its own: the last cycle's of those in ``warm`` that holds that box
    over that span, where one does (:func:`_warm_hood`). None where it would hold more than
    :data:`topochannel.partial.MAX_SHARE` of the nodes."""
    until = min(t + SPAN, cfg.horizon)
    again = _warm_hood(warm, hood.box[:2], hood.box[2:], points, velocities, t, until, t)
    if again is not None:
        return again
    return _worth(neighbourhood(points, velocities, hood.box, t, until, hood.keep), len(points))


def _warm_partial(warm: tuple[tuple[float, PartialMesh], ...], hood: Neighbourhood, t: float, points: np.ndarray,
                  velocities: np.ndarray, radii: np.ndarray) -> PartialMesh | None:
    """The last cycle's partial mesh of ``hood``'s nodes nearest ``t`` s (the first of those as near), carried to
    this plan's positions at ``t``; None where none is within :data:`WARM_GAP` or the carry does not apply."""
    src = _nearest_warm(tuple(w for w in warm if w[1].neighbourhood.nodes is hood.nodes), t)
    return None if src is None else src.carried(points, velocities, radii, t, hood)


def _search(mesh, start, goal, start_tri, goal_tri, strategy, cfg, extra, clock):
    """A channel (or None, the status and reason of its failure) and the search's expansions; on a partial mesh,
    the first triangle it would have read that the mesh does not vouch for (else -1), where it stops."""
    t0 = time.perf_counter()
    partial = isinstance(mesh, PartialMesh)
    try:
        if partial and not mesh.certifies([start_tri, goal_tri]):
            raise SearchStopped(start_tri if not mesh.certifies([start_tri]) else goal_tri, 0)
        ch = _find_channel(mesh, start, goal, start_tri, goal_tri, strategy, cfg.max_expansions, extra,
                           ~mesh.certified if partial else None)
    except SearchStopped as exc:  # a partial mesh's search that would read past what the mesh vouches for
        clock.add("search", t0)
        return None, PlanStatus.NO_CHANNEL, "", exc.expansions, int(exc.node)
    except SearchLimitError as exc:
        clock.add("search", t0)
        return None, PlanStatus.SEARCH_LIMIT, str(exc), exc.expansions, -1
    except NoPathError as exc:
        # On a partial mesh the search read only triangles it vouches for, as the whole mesh's would have.
        clock.add("search", t0)
        reachable = _reachable(mesh, start_tri, goal_tri)
        if reachable is None:  # the caller searches the whole mesh
            return None, PlanStatus.NO_CHANNEL, "", exc.expansions, -1
        if not reachable:
            return None, PlanStatus.UNREACHABLE, "the goal is sealed off from the start by walls", exc.expansions, -1
        return None, PlanStatus.NO_CHANNEL, "no channel of passable portals reaches the goal", exc.expansions, -1
    clock.add("search", t0)
    return ch, None, "", ch.expansions, -1


def _held(mesh: PartialMesh, ch: Channel | None, why: str, goal: np.ndarray, goal_tri: int,
          start: np.ndarray | None, start_tri: int) -> bool:
    """Whether a segment's search on a partial mesh read only triangles of the whole mesh, so that the whole mesh's
    would have gone the same way: a channel whose reached triangles and neighbours (the events read their opposite
    nodes) are all certified, or a failure with its reason (the search stops before it reads any other); and the
    goal (and the start where it was located, not anchored) well inside its triangle, so that the whole mesh's
    point location gives the same one."""
    if ch is None:
        if not why:  # stopped where the mesh does not vouch, or a failure whose reason it cannot tell
            return False
    elif ch.reached is None or not mesh.certifies(ch.reached) or not mesh.certifies(mesh.neighbors[ch.triangles]):
        return False
    return _well_inside(mesh, goal_tri, goal) and (start is None or _well_inside(mesh, start_tri, start))


def _well_inside(mesh: Mesh, tri: int, q: np.ndarray) -> bool:
    """Whether ``q`` lies inside triangle ``tri`` by more than twice point location's margin."""
    return bool(_inside_by(mesh.points, mesh.simplices, int(tri), float(q[0]), float(q[1]), 2.0))


def single_channel(mesh: Mesh, start: np.ndarray, goal: np.ndarray, speed: float, ego_radius: float,
                   strategy: Strategy, cfg: PlannerConfig, timings: dict | None = None) -> SequenceResult:
    """One channel on the present mesh, as the A* and Timed A* baselines plan: a single segment.

    Parameters
    ----------
    mesh : Mesh
    start, goal : (2,) array, m
    speed : float, m/s
        The ego's, for the segment's window (its arrival at the goal along the dual nodes).
    ego_radius : float, m
    strategy : Strategy
        Distance (A*) or time (Timed A*) costs and portal tests.
    cfg : PlannerConfig
    timings : dict, optional
        Stage times in s are added to it.

    Returns
    -------
    SequenceResult
        One segment, or none with the failure's status and reason.
    """
    res = SequenceResult([], PlanStatus.SUCCESS, "", meshes=1, timings={} if timings is None else timings)
    clock = _Clock(res.timings)
    start_tri, goal_tri = (int(v) for v in mesh.locate(np.vstack([start, goal])))
    ch, fail, why, res.expansions, _ = _search(mesh, start, goal, start_tri, goal_tri, strategy, cfg,
                                               ego_radius + cfg.padding, clock)
    if ch is None:
        res.status, res.reason = fail, why
        return res
    etas = arrival_times(ch.waypoints, speed, len(ch.triangles))
    res.segments.append(Segment(mesh.simplices[ch.triangles], 0.0, float(etas[-1]), np.array(start, float),
                                np.array(goal, float), mesh, 0.0, ch))
    return res


def channel_sequence(points: np.ndarray, velocities: np.ndarray, radii: np.ndarray, walls: np.ndarray,
                     start: np.ndarray, goal: np.ndarray, speed: float, ego_radius: float, cfg: PlannerConfig,
                     mesh0: Mesh | None = None, timings: dict | None = None,
                     budget: tuple[float, float] | None = None, warm: tuple[tuple[float, Mesh], ...] = ()
                     ) -> SequenceResult:
    """Build the channel sequence from ``start`` to ``goal``.

    Parameters
    ----------
    points : (M, 2) array, m
        Present node positions (helper nodes included).
    velocities : (M, 2) array, m/s
        Velocities for prediction (after motion transmission); positions at time t are ``points + velocities t``.
    radii : (M,) array, m
    walls : (W, 2) int array
    start, goal : (2,) array, m
    speed : float, m/s
    ego_radius : float, m
    cfg : PlannerConfig
    mesh0 : Mesh, optional
        The present mesh, if already built: of these ``points`` and ``walls``. Every predicted mesh then takes its
        walls (``walls`` is read only where ``mesh0`` is None).
    timings : dict, optional
        Seconds per stage are added to it.
    budget : (float, float), optional
        When the plan started and its deadline, s on :func:`time.perf_counter`'s clock. After each segment another
        is started only if it would end by the deadline, taken to last as long as the segment just made (the
        first: as long as the plan so far); else that segment is the last one (status ``time_budget``). None sets
        no deadline.
    warm : tuple of (float, Mesh), optional
        Meshes of the same nodes, walls and backend from the last cycle's plan, each with its time in s after that
        plan's present (its predicted meshes, :attr:`topochannel.Plan.predicted`). Where a predicted mesh's kinetic
        update does not apply (more certificates due than :meth:`PlannerConfig.max_due`, a node leaving the hull, a
        triangle turned over, the flips' bound), the warm mesh nearest its time, if within :data:`WARM_GAP`, is
        carried to its positions by flips (:meth:`Mesh.carried_to`) instead of a new triangulation: the same mesh,
        in less time for the small motions between two cycles. The partial meshes among them give their
        neighbourhood where it still holds (:func:`topochannel.partial.reused`), and are carried so into this
        plan's (:meth:`topochannel.partial.PartialMesh.carried`). Not with ``mesh_updates="rebuild"``, whose
        predicted meshes are all triangulated anew.

    Returns
    -------
    SequenceResult
        The segments in time order, with the status and reason of how the sequence ended: planning failures and
        partial results are statuses (:class:`PlanStatus`), not raised.

    Raises
    ------
    MeshError
        Where a mesh cannot be made: the present one (without ``mesh0``), or a predicted one, for two nodes on one
        spot or positions past the floats at its time.

    Notes
    -----
    With ``cfg.predicted_meshes="auto"``, in scenes of :data:`topochannel.partial.MIN_NODES` nodes or more, the
    predicted meshes are partial meshes of the first route's neighbourhood (:mod:`topochannel.partial`); each
    segment on one stands only where it read triangles the mesh vouches for, else it is made again on a grown
    neighbourhood's or the whole mesh: the result is the one whole meshes give (docs/design.md, "Partial predicted
    meshes").
    """
    res = SequenceResult([], PlanStatus.SUCCESS, "", timings={} if timings is None else timings)
    clock = _Clock(res.timings)
    points = np.ascontiguousarray(points, dtype=float)
    velocities = np.ascontiguousarray(velocities, dtype=float)
    radii = np.ascontiguousarray(radii, dtype=float)
    extra = ego_radius + cfg.padding
    min_width = 2.0 * extra
    strategy = TimedStrategy(min_width, speed, velocities)
    warm_partial = tuple(w for w in warm if isinstance(w[1], PartialMesh))
    warm_whole = tuple(w for w in warm if not isinstance(w[1], PartialMesh))

    def whole_at(t: float) -> Mesh:
        """The whole mesh predicted for ``t``: by flips from the last whole mesh where they apply, are asked for and
        cost less than a new triangulation (:meth:`PlannerConfig.max_due`), else triangulated."""
        t0 = time.perf_counter()
        m = None
        if cfg.kinetic_updates and whole is not None and t >= whole_time:
            m = whole._moved(points, velocities, whole_time, t, cfg.max_due(len(points)))
        if m is None and whole is None:
            m = Mesh(points + velocities * t, radii, walls, backend=cfg.mesh_backend)
        elif m is None:  # the same nodes and walls: from the last cycle's mesh nearest in time, else anew
            at = points + velocities * t
            m = _warm_carry(warm_whole, t, at, radii) if warm_whole and cfg.kinetic_updates else None
            if m is None:
                m = whole._same_nodes(at, radii, None, cfg.mesh_backend)
        res.meshes += 1
        if whole is not None:
            res.predicted.append((t, m))
        clock.add("triangulation" if whole is None else "prediction", t0)
        return m

    def build(t: float) -> Mesh:
        """The mesh predicted for ``t``: the partial mesh of the route's neighbourhood where there is one for
        ``t`` (by flips from the current one where they apply), else the whole mesh."""
        nonlocal hood, spent_hoods
        if hood is not None and t > hood.until and t <= cfg.horizon and not spent_hoods:
            t0 = time.perf_counter()
            later = _later(hood, t, points, velocities, cfg, warm_partial)
            clock.add("prediction", t0)
            hood, spent_hoods = (hood, True) if later is None else (later, False)
        if hood is None or not (0.0 < t and hood.holds(t)):
            return whole_at(t)
        t0 = time.perf_counter()
        m = None
        if cfg.kinetic_updates and isinstance(mesh, PartialMesh) and mesh.neighbourhood is hood and t >= mesh_time:
            m = mesh._moved(points, velocities, mesh_time, t, cfg.max_due(len(hood.nodes)))
        if m is None and warm_partial and cfg.kinetic_updates:
            m = _warm_partial(warm_partial, hood, t, points, velocities, radii)
        if m is None:
            m = hood.mesh_at(points, velocities, radii, whole.walls, t, cfg.mesh_backend)
        res.meshes += 1
        res.predicted.append((t, m))
        clock.add("prediction", t0)
        return m

    def goes_on(m: Mesh, t: float) -> Mesh:
        """``m``, predicted for ``t``, as the mesh the plan goes on in: the last whole mesh too where it is one."""
        nonlocal whole, whole_time
        if not isinstance(m, PartialMesh):
            whole, whole_time = m, t
        return m

    built: dict[float, Mesh] = {}

    def decided(t: float, nodes: np.ndarray) -> tuple[Mesh, bool]:
        """The mesh predicted for ``t`` (kept in ``built``) and whether it has the triangle of node ids ``nodes``,
        from the whole mesh where a partial one cannot tell."""
        m = built.get(t)
        if m is None:
            m = built[t] = build(t)
        has = m.has_triangle(nodes) if isinstance(m, PartialMesh) else m.find_triangle(nodes) >= 0
        if has is None:
            m = built[t] = whole_at(t)
            has = m.find_triangle(nodes) >= 0
        return m, has

    top_speed = float(np.hypot(velocities[:, 0], velocities[:, 1]).max()) if len(velocities) else 0.0

    def exists(t: float, k: int) -> bool:
        """Whether channel triangle ``k`` of the current segment is in the mesh predicted for ``t``; built only where
        the test is ambiguous."""
        t0 = time.perf_counter()
        nodes = ids[k]
        near = (mesh, ch.triangles[k], mesh_time, top_speed) if len(points) >= WALK_MIN_NODES else None
        has = _contains(points, velocities, t, int(nodes[0]), int(nodes[1]), int(nodes[2]), near)
        clock.add("anchors", t0)
        if has is None:
            has = decided(t, nodes)[1]
        return has

    t_seg = 0.0  # tau_t
    mesh_time = 0.0
    mesh = whole = hood = None
    spent_hoods = False  # whether a neighbourhood for a later span would hold too many nodes
    whole_time = 0.0  # of ``whole``, the last whole mesh: where a partial mesh cannot tell, the whole one is made
    if mesh0 is None:
        mesh = whole = whole_at(0.0)
    else:
        mesh, whole, res.meshes = mesh0, mesh0, 1
    start = np.array(start, dtype=float)
    goal = np.array(goal, dtype=float)  # a copy: the last segment's subgoal, which it makes read-only
    anchor: np.ndarray | None = None
    retried = False
    growths = 0
    while True:
        start_tri = int(mesh.locate(start)) if anchor is None else mesh.find_triangle(anchor)
        partial = isinstance(mesh, PartialMesh)
        if start_tri < 0 and partial:
            mesh = goes_on(whole_at(mesh_time), mesh_time)
            continue
        if start_tri < 0:
            # The empty-circle test said the anchor survives, a mesh made by Qhull (not exact) says not.
            res.status = PlanStatus.ANCHOR_LOST
            res.reason = f"the anchor of segment {len(res.segments)} is not in the mesh at t={mesh_time:.3f} s"
            return res
        goal_tri = int(mesh.locate(goal))
        ch, fail, why, spent, left = _search(mesh, start, goal, start_tri, goal_tri, strategy, cfg, extra, clock)
        if partial and not _held(mesh, ch, why, goal, goal_tri, start if anchor is None else None, start_tri):
            # The search would have read triangles the partial mesh does not vouch for: again on the partial mesh
            # of a neighbourhood grown toward them, else on the whole mesh, as the rest of the plan.
            t0 = time.perf_counter()
            unsure = np.array([left]) if left >= 0 else (mesh.neighbors[ch.triangles].ravel() if ch is not None
                                                          else np.empty(0, dtype=np.intp))
            grown = _grown(hood, mesh, unsure, points, velocities, warm_partial) if growths < MAX_GROWTHS else None
            growths += 1
            clock.add("prediction", t0)
            if grown is not None:
                hood = grown
                mesh = build(mesh_time)
                continue
            hood = None  # the route leaves every neighbourhood worth a partial mesh: whole meshes from here on
            mesh = goes_on(whole_at(mesh_time), mesh_time)
            continue
        res.expansions += spent
        if ch is None:
            if res.segments:
                res.status = PlanStatus.SEGMENT_FAILED
                res.reason = f"segment {len(res.segments)} at t={t_seg:.3f} s: {why}"
            else:
                res.status, res.reason = fail, why
            return res
        if hood is None and not res.segments and cfg.predicted_meshes == "auto":
            t0 = time.perf_counter()
            hood = _neighbourhood(mesh, ch, start, goal, points, velocities, cfg, warm_partial)
            clock.add("prediction", t0)
        etas = _arrival_times(ch.waypoints, speed, len(ch.triangles))
        # Events are predicted up to the horizon only: this bounds the sampled mode's work whatever the ego's speed.
        window = max(cfg.horizon - mesh_time, 0.0)
        t0 = time.perf_counter()
        ev = _predict_event(mesh, ch.triangles, np.minimum(etas, window), velocities, cfg.event_mode,
                            cfg.event_resolution)
        clock.add("events", t0)
        ids = mesh.simplices[ch.triangles]

        def emit(k: int, t_end: float, subgoal: np.ndarray, event=None, cut=None) -> None:
            res.segments.append(Segment(ids[: k + 1], t_seg, t_end, start, np.asarray(subgoal, dtype=float),
                                        mesh, mesh_time, ch, event, cut))

        def last_segment(event=None) -> str:
            """Emit the rest of the channel as the last segment, cut where the ego is at the horizon if the goal lies
            past it (events are predicted up to the horizon only); what the cut says of it, else ''."""
            if etas[-1] <= window:
                emit(len(ids) - 1, mesh_time + float(etas[-1]), goal, event)
                return ""
            _, k, _, subgoal = _cut(ch, ids, Event(window, len(ids), -1, -1), cfg.horizon, mesh_time,
                                    points, velocities, radii, extra, speed, None)
            if k >= 0:
                emit(k, cfg.horizon, subgoal, event)
            else:
                emit(len(ids) - 1, cfg.horizon, goal, event)
            return f"the goal is reached at t={mesh_time + float(etas[-1]):.3f} s, past the {cfg.horizon} s horizon"

        if ev is None:
            past = last_segment()
            if past:
                res.status, res.reason = PlanStatus.HORIZON, f"{past}; no event is predicted before it"
            else:
                res.status, res.reason = PlanStatus.SUCCESS, f"{len(res.segments)} segment(s) to the goal"
            return res
        if ev.time <= cfg.min_event_gap:
            if not retried:
                # A flip due right now (co-circular nodes): look again just after it.
                retried = True
                t_later = mesh_time + cfg.rebuild_delay
                later, found = (build(t_later), True) if anchor is None else decided(t_later, anchor)
                built.pop(t_later, None)
                if found:
                    mesh_time = t_later
                    mesh.end_chain()
                    mesh = goes_on(later, mesh_time)
                    continue
            past = last_segment(ev)
            res.status = PlanStatus.STALLED
            res.reason = f"event at t={mesh_time + ev.time:.6f} s does not move time forward" + (
                f"; {past}, where the kept channel ends" if past else "")
            return res
        retried = False
        tau = mesh_time + ev.time
        out_of_time = False
        if budget is not None:
            # Another segment would take about as long as this one did: start it only if that ends in time.
            now = _now()
            out_of_time = 2.0 * now - budget[0] >= budget[1]
            budget = (now, budget[1])
        for _attempt in range(2):
            last = len(res.segments) + 1 >= cfg.max_segments or tau >= cfg.horizon or out_of_time
            t_next = tau + cfg.rebuild_delay
            e, k, k0, subgoal = _cut(ch, ids, ev, tau, mesh_time, points, velocities, radii, extra, speed,
                                     None if last else (lambda k, t=t_next: exists(t, k)))
            if k >= 0:
                break
            # Triangle k is gone from the mesh at tau (it flipped, or its neighbourhood did): end the segment at the
            # last time it still exists, found by bisection, and cut again there.
            lo, hi = mesh_time, t_next
            for _ in range(cfg.anchor_bisections):
                mid = 0.5 * (lo + hi)
                if mid in (lo, hi):  # adjacent floats: nothing left to halve (any count past some 1 100)
                    break
                if exists(mid, k0):
                    lo = mid
                else:
                    hi = mid
            earlier = lo - cfg.rebuild_delay
            if earlier - mesh_time <= cfg.min_event_gap or earlier >= tau:
                break
            tau = earlier
        if k < 0:
            res.status = PlanStatus.ANCHOR_LOST
            res.reason = f"no triangle of segment {len(res.segments)} survives into the mesh at t={tau:.3f} s"
            if not res.segments:
                # The plan's only segment ends where the ego is at tau, as the last of max_segments does: its window
                # ends there, and a piece to the goal would be spread over it at many times the ego's speed.
                e, k, _, subgoal = _cut(ch, ids, ev, tau, mesh_time, points, velocities, radii, extra, speed, None)
                if k >= 0:
                    emit(k, tau, subgoal, ev, (e, ev.index, k))
                else:  # no room for the ego in the kept triangles at tau: the channel whole, as before the cut
                    emit(len(ids) - 1, tau, ch.waypoints[-1], ev)
            return res
        emit(k, tau, subgoal, ev, (e, ev.index, k))
        if last:
            if len(res.segments) >= cfg.max_segments:
                res.status = PlanStatus.MAX_SEGMENTS
                res.reason = f"stopped after {cfg.max_segments} segment(s)"
            elif tau < cfg.horizon:
                res.status = PlanStatus.TIME_BUDGET
                res.reason = (f"stopped after {len(res.segments)} segment(s), at t={tau:.3f} s: another would pass "
                              f"the {cfg.time_budget} s time budget")
            else:
                res.status = PlanStatus.HORIZON
                res.reason = f"next event at t={tau:.3f} s reaches the {cfg.horizon} s horizon"
            return res
        t_next = tau + cfg.rebuild_delay
        nxt = built.pop(t_next, None)
        nxt = build(t_next) if nxt is None else nxt
        mesh.end_chain()  # no more moves from it: what it kept for them would only hold memory in the plan
        mesh = goes_on(nxt, t_next)
        t_seg, mesh_time = tau, t_next
        built.clear()
        start, anchor = subgoal, ids[k]
