"""Regions of a mesh that a kinetic update can carry alone: the frontier edges stay Gabriel through the window.

An edge (b, c) whose diametral circle holds no node at any time of a window is locally Delaunay whatever the nodes
across it are (both opposite angles stay below 90 degrees, so their sum stays below 180), so the kinetic update of
the whole mesh never flips it. A set of triangles whose frontier edges (those with a triangle outside on the other
side) are all such edges therefore evolves under the whole update as it would alone: an update restricted to it
(:func:`topochannel.kinetic.kinetic_update` with ``rows``) gives its rows bit for bit as the whole update would.
:func:`region_rows` grows a set of triangles across every frontier edge that does not stay so.

Nodes move linearly, ``base + velocities * t``. The test asks ``(p - b) . (p - c) > GABRIEL_MARGIN L^2`` of every
other node p at every time of the window (a quadratic in t per node; L is the largest length the edge can have in the
window, a bound on ``|b - c|``), for the nodes a uniform grid of the positions at the window's start puts in reach.
"""

from __future__ import annotations

import operator
from enum import IntEnum

import numpy as np

from ._jit import jit
from .config import is_finite_number, is_whole_number
from .errors import QueryError
from .scene import read_floats, read_ids

__all__ = ["RegionStatus", "region_rows", "stays_gabriel", "GABRIEL_MARGIN"]

GABRIEL_MARGIN = 1e-6  # of |b - c|^2: nodes kept this far outside the diametral circle, far above any rounding of
# the whole update's certificates (an apex angle of at most 90 degrees less about 1e-6 rad)
_CELL_NODES = 2.0  # nodes per grid cell, on average
WORK_PER_NODE = 40  # node tests per node of the mesh that a region may take (long windows reach far)
_TOO_WIDE = 3  # _grow's status where the positions' extent overflows


class RegionStatus(IntEnum):
    """How :func:`region_rows` ended."""

    OK = 0
    """Every frontier edge stays Gabriel through the window."""
    BLOCKED = 1
    """The region would have to take a triangle known only at an earlier time, one of whose edges may have flipped
    since (``known``)."""
    TOO_LARGE = 2
    """The region passed ``max_rows`` triangles, or its tests passed :data:`WORK_PER_NODE` node tests per node:
    an update of the whole mesh costs about as much."""


_OK, _BLOCKED, _TOO_LARGE = int(RegionStatus.OK), int(RegionStatus.BLOCKED), int(RegionStatus.TOO_LARGE)  # for _grow


def region_rows(simplices: np.ndarray, neighbors: np.ndarray, base: np.ndarray, velocities: np.ndarray,
                t_from: float, t_to: float, seed: np.ndarray, known: np.ndarray | None = None,
                max_rows: int | None = None) -> tuple[np.ndarray, RegionStatus]:
    """``seed`` grown across every frontier edge whose diametral circle does not stay empty in [t_from, t_to].

    Parameters
    ----------
    simplices, neighbors : (T, 3) int arrays
        A triangulation of ``base + velocities * t_from`` (neighbour ``i`` across the edge opposite vertex ``i``).
    base : (M, 2) array, m
    velocities : (M, 2) array, m/s
    t_from, t_to : float, s
    seed : (T,) bool array
        The triangles to start from (their rows must be the whole mesh's at ``t_from``).
    known : (T,) float array, s, optional
        When each row was last known to be the whole mesh's (default: every row at ``t_from``). A row known at an
        earlier time is taken only if each of its edges stayed Gabriel from then to ``t_from`` (so none flipped,
        and the row still is the whole mesh's); else the growth stops with :attr:`RegionStatus.BLOCKED`.
    max_rows : int, optional
        Stop with :attr:`RegionStatus.TOO_LARGE` past this many triangles (default: no limit).

    Returns
    -------
    rows : (T,) bool array
        The region (as far as it grew where the status is not OK); a new array.
    status : RegionStatus

    Raises
    ------
    QueryError
        A ``ValueError`` too: where ``simplices`` is not a (T, 3) array of integer ids of the M nodes, ``neighbors``
        not one of the T triangles or -1, ``seed`` or ``known`` not (T,), ``base`` and ``velocities`` not (M, 2)
        arrays of finite numbers, ``t_from`` or ``t_to`` not a finite number or ``t_to`` before ``t_from``, ``known``
        holds a time that is not finite or (given) later than ``t_from``, a seed row is known only before
        ``t_from``, ``max_rows`` is not a whole number >= 0, or the positions at ``t_from`` span more than a double
        holds.
    """
    if not (is_finite_number(t_from) and is_finite_number(t_to) and t_to >= t_from):
        raise QueryError(f"t_from and t_to must be finite numbers (s), t_to not before t_from; got {t_from!r:.40} "
                         f"and {t_to!r:.40}")
    vel = _floats(velocities, "velocities")
    pos = _floats(base, "base")
    if pos.ndim != 2 or pos.shape[1] != 2 or vel.shape != pos.shape:
        raise QueryError(f"base and velocities must be finite (M, 2) arrays, got {pos.shape} and {vel.shape}")
    pos = pos + vel * float(t_from)
    if not (np.isfinite(pos).all() and np.isfinite(vel).all()):
        raise QueryError("base and velocities must be finite (M, 2) arrays, and so the positions at t_from")
    m = len(pos)
    simp = read_ids(simplices, m, QueryError, "simplices", "nodes", (None, 3))
    t = len(simp)
    nbr = read_ids(neighbors, t, QueryError, "neighbors", "triangles or -1", (t, 3), low=-1)
    rows = np.array(seed) if type(seed) is not np.ndarray or seed.dtype != np.bool_ else seed.copy()
    when = np.full(t, float(t_from)) if known is None else _floats(known, "known").copy()
    if rows.shape != (t,) or rows.dtype != np.bool_ or when.shape != (t,):
        raise QueryError(f"seed must be a ({t},) bool mask of the rows and known ({t},) times, got {rows.shape} of "
                         f"{rows.dtype} and {when.shape}")
    if (known is not None and not (when <= t_from).all()) or not np.isfinite(when).all():
        raise QueryError("known must hold finite times no later than t_from")
    if (rows & (when < t_from)).any():
        raise QueryError("seed rows must be known at t_from (known[seed] == t_from)")
    if max_rows is not None and (not is_whole_number(max_rows) or max_rows < 0):
        raise QueryError(f"max_rows must be None or a whole number >= 0, got {max_rows!r:.40}")
    status = _grow(simp, nbr, pos, vel, float(t_to) - float(t_from), rows, when, float(t_from),
                   t if max_rows is None else int(max_rows), GABRIEL_MARGIN, _CELL_NODES, WORK_PER_NODE * len(pos))
    if status == _TOO_WIDE:
        raise QueryError("the positions at t_from span more than a double can hold: no grid can be laid over them")
    return rows, RegionStatus(status)


def stays_gabriel(p: np.ndarray, velocities: np.ndarray, b: int, c: int, span: float) -> bool:
    """Whether the diametral circle of nodes ``b``, ``c`` keeps every other node of ``p + velocities * s`` more
    than ``GABRIEL_MARGIN L^2`` outside for s in [0, ``span``], L the largest length the edge can reach in that time
    (the test :func:`region_rows` makes, here against every node).

    "Outside" is ``(q - b) . (q - c) > GABRIEL_MARGIN L^2`` of each other node q, a quadratic in s whose least
    value over the window is tested.

    Parameters
    ----------
    p : (M, 2) array, m
        Positions at s = 0.
    velocities : (M, 2) array, m/s
    b, c : int
        The edge's nodes, two different rows of ``p``.
    span : float, s
        The window's length, >= 0.

    Returns
    -------
    bool
        False where a node's test value is NaN.

    Raises
    ------
    QueryError
        A ``ValueError`` too: for ``p`` not an (M, 2) array of numbers, ``velocities`` not of its shape, ``b`` or
        ``c`` not integer node ids in [0, M) or the same node, or a ``span`` that is not a finite number >= 0.
    """
    pos = _floats(p, "p")
    vel = _floats(velocities, "velocities")
    m = len(pos) if pos.ndim else 0
    if pos.ndim != 2 or pos.shape[1:] != (2,) or vel.shape != pos.shape:
        raise QueryError(f"p and velocities must be (M, 2) arrays of one shape, got {pos.shape} and {vel.shape}")
    ids = []
    for name, v in (("b", b), ("c", c)):
        try:
            i = -1 if isinstance(v, (bool, np.bool_)) else operator.index(v)
        except TypeError:
            i = -1
        if not 0 <= i < m:
            raise QueryError(f"{name} must be an integer node id in [0, {m}), got {v!r}")
        ids.append(i)
    if ids[0] == ids[1]:
        raise QueryError(f"b and c must be two nodes, the edge's ends; got {ids[0]} twice")
    if not (is_finite_number(span) and span >= 0):
        raise QueryError(f"span must be a finite number >= 0 s, got {span!r}")
    every = np.arange(m, dtype=np.int64)
    return bool(_stays(pos, vel, ids[0], ids[1], float(span), every, GABRIEL_MARGIN))


def _floats(value, name: str) -> np.ndarray:
    """``value`` as a C-contiguous float64 array, else :class:`QueryError` naming ``name`` (strings, complex
    numbers)."""
    return read_floats(value, lambda what: QueryError(f"{name} {what}"))


@jit
def _stays(pos, vel, b, c, span, candidates, margin):
    bx, by, cx, cy = pos[b, 0], pos[b, 1], pos[c, 0], pos[c, 1]
    ex, ey = vel[b, 0] - vel[c, 0], vel[b, 1] - vel[c, 1]
    longest = np.hypot(bx - cx, by - cy) + np.hypot(ex, ey) * span  # |b - c| at most, in the window
    need = margin * longest * longest
    for k in range(candidates.shape[0]):
        q = candidates[k]
        if q == b or q == c:
            continue
        # (p - b) . (p - c) as a0 + a1 s + a2 s^2
        ux, uy = pos[q, 0] - bx, pos[q, 1] - by
        wx, wy = pos[q, 0] - cx, pos[q, 1] - cy
        uvx, uvy = vel[q, 0] - vel[b, 0], vel[q, 1] - vel[b, 1]
        wvx, wvy = vel[q, 0] - vel[c, 0], vel[q, 1] - vel[c, 1]
        a0 = ux * wx + uy * wy
        a1 = ux * wvx + uy * wvy + uvx * wx + uvy * wy
        a2 = uvx * wvx + uvy * wvy
        low = min(a0, a0 + a1 * span + a2 * span * span)
        if a2 > 0:
            s = -a1 / (2 * a2)
            if 0 < s < span:
                low = min(low, a0 + a1 * s + a2 * s * s)
        if not low > need:
            return False
    return True


@jit
def _cell(x, side, upper):
    """Grid column (or row) of the coordinate ``x`` in cell units, clamped to [0, side - 1] before it becomes an
    integer; a NaN gives the end that widens a query (the last cell for its ``upper`` bound, else the first)."""
    if x != x:
        return side - 1 if upper else 0
    if not x > 0:
        return 0
    return int(min(x, side - 1))


@jit
def cell_order(cell, n_cells):
    """The items of each cell in order, by counting: ``(start (n_cells + 1,), order (N,))``, the items of cell ``k``
    being ``order[start[k]:start[k + 1]]`` in increasing order, for ``cell`` (N,) ints in [0, n_cells)."""
    start = np.zeros(n_cells + 1, dtype=np.int64)
    for q in range(cell.shape[0]):
        start[cell[q] + 1] += 1
    for k in range(n_cells):
        start[k + 1] += start[k]
    order = np.empty(cell.shape[0], dtype=np.int64)
    fill = start[:-1].copy()
    for q in range(cell.shape[0]):
        order[fill[cell[q]]] = q
        fill[cell[q]] += 1
    return start, order


@jit
def _grid(pos, vel, cell_nodes):
    """A uniform grid of the positions (M, 2): (lox, loy, cell size, cells per side, start (side^2 + 1,), order (M,),
    the largest speed); the nodes of cell ``i * side + j`` are ``order[start[k]:start[k + 1]]``."""
    n = pos.shape[0]
    lox, loy = pos[:, 0].min(), pos[:, 1].min()
    width = max(pos[:, 0].max() - lox, pos[:, 1].max() - loy, 1e-300)
    side = max(1, min(int(np.sqrt(n / cell_nodes)), 4096))
    size = width / side
    cell = np.empty(n, dtype=np.int64)
    for q in range(n):
        cell[q] = _cell((pos[q, 0] - lox) / size, side, False) * side + _cell((pos[q, 1] - loy) / size, side, False)
    start, order = cell_order(cell, side * side)
    vmax = 0.0
    for q in range(n):
        vmax = max(vmax, np.hypot(vel[q, 0], vel[q, 1]))
    return lox, loy, size, side, start, order, vmax


@jit
def _edge_stays(pos, vel, b, c, span, vmax, lox, loy, size, side, start, order, near, margin):
    """:func:`_stays` of edge (b, c) against the nodes the grid puts in reach; (verdict, nodes tested)."""
    mx, my = 0.5 * (pos[b, 0] + pos[c, 0]), 0.5 * (pos[b, 1] + pos[c, 1])
    # A node q fails the test only while |q - mid| <= R (1 + 2 margin), R the largest radius in the window
    # (at most the first one plus vmax span); q relative to the midpoint moves at most 2 vmax, so it starts within
    # R (1 + 2 margin) + 2 vmax span of the midpoint. Taken here with room: (1 + 4 margin) and 3 vmax span.
    r = (0.5 * np.hypot(pos[b, 0] - pos[c, 0], pos[b, 1] - pos[c, 1]) + vmax * span) * (1 + 4 * margin)
    reach = r + 3 * vmax * span + 1e-12 * (1.0 + abs(mx) + abs(my))
    i0 = _cell((mx - reach - lox) / size, side, False)
    i1 = _cell((mx + reach - lox) / size, side, True)
    j0 = _cell((my - reach - loy) / size, side, False)
    j1 = _cell((my + reach - loy) / size, side, True)
    k = 0
    for ci in range(i0, i1 + 1):
        for cj in range(j0, j1 + 1):
            for s in range(start[ci * side + cj], start[ci * side + cj + 1]):
                near[k] = order[s]
                k += 1
    return _stays(pos, vel, b, c, span, near[:k], margin), k


@jit
def _grow(simp, nbr, pos, vel, span, rows, known, t_from, max_rows, margin, cell_nodes, max_work):
    n = pos.shape[0]
    lox, loy, size, side, start, order, vmax = _grid(pos, vel, cell_nodes)
    if not np.isfinite(size):
        return _TOO_WIDE
    back = -vel  # motion backwards from t_from: a row known at an earlier time is unchanged if its edges stayed
    # Tested edges, per slot: 0 not yet, 1 stays, -1 does not.
    verdict = np.zeros(simp.shape, dtype=np.int8)
    stack = np.empty(simp.shape[0], dtype=np.int64)
    top = 0
    count = 0
    for t in range(simp.shape[0]):
        if rows[t]:
            stack[top] = t
            top += 1
            count += 1
    near = np.empty(n, dtype=np.int64)
    work = 0
    while top > 0:
        top -= 1
        t = stack[top]
        for i in range(3):
            m = nbr[t, i]
            if m < 0 or rows[m]:
                continue
            if verdict[t, i] == 0:
                stays, k = _edge_stays(pos, vel, simp[t, (i + 1) % 3], simp[t, (i + 2) % 3], span, vmax, lox, loy,
                                       size, side, start, order, near, margin)
                work += k
                if work > max_work:
                    return _TOO_LARGE
                verdict[t, i] = 1 if stays else -1
            if verdict[t, i] > 0:
                continue
            if known[m] < t_from:
                # Known at an earlier time only: taken if none of its edges can have flipped since (each stayed
                # Gabriel from then to t_from), so that it still is the whole mesh's row.
                for j in range(3):
                    stays, k = _edge_stays(pos, back, simp[m, (j + 1) % 3], simp[m, (j + 2) % 3],
                                           t_from - known[m], vmax, lox, loy, size, side, start, order, near,
                                           margin)
                    work += k
                    if work > max_work:
                        return _TOO_LARGE
                    if not stays:
                        return _BLOCKED
                known[m] = t_from
            rows[m] = True
            count += 1
            if count > max_rows:
                return _TOO_LARGE
            stack[top] = m
            top += 1
    return _OK
