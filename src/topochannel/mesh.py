"""Mesh: the Delaunay triangulation of node positions at one time, as flat index arrays.

Modelled on :class:`scipy.spatial.Delaunay`: ``simplices`` (T, 3) holds node indices of counter-clockwise
triangles, each starting at its lowest node id, ``neighbors`` (T, 3) the triangle across the edge opposite each vertex (-1 at the hull). Everything else
(edges, portal widths, blocked portals, opposite vertices) is derived on first use and cached.

Edge ``i`` of a triangle is the edge opposite its vertex ``i``: from vertex ``(i + 1) % 3`` to ``(i + 2) % 3``,
with the triangle on its left.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
from scipy.spatial import Delaunay, QhullError

from .errors import TopochannelError, check_option
from .geometry import nearest_clear_points, segments_cross
from .predicates import incircle_of_circle, orient2d, orient2d_exact, orient2d_float

__all__ = ["Mesh", "MeshError", "corner_nodes", "delaunay_contains", "BACKENDS"]

BACKENDS = ("scipy",)
_NEXT = np.array([1, 2, 0])
_PREV = np.array([2, 0, 1])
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
    o = orient2d_exact(a, b, c)
    if o == 0:
        return False
    if o < 0:
        b, c = c, b
    others = np.delete(points, nodes, axis=0)
    ins = incircle_of_circle(a, b, c, others)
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
                 backend: str = "scipy"):
        check_option("backend", backend, BACKENDS)
        self.points = np.asarray(points, dtype=float)
        self.radii = np.asarray(radii, dtype=float)
        self.walls = np.empty((0, 2), dtype=np.intp) if walls is None else np.asarray(walls, dtype=np.intp)
        bad = ~np.isfinite(self.points).all(axis=1)
        if bad.any():
            i = int(np.argmax(bad))
            raise MeshError(f"point {i} is not finite ({self.points[i].tolist()}): coordinates or predicted "
                            "positions overflow")
        # Qhull works on coordinates relative to the points' bounding-box centre: map frames (UTM, 1e6 m and more)
        # keep their precision.
        lo, hi = self.points.min(axis=0), self.points.max(axis=0)
        try:
            self._delaunay = Delaunay(self.points - 0.5 * (lo + hi))
        except (QhullError, ValueError) as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else "QhullError"
            raise MeshError(f"triangulation of {len(self.points)} points failed: {first}") from None
        simp = self._delaunay.simplices.astype(np.intp)
        nbr = self._delaunay.neighbors.astype(np.intp)
        p = self.points[simp]
        cw = orient2d_float(p[:, 0], p[:, 1], p[:, 2]) < 0
        simp[cw] = simp[cw][:, [0, 2, 1]]
        nbr[cw] = nbr[cw][:, [0, 2, 1]]
        self.simplices, self.neighbors = _canonical(simp, nbr)

    @property
    def n_triangles(self) -> int:
        return self.simplices.shape[0]

    def locate(self, points) -> np.ndarray:
        """Index of the triangle holding each point, -1 outside the mesh. ``points`` (P, 2) or (2,), m.

        A point on an edge or vertex shared by several triangles gets the lowest index among them.
        """
        pts = np.asarray(points, dtype=float)
        flat = pts.reshape(-1, 2)
        tri = self.points[self.simplices]  # (T, 3, 2)
        inside = np.ones((len(flat), len(tri)), dtype=bool)
        for i in range(3):
            a, b = tri[:, i], tri[:, (i + 1) % 3]
            o = orient2d_float(a[None], b[None], flat[:, None])
            inside &= o >= 0
        found = inside.any(axis=1)
        out = np.where(found, np.argmax(inside, axis=1), -1).astype(np.intp)
        return out.reshape(pts.shape[:-1])

    @cached_property
    def _sorted_simplices(self) -> np.ndarray:
        return np.sort(self.simplices, axis=1)

    def find_triangle(self, nodes) -> int:
        """Index of the triangle whose vertices are the three node ids ``nodes`` (any order); -1 if none."""
        key = np.sort(np.asarray(nodes, dtype=np.intp))
        hit = np.flatnonzero((self._sorted_simplices == key).all(axis=1))
        return int(hit[0]) if len(hit) else -1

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
        t = np.arange(self.n_triangles)[:, None]
        nbr = self.neighbors
        safe = np.where(nbr >= 0, nbr, 0)
        back = self.neighbors[safe] == t[:, :, None]  # (T, 3, 3): which slot of the neighbour points back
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
    def _wall_data(self) -> tuple[np.ndarray, np.ndarray]:
        """Blocked edges (E,), and for the walls that are not mesh edges: which edges cross each (Wm, E) and which
        nodes lie strictly inside each (Wm, M)."""
        edges = self.edges
        blocked = np.zeros(len(edges), dtype=bool)
        none = np.zeros((0, len(edges)), dtype=bool), np.zeros((0, len(self.points)), dtype=bool)
        if len(self.walls) == 0:
            return (blocked, *none)
        m = len(self.points)
        wl = np.sort(self.walls, axis=1)
        wkey = wl[:, 0] * m + wl[:, 1]
        ekey = edges[:, 0] * m + edges[:, 1]
        # ekey is sorted (np.unique made it): membership by binary search.
        pos = np.minimum(np.searchsorted(ekey, wkey), len(ekey) - 1)
        present = ekey[pos] == wkey
        blocked[pos[present]] = True
        missing = wl[~present]
        if len(missing) == 0:
            return (blocked, *none)
        if len(missing) * len(edges) > _MAX_WALL_PAIRS:
            raise MeshError(f"{len(missing)} walls are not mesh edges (of {len(wl)}); checking them against "
                            f"{len(edges)} edges is more than {_MAX_WALL_PAIRS} pairs")
        pts = self.points
        w0, w1 = pts[missing[:, 0]], pts[missing[:, 1]]  # (Wm, 2)
        e0, e1 = pts[edges[:, 0]], pts[edges[:, 1]]  # (E, 2)
        wlo, whi = np.minimum(w0, w1), np.maximum(w0, w1)
        elo, ehi = np.minimum(e0, e1), np.maximum(e0, e1)
        # Only pairs whose bounding boxes meet can cross; the exact predicates run on those alone.
        wi, ei = np.nonzero(np.all((wlo[:, None] <= ehi[None]) & (elo[None] <= whi[:, None]), axis=2))
        cross = np.zeros((len(missing), len(edges)), dtype=bool)
        shares = (edges[ei][:, :, None] == missing[wi][:, None, :]).any(axis=(1, 2))
        # An edge that shares a node with a missing wall crosses it only by running along it.
        for w, e in zip(wi[shares], ei[shares]):
            cross[w, e] = _overlaps_along(pts, edges[e], missing[w])
        wi, ei = wi[~shares], ei[~shares]
        if len(wi):
            c = segments_cross(e0[ei], e1[ei], w0[wi], w1[wi])
            o0 = np.sign(orient2d(w0[wi], w1[wi], e0[ei]))
            o1 = np.sign(orient2d(w0[wi], w1[wi], e1[ei]))
            # An edge that merely ends on a wall (one end on its line, the other off it) does not cross it.
            c &= ~((o0 == 0) ^ (o1 == 0))
            cross[wi, ei] = c
        blocked |= cross.any(axis=0)
        # Nodes strictly inside a missing wall segment (bounding-box candidates first).
        inside = np.zeros((len(missing), m), dtype=bool)
        wj, pj = np.nonzero(np.all((wlo[:, None] <= pts[None]) & (pts[None] <= whi[:, None]), axis=2))
        if len(wj):
            on_line = orient2d(w0[wj], w1[wj], pts[pj]) == 0
            d = w1[wj] - w0[wj]
            t = np.einsum("ij,ij->i", pts[pj] - w0[wj], d)
            inside[wj, pj] = on_line & (t > 0) & (t < np.einsum("ij,ij->i", d, d))
        return blocked, cross, inside

    @property
    def blocked_edges(self) -> np.ndarray:
        """Whether each edge of :attr:`edges` is a wall or crosses one, (E,) bool."""
        return self._wall_data[0]

    @cached_property
    def blocked(self) -> np.ndarray:
        """Whether edge ``i`` of each triangle is blocked by a wall, (T, 3) bool.

        A triangle that a wall enters through a vertex lying on it and leaves through the opposite edge is split
        by it: all three of its edges are blocked.
        """
        blocked_edges, cross, inside = self._wall_data
        tri = blocked_edges[self.triangle_edges]
        if inside.any():
            for w, p in zip(*np.nonzero(inside)):
                for t, i in zip(*np.nonzero(self.simplices == p)):
                    if cross[w, self.triangle_edges[t, i]]:
                        tri[t] = True
        return tri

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


def _canonical(simplices: np.ndarray, neighbors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotate each counter-clockwise triangle to start at its lowest node id (neighbours alongside), so that the
    same triangle reads the same whichever way the mesh was made."""
    cols = (np.argmin(simplices, axis=1)[:, None] + np.arange(3)) % 3
    rows = np.arange(len(simplices))[:, None]
    return simplices[rows, cols], neighbors[rows, cols]


def _overlaps_along(points: np.ndarray, edge: np.ndarray, wall: np.ndarray) -> bool:
    """Whether an edge that shares a node with a wall also runs along it (collinear, overlapping)."""
    shared = set(edge.tolist()) & set(wall.tolist())
    s = shared.pop()
    e_other = edge[0] if edge[1] == s else edge[1]
    w_other = wall[0] if wall[1] == s else wall[1]
    ps, pe, pw = points[s], points[e_other], points[w_other]
    if orient2d_exact(ps, pe, pw) != 0:
        return False
    return float(np.dot(pe - ps, pw - ps)) > 0
