"""Scenes of the benchmark scripts, by name: ``synthetic``, ``road`` and ``district-N``.

- ``synthetic``: the built-in synthetic road (30 m, 7 m wide, 10-20 pedestrians, about 57 nodes with its boundary).
- ``road``: a nuScenes-sized scene, about 440 nodes: a road 100 m long and 10 m wide with 55 pedestrians and boundary
  nodes every 0.6 m on its two edges.
- ``district-N``: that road in a district of about N nodes: the rest are scattered beside the road at about 4 m^2
  each, 14% of them walking (0.5 m/s standard deviation per axis), the others static. The ego's route stays the
  same 98 m, so what grows with N is the mesh, not the route.
"""

from __future__ import annotations

import re

from topochannel.errors import InvalidConfigError
from topochannel.examples import district_scene, road_scene


def make(name: str, seed: int):
    """(scene, ego, goal) of the named scene for one seed; :class:`InvalidConfigError` for a name of none."""
    if name == "synthetic":
        return road_scene(seed)
    if name == "road":
        return road_scene(seed, n_pedestrians=55, length=100.0, width=10.0, spacing=0.6)
    if re.fullmatch(r"district-[0-9]+", name):
        return district_scene(int(name.split("-", 1)[1]), seed)
    raise InvalidConfigError(f"unknown scene {name!r}: use synthetic, road or district-N (N nodes, a whole number)")
