"""Built-in scenes: a straight road crossed by pedestrians, after the paper's synthetic experiment.

Layout (all in m, m/s): the road runs along x from 0 to ``length`` with edges at y = 0 and y = ``width``; its
boundary is the closed rectangle from x = -2 to ``length + 2`` between those edges, carrying virtual nodes (the
ends are closed so no channel leaves the road round them); the working area is ``[-2, -5, length + 2, width + 5]``.
The ego (radius 1.0, speed 2.0) starts at (1, width / 2) and drives to
(length - 1, width / 2). Pedestrians (radius 0.3) stand at x uniform in [5, length - 2] and y uniform in
[-4, width + 4], and walk across the road (along +y or -y, chosen at random) at a speed uniform in [0.25, 1].
"""

from __future__ import annotations

import numpy as np

from .boundary import boundary_nodes, boundary_spacing
from .scene import Ego, Scene

__all__ = ["road_scene", "EGO_RADIUS", "EGO_SPEED", "PEDESTRIAN_RADIUS"]

EGO_RADIUS = 1.0  # m
EGO_SPEED = 2.0  # m/s
PEDESTRIAN_RADIUS = 0.3  # m


def road_scene(seed: int, n_pedestrians: int | None = None, length: float = 30.0, width: float = 7.0,
               spacing: float | None = None, padding: float = 0.2):
    """A road crossed by pedestrians, at t = 0.

    Parameters
    ----------
    seed : int
        Seed of the pedestrians' positions, directions and speeds.
    n_pedestrians : int, optional
        Default: drawn uniformly from 10 to 20 with the seed.
    length, width : float, m
    spacing : float, m, optional
        Gap between boundary nodes; default :func:`boundary_spacing` for the ego and ``padding``.
    padding : float, m

    Returns
    -------
    scene : Scene
        Pedestrians first (kind ``dynamic``), then the virtual nodes of the two road edges.
    ego : Ego
    goal : (2,) ndarray, m
    """
    rng = np.random.default_rng(seed)
    n = int(rng.integers(10, 21)) if n_pedestrians is None else int(n_pedestrians)
    x = rng.uniform(5.0, length - 2.0, n)
    y = rng.uniform(-4.0, width + 4.0, n)
    direction = rng.choice([-1.0, 1.0], n)
    speed = rng.uniform(0.25, 1.0, n)
    if spacing is None:
        spacing = boundary_spacing(EGO_RADIUS, padding)
    x0, x1 = -2.0, length + 2.0
    lines = [np.array([[x0, 0.0], [x1, 0.0], [x1, width], [x0, width], [x0, 0.0]])]
    bpos, walls = boundary_nodes(lines, spacing)
    pos = np.vstack([np.column_stack([x, y]), bpos])
    vel = np.vstack([np.column_stack([np.zeros(n), direction * speed]), np.zeros_like(bpos)])
    radii = np.concatenate([np.full(n, PEDESTRIAN_RADIUS), np.zeros(len(bpos))])
    kinds = ["dynamic"] * n + ["virtual"] * len(bpos)
    scene = Scene(pos, vel, radii, kinds, area=[-2.0, -5.0, length + 2.0, width + 5.0], walls=walls + n)
    ego = Ego([1.0, width / 2], EGO_SPEED, EGO_RADIUS)
    return scene, ego, np.array([length - 1.0, width / 2])
