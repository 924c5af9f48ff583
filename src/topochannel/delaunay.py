"""Delaunay triangulation by incremental insertion (Bowyer-Watson) with exact predicates, compiled.

The mesh's ``incremental`` backend. Points are inserted in a biased randomised order (BRIO: rounds of doubling
size, each along a Hilbert curve over the points' bounding box, from a fixed seed, so the result is reproducible);
each is found by a visibility walk from the last triangle made, the triangles whose circumcircle holds it (its
cavity: strictly, or on the circle where the tie rule below says so) are removed, and the cavity is filled by a
fan of triangles from the point to the cavity's boundary.
The hull needs no special case: each hull edge carries a "ghost" triangle, the edge and a vertex at infinity, which
stands for the half-plane beyond the edge; a point in that half-plane (or on the edge itself) is in the ghost's
circle, so points outside the hull are inserted as points inside are.

Every sign comes from the float filter and, where it cannot decide, from Shewchuk's expansions
(:mod:`topochannel.predicates`): the result is exactly Delaunay on the coordinates given. Where four points are
exactly co-circular, a point on a triangle's circle counts as inside it where the mesh's tie rule
(:func:`topochannel.kinetic.tie_flips`) would flip the edge it lies beyond: a symbolic perturbation, which gives the
one mesh :class:`topochannel.mesh.Mesh` settles every backend's to, whatever the insertion order; points on the
hull's edges are kept as vertices. Output in the form of
:class:`scipy.spatial.Delaunay`: counter-clockwise ``simplices`` and ``neighbors`` (the triangle across the edge
opposite each vertex, -1 at the hull).
"""

from __future__ import annotations

import numpy as np

from ._jit import jit, jit_inline
from .errors import MeshError
from .kinetic import _tie_flips
from .predicates import UNDECIDED, incircle_exact, incircle_filter, orient_sign_of, scratch
from .scene import read_floats

__all__ = ["triangulate", "insertion_order", "hilbert_order", "OK", "COLLINEAR", "DUPLICATE", "UNDECIDABLE", "LIMIT"]

OK = 0
COLLINEAR = 1  # every point lies on one line
DUPLICATE = 2  # two points coincide: ``info`` holds both indices
UNDECIDABLE = 3  # a sign the expansions cannot give (coordinates outside predicates.EXACT_RANGE)
LIMIT = 4  # a walk or a cavity passed its bound (a triangulation that is not Delaunay: a bug)

HILBERT_LEVELS = 12  # bits per axis of the Hilbert curve the points are sorted along (a 4096 x 4096 grid)
BRIO_SEED = 7_340_993  # of the random rounds of the insertion order: fixed, so that a point set always gives one
# mesh; not a small number, which points drawn for a test could share (the rounds would follow the points)
BRIO_FIRST = 256  # points in the first round, about: fewer than 2 * BRIO_FIRST points make one round


def _points(points) -> np.ndarray:
    """``points`` as a C-contiguous (N, 2) float64 array, else :class:`MeshError` naming what is wrong (one check
    of the shape and the type: the compiled kernels index by two columns)."""
    pts = read_floats(points, lambda what: MeshError(f"points {what}"))
    if pts.size == 0:  # no points, as [] reads
        pts = pts.reshape(0, 2)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise MeshError(f"points must be an (N, 2) array, got shape {pts.shape}")
    return np.ascontiguousarray(pts)


def hilbert_order(points: np.ndarray) -> np.ndarray:
    """Indices of ``points`` (N, 2) sorted along a Hilbert curve over their bounding box; points in one cell of
    the curve's grid keep their order.

    Parameters
    ----------
    points : (N, 2) array, m
        Finite. The curve's grid is :data:`HILBERT_LEVELS` bits per axis over the bounding box's longer side.

    Returns
    -------
    (N,) intp ndarray
        A permutation of 0..N-1; empty for N = 0.

    Raises
    ------
    MeshError
        For ``points`` that are not an (N, 2) array of real numbers.
    """
    pts = _points(points)
    return _hilbert_order(pts)


def _hilbert_order(pts: np.ndarray) -> np.ndarray:
    """:func:`hilbert_order` of checked points (a C-contiguous (N, 2) float64 array)."""
    return np.argsort(_hilbert_keys(pts, HILBERT_LEVELS)) if len(pts) else np.empty(0, dtype=np.intp)


def insertion_order(points: np.ndarray) -> np.ndarray:
    """Indices of ``points`` (N, 2) in the order they are inserted: each point falls in the last round with
    probability 1/2, in the one before with 1/4, and so on down to a first round of about :data:`BRIO_FIRST`
    points, and each round runs along the Hilbert curve.

    In Hilbert order alone, points in convex position (on a parabola, a circle) make every cavity large: 0.70 s
    for 20 000 points on a parabola against 0.024 s with the rounds, which cost nothing measurable on scattered
    points (the random rounds keep cavities small, the curve keeps walks short).

    Parameters
    ----------
    points : (N, 2) array, m
        Finite. Fewer than ``2 * BRIO_FIRST`` points make one round: :func:`hilbert_order`.

    Returns
    -------
    (N,) intp ndarray
        A permutation of 0..N-1, the same for the same points (the rounds are drawn from :data:`BRIO_SEED`).

    Raises
    ------
    MeshError
        For ``points`` that are not an (N, 2) array of real numbers.
    """
    return _insertion_order(_points(points))


def _insertion_order(pts: np.ndarray) -> np.ndarray:
    """:func:`insertion_order` of checked points (a C-contiguous (N, 2) float64 array)."""
    n = len(pts)
    last = int(np.log2(max(n / BRIO_FIRST, 1.0)))  # rounds after the first
    if last == 0:
        return _hilbert_order(pts)
    keys = _hilbert_keys(pts, HILBERT_LEVELS)  # unique, below 4**HILBERT_LEVELS * n
    u = np.random.default_rng(BRIO_SEED).random(n)
    from_last = np.minimum(np.floor(-np.log2(np.maximum(u, 1e-300))), last).astype(np.int64)
    rounds = from_last.max() - from_last
    return np.argsort(rounds * (4**HILBERT_LEVELS * n) + keys)


def triangulate(points: np.ndarray) -> tuple[int, np.ndarray, np.ndarray, tuple[int, int]]:
    """The Delaunay triangulation of ``points`` (N, 2) in m.

    Parameters
    ----------
    points : (N, 2) array, m
        Finite. Fewer than three points give :data:`COLLINEAR`.

    Returns
    -------
    status : int
        :data:`OK`, or what stopped it (:data:`COLLINEAR`, :data:`DUPLICATE`, :data:`UNDECIDABLE`, :data:`LIMIT`).
    simplices, neighbors : (T, 3) int64 arrays
        Counter-clockwise triangles and the triangle across each vertex's opposite edge (-1 at the hull); empty
        unless the status is OK.
    info : (int, int)
        For :data:`DUPLICATE`, the two coinciding points; else (-1, -1).

    Raises
    ------
    MeshError
        For ``points`` that are not an (N, 2) array of real numbers.
    """
    pts = _points(points)
    if len(pts) < 3:
        return COLLINEAR, np.empty((0, 3), np.int64), np.empty((0, 3), np.int64), (-1, -1)
    status, simp, nbr, i, j = _bowyer_watson(pts, _insertion_order(pts).astype(np.int64))
    return int(status), simp, nbr, (int(i), int(j))


def _hilbert_steps() -> np.ndarray:
    """The Hilbert curve two levels at a time, as a table: entry ``16 * state + 4 * x + y`` for the next two bits
    ``x`` and ``y`` of each coordinate (high bit first) is ``16 * state' + digits``.

    At each level the curve reads the bits (rx, ry) of the coordinates as the levels above have turned them, takes
    the digit (3 rx) xor ry, and where ry is 0 turns them again: swapped, and complemented where rx is 1. Those
    turns make up a group of four (swap and complement commute), so the state is two bits: 1 for swapped, 2 for
    complemented."""
    table = np.empty(64, dtype=np.int64)
    for state in range(4):
        for x in range(4):
            for y in range(4):
                st, digits = state, 0
                for shift in (1, 0):
                    bx, by = (x >> shift) & 1, (y >> shift) & 1
                    rx, ry = (by, bx) if st & 1 else (bx, by)
                    if st & 2:
                        rx, ry = rx ^ 1, ry ^ 1
                    digits = 4 * digits + ((3 * rx) ^ ry)
                    if ry == 0:
                        st ^= 1 | (2 if rx == 1 else 0)
                table[16 * state + 4 * x + y] = 16 * st + digits
    return table


_HILBERT_STEPS = _hilbert_steps()


@jit
def _hilbert_keys(p, levels):
    """Each point's index along the Hilbert curve of ``levels`` bits per axis over the points' bounding box, times
    N plus the point's own index (so that the keys are unique)."""
    n = p.shape[0]
    side = 1 << levels
    lo_x, lo_y = p[:, 0].min(), p[:, 1].min()
    span = max(p[:, 0].max() - lo_x, p[:, 1].max() - lo_y)
    scale = (side - 1) / span if span > 0 else 0.0
    steps = _HILBERT_STEPS
    keys = np.empty(n, dtype=np.int64)
    for k in range(n):
        x = min(int((p[k, 0] - lo_x) * scale), side - 1)
        y = min(int((p[k, 1] - lo_y) * scale), side - 1)
        d = 0
        state = levels & 1  # odd: a level of zero bits on top, which leaves the digits alone and the turn undone
        for shift in range(levels - 2 + (levels & 1), -1, -2):
            e = steps[16 * state + 4 * ((x >> shift) & 3) + ((y >> shift) & 3)]
            d = 16 * d + (e & 15)
            state = e >> 4
        keys[k] = d * n + k
    return keys


@jit_inline
def _in_circle(p, v, t, q, ghost, w):
    """Whether point ``q`` is inside triangle ``t``'s circle: strictly, or on it where :func:`_tie_inside` says
    so; 1 or 0, :data:`UNDECIDED` where no sign can be had. A ghost triangle (a, b, ghost) holds the open
    half-plane left of a -> b and the open segment a-b."""
    a, b, c = v[t, 0], v[t, 1], v[t, 2]
    if c == ghost:
        s = orient_sign_of(p, a, b, q, w)
        if s == UNDECIDED:
            return UNDECIDED
        if s != 0:
            return 1 if s > 0 else 0
        k = 0 if p[a, 0] != p[b, 0] else 1  # collinear: between a and b along an axis where they differ
        return 1 if min(p[a, k], p[b, k]) < p[q, k] < max(p[a, k], p[b, k]) else 0
    s = incircle_filter(p[a, 0], p[a, 1], p[b, 0], p[b, 1], p[c, 0], p[c, 1], p[q, 0], p[q, 1])
    if s == UNDECIDED:
        s = incircle_exact(p[a, 0], p[a, 1], p[b, 0], p[b, 1], p[c, 0], p[c, 1], p[q, 0], p[q, 1], w)
        if s == UNDECIDED:
            return UNDECIDED
    if s == 0:
        return _tie_inside(p, a, b, c, q, w)
    return 1 if s > 0 else 0


@jit_inline
def _tie_inside(p, a, b, c, q, w):
    """Whether ``q``, exactly on the circle of counter-clockwise triangle (a, b, c), counts as inside it: 1 or 0
    (:data:`UNDECIDED` where no sign can be had). ``q`` lies beyond one edge of the triangle, and the triangle
    gives way where :func:`topochannel.kinetic.tie_flips` would flip that edge, so that the mesh comes out with
    every co-circular tie broken as :class:`topochannel.mesh.Mesh` breaks them."""
    s = orient_sign_of(p, b, c, q, w)
    if s == UNDECIDED:
        return UNDECIDED
    if s < 0:
        return 1 if _tie_flips(a, b, c, q) else 0
    s = orient_sign_of(p, c, a, q, w)
    if s == UNDECIDED:
        return UNDECIDED
    if s < 0:
        return 1 if _tie_flips(b, c, a, q) else 0
    return 1 if _tie_flips(c, a, b, q) else 0


@jit_inline
def _walk(p, v, nbr, t, q, ghost, w, max_steps):
    """The triangle holding ``q`` (boundary included), by a visibility walk from ``t``: a real triangle, or the
    ghost of a hull edge ``q`` lies strictly beyond; -1 past ``max_steps``, -2 where a sign cannot be had."""
    if v[t, 2] == ghost:
        t = nbr[t, 2]
    for _ in range(max_steps):
        nxt = -1
        for k in range(3):
            s = orient_sign_of(p, v[t, (k + 1) % 3], v[t, (k + 2) % 3], q, w)
            if s == UNDECIDED:
                return -2
            if s < 0:
                nxt = nbr[t, k]
                break
        if nxt < 0:
            return t
        t = nxt
        if v[t, 2] == ghost:
            return t
    return -1


@jit
def _bowyer_watson(p, order):
    n = p.shape[0]
    ghost = n
    cap = 2 * n + 2
    v = np.empty((cap, 3), dtype=np.int64)
    nbr = np.empty((cap, 3), dtype=np.int64)
    none = np.empty((0, 3), dtype=np.int64)
    w = scratch()
    # The first triangle: the first two points and the next point off their line; the points skipped on the way
    # (collinear with the first two) are inserted right after it.
    i0, i1 = order[0], order[1]
    if p[i0, 0] == p[i1, 0] and p[i0, 1] == p[i1, 1]:
        return DUPLICATE, none, none, min(i0, i1), max(i0, i1)
    third = -1
    for k in range(2, n):
        s = orient_sign_of(p, i0, i1, order[k], w)
        if s == UNDECIDED:
            return UNDECIDABLE, none, none, -1, -1
        if s != 0:
            third = k
            break
    if third < 0:
        for k in range(2, n):  # a duplicate on the line is the more precise complaint
            for m in range(k):
                a, b = order[k], order[m]
                if p[a, 0] == p[b, 0] and p[a, 1] == p[b, 1]:
                    return DUPLICATE, none, none, min(a, b), max(a, b)
        return COLLINEAR, none, none, -1, -1
    a, b, c = i0, i1, order[third]
    if orient_sign_of(p, a, b, c, w) < 0:
        a, b = b, a
    # Triangle 0 = (a, b, c) and the ghosts across its edges: 1 across b-c, 2 across c-a, 3 across a-b.
    v[0, 0], v[0, 1], v[0, 2] = a, b, c
    v[1, 0], v[1, 1], v[1, 2] = c, b, ghost
    v[2, 0], v[2, 1], v[2, 2] = a, c, ghost
    v[3, 0], v[3, 1], v[3, 2] = b, a, ghost
    nbr[0, 0], nbr[0, 1], nbr[0, 2] = 1, 2, 3
    nbr[1, 0], nbr[1, 1], nbr[1, 2] = 3, 2, 0
    nbr[2, 0], nbr[2, 1], nbr[2, 2] = 1, 3, 0
    nbr[3, 0], nbr[3, 1], nbr[3, 2] = 2, 1, 0
    count = 4
    seq = np.empty(n - 3, dtype=np.int64)
    m = 0
    for k in range(2, n):
        if k != third:
            seq[m] = order[k]
            m += 1
    inside = np.zeros(cap, dtype=np.int64)  # stamp of the insertion whose cavity holds the triangle
    outside = np.zeros(cap, dtype=np.int64)  # stamp of the insertion that found it outside its cavity
    stack = np.empty(cap, dtype=np.int64)
    cavity = np.empty(cap, dtype=np.int64)
    edge_x = np.empty(cap, dtype=np.int64)
    edge_y = np.empty(cap, dtype=np.int64)
    edge_out = np.empty(cap, dtype=np.int64)
    edge_slot = np.empty(cap, dtype=np.int64)
    starts = np.empty(n + 1, dtype=np.int64)  # new triangle (x, y, q) by x, and by y
    ends = np.empty(n + 1, dtype=np.int64)
    last = 0
    for r in range(seq.shape[0]):
        q = seq[r]
        stamp = r + 1
        t = _walk(p, v, nbr, last, q, ghost, w, count + 8)
        if t == -2:
            return UNDECIDABLE, none, none, -1, -1
        if t < 0:
            return LIMIT, none, none, -1, -1
        if v[t, 2] != ghost:
            for k in range(3):
                u = v[t, k]
                if p[u, 0] == p[q, 0] and p[u, 1] == p[q, 1]:
                    return DUPLICATE, none, none, min(u, q), max(u, q)
        s = _in_circle(p, v, t, q, ghost, w)
        if s == UNDECIDED:
            return UNDECIDABLE, none, none, -1, -1
        if s != 1:
            return LIMIT, none, none, -1, -1
        # The cavity: triangles reached through triangles whose circles hold q; the edges to the others bound it.
        inside[t] = stamp
        stack[0] = t
        top = 1
        n_cav = 0
        n_edges = 0
        while top > 0:
            top -= 1
            t = stack[top]
            cavity[n_cav] = t
            n_cav += 1
            for k in range(3):
                u = nbr[t, k]
                if inside[u] == stamp:
                    continue
                if outside[u] != stamp:
                    s = _in_circle(p, v, u, q, ghost, w)
                    if s == UNDECIDED:
                        return UNDECIDABLE, none, none, -1, -1
                    if s == 1:
                        inside[u] = stamp
                        stack[top] = u
                        top += 1
                        continue
                    outside[u] = stamp
                edge_x[n_edges] = v[t, (k + 1) % 3]
                edge_y[n_edges] = v[t, (k + 2) % 3]
                edge_out[n_edges] = u
                for j in range(3):
                    if nbr[u, j] == t:
                        edge_slot[n_edges] = j
                n_edges += 1
        if n_edges != n_cav + 2 or count + 2 > cap:
            return LIMIT, none, none, -1, -1
        # The fan: one triangle (x, y, q) per boundary edge, in the cavity's slots and two new ones.
        for e in range(n_edges):
            slot = cavity[e] if e < n_cav else count + e - n_cav
            x, y = edge_x[e], edge_y[e]
            v[slot, 0], v[slot, 1], v[slot, 2] = x, y, q
            nbr[slot, 2] = edge_out[e]
            nbr[edge_out[e], edge_slot[e]] = slot
            starts[x] = slot
            ends[y] = slot
        count += 2
        for e in range(n_edges):
            slot = cavity[e] if e < n_cav else count - 2 + e - n_cav
            x, y = v[slot, 0], v[slot, 1]
            nbr[slot, 0] = starts[y]  # across y-q: the triangle that starts at y
            nbr[slot, 1] = ends[x]  # across q-x: the triangle that ends at x
            if x == ghost or y == ghost:  # keep the ghost vertex last: (ghost, y, q) -> (y, q, ghost) and so on
                r0 = 1 if x == ghost else 2
                a, b, c = v[slot, r0], v[slot, (r0 + 1) % 3], v[slot, (r0 + 2) % 3]
                na, nb, nc = nbr[slot, r0], nbr[slot, (r0 + 1) % 3], nbr[slot, (r0 + 2) % 3]
                v[slot, 0], v[slot, 1], v[slot, 2] = a, b, c
                nbr[slot, 0], nbr[slot, 1], nbr[slot, 2] = na, nb, nc
            last = slot
    # Real triangles, renumbered in slot order; ghosts become -1.
    index = np.full(count, -1, dtype=np.int64)
    real = 0
    for t in range(count):
        if v[t, 2] != ghost:
            index[t] = real
            real += 1
    simp = np.empty((real, 3), dtype=np.int64)
    out = np.empty((real, 3), dtype=np.int64)
    for t in range(count):
        r = index[t]
        if r >= 0:
            for k in range(3):
                simp[r, k] = v[t, k]
                out[r, k] = index[nbr[t, k]]
    return OK, simp, out, -1, -1
