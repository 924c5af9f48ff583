"""Mesh: the Delaunay triangulation of node positions at one time, as flat index arrays.

Modelled on :class:`scipy.spatial.Delaunay`: ``simplices`` (T, 3) holds node indices of counter-clockwise
triangles, each starting at its lowest node id; ``neighbors`` (T, 3) the triangle across the edge opposite each
vertex (-1 at the hull). Everything else (edges, portal widths, blocked portals, opposite vertices) is derived on
first use and cached. A mesh is made by Qhull, or from another mesh by a kinetic update (:meth:`Mesh.moved`).

Edge ``i`` of a triangle is the edge opposite its vertex ``i``: from vertex ``(i + 1) % 3`` to ``(i + 2) % 3``,
with the triangle on its left.
"""

from __future__ import annotations

import heapq
from functools import cached_property

import numpy as np
from scipy.spatial import Delaunay, QhullError

from ._jit import jit
from .certificates import _first_inside, _incircle_poly, workspace
from .errors import TopochannelError, check_option
from .geometry import _orient, nearest_clear_points
from .predicates import (
    _CCW_BOUND,
    _ICC_BOUND,
    _exact_incircle,
    incircle_of_circle,
    orient2d,
    orient2d_exact,
    orient2d_float,
    orient_sign,
)

__all__ = ["Mesh", "MeshError", "corner_nodes", "delaunay_contains", "BACKENDS"]

BACKENDS = ("scipy",)
_NEXT = np.array([1, 2, 0])
_PREV = np.array([2, 0, 1])
_FLIP_GUARD = 1e-9  # s per s of time: a flipped edge's next certificate is sought from this long after the flip
_EXACT_ROUNDS = 32  # flips decided by the exact in-circle sign, at most, per kinetic update
_MAX_WALL_PAIRS = 50_000_000  # (wall, edge) pairs tested at most for walls that are not mesh edges


class MeshError(TopochannelError):
    """The triangulation backend could not triangulate the points."""


def corner_nodes(area: np.ndarray, margin: float) -> np.ndarray:
    """Four static helper nodes outside the working area, (4, 2) in m.

    They keep the long collinear rows of boundary nodes off the convex hull, where they are degenerate for Qhull,
    and make every point of the area lie inside the mesh. They stand ``max(margin, 25% of the area's larger side)``
    outside each side of the area.
    """
    xmin, ymin, xmax, ymax = area
    m = max(float(margin), 0.25 * max(xmax - xmin, ymax - ymin))
    return np.array([[xmin - m, ymin - m], [xmax + m, ymin - m], [xmax + m, ymax + m], [xmin - m, ymax + m]])


def delaunay_contains(points: np.ndarray, nodes) -> bool | None:
    """Whether the Delaunay triangulation of ``points`` (M, 2) has the triangle of node ids ``nodes``, without
    triangulating: the three points are not collinear and their circumcircle holds none of the others (exact signs).

    Returns None when another point lies exactly on the circle: the triangulation is not unique there, and only
    the backend's own choice says.
    """
    nodes = np.asarray(nodes, dtype=np.intp)
    a, b, c = points[nodes]
    o = orient_sign(a[0], a[1], b[0], b[1], c[0], c[1])
    if o == _UNDECIDED:
        o = orient2d_exact(a, b, c)
    if o == 0:
        return False
    if o < 0:
        b, c = c, b
    ins = incircle_of_circle(a, b, c, points)
    ins[nodes] = -1.0  # the triangle's own vertices lie on its circle
    if (ins > 0).any():
        return False
    return None if (ins == 0).any() else True


class Mesh:
    """A Delaunay triangulation with the portal data a channel search needs.

    Parameters
    ----------
    points : (M, 2) array, m
        All node positions, helper nodes included.
    radii : (M,) array, m
    walls : (W, 2) int array, optional
        Node pairs joined by a boundary segment; every mesh edge that is such a pair, or that crosses one, is
        blocked.
    backend : str
        ``"scipy"`` (Qhull through :class:`scipy.spatial.Delaunay`).
    """

    def __init__(self, points: np.ndarray, radii: np.ndarray, walls: np.ndarray | None = None,
                 backend: str = "scipy", triangulation: tuple[np.ndarray, np.ndarray] | None = None):
        check_option("backend", backend, BACKENDS)
        self.points = np.asarray(points, dtype=float)
        self.radii = np.asarray(radii, dtype=float)
        self.walls = np.empty((0, 2), dtype=np.intp) if walls is None else np.asarray(walls, dtype=np.intp)
        self.backend = backend
        if triangulation is not None:
            simp, nbr = (np.asarray(a, dtype=np.intp) for a in triangulation)
            self.simplices, self.neighbors = _canonical(simp, nbr)
            return
        bad = ~np.isfinite(self.points).all(axis=1)
        if bad.any():
            i = int(np.argmax(bad))
            raise MeshError(f"point {i} is not finite ({self.points[i].tolist()}): coordinates or predicted "
                            "positions overflow")
        # Qhull works on coordinates relative to the points' bounding-box centre: map frames (UTM, 1e6 m and more)
        # keep their precision.
        lo, hi = self.points.min(axis=0), self.points.max(axis=0)
        try:
            tri = Delaunay(self.points - 0.5 * (lo + hi))
        except (QhullError, ValueError) as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else "QhullError"
            raise MeshError(f"triangulation of {len(self.points)} points failed: {first}") from None
        simp = tri.simplices.astype(np.intp)
        nbr = tri.neighbors.astype(np.intp)
        p = self.points[simp]
        cw = orient2d_float(p[:, 0], p[:, 1], p[:, 2]) < 0
        simp[cw] = simp[cw][:, [0, 2, 1]]
        nbr[cw] = nbr[cw][:, [0, 2, 1]]
        self.simplices, self.neighbors = _canonical(simp, nbr)

    def moved(self, base: np.ndarray, velocities: np.ndarray, t_from: float, t_to: float) -> Mesh | None:
        """The Delaunay mesh of the points ``base + velocities * t_to``, from this one (the mesh at ``t_from``) by
        edge flips in time order instead of a new triangulation: a kinetic update.

        Each edge with a moving node gets the first time its in-circle certificate fails (the exact root of its
        degree-4 polynomial, see :mod:`topochannel.certificates`); the earliest edge is flipped, the edges around it
        get new certificates, and so on up to ``t_to``; Lawson's flips at ``t_to`` then settle any edge the float
        filter left undecided, with the exact sign. Where four nodes are exactly co-circular the update keeps the
        diagonal it has, which a new triangulation may choose otherwise: both are Delaunay.

        Returns None (triangulate anew) where the hull's nodes move or a node would leave the hull, where a
        triangle turns over at ``t_to`` (a certificate lost to rounding), or where the flips pass their bound.

        Parameters
        ----------
        base : (M, 2) array, m
            Positions at time 0; this mesh's points are ``base + velocities * t_from``.
        velocities : (M, 2) array, m/s
        t_from, t_to : float, s
        """
        base = np.ascontiguousarray(base, dtype=float)
        vel = np.ascontiguousarray(velocities, dtype=float)
        simp = self.simplices.astype(np.int64)
        nbr = self.neighbors.astype(np.int64)
        ok = _kinetic_update(simp, nbr, base, vel, float(t_from), float(t_to), 20 * len(simp) + 100,
                             _FLIP_GUARD * max(1.0, abs(float(t_to))))
        if not ok:
            return None
        points = base + vel * t_to
        # Edges the float filter could not decide were kept: the exact sign decides them, one flip at a time, each
        # followed by Lawson's flips again.
        for _ in range(_EXACT_ROUNDS):
            flip = None
            for t, i in zip(*np.nonzero(_undecided_edges(simp, nbr, points))):
                a, b, c, d = simp[t, i], simp[t, (i + 1) % 3], simp[t, (i + 2) % 3], _opposite_one(simp, nbr, t, i)
                if _exact_incircle(points[a], points[b], points[c], points[d]) > 0:
                    flip = (int(t), int(i))
                    break
            if flip is None:
                moved = Mesh(points, self.radii, self.walls, self.backend, triangulation=(simp, nbr))
                if len(self.walls):
                    moved.__dict__["_wall_keys"] = self._wall_keys  # same nodes, same walls
                return moved
            _flip(simp, nbr, *flip)
            if _lawson(simp, nbr, points, 20 * len(simp) + 100) < 0:
                return None
        return None

    @property
    def n_triangles(self) -> int:
        return self.simplices.shape[0]

    def locate(self, points) -> np.ndarray:
        """Index of the triangle holding each point, -1 outside the mesh. ``points`` (P, 2) or (2,), m.

        A point on an edge or vertex shared by several triangles gets the lowest index among them.
        """
        pts = np.asarray(points, dtype=float)
        flat = np.ascontiguousarray(pts.reshape(-1, 2))
        out = _locate(self.points, self.simplices.astype(np.int64), flat).astype(np.intp)
        return out.reshape(pts.shape[:-1])

    def find_triangle(self, nodes) -> int:
        """Index of the triangle whose vertices are the three node ids ``nodes`` (any order); -1 if none."""
        a, b, c = sorted(int(v) for v in np.asarray(nodes, dtype=np.intp).ravel()[:3])
        return int(_find_triangle(self.simplices.astype(np.int64, copy=False), a, b, c))

    def triangle_points(self, tris=None, points: np.ndarray | None = None) -> np.ndarray:
        """Vertex positions (T, 3, 2) of triangles ``tris`` (default all), at ``points`` (default the mesh's)."""
        pts = self.points if points is None else points
        simp = self.simplices if tris is None else self.simplices[np.asarray(tris, dtype=np.intp)]
        return pts[simp]

    @cached_property
    def edges(self) -> np.ndarray:
        """Unique undirected edges (E, 2), lower node index first."""
        return self._edge_data[0]

    @cached_property
    def triangle_edges(self) -> np.ndarray:
        """Edge id (into :attr:`edges`) of edge ``i`` of each triangle, (T, 3)."""
        return self._edge_data[1]

    @cached_property
    def _edge_data(self):
        simp = self.simplices
        a = simp[:, _NEXT].ravel()
        b = simp[:, _PREV].ravel()
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        key = lo * len(self.points) + hi
        uniq, inv = np.unique(key, return_inverse=True)
        edges = np.stack([uniq // len(self.points), uniq % len(self.points)], axis=1)
        return edges, inv.reshape(simp.shape)

    @cached_property
    def opposite(self) -> np.ndarray:
        """Vertex of the neighbouring triangle across edge ``i`` that is not on that edge, (T, 3); -1 at the hull."""
        return self._opposite_rows(np.arange(self.n_triangles))

    def opposite_of(self, tris) -> np.ndarray:
        """The rows of :attr:`opposite` for triangles ``tris`` only, (K, 3): work in K, not in the mesh's size."""
        tris = np.asarray(tris, dtype=np.intp)
        if "opposite" in self.__dict__:
            return self.opposite[tris]
        return self._opposite_rows(tris)

    def _opposite_rows(self, tris: np.ndarray) -> np.ndarray:
        nbr = self.neighbors[tris]
        safe = np.where(nbr >= 0, nbr, 0)
        back = self.neighbors[safe] == tris[:, None, None]  # (K, 3, 3): which slot of the neighbour points back
        slot = np.argmax(back, axis=2)
        opp = self.simplices[safe, slot]
        return np.where(nbr >= 0, opp, -1)

    @cached_property
    def portal_nodes(self) -> tuple[np.ndarray, np.ndarray]:
        """Node indices (left, right) of the exit portal through every edge of every triangle, each (T, 3).

        Left and right are as seen by someone leaving the triangle through that edge.
        """
        return self.simplices[:, _PREV], self.simplices[:, _NEXT]

    def portal_ends(self, tris, sides) -> tuple[np.ndarray, np.ndarray]:
        """Node indices (left, right) of the exit portal through edge ``sides`` of triangles ``tris``."""
        tris = np.asarray(tris, dtype=np.intp)
        sides = np.asarray(sides, dtype=np.intp)
        left, right = self.portal_nodes
        return left[tris, sides], right[tris, sides]

    @cached_property
    def portal_widths(self) -> np.ndarray:
        """Clear width of edge ``i`` of each triangle, ``|p_a - p_b| - r_a - r_b``, (T, 3) in m."""
        a = self.simplices[:, _NEXT]
        b = self.simplices[:, _PREV]
        d = self.points[a] - self.points[b]
        return np.hypot(d[..., 0], d[..., 1]) - self.radii[a] - self.radii[b]

    @cached_property
    def _wall_keys(self) -> tuple[np.ndarray, np.ndarray]:
        """The walls without repeats, as sorted keys ``lo * M + hi`` and as node pairs (W, 2)."""
        m = len(self.points)
        keys = np.unique(self.walls.min(axis=1).astype(np.int64) * m + self.walls.max(axis=1))
        return keys, np.stack([keys // m, keys % m], axis=1)

    @cached_property
    def _wall_data(self) -> tuple[np.ndarray, np.ndarray]:
        """Edge ``i`` of each triangle that is a wall or crosses one (T, 3), and each triangle split by a wall that
        runs through one of its vertices and out through the opposite edge (T,)."""
        t_count = self.n_triangles
        half = np.zeros((t_count, 3), dtype=bool)
        split = np.zeros(t_count, dtype=bool)
        if len(self.walls) == 0:
            return half, split
        m = len(self.points)
        keys, wl = self._wall_keys
        simp = self.simplices.astype(np.int64)
        found = np.zeros(len(keys), dtype=np.bool_)
        _mark_wall_edges(simp, keys, m, half, found)
        missing = wl[~found]
        if len(missing) == 0:
            return half, split
        # Walls that are not mesh edges: the edges that cross them, each undirected edge tested once (by its first
        # half), bounding boxes first, then orientation signs; the few signs floats cannot decide are settled with
        # exact integers.
        if len(missing) * 3 * t_count > _MAX_WALL_PAIRS:
            raise MeshError(f"{len(missing)} walls are not mesh edges (of {len(wl)}); checking them against "
                            f"{3 * t_count} triangle edges is more than {_MAX_WALL_PAIRS} pairs")
        pts = self.points
        nbr = self.neighbors.astype(np.int64)
        missing = np.ascontiguousarray(missing, dtype=np.int64)
        wi, ti, si, status = _missing_wall_crossings(pts, simp, nbr, missing)
        for k in np.flatnonzero(status == _UNDECIDED):
            ids = _pair_triples(simp[ti[k], (si[k] + 1) % 3], simp[ti[k], (si[k] + 2) % 3], *missing[wi[k]])
            signs = [int(np.sign(orient2d(pts[x], pts[y], pts[z]))) if x >= 0 else 0 for x, y, z in ids]
            status[k] = _pair_verdict(pts, simp[ti[k], (si[k] + 1) % 3], simp[ti[k], (si[k] + 2) % 3],
                                      missing[wi[k], 0], missing[wi[k], 1], *signs)
        cross = status == 1
        hit_w, hit_t, hit_s = wi[cross], ti[cross], si[cross]
        half[hit_t, hit_s] = True
        twin = nbr[hit_t, hit_s]
        inner = twin >= 0
        twin_slot = _twin_slot(nbr, hit_t[inner], twin[inner])
        half[twin[inner], twin_slot] = True
        # A node strictly inside a missing wall, whose triangle's opposite edge that wall crosses: the wall splits
        # the triangle.
        crossing = set(zip(hit_w.tolist(), hit_t.tolist(), hit_s.tolist()))
        crossing |= set(zip(hit_w[inner].tolist(), twin[inner].tolist(), twin_slot.tolist()))
        wj, pj, on = _nodes_on_walls(pts, missing)
        for k in np.flatnonzero(on == _UNDECIDED):
            w0, w1 = pts[missing[wj[k], 0]], pts[missing[wj[k], 1]]
            on[k] = int(orient2d(w0, w1, pts[pj[k]]) == 0)
        for w, p in zip(wj[on == 1], pj[on == 1]):
            for t, i in zip(*np.nonzero(self.simplices == p)):
                if (int(w), int(t), int(i)) in crossing:
                    split[t] = True
        return half, split

    @property
    def blocked_edges(self) -> np.ndarray:
        """Whether each edge of :attr:`edges` is a wall or crosses one, (E,) bool."""
        out = np.zeros(len(self.edges), dtype=bool)
        out[self.triangle_edges[self._wall_data[0]]] = True
        return out

    @cached_property
    def blocked(self) -> np.ndarray:
        """Whether edge ``i`` of each triangle is blocked by a wall, (T, 3) bool.

        A triangle that a wall enters through a vertex lying on it and leaves through the opposite edge is split
        by it: all three of its edges are blocked.
        """
        half, split = self._wall_data
        return half | split[:, None]

    def clear_points(self, tris, target, clearance_extra: float, points: np.ndarray | None = None) -> np.ndarray:
        """Nearest points of triangles ``tris`` to ``target`` kept clear of each vertex's disc.

        The clearance from vertex ``v`` is ``radii[v] + clearance_extra``. See
        :func:`topochannel.geometry.nearest_clear_points`; NaN rows where no clear point exists.
        """
        tris = np.asarray(tris, dtype=np.intp)
        clr = self.radii[self.simplices[tris]] + clearance_extra
        return nearest_clear_points(self.triangle_points(tris, points), clr, target)

    def dual_positions(self, goal, clearance_extra: float) -> np.ndarray:
        """Dual-node positions by the Target Attraction Principle, (T, 2) in m.

        Each triangle's dual node is its point nearest to ``goal`` that keeps ``radius + clearance_extra`` from every
        vertex (the goal itself when it lies inside and clear); the centroid where no such point exists.
        """
        pts = self.clear_points(np.arange(self.n_triangles), goal, clearance_extra)
        empty = ~np.isfinite(pts[:, 0])
        if empty.any():
            pts[empty] = self.triangle_points(np.flatnonzero(empty)).mean(axis=1)
        return pts


@jit
def _orient_sign(ax, ay, bx, by, cx, cy):
    """Sign of orient2d in floating point, 0 where the error bound cannot decide."""
    left, right = (ax - cx) * (by - cy), (ay - cy) * (bx - cx)
    det = left - right
    bound = _CCW_BOUND * (abs(left) + abs(right))
    return 1 if det > bound else (-1 if det < -bound else 0)


@jit
def _incircle_sign(p, a, b, c, d):
    """Sign of incircle(p[a], p[b], p[c], p[d]) in floating point, 0 where the error bound cannot decide."""
    adx, ady = p[a, 0] - p[d, 0], p[a, 1] - p[d, 1]
    bdx, bdy = p[b, 0] - p[d, 0], p[b, 1] - p[d, 1]
    cdx, cdy = p[c, 0] - p[d, 0], p[c, 1] - p[d, 1]
    alift, blift, clift = adx * adx + ady * ady, bdx * bdx + bdy * bdy, cdx * cdx + cdy * cdy
    det = alift * (bdx * cdy - cdx * bdy) + blift * (cdx * ady - adx * cdy) + clift * (adx * bdy - bdx * ady)
    perm = ((abs(bdx * cdy) + abs(cdx * bdy)) * alift + (abs(cdx * ady) + abs(adx * cdy)) * blift
            + (abs(adx * bdy) + abs(bdx * ady)) * clift)
    bound = _ICC_BOUND * perm
    return 1 if det > bound else (-1 if det < -bound else 0)


@jit
def _all_upright(simp, p):
    for t in range(simp.shape[0]):
        a, b, c = simp[t, 0], simp[t, 1], simp[t, 2]
        if _orient_sign(p[a, 0], p[a, 1], p[b, 0], p[b, 1], p[c, 0], p[c, 1]) <= 0:
            return False
    return True


@jit
def _flip(simp, nbr, t, i):
    """Flip edge ``i`` of triangle ``t`` in place: triangles (a, b, c) and (d, c, b) become (a, b, d) and
    (a, d, c), keeping their indices."""
    n = nbr[t, i]
    a, b, c = simp[t, i], simp[t, (i + 1) % 3], simp[t, (i + 2) % 3]
    j = 0
    for k in range(3):
        if nbr[n, k] == t:
            j = k
    d = simp[n, j]
    n_ca, n_ab = nbr[t, (i + 1) % 3], nbr[t, (i + 2) % 3]
    n_bd, n_dc = nbr[n, (j + 1) % 3], nbr[n, (j + 2) % 3]
    simp[t, 0], simp[t, 1], simp[t, 2] = a, b, d
    nbr[t, 0], nbr[t, 1], nbr[t, 2] = n_bd, n, n_ab
    simp[n, 0], simp[n, 1], simp[n, 2] = a, d, c
    nbr[n, 0], nbr[n, 1], nbr[n, 2] = n_dc, n_ca, t
    if n_bd >= 0:
        for k in range(3):
            if nbr[n_bd, k] == n:
                nbr[n_bd, k] = t
    if n_ca >= 0:
        for k in range(3):
            if nbr[n_ca, k] == t:
                nbr[n_ca, k] = n


@jit
def _lawson(simp, nbr, p, max_flips):
    """Flip edges of a valid triangulation (in place) until every edge is locally Delaunay; the number of flips, or
    -1 where a sign is too close to call or ``max_flips`` is passed."""
    stack = []
    for t in range(simp.shape[0]):
        for i in range(3):
            if nbr[t, i] > t:
                stack.append((t, i))
    flips = 0
    while len(stack) > 0:
        t, i = stack.pop()
        n = nbr[t, i]
        if n < 0:
            continue
        a, b, c = simp[t, i], simp[t, (i + 1) % 3], simp[t, (i + 2) % 3]
        j = -1
        for k in range(3):
            if nbr[n, k] == t:
                j = k
        if j < 0 or simp[n, (j + 1) % 3] != c or simp[n, (j + 2) % 3] != b:
            return -1
        if _incircle_sign(p, a, b, c, simp[n, j]) <= 0:
            continue
        _flip(simp, nbr, t, i)
        stack.append((t, 0))
        stack.append((t, 2))
        stack.append((n, 0))
        stack.append((n, 1))
        flips += 1
        if flips > max_flips:
            return -1
    return flips


@jit
def _undecided_edges(simp, nbr, p):
    """Interior edges (T, 3) whose in-circle sign the float filter cannot decide."""
    out = np.zeros(simp.shape, dtype=np.bool_)
    for t in range(simp.shape[0]):
        for i in range(3):
            n = nbr[t, i]
            if n > t:
                d = _opposite_one(simp, nbr, t, i)
                out[t, i] = _incircle_sign(p, simp[t, i], simp[t, (i + 1) % 3], simp[t, (i + 2) % 3], d) == 0
    return out


@jit
def _opposite_one(simp, nbr, t, i):
    n = nbr[t, i]
    for k in range(3):
        if nbr[n, k] == t:
            return simp[n, k]
    return -1


@jit
def _inside_hull(simp, nbr, p, vel):
    """Whether the hull's nodes are static and every other node lies strictly inside each hull edge."""
    for t in range(simp.shape[0]):
        for i in range(3):
            if nbr[t, i] >= 0:
                continue
            b, c = simp[t, (i + 1) % 3], simp[t, (i + 2) % 3]
            if vel[b, 0] != 0 or vel[b, 1] != 0 or vel[c, 0] != 0 or vel[c, 1] != 0:
                return False
            for q in range(p.shape[0]):
                if q != b and q != c and _orient_sign(p[b, 0], p[b, 1], p[c, 0], p[c, 1], p[q, 0], p[q, 1]) <= 0:
                    return False
    return True


@jit
def _certificate(simp, nbr, base, vel, moving, t, i, start, t_to, coef, ws):
    """Time in [start, t_to] at which edge ``i`` of triangle ``t`` stops being Delaunay (its opposite vertex
    enters the triangle's circumcircle); inf if it does not, or if none of the four nodes moves."""
    a, b, c = simp[t, i], simp[t, (i + 1) % 3], simp[t, (i + 2) % 3]
    d = _opposite_one(simp, nbr, t, i)
    if not (moving[a] or moving[b] or moving[c] or moving[d]):
        return np.inf
    _incircle_poly(base[a, 0] + vel[a, 0] * start, base[a, 1] + vel[a, 1] * start, vel[a, 0], vel[a, 1],
                   base[b, 0] + vel[b, 0] * start, base[b, 1] + vel[b, 1] * start, vel[b, 0], vel[b, 1],
                   base[c, 0] + vel[c, 0] * start, base[c, 1] + vel[c, 1] * start, vel[c, 0], vel[c, 1],
                   base[d, 0] + vel[d, 0] * start, base[d, 1] + vel[d, 1] * start, vel[d, 0], vel[d, 1], coef)
    return start + _first_inside(coef, t_to - start, ws)


@jit
def _kinetic_update(simp, nbr, base, vel, t_from, t_to, max_flips, guard):
    """Kinetic Delaunay update in place: every edge's certificate failure time in (t_from, t_to] goes into a
    heap; the earliest edge is flipped and the four edges around it get new certificates (the new diagonal's from
    ``guard`` s after the flip, past the root it was made at). False where the result is not a valid Delaunay
    triangulation at ``t_to`` (then the caller triangulates anew)."""
    p_to = base + vel * t_to
    if not _inside_hull(simp, nbr, p_to, vel):
        return False
    moving = (vel[:, 0] != 0) | (vel[:, 1] != 0)
    stamp = np.zeros(simp.shape[0], dtype=np.int64)
    coef = np.empty(5)
    ws = workspace()
    heap = [(0.0, 0, 0, 0, 0, 0)]
    heap.pop()
    for t in range(simp.shape[0]):
        for i in range(3):
            if nbr[t, i] > t:
                tm = _certificate(simp, nbr, base, vel, moving, t, i, t_from, t_to, coef, ws)
                if tm <= t_to:
                    heap.append((tm, t, i, nbr[t, i], 0, 0))
    heapq.heapify(heap)
    flips = 0
    while len(heap) > 0:
        tm, t, i, n, st, sn = heapq.heappop(heap)
        if nbr[t, i] != n or stamp[t] != st or stamp[n] != sn:
            continue
        _flip(simp, nbr, t, i)
        stamp[t] += 1
        stamp[n] += 1
        flips += 1
        if flips > max_flips:
            return False
        # After the flip t = (a, b, d) and n = (a, d, c); edge 1 of t is the new diagonal.
        for k in range(5):
            tt, ii = ((t, 0), (t, 2), (n, 0), (n, 1), (t, 1))[k]
            m = nbr[tt, ii]
            if m < 0:
                continue
            start = tm + guard if k == 4 else tm
            if start >= t_to:
                continue
            tm2 = _certificate(simp, nbr, base, vel, moving, tt, ii, start, t_to, coef, ws)
            if tm2 <= t_to:
                heapq.heappush(heap, (tm2, tt, ii, m, stamp[tt], stamp[m]))
    # A certificate missed by rounding shows as a triangle turned over, or as an edge Lawson's flips still fix.
    if not _all_upright(simp, p_to):
        return False
    return _lawson(simp, nbr, p_to, max_flips) >= 0


def _canonical(simplices: np.ndarray, neighbors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotate each counter-clockwise triangle to start at its lowest node id (neighbours alongside), so that the
    same triangle reads the same whichever way the mesh was made."""
    cols = (np.argmin(simplices, axis=1)[:, None] + np.arange(3)) % 3
    rows = np.arange(len(simplices))[:, None]
    return simplices[rows, cols], neighbors[rows, cols]


@jit
def _find_triangle(simp, a, b, c):
    """First triangle whose sorted node ids are ``a <= b <= c``; -1 if none."""
    for t in range(simp.shape[0]):
        x, y, z = simp[t, 0], simp[t, 1], simp[t, 2]
        lo, hi = min(x, y, z), max(x, y, z)
        if lo == a and hi == c and x + y + z - lo - hi == b:
            return t
    return -1


@jit
def _locate(points, simp, q):
    """First triangle (counter-clockwise) holding each point of ``q``, boundary included; -1 where none does."""
    out = np.full(q.shape[0], -1, dtype=np.int64)
    for j in range(q.shape[0]):
        for t in range(simp.shape[0]):
            inside = True
            for i in range(3):
                a, b = simp[t, i], simp[t, (i + 1) % 3]
                if not _orient(points[a, 0], points[a, 1], points[b, 0], points[b, 1], q[j, 0], q[j, 1]) >= 0:
                    inside = False
                    break
            if inside:
                out[j] = t
                break
    return out


@jit
def _mark_wall_edges(simp, keys, m, half, found):
    """Mark the triangle edges whose node pair is a wall (``keys`` sorted ``lo * m + hi``), and the walls found."""
    for t in range(simp.shape[0]):
        for i in range(3):
            u, v = simp[t, (i + 1) % 3], simp[t, (i + 2) % 3]
            key = min(u, v) * m + max(u, v)
            k = np.searchsorted(keys, key)
            if k < len(keys) and keys[k] == key:
                half[t, i] = True
                found[k] = True


_UNDECIDED = 2  # an orientation sign the float tests cannot decide: settled with exact integers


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
def _sign_of(pts, x, y, z):
    return orient_sign(pts[x, 0], pts[x, 1], pts[y, 0], pts[y, 1], pts[z, 0], pts[z, 1])


@jit
def _missing_wall_crossings(pts, simp, nbr, missing):
    """Every (wall, triangle, edge) whose edge's first half meets a missing wall's bounding box and crosses it (1)
    or needs exact signs to tell (:data:`_UNDECIDED`)."""
    rows = [(0, 0, 0, 0)]
    rows.pop()
    for w in range(missing.shape[0]):
        p, q = missing[w, 0], missing[w, 1]
        lo0, hi0 = min(pts[p, 0], pts[q, 0]), max(pts[p, 0], pts[q, 0])
        lo1, hi1 = min(pts[p, 1], pts[q, 1]), max(pts[p, 1], pts[q, 1])
        for t in range(simp.shape[0]):
            for i in range(3):
                n = nbr[t, i]
                if 0 <= n < t:
                    continue
                ea, eb = simp[t, (i + 1) % 3], simp[t, (i + 2) % 3]
                if max(pts[ea, 0], pts[eb, 0]) < lo0 or min(pts[ea, 0], pts[eb, 0]) > hi0 or \
                        max(pts[ea, 1], pts[eb, 1]) < lo1 or min(pts[ea, 1], pts[eb, 1]) > hi1:
                    continue
                ids = _pair_triples(ea, eb, p, q)
                o = np.zeros(4, dtype=np.int64)
                undecided = False
                for k in range(4):
                    if ids[k, 0] >= 0:
                        o[k] = _sign_of(pts, ids[k, 0], ids[k, 1], ids[k, 2])
                        undecided |= o[k] == _UNDECIDED
                verdict = _UNDECIDED if undecided else _pair_verdict(pts, ea, eb, p, q, o[0], o[1], o[2], o[3])
                if verdict != 0:
                    rows.append((w, t, i, verdict))
    out = np.empty((len(rows), 4), dtype=np.int64)
    for k in range(len(rows)):
        out[k, 0], out[k, 1], out[k, 2], out[k, 3] = rows[k]
    return out[:, 0].copy(), out[:, 1].copy(), out[:, 2].copy(), out[:, 3].copy()


@jit
def _nodes_on_walls(pts, missing):
    """Nodes strictly inside each missing wall segment: (wall, node, 1 or :data:`_UNDECIDED`) triples."""
    rows = [(0, 0, 0)]
    rows.pop()
    for w in range(missing.shape[0]):
        p, q = missing[w, 0], missing[w, 1]
        dx, dy = pts[q, 0] - pts[p, 0], pts[q, 1] - pts[p, 1]
        for r in range(pts.shape[0]):
            if r == p or r == q:
                continue
            if not (min(pts[p, 0], pts[q, 0]) <= pts[r, 0] <= max(pts[p, 0], pts[q, 0])
                    and min(pts[p, 1], pts[q, 1]) <= pts[r, 1] <= max(pts[p, 1], pts[q, 1])):
                continue
            along = (pts[r, 0] - pts[p, 0]) * dx + (pts[r, 1] - pts[p, 1]) * dy
            if not (0 < along < dx * dx + dy * dy):
                continue
            sign = _sign_of(pts, p, q, r)
            if sign == 0 or sign == _UNDECIDED:
                rows.append((w, r, 1 if sign == 0 else _UNDECIDED))
    out = np.empty((len(rows), 3), dtype=np.int64)
    for k in range(len(rows)):
        out[k, 0], out[k, 1], out[k, 2] = rows[k]
    return out[:, 0].copy(), out[:, 1].copy(), out[:, 2].copy()


def _twin_slot(nbr: np.ndarray, tris: np.ndarray, twins: np.ndarray) -> np.ndarray:
    """Slot of each triangle ``tris[k]`` in the neighbour row of ``twins[k]``."""
    return np.argmax(nbr[twins] == tris[:, None], axis=1)
