"""Virtual nodes: drivable-area boundaries turned into evenly spaced static nodes joined by walls."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .errors import InvalidSceneError
from .scene import KINDS, Scene, as_points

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
    """
    if not 0 < factor < 1:
        raise InvalidSceneError("factor", f"must lie in (0, 1), got {factor}")
    limit = 2.0 * (ego_radius + padding + node_radius)
    if not np.isfinite(limit) or limit <= 0:
        raise InvalidSceneError("ego_radius", f"ego radius plus padding must be > 0, got {ego_radius} + {padding}")
    return factor * limit


def boundary_nodes(lines: Sequence, spacing: float, closed: bool | Sequence[bool] | None = None):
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
    """
    if not (np.isfinite(spacing) and spacing > 0):
        raise InvalidSceneError("spacing", f"must be > 0, got {spacing}")
    if isinstance(closed, bool) or closed is None:
        closed = [closed] * len(lines)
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
        keep = np.concatenate([[True], np.any(np.diff(pts, axis=0) != 0, axis=1)])
        pts = pts[keep]
        if len(pts) < 2:
            raise InvalidSceneError(f"lines[{li}]", "needs at least 2 distinct points")
        lengths = np.hypot(*np.diff(pts, axis=0).T)
        total = len(points) + np.ceil(lengths / spacing - 1e-9).sum()
        if not total <= MAX_BOUNDARY_NODES:
            raise InvalidSceneError(f"lines[{li}]", f"needs {total:.3g} boundary nodes at {spacing:.3g} m spacing, "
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
    """
    pos, walls = boundary_nodes(lines, spacing, closed)
    n = scene.n
    return Scene(
        np.vstack([scene.positions, pos]),
        np.vstack([scene.velocities, np.zeros_like(pos)]),
        np.concatenate([scene.radii, np.full(len(pos), float(radius))]),
        list(scene.kinds) + [KINDS[2]] * len(pos),
        area=scene.area,
        walls=np.vstack([scene.walls, walls + n]),
    )
