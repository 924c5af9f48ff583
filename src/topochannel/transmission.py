"""Motion information transmission: nodes pass their velocity to mesh neighbours (the paper's equations 1 and 2)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._jit import jit
from .config import is_finite_number
from .errors import InvalidConfigError, QueryError
from .scene import read_floats, read_ids, read_pairs

__all__ = ["Transmission", "transmit", "transmit_mesh", "projected_velocities"]


@dataclass(frozen=True)
class Transmission:
    """Result of :func:`transmit`.

    Attributes
    ----------
    velocities : (M, 2) ndarray, m/s
        Each node's velocity after transmission.
    source : (M,) ndarray of int
        The node whose motion each node now carries: itself where it kept its own velocity.
    """

    velocities: np.ndarray
    source: np.ndarray

    @property
    def received(self) -> np.ndarray:
        """Whether each node took a transmitted velocity, (M,) bool."""
        return self.source != np.arange(len(self.source))


def projected_velocities(p_i: np.ndarray, p_j: np.ndarray, v_i: np.ndarray, alpha: float, beta: float) -> np.ndarray:
    """Equation (1): the velocity node i transmits to node j, (K, 2) in m/s.

    ``v'_i = alpha / (|p_ij| + alpha) * (pi/2 - theta) ** beta * cos(theta) * v_i`` where theta in [0, pi] is the
    angle between ``v_i`` and ``p_ij = p_j - p_i``; zero when theta > pi/2 or ``v_i`` is zero.

    Parameters
    ----------
    p_i, p_j : (K, 2) array, m
        Each read as rows of two; the three arrays are broadcast together.
    v_i : (K, 2) array, m/s
    alpha : float, m
    beta : float, dimensionless

    Returns
    -------
    (K, 2) float64 ndarray, m/s
        Zero rows also where ``p_i`` equals ``p_j``, at theta = pi/2 exactly, and where the gain is not finite (a
        zero ``|p_ij| + alpha``, or ``0 ** beta`` with ``beta < 0``).

    Raises
    ------
    QueryError
        A ``ValueError`` too: where an array is not of numbers, not (2,) or (K, 2), or the three do not broadcast
        together.
    """
    rows = [read_pairs(a, lambda what, name=name: QueryError(f"{name} {what}"))
            for a, name in ((p_i, "p_i"), (p_j, "p_j"), (v_i, "v_i"))]
    try:
        p_i, p_j, v_i = np.broadcast_arrays(*rows)
    except ValueError:
        raise QueryError(f"p_i, p_j and v_i must broadcast together, got {rows[0].shape}, {rows[1].shape} and "
                         f"{rows[2].shape} rows") from None
    k = len(p_i)
    pts = np.vstack([p_i, p_j])
    vel = np.vstack([v_i, np.zeros((k, 2))])
    s, r = np.arange(k), np.arange(k, 2 * k)
    dist, cos = _cosines(pts, vel, s, r)
    return _projected(vel, s, dist, cos, _heading(cos, beta), float(alpha))


def _heading(cos: np.ndarray, beta: float) -> np.ndarray:
    """``max(pi/2 - theta, 0) ** beta`` with theta = arccos(cos), by numpy: its arccos, not the compiled one, whose
    last bits differ on some machines. For ``beta = 1`` (the default) the power is skipped: ``pow(x, 1)`` is ``x``
    exactly, and ``np.power`` costs about 50 ns per pair."""
    gap = np.maximum(np.pi / 2 - np.arccos(cos), 0.0)
    if beta == 1.0:
        return gap
    with np.errstate(divide="ignore", invalid="ignore"):  # beta < 0 at theta = pi/2: inf, and no gain there
        return np.power(gap, beta)


def transmit(points: np.ndarray, velocities: np.ndarray, edges: np.ndarray, alpha: float, beta: float,
             hops: int = 1, can_receive: np.ndarray | None = None) -> Transmission:
    """Equation (2): each node takes the largest transmitted velocity that exceeds its own, over ``hops`` rounds.

    Of two equal largest ones, a receiver takes the one of the higher sender id, so the result does not depend on
    the order of the edges or of their ends.

    Parameters
    ----------
    points : (M, 2) array, m
    velocities : (M, 2) array, m/s
        The nodes' own velocities, the sources of the first round.
    edges : (E, 2) int array
        Mesh edges; each carries motion both ways.
    alpha : float, m
    beta : float, dimensionless
    hops : int
        Rounds; in round h the velocities after round h - 1 are the sources.
    can_receive : (M,) bool array, optional
        Nodes allowed to take a velocity (default all).

    Returns
    -------
    Transmission
        New arrays (``velocities`` is a copy, float64): the input velocities, unchanged, where there are no
        edges or ``hops`` <= 0. The rounds stop early where one passes on nothing.

    Raises
    ------
    QueryError
        A ``ValueError`` too: where ``points`` and ``velocities`` are not (M, 2) arrays alike of finite numbers,
        ``edges`` is not an (E, 2) array of integer node ids, or ``can_receive`` is not (M,) (checked only where
        there are edges and ``hops`` >= 1).
    InvalidConfigError
        A ``ValueError`` too: where ``alpha`` or ``beta`` is not a finite number >= 0 or ``hops`` not a whole
        number.
    """
    pts, vel = _checked_motion(points, velocities)
    m = len(pts)
    shape = (None, 2) if np.ndim(edges) != 1 or len(edges) else (0,)  # [] is no edge
    edges = read_ids(edges, m, QueryError, "edges", "nodes", shape).reshape(-1, 2)
    return _rounds(pts, vel, (edges.astype(np.int64, copy=False), _NO_ROWS, _NO_ROWS), alpha, beta, hops,
                   can_receive)


def transmit_mesh(points: np.ndarray, velocities: np.ndarray, simplices: np.ndarray, neighbors: np.ndarray,
                  alpha: float, beta: float, hops: int = 1, can_receive: np.ndarray | None = None) -> Transmission:
    """:func:`transmit` along the edges of a triangulation, read from its rows: the result of ``transmit`` with its
    edges (:attr:`topochannel.mesh.Mesh.edges`), bit for bit, without sorting them.

    Parameters
    ----------
    points : (M, 2) array, m
    velocities : (M, 2) array, m/s
        The nodes' own velocities, the sources of the first round.
    simplices, neighbors : (T, 3) int arrays
        The triangulation, as in :class:`topochannel.mesh.Mesh` (neighbour ``i`` across the edge opposite vertex
        ``i``, -1 on the hull).
    alpha : float, m
    beta : float, dimensionless
    hops : int
        Rounds, as for :func:`transmit`.
    can_receive : (M,) bool array, optional
        Nodes allowed to take a velocity (default all).

    Returns
    -------
    Transmission
        As :func:`transmit` (the input velocities, copied and unchanged, for T = 0 or ``hops`` <= 0).

    Raises
    ------
    QueryError, InvalidConfigError
        As :func:`transmit` for ``points``, ``velocities``, ``can_receive``, ``alpha``, ``beta`` and ``hops``; a
        QueryError too where ``simplices`` is not a (T, 3) array of integer ids of the M nodes or ``neighbors`` not
        one of the T triangles or -1.
    """
    pts, vel = _checked_motion(points, velocities)
    m = len(pts)
    simp = read_ids(simplices, m, QueryError, "simplices", "nodes", (None, 3)).astype(np.int64, copy=False)
    nbr = read_ids(neighbors, len(simp), QueryError, "neighbors", "triangles or -1", (len(simp), 3), low=-1)
    nbr = nbr.astype(np.int64, copy=False)
    return _rounds(pts, vel, (_NO_EDGES, simp, nbr), alpha, beta, hops, can_receive)


_NO_EDGES = np.empty((0, 2), dtype=np.int64)
_NO_ROWS = np.empty((0, 3), dtype=np.int64)


def _checked_motion(points, velocities) -> tuple[np.ndarray, np.ndarray]:
    """``points`` and a copy of ``velocities``, both (M, 2) finite float arrays; else :class:`QueryError`."""
    pts = read_floats(points, lambda what: QueryError(f"points {what}"))
    vel = read_floats(velocities, lambda what: QueryError(f"velocities {what}"), copy=True)
    if pts.ndim != 2 or pts.shape[1] != 2 or vel.shape != pts.shape:
        raise QueryError(f"points and velocities must be (M, 2) arrays alike, got {pts.shape} and {vel.shape}")
    if not (np.isfinite(pts).all() and np.isfinite(vel).all()):
        raise QueryError("points and velocities must be finite")
    return pts, vel


def _rounds(pts, vel, graph, alpha, beta, hops, can_receive) -> Transmission:
    """The rounds of :func:`transmit` from checked points and velocities (:func:`_checked_motion`, which copies
    the velocities) along the checked edges of ``graph``: (edges (E, 2), empty rows) or (no edges, simplices,
    neighbours (T, 3)), all int64 (:func:`_edge_pairs`)."""
    if not (is_finite_number(alpha) and alpha >= 0 and is_finite_number(beta) and beta >= 0):
        raise InvalidConfigError(f"alpha and beta must be finite numbers >= 0, got {alpha!r} and {beta!r} (a "
                                 "negative alpha passed on reversed velocities)")
    if not (is_finite_number(hops) and int(hops) == hops):
        raise InvalidConfigError(f"hops must be a whole number, got {hops!r}")
    m = len(pts)
    source = np.arange(m)
    if max(len(graph[0]), len(graph[1])) == 0 or hops <= 0:
        return Transmission(vel, source)
    receive = np.ones(m, dtype=np.bool_) if can_receive is None else np.asarray(can_receive, dtype=np.bool_)
    if receive.shape != (m,):
        raise QueryError(f"can_receive must be ({m},), got {receive.shape}")
    for _ in range(int(hops)):
        s, r, dist, cos = _edge_pairs(pts, vel, *graph, receive)
        if len(s) == 0:
            break
        new_vel, new_src = vel.copy(), source.copy()
        if not _take_largest(vel, source, s, r, dist, cos, _heading(cos, beta), float(alpha), new_vel, new_src):
            break
        vel, source = new_vel, new_src
    return Transmission(vel, source)


@jit
def _cosine(pts, vel, i, j, speed):
    """``|p_ij|`` and cos(theta) between ``v_i`` and ``p_ij`` (``speed`` = ``|v_i|``), -1 where either is zero."""
    px, py = pts[j, 0] - pts[i, 0], pts[j, 1] - pts[i, 1]
    dist = np.hypot(px, py)
    denom = dist * speed
    c = (px * vel[i, 0] + py * vel[i, 1]) / denom if denom > 0 else -1.0
    return dist, min(max(c, -1.0), 1.0)


@jit
def _gain(dist, cos, heading, alpha):
    """Equation (1)'s factor on ``v_i`` from a pair's distance, cosine and heading term: 0 behind, sideways, or
    where it is not finite (a zero denominator included)."""
    den = dist + alpha
    if cos >= 0 and den != 0:
        g = alpha / den * heading * cos
        if np.isfinite(g):
            return g
    return 0.0


@jit
def _edge_pairs(pts, vel, edges, simp, nbr, receive):
    """(sender, receiver) pairs along the edges, each both ways, whose sender moves towards a receiver that may
    receive (``p_ij . v_i > 0``, the numerator of cos(theta): the others transmit nothing), with each pair's
    ``|p_ij|`` and cos(theta) (:func:`_cosine`). The edges are ``edges`` (E, 2), or where there are none those of
    the triangulation ``simp``, ``nbr`` (T, 3): a shared edge from its lower-numbered row, a hull edge from its
    row."""
    rows = edges.shape[0] == 0
    items, per = (simp.shape[0], 3) if rows else (edges.shape[0], 1)
    moving = (vel[:, 0] != 0) | (vel[:, 1] != 0)
    # The rows (or edges) with a moving node, first: most have none, and the pairs' arrays are sized by the rest
    # (a bound of six per row; allocating them for every row cost more than the pairs).
    keep = np.empty(items, dtype=np.int64)
    count = 0
    if rows:
        for j in range(items):
            keep[count] = j
            count += moving[simp[j, 0]] | moving[simp[j, 1]] | moving[simp[j, 2]]
    else:
        for j in range(items):
            keep[count] = j
            count += moving[edges[j, 0]] | moving[edges[j, 1]]
    size = 2 * count * per
    s = np.empty(size, dtype=np.int64)
    r = np.empty(size, dtype=np.int64)
    dist = np.empty(size)
    cos = np.empty(size)
    speed = np.full(vel.shape[0], -1.0)  # each sender's |v_i|, computed at its first pair
    k = 0
    for q in range(count):
        j = keep[q]
        for i in range(per):
            if rows:
                n = nbr[j, i]
                if not (n > j or n < 0):
                    continue
                e0, e1 = simp[j, (i + 1) % 3], simp[j, (i + 2) % 3]
            else:
                e0, e1 = edges[j, 0], edges[j, 1]
            for d in range(2):
                a = e0 if d == 0 else e1
                b = e1 if d == 0 else e0
                if receive[b] and moving[a] and \
                        (pts[b, 0] - pts[a, 0]) * vel[a, 0] + (pts[b, 1] - pts[a, 1]) * vel[a, 1] > 0:
                    if speed[a] < 0:
                        speed[a] = np.hypot(vel[a, 0], vel[a, 1])
                    dist[k], cos[k] = _cosine(pts, vel, a, b, speed[a])
                    if cos[k] >= 0:
                        s[k], r[k] = a, b
                        k += 1
    return s[:k], r[:k], dist[:k], cos[:k]


@jit
def _cosines(pts, vel, s, r):
    """:func:`_cosine` of each pair (s[k], r[k])."""
    dist = np.empty(s.shape[0])
    cos = np.empty(s.shape[0])
    for k in range(s.shape[0]):
        dist[k], cos[k] = _cosine(pts, vel, s[k], r[k], np.hypot(vel[s[k], 0], vel[s[k], 1]))
    return dist, cos


@jit
def _projected(vel, s, dist, cos, heading, alpha):
    """Equation (1) per pair from its distance, cosine and heading term, (K, 2) in m/s."""
    out = np.empty((s.shape[0], 2))
    for k in range(s.shape[0]):
        gain = _gain(dist[k], cos[k], heading[k], alpha)
        out[k, 0], out[k, 1] = gain * vel[s[k], 0], gain * vel[s[k], 1]
    return out


@jit
def _take_largest(vel, source, s, r, dist, cos, heading, alpha, new_vel, new_src):
    """Equation (2): each receiver takes the largest incoming velocity (equation (1) of each pair; of equal ones,
    the higher sender's) where it is faster than its own velocity in ``vel``; written into ``new_vel`` and
    ``new_src``. Whether any receiver took one."""
    m = vel.shape[0]
    best = np.full(m, -1, dtype=np.int64)
    best_x = np.empty(m)
    best_y = np.empty(m)
    best_norm = np.empty(m)
    for k in range(s.shape[0]):
        gain = _gain(dist[k], cos[k], heading[k], alpha)
        vx, vy = gain * vel[s[k], 0], gain * vel[s[k], 1]
        norm = np.hypot(vx, vy)
        j = r[k]
        if best[j] < 0 or norm > best_norm[j] or (norm == best_norm[j] and s[k] > s[best[j]]):
            best[j] = k
            best_x[j], best_y[j], best_norm[j] = vx, vy, norm
    took = False
    for j in range(m):
        k = best[j]
        if k >= 0 and np.hypot(vel[j, 0], vel[j, 1]) < best_norm[j]:
            new_vel[j, 0], new_vel[j, 1] = best_x[j], best_y[j]
            new_src[j] = source[s[k]]
            took = True
    return took
