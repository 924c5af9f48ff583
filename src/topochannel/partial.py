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
from numpy.typing import ArrayLike

from ._jit import jit, jit_inline
from .config import is_finite_number
from .errors import MeshError
from .mesh import Mesh, _checked_radii
from .scene import _first_duplicate, read_floats, read_ids

__all__ = ["Neighbourhood", "PartialMesh", "circumcircles", "neighbourhood", "reused"]

MIN_NODES = 2000  # nodes: below it a plan's predicted meshes are whole meshes (a whole update costs little there)
MAX_SHARE = 1 / 3  # of the nodes: a neighbourhood of more is not worth it (its mesh costs about the whole one)
MARGIN = 8.0  # m around the first search's triangles: 90% of the later searches stay inside at 5 000 nodes
SPAN = 10.0  # s from the present: the neighbourhood holds for predicted meshes up to then
_ROUNDING = 1e-9  # of a length's scale: what the box tests leave for rounding, far above it


@dataclass(frozen=True)
class Neighbourhood:
    """A box and the nodes whose straight paths come into it over a span of time.

    Attributes
    ----------
    nodes : (K,) int array
        Node ids, increasing: every node whose position ``base + velocities t`` lies in the box (grown by a
        rounding margin) at some ``t`` in [``since``, ``until``], and the nodes kept whatever their paths.
    box : (4,) array, m
        ``xmin, ymin, xmax, ymax``.
    since, until : float, s
    n_points : int
        Nodes of the scene.
    keep : (J,) int array
        The nodes kept whatever their paths (a neighbourhood made from this one for a later span keeps them too).
    """

    nodes: np.ndarray
    box: np.ndarray
    since: float
    until: float
    n_points: int
    keep: np.ndarray

    def holds(self, t: float) -> bool:
        """Whether ``t`` (s) lies in the span.

        Parameters
        ----------
        t : float, s after the present

        Returns
        -------
        bool
            ``since <= t <= until``, both ends included.
        """
        return self.since <= t <= self.until

    def mesh_at(self, base: np.ndarray, velocities: np.ndarray, radii: np.ndarray, walls: np.ndarray, t: float,
                backend: str) -> PartialMesh:
        """The partial mesh at ``t`` s, triangulated by ``backend``: of the nodes at ``base + velocities t``.

        Parameters
        ----------
        base : (M, 2) array, m
            Every scene node's position at time 0.
        velocities : (M, 2) array, m/s
        radii : (M,) array, m
        walls : (W, 2) int array
            The scene's walls, kept with the mesh unchecked (a whole mesh of the same nodes has checked them).
        t : float, s
        backend : str
            One of :data:`topochannel.config.MESH_BACKENDS`.

        Returns
        -------
        PartialMesh

        Raises
        ------
        MeshError
            Where the backend cannot triangulate the neighbourhood's nodes at ``t``: for two that coincide, the
            message names them by their scene ids.
        InvalidConfigError
            For a backend that is none of :data:`topochannel.config.MESH_BACKENDS`.
        """
        at = base + velocities * t
        try:
            local = Mesh(at[self.nodes], radii[self.nodes], backend=backend)
        except MeshError as exc:  # its message numbers the neighbourhood's nodes: name the scene's
            same = _first_duplicate(at[self.nodes])
            if same is None:
                raise MeshError(f"the predicted mesh at t={t:.6g} s of {len(self.nodes)} nodes near the route: "
                                f"{exc}") from None
            raise MeshError(f"triangulation of the nodes near the route at t={t:.6g} s failed: nodes "
                            f"{int(self.nodes[same[0]])} and {int(self.nodes[same[1]])} coincide") from None
        return PartialMesh(at, radii, walls, backend, self, t, local)


def reused(last: Neighbourhood, base: np.ndarray, velocities: np.ndarray, since: float,
           until: float) -> Neighbourhood | None:
    """``last`` (another cycle's neighbourhood of the same nodes) for the motion ``base`` (M, 2) in m at
    ``velocities`` (M, 2) in m/s over [``since``, ``until``] s, where it holds: every node whose path meets its box
    then is one of its nodes; else over the span up to just before the first other node's path comes into the box,
    where that is at least half of it. None where neither holds.

    Parameters
    ----------
    last : Neighbourhood
    base : (M, 2) array, m
        Node positions at time 0 of this cycle.
    velocities : (M, 2) array, m/s
    since, until : float, s
        The span wanted; finite, ``since <= until``.

    Returns
    -------
    Neighbourhood or None
        ``last``'s nodes, box and kept nodes over [``since``, ``until``] or the shorter span; None also where the
        scene's node count is not ``last``'s.

    Raises
    ------
    ValueError
        For a span that is not finite and forward.
    MeshError
        For ``base`` and ``velocities`` that are not (M, 2) arrays of numbers of one shape (:func:`neighbourhood`).
    """
    if len(base) != last.n_points:
        return None
    end = until
    for _ in range(2):  # the whole span, else up to just before a node of the others comes into the box
        again = neighbourhood(base, velocities, last.box, since, until, np.empty(0, dtype=np.intp)).nodes
        held = np.searchsorted(last.nodes, again)
        out = again[last.nodes[np.minimum(held, len(last.nodes) - 1)] != again]
        if not len(out):
            return Neighbourhood(last.nodes, last.box, float(since), float(until), last.n_points, last.keep)
        first = float(_entries(base[out], velocities[out], last.box, since, until).min())  # finite: they come in
        until = since + 0.99 * (first - since)
        if not until >= since + 0.5 * (end - since):  # not worth it for half the span or less
            return None
    return None


def _entries(base: np.ndarray, velocities: np.ndarray, box: np.ndarray, since: float, until: float) -> np.ndarray:
    """The first time (s) in [``since``, ``until``] at which each path ``base + velocities t`` (K, 2) comes within a
    rounding margin of ``box`` (inf where it does not), (K,): slab by slab."""
    if not (np.isfinite(since) and np.isfinite(until) and since <= until):
        raise MeshError(f"a neighbourhood's span must be finite and forward, got [{since}, {until}] s")
    out = np.empty(len(base))
    _entry_times(np.ascontiguousarray(base, dtype=float), np.ascontiguousarray(velocities, dtype=float),
                 np.asarray(box, dtype=float), float(since), float(until), out)
    return out


@jit
def _entry_times(base, vel, box, since, until, out):
    """:func:`_entries` into ``out``."""
    big = 0.0  # the largest coordinate along the paths: positions are computed as base + velocities * t, within a
    for i in range(base.shape[0]):  # few units in the last place of it
        for k in range(2):
            big = max(big, abs(base[i, k] + vel[i, k] * since), abs(base[i, k] + vel[i, k] * until))
    grow = _ROUNDING * (1.0 + 2.0 * big)
    for i in range(base.shape[0]):
        enter, leave = since, until
        for k in range(2):
            lo, hi, b, v = box[k] - grow, box[k + 2] + grow, base[i, k], vel[i, k]
            if v == 0.0:
                if not (lo <= b <= hi):
                    enter = np.inf
            else:
                t1, t2 = (lo - b) / v, (hi - b) / v
                enter, leave = max(enter, min(t1, t2)), min(leave, max(t1, t2))
        out[i] = enter if enter <= leave else np.inf


def neighbourhood(base: np.ndarray, velocities: np.ndarray, box: np.ndarray, since: float, until: float,
                  keep: np.ndarray, also: np.ndarray | None = None) -> Neighbourhood:
    """The nodes whose paths from ``base`` (M, 2) in m at ``velocities`` (M, 2) in m/s come within a rounding margin
    of ``box`` (4,) in m over [``since``, ``until``] s, with the node ids ``keep`` and ``also`` (kept for this
    neighbourhood only).

    Parameters
    ----------
    base : (M, 2) array, m
        Node positions at time 0.
    velocities : (M, 2) array, m/s
    box : (4,) array_like, m
        ``xmin, ymin, xmax, ymax``.
    since, until : float, s
        Finite, ``since <= until``.
    keep : (J,) int array_like
        Nodes taken whatever their paths; kept as the neighbourhood's ``keep``.
    also : (L,) int array_like, optional
        Nodes taken for this neighbourhood only (not passed on in ``keep``).

    Returns
    -------
    Neighbourhood
        Its ``nodes`` increasing, its ``box`` a float copy.

    Raises
    ------
    MeshError
        For a span that is not finite and forward (a ``ValueError`` before), ``base`` and ``velocities`` that are
        not (M, 2) arrays of numbers of one shape, a ``box`` that is not four numbers, or ``keep`` or ``also`` that
        are not integer node ids in [0, M).
    """
    if not (is_finite_number(since) and is_finite_number(until) and since <= until):
        raise MeshError(f"a neighbourhood's span must be finite and forward, got [{since!r:.30}, {until!r:.30}] s")
    base = read_floats(base, lambda what: MeshError(f"base {what}"))
    velocities = read_floats(velocities, lambda what: MeshError(f"velocities {what}"))
    box = read_floats(box, lambda what: MeshError(f"box {what}"))
    if base.ndim != 2 or base.shape[1:] != (2,) or velocities.shape != base.shape or box.shape != (4,):
        # The compiled entry times read velocities and the box by base's rows: shorter ones past their ends.
        raise MeshError(f"base and velocities must be (M, 2) arrays of one shape and box (4,), got {base.shape}, "
                        f"{velocities.shape} and {box.shape}")
    keep = _node_ids(keep, "keep", len(base))
    inside = np.isfinite(_entries(base, velocities, box, since, until))
    inside[keep] = True
    if also is not None:
        inside[_node_ids(also, "also", len(base))] = True
    return Neighbourhood(np.flatnonzero(inside), box.copy(), float(since), float(until), len(base), keep)


def _node_ids(value, name: str, m: int, shape: tuple | None = None) -> np.ndarray:
    """``value`` as an intp array of node ids in [0, m), 1-D or of ``shape`` (None in it for any length); else
    :class:`MeshError` naming ``name`` (:func:`topochannel.scene.read_ids`)."""
    return read_ids(value, m, MeshError, name, "nodes", shape)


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
        does not apply (then :meth:`Neighbourhood.mesh_at` triangulates anew).

        Parameters
        ----------
        base : (M, 2) array, m
            Every scene node's position at time 0; this mesh's points are ``base + velocities * t_from``.
        velocities : (M, 2) array, m/s
        t_from, t_to : float, s
        max_due : int, optional
            Certificates failing in the window at most, among the neighbourhood's nodes; default no bound.

        Returns
        -------
        PartialMesh or None

        Raises
        ------
        MeshError, InvalidConfigError
            As :meth:`topochannel.mesh.Mesh.moved`.
        """
        return super().moved(base, velocities, t_from, t_to, max_due=max_due)

    def _moved(self, base: np.ndarray, velocities: np.ndarray, t_from: float, t_to: float,
               max_due: int | None) -> PartialMesh | None:
        """:meth:`moved` of checked motion, as :meth:`topochannel.mesh.Mesh._moved`."""
        nodes = self.neighbourhood.nodes
        local = self._local._moved(base[nodes], velocities[nodes], t_from, t_to, max_due)
        if local is None:
            return None
        return PartialMesh(base + velocities * t_to, self.radii, self.walls, self.backend, self.neighbourhood, t_to,
                           local)

    def carried_to(self, points: np.ndarray, radii: np.ndarray | None = None) -> None:
        """None: a partial mesh is not carried to other positions as it is (its neighbourhood holds for its nodes'
        paths only); :meth:`carried` carries it into another neighbourhood of the same nodes.

        Parameters
        ----------
        points : (M, 2) array, m
            Not read.
        radii : (M,) array, m, optional
            Not read.

        Returns
        -------
        None
        """
        return None

    def carried(self, base: np.ndarray, velocities: np.ndarray, radii: np.ndarray, t: float,
                neighbourhood: Neighbourhood) -> PartialMesh | None:
        """The partial mesh of ``neighbourhood`` (of this mesh's nodes, under another motion: the next cycle's) at
        ``t`` s, by flips from this one (:meth:`Mesh.carried_to` of its nodes to ``base + velocities t``); None where
        the nodes are not this mesh's or the carry does not apply.

        Parameters
        ----------
        base : (M, 2) array, m
            Every scene node's position at time 0 of the other motion.
        velocities : (M, 2) array, m/s
        radii : (M,) array, m
        t : float, s
        neighbourhood : Neighbourhood
            Of the same node ids as this mesh's neighbourhood (its box and span may differ).

        Returns
        -------
        PartialMesh or None

        Raises
        ------
        MeshError
            For ``radii`` that are not numbers, not one per point, negative or not finite.
        """
        nodes = neighbourhood.nodes
        if not np.array_equal(nodes, self.neighbourhood.nodes) or len(base) != len(self.points):
            return None
        radii = _checked_radii(radii, len(self.points))
        at = base + velocities * t
        local = self._local.carried_to(at[nodes], radii[nodes])
        if local is None:
            return None
        return PartialMesh(at, radii, self.walls, self.backend, neighbourhood, t, local)

    def end_chain(self) -> None:
        """Drop what this mesh and its neighbourhood's own mesh keep for a next move of their chain
        (:meth:`Mesh.end_chain`)."""
        self._local.end_chain()
        super().end_chain()

    @cached_property
    def certified(self) -> np.ndarray:
        """Whether each triangle is the whole mesh's, with the same neighbours where they are certified too, (T,)
        bool: its circumcircle, with a margin far above rounding, lies inside the box, at a time within the
        neighbourhood's span, it is not nearly flat and none of its edges is on this mesh's hull."""
        # Not a triangle on this mesh's hull: the whole mesh may go on across that edge (a node of the others past
        # the hull of these).
        nbr = self.neighbors
        return self._vouched(self.simplices) & (nbr[:, 0] >= 0) & (nbr[:, 1] >= 0) & (nbr[:, 2] >= 0)

    def _vouched(self, rows: np.ndarray) -> np.ndarray:
        """Whether the circumcircle of each counter-clockwise triple of node ids ``rows`` (K, 3) lies inside the box
        as :attr:`certified` asks, (K,) bool: a triangle so is the whole mesh's if and only if it is this one's."""
        nb = self.neighbourhood
        out = np.zeros(len(rows), dtype=np.bool_)
        if nb.holds(self.time):
            _circles_inside(self.points, np.ascontiguousarray(rows, dtype=np.int64), nb.box, out)
        return out

    def has_triangle(self, nodes: ArrayLike) -> bool | None:
        """Whether the whole mesh has the triangle of node ids ``nodes`` (any order), where this mesh can tell: it
        has it and vouches for it, or the triangle's circumcircle lies inside the box and this mesh has it not (nor
        then has the whole mesh); None where it cannot tell.

        Parameters
        ----------
        nodes : array_like of int, 3 scene node ids

        Returns
        -------
        bool or None

        Raises
        ------
        MeshError
            For ``nodes`` that are not three node ids (:meth:`Mesh.find_triangle`).
        """
        i = self.find_triangle(nodes)
        if i >= 0:
            return True if self.certified[i] else None
        a, b, c = (int(v) for v in np.asarray(nodes))
        p = self.points
        if (p[b, 0] - p[a, 0]) * (p[c, 1] - p[a, 1]) - (p[b, 1] - p[a, 1]) * (p[c, 0] - p[a, 0]) < 0:
            b, c = c, b
        return False if self._vouched(np.array([[a, b, c]]))[0] else None

    def certifies(self, tris: ArrayLike) -> bool:
        """Whether every triangle of ``tris`` (indices, -1 for none) is certified (none is -1).

        Parameters
        ----------
        tris : array_like of int, any shape
            Triangle indices into this mesh, -1 for none.

        Returns
        -------
        bool
            True for an empty ``tris``.
        """
        tris = np.asarray(tris, dtype=np.intp).ravel()
        return bool(((tris >= 0) & self.certified[np.maximum(tris, 0)]).all())

    def _walk_box(self) -> np.ndarray | None:
        nb = self.neighbourhood
        return nb.box if nb.holds(self.time) else None


@jit_inline
def _circle(points, a, b, c):
    """The circumcircle of the counter-clockwise nodes a, b, c of ``points``: centre x, y, radius, and the reach
    with the rounding margin of :data:`_ROUNDING` of its lengths; a radius of -1 where the triangle is nearly flat
    (its centre unbounded) or clockwise."""
    ax, ay = points[a, 0], points[a, 1]
    bx, by = points[b, 0] - ax, points[b, 1] - ay
    cx, cy = points[c, 0] - ax, points[c, 1] - ay
    det = bx * cy - by * cx
    sb, sc = bx * bx + by * by, cx * cx + cy * cy
    if not det > 1e-6 * np.sqrt(sb * sc):
        return 0.0, 0.0, -1.0, -1.0
    ux, uy = (cy * sb - by * sc) / (2.0 * det), (bx * sc - cx * sb) / (2.0 * det)
    r = np.hypot(ux, uy)
    return ax + ux, ay + uy, r, r + _ROUNDING * (1.0 + r + max(abs(ax), abs(ay)) + np.sqrt(max(sb, sc)))


@jit
def _circles_inside(points, rows, box, out):
    """Set ``out[k]`` where the circumcircle of row ``k`` (counter-clockwise node ids into ``points``) lies inside
    ``box`` (xmin, ymin, xmax, ymax) by its reach (:func:`_circle`); nearly flat triangles and clockwise ones are
    left out."""
    for k in range(rows.shape[0]):
        ox, oy, r, reach = _circle(points, rows[k, 0], rows[k, 1], rows[k, 2])
        out[k] = r >= 0 and (ox - reach > box[0]) and (ox + reach < box[2]) and (oy - reach > box[1]) and \
            (oy + reach < box[3])


@jit
def _circles(points, rows, out):
    """Centre x, y and radius of the circumcircle of each row (:func:`_circle`) into ``out`` (K, 3); NaN where the
    triangle is nearly flat or clockwise."""
    for k in range(rows.shape[0]):
        ox, oy, r, _ = _circle(points, rows[k, 0], rows[k, 1], rows[k, 2])
        out[k, 0], out[k, 1], out[k, 2] = (ox, oy, r) if r >= 0 else (np.nan, np.nan, np.nan)


def circumcircles(points: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Centre (x, y) and radius of the circumcircle of each counter-clockwise row of node ids ``rows`` (K, 3) into
    ``points`` (M, 2), (K, 3) in m; NaN for nearly flat or clockwise rows.

    Parameters
    ----------
    points : (M, 2) array, m
    rows : (K, 3) int array
        Node ids, counter-clockwise.

    Returns
    -------
    (K, 3) ndarray of float64, m
        ``x, y, radius`` per row.

    Raises
    ------
    MeshError
        For ``points`` that are not an (M, 2) array of numbers, or ``rows`` not (K, 3) integer node ids in
        [0, M) (the compiled loop would read past the points).
    """
    pts = read_floats(points, lambda what: MeshError(f"points {what}"))
    if pts.ndim != 2 or pts.shape[1:] != (2,):
        raise MeshError(f"points must be an (M, 2) array, got shape {pts.shape}")
    rows = _node_ids(rows, "rows", len(pts), (None, 3))
    out = np.empty((len(rows), 3))
    _circles(np.ascontiguousarray(pts), np.ascontiguousarray(rows, dtype=np.int64), out)
    return out
