"""Scenes of the benchmark scripts, by name: ``synthetic``, ``road`` and ``district-N``.

- ``synthetic``: the built-in synthetic road (30 m, 7 m wide, 10-20 pedestrians, about 57 nodes with its boundary).
- ``road``: a nuScenes-sized scene, about 440 nodes: a road 100 m long and 10 m wide with 55 pedestrians and boundary
  nodes every 0.6 m on its two edges.
- ``district-N``: that road in a district of about N nodes: the rest are scattered beside the road at about 4 m^2
  each, 14% of them walking (0.5 m/s standard deviation per axis), the others static. The ego's route stays the
  same 98 m, so what grows with N is the mesh, not the route.
"""

from __future__ import annotations

import numpy as np

import topochannel as tc
from topochannel.examples import road_scene


def district(n_nodes: int, seed: int):
    """The ``road`` scene of ``seed`` set among about ``n_nodes`` nodes (see the module notes)."""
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
    big = tc.Scene(np.vstack([scene.positions, pos]), np.vstack([scene.velocities, vel]),
                   np.concatenate([scene.radii, np.full(extra, 0.3)]), list(scene.kinds) + ["dynamic"] * extra,
                   area=np.concatenate([lo, hi]), walls=scene.walls)
    return big, ego, goal


def make(name: str, seed: int):
    """(scene, ego, goal) of the named scene for one seed."""
    if name == "synthetic":
        return road_scene(seed)
    if name == "road":
        return road_scene(seed, n_pedestrians=55, length=100.0, width=10.0, spacing=0.6)
    if name.startswith("district-"):
        return district(int(name.split("-", 1)[1]), seed)
    raise ValueError(f"unknown scene {name!r}: use synthetic, road or district-N")
