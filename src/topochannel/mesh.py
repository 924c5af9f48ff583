"""Mesh: the Delaunay triangulation of node positions at one time, as flat index arrays.

Modelled on :class:`scipy.spatial.Delaunay`: ``simplices`` (T, 3) holds node indices of counter-clockwise
triangles, each starting at its lowest node id; ``neighbors`` (T, 3) the triangle across the edge opposite each
vertex (-1 at the hull). Everything else (edges, portal widths, blocked portals, opposite vertices) is derived on
first use and cached. A mesh is made by a backend (the built-in incremental one by default, or Qhull, or Triangle),
or from another mesh by a kinetic update (:meth:`Mesh.moved`, :meth:`Mesh.carried_to`). Whichever way it is made, it
is the exactly Delaunay triangulation of its points with co-circular ties broken by one rule
(:func:`topochannel.kinetic.tie_flips`): its triangles depend on the points and their numbering only.

Edge ``i`` of a triangle is the edge opposite its vertex ``i``: from vertex ``(i + 1) % 3`` to ``(i + 2) % 3``,
with the triangle on its left.
"""

from __future__ import annotations

import math
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial import Delaunay, QhullError

from . import delaunay
from ._jit import jit
from .config import DEFAULT_MESH_BACKEND, MESH_BACKENDS, is_whole_number
from .errors import InvalidConfigError, MeshError, QueryError, check_option
from .geometry import _orient, _target, dual_points, nearest_clear_points
from .kinetic import SureEdges, _consistent, _opposite_one, _settled_flips, _update
from .predicates import (
    _ICC_BOUND,
    UNDECIDED,
    _incircle_float,
    incircle_exact,
    incircle_of_circle,
    orient2d,
    orient2d_exact,
    orient_sign,
    scratch,
)
from .scene import read_floats, wall_pairs
from .walls import _wall_blocking, wall_keys

__all__ = ["Mesh", "MeshError", "corner_nodes", "delaunay_contains", "BACKENDS"]

BACKENDS = MESH_BACKENDS
TRIANGLE_MAX_COORDINATE = 1e70  # m from the points' centre: the triangle backend refuses points farther out
# nodes: from here a chain of kinetic moves hands each mesh its claims on edges staying Delaunay (below, what they
# save the next move costs less than keeping them; docs/performance-history.md, fifteenth round)
SURE_CARRY_MIN_NODES = 600
LOCATE_MARGIN = 1e-9  # of |ax - qx| |by - qy| + |ay - qy| |bx - qx| per edge (a, b): a walk's answer stands
# where q is this far inside each
_NEXT = np.array([1, 2, 0])
_PREV = np.array([2, 0, 1])


def corner_nodes(area: np.ndarray, margin: float) -> np.ndarray:
    """Four static helper nodes outside the working area, (4, 2) in m.

    They keep the long collinear rows of boundary nodes off the convex hull, where they are degenerate for Qhull,
    and make every point of the area lie inside the mesh. They stand ``max(margin, 25% of the area's larger side)``
    outside each side of the area.

    Parameters
    ----------
    area : (4,) array_like, m
        ``xmin, ymin, xmax, ymax``.
    margin : float, m
        Least distance of the corners outside the area.

    Returns
    -------
    (4, 2) ndarray of float64, m
        Counter-clockwise from the lower left corner. An area near the float range's end gives infinite corners
        here, which :class:`Mesh` refuses.
    """
    xmin, ymin, xmax, ymax = (float(v) for v in area)  # Python floats: an area near 1e308 overflows to inf
    # quietly here, and the mesh refuses the corners by name
    m = max(float(margin), 0.25 * max(xmax - xmin, ymax - ymin))
    return np.array([[xmin - m, ymin - m], [xmax + m, ymin - m], [xmax + m, ymax + m], [xmin - m, ymax + m]])


def delaunay_contains(points: np.ndarray, nodes: ArrayLike, velocities: np.ndarray | None = None,
                      t: float = 0.0, *, near: tuple[Mesh, int, float, float] | None = None) -> bool | None:
    """Whether the Delaunay triangulation of ``points`` has the triangle of node ids ``nodes``, without
    triangulating: the three points are not collinear and their circumcircle holds none of the others (exact signs).

    Parameters
    ----------
    points : (M, 2) array, m
        Positions at time 0.
    nodes : 3 ints
        Node ids, any order; negative ids count from the end.
    velocities : (M, 2) array, m/s, optional
        With it, the test is of the positions ``points + velocities * t``, computed point by point.
    t : float, s
    near : (mesh, triangle, t0, top_speed), optional
        A mesh of the same nodes at time ``t0`` (s; its points are ``points + velocities * t0``) whose triangle
        ``triangle`` has the vertices ``nodes``, and a bound on every node's speed (m/s, at least the largest of
        ``velocities``): only the nodes within ``top_speed * |t - t0|`` of the circle's disc (and a margin far
        above rounding) in the mesh at ``t0`` can be in it at ``t``, and only they are tested, found by walking the
        mesh out from the triangle. The answer is the same as without it; the test's work follows the disc's
        neighbourhood (two arrays as long as the mesh are still zeroed). Three nearly collinear nodes, whose circle
        cannot be bounded, are tested against every node. The mesh may be a
        :class:`topochannel.partial.PartialMesh`: then the walk is taken only where that reach lies inside its box
        (the nodes it leaves out are outside it), and every node is tested otherwise.

    Returns
    -------
    bool or None
        None when another point lies exactly on the circle: the Delaunay triangulation is not unique there, and
        the mesh's tie rule (:func:`topochannel.kinetic.tie_flips`) decides. The test stops at the first point
        inside the circle.

    Raises
    ------
    MeshError
        Where ``points`` is not an (M, 2) array of finite numbers, ``nodes`` not 3 whole numbers that are ids of
        the points (an ``IndexError`` before), ``velocities`` not an array of the points' shape, ``t`` not a finite
        number, or ``near``'s mesh not of the same nodes or its triangle not ``nodes`` (a ``ValueError`` before).
    """
    base = np.ascontiguousarray(_floats(points, "points"))
    if base.ndim != 2 or base.shape[1] != 2:
        raise MeshError(f"points must be an (M, 2) array, got shape {base.shape}")
    if not np.isfinite(base).all():
        raise MeshError(f"point {int(np.argmax(~np.isfinite(base).all(axis=1)))} is not finite")
    n = len(base)
    ids = _node_ids(nodes, n)
    if ids is None:
        raise MeshError(f"nodes must be 3 ids of the {n} points, got {_short(nodes)}")
    vel = None
    if velocities is not None:
        vel = np.ascontiguousarray(_floats(velocities, "velocities"))
        if vel.shape != base.shape:
            raise MeshError(f"velocities must be a {base.shape} array like the points, got shape {vel.shape}")
        if not np.isfinite(vel).all():
            raise MeshError(f"velocity {int(np.argmax(~np.isfinite(vel).all(axis=1)))} is not finite")
        t = _time(t, "t")
    if near is not None:
        mesh, tri = _near(near, vel)
        if mesh.points.shape != base.shape or not 0 <= tri < mesh.n_triangles or \
                sorted(mesh.simplices[tri].tolist()) != sorted(ids):
            raise MeshError(f"near: the mesh's triangle {tri} is not nodes {ids} of the same {n} points")
    return _contains(base, vel, float(t) if vel is not None else 0.0, ids[0], ids[1], ids[2], near)


def _near(near, vel: np.ndarray | None) -> tuple[Mesh, int]:
    """The mesh and triangle of :func:`delaunay_contains`'s ``near``, its times and speed checked; else
    :class:`MeshError` (a top speed below a node's would leave that node out of the walk, and the answer wrong)."""
    try:
        mesh, tri, t0, top_speed = near
    except (TypeError, ValueError):
        raise MeshError(f"near must be (mesh, triangle, t0, top_speed), got {_short(near)}") from None
    if not isinstance(mesh, Mesh):
        raise MeshError(f"near's mesh must be a Mesh, got {type(mesh).__name__}")
    if not is_whole_number(tri):
        raise MeshError(f"near's triangle must be a triangle id, an integer, got {_short(tri)}")
    _time(t0, "near's t0")
    speed = _real(top_speed)
    fastest = 0.0 if vel is None or not len(vel) else float(np.hypot(vel[:, 0], vel[:, 1]).max())
    # Rounding of the speed taken another way (a few ulps) is well inside the walk's own margin.
    if speed is None or not (math.isfinite(speed) and speed >= fastest * (1.0 - 1e-12)):
        raise MeshError(f"near's top_speed must be a finite number no less than the fastest node's "
                        f"{fastest:.6g} m/s, got {_short(top_speed)}")
    return mesh, int(tri)


def _node_ids(nodes: ArrayLike, n: int) -> list[int] | None:
    """Three node ids in [0, n) from ``nodes`` (whole numbers in [-n, n), negative ones counting from the end),
    or None where they are not that (a fraction was truncated, text raised numpy's ValueError)."""
    try:
        given = np.asarray(nodes)
    except (TypeError, ValueError):
        return None
    if given.shape != (3,) or given.dtype.kind not in "iuf":
        return None
    if given.dtype.kind == "f":
        if not (np.isfinite(given).all() and (given == np.round(given)).all()):
            return None
        given = given.astype(np.int64) if (np.abs(given) < 2.0 ** 62).all() else given
    vals = given.tolist()
    if not all(isinstance(v, int) and -n <= v < n for v in vals):
        return None
    return [v % n for v in vals]


def _contains(base: np.ndarray, vel: np.ndarray | None, t: float, i0: int, i1: int, i2: int,
              near: tuple[Mesh, int, float, float] | None) -> bool | None:
    """:func:`delaunay_contains` of checked input (float64 arrays, node ids in range, ``near``'s triangle the nodes
    ``i0, i1, i2``): one compiled call, Python only where a sign needs more than the expansions."""
    moving = vel is not None
    vel = _NO_VEL if vel is None else vel
    box = _NO_BOX
    if near is not None:
        box = near[0]._walk_box()
        if box is None:
            near = None
    if near is None:
        pts, simp, nbr, tri, travel = _NO_VEL, _NO_ROWS, _NO_ROWS, -1, 0.0
    else:
        mesh, tri, t0, top_speed = near
        pts, simp, nbr, tri, t0, top_speed = mesh.points, mesh.simplices, mesh.neighbors, int(tri), float(t0), \
            float(top_speed)
        # The travel bound, and the rounding of velocities * t in either position.
        travel = top_speed * abs(t - t0) + 4e-16 * top_speed * (abs(t) + abs(t0))
    verdict = _contains_kernel(base, vel, moving, t, i0, i1, i2, 0, pts, simp, nbr, tri, travel, box)
    if verdict == _ORIENT_UNDECIDED:
        o = orient2d_exact(*_at(base, vel, moving, t, [i0, i1, i2]))
        if o == 0:
            return False
        verdict = _contains_kernel(base, vel, moving, t, i0, i1, i2, o, pts, simp, nbr, tri, travel, box)
    if verdict == 1:
        return True
    if verdict == 0:
        return False
    if verdict == -1:
        return None
    # A sign only integers can give (coordinates outside EXACT_RANGE): every point's exact sign.
    a, b, c = _at(base, vel, moving, t, [i0, i1, i2])
    if orient2d_exact(a, b, c) < 0:
        b, c = c, b
    ins = incircle_of_circle(a, b, c, base + vel * t if moving else base)
    ins[[i0, i1, i2]] = -1.0  # the triangle's own vertices lie on its circle
    if (ins > 0).any():
        return False
    return None if (ins == 0).any() else True


def _at(base: np.ndarray, vel: np.ndarray, moving: bool, t: float, ids: list[int]) -> np.ndarray:
    """Positions (3, 2) of nodes ``ids`` at ``t``, as the compiled test computes them."""
    return base[ids] + vel[ids] * t if moving else base[ids]


_NO_VEL = np.zeros((1, 2))
_NO_ROWS = np.zeros((1, 3), dtype=np.int64)
_NO_BOX = np.array([-np.inf, -np.inf, np.inf, np.inf])  # a whole mesh's walk: every node is in it
_ORIENT_UNDECIDED = 3


@jit
def _contains_kernel(base, vel, moving, t, i0, i1, i2, orient, pts, simp, nbr, tri, travel, box):
    """:func:`_contains` in compiled code: 1 (the Delaunay triangulation has the triangle), 0 (not), -1 (a node on
    its circle), 2 (a sign needs integers), or :data:`_ORIENT_UNDECIDED` where the orientation of the three nodes
    needs the exact test (its sign is then passed back as ``orient``, else 0). With ``tri >= 0``, only the nodes in
    reach of the circle in the mesh ``pts, simp, nbr`` are tested (:func:`_nodes_in_reach`, inside ``box``)."""
    ax, ay, bx, by, cx, cy = base[i0, 0], base[i0, 1], base[i1, 0], base[i1, 1], base[i2, 0], base[i2, 1]
    if moving:
        ax, ay = ax + vel[i0, 0] * t, ay + vel[i0, 1] * t
        bx, by = bx + vel[i1, 0] * t, by + vel[i1, 1] * t
        cx, cy = cx + vel[i2, 0] * t, cy + vel[i2, 1] * t
    o = orient
    if o == 0:
        o = orient_sign(ax, ay, bx, by, cx, cy)
        if o == UNDECIDED:
            return _ORIENT_UNDECIDED
    if o == 0:
        return 0
    if o < 0:
        bx, by, cx, cy = cx, cy, bx, by
    ids = np.empty(0, dtype=np.int64)
    if tri >= 0:
        ids = _nodes_in_reach(pts, simp, nbr, tri, ax, ay, bx, by, cx, cy, travel, i0, i1, i2, box)
    return _circle_verdict(base, vel, moving, t, ax, ay, bx, by, cx, cy, i0, i1, i2, ids, ids.shape[0] > 0)


@jit
def _nodes_in_reach(pts, simp, nbr, tri, ax, ay, bx, by, cx, cy, travel, i0, i1, i2, box):
    """Ids, increasing, of the nodes of a mesh (points ``pts``) within ``travel`` m of the disc through a, b, c (plus
    a margin far above the rounding of its centre and radius), found by walking out from triangle ``tri`` through
    the triangles whose bounding box meets that reach (a convex set cut by the convex hull: the triangles meeting it
    are connected). An empty array, to test every node, where the circle cannot be bounded (a, b, c nearly
    collinear), the reach does not lie inside ``box`` (xmin, ymin, xmax, ymax: the box of a partial mesh, whose
    other nodes are outside it) or the triangle's own vertices i0, i1, i2 are not all in reach (a top speed too
    low)."""
    bx0, by0, cx0, cy0 = bx - ax, by - ay, cx - ax, cy - ay
    det = bx0 * cy0 - by0 * cx0
    if not abs(det) > 1e-3 * (abs(bx0 * cy0) + abs(by0 * cx0)):
        return np.empty(0, dtype=np.int64)
    sb, sc = bx0 * bx0 + by0 * by0, cx0 * cx0 + cy0 * cy0
    ux, uy = (cy0 * sb - by0 * sc) / (2 * det), (bx0 * sc - cx0 * sb) / (2 * det)
    ox, oy = ax + ux, ay + uy
    radius = np.hypot(ux, uy)
    # The centre's and radius's rounding is below 1e-10 of these lengths where det passes the test above.
    reach = radius + travel + 1e-8 * (radius + travel + np.sqrt(max(sb, sc)) + abs(ox) + abs(oy))
    if not np.isfinite(reach) or not (box[0] < ox - reach and ox + reach < box[2] and box[1] < oy - reach
                                      and oy + reach < box[3]):
        return np.empty(0, dtype=np.int64)
    seen = np.zeros(simp.shape[0], dtype=np.bool_)
    taken = np.zeros(pts.shape[0], dtype=np.bool_)
    stack = [tri]
    seen[tri] = True
    found = [tri]  # a typed empty list of ids
    found.pop()
    while len(stack) > 0:
        u = stack.pop()
        for k in range(3):
            v = simp[u, k]
            if not taken[v] and np.hypot(pts[v, 0] - ox, pts[v, 1] - oy) <= reach:
                taken[v] = True
                found.append(v)
            w = nbr[u, k]
            if w < 0 or seen[w]:
                continue
            seen[w] = True
            xa, xb, xc = pts[simp[w, 0], 0], pts[simp[w, 1], 0], pts[simp[w, 2], 0]
            ya, yb, yc = pts[simp[w, 0], 1], pts[simp[w, 1], 1], pts[simp[w, 2], 1]
            gx = max(min(xa, xb, xc) - ox, 0.0, ox - max(xa, xb, xc))
            gy = max(min(ya, yb, yc) - oy, 0.0, oy - max(ya, yb, yc))
            if gx * gx + gy * gy <= reach * reach:
                stack.append(w)
    if not (taken[i0] and taken[i1] and taken[i2]):
        return np.empty(0, dtype=np.int64)
    out = np.array(found, dtype=np.int64)
    out.sort()
    return out


@jit
def _circle_verdict(base, vel, moving, t, ax, ay, bx, by, cx, cy, i0, i1, i2, ids, subset):
    """Whether the circle through counter-clockwise a, b, c holds a point of ``base + vel * t`` (``vel`` read only
    when ``moving``) other than i0, i1, i2: 0 at the first strictly inside, else -1 if one lies on it, else 1; 2
    where a sign needs integers. With ``subset``, only the points ``ids`` (increasing) are tested."""
    w = np.empty((0, 0))
    on = False
    for j in range(ids.shape[0] if subset else base.shape[0]):
        q = ids[j] if subset else j
        if q == i0 or q == i1 or q == i2:
            continue
        dx, dy = base[q, 0], base[q, 1]
        if moving:
            dx, dy = dx + vel[q, 0] * t, dy + vel[q, 1] * t
        v, perm = _incircle_float(ax, ay, bx, by, cx, cy, dx, dy)
        bound = _ICC_BOUND * perm
        if v > bound:
            return 0
        if v >= -bound:
            if w.shape[0] == 0:
                w = scratch()
            sign = incircle_exact(ax, ay, bx, by, cx, cy, dx, dy, w)
            if sign == UNDECIDED:
                return 2
            if sign > 0:
                return 0
            if sign == 0:
                on = True
    return -1 if on else 1


_INTP = np.dtype(np.intp)
_FLOAT = np.dtype(np.float64)
_UINTP = np.dtype(np.uintp)


def _floats(value, name: str) -> np.ndarray:
    """``value`` as a float array, or :class:`MeshError` naming ``name`` where it holds no numbers."""
    if type(value) is np.ndarray and value.dtype is _FLOAT:  # the planner's own arrays, as np.asarray gives them
        return value
    return read_floats(value, lambda what: MeshError(f"{name} {what}"))


def _ids(value: ArrayLike, n: int, name: str, what: str = "triangle ids") -> np.ndarray:
    """``value`` as an intp array of its own shape, every entry a whole number in [0, n), or :class:`MeshError`
    naming ``name`` (numpy's indexing would wrap a negative id round to the end, truncate a fraction, and the
    compiled kernels read past the arrays). Whole floats are taken, as :meth:`Mesh.find_triangle` takes them; an
    empty sequence is no id. One pass over the array (about half a microsecond) where ``value`` is an intp array
    already, as the planner's own are."""
    if type(value) is np.ndarray and value.dtype is _INTP and value.ndim == 1:
        # As unsigned, a negative id is larger than any in range: one pass finds both ends (argmax and item, a
        # third of max's time on a channel's few ids, and no numpy scalar compared).
        if len(value):
            unsigned = value.view(_UINTP)
            if unsigned.item(unsigned.argmax()) >= n:
                _out_of_range(value, n, name, what)
        return value
    ids = value if isinstance(value, np.ndarray) else None
    if ids is None:
        try:
            ids = np.asarray(value)
        except (TypeError, ValueError):
            raise MeshError(f"{name} must be {what}, integers in [0, {n}), got {_short(value)}") from None
    kind = ids.dtype.kind
    if kind == "f" and (ids.size == 0 or (np.isfinite(ids).all() and (ids == np.floor(ids)).all())):
        ids = ids.astype(np.int64) if np.abs(ids).max(initial=0.0) < 2.0 ** 62 else ids.astype(np.float64)
        kind = ids.dtype.kind
    if kind not in "iu":
        shown = ids.tolist() if ids.size <= 8 else f"a {ids.dtype} array"
        raise MeshError(f"{name} must be {what}, integers in [0, {n}), got {shown}")
    if ids.size and (ids.min() < 0 or ids.max() >= n):
        _out_of_range(ids, n, name, what)
    return ids.astype(np.intp, copy=False)


def _out_of_range(ids: np.ndarray, n: int, name: str, what: str) -> None:
    """Raise :class:`MeshError` naming the first of ``ids`` outside [0, n)."""
    flat = ids.reshape(-1)
    bad = flat[(flat < 0) | (flat >= n)][0]
    raise MeshError(f"{name} must be {what} in [0, {n}), got {int(bad)}" + (
        " (a negative id does not count from the end)" if bad < 0 else ""))


def _short(value, limit: int = 80) -> str:
    """``repr(value)``, cut to ``limit`` characters, for an error message."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _real(value) -> float | None:
    """``value`` as a float where it is one real number (NaN and infinities kept), else None (text, arrays,
    complex numbers, bools, None, integers past a float's range)."""
    if isinstance(value, (float, int, np.floating, np.integer)) and not isinstance(value, bool):
        try:
            return float(value)
        except OverflowError:
            return None
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        return float(value)
    return None


def _clearance_extra(value) -> float:
    """``value`` as a float, or :class:`QueryError` where it is not one real number (its sign and NaN are left to
    :func:`topochannel.geometry.nearest_clear_points`' check of every clearance)."""
    extra = _real(value)
    if extra is None:
        raise QueryError(f"clearance_extra must be a real number (m), got {_short(value)}")
    return extra


def _time(value, name: str) -> float:
    """``value`` as a finite float (a time, s), or :class:`MeshError` naming ``name`` (a NaN time made no update,
    silently; text, numpy's ``UFuncTypeError``)."""
    t = value if type(value) is float else _real(value)
    if t is None or not math.isfinite(t):
        raise MeshError(f"{name} must be a finite number (s), got {_short(value)}")
    return t


def _checked_radii(radii: ArrayLike, n: int) -> np.ndarray:
    """``radii`` as (n,) floats, each finite and >= 0 m, or :class:`MeshError` naming what is not (the radii given
    to a carried mesh, which :class:`Mesh` then takes unchecked)."""
    radii = _floats(radii, "radii")
    if radii.shape != (n,):
        raise MeshError(f"radii must be an ({n},) array, one per point, got shape {radii.shape}")
    _check_radii(radii)
    return radii


def _check_radii(radii: np.ndarray) -> None:
    """Raise :class:`MeshError` naming the first radius that is not a finite number >= 0 m.

    Parameters
    ----------
    radii : (M,) float array, m

    Raises
    ------
    MeshError
        Naming the radius's index and value.
    """
    good = np.isfinite(radii) & (radii >= 0)
    if not good.all():
        i = int(np.argmax(~good))
        raise MeshError(f"radius {i} must be a finite number >= 0 m, got {radii[i]}: portal widths are measured "
                        "between the discs")


class Mesh:
    """A Delaunay triangulation with the portal data a channel search needs.

    Parameters
    ----------
    points : (M, 2) array, m
        All node positions, helper nodes included.
    radii : (M,) array, m
    walls : (W, 2) int array, optional
        Node pairs joined by a boundary segment; every mesh edge that is such a pair, or that crosses one, is
        blocked. A MeshError names a wall whose ids are not nodes, or that joins a node to itself.
    backend : str
        ``"incremental"`` (the default: :mod:`topochannel.delaunay`, Bowyer-Watson with exact predicates, 3-6 times
        faster than Qhull here; it hands coordinates beyond :data:`topochannel.predicates.EXACT_RANGE` to Qhull),
        ``"scipy"`` (Qhull through :class:`scipy.spatial.Delaunay`) or ``"triangle"`` (Shewchuk's Triangle, 5-7 times
        faster than Qhull; an optional dependency, free for non-commercial use only). Each backend's triangulation
        is exactly Delaunay on the points as given, and where four nodes are co-circular has the diagonal that
        avoids the highest node id of the four (:func:`topochannel.kinetic.tie_flips`), so every backend gives the
        same mesh: the incremental backend breaks ties so as it inserts, Qhull's and Triangle's meshes are settled
        by Lawson's flips with exact signs (:func:`topochannel.kinetic.settle`). Where Qhull or
        Triangle would leave a point out (two nodes it cannot tell apart, on the centred coordinates it works
        on), the mesh is made by the incremental backend instead; coinciding points are a MeshError on every
        backend.
    triangulation : (simplices (T, 3), neighbors (T, 3)) int arrays, optional
        A Delaunay triangulation of ``points`` made elsewhere (:meth:`moved` passes its own), counter-clockwise:
        checked (a MeshError says what keeps it from being a triangulation of all the points) and settled as a
        backend's is, without calling the backend.

    Raises
    ------
    MeshError
        For points or radii that are not finite numbers of the right shapes, negative radii, fewer than three
        points, coinciding points, walls that name no node, a triangulation that is not one of the points, or
        the ``"triangle"`` backend without its package.
    InvalidConfigError
        For a backend that is none of :data:`topochannel.config.MESH_BACKENDS`.
    """

    def __init__(self, points: np.ndarray, radii: np.ndarray, walls: np.ndarray | None = None,
                 backend: str = DEFAULT_MESH_BACKEND, triangulation: tuple[np.ndarray, np.ndarray] | None = None,
                 *, _own: bool = False):
        check_option("backend", backend, BACKENDS)
        self.points = _floats(points, "points")
        self.radii = _floats(radii, "radii")
        self.backend = backend
        if self.points.ndim != 2 or self.points.shape[1] != 2:
            raise MeshError(f"points must be an (M, 2) array, got shape {self.points.shape}")
        if self.radii.shape != (len(self.points),):
            raise MeshError(f"radii must be an ({len(self.points)},) array, one per point, got shape "
                            f"{self.radii.shape}")
        self.walls = _checked_walls(walls, len(self.points)) if not _own else walls
        if not _own:
            _check_radii(self.radii)
        if not np.isfinite(self.points).all():
            i = int(np.argmax(~np.isfinite(self.points).all(axis=1)))
            raise MeshError(f"point {i} is not finite ({self.points[i].tolist()}): coordinates or predicted "
                            "positions overflow")
        if triangulation is not None:
            if _own:
                # Made for this mesh by a kinetic update (:meth:`moved`, :meth:`carried_to`), whose flips settle
                # co-circular ties as :func:`settle` does: rotated in place, not copied.
                self.simplices, self.neighbors = _canonical(*triangulation, copy=False)
                return
            simp, nbr = _given_rows(triangulation, len(self.points))
            fault = _triangulation_fault(self.points, simp, nbr)
            if fault is not None:
                raise MeshError(f"the triangulation given for {len(self.points)} points is not one: {fault}")
            self.simplices, self.neighbors = _canonical(simp, nbr, copy=False)
            self._settle()
            return
        simp, nbr, settled = _backend_mesh(self.points, backend)
        self.simplices, self.neighbors = _canonical(simp, nbr, copy=False)
        if not settled:
            self._settle()

    def _settle(self) -> None:
        """Make the triangulation exactly Delaunay with co-circular ties broken by
        :func:`topochannel.kinetic.tie_flips`, whichever backend made it (:func:`topochannel.kinetic.settle`)."""
        flips = _settled_flips(self.simplices, self.neighbors, self.points, None)
        if flips < 0:
            raise MeshError(f"the triangulation of {len(self.points)} points is not a valid one (its neighbour "
                            "entries are out of step, or it is far from Delaunay)")
        if flips:
            _canonical_rows(self.simplices, self.neighbors)

    def moved(self, base: np.ndarray, velocities: np.ndarray, t_from: float, t_to: float,
              max_due: int | None = None) -> Mesh | None:
        """The Delaunay mesh of the points ``base + velocities * t_to``, from this one (the mesh at ``t_from``) by
        edge flips in time order instead of a new triangulation: a kinetic update.

        Each edge with a moving node gets the first time its in-circle certificate fails (the exact root of its
        degree-4 polynomial, see :mod:`topochannel.certificates`); the earliest edge is flipped, the edges around it
        get new certificates, and so on up to ``t_to``; Lawson's flips at ``t_to`` then settle any edge the float
        filter left undecided, with the exact sign, and co-circular ties by the tie rule: the mesh a new
        triangulation of those points gives. Over a window in which many certificates fall due
        (:data:`topochannel.kinetic.COLLAPSE_FROM` per triangle) the update follows the triangles' collapses
        instead, keeping the triangulation valid, and Lawson's flips at ``t_to`` make it Delaunay: the same mesh,
        in fewer flips.

        Returns None (triangulate anew) where the hull's nodes move or a node would leave the hull, where a
        triangle turns over at ``t_to`` (a certificate lost to rounding), where the flips pass their bound, or where
        more than ``max_due`` certificates fall due in the window.

        A chain of moves under one motion (each from the mesh the last one gave, from its time on, as a plan's
        predicted meshes are made) reads again only the edges whose quads flips changed or whose claim of staying
        Delaunay ran out (:class:`topochannel.kinetic.SureEdges`, kept with each mesh moved to, from
        :data:`SURE_CARRY_MIN_NODES` nodes); the meshes are the same.

        Parameters
        ----------
        base : (M, 2) array, m
            Positions at time 0; this mesh's points are ``base + velocities * t_from``.
        velocities : (M, 2) array, m/s
        t_from, t_to : float, s
        max_due : int, optional
            Certificates failing in the window at most, counted before the first flip (see
            :func:`topochannel.kinetic.kinetic_update`): past it a new triangulation is the cheaper way. Default no
            bound.

        Returns
        -------
        Mesh or None
            The mesh at ``t_to`` (this mesh's walls and backend and radii), or None in the cases above.

        Raises
        ------
        MeshError
            Where ``base`` or ``velocities`` is not finite numbers shaped like the mesh's points, or ``t_from`` or
            ``t_to`` is not a finite number.
        InvalidConfigError
            Where ``max_due`` is neither None nor a whole number >= 0 (a ``ValueError`` too).
        """
        base = _floats(base, "base")
        velocities = _floats(velocities, "velocities")
        if base.shape != self.points.shape or velocities.shape != self.points.shape:
            raise MeshError(f"base and velocities must be {self.points.shape} arrays like the mesh's points, got "
                            f"{base.shape} and {velocities.shape}")
        if not (np.isfinite(base).all() and np.isfinite(velocities).all()):  # a NaN velocity made None, silently
            row = int(np.argmax(~(np.isfinite(base).all(axis=1) & np.isfinite(velocities).all(axis=1))))
            raise MeshError(f"base and velocities must be finite, got a NaN or infinite one in row {row}")
        t_from, t_to = _time(t_from, "t_from"), _time(t_to, "t_to")
        if max_due is not None:
            if not is_whole_number(max_due):
                raise InvalidConfigError(f"max_due must be None or a whole number >= 0, got {_short(max_due)}")
            if max_due < 0:
                raise InvalidConfigError(f"max_due must be >= 0, got {max_due}")
        return self._moved(base, velocities, t_from, t_to, max_due)

    def _moved(self, base: np.ndarray, velocities: np.ndarray, t_from: float, t_to: float,
               max_due: int | None) -> Mesh | None:
        """:meth:`moved` of checked motion (the planner's own arrays, finite float64 of the points' shape, finite
        times, ``max_due`` None or a whole number >= 0)."""
        carry = len(self.points) >= SURE_CARRY_MIN_NODES and t_to >= t_from  # none back in time
        motion, sure_in = self._sure_ahead(base, velocities, t_from) if carry else (None, None)
        sure_out = SureEdges.empty(len(self.simplices)) if carry else None
        result = _update(self.simplices, self.neighbors, base, velocities, t_from, t_to, max_due=max_due,
                         delaunay_on=self.points, sure_in=sure_in, sure_out=sure_out)
        if result is None:
            return None
        mesh = self._same_nodes(base + velocities * t_to, self.radii, result)
        if carry:
            mesh.__dict__["_sure"] = (motion, float(t_to), sure_out)
        return mesh

    def end_chain(self) -> None:
        """Drop what this mesh keeps for a next move of its chain (:meth:`moved`: the claims on its edges, about 25
        bytes per triangle, and the motion, shared along the chain): for a caller done moving from it. A later move
        from it is the same, only without the claims."""
        self.__dict__.pop("_sure", None)

    def _sure_ahead(self, base: np.ndarray, velocities: np.ndarray, t_from: float):
        """The motion (copies of ``base`` and ``velocities``, shared along a chain) to keep with a mesh this one is
        moved to, and the claims on this one's edges (:class:`topochannel.kinetic.SureEdges`) that the move which
        made it gave, where that was :meth:`moved` under the same motion to ``t_from`` (else None)."""
        carry = self.__dict__.get("_sure")
        if carry is not None:
            (old_base, old_vel), t_mesh, sure = carry
            if t_mesh == t_from and np.array_equal(old_base, base) and np.array_equal(old_vel, velocities):
                return (old_base, old_vel), sure
        return (base.copy(), velocities.copy()), None

    def _same_nodes(self, points: np.ndarray, radii: np.ndarray,
                    triangulation: tuple[np.ndarray, np.ndarray] | None, backend: str | None = None) -> Mesh:
        """A mesh of this one's nodes (its walls, checked) at ``points``: its rows ``triangulation`` made for it
        (rotated in place), or with None triangulated anew by ``backend`` (default this mesh's)."""
        mesh = Mesh(points, radii, self.walls, self.backend if backend is None else backend,
                    triangulation=triangulation, _own=True)
        if len(self.walls):
            mesh.__dict__["_wall_keys"] = self._wall_keys  # same nodes, same walls
        return mesh

    def carried_to(self, points: np.ndarray, radii: np.ndarray | None = None) -> Mesh | None:
        """This mesh's nodes at other positions ``points`` (M, 2) in m, by flips from this mesh instead of a new
        triangulation.

        For a planner in a loop, whose nodes moved a little since its last cycle. First this mesh's triangles are
        taken at ``points``: where none turned over and every node stays inside the hull's edges they are a
        triangulation there, and Lawson's flips (exact signs) make it Delaunay. Where a triangle turned over, the hull
        nodes are moved first the same way, the others staying, and then the others' straight motion to ``points`` is
        followed by certificate flips (:meth:`moved`, with the hull now still). The result is exactly Delaunay on
        ``points``, with co-circular ties broken by the tie rule: the mesh a new triangulation gives. None where neither
        applies (a node left the hull, a triangle turned over in the hull's move, two nodes met on one spot, the
        flips passed their bound, one per triangle for the motion: see :func:`topochannel.kinetic.kinetic_update`)
        or ``points`` is not of this mesh's shape. Worth it for small motions: past about the nodes' spacing a new
        triangulation is cheaper, and a reshuffled scene costs up to a few triangulations before it gives up.

        Parameters
        ----------
        points : (M, 2) array, m
        radii : (M,) array, m, optional
            The nodes' radii there (default: this mesh's), finite and >= 0 as :class:`Mesh` takes them.

        Returns
        -------
        Mesh or None
            Of this mesh's walls and backend; None in the cases above, and for ``points`` that are not all finite.

        Raises
        ------
        MeshError
            For ``points`` that cannot be read as real numbers; ``radii`` that are not numbers, not one per point,
            negative or not finite.
        """
        if radii is not None:
            radii = _checked_radii(radii, len(self.points))
        points = _floats(points, "points")
        if points.shape != self.points.shape or not np.isfinite(points).all():
            return None
        still = np.zeros_like(points)
        # An update over no time at ``points``: its upright and hull checks, then Lawson's flips.
        result = _update(self.simplices, self.neighbors, points, still, 0.0, 0.0, delaunay_on=self.points)
        if result is None:
            t, i = np.nonzero(self.neighbors < 0)  # the hull's edges: edge i of triangle t, opposite its vertex i
            hull = np.concatenate([self.simplices[t, (i + 1) % 3], self.simplices[t, (i + 2) % 3]])
            mid = self.points.copy()
            mid[hull] = points[hull]
            result = (self.simplices, self.neighbors)
            if not np.array_equal(mid, self.points):
                result = _update(*result, mid, still, 0.0, 0.0, delaunay_on=self.points)
            if result is not None:
                # From t = -1 (about ``mid``) to t = 0, where the positions are ``points`` bit for bit; the hull
                # nodes' velocities are 0 exactly.
                # At most a flip per triangle: past that a new triangulation is the cheaper way.
                result = _update(*result, points, points - mid, -1.0, 0.0, max_flips=len(self.simplices),
                                 delaunay_on=mid)
        if result is None:
            return None
        return self._same_nodes(points, self.radii if radii is None else radii, result)

    def _walk_box(self) -> np.ndarray | None:
        """The box (xmin, ymin, xmax, ymax, m) inside which a walk over this mesh finds every node near a point
        (:func:`delaunay_contains`' ``near``); None where no walk may be trusted."""
        return _NO_BOX

    @property
    def n_triangles(self) -> int:
        """The number of triangles, T."""
        return self.simplices.shape[0]

    def locate(self, points: ArrayLike) -> np.ndarray:
        """Index of the triangle holding each point, -1 outside the mesh. ``points`` (P, 2) or (2,), m.

        A point on an edge or vertex shared by several triangles gets the one of lowest node ids among them (its
        ``simplices`` row first in order), whatever the order of the rows.

        Parameters
        ----------
        points : (..., 2) array_like, m
            One point (2,), or any stack of them, such as (P, 2). A point with a NaN coordinate lies in none.

        Returns
        -------
        (...) ndarray of intp
            Triangle indices, the shape of ``points`` less its last axis: a 0-d array for one point.

        Raises
        ------
        MeshError
            For points that cannot be read as numbers or whose last axis is not of length 2.
        """
        pts = _floats(points, "points")
        if pts.ndim == 0 or pts.shape[-1] != 2:
            raise MeshError(f"points must be (P, 2) or (2,), got shape {pts.shape}")
        flat = np.ascontiguousarray(pts.reshape(-1, 2))
        out = _locate(self.points, np.asarray(self.simplices, dtype=np.int64),
                      np.asarray(self.neighbors, dtype=np.int64), flat).astype(np.intp)
        return out.reshape(pts.shape[:-1])

    def find_triangle(self, nodes: ArrayLike) -> int:
        """Index of the triangle whose vertices are the three node ids ``nodes`` (any order); -1 if none.

        A scan of every row, O(T).

        Parameters
        ----------
        nodes : array_like of int, 3 ids

        Returns
        -------
        int

        Raises
        ------
        MeshError
            For ``nodes`` that are not three whole numbers of int64's range.
        """
        ids = nodes if isinstance(nodes, np.ndarray) else np.asarray(nodes)
        if ids.shape != (3,) or ids.dtype.kind not in "iu":
            if not (ids.shape == (3,) and ids.dtype.kind == "f" and (np.abs(ids) < 2.0 ** 62).all()
                    and np.array_equal(ids, np.round(ids))):
                raise MeshError(f"nodes must be three node ids, got {nodes!r}")
            ids = ids.astype(np.int64)
        elif ids.dtype.kind == "u" and ids.max() >= 2 ** 63:  # no node's, and past the compiled scan's int64
            raise MeshError(f"nodes must be three node ids, got {ids.tolist()}")
        a, b, c = sorted(ids.tolist())
        return int(_find_triangle(self.simplices.astype(np.int64, copy=False), a, b, c))

    def triangle_points(self, tris: ArrayLike | None = None, points: np.ndarray | None = None) -> np.ndarray:
        """Vertex positions (T, 3, 2) of triangles ``tris`` (default all), at ``points`` (default the mesh's).

        Parameters
        ----------
        tris : (K,) int array_like, optional
            Triangle indices; default every triangle.
        points : (M, 2) array, m, optional
            Node positions to read the vertices from (another time's); default the mesh's.

        Returns
        -------
        (K, 3, 2) ndarray, m
            A new array, the vertices in each row's counter-clockwise order (at the mesh's points).

        Raises
        ------
        MeshError
            For ``tris`` that are not whole numbers in [0, T) (a negative one is not counted from the end), or
            ``points`` that are not numbers of the mesh's points' shape.
        """
        pts = self.points if points is None else self._points_like(points)
        simp = self.simplices if tris is None else self.simplices[_ids(tris, self.n_triangles, "tris")]
        return pts[simp]

    def _points_like(self, points: ArrayLike) -> np.ndarray:
        """``points`` as floats of this mesh's points' shape (another time's positions of its nodes), or
        :class:`MeshError` naming the shapes."""
        pts = _floats(points, "points")
        if pts.shape != self.points.shape:
            raise MeshError(f"points must be a {self.points.shape} array like the mesh's points, got shape "
                            f"{pts.shape}")
        return pts

    @cached_property
    def edges(self) -> np.ndarray:
        """Unique undirected edges (E, 2), lower node index first, in increasing order of (lower, higher)."""
        return _sorted_edges(self.simplices, self.neighbors, len(self.points))

    @cached_property
    def triangle_edges(self) -> np.ndarray:
        """Edge id (into :attr:`edges`) of edge ``i`` of each triangle, (T, 3)."""
        m = len(self.points)
        a, b = self.simplices[:, _NEXT], self.simplices[:, _PREV]
        return np.searchsorted(self.edges[:, 0] * m + self.edges[:, 1], np.minimum(a, b) * m + np.maximum(a, b))

    @cached_property
    def opposite(self) -> np.ndarray:
        """Vertex of the neighbouring triangle across edge ``i`` that is not on that edge, (T, 3); -1 at the hull."""
        return self._opposite_rows(np.arange(self.n_triangles))

    def opposite_of(self, tris: ArrayLike) -> np.ndarray:
        """The rows of :attr:`opposite` for triangles ``tris`` only, (K, 3): work in K, not in the mesh's size.

        Parameters
        ----------
        tris : (K,) int array_like
            Triangle indices.

        Returns
        -------
        (K, 3) int64 ndarray
            Node ids; -1 at the hull.

        Raises
        ------
        MeshError
            For ``tris`` that are not whole numbers in [0, T) (a negative one is not counted from the end).
        """
        tris = _ids(tris, self.n_triangles, "tris")
        return self._opposite_of(tris)

    def _opposite_of(self, tris: np.ndarray) -> np.ndarray:
        """:meth:`opposite_of` of checked ids, an intp array (the planner's channels)."""
        if "opposite" in self.__dict__:
            return self.opposite[tris]
        if tris.ndim != 1:
            return self._opposite_rows(tris.reshape(-1)).reshape(*tris.shape, 3)
        return self._opposite_rows(tris)

    def _opposite_rows(self, tris: np.ndarray) -> np.ndarray:
        return _opposite_rows(self.simplices, self.neighbors, np.ascontiguousarray(tris, dtype=np.int64))

    @cached_property
    def portal_nodes(self) -> tuple[np.ndarray, np.ndarray]:
        """Node indices (left, right) of the exit portal through every edge of every triangle, each (T, 3).

        Left and right are as seen by someone leaving the triangle through that edge.
        """
        return self.simplices[:, _PREV], self.simplices[:, _NEXT]

    def portal_ends(self, tris: ArrayLike, sides: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Node indices (left, right) of the exit portal through edge ``sides`` of triangles ``tris``.

        Left and right are as seen by someone leaving the triangle through that edge (:attr:`portal_nodes`).

        Parameters
        ----------
        tris : (K,) int array_like
            Triangle indices.
        sides : (K,) int array_like
            The edge of each, 0-2 (edge ``i`` is opposite vertex ``i``).

        Returns
        -------
        left, right : (K,) int64 ndarray
            Node ids.

        Raises
        ------
        MeshError
            For ``tris`` that are not whole numbers in [0, T), ``sides`` that are not 0, 1 or 2 (a negative one is
            not counted from the end), or the two of different shapes.
        """
        tris = _ids(tris, self.n_triangles, "tris")
        sides = _ids(sides, 3, "sides", "edge numbers")
        if tris.shape != sides.shape:
            raise MeshError(f"tris and sides must be of one shape, a side per triangle, got {tris.shape} and "
                            f"{sides.shape}")
        return self.simplices[tris, _PREV[sides]], self.simplices[tris, _NEXT[sides]]

    @cached_property
    def portal_widths(self) -> np.ndarray:
        """Clear width of edge ``i`` of each triangle, ``|p_a - p_b| - r_a - r_b``, (T, 3) in m."""
        a = self.simplices[:, _NEXT]
        b = self.simplices[:, _PREV]
        d = self.points[a] - self.points[b]
        return np.hypot(d[..., 0], d[..., 1]) - self.radii[a] - self.radii[b]

    @cached_property
    def _wall_keys(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The walls without repeats (:func:`topochannel.walls.wall_keys`)."""
        return wall_keys(self.walls, len(self.points))

    @cached_property
    def _wall_data(self) -> tuple[np.ndarray, np.ndarray]:
        """Edge ``i`` of each triangle that is a wall or crosses one (T, 3), and each triangle split by a wall that
        runs through one of its vertices and out through the opposite edge (T,)."""
        return _wall_blocking(self.points, self.simplices, self.neighbors, self.walls, *self._wall_keys)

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
        return self._arcs[0]

    @cached_property
    def open_arcs(self) -> np.ndarray:
        """Whether the search may cross edge ``i`` of each triangle, (T, 3) bool: a neighbour there and no wall."""
        arcs = self._arcs[1]
        arcs.flags.writeable = False  # shared by every search on this mesh
        return arcs

    @cached_property
    def _arcs(self) -> tuple[np.ndarray, np.ndarray]:
        """:attr:`blocked` and :attr:`open_arcs`, in one compiled pass."""
        return _blocked_open(self.neighbors, *self._wall_data)

    def clear_points(self, tris: ArrayLike, target: ArrayLike, clearance_extra: float,
                     points: np.ndarray | None = None) -> np.ndarray:
        """Nearest points of triangles ``tris`` to ``target`` kept clear of each vertex's disc.

        The clearance from vertex ``v`` is ``radii[v] + clearance_extra`` (m). See
        :func:`topochannel.geometry.nearest_clear_points`.

        Parameters
        ----------
        tris : (K,) int array_like
        target : (2,) or (K, 2) array_like, m
        clearance_extra : float, m
        points : (M, 2) array, m, optional
            Vertex positions to use instead of the mesh's (a later time's).

        Returns
        -------
        (K, 2) ndarray, m
            NaN rows where no clear point exists.

        Raises
        ------
        MeshError
            For ``tris`` that are not whole numbers in [0, T) (a negative one is not counted from the end), or
            ``points`` that are not numbers of the mesh's points' shape.
        QueryError
            Where ``clearance_extra`` is not a real number, a vertex's clearance, ``radii[v] + clearance_extra``,
            is negative or NaN (a ``ValueError`` too, as before), or ``target`` is not one finite point or one
            per triangle (as :func:`topochannel.geometry.nearest_clear_points`).
        """
        tris = _ids(tris, self.n_triangles, "tris")
        extra = _clearance_extra(clearance_extra)
        clr = self.radii[self.simplices[tris]] + extra
        return nearest_clear_points(self.triangle_points(tris, points), clr, target)

    def dual_positions(self, goal: ArrayLike, clearance_extra: float) -> np.ndarray:
        """Dual-node positions by the Target Attraction Principle, (T, 2) in m.

        Each triangle's dual node is its point nearest to ``goal`` (2,), m, that keeps ``radius + clearance_extra``
        (m) from every vertex (the goal itself when it lies inside and clear); the centroid where no such point
        exists.

        Parameters
        ----------
        goal : (2,) array_like, m
        clearance_extra : float, m
            Clearance from each vertex beyond its radius (the ego's radius plus padding).

        Returns
        -------
        (T, 2) ndarray, m
            One row per triangle of the mesh.

        Raises
        ------
        QueryError
            Where ``clearance_extra`` is not a real number, a vertex's clearance, ``radius + clearance_extra``, is
            negative or NaN (a ``ValueError`` too, as before), or ``goal`` is not one finite point (2,) (as
            :func:`topochannel.geometry.dual_points`).
        """
        goal = _target(goal, None, "goal")
        extra = _clearance_extra(clearance_extra)
        return dual_points(self.triangle_points(), self.radii[self.simplices] + extra, goal)


def _qhull_backend(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    try:
        tri = Delaunay(points)
    except (QhullError, ValueError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else "QhullError"
        first = first.split(" Use option")[0].rstrip()  # Qhull's advice names options no caller can give here
        raise MeshError(f"triangulation of {len(points)} points failed: {first}") from None
    # ``coplanar``: (point, facet, nearest vertex) for each point Qhull left out, unable to tell it from another
    # within its rounding; a node would go missing.
    return tri.simplices.astype(np.intp), tri.neighbors.astype(np.intp), tri.coplanar


def _backend_mesh(points: np.ndarray, backend: str) -> tuple[np.ndarray, np.ndarray, bool]:
    """The backend's triangulation of ``points``, its rows counter-clockwise (int64 arrays), and whether it is
    settled already: made by the exact backend, whose ties are broken by the mesh's rule as it inserts.

    The exact backend works on the points as given, Qhull and Triangle on coordinates relative to the points'
    bounding-box centre (map frames, UTM 1e6 m and more, keep their precision); their rows are then turned by the
    exact orientation on the points as given, and their output checked (:func:`_triangulation_fault`: no flat
    triangle, a convex hull, every point used). Where the exact backend cannot give a sign (coordinates beyond
    :data:`topochannel.predicates.EXACT_RANGE`) Qhull triangulates; where Qhull or Triangle leaves a point out
    (centred, or within Qhull's rounding, it is not told from another) or returns a mesh that fails the check (nearly
    collinear points on the hull), the exact backend does, and where it cannot, after Triangle, Qhull; where none
    can, a MeshError names the points or the fault.
    """
    undecided = False
    if backend == "incremental":
        exact = _incremental_backend(points)
        if exact is not None:
            return *exact, True
        undecided = True
    rounding = "scipy" if backend == "incremental" else backend
    lo, hi = points.min(axis=0), points.max(axis=0)
    centred = points - 0.5 * (lo + hi)
    try:
        simp, nbr, left_out = _triangle_backend(centred) if rounding == "triangle" else _qhull_backend(centred)
    except MeshError as exc:
        if not undecided:
            raise
        raise MeshError(f"{exc} (coordinates reach {float(np.abs(points).max()):.3g} m, where the exact backend "
                        "cannot decide and Qhull is the last resort)") from None
    name = "Triangle" if rounding == "triangle" else "Qhull"
    fault = None
    if not len(left_out):
        simp, nbr = np.array(simp, dtype=np.int64), np.array(nbr, dtype=np.int64)
        fault = _triangulation_fault(points, simp, nbr, turn=True)
        if fault is None:
            return simp, nbr, False
    exact = None if backend == "incremental" else _incremental_backend(points)
    if exact is not None:
        return *exact, True
    if rounding == "triangle":
        return _backend_mesh(points, "scipy")  # Qhull may manage what Triangle rounds wrong (coordinates near 1e-80)
    if fault is not None:
        raise MeshError(f"triangulation of {len(points)} points failed: {name}'s mesh is not a triangulation of "
                        f"them ({fault}), and the exact backend cannot decide their signs")
    i, _, j = (int(v) for v in left_out[0])
    raise MeshError(f"triangulation of {len(points)} points left point {i} out: neither {name} nor the exact "
                    f"backend can separate it from point {j} ({len(left_out)} point(s) in all)")


def _incremental_backend(points: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """:mod:`topochannel.delaunay` (Bowyer-Watson, exact predicates; counter-clockwise rows); None where a sign
    cannot be had in its expansions (coordinates beyond :data:`topochannel.predicates.EXACT_RANGE`)."""
    n = len(points)
    status, simp, nbr, (i, j) = delaunay.triangulate(points)
    if status == delaunay.OK:
        return simp, nbr
    if status == delaunay.UNDECIDABLE:
        return None
    if status == delaunay.COLLINEAR:
        raise MeshError(f"triangulation of {n} points failed: " + ("at least 3 are needed" if n < 3 else
                                                                   "they are collinear"))
    if status == delaunay.DUPLICATE:
        raise MeshError(f"triangulation of {n} points failed: points {i} and {j} coincide")
    raise MeshError(f"triangulation of {n} points failed: the incremental backend passed its bound (a bug: please "
                    "report the points)")


def _triangle_backend(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Shewchuk's Triangle (the ``triangle`` package, an optional dependency under a non-commercial licence), and
    the points it left out (coinciding with another), as rows (point, -1, nearest other point)."""
    try:
        import triangle
    except ImportError:
        raise MeshError("mesh backend 'triangle' needs the optional package triangle (Shewchuk's Triangle, free for "
                        "non-commercial use only): pip install 'topochannel[triangle]'") from None
    n = len(points)
    if n < 3:
        raise MeshError(f"triangulation of {n} points failed: at least 3 are needed")
    # Triangle crashes on points that all coincide and returns broken meshes for coordinates near the float range's
    # end; both are refused before it is called.
    size = float(np.abs(points).max())
    if not size <= TRIANGLE_MAX_COORDINATE:
        raise MeshError(f"triangulation of {n} points failed: coordinates reach {size:.3g} m from their centre, "
                        f"beyond the {TRIANGLE_MAX_COORDINATE:.0e} m the triangle backend accepts")
    if min(np.ptp(points[:, 0]), np.ptp(points[:, 1])) == 0:
        raise MeshError(f"triangulation of {n} points failed: they are collinear (all on one axis-parallel line)")
    out = triangle.triangulate({"vertices": points}, "Qzn")  # quiet, indices from 0, with neighbours
    if "triangles" not in out or len(out["triangles"]) == 0:
        raise MeshError(f"triangulation of {n} points failed: they are collinear")
    simp = np.asarray(out["triangles"], dtype=np.intp)
    nbr = np.asarray(out["neighbors"], dtype=np.intp)
    unused = np.flatnonzero(np.bincount(simp.ravel(), minlength=n) == 0)
    if len(unused):  # (point, -1, nearest other point), as Qhull's coplanar rows
        near = [int(np.argmin(np.where(np.arange(n) == u, np.inf, np.abs(points - points[u]).sum(axis=1))))
                for u in unused]
        return simp, nbr, np.column_stack([unused, np.full(len(unused), -1), near])
    hull = int((nbr < 0).sum())
    if len(simp) != 2 * n - 2 - hull:
        raise MeshError(f"triangulation of {n} points failed: the backend returned {len(simp)} triangles for "
                        f"{hull} hull edges, not {2 * n - 2 - hull}")
    return simp, nbr, np.empty((0, 3), dtype=np.intp)


def _canonical(simplices: np.ndarray, neighbors: np.ndarray, copy: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Rotate each counter-clockwise triangle to start at its lowest node id (neighbours alongside), so that the
    same triangle reads the same whichever way the mesh was made. Returns new arrays, or with ``copy=False`` the
    int64 inputs rotated in place."""
    as_array = np.array if copy else np.asarray
    simp = as_array(simplices, dtype=np.int64)
    nbr = as_array(neighbors, dtype=np.int64)
    _canonical_rows(simp, nbr)
    return simp, nbr


def _checked_walls(walls, m: int) -> np.ndarray:
    """The walls given to :class:`Mesh`, checked (:func:`topochannel.scene.wall_pairs`): compiled code indexes the
    nodes with them."""
    arr, why, i = wall_pairs(walls, m)
    if arr is None:
        raise MeshError(f"walls {why}" if i is None else f"wall {i} {why}")
    return arr


def _given_rows(triangulation, m: int) -> tuple[np.ndarray, np.ndarray]:
    """A triangulation given to :class:`Mesh` as int64 copies, its shapes and indices checked (no compiled code
    reads an index out of range)."""
    try:
        simp, nbr = (np.array(a) for a in triangulation)
    except (TypeError, ValueError):
        raise MeshError("triangulation must be (simplices, neighbors), two (T, 3) int arrays") from None
    if simp.ndim != 2 or simp.shape[1:] != (3,) or nbr.shape != simp.shape or len(simp) == 0:
        raise MeshError(f"triangulation: simplices and neighbors must be two (T, 3) int arrays of one shape, got "
                        f"{simp.shape} and {nbr.shape}")
    if not (np.issubdtype(simp.dtype, np.integer) and np.issubdtype(nbr.dtype, np.integer)):
        raise MeshError(f"triangulation: simplices and neighbors must be int arrays, got {simp.dtype} and "
                        f"{nbr.dtype}")
    if simp.min() < 0 or simp.max() >= m:
        raise MeshError(f"triangulation: simplices must hold node ids in [0, {m}), got {simp.min()}..{simp.max()}")
    if nbr.min() < -1 or nbr.max() >= len(simp):
        raise MeshError(f"triangulation: neighbors must hold triangle ids in [0, {len(simp)}) or -1, got "
                        f"{nbr.min()}..{nbr.max()}")
    return simp.astype(np.int64), nbr.astype(np.int64)


def _triangulation_fault(points: np.ndarray, simp: np.ndarray, nbr: np.ndarray, turn: bool = False) -> str | None:
    """What keeps counter-clockwise rows (T, 3) and their neighbours from being a triangulation of all of
    ``points`` (M, 2): a row not counter-clockwise (exact sign), neighbour entries that do not answer each other, a
    node in no triangle, a hull that is not one convex loop (a hole, or a dent where Qhull rounded nearly
    collinear hull nodes). None where it is one. With ``turn``, clockwise rows (a rounding backend's) are first
    turned counter-clockwise by the exact orientation, neighbours alongside, in place."""
    m = len(points)
    o = orient2d(points[simp[:, 0]], points[simp[:, 1]], points[simp[:, 2]])
    if turn:
        cw = o < 0
        simp[cw, 1], simp[cw, 2] = simp[cw, 2].copy(), simp[cw, 1].copy()
        nbr[cw, 1], nbr[cw, 2] = nbr[cw, 2].copy(), nbr[cw, 1].copy()
        o = np.abs(o)
    if not (o > 0).all():
        t = int(np.argmax(~(o > 0)))
        return f"triangle {simp[t].tolist()} is {'flat' if o[t] == 0 else 'clockwise'}"
    if not _consistent(simp, nbr):
        return "its neighbour entries do not answer each other"
    used = np.zeros(m, dtype=bool)
    used[simp.ravel()] = True
    if not used.all():
        return f"node {int(np.argmin(used))} is in no triangle"
    t, i = np.nonzero(nbr < 0)
    b, c = simp[t, (i + 1) % 3], simp[t, (i + 2) % 3]  # hull edges b -> c, the mesh on their left
    after = np.full(m, -1, dtype=np.int64)
    after[b] = c
    loop = _boundary_loop(after, int(b[0]), len(b)) if len(b) else np.empty(0, dtype=np.int64)
    if len(np.unique(b)) != len(b) or len(loop) != len(b) or len(simp) != 2 * m - 2 - len(b):
        return "its boundary is not one loop around all the triangles (a hole, or a node on it twice)"
    bends = orient2d(points[loop], points[after[loop]], points[after[after[loop]]])
    if (bends < 0).any():
        return f"its hull is not convex at node {int(after[loop[int(np.argmax(bends < 0))]])}"
    # Left turns only, and the edge directions go round once (one run of upward ones): a convex loop.
    d = points[after[loop]] - points[loop]  # the sign of a difference of doubles is exact
    up = (d[:, 1] > 0) | ((d[:, 1] == 0) & (d[:, 0] > 0))
    if int((up & ~np.roll(up, 1)).sum()) != 1:
        return "its boundary winds round more than once"
    return None


@jit
def _boundary_loop(after, start, h):
    """The nodes met following ``after`` from ``start``, back to it: empty unless that takes exactly ``h`` steps."""
    out = np.empty(h, dtype=np.int64)
    v = start
    for k in range(h):
        out[k] = v
        v = after[v]
        if v < 0:
            return out[:0]
        if v == start:
            return out[: k + 1] if k + 1 == h else out[:0]
    return out[:0]


@jit
def _sorted_edges(simp, nbr, m):
    """Each edge once (from its lower-numbered triangle, or its only one at the hull) as (lower, higher) node ids,
    sorted: a counting sort on the lower id, then an insertion sort of each node's few higher ids. (E, 2)."""
    # Every slot's ends are gathered and its edge counted without a branch on whether it is taken: which slots are
    # is as good as random in row order, and a mispredicted branch per slot was most of the time.
    lo_of = np.empty(3 * simp.shape[0], dtype=np.int64)
    hi_of = np.empty(3 * simp.shape[0], dtype=np.int64)
    count = np.zeros(m + 1, dtype=np.int64)
    k = 0
    for t in range(simp.shape[0]):
        for i in range(3):
            a, b = simp[t, (i + 1) % 3], simp[t, (i + 2) % 3]
            lo = min(a, b)
            lo_of[k] = lo
            hi_of[k] = max(a, b)
            take = (nbr[t, i] < 0) | (nbr[t, i] > t)
            count[lo + 1] += take
            k += take
    for v in range(m):
        count[v + 1] += count[v]
    out = np.empty((k, 2), dtype=np.int64)
    fill = count[:m].copy()
    for j in range(k):
        lo = lo_of[j]
        out[fill[lo], 0] = lo
        out[fill[lo], 1] = hi_of[j]
        fill[lo] += 1
    for v in range(m):
        for j in range(count[v] + 1, count[v + 1]):
            hi = out[j, 1]
            q = j
            while q > count[v] and out[q - 1, 1] > hi:
                out[q, 1] = out[q - 1, 1]
                q -= 1
            out[q, 1] = hi
    return out


@jit
def _opposite_rows(simp, nbr, tris):
    """For each of ``tris``, the vertex across each edge (-1 at the hull), (K, 3)."""
    out = np.full((tris.shape[0], 3), -1, dtype=simp.dtype)
    for r in range(tris.shape[0]):
        for i in range(3):
            if nbr[tris[r], i] >= 0:
                out[r, i] = _opposite_one(simp, nbr, tris[r], i)
    return out


@jit
def _blocked_open(nbr, half, split):
    """Edges blocked by a wall (``half``, or all three of a triangle ``split`` by one), and the arcs open to the
    search (a neighbour and no wall), each (T, 3) bool."""
    blocked = np.empty(nbr.shape, dtype=np.bool_)
    arcs = np.empty(nbr.shape, dtype=np.bool_)
    for t in range(nbr.shape[0]):
        for i in range(3):
            blocked[t, i] = half[t, i] or split[t]
            arcs[t, i] = not blocked[t, i] and nbr[t, i] >= 0
    return blocked, arcs


@jit
def _canonical_rows(simp, nbr):
    """Rotate each triangle to start at its lowest node id, neighbours alongside, in place."""
    for t in range(simp.shape[0]):
        r = 0
        if simp[t, 1] < simp[t, r]:
            r = 1
        if simp[t, 2] < simp[t, r]:
            r = 2
        if r:
            a, b, c = simp[t, r], simp[t, (r + 1) % 3], simp[t, (r + 2) % 3]
            na, nb, nc = nbr[t, r], nbr[t, (r + 1) % 3], nbr[t, (r + 2) % 3]
            simp[t, 0], simp[t, 1], simp[t, 2] = a, b, c
            nbr[t, 0], nbr[t, 1], nbr[t, 2] = na, nb, nc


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
def _locate(points, simp, nbr, q):
    """The triangle (counter-clockwise, rotated to its lowest node id) holding each point of ``q``, boundary
    included; -1 where none does. A point on an edge or a vertex gets the triangle of the lowest node ids, in order,
    of those holding it, so that the answer does not depend on the order of the rows.

    Each point is sought by a visibility walk from the first row (across an edge it lies beyond, up to one step per
    triangle); where it ends in a triangle that holds the point inside each edge by more than
    :data:`LOCATE_MARGIN` (no rounding can put it in another), that is the answer. Elsewhere (on or near an edge or
    a node, outside the hull, a walk that runs out) every row is read (:func:`_locate_scan`)."""
    out = np.full(q.shape[0], -1, dtype=np.int64)
    for j in range(q.shape[0]):
        qx, qy = q[j, 0], q[j, 1]
        t = 0
        for _ in range(simp.shape[0]):
            beyond = -1
            for i in range(3):
                a, b = simp[t, i], simp[t, (i + 1) % 3]
                if not _orient(points[a, 0], points[a, 1], points[b, 0], points[b, 1], qx, qy) >= 0:
                    beyond = i
                    break
            if beyond < 0:
                if _inside_by(points, simp, t, qx, qy, 1.0):
                    out[j] = t
                break
            t = nbr[t, (beyond + 2) % 3]  # across the edge opposite the third vertex
            if t < 0:
                break
        if out[j] < 0:
            out[j] = _locate_scan(points, simp, qx, qy)
    return out


@jit
def _inside_by(points, simp, t, qx, qy, factor):
    """Whether (qx, qy) lies inside triangle ``t`` by more than ``factor`` times :data:`LOCATE_MARGIN` of each
    edge's scale (``|ax - qx| |by - qy| + |ay - qy| |bx - qx|`` for its ends a, b): no rounding can put it in
    another triangle."""
    for i in range(3):
        a, b = simp[t, i], simp[t, (i + 1) % 3]
        ax, ay, bx, by = points[a, 0], points[a, 1], points[b, 0], points[b, 1]
        o = _orient(ax, ay, bx, by, qx, qy)
        if not o > factor * LOCATE_MARGIN * (abs(ax - qx) * abs(by - qy) + abs(ay - qy) * abs(bx - qx)):
            return False
    return True


@jit
def _locate_scan(points, simp, qx, qy):
    """:func:`_locate` of one point by reading every row."""
    best = -1
    for t in range(simp.shape[0]):
        strict = True
        inside = True
        for i in range(3):
            a, b = simp[t, i], simp[t, (i + 1) % 3]
            o = _orient(points[a, 0], points[a, 1], points[b, 0], points[b, 1], qx, qy)
            if not o >= 0:
                inside = False
                break
            if o == 0:
                strict = False
        if not inside:
            continue
        if strict:  # inside no other triangle: each edge's float orientation is the negation of its twin's
            return t
        if best < 0 or (simp[t, 0], simp[t, 1], simp[t, 2]) < (simp[best, 0], simp[best, 1], simp[best, 2]):
            best = t
    return best
