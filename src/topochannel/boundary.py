"""Virtual nodes: drivable-area boundaries turned into evenly spaced static nodes joined by walls."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .errors import InvalidSceneError
from .scene import KINDS, LinearMotion, Scene, as_points, as_positive

__all__ = ["boundary_spacing", "boundary_nodes", "add_boundaries", "MAX_BOUNDARY_NODES"]

MAX_BOUNDARY_NODES = 1_000_000  # virtual nodes at most; longer boundaries are refused before any is placed


def boundary_spacing(ego_radius: float, padding: float, node_radius: float = 0.0, factor: float = 0.9) -> float:
    """Largest safe gap between neighbouring virtual nodes, m.

    A portal between two virtual nodes of radius ``r`` spaced ``s`` apart has width ``s - 2 r``; it is passable when
    that is at least ``2 (ego_radius + padding)``. The spacing returned is ``factor`` times the spacing at which
    that portal would just become passable, so no such portal ever is.

    Parameters
    ----------
    ego_radius, padding, node_radius : float, m
    factor : float in (0, 1)

    Returns
    -------
    float, m

    Raises
    ------
    InvalidSceneError
        Naming the argument: a size that is negative or not a finite number, a factor outside (0, 1), or sizes whose
        sum is 0 (every portal would be passable) or overflows.
    """
    sizes = [as_positive(v, name, strict=False) for v, name in
             ((ego_radius, "ego_radius"), (padding, "padding"), (node_radius, "node_radius"))]
    factor = as_positive(factor, "factor", strict=True)
    if not factor < 1:
        raise InvalidSceneError("factor", f"must lie in (0, 1), got {factor}")
    limit = 2.0 * sum(sizes)
    if not (np.isfinite(limit) and limit > 0):
        raise InvalidSceneError("ego_radius", f"2 * (ego_radius + padding + node_radius) must be finite and > 0, got "
                                              f"2 * ({' + '.join(map(str, sizes))})")
    return factor * limit


def boundary_nodes(lines: Sequence, spacing: float, closed: bool | Sequence[bool] | None = None
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Place nodes along boundary polylines or polygon rings.

    Each segment of a line is divided into equal pieces no longer than ``spacing``. A line whose first and last
    points are equal, or that ``closed`` marks, is a ring. Points shared by several lines become one node.

    Parameters
    ----------
    lines : sequence of (K, 2) array_like, m
    spacing : float, m
        Largest gap between consecutive nodes (see :func:`boundary_spacing`).
    closed : bool or sequence of bool, optional
        Whether each line is a ring; default: rings are detected by a repeated first point.

    Returns
    -------
    positions : (B, 2) ndarray, m
        At most :data:`MAX_BOUNDARY_NODES`; more raise :class:`InvalidSceneError`.
    walls : (W, 2) ndarray of int
        Index pairs (into ``positions``) of consecutive nodes on a line.

    Raises
    ------
    InvalidSceneError
        Naming the argument: a spacing that is not a positive finite number, lines that are not a sequence of
        polylines of finite points, ``closed`` not one bool per line, a line ``closed`` marks with fewer than 3
        distinct points (was a wall list run there and back), or more than :data:`MAX_BOUNDARY_NODES` nodes.
    """
    spacing = as_positive(spacing, "spacing", strict=True)
    if isinstance(lines, (str, bytes)) or not isinstance(lines, (Sequence, np.ndarray)):
        raise InvalidSceneError("lines", f"must be a sequence of polylines, got {type(lines).__name__}")
    if isinstance(closed, (bool, np.bool_)) or closed is None:
        closed = [None if closed is None else bool(closed)] * len(lines)
    if isinstance(closed, (str, bytes)) or not isinstance(closed, (Sequence, np.ndarray)):
        raise InvalidSceneError("closed", f"must be a bool or one bool per line, got {type(closed).__name__}")
    if len(closed) != len(lines):
        raise InvalidSceneError("closed", f"must have one entry per line ({len(lines)}), got {len(closed)}")
    index: dict[tuple[float, float], int] = {}
    points: list[tuple[float, float]] = []
    walls: list[tuple[int, int]] = []

    def node(p: np.ndarray) -> int:
        key = (float(p[0]), float(p[1]))
        if key not in index:
            index[key] = len(points)
            points.append(key)
        return index[key]

    for li, (line, ring) in enumerate(zip(lines, closed)):
        pts = as_points(line, f"lines[{li}]")
        if ring is None:
            ring = len(pts) > 2 and bool(np.all(pts[0] == pts[-1]))
        if ring and np.all(pts[0] == pts[-1]):
            pts = pts[:-1]
        if ring:
            pts = np.vstack([pts, pts[:1]])
        keep = np.concatenate([[True], np.any(pts[1:] != pts[:-1], axis=1)])
        pts = pts[keep]
        if len(pts) < 2:
            raise InvalidSceneError(f"lines[{li}]", "needs at least 2 distinct points")
        if ring and closed[li] is not None and len(pts) < 4:  # the ring's first point repeated at its end
            raise InvalidSceneError(f"lines[{li}]", f"closed=True needs at least 3 distinct points for a ring, got "
                                                    f"{len(pts) - 1}: a ring of 2 would run there and back")
        with np.errstate(over="ignore"):  # a piece past the floats (from -1e308 to 1e308) or a spacing of 5e-324
            lengths = np.hypot(*np.diff(pts, axis=0).T)
            total = len(points) + 1 + np.maximum(np.ceil(lengths / spacing - 1e-9), 1).sum()  # with the first
        if not total <= MAX_BOUNDARY_NODES:
            shown = f"{int(total)}" if total < 1e7 else f"{total:.3g}"  # exact near the bound
            raise InvalidSceneError(f"lines[{li}]", f"needs {shown} boundary nodes at {spacing:.3g} m spacing, "
                                                    f"more than the {MAX_BOUNDARY_NODES} allowed")
        prev = node(pts[0])
        for a, b in zip(pts[:-1], pts[1:]):
            pieces = max(1, int(np.ceil(np.hypot(*(b - a)) / spacing - 1e-9)))
            for s in np.arange(1, pieces + 1) / pieces:
                cur = node(b if s == 1.0 else a + (b - a) * s)
                if cur != prev:
                    walls.append((prev, cur))
                prev = cur
    pos = np.array(points, dtype=float).reshape(-1, 2)
    return pos, np.array(walls, dtype=np.intp).reshape(-1, 2)


def add_boundaries(scene: Scene, lines: Sequence, spacing: float, radius: float = 0.0,
                   closed: bool | Sequence[bool] | None = None) -> Scene:
    """Return a new scene with ``scene``'s nodes followed by virtual nodes on ``lines``, joined by walls.

    Parameters
    ----------
    scene : Scene
    lines : sequence of (K, 2) array_like, m
    spacing : float, m
    radius : float, m
        Radius of each virtual node.
    closed : see :func:`boundary_nodes`

    The new scene's motion is linear: ``scene``'s linear velocities (those of its motion model), the virtual nodes
    still.

    Returns
    -------
    Scene

    Raises
    ------
    InvalidSceneError
        For a ``scene`` that is not a Scene or whose motion model is not linear (it cannot be extended), a
        negative radius, or any of :func:`boundary_nodes`' reasons.
    """
    if not isinstance(scene, Scene):
        raise InvalidSceneError("scene", f"must be a Scene, got {type(scene).__name__}")
    radius = as_positive(radius, "radius", strict=False)
    if scene.linear_velocities is None:
        raise InvalidSceneError("scene.motion", f"a {type(scene.motion).__name__} is not linear: its nodes' motion "
                                                "cannot be extended to the boundary nodes")
    pos, walls = boundary_nodes(lines, spacing, closed)
    n = scene.n
    positions = np.vstack([scene.positions, pos])
    still = np.zeros_like(pos)
    return Scene(
        positions,
        np.vstack([scene.velocities, still]),
        np.concatenate([scene.radii, np.full(len(pos), radius)]),
        np.concatenate([scene.kind_codes, np.full(len(pos), KINDS.index("virtual"), dtype=np.int8)]),
        area=scene.area,
        walls=np.vstack([scene.walls, walls + n]),
        motion=LinearMotion(positions, np.vstack([scene.linear_velocities, still])),
    )
