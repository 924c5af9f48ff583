"""Partial meshes: the Delaunay triangulation of the nodes near a plan's route, whose triangles inside a box are the
whole mesh's.

A plan's searches after the first stay near the route the first one found; in a large scene most of a predicted
mesh is never read. A :class:`Neighbourhood` is a box around that route and the nodes whose straight paths come
into it over a time span (plus the nodes to keep: the walls' ends and the hull's); a :class:`PartialMesh` is the
Delaunay triangulation of those nodes alone at one time of the span, in the scene's node ids. Every other node is
outside the box then, so a triangle of it whose circumcircle lies inside the box has no node inside that circle:
it is a triangle of the whole mesh, and so are its co-circular ties (every node on such a circle is one of the
neighbourhood's, and the tie rule depends on the nodes alone). :attr:`PartialMesh.certified` marks those triangles;
a caller that reads only certified triangles gets what the whole mesh gives.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .mesh import Mesh

__all__ = ["Neighbourhood", "PartialMesh", "neighbourhood"]

MIN_NODES = 2000  # nodes: below it a plan's predicted meshes are whole meshes (a whole update costs little there)
MAX_SHARE = 1 / 3  # of the nodes: a neighbourhood of more is not worth it (its mesh costs about the whole one)
MARGIN = 8.0  # m around the first search's triangles: 90% of the later searches stay inside at 5 000 nodes
SPAN = 10.0  # s from the present: the neighbourhood holds for predicted meshes up to then
_ROUNDING = 1e-9  # of a length's scale: what the box tests leave for rounding, far above it


@dataclass(frozen=True)
class Neighbourhood:
    """A box and the nodes whose straight paths come into it by ``until``.

    Attributes
    ----------
    nodes : (K,) int array
        Node ids, increasing: every node whose position ``base + velocities t`` lies in the box (grown by a
        rounding margin) at some ``t`` in [0, ``until``], and the nodes kept whatever their paths.
    box : (4,) array, m
        ``xmin, ymin, xmax, ymax``.
    until : float, s
    n_points : int
        Nodes of the scene.
    """

    nodes: np.ndarray
    box: np.ndarray
    until: float
    n_points: int

    def mesh_at(self, base: np.ndarray, velocities: np.ndarray, radii: np.ndarray, walls: np.ndarray, t: float,
                backend: str) -> PartialMesh:
        """The partial mesh at ``t`` s, triangulated by ``backend``: of the nodes at ``base + velocities t``."""
        at = base + velocities * t
        local = Mesh(at[self.nodes], radii[self.nodes], backend=backend)
        return PartialMesh(at, radii, walls, backend, self, t, local)


def neighbourhood(base: np.ndarray, velocities: np.ndarray, box: np.ndarray, until: float,
                  keep: np.ndarray) -> Neighbourhood:
    """The nodes whose paths from ``base`` (M, 2) in m at ``velocities`` (M, 2) in m/s meet ``box`` (4,) in m over
    [0, ``until``] s, with the node ids ``keep``."""
    box = np.asarray(box, dtype=float)
    end = base + velocities * until
    lo, hi = np.minimum(base, end), np.maximum(base, end)
    # Positions are computed as base + velocities * t, within a few units in the last place of the path.
    grow = _ROUNDING * (1.0 + float(np.abs(base).max(initial=0.0)) + float(np.abs(end).max(initial=0.0)))
    inside = (hi[:, 0] >= box[0] - grow) & (lo[:, 0] <= box[2] + grow) & \
        (hi[:, 1] >= box[1] - grow) & (lo[:, 1] <= box[3] + grow)
    inside[np.asarray(keep, dtype=np.intp)] = True
    return Neighbourhood(np.flatnonzero(inside), box.copy(), float(until), len(base))


class PartialMesh(Mesh):
    """The Delaunay triangulation of a :class:`Neighbourhood`'s nodes at one time, in the scene's node ids.

    A :class:`Mesh` of all the scene's ``points`` (at its time) and ``walls`` whose rows hold the neighbourhood's
    nodes only; every method reads those rows. Its triangles marked :attr:`certified` are the whole mesh's, with
    the same rows (the same rotation: each starts at its lowest node id); the others may not be. It moves by its
    nodes' kinetic updates (:meth:`moved`), as a whole mesh does.

    Attributes
    ----------
    neighbourhood : Neighbourhood
    time : float, s
    """

    def __init__(self, points: np.ndarray, radii: np.ndarray, walls: np.ndarray, backend: str,
                 neighbourhood: Neighbourhood, time: float, local: Mesh):
        nodes = neighbourhood.nodes
        super().__init__(points, radii, walls, backend, triangulation=(nodes[local.simplices], local.neighbors),
                         _own=True)
        self.neighbourhood = neighbourhood
        self.time = float(time)
        self._local = local  # the same rows in the neighbourhood's own ids, for its kinetic updates

    def moved(self, base: np.ndarray, velocities: np.ndarray, t_from: float, t_to: float,
              max_due: int | None = None) -> PartialMesh | None:
        """The partial mesh of the same neighbourhood at ``t_to``, by a kinetic update of its nodes from this one
        (at ``t_from``; see :meth:`Mesh.moved`, whose ``max_due`` counts this mesh's nodes); None where the update
        does not apply (then :meth:`Neighbourhood.mesh_at` triangulates anew)."""
        nodes = self.neighbourhood.nodes
        local = self._local.moved(base[nodes], velocities[nodes], t_from, t_to, max_due=max_due)
        if local is None:
            return None
        return PartialMesh(base + velocities * t_to, self.radii, self.walls, self.backend, self.neighbourhood, t_to,
                           local)

    def carried_to(self, points: np.ndarray, radii: np.ndarray | None = None) -> None:
        """None: a partial mesh is not carried to other positions (its neighbourhood holds for its paths only)."""
        return None

    def end_chain(self) -> None:
        self._local.end_chain()
        super().end_chain()

    @cached_property
    def certified(self) -> np.ndarray:
        """Whether each triangle is the whole mesh's, (T,) bool: its circumcircle, with a margin far above rounding,
        lies inside the box, at a time within the neighbourhood's span (and the triangle is not nearly flat)."""
        nb = self.neighbourhood
        if not 0.0 <= self.time <= nb.until:
            return np.zeros(self.n_triangles, dtype=bool)
        p = self.points[self.simplices]
        a = p[:, 0]
        b, c = p[:, 1] - a, p[:, 2] - a
        det = b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0]
        sb, sc = (b * b).sum(axis=1), (c * c).sum(axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            ux = (c[:, 1] * sb - b[:, 1] * sc) / (2.0 * det)
            uy = (b[:, 0] * sc - c[:, 0] * sb) / (2.0 * det)
        ox, oy = a[:, 0] + ux, a[:, 1] + uy
        # Counter-clockwise rows, det > 0; nearly flat ones (their centres unbounded) are not certified.
        ok = det > 1e-6 * np.sqrt(sb * sc)
        reach = np.hypot(ux, uy) + _ROUNDING * (1.0 + np.hypot(ux, uy) + np.abs(a).max(axis=1) + np.sqrt(
            np.maximum(sb, sc)))
        box = nb.box
        with np.errstate(invalid="ignore"):
            ok &= (ox - reach > box[0]) & (ox + reach < box[2]) & (oy - reach > box[1]) & (oy + reach < box[3])
        return ok

    def certifies(self, tris) -> bool:
        """Whether every triangle of ``tris`` (indices, -1 for none) is certified (none is -1)."""
        tris = np.asarray(tris, dtype=np.intp).ravel()
        return bool(((tris >= 0) & self.certified[np.maximum(tris, 0)]).all())

    def _walk_box(self) -> np.ndarray | None:
        nb = self.neighbourhood
        return nb.box if 0.0 <= self.time <= nb.until else None
