"""Graph search on the mesh's dual graph: one best-first core, with A* and Timed A* as strategies on it.

The core, :func:`astar`, is compiled and knows nothing of meshes: it searches a graph of bounded degree whose nodes
have positions (costs and heuristic are distances, in m or in s at a speed), with arcs that may be closed for good
or open only while a moving gate is wide enough; like ``networkx.astar_path`` it breaks heap ties with a counter and
raises :class:`NoPathError` (or :class:`SearchLimitError` at its expansion limit). :func:`find_channel` runs it on
a mesh's dual graph with a :class:`Strategy` that supplies the cost unit and the portal passability.
"""

from __future__ import annotations

import heapq
import math
import operator
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ._jit import jit
from .config import is_finite_number
from .errors import NoPathError, QueryError, SearchLimitError, SearchStopped
from .geometry import dual_point_xy, gap_at_least, hypot_at_least
from .mesh import Mesh
from .scene import read_floats

__all__ = [
    "astar",
    "SearchResult",
    "Strategy",
    "DistanceStrategy",
    "TimedStrategy",
    "Channel",
    "Portals",
    "find_channel",
    "passable_intervals",
    "portal_width_at",
]


@dataclass(frozen=True)
class SearchResult:
    """A path found by :func:`astar`: the nodes from source to target, their costs from the source, the arc (slot of
    ``neighbors``) taken into each node after the first, the work done, and the node positions (N, 2), with those
    computed on demand filled in (NaN where the search never reached a node)."""

    path: np.ndarray
    costs: np.ndarray
    arcs: np.ndarray
    expansions: int
    positions: np.ndarray


_FOUND, _NO_PATH, _LIMIT, _STOPPED = 0, 1, 2, 3
_NO_STOP = np.zeros(1, dtype=np.bool_)


@dataclass(frozen=True)
class Portals:
    """The arcs of a triangulation's dual graph as portals between discs.

    Arc ``i`` of triangle ``u`` (its edge opposite vertex ``i``) crosses the portal from disc
    ``triangles[u, (i + 2) % 3]`` (left) to disc ``triangles[u, (i + 1) % 3]`` (right). It is open while the gap
    between the two discs is at least ``min_width``: at the positions given, or, with ``velocities``, at the time the
    search reaches the arc (halfway between the two dual nodes, the discs moving linearly from ``points``).

    Attributes
    ----------
    triangles : (N, 3) int array
        Node ids of each graph node's triangle.
    points : (M, 2) array, m
    radii : (M,) array, m
    min_width : float, m
    velocities : (M, 2) array, m/s, or None
    """

    triangles: np.ndarray
    points: np.ndarray
    radii: np.ndarray
    min_width: float
    velocities: np.ndarray | None = None


def astar(
    neighbors: np.ndarray,
    positions: np.ndarray,
    source: int,
    target: int,
    max_expansions: int,
    allowed: np.ndarray | None = None,
    speed: float | None = None,
    portals: Portals | None = None,
    lazy: tuple[np.ndarray, float] | None = None,
    stop: np.ndarray | None = None,
) -> SearchResult:
    """A* on a graph of bounded degree whose nodes have positions in the plane (compiled).

    The step cost between nodes is the distance of their positions (in m, or in s at ``speed``), the heuristic the
    distance to the target's position; heap ties are broken by a counter, so the result is deterministic.

    Parameters
    ----------
    neighbors : (N, D) int array
        Neighbour of each node through each of its D slots, -1 for none (a mesh's ``neighbors``).
    positions : (N, 2) array, m
        Node positions; rows of NaN are computed on first use (see ``lazy``). Copied: the input is not written.
    source, target : int
        Node indices in [0, N).
    max_expansions : int
        Nodes expanded at most.
    allowed : (N, D) bool array, optional
        Arcs that may be taken (default: every arc with a neighbour).
    speed : float, optional, m/s
        Costs in s at this speed (Timed A*); default costs in m.
    portals : Portals, optional
        Arcs are portals between discs, open only while wide enough (D must be 3).
    lazy : (goal (2,), clearance_extra), optional
        With ``portals``: a NaN position is the dual node of the node's triangle, its point nearest ``goal`` that
        keeps ``radius + clearance_extra`` from each vertex, the centroid where there is none
        (:func:`topochannel.geometry.dual_point`).
    stop : (N,) bool array, optional
        Nodes the search may not reach: it stops at the first it would (:class:`SearchStopped`).

    Returns
    -------
    SearchResult
        ``path`` (L,) int64 node indices from ``source`` to ``target`` (one node where they are the same),
        ``costs`` (L,) float64 in m (s with ``speed``), ``arcs`` (L - 1,) int64 slots, ``expansions``, and
        ``positions`` (N, 2) in m with the rows computed on demand filled in.

    Raises
    ------
    NoPathError
        When the target is not reachable.
    SearchLimitError
        When ``max_expansions`` is reached first.
    SearchStopped
        When the search reaches a node of ``stop``.
    QueryError
        A ``ValueError`` too. For ``neighbors`` that are not an (N, D) int array of node ids in [0, N) or -1,
        ``positions`` not (N, 2) numbers, ``source`` or ``target`` not an integer node index in [0, N) (a
        fraction, a string, None), ``max_expansions`` not a whole number in [0, 2**63), ``speed`` not a finite
        number > 0, ``allowed`` not (N, D), portals that are not of a triangulation's dual graph (D not 3,
        ``triangles`` not (N, 3) ids of ``points``, ``points`` not (M, 2) finite, ``radii`` not (M,) finite and
        >= 0, ``velocities`` not (M, 2) finite, ``min_width`` not finite), moving portals without a ``speed``,
        a ``lazy`` that is not a finite (2,) goal and a finite clearance >= 0, a ``stop`` that is not (N,), or
        NaN positions without ``portals`` and ``lazy`` to compute them.
    """
    nbrs = _int_array(neighbors, "neighbors")
    pos = read_floats(positions, lambda what: QueryError(f"positions {what}"), copy=True)
    n = len(nbrs) if nbrs.ndim else 0
    if nbrs.ndim != 2 or pos.shape != (n, 2):
        raise QueryError(f"neighbors must be (N, D) and positions (N, 2); got {nbrs.shape} and {pos.shape}")
    if nbrs.size and not (nbrs.min() >= -1 and nbrs.max() < n):
        raise QueryError(f"neighbors must hold node ids in [0, {n}) or -1 for none, got {nbrs.min()}..{nbrs.max()}")
    source, target = _ends(source, target, n, "node indices")
    max_expansions = _expansions(max_expansions)
    speed = _speed(speed)
    if portals is not None:
        if nbrs.shape[1] != 3:
            raise QueryError(f"portals need a triangulation's dual graph: neighbors (N, 3), got {nbrs.shape}")
        _check_portals(portals, n, speed)
    if lazy is not None:
        lazy = _lazy(lazy)
    ok = _open_arcs(allowed, nbrs, "allowed")
    _bools(stop, n, "N")
    return _search(nbrs, ok, pos, np.isnan(pos[:, 0]), source, target, max_expansions, speed, portals, lazy, stop)


_MAX_INT64 = 2**63 - 1


def _open_arcs(allowed, nbrs: np.ndarray, name: str) -> np.ndarray:
    """The arcs (N, D) bool a search may take: ``allowed`` (default all) where there is a neighbour; else
    :class:`QueryError` naming ``name`` where ``allowed`` is not a bool array of ``nbrs``' shape."""
    if allowed is None:
        return nbrs >= 0
    allowed = np.asarray(allowed)
    if allowed.shape != nbrs.shape or allowed.dtype.kind not in "biu":
        raise QueryError(f"{name} must be a bool array of the neighbors' shape {nbrs.shape}, got {allowed.dtype} "
                         f"{allowed.shape}")
    return np.ascontiguousarray(allowed, dtype=np.bool_) & (nbrs >= 0)


def _finite(value) -> bool:
    """:func:`topochannel.config.is_finite_number`, at once for a Python float or int (a search's checks are on the
    planner's path: a few tenths of a microsecond each)."""
    if type(value) is float:
        return math.isfinite(value)
    return is_finite_number(value)


def _point(value, name: str) -> np.ndarray:
    """``value`` as a finite (2,) float array, else :class:`QueryError` naming ``name``."""
    if type(value) is np.ndarray and value.dtype == np.float64:
        p = value
    else:
        p = read_floats(value, lambda what: QueryError(f"{name} {what}"))
    if p.shape != (2,) or not (math.isfinite(p[0]) and math.isfinite(p[1])):
        raise QueryError(f"{name} must be a finite (2,) point, got {value!r}")
    return p


def _bools(stop, n: int, what: str) -> None:
    """Raise :class:`QueryError` where ``stop`` is not None nor an (n,) bool (or int) array."""
    if stop is None or (type(stop) is np.ndarray and stop.dtype == np.bool_ and stop.shape == (n,)):
        return
    if np.shape(stop) != (n,) or np.asarray(stop).dtype.kind not in "biu":
        raise QueryError(f"stop must be a bool array ({what},) = ({n},), got {np.shape(stop)}")


def _int_array(value, name: str) -> np.ndarray:
    """``value`` as a C-contiguous int64 array; :class:`QueryError` naming ``name`` where it is not of integers (an
    empty array of any number type is taken)."""
    arr = np.asarray(value)
    if arr.dtype.kind not in "iu" and not (arr.size == 0 and arr.dtype.kind in "biuf"):
        raise QueryError(f"{name} must be an int array of ids, got dtype {arr.dtype}")
    if arr.dtype.kind == "u" and arr.size and arr.max() > _MAX_INT64:
        raise QueryError(f"{name} must hold ids below 2**63, got {arr.max()}")
    return np.ascontiguousarray(arr, dtype=np.int64)


def _index(value, name: str) -> int:
    """``value`` as a Python int; :class:`QueryError` naming ``name`` where it is not an integer (a bool, a fraction
    or a string is not)."""
    if isinstance(value, (bool, np.bool_)):
        raise QueryError(f"{name} must be an integer, got {value!r}")
    try:
        return operator.index(value)
    except TypeError:
        raise QueryError(f"{name} must be an integer, got {value!r} ({type(value).__name__})") from None


def _ends(source, target, n: int, what: str, names: tuple[str, str] = ("source", "target")) -> tuple[int, int]:
    """``source`` and ``target`` as ints in [0, n), else :class:`QueryError` naming them as ``names`` (``what``:
    "node indices", "triangle indices")."""
    s, t = _index(source, names[0]), _index(target, names[1])
    if not (0 <= s < n and 0 <= t < n):
        raise QueryError(f"{names[0]} {s} and {names[1]} {t} must be {what} in [0, {n})")
    return s, t


def _expansions(value) -> int:
    """``max_expansions`` as an int in [0, 2**63), else :class:`QueryError` naming it."""
    if isinstance(value, (bool, np.bool_)):
        k = None
    else:
        try:
            k = operator.index(value)
        except TypeError:
            k = None
    if k is None or not 0 <= k <= _MAX_INT64:
        raise QueryError(f"max_expansions must be a whole number of expansions in [0, 2**63), got {value!r}")
    return k


def _speed(value) -> float | None:
    """``speed`` as a float > 0 and finite, or None; else :class:`QueryError` naming it."""
    if value is None:
        return None
    if not (_finite(value) and value > 0):
        raise QueryError(f"speed must be a finite number > 0 m/s (costs in s are distances over it) or None for "
                         f"costs in m, got {value!r}")
    return float(value)


def _lazy(lazy) -> tuple[np.ndarray, float]:
    """``lazy`` as (goal (2,) float array, clearance float), both finite and the clearance >= 0; else
    :class:`QueryError` naming it."""
    try:
        goal, extra = lazy
    except (TypeError, ValueError):
        raise QueryError(f"lazy must be a pair (goal (2,), clearance_extra), got {lazy!r}") from None
    goal = read_floats(goal, lambda what: QueryError(f"lazy goal {what}"))
    if goal.shape != (2,) or not np.isfinite(goal).all():
        raise QueryError(f"lazy goal must be a finite (2,) point, got {goal!r}")
    if not (is_finite_number(extra) and extra >= 0):
        raise QueryError(f"lazy clearance_extra must be a finite number >= 0 m, got {extra!r}")
    return goal, float(extra)


def _check_portals(portals: Portals, n: int, speed: float | None, mesh: Mesh | None = None) -> None:
    """Raise :class:`QueryError` where ``portals`` are not of a triangulation's dual graph of ``n`` nodes: the
    triangles (n, 3) ids of the points, points (M, 2) and velocities (M, 2) finite, radii (M,) finite and >= 0, a
    finite ``min_width``; or moving without a ``speed``.

    Portals of ``mesh``'s own triangles, points and radii (a :class:`Strategy`'s), which the mesh checked, have
    only their ``min_width`` and their velocities checked; the plans' own searches skip this check."""
    if mesh is not None and portals.triangles is mesh.simplices and portals.points is mesh.points \
            and portals.radii is mesh.radii:
        if portals.velocities is not None:
            vel = read_floats(portals.velocities, lambda what: QueryError(f"portals.velocities {what}"))
            if vel.shape != mesh.points.shape or not np.isfinite(vel).all():
                # A NaN velocity made every portal of its node closed, silently (a custom strategy's).
                raise QueryError(f"portals.velocities must be finite {mesh.points.shape}, one per mesh point, got "
                                 f"shape {vel.shape}")
            if speed is None:
                raise QueryError("moving portals need a speed: the time a portal is reached is cost / speed")
        if not _finite(portals.min_width):
            raise QueryError(f"portals.min_width must be a finite number (m), got {portals.min_width!r}")
        return
    tri = _int_array(portals.triangles, "portals.triangles")
    pts = read_floats(portals.points, lambda what: QueryError(f"portals.points {what}"))
    m = len(pts)
    if tri.shape != (n, 3):
        raise QueryError(f"portals need a triangulation's dual graph: triangles (N, 3) = ({n}, 3), got {tri.shape}")
    if pts.ndim != 2 or pts.shape[1:] != (2,) or not np.isfinite(pts).all():
        raise QueryError(f"portals.points must be a finite (M, 2) array, got shape {pts.shape}")
    if n and not (tri.min() >= 0 and tri.max() < m):
        raise QueryError(f"portals.triangles must hold ids of the {m} points, in [0, {m}), got "
                         f"{tri.min()}..{tri.max()}")
    radii = read_floats(portals.radii, lambda what: QueryError(f"portals.radii {what}"))
    if radii.shape != (m,) or not (radii >= 0).all() or not np.isfinite(radii).all():
        raise QueryError(f"portals.radii must be ({m},), one finite radius >= 0 per point, got shape {radii.shape}")
    if portals.velocities is not None:
        vel = read_floats(portals.velocities, lambda what: QueryError(f"portals.velocities {what}"))
        if vel.shape != (m, 2) or not np.isfinite(vel).all():
            raise QueryError(f"portals.velocities must be finite ({m}, 2), one per point, got shape {vel.shape}")
        if speed is None:
            raise QueryError("moving portals need a speed: the time a portal is reached is cost / speed")
    if not is_finite_number(portals.min_width):
        raise QueryError(f"portals.min_width must be a finite number (m), got {portals.min_width!r}")


def _search(nbrs, ok, pos, missing, source, target, max_expansions, speed, portals, lazy,
            stop=None) -> SearchResult:
    """:func:`astar` on checked arrays it may write to: ``pos`` (N, 2) gets the positions computed on demand,
    ``missing`` (N,) bool marks the rows still to compute; ``ok`` (N, D) bool the arcs that may be taken; ``stop``
    (N,) bool or None the nodes at which it stops."""
    if (lazy is None or portals is None) and missing.any():
        raise QueryError("positions has NaN rows but no portals and lazy goal to compute them from")
    if portals is None:
        mode, simp, pts, radii, vel, min_width = _OPEN, np.zeros((1, 3), np.int64), np.zeros((1, 2)), \
            np.zeros(1), np.zeros((1, 2)), 0.0
    else:
        mode = _STATIC if portals.velocities is None else _MOVING
        simp = np.ascontiguousarray(portals.triangles, dtype=np.int64)
        pts = np.ascontiguousarray(portals.points, dtype=float)
        radii = np.ascontiguousarray(portals.radii, dtype=float)
        vel = pts if portals.velocities is None else np.ascontiguousarray(portals.velocities, dtype=float)
        min_width = float(portals.min_width)
    goal, extra = (np.zeros(2), 0.0) if lazy is None else (np.asarray(lazy[0], dtype=float), float(lazy[1]))
    stops = _NO_STOP if stop is None else np.ascontiguousarray(stop, dtype=np.bool_)
    status, path, costs, arcs, expansions = _astar_kernel(
        nbrs, ok, pos, missing, simp, pts, radii, vel, mode, min_width, extra, float(goal[0]), float(goal[1]),
        int(source), int(target), -1.0 if speed is None else float(speed), int(max_expansions), stops,
        stop is not None)
    if status == _STOPPED:
        raise SearchStopped(int(path[0]), expansions)
    if status == _LIMIT:
        raise SearchLimitError(f"search stopped after {expansions} expansions without reaching the goal",
                               expansions)
    if status == _NO_PATH:
        raise NoPathError(f"no path: the goal is unreachable after {expansions} expansions", expansions)
    return SearchResult(path, costs, arcs, expansions, pos)


_OPEN, _STATIC, _MOVING = 0, 1, 2


@jit
def _position(pos, missing, simp, pts, radii, extra, gx, gy, u):
    if missing[u]:
        a, b, c = simp[u, 0], simp[u, 1], simp[u, 2]
        pos[u, 0], pos[u, 1] = dual_point_xy((pts[a, 0], pts[b, 0], pts[c, 0]), (pts[a, 1], pts[b, 1], pts[c, 1]),
                                             (radii[a] + extra, radii[b] + extra, radii[c] + extra), gx, gy)
        missing[u] = False
    return pos[u, 0], pos[u, 1]


@jit
def _open(mode, ax, ay, bx, by, avx, avy, bvx, bvy, ra, rb, min_width, t):
    """Whether the portal from disc b (left end, radius ``rb``) to disc a (right end) is open ``t`` s after the
    positions' time (see :class:`Portals`); scalars only, so the search loop passes no arrays."""
    if mode == _STATIC:
        return gap_at_least(ax - bx, ay - by, ra, rb, min_width)
    need = min_width + rb + ra
    dx = (bx - ax) + (bvx - avx) * t
    dy = (by - ay) + (bvy - avy) * t
    return hypot_at_least(dx, dy, need)


@jit
def _astar_kernel(nbrs, ok, pos, missing, simp, pts, radii, vel, mode, min_width, extra, gx, gy, source, target,
                  speed, max_expansions, stop, stops):
    n, deg = nbrs.shape
    g_best = np.full(n, np.inf)
    parent = np.full(n, -1, dtype=np.int64)
    arc = np.full(n, -1, dtype=np.int64)
    closed = np.zeros(n, dtype=np.bool_)
    tx, ty = _position(pos, missing, simp, pts, radii, extra, gx, gy, target)
    sx, sy = _position(pos, missing, simp, pts, radii, extra, gx, gy, source)
    h = np.hypot(sx - tx, sy - ty)
    if speed > 0:
        h = h / speed
    g_best[source] = 0.0
    heap = [(h, 0, source, 0.0)]
    tie = 1
    expansions = 0
    while len(heap) > 0:
        _, _, u, g = heapq.heappop(heap)
        if closed[u]:
            continue
        if u == target:
            k = 0
            v = u
            while v >= 0:
                k += 1
                v = parent[v]
            path = np.empty(k, dtype=np.int64)
            v = u
            for i in range(k - 1, -1, -1):
                path[i] = v
                v = parent[v]
            return _FOUND, path, g_best[path], arc[path[1:]], expansions
        if expansions >= max_expansions:
            return _LIMIT, np.empty(0, dtype=np.int64), np.empty(0), np.empty(0, dtype=np.int64), expansions
        closed[u] = True
        expansions += 1
        ux, uy = pos[u, 0], pos[u, 1]
        for i in range(deg):
            v = nbrs[u, i]
            if not ok[u, i] or closed[v]:
                continue
            if stops and stop[v]:
                return _STOPPED, np.full(1, v, dtype=np.int64), np.empty(0), np.empty(0, dtype=np.int64), expansions
            if missing[v]:  # _position, written out: a call here would cost a reference count per array
                a, b, c = simp[v, 0], simp[v, 1], simp[v, 2]
                pos[v, 0], pos[v, 1] = dual_point_xy((pts[a, 0], pts[b, 0], pts[c, 0]),
                                                     (pts[a, 1], pts[b, 1], pts[c, 1]),
                                                     (radii[a] + extra, radii[b] + extra, radii[c] + extra), gx, gy)
                missing[v] = False
            vx, vy = pos[v, 0], pos[v, 1]
            step = np.hypot(ux - vx, uy - vy)
            if speed > 0:
                step = step / speed
            if mode != _OPEN:
                a, b = simp[u, (i + 1) % 3], simp[u, (i + 2) % 3]
                if not _open(mode, pts[a, 0], pts[a, 1], pts[b, 0], pts[b, 1], vel[a, 0], vel[a, 1], vel[b, 0],
                             vel[b, 1], radii[a], radii[b], min_width, g + 0.5 * step):
                    continue
            ng = g + step
            if ng < g_best[v]:
                g_best[v] = ng
                parent[v] = u
                arc[v] = i
                hv = np.hypot(vx - tx, vy - ty)
                if speed > 0:
                    hv = hv / speed
                heapq.heappush(heap, (ng + hv, tie, v, ng))
                tie += 1
    return _NO_PATH, np.empty(0, dtype=np.int64), np.empty(0), np.empty(0, dtype=np.int64), expansions


def portal_width_at(dp: np.ndarray, dv: np.ndarray, radii_sum: ArrayLike, t: ArrayLike) -> np.ndarray:
    """Width ``|dp + dv t| - radii_sum`` of portals whose end nodes move linearly, m.

    Parameters
    ----------
    dp : (..., 2) array, m
        Position of one end minus the other at the reference time.
    dv : (..., 2) array, m/s
        Velocity of that end minus the other.
    radii_sum : (...) array_like, m
    t : float or (...) array_like, s after the reference time

    Returns
    -------
    (...) ndarray of float64, m
        Negative where the discs overlap; the shapes broadcast.
    """
    d = dp + dv * np.asarray(t, dtype=float)[..., None]
    return np.hypot(d[..., 0], d[..., 1]) - radii_sum


def passable_intervals(dp: ArrayLike, dv: ArrayLike, radii_sum: float, min_width: float, t0: float = 0.0,
                       t1: float = np.inf) -> list[tuple[float, float]]:
    """Exact set of times in [t0, t1] at which a linearly moving portal is at least ``min_width`` wide.

    The width is ``|dp + dv t| - radii_sum``; ``|dp + dv t|^2 - (min_width + radii_sum)^2`` is a convex quadratic
    in t, so the set is at most two intervals.

    Parameters
    ----------
    dp : (2,) array_like, m
    dv : (2,) array_like, m/s
    radii_sum, min_width : float, m
    t0, t1 : float, s
        The window; ``t1`` may be ``inf``.

    Returns
    -------
    list of (float, float), s
        (start, end) pairs, in time order, ``end`` possibly ``inf``; empty where the portal is never wide enough
        in the window, or the window is empty (``t0 > t1``, or either NaN). The whole ``[(t0, t1)]`` where
        ``min_width + radii_sum <= 0``, where the portal does not change (``dv`` zero) and is wide enough, or where
        it is never narrower than needed.
    """
    if not t0 <= t1:
        return []
    dp = np.asarray(dp, dtype=float)
    dv = np.asarray(dv, dtype=float)
    need = float(min_width) + float(radii_sum)
    if need <= 0:
        return [(t0, t1)]
    a = float(dv @ dv)
    b = 2.0 * float(dp @ dv)
    c = float(dp @ dp) - need * need
    if a == 0.0:
        return [(t0, t1)] if c >= 0 else []
    disc = b * b - 4 * a * c
    if disc <= 0:
        return [(t0, t1)]
    r = np.sqrt(disc)
    # Numerically stable roots of a t^2 + b t + c.
    q = -0.5 * (b + np.copysign(r, b))
    roots = sorted([q / a, c / q if q != 0 else -b / (2 * a)])
    lo, hi = roots
    out = []
    for s, e in ((-np.inf, lo), (hi, np.inf)):
        s, e = max(s, t0), min(e, t1)
        if s <= e:
            out.append((float(s), float(e)))
    return out


def _width(value) -> float:
    """A strategy's ``min_width`` as a float, else :class:`QueryError` where it is not a finite number."""
    if not _finite(value):
        raise QueryError(f"min_width must be a finite number (m), got {value!r}")
    return float(value)


class Strategy:
    """Cost, heuristic and portal passability of a channel search, as the arrays :func:`astar` takes.

    Subclasses set :attr:`min_width` (m) and implement :meth:`search_args`.
    """

    min_width: float

    def search_args(self, mesh: Mesh) -> dict:
        """Keyword arguments of :func:`astar` (``allowed``, ``speed``, ``portals``) for a search on ``mesh``.

        Parameters
        ----------
        mesh : Mesh

        Returns
        -------
        dict of str
            Some of ``allowed`` ((T, 3) bool), ``speed`` (float, m/s) and ``portals`` (:class:`Portals`);
            :func:`find_channel` refuses any other key.

        Raises
        ------
        NotImplementedError
            Always, on the base class.
        """
        raise NotImplementedError


class DistanceStrategy(Strategy):
    """A*: cost and heuristic are distances in m; portals are checked at the mesh's time.

    Parameters
    ----------
    min_width : float, m
        Width a portal needs to be passable.

    Raises
    ------
    QueryError
        For a ``min_width`` that is not a finite number.
    """

    def __init__(self, min_width: float):
        self.min_width = _width(min_width)

    def search_args(self, mesh: Mesh) -> dict:
        """Keyword arguments of :func:`astar` for a search on ``mesh``: its open arcs, and its portals at its
        positions, not moving.

        Parameters
        ----------
        mesh : Mesh

        Returns
        -------
        dict of str
            ``allowed``: :attr:`Mesh.open_arcs` ((T, 3) bool); ``portals``: :class:`Portals` of the mesh's
            positions, radii and :attr:`min_width`, without velocities (costs in m, no ``speed``).
        """
        return {"allowed": mesh.open_arcs, "portals": Portals(mesh.simplices, mesh.points, mesh.radii, self.min_width)}


class TimedStrategy(Strategy):
    """Timed A* (after Cao, Trautman and Iba, ICRA 2019): cost and heuristic in s at the ego's speed; a portal may be
    crossed only if it is passable when the ego gets there.

    The ego reaches a portal halfway between the dual nodes on either side of it: at
    ``cost_so_far + step_cost / 2`` s after the mesh's time.

    Parameters
    ----------
    min_width : float, m
    speed : float, m/s
    velocities : (M, 2) array, m/s
        Node velocities under which portal widths evolve (linear motion from the mesh's positions).

    Raises
    ------
    QueryError
        For a ``min_width`` that is not a finite number, a ``speed`` that is not a finite number > 0, or
        ``velocities`` that are not a finite (M, 2) array of numbers.
    """

    def __init__(self, min_width: float, speed: float, velocities: np.ndarray):
        self.min_width = _width(min_width)
        speed = _speed(speed)
        if speed is None:
            raise QueryError("speed must be a finite number > 0 m/s, got None")
        self.speed = speed
        self.velocities = read_floats(velocities, lambda what: QueryError(f"velocities {what}"))
        if self.velocities.ndim != 2 or self.velocities.shape[1] != 2 or not np.isfinite(self.velocities).all():
            raise QueryError(f"velocities must be a finite (M, 2) array, got shape {self.velocities.shape}")

    def search_args(self, mesh: Mesh) -> dict:
        """Keyword arguments of :func:`astar` for a search on ``mesh``: its open arcs, the speed, and its portals
        moving with :attr:`velocities` from the mesh's positions.

        Parameters
        ----------
        mesh : Mesh
            Its points are the positions at the time the costs count from; :attr:`velocities` must have a row per
            point.

        Returns
        -------
        dict of str
            ``allowed``: :attr:`Mesh.open_arcs` ((T, 3) bool); ``speed``: float, m/s; ``portals``: :class:`Portals`
            with the velocities (m/s).
        """
        return {"allowed": mesh.open_arcs, "speed": self.speed,
                "portals": Portals(mesh.simplices, mesh.points, mesh.radii, self.min_width, self.velocities)}


@dataclass(frozen=True)
class Channel:
    """A sequence of triangles, each sharing a passable portal with the next.

    Attributes
    ----------
    triangles : (K,) int ndarray
        Triangle indices in the mesh, from the start's to the goal's.
    sides : (K - 1,) int ndarray
        Edge of each triangle (but the last) through which the channel leaves it.
    costs : (K,) ndarray
        Search cost from the start to each triangle's dual node (m for A*, s for Timed A*).
    waypoints : (K, 2) ndarray, m
        The start, the dual nodes between, the goal; (2, 2), the start and the goal, for a channel of one triangle.
    expansions : int
    reached : (R,) int ndarray or None
        Triangles the search reached (their dual nodes computed, the start's and goal's with them), increasing.
    """

    triangles: np.ndarray
    sides: np.ndarray
    costs: np.ndarray
    waypoints: np.ndarray
    expansions: int
    reached: np.ndarray | None = None


def find_channel(mesh: Mesh, start: ArrayLike, goal: ArrayLike, start_tri: int, goal_tri: int, strategy: Strategy,
                 max_expansions: int, clearance_extra: float, stop: np.ndarray | None = None) -> Channel:
    """Search the dual graph of ``mesh`` for a channel from ``start`` to ``goal``.

    Dual nodes follow the Target Attraction Principle (see :meth:`Mesh.dual_positions`), computed only for the
    triangles the search reaches; the start and goal triangles use the start and goal.

    Parameters
    ----------
    mesh : Mesh
    start, goal : (2,) array, m
    start_tri, goal_tri : int
        Triangles holding start and goal.
    strategy : Strategy
        Costs and portal tests (:meth:`Strategy.search_args`).
    max_expansions : int
        Triangles expanded at most.
    clearance_extra : float, m
        Clearance of a dual node from a vertex beyond the vertex's radius (the ego's radius plus padding).
    stop : (T,) bool array, optional
        Triangles the search may not reach (it raises :class:`SearchStopped` at the first).

    Returns
    -------
    Channel
        Its ``reached`` every triangle whose dual node was computed (the start's and goal's among them).

    Raises
    ------
    NoPathError
        When no channel of passable portals reaches the goal triangle.
    SearchLimitError
        When ``max_expansions`` is reached first.
    SearchStopped
        When the search reaches a triangle of ``stop``.
    QueryError
        A ``ValueError`` too. For ``start_tri`` or ``goal_tri`` not an integer triangle index in range, ``start``
        or ``goal`` not a finite (2,) point, ``max_expansions`` not a whole number in [0, 2**63),
        ``clearance_extra`` not a finite number >= 0, a ``stop`` that is not (T,) bool, or arguments of the
        strategy that :func:`astar` refuses (a ``speed`` not finite and > 0, portals other than the mesh's that
        are not of its dual graph, ``allowed`` not (T, 3)).
    TypeError
        Where the strategy gives :func:`astar` arguments it does not take.
    """
    start = _point(start, "start")
    goal = _point(goal, "goal")
    n = mesh.n_triangles
    start_tri, goal_tri = _ends(start_tri, goal_tri, n, "triangle indices", ("start_tri", "goal_tri"))
    max_expansions = _expansions(max_expansions)
    if not (_finite(clearance_extra) and clearance_extra >= 0):
        raise QueryError(f"clearance_extra must be a finite number >= 0 m, got {clearance_extra!r}")
    _bools(stop, n, "T")
    args = strategy.search_args(mesh)
    unknown = set(args) - {"allowed", "speed", "portals"}
    if unknown:
        raise TypeError(f"search_args gave arguments astar does not take: {sorted(unknown)}")
    nbrs = np.asarray(mesh.neighbors, dtype=np.int64)
    allowed = args.get("allowed")
    # the mesh's open arcs have their neighbours there already
    ok = allowed if allowed is mesh.open_arcs else _open_arcs(allowed, nbrs, "the strategy's allowed")
    speed = _speed(args.get("speed"))
    portals = args.get("portals")
    if portals is not None:
        _check_portals(portals, n, speed, mesh)
    return _channel(mesh, nbrs, ok, speed, portals, start, goal, start_tri, goal_tri, max_expansions,
                    float(clearance_extra), stop)


def _find_channel(mesh: Mesh, start: np.ndarray, goal: np.ndarray, start_tri: int, goal_tri: int,
                  strategy: Strategy, max_expansions: int, clearance_extra: float,
                  stop: np.ndarray | None = None) -> Channel:
    """:func:`find_channel` of the planner's own arguments (float64 points, ids of ``mesh``, a built-in strategy
    on that mesh), without the checks that cost each of a plan's searches some microseconds."""
    args = strategy.search_args(mesh)
    nbrs = mesh.neighbors
    allowed = args.get("allowed")
    ok = allowed if allowed is mesh.open_arcs else _open_arcs(allowed, nbrs, "the strategy's allowed")
    speed = args.get("speed")
    return _channel(mesh, nbrs, ok, None if speed is None else float(speed), args.get("portals"), start, goal,
                    int(start_tri), int(goal_tri), int(max_expansions), float(clearance_extra), stop)


def _channel(mesh, nbrs, ok, speed, portals, start, goal, start_tri, goal_tri, max_expansions, clearance_extra,
             stop) -> Channel:
    """The search of :func:`find_channel` on checked arguments, and its channel."""
    n = len(nbrs)
    pos = np.full((n, 2), np.nan)
    missing = np.ones(n, dtype=np.bool_)
    if goal_tri != start_tri:
        pos[goal_tri] = goal
    pos[start_tri] = start
    missing[start_tri] = missing[goal_tri] = False
    res = _search(np.asarray(nbrs, dtype=np.int64), ok, pos, missing, start_tri, goal_tri, max_expansions, speed,
                  portals, (goal, clearance_extra), stop)
    tris = res.path.astype(np.intp)
    way = res.positions[tris]
    if len(tris) == 1:
        way = np.vstack([start, goal])
    return Channel(tris, res.arcs.astype(np.intp), res.costs, way, res.expansions, np.flatnonzero(~missing))
