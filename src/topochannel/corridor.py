"""A channel segment as a local planner's spatial constraint: its triangles at one time of its window.

The corridor is the free space the segment stands for: the union of its triangles, whose vertices are nodes moving
as the plan predicted them. A local planner takes it at the times it plans for, in the forms it can use: each
triangle as three half-planes (``A x <= b``, the convex pieces an MPC's constraints want), the portals it crosses
with their widths, or as shapely geometry, with the nodes' discs grown by the ego's clearance cut out. The funnel's
path (:mod:`topochannel.funnel`) is one way through it; the corridor is separate from the string pulling, as in
Recast/Detour.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .channel import Segment
from .config import is_finite_number
from .errors import InvalidConfigError

__all__ = ["Corridor", "segment_corridor", "segment_portals"]


@dataclass(frozen=True)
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
        Node ids of the triangles, in channel order (the first holds the segment's start, the last its subgoal).
    vertices : (K, 3, 2) ndarray, m
        The nodes' positions at ``t``.
    radii : (K, 3) ndarray, m
        The nodes' radii.
    portals : (P, 2) int ndarray
        Node ids (left, right, as seen moving along the corridor) of the edge each triangle shares with the next,
        P = K - 1.
    portal_points : (P, 2, 2) ndarray, m
        Their positions at ``t``: ``portal_points[p, 0]`` the left end.
    portal_radii : (P, 2) ndarray, m
    start, subgoal : (2,) ndarray, m
        Where the segment begins and ends.
    """

    segment: int
    t: float
    t_start: float
    t_end: float
    nodes: np.ndarray = field(repr=False)
    vertices: np.ndarray = field(repr=False)
    radii: np.ndarray = field(repr=False)
    portals: np.ndarray = field(repr=False)
    portal_points: np.ndarray = field(repr=False)
    portal_radii: np.ndarray = field(repr=False)
    start: np.ndarray = field(repr=False)
    subgoal: np.ndarray = field(repr=False)

    def portal_widths(self) -> np.ndarray:
        """Width of each portal at ``t``, (P,) in m: the distance between its nodes less their radii (a portal is
        passable for an ego of width ``w`` with padding ``d`` where this is at least ``w + 2 d``)."""
        d = self.portal_points[:, 0] - self.portal_points[:, 1]
        return np.hypot(d[:, 0], d[:, 1]) - self.portal_radii.sum(axis=1)

    def halfplanes(self) -> tuple[np.ndarray, np.ndarray]:
        """Each triangle as three half-planes: a point ``x`` is in triangle ``k`` where ``A[k] @ x <= b[k]``.

        Returns
        -------
        A : (K, 3, 2) ndarray
            Outward unit normals of the triangles' edges (edge ``i`` runs from vertex ``i`` to vertex ``i + 1``);
            zero for an edge of zero length.
        b : (K, 3) ndarray, m
        """
        v = self.vertices
        e = np.roll(v, -1, axis=1) - v  # edge i: vertex i -> vertex i + 1
        area2 = e[:, 0, 0] * e[:, 1, 1] - e[:, 0, 1] * e[:, 1, 0]
        sign = np.where(area2 < 0, -1.0, 1.0)[:, None]  # counter-clockwise: outward is the edge turned clockwise
        n = np.stack([e[..., 1], -e[..., 0]], axis=-1) * sign[..., None]
        length = np.hypot(n[..., 0], n[..., 1])
        n = np.divide(n, length[..., None], out=np.zeros_like(n), where=length[..., None] > 0)
        return n, np.einsum("kij,kij->ki", n, v)

    def contains(self, points, tol: float = 1e-9) -> np.ndarray:
        """Whether each point lies in one of the triangles (within ``tol`` m of it), (M,) bool.

        Parameters
        ----------
        points : (M, 2) or (2,) array_like, m
        tol : float, m
        """
        p = np.atleast_2d(np.asarray(points, dtype=float))
        if p.ndim != 2 or p.shape[1] != 2:
            raise InvalidConfigError(f"points must be (M, 2), got shape {np.shape(points)}")
        A, b = self.halfplanes()
        inside = (np.einsum("kij,mj->mki", A, p) - b[None] <= tol).all(axis=2)
        return inside.any(axis=1)

    def polygon(self):
        """The union of the triangles as a shapely geometry (a Polygon for a corridor of triangles with positive
        area, each sharing an edge with the next)."""
        import shapely

        return shapely.union_all(shapely.polygons(self.vertices))

    def free_space(self, clearance: float, quad_segs: int = 16):
        """The corridor less each node's disc grown by ``clearance``: where the ego's centre may be at ``t``.

        Parameters
        ----------
        clearance : float, m
            The ego's radius plus its safety padding.
        quad_segs : int
            Segments per quarter circle of each disc.
        """
        import shapely

        if not (is_finite_number(clearance) and clearance >= 0):
            raise InvalidConfigError(f"clearance={clearance!r} must be a finite number >= 0 (m)")
        ids, first = np.unique(self.nodes.ravel(), return_index=True)
        centres = self.vertices.reshape(-1, 2)[first]
        grown = self.radii.ravel()[first] + clearance
        keep = grown > 0
        discs = shapely.buffer(shapely.points(centres[keep]), grown[keep], quad_segs=int(quad_segs))
        return shapely.difference(self.polygon(), shapely.union_all(discs))


def segment_corridor(segment: Segment, index: int, points: np.ndarray, velocities: np.ndarray, radii: np.ndarray,
                     t: float) -> Corridor:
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
    t : float, s after the present
        In the segment's window ``[t_start, t_end]``.

    Raises
    ------
    InvalidConfigError
        If ``t`` is not a finite number in the window.
    """
    if not (is_finite_number(t) and segment.t_start <= t <= segment.t_end):
        raise InvalidConfigError(f"t={t!r} must be a time in segment {index}'s window [{segment.t_start:.6g}, "
                                 f"{segment.t_end:.6g}] s")
    t = float(t)
    nodes = np.asarray(segment.triangles)
    ends = np.stack(segment_portals(segment), axis=1)
    return Corridor(index, t, segment.t_start, segment.t_end, nodes, points[nodes] + velocities[nodes] * t,
                    radii[nodes], ends, points[ends] + velocities[ends] * t, radii[ends], segment.start,
                    segment.subgoal)


def segment_portals(seg: Segment) -> tuple[np.ndarray, np.ndarray]:
    """Node ids (left, right) of the portals a segment crosses, in order, each (K - 1,)."""
    return seg.mesh.portal_ends(seg.mesh_triangles[:-1], seg.exit_sides)
