"""Topological event prediction: when a channel triangle stops being Delaunay (the paper's Algorithm 1).

For each channel triangle after the ego's own, and each vertex opposite it across one of its edges, the event time
is the first time in the triangle's window ``[0, eta]`` at which that vertex lies inside the circumcircle of the
triangle's moving vertices. Three modes:

- ``sampled``: the in-circle test at times ``0, h, 2h, ... < eta`` (Algorithm 1 at resolution ``h``);
- ``exact``: under linear motion the in-circle determinant is a polynomial of degree at most 4 in time; the event
  is its first root after which it is positive;
- ``all-nodes``: ``exact`` over every node, not only the opposite vertices. A triangle of a Delaunay mesh stays in
  it exactly as long as no node enters its circle, so this is the first time the triangle stops being Delaunay,
  whichever node comes in: one that lay beyond its neighbours at the mesh's time (a car crossing the channel from
  afar) included, which Algorithm 1 cannot see. Nodes that cannot come within twice a bound of the moving
  circle's radius of the triangle over its window are passed by without a polynomial (most of them without a
  look: the nodes are kept in grids of cells by position).

A mesh is exactly Delaunay at its time, so a vertex opposite one of its triangles is never inside that triangle's
circle at time 0. The float constant term of a nearly co-circular quad's polynomial can still come out above 0 (the
road's rows of still boundary nodes make such quads: 1.9e-14 where the exact value is -1.9e-14), which would be an
event at time 0 that never happens; for the mesh's own quads that term is taken as at most 0 (:func:`_at_most_zero`).

Times here are relative to the mesh's time.
"""

from __future__ import annotations

import operator
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ._jit import jit
from .certificates import (
    _first_inside,
    _first_inside_of,
    _first_inside_rows,
    _incircle_poly,
    _incircle_polynomials,
    first_inside_exact,
    incircle_polynomial,
    workspace,
)
from .config import EVENT_MODES, MAX_EVENT_SAMPLES
from .errors import InvalidConfigError, InvalidSceneError, check_option
from .mesh import Mesh, _real, _short
from .predicates import incircle
from .region import _cell, cell_order
from .scene import read_ids

QUAD_MODES = ("exact", "sampled")  # the modes of given (triangle, vertex) quads
_EPS = float(np.finfo(float).eps)  # a unit in the last place of 1.0, for the all-nodes mode's rounding bounds

__all__ = ["Event", "QUAD_MODES", "incircle_polynomial", "first_inside_exact", "first_inside_sampled",
           "predict_event", "channel_quads", "quad_event_times", "triangle_event_time"]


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


def _check_finite(values: np.ndarray) -> None:
    """Refuse in-circle values that overflowed: an event cannot be predicted from them, and reading NaN as
    "outside" would silently report no event."""
    if not np.isfinite(values).all():
        raise InvalidSceneError("velocities", "the in-circle determinant overflows: positions and velocities this "
                                              "large (or far apart) cannot be predicted")


def _ids(value, name: str, n: int, what: str, shape: tuple | None = None) -> np.ndarray:
    """``value`` as an intp array of ids in [0, n) (of ``shape``, where given, None in it for any length; else
    1-D), else :class:`InvalidConfigError` naming ``name`` (``what`` names the ids: "mesh triangles", "mesh nodes"):
    :func:`topochannel.scene.read_ids`."""
    return read_ids(value, n, InvalidConfigError, name, what, shape)


def _seconds(value, name: str) -> float:
    """``value`` as a float (NaN and inf kept; :func:`topochannel.mesh._real`), else :class:`InvalidConfigError`
    naming ``name``: a string, a bool or an integer past a float's range is not a time."""
    t = _real(value)
    if t is None:
        raise InvalidConfigError(f"{name} must be a number of s, got {_short(value)}")
    return t


def _quads(tri, opp, t_end, n: int, what: str) -> tuple[np.ndarray, np.ndarray]:
    """``tri`` (Q, 3) and ``opp`` (Q,) as intp ids in [0, n), with ``t_end`` of shape (Q,); else
    :class:`InvalidConfigError` naming which."""
    tri = _ids(tri, "tri", n, what, (None, 3))
    opp = _ids(opp, "opp", n, what)
    if len(tri) != len(opp) or np.shape(t_end) != opp.shape:
        raise InvalidConfigError(f"tri (Q, 3), opp (Q,) and t_end (Q,) must be of one length Q, one quad a row; got "
                                 f"shapes {tri.shape}, {opp.shape} and {np.shape(t_end)}")
    return tri, opp


def first_inside_sampled(tri: np.ndarray, opp: np.ndarray, positions_at: Callable[[float], np.ndarray],
                         t_end: np.ndarray, resolution: float) -> np.ndarray:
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
        Window ends; one that is not > 0 (NaN included) holds no grid time.
    resolution : float, s
        The grid step, > 0.

    Returns
    -------
    (K,) float64 ndarray, s
        The first grid time ``j * resolution`` at which the in-circle sign is positive; inf where there is none.

    Raises
    ------
    InvalidConfigError
        Where ``resolution`` is not > 0 (or NaN), or a window holds more than
        :data:`topochannel.config.MAX_EVENT_SAMPLES` grid times; where ``tri`` is not (K, 3) and ``opp`` and
        ``t_end`` not (K,), their ids are not integers >= 0, or ``positions_at`` gives an array that is not
        (M, 2) with a row for each of those ids.
    InvalidSceneError
        Where the positions at a grid time are too large or far apart for the in-circle determinant (it would
        overflow), or not finite.
    """
    big = np.iinfo(np.intp).max
    tri, opp = _quads(tri, opp, t_end, big, "nodes")
    k = len(opp)
    out = np.full(k, np.inf)
    if k == 0:
        return out
    need = max(int(tri.max()), int(opp.max())) + 1  # rows positions_at must give
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        grid = np.ceil(np.asarray(t_end, dtype=float) / resolution - 1e-12)
    grid = np.where(grid > 0, grid, 0.0)  # NaN too: a window that is not there has no grid time
    if not (resolution > 0) or grid.max(initial=0.0) > MAX_EVENT_SAMPLES:
        raise InvalidConfigError(f"the sampled event mode at resolution {resolution!r} s would test more than "
                                 f"{MAX_EVENT_SAMPLES} times in a window of up to {np.max(t_end)!r} s")
    steps = grid.astype(int)
    for j in range(int(steps.max(initial=0))):
        live = np.flatnonzero((steps > j) & ~np.isfinite(out))
        if len(live) == 0:
            break
        p = positions_at(j * resolution)
        if np.ndim(p) != 2 or np.shape(p)[1] != 2 or len(p) < need:
            raise InvalidConfigError(f"positions_at({j * resolution!r}) must give an (M, 2) array of at least "
                                     f"{need} rows (the ids of tri and opp), got shape {np.shape(p)}")
        t = tri[live]
        a, b, c, d = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]], p[opp[live]]
        with np.errstate(over="ignore", invalid="ignore"):  # an overflow is refused by name just below
            span = np.abs(np.concatenate([a - d, b - d, c - d])).max(initial=0.0)
            _check_finite(np.array([(span * span) * (span * span)]))  # the determinant's scale, m^4
        det = incircle(a, b, c, d)
        inside = det > 0
        out[live[inside]] = j * resolution
    return out


def channel_quads(mesh: Mesh, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The (channel index, opposite vertex) pairs that Algorithm 1 tests, skipping the ego's own triangle.

    Parameters
    ----------
    mesh : Mesh
        The mesh the channel lives in.
    triangles : (K,) int array
        The channel (mesh triangle ids), from the ego's triangle.

    Returns
    -------
    index : (Q,) intp array
        Position in the channel (>= 1), in channel order, up to three pairs per triangle.
    vertex : (Q,) intp array
        A vertex opposite that triangle across one of its edges (hull edges, which have none, are left out).
        Both are empty for a channel of fewer than two triangles.

    Raises
    ------
    InvalidConfigError
        Where ``triangles`` is not a 1-D array of integer ids of the mesh's triangles (in [0, T)).
    """
    triangles = _ids(triangles, "triangles", mesh.n_triangles, "mesh triangles")
    return _channel_quads(mesh, triangles)


def _channel_quads(mesh: Mesh, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`channel_quads` of checked ``triangles`` (intp ids of mesh triangles)."""
    if len(triangles) < 2:
        return np.empty(0, dtype=np.intp), np.empty(0, dtype=np.intp)
    opp = mesh.opposite_of(triangles[1:])  # (K-1, 3)
    idx = np.repeat(np.arange(1, len(triangles)), 3)
    v = opp.ravel()
    keep = v >= 0
    return idx[keep], v[keep]


def _check_motion(mode: str, velocities, positions_at) -> None:
    """Raise :class:`InvalidConfigError` where ``mode`` lacks the motion it reads: linear velocities for the exact
    and all-nodes modes (the all-nodes mode refusing ``positions_at``), either for the sampled mode."""
    if mode == "all-nodes" and (velocities is None or positions_at is not None):
        raise InvalidConfigError("the all-nodes event mode needs linear velocities, not positions_at")
    if mode == "exact" and velocities is None:
        raise InvalidConfigError("the exact event mode needs linear velocities")
    if mode == "sampled" and velocities is None and positions_at is None:
        raise InvalidConfigError("the sampled event mode needs linear velocities or positions_at")


def quad_event_times(mesh: Mesh, tri: np.ndarray, opp: np.ndarray, t_end: np.ndarray,
                     velocities: np.ndarray | None, mode: str = "exact", resolution: float = 0.1,
                     positions_at: Callable[[float], np.ndarray] | None = None, mesh_quads: bool = False) -> np.ndarray:
    """First time in [0, t_end] at which each vertex ``opp`` enters the circumcircle of triangle ``tri``; inf if
    never.

    Parameters
    ----------
    mesh : Mesh
        Supplies the positions at time 0.
    tri : (Q, 3) int array
        Counter-clockwise triangles (node ids).
    opp : (Q,) int array
        The node tested against each triangle.
    t_end : (Q,) array, s
    velocities : (M, 2) array, m/s, or None
        Linear velocities; required for the exact mode, and for the sampled mode without ``positions_at``.
    mode : {"exact", "sampled"}
        The quads are given, so the ``"all-nodes"`` mode of :func:`predict_event` (which chooses them) is not one.
    resolution : float, s
        Time step of the sampled mode (not read by the exact mode).
    positions_at : callable(t) -> (M, 2), optional
        Positions (m) at ``t`` s for the sampled mode; default linear motion with ``velocities``. Not read by the
        exact mode.
    mesh_quads : bool
        Whether each ``opp`` is opposite its triangle across an edge of ``mesh`` (and ``tri`` are mesh triangles):
        the quads are then Delaunay at time 0, and in the exact mode a constant term rounded above 0 is taken as 0.

    Returns
    -------
    (Q,) float64 ndarray, s
        The exact mode's first root after which the determinant is positive (:func:`first_inside_exact`), or the
        sampled mode's first grid time (:func:`first_inside_sampled`); inf where none.

    Raises
    ------
    InvalidConfigError
        For a mode that is not one of these, the exact mode without velocities, or the sampled mode with neither
        velocities nor ``positions_at``; for ``tri`` not (Q, 3), ``opp`` or ``t_end`` not (Q,), ids that are not
        integers of the mesh's nodes (in [0, M)), or velocities not one per mesh node; in the sampled mode, as
        :func:`first_inside_sampled` (a resolution not > 0, too many grid times, positions of another shape).
    InvalidSceneError
        Where the in-circle polynomials (or, in the sampled mode, the determinants) overflow.
    """
    check_option("event_mode", mode, QUAD_MODES)
    tri, opp = _quads(tri, opp, t_end, len(mesh.points), "mesh nodes")
    if velocities is not None and np.shape(velocities) != mesh.points.shape:
        raise InvalidConfigError(f"velocities must be one per mesh node, shape {mesh.points.shape}; got "
                                 f"{np.shape(velocities)}")
    _check_motion(mode, velocities, positions_at)
    return _quad_times(mesh, tri, opp, t_end, velocities, mode, resolution, positions_at, mesh_quads)


def _quad_times(mesh: Mesh, tri: np.ndarray, opp: np.ndarray, t_end: np.ndarray, velocities: np.ndarray | None,
                mode: str, resolution: float, positions_at: Callable[[float], np.ndarray] | None,
                mesh_quads: bool) -> np.ndarray:
    """:func:`quad_event_times` of checked arguments (the mode one of :data:`QUAD_MODES` with the motion it
    reads, the ids the mesh's, the shapes as it says)."""
    if mode == "exact":
        p, v = mesh.points, np.asarray(velocities, dtype=float)
        with np.errstate(over="ignore", invalid="ignore"):
            coef = _incircle_polynomials(p[tri[:, 0]], v[tri[:, 0]], p[tri[:, 1]], v[tri[:, 1]],
                                         p[tri[:, 2]], v[tri[:, 2]], p[opp], v[opp])
        _check_finite(coef)
        if mesh_quads:
            coef[:, 0] = np.minimum(coef[:, 0], 0.0)
        return _first_inside_rows(coef, t_end)
    if positions_at is None:
        vel = np.asarray(velocities, dtype=float)

        def positions_at(t, _p=mesh.points, _v=vel):
            return _p + _v * t
    return first_inside_sampled(tri, opp, positions_at, t_end, resolution)


def triangle_event_time(mesh: Mesh, triangle: int, t_end: float, velocities: np.ndarray | None,
                        mode: str = "exact", resolution: float = 0.1) -> float:
    """First event time of one mesh triangle in [0, t_end] over its opposite vertices (over every node in the
    ``"all-nodes"`` mode), s; inf if none.

    Parameters
    ----------
    mesh : Mesh
        Its points are the positions at time 0.
    triangle : int
        A triangle of ``mesh``.
    t_end : float, s
        The window's end.
    velocities : (M, 2) array, m/s, or None
        Node velocities under linear motion (required for the exact and all-nodes modes, and for the sampled mode,
        which moves the nodes by them).
    mode : {"exact", "sampled", "all-nodes"}
    resolution : float, s
        Time step of the sampled mode.

    Returns
    -------
    float, s
        inf where no event comes in the window; outside the all-nodes mode also for a triangle with no opposite
        vertex (every edge on the hull), at once, without a look at ``velocities``.

    Raises
    ------
    InvalidConfigError
        For a mode that is none of the three, a ``triangle`` that is not an integer id of a mesh triangle (in
        [0, T)), a ``t_end`` that is not a number, the exact or all-nodes mode without velocities, velocities not
        one per mesh node, or in the sampled mode as :func:`quad_event_times`.
    InvalidSceneError
        Where the in-circle polynomials or determinants overflow.
    """
    check_option("event_mode", mode, EVENT_MODES)
    n = mesh.n_triangles
    try:
        tid = -1 if isinstance(triangle, (bool, np.bool_)) else operator.index(triangle)
    except TypeError:
        tid = -1
    if not 0 <= tid < n:
        raise InvalidConfigError(f"triangle must be an integer id of the mesh's {n} triangles, in [0, {n}), got "
                                 f"{triangle!r}")
    triangle = tid
    t_end = _seconds(t_end, "t_end")
    if mode == "all-nodes":
        ev = predict_event(mesh, np.array([triangle, triangle]), np.array([0.0, t_end]), velocities, mode)
        return float("inf") if ev is None else ev.time
    opp = mesh.opposite_of([triangle])[0]
    opp = opp[opp >= 0]
    if len(opp) == 0:
        return float("inf")
    if velocities is not None and np.shape(velocities) != mesh.points.shape:
        raise InvalidConfigError(f"velocities must be one per mesh node, shape {mesh.points.shape}; got "
                                 f"{np.shape(velocities)}")
    _check_motion(mode, velocities, None)
    tri = np.repeat(mesh.simplices[triangle][None], len(opp), axis=0)
    times = _quad_times(mesh, tri, opp, np.full(len(opp), t_end), velocities, mode, resolution, None, True)
    return float(times.min())


def predict_event(mesh: Mesh, triangles: np.ndarray, etas: np.ndarray, velocities: np.ndarray | None,
                  mode: str = "exact", resolution: float = 0.1,
                  positions_at: Callable[[float], np.ndarray] | None = None) -> Event | None:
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
        Node velocities under linear motion (required for the exact and all-nodes modes, and for the sampled mode
        without ``positions_at``, where None is refused as :func:`quad_event_times` refuses it).
    mode : {"exact", "sampled", "all-nodes"}
        ``"all-nodes"`` tests every node against each channel triangle's circle, not only the vertices opposite
        it: its event is the first time the triangle stops being Delaunay (exact roots, as ``"exact"``).
    resolution : float, s
        Time step of the sampled mode.
    positions_at : callable(t) -> (M, 2), optional
        Positions (m) at ``t`` s for the sampled mode; default linear motion with ``velocities``. The exact mode
        does not read it (its events come from ``velocities``); the all-nodes mode refuses it.

    Returns
    -------
    Event or None when no channel triangle sees an event in its window (always None for a channel of fewer than
    two triangles: the ego's own is not tested).

    Raises
    ------
    InvalidConfigError
        For a mode that is not one of :data:`topochannel.config.EVENT_MODES`, the exact or all-nodes mode without
        velocities, the sampled mode with neither velocities nor ``positions_at``, the all-nodes mode with
        ``positions_at``, ``triangles`` that are not a 1-D array of integer ids of the mesh's triangles (in
        [0, T)), arrays whose shapes do not go with the channel and the mesh, or, in the sampled mode, a
        resolution not > 0, a window of more than :data:`topochannel.config.MAX_EVENT_SAMPLES` grid times or
        ``positions_at`` giving positions of another shape.
    InvalidSceneError
        Where the in-circle polynomials (or, in the sampled mode, the determinants) overflow.
    """
    check_option("event_mode", mode, EVENT_MODES)
    # The compiled loops index these by triangle, node and channel position: an id out of range, or a short array,
    # would be read past its end.
    triangles = _ids(triangles, "triangles", mesh.n_triangles, "mesh triangles")
    if np.shape(etas) != triangles.shape:
        raise InvalidConfigError(f"etas must hold one time per channel triangle, shape {triangles.shape}; got "
                                 f"{np.shape(etas)}")
    if velocities is not None and np.shape(velocities) != mesh.points.shape:
        raise InvalidConfigError(f"velocities must be one per mesh node, shape {mesh.points.shape}; got "
                                 f"{np.shape(velocities)}")
    _check_motion(mode, velocities, positions_at)
    return _predict_event(mesh, triangles, etas, velocities, mode, resolution, positions_at)


def _predict_event(mesh: Mesh, triangles: np.ndarray, etas: np.ndarray, velocities: np.ndarray | None,
                   mode: str = "exact", resolution: float = 0.1,
                   positions_at: Callable[[float], np.ndarray] | None = None) -> Event | None:
    """:func:`predict_event` of checked arguments: the planner's own channel (intp ids of ``mesh``), its arrival
    times and the mesh's velocities, whose checks cost a plan of eight segments some tens of microseconds."""
    if mode == "all-nodes":
        if len(triangles) < 2:
            return None
        m, node, t, finite = _first_channel_departure(mesh.points, np.ascontiguousarray(velocities, dtype=float),
                                                      mesh.simplices[triangles], np.asarray(etas, dtype=float))
        if not finite:
            _check_finite(np.array([np.nan]))
        return None if m < 0 else Event(float(t), int(m), int(triangles[m]), int(node))
    if mode == "exact" and positions_at is None:
        if len(triangles) < 2:
            return None
        tri = mesh.simplices[triangles]
        opp = mesh._opposite_of(triangles)
        v = np.ascontiguousarray(velocities, dtype=float)
        m, slot, t, finite = _first_channel_event(mesh.points, v, tri, opp, np.asarray(etas, dtype=float))
        if not finite:
            _check_finite(np.array([np.nan]))
        if m < 0:
            return None
        return Event(float(t), int(m), int(triangles[m]), int(opp[m, slot]))
    idx, opp = _channel_quads(mesh, triangles)
    if len(idx) == 0:
        return None
    times = _quad_times(mesh, mesh.simplices[triangles[idx]], opp, np.asarray(etas, dtype=float)[idx], velocities,
                        mode, resolution, positions_at, True)
    hit = np.isfinite(times)
    if not hit.any():
        return None
    m = int(idx[hit].min())
    sel = np.flatnonzero(hit & (idx == m))
    best = sel[np.argmin(times[sel])]
    return Event(float(times[best]), m, int(triangles[m]), int(opp[best]))


@jit
def _at_most_zero(c0):
    """A mesh quad's constant term (its in-circle value at the mesh's time): at most 0, the mesh being exactly
    Delaunay then; a float value above 0 is rounding (see the module's notes)."""
    return min(c0, 0.0)


@jit
def _first_channel_event(p, v, tri, opp, etas):
    """Algorithm 1 in the exact mode, compiled: channel triangles in order, stopping at the first with an event.

    Returns (m, slot of the opposite vertex, time, whether every polynomial was finite); m = -1 for no event.
    """
    coef = np.empty(5)
    ws = workspace()
    for m in range(1, tri.shape[0]):
        a, b, c = tri[m, 0], tri[m, 1], tri[m, 2]
        best, slot = np.inf, -1
        for i in range(3):
            d = opp[m, i]
            if d < 0:
                continue
            coef[0], coef[1], coef[2], coef[3], coef[4] = _incircle_poly(
                p[a, 0], p[a, 1], v[a, 0], v[a, 1], p[b, 0], p[b, 1], v[b, 0], v[b, 1],
                p[c, 0], p[c, 1], v[c, 0], v[c, 1], p[d, 0], p[d, 1], v[d, 0], v[d, 1])
            for j in range(5):
                if not np.isfinite(coef[j]):
                    return -1, -1, np.inf, False
            coef[0] = _at_most_zero(coef[0])
            t = _first_inside(coef, etas[m], ws)
            if t < best:
                best, slot = t, i
        if slot >= 0:
            return m, slot, best, True
    return -1, -1, np.inf, True


@jit
def _circle_reach(ax, ay, avx, avy, bx, by, bvx, bvy, cx, cy, cvx, cvy, t_end):
    """Twice an upper bound of the circumradius of the moving triangle abc (counter-clockwise at 0) over [0,
    t_end], m: the product of its sides' longest lengths over its least doubled area (sides are linear in time, so
    each is longest at an end; the doubled area is a quadratic, its least value lowered by a bound of its
    rounding); inf where the area may reach 0."""
    uxa, uya, uxv, uyv = bx - ax, by - ay, bvx - avx, bvy - avy  # b - a
    wxa, wya, wxv, wyv = cx - ax, cy - ay, cvx - avx, cvy - avy  # c - a
    q0 = uxa * wya - uya * wxa
    q1 = (uxa * wyv + uxv * wya) - (uya * wxv + uyv * wxa)
    q2 = uxv * wyv - uyv * wxv
    low = min(q0, q0 + q1 * t_end + q2 * t_end * t_end)
    if q2 > 0:
        s = -q1 / (2.0 * q2)
        if 0.0 < s < t_end:
            low = min(low, q0 + q1 * s + q2 * s * s)
    # The differences, products and sums each round by at most one unit in the last place of their size: 16 of
    # the terms' sizes covers them all (a sliver's doubled area cancels to far below its terms).
    low -= 16.0 * _EPS * ((abs(uxa * wya) + abs(uya * wxa))
                          + (abs(uxa * wyv) + abs(uxv * wya) + abs(uya * wxv) + abs(uyv * wxa)) * t_end
                          + (abs(uxv * wyv) + abs(uyv * wxv)) * t_end * t_end)
    if not low > 0:
        return np.inf
    ab = max(np.hypot(uxa, uya), np.hypot(uxa + uxv * t_end, uya + uyv * t_end))
    ac = max(np.hypot(wxa, wya), np.hypot(wxa + wxv * t_end, wya + wyv * t_end))
    bc = max(np.hypot(cx - bx, cy - by), np.hypot(cx - bx + (cvx - bvx) * t_end, cy - by + (cvy - bvy) * t_end))
    return ab * ac * bc / low * (1.0 + 1e-9)  # R = ab ac bc / (2 doubled area); twice it, with room for rounding


@jit
def _closest_approach(x0, y0, vx, vy, t_end):
    """The least length of ``(x0 + vx t, y0 + vy t)`` over [0, t_end], m."""
    vv = vx * vx + vy * vy
    t = 0.0 if vv == 0 else min(max(-(x0 * vx + y0 * vy) / vv, 0.0), t_end)
    return np.hypot(x0 + vx * t, y0 + vy * t)


@jit
def _entry_time(p, v, a, b, c, d, t_end, reach, coef, ws):
    """When node ``d`` first comes into the circle of the moving triangle ``abc`` in [0, t_end], s: inf if never or
    if it stays farther than ``reach`` from ``a`` (:func:`_circle_reach`), NaN if its polynomial is not finite."""
    ax, ay, avx, avy = p[a, 0], p[a, 1], v[a, 0], v[a, 1]
    dx, dy, dvx, dvy = p[d, 0], p[d, 1], v[d, 0], v[d, 1]
    x0, y0, vx, vy = dx - ax, dy - ay, dvx - avx, dvy - avy
    # The closest approach is rounded by at most a few units in the last place of the offsets' sizes.
    slack = 8.0 * _EPS * (abs(x0) + abs(y0) + (abs(vx) + abs(vy)) * t_end)
    if _closest_approach(x0, y0, vx, vy, t_end) > reach + slack:
        return np.inf
    c0, c1, c2, c3, c4 = _incircle_poly(ax, ay, avx, avy, p[b, 0], p[b, 1], v[b, 0], v[b, 1],
                                        p[c, 0], p[c, 1], v[c, 0], v[c, 1], dx, dy, dvx, dvy)
    if not (np.isfinite(c0) and np.isfinite(c1) and np.isfinite(c2) and np.isfinite(c3) and np.isfinite(c4)):
        return np.nan
    return _first_inside_of(_at_most_zero(c0), c1, c2, c3, c4, t_end, coef, ws)


@jit
def _grid_axis(lo, hi, n):
    """Cells along one axis of a grid: (count, width), m; one cell of width 1 m where the nodes' span is 0 or
    overflows."""
    width = (hi - lo) / n
    if not (np.isfinite(width) and width > 0):
        return 1, 1.0
    return n, width


@jit
def _cells_along(f, most):
    """``f`` cells rounded down, within [1, most] (most for inf, 1 for NaN)."""
    if not f >= 1.0:
        return 1
    return int(min(f, float(most)))


@jit
def _node_grids(p, v):
    """The still nodes and the moving ones each in a grid of equal cells by position at time 0, about two nodes a
    cell, in one array: ``(runs, ids, x0, y0, wx, wy, nx, first)``, where group g's (0 still, 1 moving) cell (i, j)
    holds ``ids[runs[first[g] + j nx[g] + i]:runs[first[g] + j nx[g] + i + 1]]``, its grid's lower-left corner is
    (x0[g], y0[g]) m and its cells wx[g] by wy[g] m."""
    n = p.shape[0]
    group = np.empty(n, dtype=np.int64)
    lo = np.full((2, 2), np.inf)
    hi = np.full((2, 2), -np.inf)
    count = np.zeros(2, dtype=np.int64)
    for d in range(n):
        g = 1 if (v[d, 0] != 0 or v[d, 1] != 0) else 0
        group[d] = g
        count[g] += 1
        for k in range(2):
            lo[g, k] = min(lo[g, k], p[d, k])
            hi[g, k] = max(hi[g, k], p[d, k])
    x0, y0 = lo[:, 0].copy(), lo[:, 1].copy()
    wx, wy = np.ones(2), np.ones(2)
    nx, ny = np.ones(2, dtype=np.int64), np.ones(2, dtype=np.int64)
    first = np.zeros(3, dtype=np.int64)
    for g in range(2):
        cells = max(1, count[g] // 2)
        sx, sy = hi[g, 0] - lo[g, 0], hi[g, 1] - lo[g, 1]
        # Square cells where both spans are usable; a row or a column of cells where one is not.
        side = np.sqrt(sx / cells * sy) if sx > 0 and sy > 0 and np.isfinite(sx) and np.isfinite(sy) else 0.0
        if side > 0:
            cx, cy = _cells_along(sx / side, cells), _cells_along(sy / side, cells)
        else:  # a span of 0, or so small or large that their product leaves the floats: cells along one axis
            cx, cy = (cells, 1) if sx >= sy or not sy > 0 else (1, cells)
        nx[g], wx[g] = _grid_axis(lo[g, 0], hi[g, 0], cx)
        ny[g], wy[g] = _grid_axis(lo[g, 1], hi[g, 1], cy)
        first[g + 1] = first[g] + nx[g] * ny[g]
    cell = np.empty(n, dtype=np.int64)
    for d in range(n):
        g = group[d]
        i = _cell((p[d, 0] - x0[g]) / wx[g], nx[g], False)
        j = _cell((p[d, 1] - y0[g]) / wy[g], ny[g], False)
        cell[d] = first[g] + j * nx[g] + i
    runs, ids = cell_order(cell, first[2])
    return runs, ids, x0, y0, wx, wy, nx, first


@jit
def _first_channel_departure(p, v, tri, etas):
    """The all-nodes event mode, compiled: channel triangles in order (the ego's own skipped), each against every
    node, stopping at the first triangle that some node enters before the ego arrives: the first time the
    triangle stops being Delaunay, whichever node it is (the lowest id of those entering first).

    A node that stays farther from the triangle's first vertex than twice the bound of :func:`_circle_reach` over
    the window cannot enter the circle and is passed by. The still nodes and the moving ones are put in grids by
    their position at time 0 (:func:`_node_grids`), and only the cells within that reach of the vertex's path over
    the window (for the moving ones, also within the fastest one's speed along each axis times the window) are
    looked at. Returns (m, node, time, whether every polynomial was finite); m = -1 for no event.
    """
    coef = np.empty(5)
    ws = workspace()
    speed_x, speed_y = 0.0, 0.0
    for d in range(p.shape[0]):
        speed_x, speed_y = max(speed_x, abs(v[d, 0])), max(speed_y, abs(v[d, 1]))
    runs, ids, gx0, gy0, wx, wy, nx, first = _node_grids(p, v)
    for m in range(1, tri.shape[0]):
        t_end = etas[m]
        if not t_end >= 0:
            continue
        a, b, c = tri[m, 0], tri[m, 1], tri[m, 2]
        reach = _circle_reach(p[a, 0], p[a, 1], v[a, 0], v[a, 1], p[b, 0], p[b, 1], v[b, 0], v[b, 1],
                              p[c, 0], p[c, 1], v[c, 0], v[c, 1], t_end)
        x0, x1 = p[a, 0], p[a, 0] + v[a, 0] * t_end
        y0, y1 = p[a, 1], p[a, 1] + v[a, 1] * t_end
        # The rounding of these bounds, and of the nodes' positions.
        pad_x = 8.0 * _EPS * (abs(x0) + abs(x1) + reach + speed_x * t_end)
        pad_y = 8.0 * _EPS * (abs(y0) + abs(y1) + reach + speed_y * t_end)
        best, node = np.inf, -1
        for g in range(2):
            slack_x, slack_y = (0.0, 0.0) if g == 0 else (speed_x * t_end, speed_y * t_end)
            ny = (first[g + 1] - first[g]) // nx[g]
            # The cells a node with a coordinate within these bounds can be in (all of them for a NaN bound).
            i0 = _cell((min(x0, x1) - reach - slack_x - pad_x - gx0[g]) / wx[g], nx[g], False)
            i1 = _cell((max(x0, x1) + reach + slack_x + pad_x - gx0[g]) / wx[g], nx[g], True) + 1
            j0 = _cell((min(y0, y1) - reach - slack_y - pad_y - gy0[g]) / wy[g], ny, False)
            j1 = _cell((max(y0, y1) + reach + slack_y + pad_y - gy0[g]) / wy[g], ny, True) + 1
            for j in range(j0, j1):
                row = first[g] + j * nx[g]
                for k in range(runs[row + i0], runs[row + i1]):
                    d = ids[k]
                    if d == a or d == b or d == c:
                        continue
                    t = _entry_time(p, v, a, b, c, d, t_end, reach, coef, ws)
                    if np.isnan(t):
                        return -1, -1, np.inf, False
                    if t < best or (t == best and d < node):
                        best, node = t, d
        if node >= 0:
            return m, node, best, True
    return -1, -1, np.inf, True
