"""Vectorised planar geometry on triangles and segments: containment, nearest clear points, crossings."""

from __future__ import annotations

import numpy as np

from .predicates import orient2d, orient2d_float

__all__ = ["in_triangles", "nearest_clear_points", "segments_cross", "closest_on_segments", "covering_radius"]


def in_triangles(tri: np.ndarray, p: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Whether each point lies in its counter-clockwise triangle (boundary included, within ``tol`` m).

    Parameters
    ----------
    tri : (T, 3, 2) array, m
    p : (T, 2) or (2,) array, m
    tol : float, m
        Signed distance outside an edge line still counted as inside.
    """
    tri = np.asarray(tri, dtype=float)
    p = np.broadcast_to(np.asarray(p, dtype=float), (tri.shape[0], 2))
    inside = np.ones(tri.shape[0], dtype=bool)
    for i in range(3):
        a, b = tri[:, i], tri[:, (i + 1) % 3]
        length = np.maximum(np.hypot(*(b - a).T), 1e-300)
        with np.errstate(invalid="ignore"):
            inside &= orient2d_float(a, b, p) / length >= -tol
    return inside


def closest_on_segments(a: np.ndarray, b: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Closest point to ``q`` on each segment ``a``-``b``; all (..., 2) arrays in m."""
    d = b - a
    dd = np.einsum("...i,...i->...", d, d)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.where(dd > 0, np.einsum("...i,...i->...", q - a, d) / dd, 0.0)
    return a + np.clip(s, 0.0, 1.0)[..., None] * d


def _closest_in_triangles(tri: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Closest point of each counter-clockwise triangle (T, 3, 2) to its target (T, 2)."""
    best = q.copy()
    outside = ~in_triangles(tri, q, tol=0.0)
    if outside.any():
        t, qq = tri[outside], q[outside]
        cands = np.stack([closest_on_segments(t[:, j], t[:, (j + 1) % 3], qq) for j in range(3)], axis=1)
        d2 = np.einsum("tki,tki->tk", cands - qq[:, None], cands - qq[:, None])
        best[outside] = cands[np.arange(len(t)), np.argmin(d2, axis=1)]
    return best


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
        Required distance from each vertex.
    target : (T, 2) or (2,) array, m

    Returns
    -------
    (T, 2) ndarray, m; a row of NaN where the feasible region is empty.
    """
    tri = np.asarray(tri, dtype=float)
    t = tri.shape[0]
    # Work relative to each triangle's first vertex: the tolerances below scale with the coordinates' size, which
    # in a map frame (UTM, 1e6 m and more) would otherwise be millimetres.
    origin = tri[:, 0].copy()
    tri = tri - origin[:, None]
    q = np.broadcast_to(np.asarray(target, dtype=float), (t, 2)) - origin
    c = np.asarray(clearance, dtype=float)
    out = _closest_in_triangles(tri, np.array(q))
    dv = out[:, None, :] - tri
    clear = np.all(np.hypot(dv[..., 0], dv[..., 1]) >= c, axis=1)
    hard = np.flatnonzero(~clear)
    if len(hard):
        # Every point of a triangle lies within its covering radius of some vertex: when that is less than the
        # smallest clearance, the clear region is empty.
        empty = covering_radius(tri[hard]) < c[hard].min(axis=1)
        out[hard[empty]] = np.nan
        hard = hard[~empty]
        if len(hard):
            out[hard] = _nearest_clear_hard(tri[hard], c[hard], q[hard])
    return out + origin


def covering_radius(tri: np.ndarray) -> np.ndarray:
    """Largest distance from a point of each triangle (T, 3, 2) to its nearest vertex, (T,) in m.

    It is the circumradius for a triangle with no obtuse angle, else half its longest edge.
    """
    e = np.stack([tri[:, (i + 2) % 3] - tri[:, (i + 1) % 3] for i in range(3)], axis=1)  # edge opposite vertex i
    sq = np.einsum("tki,tki->tk", e, e)
    longest = sq.max(axis=1)
    obtuse = 2 * longest > sq.sum(axis=1)
    area2 = np.abs(orient2d_float(tri[:, 0], tri[:, 1], tri[:, 2]))
    with np.errstate(invalid="ignore", divide="ignore"):
        circum = np.sqrt(sq.prod(axis=1)) / (2 * area2)
    return np.where(obtuse | ~np.isfinite(circum), 0.5 * np.sqrt(longest), circum)


def _nearest_clear_hard(tri: np.ndarray, c: np.ndarray, q: np.ndarray) -> np.ndarray:
    """:func:`nearest_clear_points` for triangles whose nearest point is not clear: every candidate, broadcast over
    edges, circles and signs at once."""
    t = tri.shape[0]
    scale = 1.0 + np.abs(tri).max(axis=(1, 2))
    ci = c * (1 + 1e-9) + 1e-12 * scale[:, None]  # candidates a hair outside the discs
    a = tri  # (T, 3, 2): edge j runs from vertex j to vertex j + 1
    b = tri[:, [1, 2, 0]]
    d = b - a
    dd = np.einsum("tji,tji->tj", d, d)  # (T, 3)
    with np.errstate(invalid="ignore", divide="ignore"):
        # Feet of the target on the edges.
        s_foot = np.clip(np.einsum("tji,tji->tj", q[:, None] - a, d) / dd, 0.0, 1.0)
        feet = a + s_foot[..., None] * d  # (T, 3, 2)
        # Edge j against circle i: |a_j + s d_j - v_i| = c_i.
        f = a[:, :, None] - tri[:, None, :]  # (T, 3 edges, 3 circles, 2)
        bb = 2 * np.einsum("tji,tjki->tjk", d, f)
        cc = np.einsum("tjki,tjki->tjk", f, f) - ci[:, None, :] ** 2
        root = np.sqrt(bb * bb - 4 * dd[..., None] * cc)
        sgn = np.array([-1.0, 1.0])
        s_cut = (-bb[..., None] + sgn * root[..., None]) / (2 * dd[..., None, None])  # (T, 3, 3, 2)
        cuts = a[:, :, None, None] + s_cut[..., None] * d[:, :, None, None]  # (T, 3, 3, 2, 2)
        # The target pushed radially out of each disc (towards the centroid when it sits on the vertex).
        w = q[:, None] - tri
        n = np.hypot(w[..., 0], w[..., 1])
        w = np.where((n > 0)[..., None], w, tri.mean(axis=1, keepdims=True) - tri)
        n = np.maximum(np.hypot(w[..., 0], w[..., 1]), 1e-300)
        radial = tri + w * (ci / n)[..., None]  # (T, 3, 2)
        # Circle i against circle i + 1.
        vj = tri[:, [1, 2, 0]]
        cj = ci[:, [1, 2, 0]]
        dv = vj - tri
        dist = np.hypot(dv[..., 0], dv[..., 1])
        aa = (ci**2 - cj**2 + dist**2) / (2 * dist)
        h = np.sqrt(ci**2 - aa**2)
        u = dv / dist[..., None]
        mid = tri + aa[..., None] * u
        perp = np.stack([-u[..., 1], u[..., 0]], axis=-1)
        pair = mid[:, :, None] + sgn[:, None] * h[..., None, None] * perp[:, :, None]  # (T, 3, 2, 2)
    cand = np.concatenate([q[:, None], feet, cuts.reshape(t, 18, 2), radial, pair.reshape(t, 6, 2)], axis=1)
    ok = np.all(np.isfinite(cand), axis=2)
    length = np.sqrt(dd)
    with np.errstate(invalid="ignore"):
        for j in range(3):
            ok &= orient2d_float(a[:, None, j], b[:, None, j], cand) / np.maximum(length[:, None, j], 1e-300) \
                >= -1e-9 * scale[:, None]
        gx = cand[:, :, None, 0] - tri[:, None, :, 0]  # (T, K, 3)
        gy = cand[:, :, None, 1] - tri[:, None, :, 1]
        ok &= np.all(gx * gx + gy * gy >= (c * c)[:, None, :], axis=2)
    dq = np.nan_to_num(cand - q[:, None, :])
    d2 = np.where(ok, np.einsum("tki,tki->tk", dq, dq), np.inf)
    best = np.argmin(d2, axis=1)
    out = cand[np.arange(t), best].copy()
    out[~np.isfinite(d2[np.arange(t), best])] = np.nan
    return out


def segments_cross(p1, p2, q1, q2) -> np.ndarray:
    """Whether closed segments p1-p2 and q1-q2 share a point (touching and collinear overlap included).

    All arguments are (..., 2) arrays in m, broadcast together.
    """
    o1 = np.sign(orient2d(p1, p2, q1))
    o2 = np.sign(orient2d(p1, p2, q2))
    o3 = np.sign(orient2d(q1, q2, p1))
    o4 = np.sign(orient2d(q1, q2, p2))
    proper = (o1 * o2 <= 0) & (o3 * o4 <= 0)
    collinear = (o1 == 0) & (o2 == 0)
    p1, p2, q1, q2 = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (p1, p2, q1, q2)))
    lo_p, hi_p = np.minimum(p1, p2), np.maximum(p1, p2)
    lo_q, hi_q = np.minimum(q1, q2), np.maximum(q1, q2)
    overlap = np.all((lo_p <= hi_q) & (lo_q <= hi_p), axis=-1)
    return np.where(collinear, overlap, proper)
