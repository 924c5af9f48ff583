"""Graph search on the mesh's dual graph: one best-first core, with A* and Timed A* as strategies on it.

The core, :func:`astar`, knows nothing of meshes: like ``networkx.astar_path`` it takes a source, a goal test, a
neighbour function, a weight and a heuristic, breaks heap ties with a counter, and raises :class:`NoPathError`
(or :class:`SearchLimitError` at its expansion limit). :func:`find_channel` runs it on a mesh with a
:class:`Strategy` that supplies cost, heuristic and portal passability.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Hashable, Iterable
from dataclasses import dataclass
from itertools import count

import numpy as np

from .errors import NoPathError, SearchLimitError
from .mesh import Mesh

__all__ = [
    "astar",
    "SearchResult",
    "Strategy",
    "DistanceStrategy",
    "TimedStrategy",
    "Channel",
    "find_channel",
    "passable_intervals",
    "portal_width_at",
]


@dataclass(frozen=True)
class SearchResult:
    """A path found by :func:`astar`: the nodes from source to goal, their costs from the source, and the work done."""

    path: list
    costs: list[float]
    expansions: int


def astar(
    source: Hashable,
    is_goal: Callable[[Hashable], bool],
    neighbors: Callable[[Hashable], Iterable[tuple[Hashable, object]]],
    weight: Callable[[Hashable, Hashable, object, float], float | None],
    heuristic: Callable[[Hashable], float],
    max_expansions: int,
) -> SearchResult:
    """Best-first (A*) search.

    Parameters
    ----------
    source : hashable
        Start node.
    is_goal : callable(node) -> bool
    neighbors : callable(node) -> iterable of (neighbour, edge data)
    weight : callable(node, neighbour, edge data, cost so far) -> float or None
        Cost of the step, or None where the step is not allowed. The cost so far lets time-dependent strategies
        decide passability at the arrival time.
    heuristic : callable(node) -> float
        Estimate of the remaining cost (admissible for an optimal result).
    max_expansions : int
        Nodes expanded at most.

    Raises
    ------
    NoPathError
        When no goal node is reachable.
    SearchLimitError
        When ``max_expansions`` is reached first.
    """
    tie = count()
    g_best = {source: 0.0}
    parent: dict = {source: None}
    heap = [(heuristic(source), next(tie), source, 0.0)]
    closed: set = set()
    expansions = 0
    while heap:
        _, _, node, g = heapq.heappop(heap)
        if node in closed:
            continue
        if is_goal(node):
            path, costs = [], []
            cur = node
            while cur is not None:
                path.append(cur)
                costs.append(g_best[cur])
                cur = parent[cur]
            return SearchResult(path[::-1], costs[::-1], expansions)
        if expansions >= max_expansions:
            raise SearchLimitError(f"search stopped after {expansions} expansions without reaching the goal",
                                   expansions)
        closed.add(node)
        expansions += 1
        for nbr, data in neighbors(node):
            if nbr in closed:
                continue
            w = weight(node, nbr, data, g)
            if w is None:
                continue
            ng = g + w
            if ng < g_best.get(nbr, np.inf):
                g_best[nbr] = ng
                parent[nbr] = node
                heapq.heappush(heap, (ng + heuristic(nbr), next(tie), nbr, ng))
    raise NoPathError(f"no path: the goal is unreachable after {expansions} expansions", expansions)


def portal_width_at(dp: np.ndarray, dv: np.ndarray, radii_sum: np.ndarray, t) -> np.ndarray:
    """Width ``|dp + dv t| - radii_sum`` of portals whose end nodes move linearly, m.

    Parameters
    ----------
    dp : (..., 2) array, m
        Position of one end minus the other at the reference time.
    dv : (..., 2) array, m/s
        Velocity of that end minus the other.
    radii_sum : (...) array, m
    t : float or (...) array, s after the reference time
    """
    d = dp + dv * np.asarray(t, dtype=float)[..., None]
    return np.hypot(d[..., 0], d[..., 1]) - radii_sum


def passable_intervals(dp, dv, radii_sum: float, min_width: float, t0: float = 0.0,
                       t1: float = np.inf) -> list[tuple[float, float]]:
    """Exact set of times in [t0, t1] at which a linearly moving portal is at least ``min_width`` wide.

    The width is ``|dp + dv t| - radii_sum``; its square plus the radii is a convex quadratic in t, so the set is at
    most two intervals. Returns a list of (start, end) pairs in s, ``end`` possibly ``inf``.

    Parameters
    ----------
    dp : (2,) array, m
    dv : (2,) array, m/s
    radii_sum, min_width : float, m
    t0, t1 : float, s
    """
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


class Strategy:
    """Cost, heuristic and portal passability of a channel search.

    Subclasses set :attr:`min_width` (m) and implement :meth:`step` and :meth:`prepare`.
    """

    min_width: float

    def step(self, distance: float) -> float:
        """Cost of moving ``distance`` m between dual nodes."""
        raise NotImplementedError

    def prepare(self, mesh: Mesh) -> Callable[[int, int, float, float], bool]:
        """A fast test ``passable(tri, side, cost_so_far, step_cost)`` for one mesh (plain Python floats inside)."""
        raise NotImplementedError

    def passable(self, mesh: Mesh, tri: int, side: int, cost_so_far: float, step_cost: float) -> bool:
        """Whether edge ``side`` of triangle ``tri`` may be crossed after ``cost_so_far`` (and a step of
        ``step_cost``)."""
        return bool(self.prepare(mesh)(int(tri), int(side), float(cost_so_far), float(step_cost)))


class DistanceStrategy(Strategy):
    """A*: cost and heuristic are distances in m; portals are checked at the mesh's time.

    Parameters
    ----------
    min_width : float, m
        Width a portal needs to be passable.
    """

    def __init__(self, min_width: float):
        self.min_width = float(min_width)

    def step(self, distance: float) -> float:
        return distance

    def prepare(self, mesh):
        ok = (mesh.portal_widths >= self.min_width).tolist()
        return lambda tri, side, g, step: ok[tri][side]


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
    """

    def __init__(self, min_width: float, speed: float, velocities: np.ndarray):
        self.min_width = float(min_width)
        self.speed = float(speed)
        self.velocities = np.asarray(velocities, dtype=float)

    def step(self, distance: float) -> float:
        return distance / self.speed

    def prepare(self, mesh):
        left, right = mesh.portal_nodes
        dp = mesh.points[left] - mesh.points[right]
        dv = self.velocities[left] - self.velocities[right]
        need = (self.min_width + mesh.radii[left] + mesh.radii[right]).tolist()
        px, py, vx, vy = dp[..., 0].tolist(), dp[..., 1].tolist(), dv[..., 0].tolist(), dv[..., 1].tolist()
        hypot = math.hypot

        def passable(tri: int, side: int, g: float, step: float) -> bool:
            t = g + 0.5 * step
            return hypot(px[tri][side] + vx[tri][side] * t, py[tri][side] + vy[tri][side] * t) >= need[tri][side]

        return passable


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
        The start, the dual nodes between, the goal.
    expansions : int
    """

    triangles: np.ndarray
    sides: np.ndarray
    costs: np.ndarray
    waypoints: np.ndarray
    expansions: int


def find_channel(mesh: Mesh, start, goal, start_tri: int, goal_tri: int, duals: np.ndarray,
                 strategy: Strategy, max_expansions: int) -> Channel:
    """Search the dual graph of ``mesh`` for a channel from ``start`` to ``goal``.

    Parameters
    ----------
    mesh : Mesh
    start, goal : (2,) array, m
    start_tri, goal_tri : int
        Triangles holding start and goal.
    duals : (T, 2) array, m
        Dual-node positions (see :meth:`Mesh.dual_positions`); the start and goal triangles use the start and goal.
    strategy : Strategy
    max_expansions : int

    Raises
    ------
    NoPathError, SearchLimitError
    """
    start = np.asarray(start, dtype=float)
    goal = np.asarray(goal, dtype=float)
    nbrs = mesh.neighbors.tolist()
    blocked = mesh.blocked.tolist()
    dual = [tuple(p) for p in np.asarray(duals, dtype=float).tolist()]
    dual[start_tri] = (float(start[0]), float(start[1]))
    if goal_tri != start_tri:
        dual[goal_tri] = (float(goal[0]), float(goal[1]))
    gx, gy = float(goal[0]), float(goal[1])
    passable = strategy.prepare(mesh)
    step_of = strategy.step
    hypot = math.hypot
    pos = {}

    def neighbors(t: int):
        row, blk = nbrs[t], blocked[t]
        for side in range(3):
            n = row[side]
            if n >= 0 and not blk[side]:
                yield n, side

    def weight(t: int, n: int, side: int, g: float):
        a, b = dual[t], dual[n]
        step = step_of(hypot(a[0] - b[0], a[1] - b[1]))
        if not passable(t, side, g, step):
            return None
        pos[(t, n)] = side
        return step

    def heuristic(t: int) -> float:
        a = dual[t]
        return step_of(hypot(a[0] - gx, a[1] - gy))

    res = astar(int(start_tri), lambda t: t == goal_tri, neighbors, weight, heuristic, max_expansions)
    tris = np.array(res.path, dtype=np.intp)
    sides = np.array([pos[(a, b)] for a, b in zip(res.path[:-1], res.path[1:])], dtype=np.intp)
    way = np.array([dual[int(t)] for t in tris]).reshape(-1, 2)
    if len(tris) == 1:
        way = np.vstack([start, goal])
    return Channel(tris, sides, np.array(res.costs), way, res.expansions)
