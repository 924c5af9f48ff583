"""Built-in scenes: a straight road crossed by pedestrians, after the paper's synthetic experiment.

The layout is that of :mod:`topochannel.synthetic` (documented there); :func:`road_scene` is the synthetic
scenario's scene at t = 0, :func:`district_scene` a longer road of it among many more nodes (the benchmarks'
large scenes).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .boundary import boundary_nodes
from .config import PlannerConfig
from .errors import InvalidConfigError
from .scene import Ego, Scene
from .synthetic import SyntheticConfig, synthetic_scenario

__all__ = ["road_scene", "district_scene", "EGO_RADIUS", "EGO_SPEED", "PEDESTRIAN_RADIUS"]

EGO_RADIUS = SyntheticConfig.ego_radius  # m
EGO_SPEED = SyntheticConfig.ego_speed  # m/s
PEDESTRIAN_RADIUS = SyntheticConfig.pedestrian_radius  # m


def road_scene(seed: int, n_pedestrians: int | None = None, length: float = 30.0, width: float = 7.0,
               padding: float = 0.2, spacing: float | None = None) -> tuple[Scene, Ego, np.ndarray]:
    """A road crossed by pedestrians, at t = 0: the scene of ``synthetic_scenario(seed)`` at its start.

    Parameters
    ----------
    seed : int
        Seed of the pedestrians' count, positions, directions and speeds.
    n_pedestrians : int, optional
        Default: drawn uniformly from 10 to 20 with the seed.
    length, width : float, m
    padding : float, m
        Safety padding used to space the boundary nodes.
    spacing : float, m, optional
        Gap between boundary nodes instead of the one ``padding`` gives (denser boundaries make larger scenes
        for benchmarks).

    Returns
    -------
    scene : Scene
        Pedestrians first (kind ``dynamic``), then the virtual nodes of the road's boundary.
    ego : Ego
    goal : (2,) ndarray, m

    Raises
    ------
    InvalidConfigError
        For a seed or ``n_pedestrians`` that is not a whole number >= 0, a ``width`` that is not > 0, a ``length``
        of 7 m or less (the pedestrians spawn from 5 m along the road to 2 m before its end), or a negative
        ``padding`` (:class:`topochannel.synthetic.SyntheticConfig`).
    InvalidSceneError
        For a ``spacing`` that is not > 0.
    """
    cfg = replace(SyntheticConfig(), length=length, width=width, padding=padding)
    s = synthetic_scenario(seed, n_pedestrians, cfg)
    view = s.scene_at(0.0)
    scene = view.scene
    if spacing is not None:
        objects = view.node_object >= 0
        bpos, walls = boundary_nodes(s.boundaries, spacing)
        n = int(objects.sum())
        scene = Scene(np.vstack([scene.positions[objects], bpos]),
                      np.vstack([scene.velocities[objects], np.zeros_like(bpos)]),
                      np.concatenate([scene.radii[objects], np.zeros(len(bpos))]),
                      [k for k, o in zip(scene.kinds, objects) if o] + ["virtual"] * len(bpos),
                      area=scene.area, walls=walls + n)
    return scene, view.ego, s.goal.copy()


def district_scene(n_nodes: int, seed: int) -> tuple[Scene, Ego, np.ndarray]:
    """A road 100 m long and 10 m wide, with 55 pedestrians and boundary nodes every 0.6 m on its closed boundary
    (its two edges, and the ends that close them 2 m past the road's; ``road_scene(seed, 55, 100, 10,
    spacing=0.6)``, 437 nodes), among ``n_nodes`` nodes in all: the rest scattered beside the road at about 4 m^2
    each (radius 0.3 m), 14% of them walking (0.5 m/s standard deviation per axis), the others still. The ego's
    route is the same 98 m whatever ``n_nodes``: what grows is the mesh.

    Parameters
    ----------
    n_nodes : int
        Nodes in all: the scattered nodes make up the rest past the road's 437; for 437 or fewer the scene is the
        road's alone.
    seed : int
        Seed of the road's pedestrians (as :func:`road_scene`) and, offset by 10 000, of the scattered nodes.

    Returns
    -------
    scene : Scene
        The road's nodes first (as :func:`road_scene`), then the scattered ones (kind ``dynamic``, moving or not);
        its area grown to hold them.
    ego : Ego
    goal : (2,) ndarray, m

    Raises
    ------
    InvalidConfigError
        For a seed that is not a whole number >= 0, or ``n_nodes`` that is not a whole number up to
        :attr:`PlannerConfig.max_nodes`'s default (a scene no default plan takes).
    """
    most = PlannerConfig().max_nodes
    if not (isinstance(n_nodes, (int, np.integer)) and not isinstance(n_nodes, bool) and 0 <= n_nodes <= most):
        raise InvalidConfigError(f"n_nodes must be a whole number from 0 to {most}, got {n_nodes!r}")
    scene, ego, goal = road_scene(seed, n_pedestrians=55, length=100.0, width=10.0, spacing=0.6)
    extra = n_nodes - scene.n
    if extra <= 0:
        return scene, ego, goal
    rng = np.random.default_rng(10_000 + seed)
    side = max(130.0, float(np.sqrt(4.0 * (extra + scene.n) + 130.0 * 40.0)))
    lo_box, hi_box = np.array([50.0 - side / 2, 5.0 - side / 2]), np.array([50.0 + side / 2, 5.0 + side / 2])
    pos = np.empty((0, 2))
    while len(pos) < extra:
        cand = rng.uniform(lo_box, hi_box, (2 * extra, 2))
        off_road = (cand[:, 1] < -3.0) | (cand[:, 1] > 13.0) | (cand[:, 0] < -5.0) | (cand[:, 0] > 105.0)
        pos = np.vstack([pos, cand[off_road]])
    pos = pos[:extra]
    vel = np.where(rng.random((extra, 1)) < 0.14, rng.normal(0.0, 0.5, (extra, 2)), 0.0)
    lo = np.minimum(scene.area[:2], pos.min(axis=0))
    hi = np.maximum(scene.area[2:], pos.max(axis=0))
    big = Scene(np.vstack([scene.positions, pos]), np.vstack([scene.velocities, vel]),
                np.concatenate([scene.radii, np.full(extra, 0.3)]), list(scene.kinds) + ["dynamic"] * extra,
                area=np.concatenate([lo, hi]), walls=scene.walls)
    return big, ego, goal
