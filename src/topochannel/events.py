"""Topological event prediction: when a channel triangle stops being Delaunay (the paper's Algorithm 1).

For each channel triangle after the ego's own, and each vertex opposite it across one of its edges, the event time
is the first time in the triangle's window ``[0, eta]`` at which that vertex lies inside the circumcircle of the
triangle's moving vertices. Two modes:

- ``sampled``: the in-circle test at times ``0, h, 2h, ... < eta`` (Algorithm 1 at resolution ``h``);
- ``exact``: under linear motion the in-circle determinant is a polynomial of degree at most 4 in time; the event
  is its first root after which it is positive.

Times here are relative to the mesh's time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .config import EVENT_MODES
from .errors import InvalidSceneError, check_option
from .mesh import Mesh
from .predicates import incircle

__all__ = ["Event", "incircle_polynomial", "first_inside_exact", "first_inside_sampled", "predict_event",
           "channel_quads", "quad_event_times", "triangle_event_time"]


@dataclass(frozen=True)
class Event:
    """The first topological event found in a channel.

    Attributes
    ----------
    time : float, s after the mesh's time
    index : int
        ``m``: position of the affected triangle in the channel.
    triangle : int
        Its index in the mesh.
    vertex : int
        The node that enters its circumcircle.
    """

    time: float
    index: int
    triangle: int
    vertex: int


def _pmul(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Product of batches of polynomials, coefficients in ascending powers on the last axis."""
    out = np.zeros(p.shape[:-1] + (p.shape[-1] + q.shape[-1] - 1,))
    for i in range(p.shape[-1]):
        for j in range(q.shape[-1]):
            out[..., i + j] += p[..., i] * q[..., j]
    return out


def incircle_polynomial(a, va, b, vb, c, vc, d, vd) -> np.ndarray:
    """Coefficients (K, 5), ascending powers of t, of the in-circle determinant of linearly moving points.

    ``D(t) = incircle(a + va t, b + vb t, c + vc t, d + vd t)``, positive when d is inside the circle through
    counter-clockwise a, b, c (see :func:`topochannel.predicates.incircle`).

    Parameters
    ----------
    a, b, c, d : (K, 2) arrays, m
    va, vb, vc, vd : (K, 2) arrays, m/s
    """
    d = np.asarray(d, dtype=float)
    vd = np.asarray(vd, dtype=float)
    parts = []
    for p, v in ((a, va), (b, vb), (c, vc)):
        rel = np.asarray(p, dtype=float) - d
        rv = np.asarray(v, dtype=float) - vd
        x = np.stack([rel[:, 0], rv[:, 0]], axis=1)
        y = np.stack([rel[:, 1], rv[:, 1]], axis=1)
        s = _pmul(x, x) + _pmul(y, y)
        parts.append((x, y, s))
    (xa, ya, sa), (xb, yb, sb), (xc, yc, sc) = parts
    return (
        _pmul(sa, _pmul(xb, yc) - _pmul(xc, yb))
        + _pmul(sb, _pmul(xc, ya) - _pmul(xa, yc))
        + _pmul(sc, _pmul(xa, yb) - _pmul(xb, ya))
    )


def _polyval(coef: np.ndarray, t: np.ndarray) -> np.ndarray:
    out = np.zeros(np.broadcast(coef[..., 0], t).shape)
    for k in range(coef.shape[-1] - 1, -1, -1):
        out = out * t + coef[..., k]
    return out


def first_inside_exact(coef: np.ndarray, t_end: np.ndarray) -> np.ndarray:
    """First time in [0, t_end] from which each polynomial is positive; inf where it never turns positive there.

    Candidates are the real roots of each polynomial (companion-matrix eigenvalues, polished by Newton steps); the
    sign on each interval between consecutive candidates is read at its midpoint, so tangencies and spurious roots
    do not count. A polynomial positive right from 0 gives 0.

    Parameters
    ----------
    coef : (K, n) array, ascending powers
    t_end : (K,) array, s
    """
    coef = np.asarray(coef, dtype=float)
    t_end = np.broadcast_to(np.asarray(t_end, dtype=float), coef.shape[:1])
    out = np.full(coef.shape[0], np.inf)
    # On [0, T] a polynomial is at most c0 + sum of its positive higher terms at T: where that bound is negative it
    # never turns positive, and most quads are settled here without root finding.
    span = np.maximum(t_end, 0.0)[:, None] ** np.arange(1, coef.shape[1])
    bound = coef[:, 0] + (np.maximum(coef[:, 1:], 0.0) * span).sum(axis=1)
    live = np.flatnonzero(bound >= 0)
    if len(live):
        out[live] = _first_inside_roots(coef[live], t_end[live])
    return out


def _first_inside_roots(coef: np.ndarray, t_end: np.ndarray) -> np.ndarray:
    """:func:`first_inside_exact` by root finding, for polynomials the cheap bound could not settle."""
    k, n = coef.shape
    out = np.full(k, np.inf)
    span = np.maximum(t_end, 1e-12)
    # Significance of each term over the window; terms below 1e-13 of the largest are dropped.
    mag = np.abs(coef) * span[:, None] ** np.arange(n)
    top = mag.max(axis=1)
    sig = mag > 1e-13 * top[:, None]
    deg = np.where(sig.any(axis=1), n - 1 - np.argmax(sig[:, ::-1], axis=1), 0)
    roots = np.full((k, n - 1), np.nan)
    for d in range(1, n):
        rows = np.flatnonzero(deg == d)
        if len(rows) == 0:
            continue
        # Work in the scaled variable u = t / span so the companion matrix is well balanced.
        c = coef[rows, : d + 1] * span[rows, None] ** np.arange(d + 1)
        c = c / c[:, d : d + 1]
        comp = np.zeros((len(rows), d, d))
        comp[:, 0, :] = -c[:, d - 1 :: -1][:, :d]
        if d > 1:
            comp[:, np.arange(1, d), np.arange(d - 1)] = 1.0
        ev = np.linalg.eigvals(comp)
        real = np.abs(ev.imag) <= 1e-6 * (1 + np.abs(ev.real))
        r = np.where(real, ev.real, np.nan) * span[rows, None]
        roots[rows, :d] = r
    # Newton polish on the original polynomial.
    dcoef = coef[:, 1:] * np.arange(1, n)
    for _ in range(3):
        f = _polyval(coef[:, None, :], roots)
        fp = _polyval(dcoef[:, None, :], roots)
        with np.errstate(invalid="ignore", divide="ignore"):
            step = np.where(fp != 0, f / fp, 0.0)
        new = roots - step
        roots = np.where(np.isfinite(new) & (np.abs(new - roots) < 0.1 * span[:, None]), new, roots)
    inside = (roots > 0) & (roots < t_end[:, None])
    cand = np.where(inside, roots, np.nan)
    pts = np.concatenate([np.zeros((k, 1)), np.sort(cand, axis=1), t_end[:, None]], axis=1)
    pts = np.where(np.isnan(pts), t_end[:, None], pts)
    pts = np.sort(pts, axis=1)
    mids = 0.5 * (pts[:, :-1] + pts[:, 1:])
    vals = _polyval(coef[:, None, :], mids)
    nonempty = pts[:, 1:] > pts[:, :-1]
    pos = (vals > 0) & nonempty
    # A zero-length window: only the sign at 0 counts.
    at0 = _polyval(coef, np.zeros(k)) > 0
    hit = pos.any(axis=1)
    first = np.argmax(pos, axis=1)
    out[hit] = pts[hit, first[hit]]
    zero_window = ~nonempty.any(axis=1)
    out[zero_window & at0] = 0.0
    return out


def _check_finite(values: np.ndarray) -> None:
    """Refuse in-circle values that overflowed: an event cannot be predicted from them, and reading NaN as
    "outside" would silently report no event."""
    if not np.isfinite(values).all():
        raise InvalidSceneError("velocities", "the in-circle determinant overflows: positions and velocities this "
                                              "large (or far apart) cannot be predicted")


def first_inside_sampled(tri: np.ndarray, opp: np.ndarray, positions_at, t_end: np.ndarray,
                         resolution: float) -> np.ndarray:
    """First grid time ``j * resolution < t_end`` at which the opposite vertex is inside; inf where never.

    Parameters
    ----------
    tri : (K, 3) int array
        Counter-clockwise triangles (node indices).
    opp : (K,) int array
        The vertex tested against each.
    positions_at : callable(t) -> (M, 2) array
        Node positions at time t (s after the mesh's time).
    t_end : (K,) array, s
    resolution : float, s
    """
    k = len(opp)
    out = np.full(k, np.inf)
    if k == 0:
        return out
    steps = np.ceil(np.asarray(t_end) / resolution - 1e-12).astype(int)
    steps = np.maximum(steps, 0)
    for j in range(int(steps.max(initial=0))):
        live = np.flatnonzero((steps > j) & ~np.isfinite(out))
        if len(live) == 0:
            break
        p = positions_at(j * resolution)
        t = tri[live]
        det = incircle(p[t[:, 0]], p[t[:, 1]], p[t[:, 2]], p[opp[live]])
        _check_finite(det)
        inside = det > 0
        out[live[inside]] = j * resolution
    return out


def channel_quads(mesh: Mesh, triangles: np.ndarray):
    """The (channel index, opposite vertex) pairs that Algorithm 1 tests, skipping the ego's own triangle.

    Returns
    -------
    index : (Q,) int array
        Position in the channel (>= 1).
    vertex : (Q,) int array
        A vertex opposite that triangle across one of its edges.
    """
    triangles = np.asarray(triangles, dtype=np.intp)
    if len(triangles) < 2:
        return np.empty(0, dtype=np.intp), np.empty(0, dtype=np.intp)
    opp = mesh.opposite[triangles[1:]]  # (K-1, 3)
    idx = np.repeat(np.arange(1, len(triangles)), 3)
    v = opp.ravel()
    keep = v >= 0
    return idx[keep], v[keep]


def quad_event_times(mesh: Mesh, tri: np.ndarray, opp: np.ndarray, t_end: np.ndarray,
                     velocities: np.ndarray | None, mode: str = "exact", resolution: float = 0.1,
                     positions_at=None) -> np.ndarray:
    """First time in [0, t_end] at which each vertex ``opp`` enters the circumcircle of triangle ``tri``; inf if
    never.

    Parameters
    ----------
    mesh : Mesh
        Supplies the positions at time 0.
    tri : (Q, 3) int array
        Counter-clockwise triangles (node ids).
    opp : (Q,) int array
    t_end : (Q,) array, s
    velocities : (M, 2) array, m/s, or None
        Linear velocities; required for the exact mode.
    mode : {"exact", "sampled"}
    resolution : float, s
    positions_at : callable(t) -> (M, 2), optional
        Positions for the sampled mode; default linear motion with ``velocities``.
    """
    check_option("event_mode", mode, EVENT_MODES)
    if mode == "exact":
        if velocities is None:
            raise ValueError("the exact event mode needs linear velocities")
        p, v = mesh.points, np.asarray(velocities, dtype=float)
        with np.errstate(over="ignore", invalid="ignore"):
            coef = incircle_polynomial(p[tri[:, 0]], v[tri[:, 0]], p[tri[:, 1]], v[tri[:, 1]],
                                       p[tri[:, 2]], v[tri[:, 2]], p[opp], v[opp])
        _check_finite(coef)
        return first_inside_exact(coef, t_end)
    if positions_at is None:
        vel = np.asarray(velocities, dtype=float)

        def positions_at(t, _p=mesh.points, _v=vel):
            return _p + _v * t
    return first_inside_sampled(tri, opp, positions_at, t_end, resolution)


def triangle_event_time(mesh: Mesh, triangle: int, t_end: float, velocities: np.ndarray | None,
                        mode: str = "exact", resolution: float = 0.1) -> float:
    """First event time of one mesh triangle in [0, t_end] over its opposite vertices, s; inf if none."""
    opp = mesh.opposite[triangle]
    opp = opp[opp >= 0]
    if len(opp) == 0:
        return float("inf")
    tri = np.repeat(mesh.simplices[triangle][None], len(opp), axis=0)
    times = quad_event_times(mesh, tri, opp, np.full(len(opp), float(t_end)), velocities, mode, resolution)
    return float(times.min())


def predict_event(mesh: Mesh, triangles: np.ndarray, etas: np.ndarray, velocities: np.ndarray | None,
                  mode: str = "exact", resolution: float = 0.1, positions_at=None) -> Event | None:
    """The paper's Algorithm 1: the first channel triangle, in channel order, that sees an event before the ego
    arrives, and that event's time.

    Parameters
    ----------
    mesh : Mesh
        The mesh the channel lives in; its points are the positions at time 0.
    triangles : (K,) int array
        The channel, from the ego's triangle.
    etas : (K,) array, s
        Ego arrival time at each triangle's dual node.
    velocities : (M, 2) array, m/s, or None
        Node velocities under linear motion (required for the exact mode).
    mode : {"exact", "sampled"}
    resolution : float, s
        Time step of the sampled mode.
    positions_at : callable(t) -> (M, 2), optional
        Positions for the sampled mode; default linear motion with ``velocities``.

    Returns
    -------
    Event or None when no channel triangle sees an event in its window.
    """
    triangles = np.asarray(triangles, dtype=np.intp)
    idx, opp = channel_quads(mesh, triangles)
    if len(idx) == 0:
        return None
    times = quad_event_times(mesh, mesh.simplices[triangles[idx]], opp, np.asarray(etas, dtype=float)[idx],
                             velocities, mode, resolution, positions_at)
    hit = np.isfinite(times)
    if not hit.any():
        return None
    m = int(idx[hit].min())
    sel = np.flatnonzero(hit & (idx == m))
    best = sel[np.argmin(times[sel])]
    return Event(float(times[best]), m, int(triangles[m]), int(opp[best]))
