"""Vectorised planar geometry on triangles and segments: containment, nearest clear points, crossings."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from ._jit import jit
from .config import is_finite_number
from .errors import QueryError
from .predicates import orient2d
from .scene import read_floats

__all__ = ["in_triangles", "nearest_clear_points", "dual_points", "segments_cross", "covering_radius",
           "polyline_length"]


def polyline_length(xy: ArrayLike) -> float:
    """Length of the polyline through ``xy`` (K, 2), m; 0 for fewer than two points.

    Parameters
    ----------
    xy : (K, 2) array_like, m
        The polyline's points in order.

    Returns
    -------
    float, m
        The sum of the segment lengths; 0.0 for K < 2, NaN where a coordinate is NaN.

    Raises
    ------
    QueryError
        For ``xy`` that is not (K, 2) real numbers (text, a third column, a flat list: each was read, or was
        Python's error).
    """
    xy = read_floats(xy, lambda what: QueryError(f"xy {what}"))
    if not (xy.ndim == 2 and xy.shape[1] == 2 or xy.shape == (0,)):
        raise QueryError(f"xy must be the (K, 2) points of a polyline, m, got shape {xy.shape}")
    return _polyline_length(xy)


def _polyline_length(xy: np.ndarray) -> float:
    """:func:`polyline_length` of a (K, 2) float array, unchecked."""
    return float(np.hypot(*np.diff(xy, axis=0).T).sum()) if len(xy) > 1 else 0.0


def _triangles(tri) -> np.ndarray:
    """``tri`` as a contiguous (T, 3, 2) float array (one triangle (3, 2) as T = 1), else :class:`QueryError`:
    any array of a multiple of 6 numbers was reshaped into triangles, and text was read as numbers."""
    t = read_floats(tri, lambda what: QueryError(f"tri {what}"))
    if not (t.ndim in (2, 3) and t.shape[-2:] == (3, 2)):
        raise QueryError(f"tri must be (T, 3, 2) triangles' vertices, m, got shape {t.shape}")
    return t.reshape(-1, 3, 2)


def in_triangles(tri: np.ndarray, p: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Whether each point lies in its counter-clockwise triangle (boundary included, within ``tol`` m).

    Parameters
    ----------
    tri : (T, 3, 2) array, m
    p : (T, 2) or (2,) array, m
    tol : float, m
        Signed distance outside an edge line still counted as inside.

    Returns
    -------
    (T,) bool ndarray
        False for a point with a NaN coordinate.

    Raises
    ------
    QueryError
        For triangles that are not (T, 3, 2) real numbers, points that are not (2,) or (T, 2), or a tolerance that
        is not a finite number (each was numpy's error, or text read as numbers).
    """
    tri = _triangles(tri)
    q = read_floats(p, lambda what: QueryError(f"p {what}"))
    if q.shape not in ((2,), (1, 2), (tri.shape[0], 2)):
        raise QueryError(f"p must be one point (2,) or one per triangle ({tri.shape[0]}, 2), m, got shape {q.shape}")
    if not is_finite_number(tol):
        raise QueryError(f"tol={tol!r} must be a finite number (m)")
    return _in_triangles(tri, np.ascontiguousarray(np.broadcast_to(q, (tri.shape[0], 2))), float(tol))


@jit
def _in_triangles(tri, p, tol):
    out = np.empty(tri.shape[0], dtype=np.bool_)
    for t in range(tri.shape[0]):
        out[t] = _in_triangle(tri, t, p[t, 0], p[t, 1], tol)
    return out


@jit
def _in_triangle(tri, t, px, py, tol):
    """Whether (px, py) lies in triangle ``t`` of ``tri`` (T, 3, 2), counter-clockwise, within ``tol`` m."""
    for i in range(3):
        k = (i + 1) % 3
        length = max(np.hypot(tri[t, k, 0] - tri[t, i, 0], tri[t, k, 1] - tri[t, i, 1]), 1e-300)
        o = _orient(tri[t, i, 0], tri[t, i, 1], tri[t, k, 0], tri[t, k, 1], px, py)
        if not o / length >= -tol:
            return False
    return True


def nearest_clear_points(tri: np.ndarray, clearance: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Point of each triangle nearest to a target and at least a clearance away from each vertex.

    The feasible region of a triangle is the triangle minus the open discs of radius ``clearance[:, i]`` around its
    vertices. If the triangle's point nearest the target is feasible it is the answer. Otherwise the answer is the
    foot of the target on a piece of the region's boundary (an edge or an arc), or a corner of the region (an
    edge-arc or arc-arc crossing); all of these are generated and the nearest feasible one kept.

    Parameters
    ----------
    tri : (T, 3, 2) array, m
        Counter-clockwise triangles.
    clearance : (T, 3) array, m
        Required distance from each vertex, >= 0.
    target : (T, 2) or (2,) array, m
        Finite.

    Returns
    -------
    (T, 2) ndarray, m; a row of NaN where the feasible region is empty.

    Raises
    ------
    QueryError
        For a negative or NaN clearance (a ``ValueError`` too), or a target that is not one point (2,) or one per
        triangle (T, 2), or not finite.
    """
    tri = _triangles(tri)
    t = tri.shape[0]
    c = _clearances(clearance, t)
    q = _target(target, t)
    return _nearest_clear_many(tri, c, np.ascontiguousarray(np.broadcast_to(q, (t, 2))))


def _target(target, t: int | None, name: str = "target") -> np.ndarray:
    """``target`` as finite floats, (2,) or, where ``t`` is given, (T, 2) too (a (1, 2) row stands for every
    triangle); else :class:`QueryError` naming ``name``: a NaN target made every dual node a centroid, a third
    coordinate was dropped."""
    q = read_floats(target, lambda what: QueryError(f"{name} {what}"))
    if not (q.shape == (2,) or (t is not None and q.ndim == 2 and q.shape[1] == 2 and q.shape[0] in (1, t))):
        want = "one point (2,)" if t is None else f"one point (2,) or one per triangle ({t}, 2)"
        raise QueryError(f"{name} must be {want}, m, got shape {q.shape}")
    if not np.isfinite(q).all():
        raise QueryError(f"{name} must be finite, got {q.tolist() if q.size <= 8 else 'a non-finite entry'}")
    return q


def _clearances(clearance, t: int) -> np.ndarray:
    """``clearance`` as a (T, 3) float array, every entry at least 0; else :class:`QueryError`, a ValueError (a
    distance to keep cannot be negative, and the compiled search takes none)."""
    c = read_floats(clearance, lambda what: QueryError(f"clearances {what}"))
    try:
        c = np.ascontiguousarray(np.broadcast_to(c, (t, 3)))
    except ValueError:
        raise QueryError(f"clearances must be ({t}, 3), one per triangle's vertex (or broadcast to it), got shape "
                         f"{c.shape}") from None
    if not (c >= 0).all():
        bad = c[~(c >= 0)][0]
        raise QueryError(f"clearances must be >= 0 (and not NaN), got {bad}")
    return c


def dual_points(tri: np.ndarray, clearance: np.ndarray, target: ArrayLike) -> np.ndarray:
    """Dual node of each triangle by the Target Attraction Principle: its nearest clear point to ``target`` (see
    :func:`nearest_clear_points`), its centroid where it has none.

    Parameters
    ----------
    tri : (T, 3, 2) array, m
        Counter-clockwise triangles.
    clearance : (T, 3) array, m
        Required distance from each vertex, >= 0 (broadcast to (T, 3)).
    target : (2,) array_like, m
        One target for every triangle, finite.

    Returns
    -------
    (T, 2) float64 ndarray, m

    Raises
    ------
    QueryError
        For a negative or NaN clearance (a ``ValueError`` too), or a target that is not one finite point (2,).
    """
    tri = _triangles(tri)
    c = _clearances(clearance, tri.shape[0])
    q = _target(target, None)
    return _dual_points_many(tri, c, float(q[0]), float(q[1]))


@jit
def _dual_points_many(tri, c, qx, qy):
    out = np.empty((tri.shape[0], 2))
    for i in range(tri.shape[0]):
        out[i, 0], out[i, 1] = dual_point(tri[i], c[i], qx, qy)
    return out


@jit
def dual_point(tri, c, qx, qy):
    """:func:`dual_points` for one triangle (3, 2) and clearances (3,), compiled; returns two floats.

    Parameters
    ----------
    tri : (3, 2) float64 ndarray, m
        A counter-clockwise triangle.
    c : (3,) float64 ndarray, m
        Clearance of each vertex, >= 0 (not checked here).
    qx, qy : float, m
        The target.

    Returns
    -------
    x, y : float, m
        The nearest clear point to the target, or the centroid where the triangle has none.
    """
    return dual_point_xy((tri[0, 0], tri[1, 0], tri[2, 0]), (tri[0, 1], tri[1, 1], tri[2, 1]), (c[0], c[1], c[2]),
                         qx, qy)


@jit
def dual_point_xy(xs, ys, c, qx, qy):
    """:func:`dual_point` of vertex coordinates and clearances given as 3-tuples (see :func:`nearest_clear_xy`).

    Parameters
    ----------
    xs, ys : 3-tuple of float, m
        Vertex coordinates of a counter-clockwise triangle.
    c : 3-tuple of float, m
        Clearance of each vertex, >= 0 (not checked here).
    qx, qy : float, m
        The target.

    Returns
    -------
    x, y : float, m
        The nearest clear point to the target, or the centroid where the triangle has none.
    """
    x, y = nearest_clear_xy(xs, ys, c, qx, qy)
    if not np.isfinite(x):
        x = (xs[0] + xs[1] + xs[2]) / 3
        y = (ys[0] + ys[1] + ys[2]) / 3
    return x, y


@jit
def _nearest_clear_many(tri, c, q):
    out = np.empty((tri.shape[0], 2))
    for i in range(tri.shape[0]):
        out[i, 0], out[i, 1] = nearest_clear_point(tri[i], c[i], q[i, 0], q[i, 1])
    return out


@jit
def _orient(ax, ay, bx, by, cx, cy):
    return (ax - cx) * (by - cy) - (ay - cy) * (bx - cx)


@jit
def _covering_radius(x, y):
    sq = ((x[2] - x[1]) ** 2 + (y[2] - y[1]) ** 2, (x[0] - x[2]) ** 2 + (y[0] - y[2]) ** 2,
          (x[1] - x[0]) ** 2 + (y[1] - y[0]) ** 2)
    longest = max(sq[0], sq[1], sq[2])
    obtuse = 2 * longest > sq[0] + sq[1] + sq[2]
    area2 = abs(_orient(x[0], y[0], x[1], y[1], x[2], y[2]))
    circum = np.sqrt(sq[0] * sq[1] * sq[2]) / (2 * area2) if area2 > 0 else np.inf
    if obtuse or not np.isfinite(circum):
        return 0.5 * np.sqrt(longest)
    return circum


@jit
def nearest_clear_point(tri, c, qx, qy):
    """:func:`nearest_clear_points` for one triangle (3, 2), clearances (3,) and target ``(qx, qy)``, compiled.

    Parameters
    ----------
    tri : (3, 2) float64 ndarray, m
        A counter-clockwise triangle.
    c : (3,) float64 ndarray, m
        Clearance of each vertex, >= 0 (not checked here).
    qx, qy : float, m
        The target.

    Returns
    -------
    x, y : float, m
        The point; NaN, NaN where the clear region is empty.
    """
    return nearest_clear_xy((tri[0, 0], tri[1, 0], tri[2, 0]), (tri[0, 1], tri[1, 1], tri[2, 1]),
                            (c[0], c[1], c[2]), qx, qy)


@jit
def nearest_clear_xy(xs, ys, c, qx, qy):
    """:func:`nearest_clear_point` of the triangle with vertex coordinates ``xs``, ``ys`` and clearances ``c`` (each
    a 3-tuple), compiled: tuples live on the stack, so the search's inner loop allocates nothing.

    Parameters
    ----------
    xs, ys : 3-tuple of float, m
        Vertex coordinates of a counter-clockwise triangle.
    c : 3-tuple of float, m
        Clearance of each vertex, >= 0 (not checked here).
    qx, qy : float, m
        The target.

    Returns
    -------
    x, y : float, m
        The point; NaN, NaN where the clear region is empty.
    """
    # Work relative to the first vertex: the tolerances below scale with the coordinates' size, which in a map
    # frame (UTM, 1e6 m and more) would otherwise be millimetres.
    ox, oy = xs[0], ys[0]
    x = (0.0, xs[1] - ox, xs[2] - ox)
    y = (0.0, ys[1] - oy, ys[2] - oy)
    qx -= ox
    qy -= oy
    # The triangle's point nearest the target.
    px, py = qx, qy
    inside = True
    for j in range(3):
        k = (j + 1) % 3
        if not _inside_line(_orient(x[j], y[j], x[k], y[k], qx, qy), x[k] - x[j], y[k] - y[j]):
            inside = False
    if not inside:
        best = np.inf
        for j in range(3):
            k = (j + 1) % 3
            dx, dy = x[k] - x[j], y[k] - y[j]
            dd = dx * dx + dy * dy
            s = ((qx - x[j]) * dx + (qy - y[j]) * dy) / dd if dd > 0 else 0.0
            s = min(max(s, 0.0), 1.0)
            cx, cy = x[j] + s * dx, y[j] + s * dy
            d2 = (cx - qx) * (cx - qx) + (cy - qy) * (cy - qy)
            if j == 0 or d2 < best:
                best, px, py = d2, cx, cy
    clear = True
    for i in range(3):
        if not hypot_at_least(px - x[i], py - y[i], c[i]):
            clear = False
    if clear:
        return px + ox, py + oy
    if _covering_radius(x, y) < min(c[0], c[1], c[2]):
        # Every point of a triangle lies within its covering radius of some vertex.
        return np.nan, np.nan
    bx, by = _nearest_clear_hard(x, y, c, qx, qy)
    return bx + ox, by + oy


@jit
def _inside_line(o, dx, dy):
    """``o / max(np.hypot(dx, dy), 1e-300) >= 0`` for an orientation ``o`` against an edge (dx, dy): the sign of
    ``o`` decides, and the length (``np.hypot``, the slowest step here) is computed only where the quotient could
    round to zero or the edge overflow."""
    span = abs(dx) + abs(dy)  # at least the length
    if span < 1e300:
        if o >= 0.0:
            return True
        if -o >= 2e-300 * max(span, 1e-300):
            return False
    return o / max(np.hypot(dx, dy), 1e-300) >= 0.0


@jit
def hypot_at_least(gx, gy, r):
    """``np.hypot(gx, gy) >= r``, by the squares where they are more than rounding apart (and neither overflows
    nor underflows), by ``np.hypot`` itself only near the circle.

    Parameters
    ----------
    gx, gy : float, m
        An offset.
    r : float, m
        The radius it is compared with.

    Returns
    -------
    bool
        False where ``r`` or ``np.hypot(gx, gy)`` is NaN.
    """
    if 1e-140 <= r <= 1e140 and abs(gx) <= 1e150 and abs(gy) <= 1e150:
        d2 = gx * gx + gy * gy
        r2 = r * r
        if d2 >= r2 * (1 + 1e-12):
            return True
        if d2 <= r2 * (1 - 1e-12):
            return False
    return np.hypot(gx, gy) >= r


@jit
def gap_at_least(dx, dy, ra, rb, w):
    """``np.hypot(dx, dy) - ra - rb >= w`` (the clear width between two discs against ``w``), by the square root
    where the two sides are more than rounding apart (and the squares neither overflow nor underflow, and the radii
    and ``w`` are finite), by ``np.hypot`` itself otherwise.

    Parameters
    ----------
    dx, dy : float, m
        Offset between the two discs' centres.
    ra, rb : float, m
        The discs' radii.
    w : float, m
        The width asked for.

    Returns
    -------
    bool
        False where ``w`` or the clear width is NaN.
    """
    if 1e-140 <= abs(dx) + abs(dy) and abs(dx) <= 1e150 and abs(dy) <= 1e150 and abs(ra) + abs(rb) + abs(w) < 1e300:
        d = np.sqrt(dx * dx + dy * dy)
        e = d - ra - rb
        m = 1e-12 * (d + abs(ra) + abs(rb) + abs(w)) + 1e-300
        if e >= w + m:
            return True
        if e <= w - m:
            return False
    return np.hypot(dx, dy) - ra - rb >= w


@jit
def _nearest_clear_hard(x, y, c, qx, qy, prune=True):
    """The nearest clear point when the triangle's nearest point is not clear: every candidate (the target, the
    feet on the edges, edge-circle and circle-circle crossings, the target pushed out of each disc) is tried in turn
    and the nearest feasible one kept (the first of equals). Tuples and scalars only: nothing is allocated. With
    ``prune`` (the same result): a triangle its discs cover with room to spare has no clear point
    (:func:`_covered`), and groups of candidates that cannot beat the best so far are not computed."""
    scale = max(1.0, 1.0 + abs(x[0]), 1.0 + abs(y[0]), 1.0 + abs(x[1]), 1.0 + abs(y[1]), 1.0 + abs(x[2]),
                1.0 + abs(y[2]))
    ci = (c[0] * (1 + 1e-9) + 1e-12 * scale, c[1] * (1 + 1e-9) + 1e-12 * scale,
          c[2] * (1 + 1e-9) + 1e-12 * scale)  # candidates a hair outside the discs
    dxs = (x[1] - x[0], x[2] - x[1], x[0] - x[2])
    dys = (y[1] - y[0], y[2] - y[1], y[0] - y[2])
    dds = (dxs[0] * dxs[0] + dys[0] * dys[0], dxs[1] * dxs[1] + dys[1] * dys[1], dxs[2] * dxs[2] + dys[2] * dys[2])
    lens = (max(np.sqrt(dds[0]), 1e-300), max(np.sqrt(dds[1]), 1e-300), max(np.sqrt(dds[2]), 1e-300))
    if prune and _covered(x, y, c, lens, scale):
        return np.nan, np.nan
    best, bx, by = _take(qx, qy, np.inf, np.nan, np.nan, x, y, c, lens, scale, qx, qy)
    for j in range(3):  # feet of the target on the edges
        s = min(max(((qx - x[j]) * dxs[j] + (qy - y[j]) * dys[j]) / dds[j], 0.0), 1.0) if dds[j] > 0 else np.nan
        best, bx, by = _take(x[j] + s * dxs[j], y[j] + s * dys[j], best, bx, by, x, y, c, lens, scale, qx, qy)
    for j in range(3):  # edge j against circle i: |a_j + s d_j - v_i| = c_i
        # Every crossing lies on the line a_j + s d_j, no nearer than it; its distance from the same d_j and a_j the
        # candidates are built from (an orientation through both ends loses digits on a short edge).
        if prune and _beyond(abs(dxs[j] * (qy - y[j]) - dys[j] * (qx - x[j])) / lens[j], best, scale):
            continue
        for i in range(3):
            fx, fy = x[j] - x[i], y[j] - y[i]
            bb = 2 * (dxs[j] * fx + dys[j] * fy)
            cc = (fx * fx + fy * fy) - ci[i] * ci[i]
            disc = bb * bb - 4 * dds[j] * cc
            root = np.sqrt(disc) if disc >= 0 else np.nan
            for sgn in (-1.0, 1.0):
                s = (-bb + sgn * root) / (2 * dds[j]) if dds[j] > 0 else np.nan
                best, bx, by = _take(x[j] + s * dxs[j], y[j] + s * dys[j], best, bx, by, x, y, c, lens, scale, qx,
                                     qy)
    mx, my = (x[0] + x[1] + x[2]) / 3, (y[0] + y[1] + y[2]) / 3
    # Candidates on circle i (pushed targets, circle crossings) lie |ci[i]| from v_i (a negative clearance pushes
    # through the vertex), so no nearer than |q - v_i| - |ci[i]|. (Bounds only: a square root is enough there;
    # np.hypot, slower, is kept where a candidate's coordinates use its bits.)
    wq = (qx - x[0], qx - x[1], qx - x[2], qy - y[0], qy - y[1], qy - y[2])
    gap = (np.sqrt(wq[0] * wq[0] + wq[3] * wq[3]) - abs(ci[0]), np.sqrt(wq[1] * wq[1] + wq[4] * wq[4]) - abs(ci[1]),
           np.sqrt(wq[2] * wq[2] + wq[5] * wq[5]) - abs(ci[2]))
    for i in range(3):  # the target pushed radially out of each disc (towards the centroid from the vertex)
        if prune and _beyond(gap[i], best, scale):
            continue
        wx, wy = qx - x[i], qy - y[i]
        r = np.hypot(wx, wy)
        if not r > 0:
            wx, wy = mx - x[i], my - y[i]
            r = np.hypot(wx, wy)
        r = max(r, 1e-300)
        best, bx, by = _take(x[i] + wx * (ci[i] / r), y[i] + wy * (ci[i] / r), best, bx, by, x, y, c, lens, scale,
                             qx, qy)
    for i in range(3):  # circle i against circle i + 1
        k = (i + 1) % 3
        if prune and _beyond(max(gap[i], gap[k]), best, scale):
            continue
        vx, vy = x[k] - x[i], y[k] - y[i]
        dist = np.hypot(vx, vy)
        if dist > 0:
            aa = (ci[i] * ci[i] - ci[k] * ci[k] + dist * dist) / (2 * dist)
            h2 = ci[i] * ci[i] - aa * aa
            h = np.sqrt(h2) if h2 >= 0 else np.nan
            ux, uy = vx / dist, vy / dist
            midx, midy = x[i] + aa * ux, y[i] + aa * uy
            for sgn in (-1.0, 1.0):
                best, bx, by = _take(midx + sgn * h * -uy, midy + sgn * h * ux, best, bx, by, x, y, c, lens, scale,
                                     qx, qy)
    return bx, by


COVER_SINE = 1e-3
"""Sine of a triangle's smallest angle, at least, for :func:`_covered` to answer (thinner ones take every
candidate)."""
COVER_SLACK = 1e-5
"""How far inside its discs a triangle must lie for :func:`_covered`, m per m of the candidates' scale."""


@jit
def _covered(x, y, c, lens, scale):
    """Whether the triangle (x, y 3-tuples, x[0] = y[0] = 0, counter-clockwise, edge j of length ``lens[j]`` from
    vertex j to j + 1) lies inside the discs of its vertices (radii ``c``) shrunk by ``COVER_SLACK * scale``: then no
    candidate of :func:`_nearest_clear_hard` is feasible, not even one within the tolerance it gives the edges.
    False where that cannot be told with room to spare.

    On each edge the two end discs must meet (every point of the edge lies in one of them); then the only point of
    the triangle that may lie outside all three is the radical centre (where the three power distances are equal,
    the one vertex of their power diagram), so the triangle is covered if that centre is outside it or covered.
    (Each power distance is convex, so over its cell it is largest at the cell's corners: on the edges, or at the
    radical centre.) The smallest angle's sine must be at least ``COVER_SINE``: then the candidates' tolerance
    (1e-9 * scale outside an edge line, the inside test's own rounding far smaller) reaches at most about
    ``2e-6 * scale`` beyond the triangle, less than half the slack."""
    slack = COVER_SLACK * scale
    r0, r1, r2 = c[0] - slack, c[1] - slack, c[2] - slack
    if not (min(r0, r1, r2) > 0 and max(c[0], c[1], c[2]) <= 1e6 * scale):
        return False
    area2 = x[1] * y[2] - x[2] * y[1]
    if not area2 >= COVER_SINE * max(lens[0] * lens[2], lens[0] * lens[1], lens[1] * lens[2]):
        return False
    tol = 1e-12 * scale
    if not (lens[0] <= r0 + r1 - tol and lens[1] <= r1 + r2 - tol and lens[2] <= r2 + r0 - tol):
        return False
    # The radical centre p: 2 v_k . p = |v_k|^2 - r_k^2 + r_0^2 for k = 1, 2 (v_0 is the origin).
    b1 = x[1] * x[1] + y[1] * y[1] - r1 * r1 + r0 * r0
    b2 = x[2] * x[2] + y[2] * y[2] - r2 * r2 + r0 * r0
    px = (y[2] * b1 - y[1] * b2) / (2 * area2)
    py = (x[1] * b2 - x[2] * b1) / (2 * area2)
    for j in range(3):
        k = (j + 1) % 3
        if _orient(x[j], y[j], x[k], y[k], px, py) / lens[j] < -1e-6 * scale:
            return True  # outside the triangle
    return px * px + py * py - r0 * r0 <= -1e-9 * scale * scale


@jit
def _beyond(lower, best, scale):
    """Whether candidates at least ``lower`` m from the target (up to rounding) cannot beat ``best`` (a squared
    distance): skipping them keeps the result to the bit. The margin is far above the rounding of a candidate."""
    lower -= 1e-9 * scale
    return lower > 0 and lower * lower > best * (1 + 1e-6)


@jit
def _take(px, py, best, bx, by, x, y, c, lens, scale, qx, qy):
    """The nearer of the best point so far and candidate (px, py), if that is finite, inside the triangle (to a
    tolerance) and clear of every disc."""
    d2 = (px - qx) * (px - qx) + (py - qy) * (py - qy)
    if not d2 < best:  # not nearer (or not finite): its feasibility does not matter
        return best, bx, by
    for j in range(3):
        k = (j + 1) % 3
        if not _orient(x[j], y[j], x[k], y[k], px, py) / lens[j] >= -1e-9 * scale:
            return best, bx, by
    for i in range(3):
        gx, gy = px - x[i], py - y[i]
        if not gx * gx + gy * gy >= c[i] * c[i]:
            return best, bx, by
    return d2, px, py


def covering_radius(tri: np.ndarray) -> np.ndarray:
    """Largest distance from a point of each triangle (T, 3, 2) to its nearest vertex, (T,) in m.

    It is the circumradius for a triangle with no obtuse angle, else half its longest edge.

    Parameters
    ----------
    tri : (T, 3, 2) array, m
        Triangles, of either orientation.

    Returns
    -------
    (T,) float64 ndarray, m
        Half the longest edge also for a flat triangle (zero area).

    Raises
    ------
    QueryError
        For triangles that are not (T, 3, 2) real numbers.
    """
    return np.array([_covering_radius(t[:, 0].copy(), t[:, 1].copy()) for t in _triangles(tri)])


def segments_cross(p1: ArrayLike, p2: ArrayLike, q1: ArrayLike, q2: ArrayLike) -> np.ndarray:
    """Whether closed segments p1-p2 and q1-q2 share a point (touching and collinear overlap included).

    The orientation signs are exact (:func:`topochannel.predicates.orient2d`). Where all four points lie on one
    line only the segments' bounding boxes are compared; a degenerate segment (p1 = p2, a point) crosses the other
    only where it lies on it.

    Parameters
    ----------
    p1, p2, q1, q2 : (..., 2) array_like, m
        Broadcast together; finite (as for :func:`topochannel.predicates.orient2d`).

    Returns
    -------
    (...) bool ndarray
        The broadcast shape without its last axis.

    Raises
    ------
    QueryError
        For points that are not real numbers with a last axis of 2, that do not broadcast together, or are not
        finite (text was read as numbers, the rest were numpy's errors).
    """
    pts = [read_floats(v, lambda what, k=k: QueryError(f"{k} {what}")) for k, v in zip(("p1", "p2", "q1", "q2"),
                                                                                       (p1, p2, q1, q2))]
    if any(a.ndim == 0 or a.shape[-1] != 2 for a in pts):
        raise QueryError(f"p1, p2, q1, q2 must be points (..., 2), m, got shapes {[a.shape for a in pts]}")
    try:
        p1, p2, q1, q2 = np.broadcast_arrays(*pts)
    except ValueError:
        raise QueryError(f"p1, p2, q1, q2 must broadcast together, got shapes {[a.shape for a in pts]}") from None
    o1 = np.sign(orient2d(p1, p2, q1))
    o2 = np.sign(orient2d(p1, p2, q2))
    o3 = np.sign(orient2d(q1, q2, p1))
    o4 = np.sign(orient2d(q1, q2, p2))
    proper = (o1 * o2 <= 0) & (o3 * o4 <= 0)
    collinear = (o1 == 0) & (o2 == 0) & (o3 == 0) & (o4 == 0)
    lo_p, hi_p = np.minimum(p1, p2), np.maximum(p1, p2)
    lo_q, hi_q = np.minimum(q1, q2), np.maximum(q1, q2)
    overlap = np.all((lo_p <= hi_q) & (lo_q <= hi_p), axis=-1)
    return np.where(collinear, overlap, proper)
