"""Walls in a mesh: which triangle edges are boundary segments, or cross one that is not a mesh edge.

A wall is a node pair joined by a boundary segment. A triangle edge is blocked when it is a wall, or when it crosses a
wall that is not itself a mesh edge; a triangle that such a wall enters through a vertex lying on it and leaves
through the opposite edge is split by it. The edges a missing wall crosses are found by walking the mesh along the
wall from one end to the other; where the walk cannot go on, by a sweep pairing every edge with the walls by their
bounding boxes. Orientation signs come from the float filter or the expansions
(:func:`topochannel.predicates.orient_sign_of`); the few these cannot decide (coordinates beyond
:data:`topochannel.predicates.EXACT_RANGE`) are computed with exact integers, after the sweep.
"""

from __future__ import annotations

import operator

import numpy as np

from ._jit import jit
from .errors import MeshError
from .predicates import UNDECIDED, orient2d, orient_scratch, orient_sign_of
from .scene import read_floats, read_ids

__all__ = ["wall_blocking", "wall_keys", "MAX_WALL_PAIRS"]

MAX_WALL_PAIRS = 50_000_000  # (wall, edge) pairs examined, at most, for walls not mesh edges
_MAX_NODES = 3_037_000_499  # nodes at most for the keys lo * m + hi of wall_keys: m * m below 2**63


def wall_keys(walls: np.ndarray, m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The walls (W, 2) among ``m`` nodes without repeats: as sorted keys ``lo * m + hi``, as node pairs (W', 2),
    and where each node's run of keys starts (m + 1,), the three inputs :func:`wall_blocking` takes.

    Parameters
    ----------
    walls : (W, 2) int array
        Node pairs, either way round, ids in 0..m-1. A wall given twice, or both ways, is kept once.
    m : int
        The node count.

    Returns
    -------
    keys : (W',) int64 ndarray
        ``lo * m + hi`` of each distinct wall, ascending.
    pairs : (W', 2) int64 ndarray
        The same walls as (lo, hi) node pairs, in key order.
    first : (m + 1,) int64 ndarray
        The index in ``keys`` of the first key of node u's run (walls with ``lo = u``), for u in 0..m.

    Raises
    ------
    MeshError
        For ``m`` that is not an integer in [0, 3037000499] (the keys are 64-bit), or ``walls`` that are not (W, 2)
        integer node ids in [0, m) (an id past the nodes would make the key of another wall).
    """
    try:
        count = -1 if isinstance(m, (bool, np.bool_)) else operator.index(m)
    except TypeError:
        count = -1
    if not 0 <= count <= _MAX_NODES:
        raise MeshError(f"m must be a node count, an integer in [0, {_MAX_NODES}], got {m!r}")
    m = count
    w = np.asarray(walls)
    if w.size == 0 and w.dtype.kind in "biuf":
        w = w.astype(np.int64).reshape(0, 2)
    if w.ndim != 2 or w.shape[1] != 2 or w.dtype.kind not in "iu":
        raise MeshError(f"walls must be a (W, 2) array of integer node ids, got a {w.dtype} array of shape {w.shape}")
    if len(w) and not (w.min() >= 0 and w.max() < m):
        raise MeshError(f"walls must hold ids of the {m} nodes, in [0, {m}), got {w.min()}..{w.max()}")
    w = w.astype(np.int64, copy=False)
    # numpy's sort: walls along boundary rings come nearly sorted, on which numba's quicksort is slow.
    return _unique_keys(np.sort(np.minimum(w[:, 0], w[:, 1]) * m + np.maximum(w[:, 0], w[:, 1])), int(m))


@jit
def _unique_keys(k, m):
    """:func:`wall_keys` from the sorted keys ``k``: without repeats, as pairs, and each node's run start."""
    n = k.shape[0]
    keep = np.empty(n, dtype=np.int64)
    u = 0
    for r in range(n):
        if r == 0 or k[r] != k[r - 1]:
            keep[u] = k[r]
            u += 1
    keys = keep[:u].copy()
    pairs = np.empty((u, 2), dtype=np.int64)
    for r in range(u):
        pairs[r, 0] = keys[r] // m
        pairs[r, 1] = keys[r] % m
    runs = np.empty(m + 1, dtype=np.int64)  # as _key_runs: the first key at or past v * m, for each node v
    j = 0
    for v in range(m + 1):
        while j < u and keys[j] < v * m:
            j += 1
        runs[v] = j
    return keys, pairs, runs


def _key_runs(keys: np.ndarray, m: int) -> np.ndarray:
    """Where node u's run of ``keys`` (those with ``lo = u``) starts, for u in 0..m, (m + 1,)."""
    return np.searchsorted(keys, np.arange(m + 1, dtype=np.int64) * m)


def wall_blocking(points: np.ndarray, simplices: np.ndarray, neighbors: np.ndarray, walls: np.ndarray,
                  keys: np.ndarray, pairs: np.ndarray, first: np.ndarray | None = None
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Edge ``i`` of each triangle that is a wall or crosses one (T, 3), and each triangle split by a wall (T,).

    Parameters
    ----------
    points : (M, 2) array, m
    simplices, neighbors : (T, 3) int arrays
        A valid triangulation of the points, counter-clockwise, as :class:`topochannel.mesh.Mesh` holds (the
        walk along a wall relies on it; the sweep it falls back on where the walk cannot go on does not).
    walls : (W, 2) int array
        Node pairs, ids in 0..M-1 (not checked here: :class:`topochannel.mesh.Mesh` checks them). Only its length
        is read: none gives all False at once.
    keys : (W',) int64 array
    pairs : (W', 2) int64 array
        The walls without repeats, from :func:`wall_keys` with ``m = M``.
    first : (M + 1,) int64 array, optional
        The third output of :func:`wall_keys`; computed here if not given.

    Returns
    -------
    half : (T, 3) bool ndarray
        Edge ``i`` of triangle ``t`` is a wall or crosses one (both halves of an interior edge are marked).
    split : (T,) bool ndarray
        The triangle is entered by a wall through a vertex lying on it and left through the opposite edge.

    Raises
    ------
    MeshError
        When more than :data:`MAX_WALL_PAIRS` (wall, edge) pairs are to be examined: by the walk along the walls
        that are not mesh edges, or by the sweep where the walk cannot go on (each has that budget); where
        ``points`` is not an (M, 2) array of finite numbers, ``simplices`` not (T, 3) ids of the M nodes,
        ``neighbors`` not (T, 3) ids of the T triangles or -1, ``keys`` and ``pairs`` not what :func:`wall_keys`
        gives for M nodes (ascending keys ``lo * M + hi`` of pairs ``lo < hi``), or ``first`` not its runs (the
        compiled walk would read past the arrays).
    """
    pts = read_floats(points, lambda what: MeshError(f"points {what}"))
    if pts.ndim != 2 or pts.shape[1] != 2 or not np.isfinite(pts).all():
        raise MeshError(f"points must be an (M, 2) array of finite numbers, got shape {pts.shape}")
    m = len(pts)
    simp = read_ids(simplices, m, MeshError, "simplices", "nodes", (None, 3))
    nbr = read_ids(neighbors, len(simp), MeshError, "neighbors", "triangles or -1", (len(simp), 3), low=-1)
    if len(walls) == 0:
        return np.zeros((len(simp), 3), dtype=bool), np.zeros(len(simp), dtype=bool)
    pairs = read_ids(pairs, m, MeshError, "pairs", "nodes", (None, 2)).astype(np.int64, copy=False)
    keys = np.asarray(keys)
    if not (keys.shape == (len(pairs),) and keys.dtype.kind in "iu"
            and np.array_equal(keys, pairs[:, 0] * m + pairs[:, 1]) and (pairs[:, 0] < pairs[:, 1]).all()
            and (np.diff(keys) > 0).all()):
        raise MeshError(f"keys and pairs must be the walls without repeats that wall_keys(walls, {m}) gives: "
                        "ascending keys lo * M + hi of pairs lo < hi")
    keys = keys.astype(np.int64, copy=False)
    runs = _key_runs(keys, m)
    if first is not None and not np.array_equal(np.asarray(first), runs):
        raise MeshError(f"first must be the runs of the keys that wall_keys(walls, {m}) gives, ({m + 1},)")
    return _wall_blocking(pts, simp.astype(np.int64, copy=False), nbr.astype(np.int64, copy=False), walls, keys,
                          pairs, runs)


def _wall_blocking(points: np.ndarray, simplices: np.ndarray, neighbors: np.ndarray, walls: np.ndarray,
                   keys: np.ndarray, pairs: np.ndarray, first: np.ndarray | None = None
                   ) -> tuple[np.ndarray, np.ndarray]:
    """:func:`wall_blocking` of checked arrays (the mesh's own, and :func:`wall_keys` of its walls)."""
    if len(walls) == 0:
        return np.zeros((len(simplices), 3), dtype=bool), np.zeros(len(simplices), dtype=bool)
    simp = np.asarray(simplices, dtype=np.int64)
    nbr = np.asarray(neighbors, dtype=np.int64)
    pts = np.ascontiguousarray(points, dtype=float)
    if first is None:
        first = _key_runs(keys, len(pts))
    state, half, split, missing, crossings, on_walls = _wall_pass(pts, simp, nbr, keys, first, pairs,
                                                                  MAX_WALL_PAIRS)
    if state == _DONE:
        return half, split
    if state == _TOO_MANY:
        raise MeshError(f"{len(missing)} walls are not mesh edges (of {len(pairs)}); more than {MAX_WALL_PAIRS} "
                        "(wall, edge) pairs to examine")
    # Signs the compiled exact path cannot give (inputs outside EXACT_RANGE) are computed with integers, in place.
    for k in np.flatnonzero(crossings[:, 3] == UNDECIDED):
        w, t, i = crossings[k, :3]
        ea, eb = simp[t, (i + 1) % 3], simp[t, (i + 2) % 3]
        signs = [int(np.sign(orient2d(pts[x], pts[y], pts[z]))) if x >= 0 else 0
                 for x, y, z in _pair_triples(ea, eb, *missing[w])]
        crossings[k, 3] = _pair_verdict(pts, ea, eb, missing[w, 0], missing[w, 1], *signs)
    for k in np.flatnonzero(on_walls[:, 2] == UNDECIDED):
        w, r = on_walls[k, :2]
        on_walls[k, 2] = int(orient2d(pts[missing[w, 0]], pts[missing[w, 1]], pts[r]) == 0)
    _apply_crossings(simp, nbr, crossings, on_walls, half, split)
    return half, split


_DONE, _TOO_MANY, _UNDECIDED_LEFT, _WALK_LOST = 0, 1, 2, 3


@jit
def _wall_pass(pts, simp, nbr, keys, first, pairs, limit):
    """:func:`wall_blocking` in compiled code: the wall edges, then the walls that are not mesh edges (``missing``)
    against the edges by :func:`_walk_walls` (by :func:`_sweep_walls` where the walk cannot go on), and their
    crossings applied. Returns (state, half, split, missing, crossings, on_walls): state :data:`_DONE` (half and
    split final), :data:`_TOO_MANY` (past ``limit`` pairs), or :data:`_UNDECIDED_LEFT` (some signs need integers:
    the caller decides them and applies the crossings)."""
    half = np.zeros((simp.shape[0], 3), dtype=np.bool_)
    split = np.zeros(simp.shape[0], dtype=np.bool_)
    found = np.zeros(keys.shape[0], dtype=np.bool_)
    _mark_wall_edges(simp, keys, first, pts.shape[0], half, found)
    missing = pairs[~found]
    no_c, no_n = np.empty((0, 4), dtype=np.int64), np.empty((0, 3), dtype=np.int64)
    if missing.shape[0] == 0:
        return _DONE, half, split, missing, no_c, no_n
    # Walls that are not mesh edges: the edges that cross them, found by walking the mesh along each wall. Where
    # the walk cannot go on (a sign the expansions cannot give, or a mesh it cannot walk), every edge is paired
    # with the walls by bounding boxes (a sweep over the walls sorted by x) and decided by orientation signs.
    state, crossings, on_walls = _walk_walls(pts, simp, nbr, missing, limit)
    if state == _WALK_LOST:
        ok, crossings, on_walls = _sweep_walls(pts, simp, nbr, missing, limit)
        state = _DONE if ok else _TOO_MANY
    if state == _TOO_MANY:
        return _TOO_MANY, half, split, missing, no_c, no_n
    for k in range(crossings.shape[0]):
        if crossings[k, 3] == UNDECIDED:
            return _UNDECIDED_LEFT, half, split, missing, crossings, on_walls
    for k in range(on_walls.shape[0]):
        if on_walls[k, 2] == UNDECIDED:
            return _UNDECIDED_LEFT, half, split, missing, crossings, on_walls
    _apply_crossings(simp, nbr, crossings, on_walls, half, split)
    return _DONE, half, split, missing, crossings, on_walls


@jit
def _apply_crossings(simp, nbr, crossings, on_walls, half, split):
    """Block both halves of every edge that crosses a missing wall (``crossings`` rows (wall, triangle, edge,
    verdict) with verdict 1), and split the triangles that a missing wall enters through a node lying on it
    (``on_walls`` rows (wall, node, 1)) and leaves through the opposite edge."""
    t_count = simp.shape[0]
    crossing = set()
    for k in range(crossings.shape[0]):
        if crossings[k, 3] != 1:
            continue
        wall, t, i = crossings[k, 0], crossings[k, 1], crossings[k, 2]
        half[t, i] = True
        crossing.add((wall * t_count + t) * 3 + i)
        n = nbr[t, i]
        if n >= 0:
            for j in range(3):
                if nbr[n, j] == t:
                    half[n, j] = True
                    crossing.add((wall * t_count + n) * 3 + j)
    for k in range(on_walls.shape[0]):
        if on_walls[k, 2] != 1:
            continue
        wall, r = on_walls[k, 0], on_walls[k, 1]
        for t in range(t_count):
            for i in range(3):
                if simp[t, i] == r and (wall * t_count + t) * 3 + i in crossing:
                    split[t] = True


@jit
def _mark_wall_edges(simp, keys, first, m, half, found):
    """Mark the triangle edges whose node pair is a wall (``keys`` sorted ``lo * m + hi``, node u's run of them
    from ``first[u]``), and the walls found."""
    for t in range(simp.shape[0]):
        for i in range(3):
            u, v = simp[t, (i + 1) % 3], simp[t, (i + 2) % 3]
            lo, hi = min(u, v), max(u, v)
            for k in range(first[lo], first[lo + 1]):
                if keys[k] == lo * m + hi:
                    half[t, i] = True
                    found[k] = True


@jit
def _pair_triples(ea, eb, p, q):
    """Node-id triples whose orientations decide whether edge (ea, eb) crosses wall (p, q): for an edge sharing a
    node with the wall, (shared, edge's other, wall's other) then unused (-1) rows; else (ea, eb, p), (ea, eb, q),
    (p, q, ea), (p, q, eb)."""
    out = np.full((4, 3), -1, dtype=np.int64)
    if ea == p or ea == q or eb == p or eb == q:
        s = ea if (ea == p or ea == q) else eb
        out[0, 0], out[0, 1], out[0, 2] = s, (eb if s == ea else ea), (q if s == p else p)
    else:
        out[0, 0], out[0, 1], out[0, 2] = ea, eb, p
        out[1, 0], out[1, 1], out[1, 2] = ea, eb, q
        out[2, 0], out[2, 1], out[2, 2] = p, q, ea
        out[3, 0], out[3, 1], out[3, 2] = p, q, eb
    return out


@jit
def _pair_verdict(pts, ea, eb, p, q, o1, o2, o3, o4):
    """Whether edge (ea, eb) crosses wall (p, q), from the orientation signs of :func:`_pair_triples`: an edge that
    shares a node with the wall crosses it only by running along it (collinear, same side of the shared node); an
    edge that merely ends on the wall's line (one end on it, the other off it) does not cross it; otherwise the
    closed segments must meet (collinear overlap included)."""
    if ea == p or ea == q or eb == p or eb == q:
        s = ea if (ea == p or ea == q) else eb
        e_other = eb if s == ea else ea
        w_other = q if s == p else p
        dot = ((pts[e_other, 0] - pts[s, 0]) * (pts[w_other, 0] - pts[s, 0])
               + (pts[e_other, 1] - pts[s, 1]) * (pts[w_other, 1] - pts[s, 1]))
        return 1 if (o1 == 0 and dot > 0) else 0
    if (o3 == 0) != (o4 == 0):
        return 0
    if o1 == 0 and o2 == 0:
        overlap = True
        for k in range(2):
            if max(pts[ea, k], pts[eb, k]) < min(pts[p, k], pts[q, k]) or \
                    max(pts[p, k], pts[q, k]) < min(pts[ea, k], pts[eb, k]):
                overlap = False
        return 1 if overlap else 0
    return 1 if (o1 * o2 <= 0 and o3 * o4 <= 0) else 0


@jit
def _walk_walls(pts, simp, nbr, missing, limit):
    """The rows of :func:`_sweep_walls`, by walking the mesh from one end of each missing wall to the other: the
    edges the wall crosses (their first half, verdict 1) and the nodes strictly inside it, in time proportional to
    them instead of to the mesh.

    From a node s on the wall (its first end, then each node it passes through), the triangles around s are turned
    until one holds the wall's direction: an edge (s, r) running along the wall (r on it, ahead), or a triangle
    (s, a, b) with a right of the wall and b left of it, whose edge a-b the wall crosses. From there it crosses edge
    after edge, each leaving the triangle on the side its third node does not take, until that node is the far end
    or lies on the wall (the walk goes on from it). The signs are the exact orientations of the sweep, and every
    edge the sweep finds crossing (a transversal crossing, or a run along the wall) and every node strictly inside
    the wall lies on this path, so the rows are the sweep's (their order aside; the walk has no undecided rows,
    since it gives way where a sign needs integers). It relies on what :class:`topochannel.mesh.Mesh` holds: a
    valid counter-clockwise triangulation covering the hull, no node inside an edge. Returns (state, crossings,
    on_walls): state :data:`_DONE`, :data:`_TOO_MANY` (past ``limit`` pairs examined), or :data:`_WALK_LOST`
    where a sign needs integers or the walk leaves the mesh (then the caller sweeps)."""
    no_c, no_n = np.empty((0, 4), dtype=np.int64), np.empty((0, 3), dtype=np.int64)
    m = pts.shape[0]
    t_count = simp.shape[0]
    around = np.full(m, -1, dtype=np.int64)  # a triangle at each node
    for t in range(t_count):
        for j in range(3):
            around[simp[t, j]] = t
    w = orient_scratch()
    crossings = [(0, 0, 0, 0)]
    crossings.pop()
    on_walls = [(0, 0, 0)]
    on_walls.pop()
    count = 0
    for k in range(missing.shape[0]):
        p, q = missing[k, 0], missing[k, 1]
        dx, dy = pts[q, 0] - pts[p, 0], pts[q, 1] - pts[p, 1]
        s = p
        steps = 0
        while s != q:
            # Turn around s: counter-clockwise from a triangle at it, then clockwise where the hull stops the turn.
            t0 = around[s]
            t = t0
            turn = 0
            found = -1  # 0: an edge (s, r) along the wall; 1: triangle t, the wall leaving it through edge a-b
            r, e, right, left = -1, -1, -1, -1
            while True:
                count += 1
                steps += 1
                if count > limit:
                    return _TOO_MANY, no_c, no_n
                if steps > 2 * t_count + 2:
                    return _WALK_LOST, no_c, no_n
                j = 0 if simp[t, 0] == s else (1 if simp[t, 1] == s else 2)
                a, b = simp[t, (j + 1) % 3], simp[t, (j + 2) % 3]
                oa = orient_sign_of(pts, p, q, a, w)
                ob = orient_sign_of(pts, p, q, b, w)
                if oa == UNDECIDED or ob == UNDECIDED:
                    return _WALK_LOST, no_c, no_n
                for v, ov, opp in ((a, oa, (j + 2) % 3), (b, ob, (j + 1) % 3)):
                    if ov == 0 and found < 0:
                        ahead = (pts[v, 0] - pts[s, 0]) * dx + (pts[v, 1] - pts[s, 1]) * dy
                        if ahead == 0:  # underflow: the sweep tells
                            return _WALK_LOST, no_c, no_n
                        if ahead > 0:
                            found, r, e = 0, v, opp
                if found < 0 and oa < 0 and ob > 0:
                    found, e, right, left = 1, j, a, b
                if found >= 0:
                    break
                nt = nbr[t, (j + 1) % 3] if turn == 0 else nbr[t, (j + 2) % 3]
                if nt < 0 and turn == 0:
                    turn = 1
                    j0 = 0 if simp[t0, 0] == s else (1 if simp[t0, 1] == s else 2)
                    nt = nbr[t0, (j0 + 2) % 3]
                if nt < 0 or nt == t0:
                    return _WALK_LOST, no_c, no_n
                t = nt
            if found == 0:
                crossings.append(_first_half(nbr, k, t, e))
                s = r
            else:
                while True:  # across edge e of t, which runs from ``right`` (right of the wall) to ``left``
                    crossings.append(_first_half(nbr, k, t, e))
                    n = nbr[t, e]
                    count += 1
                    steps += 1
                    if n < 0 or count > limit or steps > 2 * t_count + 2:
                        return (_TOO_MANY if count > limit else _WALK_LOST), no_c, no_n
                    jn = 0 if nbr[n, 0] == t else (1 if nbr[n, 1] == t else 2)
                    c = simp[n, jn]
                    if c == q:
                        s = q
                        break
                    oc = orient_sign_of(pts, p, q, c, w)
                    if oc == UNDECIDED:
                        return _WALK_LOST, no_c, no_n
                    if oc == 0:
                        s = c
                        break
                    if oc > 0:
                        e = 0 if simp[n, 0] == left else (1 if simp[n, 1] == left else 2)  # out through right-c
                        left = c
                    else:
                        e = 0 if simp[n, 0] == right else (1 if simp[n, 1] == right else 2)  # through c-left
                        right = c
                    t = n
            if s != q:
                on = _inside_wall(pts, p, q, s, w)
                if on == UNDECIDED:
                    return _WALK_LOST, no_c, no_n
                if on == 1:
                    on_walls.append((k, s, 1))
    out_c, out_n = _row_arrays(crossings, on_walls)
    return _DONE, out_c, out_n


@jit
def _row_arrays(crossings, on_walls):
    """The crossing rows (wall, triangle, edge, verdict) and on-wall rows (wall, node, verdict), lists of tuples, as
    two int arrays."""
    out_c = np.empty((len(crossings), 4), dtype=np.int64)
    for k in range(len(crossings)):
        out_c[k, 0], out_c[k, 1], out_c[k, 2], out_c[k, 3] = crossings[k]
    out_n = np.empty((len(on_walls), 3), dtype=np.int64)
    for k in range(len(on_walls)):
        out_n[k, 0], out_n[k, 1], out_n[k, 2] = on_walls[k]
    return out_c, out_n


@jit
def _first_half(nbr, wall, t, i):
    """The crossing row (wall, triangle, edge, 1) of edge i of triangle t, by the edge's first half (the one of the
    lower triangle index, as the sweep tests it)."""
    n = nbr[t, i]
    if 0 <= n < t:
        for j in range(3):
            if nbr[n, j] == t:
                return wall, n, j, 1
    return wall, t, i, 1


@jit
def _sweep_walls(pts, simp, nbr, missing, limit):
    """Every undirected edge (its first half) against the missing walls whose bounding boxes meet its own, by a
    sweep over the walls sorted by x. Returns (False, ...) past ``limit`` such pairs; else True, the (wall, triangle,
    edge, verdict) rows whose edge crosses the wall (1) or needs integer signs to tell (:data:`UNDECIDED`), and the
    (wall, node, 1 or :data:`UNDECIDED`) rows of nodes strictly inside a wall. Every such node ends an edge whose
    box meets the wall's, so the edges' ends are the candidates. Nothing is stored per pair."""
    nw = missing.shape[0]
    lo0, hi0, lo1, hi1 = np.empty(nw), np.empty(nw), np.empty(nw), np.empty(nw)
    for k in range(nw):
        p, q = missing[k, 0], missing[k, 1]
        lo0[k], hi0[k] = min(pts[p, 0], pts[q, 0]), max(pts[p, 0], pts[q, 0])
        lo1[k], hi1[k] = min(pts[p, 1], pts[q, 1]), max(pts[p, 1], pts[q, 1])
    order = np.argsort(lo0)
    starts = lo0[order]
    widest = np.max(hi0 - lo0)
    # The box of all the walls: an edge whose box misses it meets none of them (most edges, where few walls are
    # missing), and is passed over without the search.
    all0, all1, all2, all3 = np.min(lo0), np.max(hi0), np.min(lo1), np.max(hi1)
    crossings = [(0, 0, 0, 0)]
    crossings.pop()
    on_walls = [(0, 0, 0)]
    on_walls.pop()
    seen = set()
    seen.add(-1)
    w = orient_scratch()
    o = np.zeros(4, dtype=np.int64)
    m = pts.shape[0]
    count = 0
    for t in range(simp.shape[0]):
        for i in range(3):
            n = nbr[t, i]
            if 0 <= n < t:
                continue
            ea, eb = simp[t, (i + 1) % 3], simp[t, (i + 2) % 3]
            ex0, ex1 = min(pts[ea, 0], pts[eb, 0]), max(pts[ea, 0], pts[eb, 0])
            ey0, ey1 = min(pts[ea, 1], pts[eb, 1]), max(pts[ea, 1], pts[eb, 1])
            if not (ex1 >= all0 and ex0 <= all1 and ey1 >= all2 and ey0 <= all3):
                continue
            # A wall reaching x >= ex0 starts at or after ex0 - widest; a margin covers that subtraction's rounding.
            k = np.searchsorted(starts, ex0 - widest - 1e-9 * (abs(ex0) + widest))
            while k < nw and starts[k] <= ex1:
                wall = order[k]
                k += 1
                if not (hi0[wall] >= ex0 and lo1[wall] <= ey1 and hi1[wall] >= ey0):
                    continue
                count += 1
                if count > limit:
                    return False, np.empty((0, 4), dtype=np.int64), np.empty((0, 3), dtype=np.int64)
                p, q = missing[wall, 0], missing[wall, 1]
                verdict = _crossing(pts, ea, eb, p, q, w, o)
                if verdict != 0:
                    crossings.append((wall, t, i, verdict))
                for r in (ea, eb):
                    on = _inside_wall(pts, p, q, r, w)
                    if on != 0 and wall * m + r not in seen:
                        seen.add(wall * m + r)
                        on_walls.append((wall, r, on))
    out_c, out_n = _row_arrays(crossings, on_walls)
    return True, out_c, out_n


@jit
def _crossing(pts, ea, eb, p, q, w, o):
    """Whether edge (ea, eb) crosses wall (p, q): 1, 0, or :data:`UNDECIDED` (integer signs needed). The signs of
    :func:`_pair_triples`, without its array: where the wall's two ends lie strictly on one side of the edge's line
    (most pairs whose boxes meet) the answer is 0 whatever the other two signs, and they are not computed."""
    if ea == p or ea == q or eb == p or eb == q:
        s = ea if (ea == p or ea == q) else eb
        o[0] = orient_sign_of(pts, s, eb if s == ea else ea, q if s == p else p, w)
        if o[0] == UNDECIDED:
            return UNDECIDED
        return _pair_verdict(pts, ea, eb, p, q, o[0], 0, 0, 0)
    for k in range(4):  # (ea, eb, p), (ea, eb, q), (p, q, ea), (p, q, eb)
        if k == 2 and o[0] * o[1] > 0:
            return 0  # _pair_verdict's answer for any o3, o4: it needs o1 * o2 <= 0, or o1 = o2 = 0
        x, y, z = (ea, eb, p) if k == 0 else ((ea, eb, q) if k == 1 else ((p, q, ea) if k == 2 else (p, q, eb)))
        o[k] = orient_sign_of(pts, x, y, z, w)
        if o[k] == UNDECIDED:
            return UNDECIDED
    return _pair_verdict(pts, ea, eb, p, q, o[0], o[1], o[2], o[3])


@jit
def _inside_wall(pts, p, q, r, w):
    """Whether node r lies strictly inside wall segment (p, q): 1, 0, or :data:`UNDECIDED`. Exact: a point on the
    wall's line lies between its ends exactly where it lies in their bounding box (and is neither end; nodes of a
    mesh do not coincide). A float test along the wall, as this once had, misses nodes within rounding of an end."""
    if r == p or r == q:
        return 0
    if not (min(pts[p, 0], pts[q, 0]) <= pts[r, 0] <= max(pts[p, 0], pts[q, 0])
            and min(pts[p, 1], pts[q, 1]) <= pts[r, 1] <= max(pts[p, 1], pts[q, 1])):
        return 0
    sign = orient_sign_of(pts, p, q, r, w)
    return 1 if sign == 0 else (UNDECIDED if sign == UNDECIDED else 0)
