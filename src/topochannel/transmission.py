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
    p = np.asarray(p_j, dtype=float) - np.asarray(p_i, dtype=float)
    v = np.asarray(v_i, dtype=float)
    dist = np.hypot(p[:, 0], p[:, 1])
    speed = np.hypot(v[:, 0], v[:, 1])
    denom = dist * speed
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.where(denom > 0, np.einsum("ij,ij->i", p, v) / denom, -1.0)
    cos = np.clip(cos, -1.0, 1.0)
    theta = np.arccos(cos)
    ahead = cos >= 0
    with np.errstate(invalid="ignore", divide="ignore"):
        gain = np.where(ahead, alpha / (dist + alpha) * np.power(np.maximum(np.pi / 2 - theta, 0.0), beta) * cos, 0.0)
    gain = np.where(np.isfinite(gain), gain, 0.0)
    return gain[:, None] * v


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
    pts = np.asarray(points, dtype=float)
    vel = np.array(velocities, dtype=float, copy=True)
    m = len(pts)
    source = np.arange(m)
    if len(edges) == 0 or hops <= 0:
        return Transmission(vel, source)
    senders = np.concatenate([edges[:, 0], edges[:, 1]])
    receivers = np.concatenate([edges[:, 1], edges[:, 0]])
    if can_receive is not None:
        keep = np.asarray(can_receive, dtype=bool)[receivers]
        senders, receivers = senders[keep], receivers[keep]
    for _ in range(int(hops)):
        moving = _moving(vel, senders)
        s, r = senders[moving], receivers[moving]
        if len(s) == 0:
            break
        vp = projected_velocities(pts[s], pts[r], vel[s], alpha, beta)
        norm = np.hypot(vp[:, 0], vp[:, 1])
        # Largest incoming per receiver (on a tie, the later pair), receivers in increasing order.
        cand = _largest_incoming(r, norm, m)
        idx = r[cand]
        own = np.hypot(vel[idx, 0], vel[idx, 1])
        take = own < norm[cand]
        if not take.any():
            break
        new_vel = vel.copy()
        new_src = source.copy()
        new_vel[idx[take]] = vp[cand[take]]
        new_src[idx[take]] = source[s[cand[take]]]
        vel, source = new_vel, new_src
    return Transmission(vel, source)


@jit
def _moving(vel, senders):
    """Whether each sender's velocity is non-zero."""
    out = np.empty(senders.shape[0], dtype=np.bool_)
    for k in range(senders.shape[0]):
        out[k] = vel[senders[k], 0] != 0 or vel[senders[k], 1] != 0
    return out


@jit
def _largest_incoming(receivers, norm, m):
    """Index of the largest ``norm`` into each receiver (the later index on a tie), for the receivers present, in
    increasing receiver order."""
    best = np.full(m, -1, dtype=np.int64)
    for k in range(receivers.shape[0]):
        r = receivers[k]
        if best[r] < 0 or norm[k] >= norm[best[r]]:
            best[r] = k
    return best[best >= 0]
