"""Built-in scenes: a straight road crossed by pedestrians, after the paper's synthetic experiment.

The layout is that of :mod:`topochannel.synthetic` (documented there); :func:`road_scene` is the synthetic
scenario's scene at t = 0.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .boundary import boundary_nodes
from .scene import Ego, Scene
from .synthetic import SyntheticConfig, synthetic_scenario

__all__ = ["road_scene", "EGO_RADIUS", "EGO_SPEED", "PEDESTRIAN_RADIUS"]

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
