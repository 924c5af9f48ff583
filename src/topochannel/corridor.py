"""A channel segment as a local planner's spatial constraint: its triangles at one time of its window.

The corridor is the free space the segment stands for: the union of its triangles, whose vertices are nodes moving
as the plan predicted them. A local planner takes it at the times it plans for, in the forms it can use: each
triangle as three half-planes (``A x <= b``, the convex pieces an MPC's constraints want), the portals it crosses
with their widths, or as shapely geometry, with the nodes' discs grown by the ego's clearance cut out. The funnel's
path (:mod:`topochannel.funnel`) is one way through it; the corridor is separate from the string pulling, as in
Recast/Detour.

How long the triangles hold: a channel-sequence segment's triangles are checked for events from the segment's start
to the ego's estimated arrival at each (method.md, Algorithm 1), so later in the window a triangle the ego has
passed may have flipped. The ego's own triangle is not checked (it leaves it at once); so a segment of one
triangle, whose start and goal it holds, is not checked at all, though its window lasts the walk to the goal. A
baseline's one segment spans the whole path on the present mesh's triangles, which the nodes' motion may flip, or
turn over, before its end. :attr:`Corridor.upright` says which triangles are still counter-clockwise at ``t``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from ._jit import jit
from .channel import Segment
from .config import is_finite_number, is_whole_number
from .errors import QueryError
from .predicates import orient2d
from .scene import check_time, read_floats, read_only_state

if TYPE_CHECKING:  # imported where used: shapely costs an import a planner need not pay
    import shapely

__all__ = ["Corridor", "segment_corridor", "segment_portals", "check_time", "MAX_QUAD_SEGS", "GEOMETRY_RANGE"]

MAX_QUAD_SEGS = 256  # segments per quarter circle of free_space's discs at most (10**7 took 45 s)
GEOMETRY_RANGE = 1e150  # m: coordinates past which polygon() and free_space() refuse (GEOS's products overflow)


def _frozen(a) -> np.ndarray:
    a = np.array(a)  # a copy: the corridor's arrays are its own, read-only
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class Corridor:
    """One channel segment's triangles at time ``t``.

    Attributes
    ----------
    segment : int
        Index of the segment in its plan.
    t : float, s after the present
    t_start, t_end : float, s after the present
        The segment's window; ``t`` lies in it.
    nodes : (K, 3) int ndarray
        Node ids of the triangles, in channel order (the first holds the segment's start at ``t_start``), each
        counter-clockwise at the time of the mesh the segment was found in.
    portals : (P, 2) int ndarray
        Node ids (left, right, as seen moving along the corridor at the mesh's time) of the edge each triangle
        shares with the next, P = K - 1.
    node_points : (M, 2) ndarray, m
        Every node's position at ``t``, indexed by node id (the scene's nodes, then the plan's four corner nodes).
    node_radii : (M,) ndarray, m
    start, subgoal : (2,) ndarray, m
        Where the segment begins and ends.

    All arrays are read-only copies.
    """

    segment: int
    t: float
    t_start: float
    t_end: float
    nodes: np.ndarray = field(repr=False)
    portals: np.ndarray = field(repr=False)
    node_points: np.ndarray = field(repr=False)
    node_radii: np.ndarray = field(repr=False)
    start: np.ndarray = field(repr=False)
    subgoal: np.ndarray = field(repr=False)

    __setstate__ = read_only_state

    @cached_property
    def vertices(self) -> np.ndarray:
        """The triangles' vertices at ``t``, (K, 3, 2) in m."""
        return _frozen(self.node_points[self.nodes])

    @cached_property
    def radii(self) -> np.ndarray:
        """The triangles' nodes' radii, (K, 3) in m."""
        return _frozen(self.node_radii[self.nodes])

    @cached_property
    def portal_points(self) -> np.ndarray:
        """The portals' ends at ``t``, (P, 2, 2) in m: ``portal_points[p, 0]`` the left one."""
        return _frozen(self.node_points[self.portals])

    @cached_property
    def portal_radii(self) -> np.ndarray:
        """The portals' nodes' radii, (P, 2) in m."""
        return _frozen(self.node_radii[self.portals])

    @cached_property
    def _box(self) -> tuple[np.ndarray, np.ndarray]:
        """The triangles' bounding box at ``t``: lower and upper corners, m."""
        v = self.vertices.reshape(-1, 2)
        return v.min(axis=0), v.max(axis=0)

    @cached_property
    def _turn(self) -> np.ndarray:
        """Each triangle's orientation at ``t``: 1 counter-clockwise, -1 clockwise, 0 flat (exact signs), (K,)."""
        v = self.vertices
        return _frozen(np.sign(orient2d(v[:, 0], v[:, 1], v[:, 2])))

    @cached_property
    def upright(self) -> np.ndarray:
        """Whether each triangle is still counter-clockwise at ``t`` (exact sign), (K,) bool. A triangle that is
        not has turned over or is flat: the nodes' motion has carried it past the time its mesh holds."""
        return _frozen(self._turn > 0)

    def portal_widths(self) -> np.ndarray:
        """Width of each portal at ``t``, (P,) in m: the distance between its nodes less their radii (a portal is
        passable for an ego of width ``w`` with padding ``d`` where this is at least ``w + 2 d``).

        Returns
        -------
        (P,) ndarray of float64, m
            Negative where the two discs overlap; empty for a corridor of one triangle.
        """
        d = self.portal_points[:, 0] - self.portal_points[:, 1]
        return np.hypot(d[:, 0], d[:, 1]) - self.portal_radii.sum(axis=1)

    def halfplanes(self) -> tuple[np.ndarray, np.ndarray]:
        """Each triangle as three half-planes: a point ``x`` is in triangle ``k`` where ``A[k] @ x <= b[k]``.

        A triangle turned over at ``t`` gets the half-planes of the points it covers; a flat one (its three
        vertices on a line, exact test) covers none: its rows are ``0 x <= -1``.

        Returns
        -------
        A : (K, 3, 2) ndarray, dimensionless
            Outward unit normals of the triangles' edges (edge ``i`` runs from vertex ``i`` to vertex ``i + 1``).
        b : (K, 3) ndarray, m
        """
        v, sign = self.vertices, self._turn
        e = np.roll(v, -1, axis=1) - v  # edge i: vertex i -> vertex i + 1
        n = np.stack([e[..., 1], -e[..., 0]], axis=-1) * sign[:, None, None]  # outward: the edge turned clockwise
        length = np.hypot(n[..., 0], n[..., 1])
        flat = sign == 0
        length[flat] = 1.0
        n = n / length[..., None]
        b = np.einsum("kij,kij->ki", n, v)
        b[flat] = -1.0
        return n, b

    def contains(self, points: ArrayLike, tol: float = 1e-9) -> np.ndarray:
        """Whether each point lies in one of the triangles, each half-plane loosened by ``tol`` m, (M,) bool (a flat
        triangle holds none).

        Parameters
        ----------
        points : (M, 2) or (2,) array_like, m
        tol : float, m
            >= 0.

        Returns
        -------
        (M,) ndarray of bool
            One entry per point: (1,) for a single point (2,).

        Raises
        ------
        QueryError
            For points that are not (M, 2) finite numbers (text, such as ``["1", "2"]``, is not), or a tolerance
            that is not a finite number >= 0.
        """
        p = np.atleast_2d(read_floats(points, lambda what: QueryError(f"points {what}, (M, 2) in m")))
        if p.ndim != 2 or p.shape[1] != 2:
            raise QueryError(f"points must be (M, 2), got shape {np.shape(points)}")
        if not np.isfinite(p).all():
            raise QueryError(f"points must be finite; row {int(np.flatnonzero(~np.isfinite(p).all(1))[0])} "
                                     f"is {p[~np.isfinite(p).all(1)][0].tolist()}")
        if not (is_finite_number(tol) and tol >= 0):
            raise QueryError(f"tol={tol!r} must be a finite number >= 0 (m)")
        A, b = self.halfplanes()
        inside = (np.einsum("kij,mj->mki", A, p) - b[None] <= tol).all(axis=2)
        return (inside & (self._turn != 0)[None]).any(axis=1)  # however loose the tolerance, a flat one holds none

    def polygon(self) -> shapely.Geometry:
        """The union of the triangles as a shapely geometry (a Polygon where the triangles are upright, each
        sharing an edge with the next; flat ones, which hold no point, are left out, and where all are, it is
        empty).

        Made on the first call, then kept (the same object each call).

        Returns
        -------
        shapely.Geometry, m

        Raises
        ------
        QueryError
            Where the triangles reach past :data:`GEOMETRY_RANGE` (nodes predicted that far): GEOS's products of
            coordinates would overflow.
        """
        return self._polygon

    def _in_range(self, far: float, what: str) -> None:
        if not far <= GEOMETRY_RANGE:
            raise QueryError(f"segment {self.segment}'s corridor at t={self.t!r}: its {what} reach {far:.3g} m from "
                             f"the origin, past the {GEOMETRY_RANGE:g} m that shapely's geometry holds without "
                             "overflow")

    @cached_property
    def _polygon(self):
        import shapely

        self._in_range(float(np.abs(self.vertices).max(initial=0.0)), "triangles")
        return shapely.union_all(shapely.polygons(self.vertices[self._turn != 0]))

    def discs(self, clearance: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The nodes whose disc, grown by ``clearance``, reaches into the corridor at ``t``: the circle constraints
        ``|x - centre| >= radius`` that an MPC adds to the half-planes (:meth:`halfplanes`), the corridor's own
        nodes and their neighbours alike.

        Parameters
        ----------
        clearance : float, m
            The ego's radius plus its safety padding.

        Returns
        -------
        ids : (D,) int ndarray
            Node ids, increasing. A node whose grown radius is 0 (radius and clearance 0) reaches nowhere and is
            left out, as is one predicted past the floats.
        centres : (D, 2) ndarray, m
        radii : (D,) ndarray, m
            Each node's radius plus ``clearance``.

        Raises
        ------
        QueryError
            For a clearance that is not a finite number >= 0.
        """
        import shapely

        if not (is_finite_number(clearance) and clearance >= 0):
            raise QueryError(f"clearance={clearance!r} must be a finite number >= 0 (m)")
        lo, hi = self._box
        x, y = self.node_points[:, 0], self.node_points[:, 1]
        with np.errstate(over="ignore", invalid="ignore"):
            grown = self.node_radii + clearance
            # The nodes in the corridor's box grown by their discs, then those whose disc meets the corridor. A node
            # predicted past the floats is in no box (its comparisons are false), and is left out.
            # The differences as shapely's distance takes them, so that the box keeps every disc it counts in.
            near = np.flatnonzero((grown > 0) & (lo[0] - x < grown) & (x - hi[0] < grown) & (lo[1] - y < grown)
                                  & (y - hi[1] < grown))
        # A disc reaches in where its centre is nearer than its radius to a triangle that is not flat (the distance
        # to the union of closed triangles is the least of theirs). The compiled distances decide where they are
        # clear of the radius by far; the few within a rounding of it go to shapely's distances to the triangles.
        # (Distances to the shapely union, which costs some 20 us a triangle, took 4 ms for a long corridor's
        # discs; and the union drops slivers whose area rounds away, with the discs that reach only them.)
        pts = self.node_points[near]
        solid = self._turn != 0
        sure = _reach(self.vertices, solid, pts[:, 0], pts[:, 1], grown[near], _REACH_TOL)
        ask = np.flatnonzero(sure < 0)
        if ask.size:
            # A node is asked about only for a triangle of its own scale, whose distance GEOS measures; it may
            # overflow, with a warning, on another triangle past 1e150 m, which then only counts for more.
            tris = shapely.polygons(self.vertices[solid])
            with np.errstate(over="ignore", invalid="ignore"):
                d = shapely.distance(tris[None, :], shapely.points(pts[ask])[:, None])
            sure[ask] = np.fmin.reduce(d, axis=1) < grown[near[ask]]
        near = near[sure > 0]
        return near, self.node_points[near], grown[near]

    def free_space(self, clearance: float, quad_segs: int = 16) -> shapely.Geometry:
        """Where the ego's centre may be at ``t``: the corridor less the disc of every node that reaches into it
        (:meth:`discs`), grown by ``clearance``.

        Parameters
        ----------
        clearance : float, m
            The ego's radius plus its safety padding.
        quad_segs : int
            Segments per quarter circle of each disc (the discs' polygons lie inside the circles).

        Returns
        -------
        shapely Polygon or MultiPolygon (empty where nothing is left), m

        Raises
        ------
        QueryError
            For a clearance that is not a finite number >= 0, ``quad_segs`` not a whole number from 1 to
            :data:`MAX_QUAD_SEGS`, or triangles or discs that reach past :data:`GEOMETRY_RANGE`.
        """
        import shapely

        if not is_whole_number(quad_segs) or not 1 <= quad_segs <= MAX_QUAD_SEGS:
            raise QueryError(f"quad_segs={quad_segs!r} must be a whole number from 1 to {MAX_QUAD_SEGS}")
        _, c, grown = self.discs(clearance)
        # A disc beyond twice the distance to the box's farthest corner covers the box, as one of that size does
        # (its polygon's inner radius is at least cos(pi / 4) of it): so it is cut, not one of 1e300 m.
        lo, hi = self._box
        far = np.hypot(np.maximum(np.abs(c[:, 0] - lo[0]), np.abs(c[:, 0] - hi[0])),
                       np.maximum(np.abs(c[:, 1] - lo[1]), np.abs(c[:, 1] - hi[1])))
        size = np.minimum(grown, 2.0 * far + 1.0)
        polygon = self._polygon
        self._in_range(float((np.abs(c).max(axis=1, initial=0.0) + size).max(initial=0.0)), "discs")
        cut = shapely.buffer(shapely.points(c), size, quad_segs=int(quad_segs))
        return shapely.difference(polygon, shapely.union_all(cut))


_REACH_TOL = 1e-9
"""Relative distance from a disc's edge within which :func:`_reach` leaves the verdict to shapely."""


@jit
def _reach(v, use, px, py, grown, tol):
    """Whether each disc (centre ``px, py``, radius ``grown``) reaches into the triangles ``v`` (K, 3, 2) with
    ``use``: 1 where its centre is nearer than ``grown`` to one by more than ``tol`` of the coordinates' and the
    radius's scale, 0 where it is farther from every one by more than that, -1 between (int8, (D,))."""
    out = np.zeros(px.shape[0], dtype=np.int8)
    for i in range(px.shape[0]):
        x, y, r = px[i], py[i], grown[i]
        best = np.inf
        for k in range(v.shape[0]):
            if not use[k]:
                continue
            ax, ay, bx, by, cx, cy = v[k, 0, 0], v[k, 0, 1], v[k, 1, 0], v[k, 1, 1], v[k, 2, 0], v[k, 2, 1]
            scale = 1.0 + r + max(abs(x), abs(y), abs(ax), abs(ay), abs(bx), abs(by), abs(cx), abs(cy))
            # Too far from the triangle's box to matter: the box's distance is at most the triangle's.
            gx = max(min(ax, bx, cx) - x, x - max(ax, bx, cx), 0.0)
            gy = max(min(ay, by, cy) - y, y - max(ay, by, cy), 0.0)
            if gx > r + tol * scale or gy > r + tol * scale or np.hypot(gx, gy) >= best:
                continue
            d = _triangle_distance(x, y, ax, ay, bx, by, cx, cy, gx == 0 and gy == 0)
            best = min(best, d)
            # Past 1e150 m GEOS's squares overflow, and its distances with them: the verdict is this one's.
            band = tol * scale if scale < 1e150 else 0.0
            if best < r - band:
                out[i] = 1
                break
            if best <= r + band:
                out[i] = -1 if band > 0 else 0  # without a band, best == r: not nearer than the radius
    return out


@jit
def _triangle_distance(x, y, ax, ay, bx, by, cx, cy, in_box):
    """Distance from (x, y) to the closed triangle a b c of either orientation, m (0 inside); ``in_box``: whether the
    point lies in the triangle's bounding box."""
    edges = min(_segment_distance(x, y, ax, ay, bx, by), _segment_distance(x, y, bx, by, cx, cy),
                _segment_distance(x, y, cx, cy, ax, ay))
    if not in_box:
        return edges  # outside the box: a sliver's rounded signs could agree far along its line
    d1 = (bx - ax) * (y - ay) - (by - ay) * (x - ax)
    d2 = (cx - bx) * (y - by) - (cy - by) * (x - bx)
    d3 = (ax - cx) * (y - cy) - (ay - cy) * (x - cx)
    if (d1 >= 0 and d2 >= 0 and d3 >= 0) or (d1 <= 0 and d2 <= 0 and d3 <= 0):
        return 0.0
    return edges


@jit
def _segment_distance(x, y, ax, ay, bx, by):
    """Distance from (x, y) to the segment a b, m; by its unit direction, so no square overflows far out."""
    length = np.hypot(bx - ax, by - ay)
    if length == 0:
        return np.hypot(x - ax, y - ay)
    ux, uy = (bx - ax) / length, (by - ay) / length
    s = min(max((x - ax) * ux + (y - ay) * uy, 0.0), length)
    return np.hypot(x - (ax + s * ux), y - (ay + s * uy))


def segment_corridor(segment: Segment, index: int, points: np.ndarray, velocities: np.ndarray, radii: np.ndarray,
                     t: float | None = None) -> Corridor:
    """The corridor of ``segment`` at time ``t``, its nodes moved linearly from the present.

    Parameters
    ----------
    segment : Segment
    index : int
        The segment's index in its plan.
    points : (M, 2) ndarray, m
        Every node's present position, indexed by node id.
    velocities : (M, 2) ndarray, m/s
        The velocities the plan predicted with.
    radii : (M,) ndarray, m
    t : float, optional, s after the present
        In the segment's window ``[t_start, t_end]``; default the time of the mesh the segment was found in (where
        that lies past a window cut short by the horizon, the window's end).

    Returns
    -------
    Corridor
        Of read-only copies of the arrays.

    Raises
    ------
    QueryError
        If ``t`` is not a finite number in the window, or a node of the segment's triangles is predicted past the
        floats at ``t``; for a ``segment`` that is not a :class:`~topochannel.channel.Segment`, an ``index`` that is
        not an integer >= 0, ``points`` that are not finite (M, 2) numbers holding the segment's nodes,
        ``velocities`` not finite and shaped like them or ``radii`` not finite numbers >= 0, one per point, naming
        the argument (were Python's AttributeError, numpy's broadcast and type errors, short radii taken).
    """
    if not isinstance(segment, Segment):
        raise QueryError(f"segment must be a Segment (one of a plan's segments), got {type(segment).__name__}")
    if not is_whole_number(index) or index < 0:
        raise QueryError(f"index must be the segment's index in its plan, an integer >= 0, got {index!r}")
    points = read_floats(points, lambda what: QueryError(f"points {what}"))
    flat = points.ndim != 2 or points.shape[1] != 2
    if flat or not np.isfinite(points).all():
        raise QueryError(f"points must be a finite (M, 2) array, every node's present position in m, got "
                         f"{'shape ' + str(points.shape) if flat else 'NaN or inf'}")
    top = int(segment.triangles.max()) if segment.triangles.size else -1
    if top >= len(points):
        raise QueryError(f"points must hold every node of the segment's triangles, node {top} among them, got "
                         f"{len(points)} points")
    velocities = read_floats(velocities, lambda what: QueryError(f"velocities {what}"))
    if velocities.shape != points.shape or not np.isfinite(velocities).all():
        raise QueryError(f"velocities must be a finite {points.shape} array like the points, m/s, got "
                         f"{'shape ' + str(velocities.shape) if velocities.shape != points.shape else 'NaN or inf'}")
    radii = read_floats(radii, lambda what: QueryError(f"radii {what}"))
    if radii.shape != (len(points),) or not (radii >= 0).all() or not np.isfinite(radii).all():
        raise QueryError(f"radii must be ({len(points)},) finite numbers >= 0, one per point, m, got "
                         f"{'shape ' + str(radii.shape) if radii.shape != (len(points),) else 'a negative or NaN'}")
    return _segment_corridor(segment, int(index), points, velocities, radii, t)


def _segment_corridor(segment: Segment, index: int, points: np.ndarray, velocities: np.ndarray, radii: np.ndarray,
                      t: float | None = None) -> Corridor:
    """:func:`segment_corridor` of a plan's own arrays, unchecked but for the time (:meth:`Plan.corridor`)."""
    t = check_time(min(max(segment.mesh_time, segment.t_start), segment.t_end) if t is None else t)
    if not segment.t_start <= t <= segment.t_end:
        raise QueryError(f"t={t!r} must be a time in segment {index}'s window [{segment.t_start!r}, "
                                 f"{segment.t_end!r}] s")
    with np.errstate(over="ignore", invalid="ignore"):
        at = points + velocities * t
    nodes = np.asarray(segment.triangles)
    lost = ~np.isfinite(at[nodes]).all(axis=-1)
    if lost.any():
        k = int(nodes[lost][0])
        raise QueryError(f"t={t!r}: node {k} of segment {index}'s corridor is predicted past the floats "
                                 f"then (velocity {velocities[k].tolist()} m/s)")
    return Corridor(index, t, segment.t_start, segment.t_end, _frozen(nodes),
                    _frozen(np.stack(_segment_portals(segment), axis=1)), _frozen(at), _frozen(radii),
                    _frozen(segment.start), _frozen(segment.subgoal))


def segment_portals(seg: Segment) -> tuple[np.ndarray, np.ndarray]:
    """Node ids (left, right) of the portals a segment crosses, in order, each (K - 1,).

    Parameters
    ----------
    seg : Segment

    Returns
    -------
    left, right : (K - 1,) int64 ndarray
        Node ids, left and right as seen leaving each triangle for the next (:meth:`topochannel.mesh.Mesh.portal_ends`),
        at the time of the segment's mesh.

    Raises
    ------
    QueryError
        For a ``seg`` that is not a :class:`~topochannel.channel.Segment` (was Python's AttributeError).
    """
    if not isinstance(seg, Segment):
        raise QueryError(f"seg must be a Segment (one of a plan's segments), got {type(seg).__name__}")
    return _segment_portals(seg)


def _segment_portals(seg: Segment) -> tuple[np.ndarray, np.ndarray]:
    """:func:`segment_portals` of a plan's own segment, unchecked (each plan's funnel, a corridor)."""
    return seg.mesh.portal_ends(seg.mesh_triangles[:-1], seg.exit_sides)
