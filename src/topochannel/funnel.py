"""Funnel: string pulling through a channel's portals (the "simple stupid funnel" form of Hershberger and
Snoeyink's algorithm), with each portal end pulled inwards by its node's radius plus the ego's radius plus padding.

The channel (the corridor) and the string pulling are separate stages, as in Recast/Detour: this module sees only
portal end points and clearances.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ._jit import jit
from .errors import QueryError, TopochannelError
from .geometry import _orient
from .predicates import UNDECIDED, ccw_sure, orient2d, orient_exact, orient_sign
from .scene import read_floats

__all__ = ["FunnelResult", "shrink_portals", "string_pull", "funnel_path"]


@dataclass(frozen=True)
class FunnelResult:
    """Result of :func:`funnel_path`.

    Attributes
    ----------
    ok : bool
    path : (P, 2) ndarray or None, m
    narrow : int
        Index of the first portal too narrow for the ego, -1 when none.
    """

    ok: bool
    path: np.ndarray | None
    narrow: int = -1


def shrink_portals(left: np.ndarray, right: np.ndarray, clear_left: np.ndarray,
                   clear_right: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pull each portal's ends towards each other by their clearances.

    Parameters
    ----------
    left, right : (P, 2) array, m
        Portal ends, left and right as seen moving through the channel.
    clear_left, clear_right : (P,) array, m
        One per portal; a scalar is taken for every portal.

    Returns
    -------
    left, right : (P, 2) ndarray, m
        New arrays. Where the slack is negative the shrunk ends have passed each other; a portal of length 0
        keeps its ends.
    slack : (P,) ndarray, m
        Portal length minus both clearances; negative where the portal is too narrow.

    Raises
    ------
    QueryError
        For portal ends that are not two (P, 2) arrays of one shape, clearances that are not one per portal or are
        negative, values that are not finite (each gave NaN ends), or values that cannot be read as real numbers.
    """
    left, right, cl, cr = _portal_arrays(left, right, clear_left, clear_right)
    if not all(np.isfinite(a).all() for a in (left, right, cl, cr)):
        raise QueryError("the portal ends and clearances must be finite (m)")
    _check_clearances(cl, cr)
    sl, sr, slack = np.empty_like(left), np.empty_like(right), np.empty(len(left))
    _shrink_all(left, right, cl, cr, sl, sr, slack)
    return sl, sr, slack


_FLOAT = np.dtype(np.float64)


def _floats(value, name: str) -> np.ndarray:
    """``value`` as a contiguous float array, or :class:`QueryError` naming ``name`` where it holds no real
    numbers. A contiguous float64 array (the planner's) is taken as it is."""
    if type(value) is np.ndarray and value.dtype is _FLOAT and value.flags.c_contiguous:
        return value
    return read_floats(value, lambda what: QueryError(f"{name} {what}"))


def _point(value, name: str) -> np.ndarray:
    """``value`` as a (2,) float array (NaN kept), or :class:`QueryError` naming ``name``."""
    p = _floats(value, name)
    if p.shape != (2,):
        raise QueryError(f"{name} must be one point, a (2,) array in m, got shape {p.shape}")
    return p


def _ends(left, right) -> tuple[np.ndarray, np.ndarray]:
    """Portal ends as two contiguous (P, 2) float arrays, or :class:`QueryError` naming their shapes (an empty
    sequence is no portal). The compiled kernels read ``right`` and the clearances row for row with ``left``."""
    lf, rt = _floats(left, "left"), _floats(right, "right")
    if lf.shape == (0,):
        lf = lf.reshape(0, 2)
    if rt.shape == (0,):
        rt = rt.reshape(0, 2)
    if lf.ndim != 2 or lf.shape[1] != 2 or rt.shape != lf.shape:
        raise QueryError(f"left and right must be (P, 2) arrays of one shape, one row per portal end, got "
                         f"{lf.shape} and {rt.shape}")
    return lf, rt


def _portal_arrays(left, right, clear_left, clear_right):
    """Portal ends (P, 2) and clearances (P,) as contiguous float arrays, the compiled kernels' input; a
    :class:`QueryError` naming the shapes where they do not go together."""
    lf, rt = _ends(left, right)
    p = lf.shape[0]
    cl, cr = _floats(clear_left, "clear_left"), _floats(clear_right, "clear_right")
    if cl.shape != (p,) or cr.shape != (p,):
        if cl.shape not in ((), (p,)) or cr.shape not in ((), (p,)):
            raise QueryError(f"clear_left and clear_right must be ({p},) arrays, one clearance per portal (or "
                             f"scalars), got shapes {cl.shape} and {cr.shape}")
        cl, cr = (np.full(p, c) if c.shape == () else c for c in (cl, cr))
    return lf, rt, cl, cr


def _check_clearances(cl: np.ndarray, cr: np.ndarray) -> None:
    """:class:`QueryError` for a NaN or negative clearance: NaN made NaN portal ends, a negative one widened the
    portal past its nodes."""
    if not ((cl >= 0).all() and (cr >= 0).all()):
        bad = np.concatenate([cl[~(cl >= 0)], cr[~(cr >= 0)]])[0]
        raise QueryError(f"the funnel's clearances must be numbers >= 0 (m), not NaN or negative, got {bad}")


@jit
def _shrink_all(left, right, cl, cr, sl, sr, slack):
    for k in range(left.shape[0]):
        slack[k] = _shrink(left, right, cl, cr, k, sl, sr)


@jit
def _shrink(left, right, cl, cr, k, sl, sr):
    """Portal ``k`` shrunk by its clearances into rows ``k`` of ``sl`` and ``sr``; its slack, m."""
    dx, dy = right[k, 0] - left[k, 0], right[k, 1] - left[k, 1]
    length = np.hypot(dx, dy)
    ux, uy = (dx / length, dy / length) if length > 0 else (0.0, 0.0)
    sl[k, 0], sl[k, 1] = left[k, 0] + ux * cl[k], left[k, 1] + uy * cl[k]
    sr[k, 0], sr[k, 1] = right[k, 0] - ux * cr[k], right[k, 1] - uy * cr[k]
    return length - cl[k] - cr[k]


def string_pull(start: ArrayLike, goal: ArrayLike, left: np.ndarray, right: np.ndarray) -> np.ndarray:
    """Shortest path from ``start`` to ``goal`` through portals ``left[i]``-``right[i]`` in order.

    The portals are the shared edges of a sleeve of triangles, the start in its first triangle and the goal in its
    last (the planner pulls each piece so, :func:`topochannel.planner.plan`). A goal behind the last portal (or a
    start past the first) gives a path that need not cross every portal nor be the shortest that does.

    Parameters
    ----------
    start, goal : (2,) array, m
    left, right : (P, 2) array, m

    Returns
    -------
    (Q, 2) ndarray, m: start, the portal ends the path bends around, goal.
        Consecutive equal points are kept once (one row where the start is the goal and nothing bends the path).

    Raises
    ------
    QueryError
        For a start, goal or portal end that is not finite (the string pulling would not end); for a start or goal
        that is not one point (2,), portal ends that are not two (P, 2) arrays of one shape, or values that are
        not real numbers.
    TopochannelError
        Where the string pulling passes its bound of ``4 n^2 + 16`` steps (n = P + 2; never reached on finite
        points: each restart moves the apex forward).
    """
    start, goal = _point(start, "start"), _point(goal, "goal")
    left, right = _ends(left, right)
    lefts = np.vstack([start, left, goal])
    rights = np.vstack([start, right, goal])
    return _pulled(lefts, rights)


def _pulled(lefts: np.ndarray, rights: np.ndarray) -> np.ndarray:
    if not (np.isfinite(lefts).all() and np.isfinite(rights).all()):
        raise QueryError("the funnel's start, goal and portal ends must be finite (m)")
    out, count = _pull(lefts, rights)
    if count < 0:
        n = len(lefts)
        raise TopochannelError(f"funnel did not terminate within {4 * n * n + 16} steps")
    return out[:count]


@jit
def _pull(lefts, rights):
    """String pulling over portal ends with the start as row 0 and the goal as the last row of both; returns the
    path's points and their count (-1 where the step bound is passed). Scalars and indices only."""
    n = lefts.shape[0]
    path = np.empty((n + 1, 2))
    path[0, 0], path[0, 1] = lefts[0, 0], lefts[0, 1]
    count = 1
    ax, ay = lefts[0, 0], lefts[0, 1]
    apex_i = li = ri = 0
    i = 1
    guard = 0
    while i < n:
        guard += 1
        if guard > 4 * n * n + 16 or count >= n:  # each restart moves the apex forward: never reached
            return path, -1
        plx, ply, prx, pry = lefts[i, 0], lefts[i, 1], rights[i, 0], rights[i, 1]
        # The funnel's sides: the apex itself until a side is tightened past it.
        flx, fly = (ax, ay) if apex_i == li else (lefts[li, 0], lefts[li, 1])
        frx, fry = (ax, ay) if apex_i == ri else (rights[ri, 0], rights[ri, 1])
        # Right side: tighten when the new right point lies left of (or on) the apex-right ray.
        if _orient(frx, fry, prx, pry, ax, ay) >= 0:
            if (ax == frx and ay == fry) or _orient(flx, fly, prx, pry, ax, ay) < 0:
                ri = i
                frx, fry = prx, pry  # the left-side test below sees the tightened side
            else:
                path[count, 0], path[count, 1] = flx, fly
                count += 1
                ax, ay, apex_i = flx, fly, li
                li = ri = apex_i
                i = apex_i + 1
                continue
        # Left side: tighten when the new left point lies right of (or on) the apex-left ray.
        if _orient(flx, fly, plx, ply, ax, ay) <= 0:
            if (ax == flx and ay == fly) or _orient(frx, fry, plx, ply, ax, ay) > 0:
                li = i
                flx, fly = plx, ply
            else:
                path[count, 0], path[count, 1] = frx, fry
                count += 1
                ax, ay, apex_i = frx, fry, ri
                li = ri = apex_i
                i = apex_i + 1
                continue
        i += 1
    gx, gy = lefts[n - 1, 0], lefts[n - 1, 1]
    if not (path[count - 1, 0] == gx and path[count - 1, 1] == gy):
        path[count, 0], path[count, 1] = gx, gy
        count += 1
    # Consecutive equal points (a portal end that coincides with the start, say) are kept once.
    kept = 1
    for j in range(1, count):
        if path[j, 0] != path[kept - 1, 0] or path[j, 1] != path[kept - 1, 1]:
            path[kept, 0], path[kept, 1] = path[j, 0], path[j, 1]
            kept += 1
    return path, kept


def funnel_path(start: ArrayLike, goal: ArrayLike, left: np.ndarray, right: np.ndarray, clear_left: np.ndarray,
                clear_right: np.ndarray) -> FunnelResult:
    """Shrink the portals by their clearances, then string-pull; fails at the first portal too narrow.

    Parameters
    ----------
    start, goal : (2,) array, m
    left, right : (P, 2) array, m
    clear_left, clear_right : (P,) array, m
        Node radius plus ego radius plus padding at each end; a scalar is taken for every portal.

    Returns
    -------
    FunnelResult
        ``ok`` and the :func:`string_pull` path through the shrunk portals; or, where a portal's slack (see
        :func:`shrink_portals`) is negative, ``ok`` False, no path and ``narrow`` the first such portal. A slack of
        0 does not fail.

    Raises
    ------
    QueryError
        For a NaN or negative clearance, clearances that are not one per portal, or as :func:`string_pull`
        (shapes, values that are not finite real numbers).
    TopochannelError
        As :func:`string_pull`.
    """
    start, goal = _point(start, "start"), _point(goal, "goal")
    left, right, cl, cr = _portal_arrays(left, right, clear_left, clear_right)
    _check_clearances(cl, cr)
    lefts, rights, narrow = _shrunk_ends(start, goal, left, right, cl, cr)
    if narrow >= 0:
        return FunnelResult(False, None, int(narrow))
    return FunnelResult(True, _pulled(lefts, rights))


@jit
def _shrunk_ends(start, goal, left, right, cl, cr):
    """The shrunk portal ends with the start before and the goal after them, (P + 2, 2) each, and the first portal
    too narrow (-1 when none)."""
    p = left.shape[0]
    lefts, rights = np.empty((p + 2, 2)), np.empty((p + 2, 2))
    lefts[0, 0], lefts[0, 1] = start[0], start[1]
    rights[0, 0], rights[0, 1] = start[0], start[1]
    lefts[p + 1, 0], lefts[p + 1, 1] = goal[0], goal[1]
    rights[p + 1, 0], rights[p + 1, 1] = goal[0], goal[1]
    sl, sr = lefts[1:p + 1], rights[1:p + 1]
    for k in range(p):
        if _shrink(left, right, cl, cr, k, sl, sr) < 0:
            return lefts, rights, k
    return lefts, rights, -1


def _sleeve_ends(points: np.ndarray, triangles: np.ndarray, start: np.ndarray, goal: np.ndarray) -> tuple[int, int]:
    """The indices in ``triangles`` (K, 3) node ids, counter-clockwise in ``points`` (N, 2), of a triangle that
    holds ``start`` and one that holds ``goal`` (edges included), the pair nearest each other in the sequence (of
    equals, the first start, then the first goal); for a point in none, the triangle nearest it (of equals the
    first for the start, the last for the goal). Unchecked: the planner's arrays."""
    tris = np.ascontiguousarray(triangles, dtype=np.int64)
    first, last = _sleeve_kernel(points, tris, float(start[0]), float(start[1]), float(goal[0]), float(goal[1]))
    if first >= 0:
        return int(first), int(last)
    pts = np.asarray(points, dtype=float)
    tri = pts[tris]  # a coordinate past the exact range: the integer path decides
    held = []
    for q, latest in ((np.asarray(start, dtype=float), False), (np.asarray(goal, dtype=float), True)):
        h = _holding_exact(tri, q)
        if not h.any():
            h[_nearest_triangle(pts, tris, float(q[0]), float(q[1]), latest)] = True
        held.append(h)
    first, last = _nearest_pair(held[0], held[1])
    return int(first), int(last)


@jit
def _holds(pts, tris, i, qx, qy, w):
    """1 where triangle ``tris[i]`` holds (qx, qy), edges included, by exact orientations; 0 where not; -1 where a
    sign is undecided (a coordinate outside the expansions' range)."""
    for e in range(3):
        a, b = tris[i, e], tris[i, (e + 1) % 3]
        s = orient_sign(pts[a, 0], pts[a, 1], pts[b, 0], pts[b, 1], qx, qy)
        if s == UNDECIDED:
            s = orient_exact(pts[a, 0], pts[a, 1], pts[b, 0], pts[b, 1], qx, qy, w)
            if s == UNDECIDED:
                return -1
        if s < 0:
            return 0
    return 1


@jit
def _sleeve_kernel(pts, tris, sx, sy, gx, gy):
    """:func:`_sleeve_ends` in one pass; (-1, -1) where a sign is undecided. The common case, the start in the
    first triangle's interior and the goal in the last's, which no other triangle of a valid mesh overlaps, is
    settled by the float filter alone."""
    k = tris.shape[0]
    a, b, c = tris[0, 0], tris[0, 1], tris[0, 2]
    if ccw_sure(pts[a, 0], pts[a, 1], pts[b, 0], pts[b, 1], sx, sy) and \
            ccw_sure(pts[b, 0], pts[b, 1], pts[c, 0], pts[c, 1], sx, sy) and \
            ccw_sure(pts[c, 0], pts[c, 1], pts[a, 0], pts[a, 1], sx, sy):
        a, b, c = tris[k - 1, 0], tris[k - 1, 1], tris[k - 1, 2]
        if ccw_sure(pts[a, 0], pts[a, 1], pts[b, 0], pts[b, 1], gx, gy) and \
                ccw_sure(pts[b, 0], pts[b, 1], pts[c, 0], pts[c, 1], gx, gy) and \
                ccw_sure(pts[c, 0], pts[c, 1], pts[a, 0], pts[a, 1], gx, gy):
            return 0, k - 1
    w = np.empty((9, 16))
    in_start, in_goal = np.empty(k, dtype=np.bool_), np.empty(k, dtype=np.bool_)
    for i in range(k):
        hs, hg = _holds(pts, tris, i, sx, sy, w), _holds(pts, tris, i, gx, gy, w)
        if hs < 0 or hg < 0:
            return -1, -1
        in_start[i], in_goal[i] = hs == 1, hg == 1
    if not in_start.any():
        in_start[_nearest_triangle(pts, tris, sx, sy, False)] = True
    if not in_goal.any():
        in_goal[_nearest_triangle(pts, tris, gx, gy, True)] = True
    return _nearest_pair(in_start, in_goal)


@jit
def _nearest_triangle(pts, tris, qx, qy, latest):
    """The index of the triangle of ``tris`` nearest (qx, qy), which none holds; of equals (a point nearest a
    vertex that several share, to a relative 1e-9 of the squared distance) the first, or the last where
    ``latest``: a cut segment's subgoal placed where the nodes are at its window's end can lie outside every
    triangle at the mesh's time, and the last triangle, far along the channel, made the piece cross later portals
    and come back; a subgoal nearest a portal's end is reached through that portal, whose end the funnel keeps
    clear of, rather than across it."""
    k = tris.shape[0]
    d = np.empty(k)
    for i in range(k):
        best = np.inf
        for e in range(3):
            a, b = tris[i, e], tris[i, (e + 1) % 3]
            ax, ay, dx, dy = pts[a, 0], pts[a, 1], pts[b, 0] - pts[a, 0], pts[b, 1] - pts[a, 1]
            ll = dx * dx + dy * dy
            u = 0.0 if not ll > 0 else ((qx - ax) * dx + (qy - ay) * dy) / ll
            if u <= 0.0:
                ex, ey = qx - ax, qy - ay
            elif u >= 1.0:
                ex, ey = qx - pts[b, 0], qy - pts[b, 1]
            else:
                ex, ey = qx - ax - u * dx, qy - ay - u * dy
            best = min(best, ex * ex + ey * ey)
        d[i] = best
    lo = d.min()
    at = 0
    for i in range(k):
        if d[i] <= lo * (1.0 + 1e-9):
            at = i
            if not latest:
                break
    return at


@jit
def _nearest_pair(in_start, in_goal):
    """The (i, j) with ``in_start[i]`` and ``in_goal[j]`` nearest each other (of equals, the lowest i, then the
    lowest j); i = 0 where no ``in_start`` is set, j = K - 1 where no ``in_goal`` is."""
    k = in_start.shape[0]
    no_start, no_goal = not in_start.any(), not in_goal.any()
    best, first, last = k + 1, 0, k - 1
    for i in range(k):
        if not (in_start[i] or (no_start and i == 0)):
            continue
        for j in range(k):
            if (in_goal[j] or (no_goal and j == k - 1)) and abs(j - i) < best:
                best, first, last = abs(j - i), i, j
    return first, last


def _holding_exact(tri: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Whether each of the (K, 3, 2) counter-clockwise triangles holds ``q`` (2,), edges included, by
    :func:`~topochannel.predicates.orient2d`, whose integer path decides every sign."""
    inside = np.ones(len(tri), dtype=bool)
    for i in range(3):
        inside &= orient2d(tri[:, i], tri[:, (i + 1) % 3], np.broadcast_to(q, (len(tri), 2))) >= 0
    return inside
