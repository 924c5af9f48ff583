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

from ._jit import jit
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


def incircle_polynomial(a, va, b, vb, c, vc, d, vd) -> np.ndarray:
    """Coefficients (K, 5), ascending powers of t, of the in-circle determinant of linearly moving points.

    ``D(t) = incircle(a + va t, b + vb t, c + vc t, d + vd t)``, positive when d is inside the circle through
    counter-clockwise a, b, c (see :func:`topochannel.predicates.incircle`).

    Parameters
    ----------
    a, b, c, d : (K, 2) arrays, m
    va, vb, vc, vd : (K, 2) arrays, m/s
    """
    args = [np.ascontiguousarray(np.asarray(v, dtype=float).reshape(-1, 2)) for v in (a, va, b, vb, c, vc, d, vd)]
    k = max(len(v) for v in args)
    return _incircle_polys(*(np.ascontiguousarray(np.broadcast_to(v, (k, 2))) for v in args))


@jit
def _incircle_poly(ax, ay, avx, avy, bx, by, bvx, bvy, cx, cy, cvx, cvy, dx, dy, dvx, dvy, out):
    # Each point relative to d is (x0 + x1 t, y0 + y1 t); its squared length is s0 + s1 t + s2 t^2.
    xa0, xa1, ya0, ya1 = ax - dx, avx - dvx, ay - dy, avy - dvy
    xb0, xb1, yb0, yb1 = bx - dx, bvx - dvx, by - dy, bvy - dvy
    xc0, xc1, yc0, yc1 = cx - dx, cvx - dvx, cy - dy, cvy - dvy
    sa0, sa1, sa2 = xa0 * xa0 + ya0 * ya0, 2 * (xa0 * xa1 + ya0 * ya1), xa1 * xa1 + ya1 * ya1
    sb0, sb1, sb2 = xb0 * xb0 + yb0 * yb0, 2 * (xb0 * xb1 + yb0 * yb1), xb1 * xb1 + yb1 * yb1
    sc0, sc1, sc2 = xc0 * xc0 + yc0 * yc0, 2 * (xc0 * xc1 + yc0 * yc1), xc1 * xc1 + yc1 * yc1
    # Cross products x_p y_q - x_q y_p as polynomials of degree 2.
    bc0, bc1, bc2 = xb0 * yc0 - xc0 * yb0, (xb0 * yc1 + xb1 * yc0) - (xc0 * yb1 + xc1 * yb0), xb1 * yc1 - xc1 * yb1
    ca0, ca1, ca2 = xc0 * ya0 - xa0 * yc0, (xc0 * ya1 + xc1 * ya0) - (xa0 * yc1 + xa1 * yc0), xc1 * ya1 - xa1 * yc1
    ab0, ab1, ab2 = xa0 * yb0 - xb0 * ya0, (xa0 * yb1 + xa1 * yb0) - (xb0 * ya1 + xb1 * ya0), xa1 * yb1 - xb1 * ya1
    out[0] = sa0 * bc0 + sb0 * ca0 + sc0 * ab0
    out[1] = (sa0 * bc1 + sa1 * bc0) + (sb0 * ca1 + sb1 * ca0) + (sc0 * ab1 + sc1 * ab0)
    out[2] = (sa0 * bc2 + sa1 * bc1 + sa2 * bc0) + (sb0 * ca2 + sb1 * ca1 + sb2 * ca0) \
        + (sc0 * ab2 + sc1 * ab1 + sc2 * ab0)
    out[3] = (sa1 * bc2 + sa2 * bc1) + (sb1 * ca2 + sb2 * ca1) + (sc1 * ab2 + sc2 * ab1)
    out[4] = sa2 * bc2 + sb2 * ca2 + sc2 * ab2


@jit
def _incircle_polys(a, va, b, vb, c, vc, d, vd):
    out = np.empty((a.shape[0], 5))
    for i in range(a.shape[0]):
        _incircle_poly(a[i, 0], a[i, 1], va[i, 0], va[i, 1], b[i, 0], b[i, 1], vb[i, 0], vb[i, 1],
                       c[i, 0], c[i, 1], vc[i, 0], vc[i, 1], d[i, 0], d[i, 1], vd[i, 0], vd[i, 1], out[i])
    return out


@jit
def _polyval(coef, t):
    out = 0.0
    for k in range(len(coef) - 1, -1, -1):
        out = out * t + coef[k]
    return out


def first_inside_exact(coef: np.ndarray, t_end: np.ndarray) -> np.ndarray:
    """First time in [0, t_end] from which each polynomial is positive; inf where it never turns positive there.

    The real roots of the polynomial's derivatives, from the highest down, cut the window into pieces on which the
    polynomial is monotone; the first piece on which it turns positive holds the answer, found by bisection to the
    last bit. Tangencies that do not turn positive do not count. A polynomial positive right from 0 gives 0.

    Parameters
    ----------
    coef : (K, n) array, ascending powers
    t_end : (K,) array, s
    """
    coef = np.ascontiguousarray(coef, dtype=float)
    t_end = np.ascontiguousarray(np.broadcast_to(np.asarray(t_end, dtype=float), coef.shape[:1]))
    return _first_inside_many(coef, t_end)


@jit
def _first_inside_many(coef, t_end):
    out = np.full(coef.shape[0], np.inf)
    for i in range(coef.shape[0]):
        out[i] = _first_inside(coef[i], t_end[i])
    return out


@jit
def _first_inside(coef, t_end):
    n = len(coef)
    if not t_end > 0:
        return 0.0 if _polyval(coef, 0.0) > 0 else np.inf  # a zero-length window: only the sign at 0 counts
    # On [0, T] a polynomial is at most c0 + sum of its positive higher terms at T: where that bound is negative it
    # never turns positive, and most quads are settled here without root finding.
    bound = coef[0]
    for j in range(1, n):
        bound += max(coef[j], 0.0) * t_end ** j
    if not bound >= 0:
        return np.inf
    # Terms below 1e-13 of the largest over the window are dropped.
    top = 0.0
    for j in range(n):
        top = max(top, abs(coef[j]) * t_end ** j)
    deg = 0
    for j in range(n):
        if abs(coef[j]) * t_end ** j > 1e-13 * top:
            deg = j
    # Derivatives of every order: row r holds the r-th derivative's coefficients.
    der = np.zeros((deg + 1, deg + 1))
    der[0, : deg + 1] = coef[: deg + 1]
    for r in range(1, deg + 1):
        for j in range(deg + 1 - r):
            der[r, j] = der[r - 1, j + 1] * (j + 1)
    # Breakpoints of monotone pieces, from the highest derivative down: the roots of derivative r split [0, T] into
    # pieces on which derivative r - 1 is monotone, so each holds at most one root of it.
    cuts = np.empty(deg + 2)
    cuts[0], cuts[1] = 0.0, t_end
    m = 2
    for r in range(deg - 1, -1, -1):
        nxt = np.empty(deg + 2)
        nxt[0] = 0.0
        k = 1
        for p in range(m - 1):
            lo, hi = cuts[p], cuts[p + 1]
            flo, fhi = _polyval(der[r], lo), _polyval(der[r], hi)
            if r == 0:
                if flo > 0 or (fhi > 0 and hi > lo):
                    # The first piece on which the polynomial is positive: from lo if it is there already.
                    return lo if flo >= 0 else _bisect(der[r], lo, hi, flo)
                continue
            if (flo < 0 < fhi) or (fhi < 0 < flo):
                nxt[k] = _bisect(der[r], lo, hi, flo)
                k += 1
        nxt[k] = t_end
        cuts, m = nxt, k + 1
    return np.inf


@jit
def _bisect(coef, lo, hi, flo):
    """The root of a polynomial monotone on [lo, hi] with a sign change there, to the last bit."""
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        f = _polyval(coef, mid)
        if (f > 0) == (flo > 0) and f != 0:
            lo, flo = mid, f
        else:
            hi = mid
    return hi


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
    check_option("event_mode", mode, EVENT_MODES)
    if mode == "exact" and positions_at is None:
        if velocities is None:
            raise ValueError("the exact event mode needs linear velocities")
        if len(triangles) < 2:
            return None
        tri = mesh.simplices[triangles]
        opp = mesh.opposite[triangles]
        v = np.ascontiguousarray(velocities, dtype=float)
        with np.errstate(over="ignore", invalid="ignore"):
            m, slot, t, finite = _first_channel_event(mesh.points, v, tri, opp, np.asarray(etas, dtype=float))
        if not finite:
            _check_finite(np.array([np.nan]))
        if m < 0:
            return None
        return Event(float(t), int(m), int(triangles[m]), int(opp[m, slot]))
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


@jit
def _first_channel_event(p, v, tri, opp, etas):
    """Algorithm 1 in the exact mode, compiled: channel triangles in order, stopping at the first with an event.

    Returns (m, slot of the opposite vertex, time, whether every polynomial was finite); m = -1 for no event.
    """
    coef = np.empty(5)
    for m in range(1, tri.shape[0]):
        a, b, c = tri[m, 0], tri[m, 1], tri[m, 2]
        best, slot = np.inf, -1
        for i in range(3):
            d = opp[m, i]
            if d < 0:
                continue
            _incircle_poly(p[a, 0], p[a, 1], v[a, 0], v[a, 1], p[b, 0], p[b, 1], v[b, 0], v[b, 1],
                           p[c, 0], p[c, 1], v[c, 0], v[c, 1], p[d, 0], p[d, 1], v[d, 0], v[d, 1], coef)
            for j in range(5):
                if not np.isfinite(coef[j]):
                    return -1, -1, np.inf, False
            t = _first_inside(coef, etas[m])
            if t < best:
                best, slot = t, i
        if slot >= 0:
            return m, slot, best, True
    return -1, -1, np.inf, True
