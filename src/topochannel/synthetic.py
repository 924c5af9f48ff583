"""The paper's synthetic experiment: a straight road crossed by pedestrians, scenario i from seed i.

Layout (m, m/s, s), :class:`SyntheticConfig` defaults:

- **Road**: 30 m long along +x (from x = 0 to x = ``length``), 7 m wide (edges at y = 0 and y = ``width``). Its
  boundary, which carries the virtual nodes, is the closed rectangle from x = -2 to ``length + 2`` between the two
  edges: the ends are closed too, so no channel leaves the road round them.
- **Working area**: ``[-2, -5, length + 2, width + 5]``.
- **Ego**: a disc of radius 1.0 m at 2.0 m/s from (1, width / 2) to (length - 1, width / 2), "the end of the road";
  time step 0.1 s (10 Hz), time limit 25 s. Planner padding 0.2 m (:class:`topochannel.PlannerConfig`), also used to
  space the virtual nodes (:func:`topochannel.boundary_spacing`).
- **Pedestrians**: 10 to 20 (uniform integer), discs of radius 0.3 m. Spawn region: x uniform in [5, length - 2],
  y uniform in [-4, width + 4] (on the road or up to 4 m beside it). Each walks in a straight line perpendicular to
  the road, along +y or -y (even odds), at a speed uniform in [0.25, 1] m/s, for the whole run.

The draws come from ``numpy.random.default_rng(seed)`` in this order: count, x, y, direction, speed. The
scenario's scene at t = 0 is the built-in scene :func:`topochannel.examples.road_scene`.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass, fields

import numpy as np

from .config import configuration, is_finite_number
from .errors import InvalidConfigError
from .scenario import MAX_OBJECTS, Scenario, Track

__all__ = ["SyntheticConfig", "synthetic_scenario", "synthetic_scenarios", "parse_seeds"]


@configuration
@dataclass(frozen=True)
class SyntheticConfig:
    """Parameters of the synthetic road scenarios, with units.

    Raises
    ------
    InvalidConfigError
        Naming the field: a value that is not a finite number, a length, width, ego radius or speed, time step or
        limit that is not > 0, a padding, pedestrian radius, count, speed or margin beside the road below 0, a
        pedestrian count that is not whole, a most below its least, or a spawn region that ends before it starts.
    """

    length: float = 30.0
    """Road length, m."""
    width: float = 7.0
    """Road width, m."""
    ego_radius: float = 1.0
    """Ego disc radius, m."""
    ego_speed: float = 2.0
    """Ego speed, m/s."""
    padding: float = 0.2
    """Safety padding used to space the boundary's virtual nodes, m."""
    pedestrian_radius: float = 0.3
    """Pedestrian disc radius, m."""
    min_pedestrians: int = 10
    """Fewest pedestrians."""
    max_pedestrians: int = 20
    """Most pedestrians (inclusive)."""
    min_speed: float = 0.25
    """Slowest pedestrian, m/s."""
    max_speed: float = 1.0
    """Fastest pedestrian, m/s."""
    spawn_x_start: float = 5.0
    """Spawn region starts this far along the road, m."""
    spawn_x_end_margin: float = 2.0
    """Spawn region ends this far before the end of the road, m."""
    spawn_y_margin: float = 4.0
    """Spawn region reaches this far beside each road edge, m."""
    dt: float = 0.1
    """Simulation time step, s."""
    time_limit: float = 25.0
    """Time limit of a run, s."""

    def __post_init__(self) -> None:
        positive = ("length", "width", "ego_radius", "ego_speed", "dt", "time_limit")
        non_negative = ("padding", "pedestrian_radius", "min_pedestrians", "min_speed", "spawn_y_margin")
        for f in fields(self):
            v = getattr(self, f.name)
            if not is_finite_number(v):
                raise InvalidConfigError(f"{f.name}={v!r} must be a finite number")
            if f.name in ("min_pedestrians", "max_pedestrians") and not (int(v) == v and v <= MAX_OBJECTS):
                raise InvalidConfigError(f"{f.name}={v!r} must be a whole number at most {MAX_OBJECTS}")
            if f.name in positive and not v > 0:
                raise InvalidConfigError(f"{f.name}={v!r} must be > 0")
            if f.name in non_negative and not v >= 0:
                raise InvalidConfigError(f"{f.name}={v!r} must be >= 0")
        for most, least in (("max_pedestrians", "min_pedestrians"), ("max_speed", "min_speed")):
            if getattr(self, most) < getattr(self, least):
                raise InvalidConfigError(f"{most}={getattr(self, most)!r} must be at least "
                                         f"{least}={getattr(self, least)!r}")
        if not self.spawn_x_start <= self.length - self.spawn_x_end_margin:
            raise InvalidConfigError(f"spawn_x_start={self.spawn_x_start!r} must be at most length - "
                                     f"spawn_x_end_margin = {self.length - self.spawn_x_end_margin!r} m")


def synthetic_scenario(seed: int, n_pedestrians: int | None = None,
                       config: SyntheticConfig | None = None) -> Scenario:
    """Synthetic scenario number ``seed``.

    Parameters
    ----------
    seed : int
        Seed of ``numpy.random.default_rng``; scenario i comes from seed i.
    n_pedestrians : int, optional
        Override the drawn count (the count is still drawn, so the other draws do not change).
    config : SyntheticConfig, optional

    Returns
    -------
    Scenario
        Named ``synthetic-{seed}``, pedestrians ``p0``, ``p1``, ... with straight tracks sampled at 0 and the time
        limit (extrapolated beyond).

    Raises
    ------
    InvalidConfigError
        For a seed or ``n_pedestrians`` that is not a whole number >= 0 (a bool neither), or a ``config`` that is
        not a :class:`SyntheticConfig`.
    InvalidSceneError
        Where :class:`Scenario` still refuses what the configuration gives (values so large that positions
        overflow).
    """
    if not _whole(seed):
        raise InvalidConfigError(f"synthetic seed must be a whole number >= 0, got {seed!r}")
    if n_pedestrians is not None and not (_whole(n_pedestrians) and n_pedestrians <= MAX_OBJECTS):
        raise InvalidConfigError(f"n_pedestrians must be a whole number from 0 to {MAX_OBJECTS}, got "
                                 f"{n_pedestrians!r}")
    c = SyntheticConfig() if config is None else config
    if not isinstance(c, SyntheticConfig):
        raise InvalidConfigError(f"config must be a SyntheticConfig, got {type(c).__name__}")
    rng = np.random.default_rng(seed)
    n = int(rng.integers(int(c.min_pedestrians), int(c.max_pedestrians) + 1))
    if n_pedestrians is not None:
        n = int(n_pedestrians)
    x = rng.uniform(c.spawn_x_start, c.length - c.spawn_x_end_margin, n)
    y = rng.uniform(-c.spawn_y_margin, c.width + c.spawn_y_margin, n)
    direction = rng.choice([-1.0, 1.0], n)
    speed = rng.uniform(c.min_speed, c.max_speed, n)
    t = np.array([0.0, c.time_limit])
    objects = [Track(f"p{i}", "dynamic", c.pedestrian_radius, t,
                     np.array([[x[i], y[i]], [x[i], y[i] + direction[i] * speed[i] * c.time_limit]]))
               for i in range(n)]
    x0, x1 = -2.0, c.length + 2.0
    boundary = np.array([[x0, 0.0], [x1, 0.0], [x1, c.width], [x0, c.width], [x0, 0.0]])
    return Scenario(f"synthetic-{seed}", c.dt, c.time_limit, np.array([1.0, c.width / 2]),
                    np.array([c.length - 1.0, c.width / 2]), c.ego_speed, c.ego_radius,
                    np.array([x0, -5.0, x1, c.width + 5.0]), [boundary], objects, c.padding,
                    {"generator": "topochannel.synthetic", "seed": int(seed)})


def synthetic_scenarios(seeds: Iterable[int], config: SyntheticConfig | None = None) -> list[Scenario]:
    """The synthetic scenarios of ``seeds`` (an iterable of ints), in order.

    Parameters
    ----------
    seeds : iterable of int
        Each a whole number >= 0, as :func:`synthetic_scenario` takes it (a float is refused, not truncated).
    config : SyntheticConfig, optional

    Returns
    -------
    list of Scenario
        ``synthetic_scenario(seed, config=config)`` of each seed, each with its drawn pedestrian count.

    Raises
    ------
    InvalidConfigError
        For a seed that is not a whole number >= 0; for ``seeds`` that are not an iterable of seeds (None, one
        number, text, which :func:`parse_seeds` reads; were Python's TypeError).
    """
    if seeds is None or isinstance(seeds, (str, bytes, dict)) or not isinstance(seeds, Iterable):
        hint = ": parse_seeds reads text like '0-199'" if isinstance(seeds, (str, bytes)) else ""
        raise InvalidConfigError(f"seeds must be an iterable of seeds, whole numbers >= 0, got "
                                 f"{type(seeds).__name__}{hint}")
    return [synthetic_scenario(s, config=config) for s in seeds]


def _whole(v) -> bool:
    """Whether ``v`` is a Python or numpy integer >= 0 (not a bool)."""
    return not isinstance(v, (bool, np.bool_)) and isinstance(v, (int, np.integer)) and v >= 0


MAX_SEEDS = 1_000_000  # seeds of one list at most


def _seed_int(text: str) -> int:
    """A seed written in ASCII digits (a leading minus kept for the negative-seed message); else ValueError, where
    Python's ``int`` also reads ``1_0`` as 10, ``+3`` and other scripts' digits."""
    text = text.strip()
    if not re.fullmatch(r"-?[0-9]+", text):
        raise ValueError(text)
    return int(text)


def parse_seeds(text: str) -> list[int]:
    """Seeds from ``"0-199"``, ``"3,5,10-12"`` or ``"7"``: ranges inclusive, order kept, duplicates refused, at
    most :data:`MAX_SEEDS`.

    Parameters
    ----------
    text : str
        Comma-separated seeds and ``LO-HI`` ranges (``LO <= HI``), blanks around each part allowed.

    Returns
    -------
    list of int
        Each seed >= 0, in the order given.

    Raises
    ------
    InvalidConfigError
        For anything else, naming the bad part; for a ``text`` that is not a str (``parse_seeds(5)`` was read as
        ``"5"``).
    """
    if not isinstance(text, str):
        raise InvalidConfigError(f"seeds: parse_seeds reads text like '0-199' or '3,5', got {type(text).__name__}")
    out: list[int] = []
    for part in text.split(","):
        part = part.strip()
        try:
            if "-" in part[1:]:
                a, b = part.split("-", 1) if not part.startswith("-") else (part, "")
                lo, hi = _seed_int(a), _seed_int(b)
                if hi < lo:
                    raise ValueError
            else:
                lo = hi = _seed_int(part)
        except ValueError:
            raise InvalidConfigError(f"seeds: {part!r} is not a seed or a range like 0-199") from None
        if len(out) + hi - lo + 1 > MAX_SEEDS:
            raise InvalidConfigError(f"seeds: {text!r} names more than {MAX_SEEDS} seeds")
        out.extend(range(lo, hi + 1))
    if len(set(out)) != len(out):
        raise InvalidConfigError(f"seeds: {text!r} names a seed twice")
    if any(s < 0 for s in out):
        raise InvalidConfigError(f"seeds: {text!r} has a negative seed")
    return out
