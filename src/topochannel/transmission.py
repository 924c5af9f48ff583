"""Motion information transmission: nodes pass their velocity to mesh neighbours (the paper's equations 1 and 2)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._jit import jit

__all__ = ["Transmission", "transmit", "projected_velocities"]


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
    v_i : (K, 2) array, m/s
    alpha : float, m
    beta : float
    """
    p_i, p_j, v_i = np.broadcast_arrays(*(np.asarray(a, dtype=float).reshape(-1, 2) for a in (p_i, p_j, v_i)))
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

    Parameters
    ----------
    points : (M, 2) array, m
    velocities : (M, 2) array, m/s
        The nodes' own velocities, the sources of the first round.
    edges : (E, 2) int array
        Mesh edges; each carries motion both ways.
    alpha : float, m
    beta : float
    hops : int
        Rounds; in round h the velocities after round h - 1 are the sources.
    can_receive : (M,) bool array, optional
        Nodes allowed to take a velocity (default all).
    """
    pts = np.ascontiguousarray(points, dtype=float)
    vel = np.array(velocities, dtype=float, copy=True)
    m = len(pts)
    source = np.arange(m)
    if len(edges) == 0 or hops <= 0:
        return Transmission(vel, source)
    edges = np.asarray(edges)
    if edges.ndim != 2 or edges.shape[1] != 2 or not np.issubdtype(edges.dtype, np.integer):
        raise ValueError(f"edges must be an (E, 2) int array, got shape {edges.shape} of {edges.dtype}")
    if edges.min() < 0 or edges.max() >= m:
        raise ValueError(f"edges hold node ids outside [0, {m})")
    edges = edges.astype(np.int64, copy=False)
    receive = np.ones(m, dtype=np.bool_) if can_receive is None else np.asarray(can_receive, dtype=np.bool_)
    if receive.shape != (m,):
        raise ValueError(f"can_receive must be ({m},), got {receive.shape}")
    for _ in range(int(hops)):
        s, r = _moving_pairs(vel, edges, receive)
        if len(s) == 0:
            break
        dist, cos = _cosines(pts, vel, s, r)
        new_vel, new_src = vel.copy(), source.copy()
        if not _take_largest(vel, source, s, r, _projected(vel, s, dist, cos, _heading(cos, beta), float(alpha)),
                             new_vel, new_src):
            break
        vel, source = new_vel, new_src
    return Transmission(vel, source)


@jit
def _moving_pairs(vel, edges, receive):
    """(sender, receiver) pairs along the mesh edges, first each edge forwards and then each backwards, whose sender
    moves and whose receiver may receive."""
    e = edges.shape[0]
    s = np.empty(2 * e, dtype=np.int64)
    r = np.empty(2 * e, dtype=np.int64)
    k = 0
    for d in range(2):
        for j in range(e):
            a, b = edges[j, d], edges[j, 1 - d]
            if receive[b] and (vel[a, 0] != 0 or vel[a, 1] != 0):
                s[k], r[k] = a, b
                k += 1
    return s[:k], r[:k]


@jit
def _cosines(pts, vel, s, r):
    """Per pair k: ``|p_ij|`` and cos(theta) between ``v_i`` and ``p_ij`` (i = s[k], j = r[k]), -1 where either
    vector is zero."""
    dist = np.empty(s.shape[0])
    cos = np.empty(s.shape[0])
    speed = np.full(vel.shape[0], -1.0)  # each sender's |v_i|, computed at its first pair
    for k in range(s.shape[0]):
        i, j = s[k], r[k]
        px, py = pts[j, 0] - pts[i, 0], pts[j, 1] - pts[i, 1]
        dist[k] = np.hypot(px, py)
        if speed[i] < 0:
            speed[i] = np.hypot(vel[i, 0], vel[i, 1])
        denom = dist[k] * speed[i]
        c = (px * vel[i, 0] + py * vel[i, 1]) / denom if denom > 0 else -1.0
        cos[k] = min(max(c, -1.0), 1.0)
    return dist, cos


@jit
def _projected(vel, s, dist, cos, heading, alpha):
    """Equation (1) per pair from its distance, cosine and heading term, (K, 2) in m/s."""
    out = np.empty((s.shape[0], 2))
    for k in range(s.shape[0]):
        gain = 0.0  # behind, sideways, or not finite (a zero denominator included)
        den = dist[k] + alpha
        if cos[k] >= 0 and den != 0:
            g = alpha / den * heading[k] * cos[k]
            if np.isfinite(g):
                gain = g
        out[k, 0], out[k, 1] = gain * vel[s[k], 0], gain * vel[s[k], 1]
    return out


@jit
def _take_largest(vel, source, s, r, vp, new_vel, new_src):
    """Equation (2): each receiver takes the largest incoming ``vp`` (the later pair on a tie) where it is faster
    than its own velocity in ``vel``; written into ``new_vel`` and ``new_src``. Whether any receiver took one."""
    best = np.full(vel.shape[0], -1, dtype=np.int64)
    norm = np.empty(s.shape[0])
    for k in range(s.shape[0]):
        norm[k] = np.hypot(vp[k, 0], vp[k, 1])
        if best[r[k]] < 0 or norm[k] >= norm[best[r[k]]]:
            best[r[k]] = k
    took = False
    for j in range(vel.shape[0]):
        k = best[j]
        if k >= 0 and np.hypot(vel[j, 0], vel[j, 1]) < norm[k]:
            new_vel[j, 0], new_vel[j, 1] = vp[k, 0], vp[k, 1]
            new_src[j] = source[s[k]]
            took = True
    return took
