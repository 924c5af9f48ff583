"""Scenario: a world that moves by itself, from which a scene is taken at any time.

A scenario holds the working area, drivable-area boundaries, objects with tracks, and the ego's task (start, goal,
speed, radius), plus the simulation's time step and limit. Object tracks are interpolated linearly between samples
and extrapolated past their ends with their end velocity; an object with one sample stands still. An object with
presence bounds (``Track.present_from``, ``present_until``) is in the scene only between them. An object with a
``length`` and ``width`` is a box (yaw per sample) represented in the scene by nodes on its footprint; otherwise it
is a disc of ``radius`` represented by one node at its centre.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from .boundary import MAX_BOUNDARY_NODES, boundary_nodes, boundary_spacing
from .config import is_finite_number
from .errors import InvalidSceneError, QueryError
from .scene import DYNAMIC, STATIC, VIRTUAL, Ego, Scene, as_floats, as_point, as_positive, read_floats, read_only_state

__all__ = ["Track", "Scenario", "SceneView", "FOOTPRINT_NODE_RADIUS", "repeated_name"]

FOOTPRINT_NODE_RADIUS = 0.1  # m, radius of each node on a box's footprint
OBJECT_KINDS = ("static", "dynamic")
MAX_STEPS = 1_000_000  # simulation steps of one scenario at most (time_limit / dt): some minutes of plans
MAX_SAMPLES = 1_000_000  # samples of one track at most
MAX_OBJECTS = 100_000  # objects of one scenario at most: its scenes would be far past PlannerConfig.max_nodes
_DOUBLE_EPS = np.finfo(np.float64).eps
_DERIVED = ("_virtual", "_footprint_offsets", "object_shapes", "_tracks", "_layout", "_layouts")  # cached properties
_LAYOUTS = 1024  # node layouts of sets of present objects kept by a scenario


def repeated_name(scenarios: Sequence[Scenario]) -> tuple[str, int] | None:
    """The first scenario name that ``scenarios`` hold more than once, with its count; None where each is once.

    Runs, their outputs and scenario files are keyed by scenario name, so a name held twice would make one replace
    the other.

    Parameters
    ----------
    scenarios : sequence of Scenario

    Returns
    -------
    (str, int) or None
    """
    names = [sc.name for sc in scenarios]
    seen = set()
    for n in names:
        if n in seen:
            return n, names.count(n)
        seen.add(n)
    return None


@dataclass(frozen=True)
class Track:
    """One object's motion.

    Attributes
    ----------
    id : str
    kind : {"static", "dynamic"}
    radius : float, m
        Disc radius (for a box: used only where no footprint is given).
    t : (S,) ndarray, s, strictly increasing
    xy : (S, 2) ndarray, m
    length, width : float or None, m
        Box size along and across its heading.
    yaw : (S,) ndarray or None, rad
    present_from, present_until : float, s
        The object is in the scene only from ``present_from`` to ``present_until`` (both included): a tracked
        object is there while it is recorded, ``Track(..., present_from=t[0], present_until=t[-1])``. Default
        always (-inf, inf), its track extrapolated before its first sample and after its last; ``present_from``
        may be -inf and ``present_until`` inf, not the other way round.

    Raises
    ------
    InvalidSceneError
        Naming the object and the field: a kind that is neither, times that are not finite and strictly increasing,
        samples whose shapes do not match, a size or radius that is negative or not a number, a length without a
        width, or presence bounds out of order.
    """

    id: str
    kind: str
    radius: float
    t: np.ndarray
    xy: np.ndarray
    length: float | None = None
    width: float | None = None
    yaw: np.ndarray | None = None
    present_from: float = -math.inf
    present_until: float = math.inf

    def __post_init__(self):
        where = f"objects[{self.id!r}]"
        if not isinstance(self.id, str):
            raise InvalidSceneError(where, f"id must be a str, got {type(self.id).__name__}")
        if not isinstance(self.kind, str) or self.kind not in OBJECT_KINDS:
            raise InvalidSceneError(f"{where}.kind", f"{self.kind!r} is not one of {', '.join(OBJECT_KINDS)}")
        t = as_floats(self.t, f"{where}.t")
        xy = as_floats(self.xy, f"{where}.xy")
        if t.ndim != 1:  # a scalar or a nested list was "needs at least one sample"
            raise InvalidSceneError(f"{where}.t", f"must be a 1-d array of sample times, s, got shape {t.shape}")
        if len(t) == 0:
            raise InvalidSceneError(f"{where}.t", "needs at least one sample")
        if len(t) > MAX_SAMPLES:
            raise InvalidSceneError(f"{where}.t", f"{len(t)} samples are more than {MAX_SAMPLES}")
        if xy.shape != (len(t), 2):
            raise InvalidSceneError(f"{where}.xy", f"must have shape ({len(t)}, 2), got {xy.shape}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(xy))):
            raise InvalidSceneError(where, "track has NaN or infinite values")
        with np.errstate(over="ignore", invalid="ignore"):  # samples near +-1e308: a step of inf s or m
            dt = np.diff(t)
            if np.any(dt <= 0):
                raise InvalidSceneError(f"{where}.t", "times must increase strictly")
            fast = ~np.isfinite(np.diff(xy, axis=0) / dt[:, None]).all(axis=1)
        if fast.any():
            i = int(np.argmax(fast))
            raise InvalidSceneError(f"{where}.t", f"samples {i} and {i + 1} are too close in time: the speed between "
                                    "them is not a finite number")
        object.__setattr__(self, "radius", as_positive(self.radius, f"{where}.radius", strict=False))
        if (self.length is None) != (self.width is None):
            raise InvalidSceneError(where, "length and width go together")
        if self.length is not None:
            object.__setattr__(self, "length", as_positive(self.length, f"{where}.length", strict=True))
            object.__setattr__(self, "width", as_positive(self.width, f"{where}.width", strict=True))
        yaw = None
        if self.yaw is not None:
            yaw = as_floats(self.yaw, f"{where}.yaw")
            if yaw.shape != t.shape or not np.all(np.isfinite(yaw)):
                raise InvalidSceneError(f"{where}.yaw", f"must be {len(t)} finite values")
        for name in ("present_from", "present_until"):
            v = getattr(self, name)
            if not (is_finite_number(v) or isinstance(v, (float, np.floating)) and math.isinf(v)):
                raise InvalidSceneError(f"{where}.{name}", f"must be a number of seconds (or +-inf), got {v!r}")
            object.__setattr__(self, name, float(v))
        if self.present_from == math.inf or self.present_until == -math.inf:
            bad = "present_from" if self.present_from == math.inf else "present_until"
            raise InvalidSceneError(f"{where}.{bad}", f"{getattr(self, bad)} leaves the object never present")
        if not self.present_from <= self.present_until:
            raise InvalidSceneError(f"{where}.present_from", f"{self.present_from} s is after present_until, "
                                                             f"{self.present_until} s")
        for name, arr in (("t", t), ("xy", xy), ("yaw", yaw)):
            if arr is not None:
                arr = arr.copy()  # the track's own, read-only: a scenario reads its tracks once
                arr.flags.writeable = False
            object.__setattr__(self, name, arr)

    __setstate__ = read_only_state  # arrays come out of a pickle writeable

    @property
    def is_box(self) -> bool:
        """Whether the object is a box (``length`` and ``width`` given) rather than a disc."""
        return self.length is not None

    def present(self, t: float) -> bool:
        """Whether the object is in the scene at ``t`` s (``present_from <= t <= present_until``), ``t`` read as
        :meth:`Scenario.present` reads it.

        Parameters
        ----------
        t : float, s
            A real number; a numpy float keeps its precision (a long double is not rounded to a double).

        Returns
        -------
        bool

        Raises
        ------
        InvalidSceneError
            For a time that is not a finite real number.
        """
        t = _time(t)
        return bool(self.present_from <= t <= self.present_until)

    def state(self, t: float) -> tuple[np.ndarray, np.ndarray, float]:
        """Position (2,) m, velocity (2,) m/s and yaw (rad) at time ``t`` s.

        Linear between samples and extrapolated past either end with the velocity of the nearest pair of samples;
        a static object, or one of one sample, stands at its first sample with zero velocity. The yaw is
        interpolated along the shorter turn between samples and held past either end; without yaws it is the
        heading of the velocity (0 where the object stands still). Presence is not consulted.

        Parameters
        ----------
        t : float, s
            A finite real number, read as :meth:`present` reads it; a time far past the samples can still give
            positions past the floats' range (infinite), which the scene then refuses.

        Returns
        -------
        position : (2,) ndarray of float64, m
            A new array.
        velocity : (2,) ndarray of float64, m/s
        yaw : float, rad

        Raises
        ------
        InvalidSceneError
            For a time that is not a finite real number (a NaN time gave NaN positions).
        """
        t = _time(t)
        ts, xy = self.t, self.xy
        if len(ts) == 1 or self.kind == "static":
            return xy[0].copy(), np.zeros(2), float(self.yaw[0]) if self.yaw is not None else 0.0
        i = min(max(int(ts.searchsorted(t, side="right")) - 1, 0), len(ts) - 2)
        with np.errstate(over="ignore", invalid="ignore"):  # past the floats: inf, which the scene then refuses
            vel = (xy[i + 1] - xy[i]) / (ts[i + 1] - ts[i])
            pos = xy[i] + vel * (t - ts[i])
            if self.yaw is None:
                vx, vy = float(vel[0]), float(vel[1])
                yaw = math.atan2(vy, vx) if (vx != 0 or vy != 0) else 0.0
            else:
                s = np.clip((t - ts[i]) / (ts[i + 1] - ts[i]), 0.0, 1.0)
                dyaw = np.angle(np.exp(1j * (self.yaw[i + 1] - self.yaw[i])))
                yaw = float(self.yaw[i] + s * dyaw)
        return pos, vel, yaw

    def footprint(self, pos: np.ndarray, yaw: float) -> np.ndarray:
        """Corners (4, 2) of the box at ``pos`` and ``yaw``, counter-clockwise, m.

        For a box only (:attr:`is_box`): a disc's length and width are None.

        Parameters
        ----------
        pos : (2,) array, m
            The box's centre.
        yaw : float, rad
            Its heading, counter-clockwise from +x.

        Returns
        -------
        (4, 2) ndarray of float64, m
            Front left, rear left, rear right, front right.

        Raises
        ------
        QueryError
            For a disc (it has no corners; was Python's TypeError); for a ``pos`` that is not two finite numbers or
            a ``yaw`` that is not one finite real number (a bool is not one), naming it (were numpy's errors, and
            NaN corners for a NaN).
        """
        if not self.is_box:
            raise QueryError(f"object {self.id!r} is a disc of radius {self.radius} m: it has no box footprint")
        pos = read_floats(pos, lambda what: QueryError(f"footprint of {self.id!r}: pos {what}"))
        if pos.shape != (2,) or not np.all(np.isfinite(pos)):
            raise QueryError(f"footprint of {self.id!r}: pos must be a finite point (x, y), m, got "
                             f"{pos.tolist() if pos.size <= 4 else f'shape {pos.shape}'}")
        if not is_finite_number(yaw):
            raise QueryError(f"footprint of {self.id!r}: yaw must be a finite number of radians, got {yaw!r}")
        c, s = np.cos(yaw), np.sin(yaw)
        hl, hw = self.length / 2, self.width / 2
        local = np.array([[hl, hw], [-hl, hw], [-hl, -hw], [hl, -hw]])
        return pos + local @ np.array([[c, s], [-s, c]])


@dataclass(frozen=True)
class SceneView:
    """A scenario's scene at one time, with the map from nodes back to objects.

    Attributes
    ----------
    scene : Scene
    ego : Ego
    time : float, s
    node_object : (N,) int ndarray
        Index into ``Scenario.objects`` of each node's object, -1 for virtual nodes.
    """

    scene: Scene
    ego: Ego
    time: float
    node_object: np.ndarray


@dataclass(frozen=True)
class Scenario:
    """A planning task in a moving world.

    Attributes
    ----------
    name : str
    dt : float, s
        Simulation time step.
    time_limit : float, s
    start, goal : (2,) ndarray, m
    speed : float, m/s
        Ego speed.
    radius : float, m
        Ego radius.
    area : (4,) ndarray, m
        Working area (xmin, ymin, xmax, ymax).
    boundaries : sequence of (K, 2) array_like, m
        Polylines that carry virtual nodes (a repeated first point closes a ring); kept as a tuple.
    objects : sequence of Track
        Kept as a tuple: a scenario reads its objects once (for its node layout and packed tracks).
    padding : float, m
        Safety padding used to space the virtual nodes.
    meta : dict
        Free-form provenance (data set, scene token, seed, ...).

    Raises
    ------
    InvalidSceneError
        Naming the field: a time step or limit that is not a positive finite number (or a limit under one step or
        past :data:`MAX_STEPS` steps), a start or goal that is not two finite numbers or lies outside the area,
        an area that is not (xmin, ymin, xmax, ymax) with min < max, boundaries that are not a sequence of
        polylines (a number), objects that are not a sequence of Tracks (one Track alone), two objects with one id,
        or neither an object nor a boundary.
    """

    name: str
    dt: float
    time_limit: float
    start: np.ndarray
    goal: np.ndarray
    speed: float
    radius: float
    area: np.ndarray
    boundaries: tuple
    objects: tuple
    padding: float = 0.2
    meta: dict = field(default_factory=dict)

    def __post_init__(self):
        if not isinstance(self.name, str):
            raise InvalidSceneError("name", f"must be a str, got {type(self.name).__name__}")
        for name in ("dt", "time_limit"):
            object.__setattr__(self, name, as_positive(getattr(self, name), name, strict=True))
        if self.time_limit < self.dt:
            raise InvalidSceneError("time_limit", f"{self.time_limit} s is shorter than one step (dt={self.dt} s): "
                                                  "the run would have no cycle")
        if self.time_limit / self.dt > MAX_STEPS:
            raise InvalidSceneError("time_limit", f"{self.time_limit} s at dt={self.dt} s is more than {MAX_STEPS} "
                                                  "steps")
        ego = Ego(self.start, self.speed, self.radius)  # validates the ego fields
        object.__setattr__(self, "speed", ego.speed)  # as floats: a str or a bool was kept as given
        object.__setattr__(self, "radius", ego.radius)
        object.__setattr__(self, "padding", as_positive(self.padding, "padding", strict=False))
        area = as_floats(self.area, "area")
        if area.shape != (4,) or not np.all(np.isfinite(area)) or not (area[0] < area[2] and area[1] < area[3]):
            raise InvalidSceneError("area", f"must be finite (xmin, ymin, xmax, ymax) with min < max, got {self.area}")
        object.__setattr__(self, "area", area)
        object.__setattr__(self, "start", as_point(self.start, "ego.start"))
        object.__setattr__(self, "goal", as_point(self.goal, "ego.goal"))
        if not isinstance(self.meta, dict):
            raise InvalidSceneError("meta", f"must be a dict, got {type(self.meta).__name__}")
        object.__setattr__(self, "objects", _sequence(self.objects, "objects", "Track"))  # a generator read once
        if len(self.objects) > MAX_OBJECTS:
            raise InvalidSceneError("objects", f"{len(self.objects)} objects are more than {MAX_OBJECTS}")
        bad = next((o for o in self.objects if not isinstance(o, Track)), None)
        if bad is not None:
            raise InvalidSceneError("objects", f"must be Track objects, got a {type(bad).__name__}")
        for field_name, p in (("start", self.start), ("goal", self.goal)):
            if not (area[0] <= p[0] <= area[2] and area[1] <= p[1] <= area[3]):
                raise InvalidSceneError(f"ego.{field_name}", f"{p.tolist()} lies outside the area {area.tolist()}")
        object.__setattr__(self, "boundaries", () if self.boundaries is None else
                           _sequence(self.boundaries, "boundaries", "polylines"))
        ids = [o.id for o in self.objects]
        if len(set(ids)) != len(ids):
            dup = next(i for i in ids if ids.count(i) > 1)
            raise InvalidSceneError("objects", f"id {dup!r} is used twice")
        # The virtual and footprint nodes are placed now, so that a boundary or a box that cannot have them is
        # refused with the scenario (its file named) rather than at its first scene.
        self._virtual  # noqa: B018
        self._footprint_offsets  # noqa: B018
        if not self.objects and not len(self._virtual[0]):
            raise InvalidSceneError("objects", "a scenario needs at least one object or boundary: without nodes "
                                               "there is nothing to triangulate")

    def __getstate__(self) -> dict:
        # What is derived from the objects and boundaries is made again after unpickling, not carried along.
        return {k: v for k, v in self.__dict__.items() if k not in _DERIVED}

    @cached_property
    def _virtual(self) -> tuple[np.ndarray, np.ndarray]:
        if not self.boundaries:
            return np.empty((0, 2)), np.empty((0, 2), dtype=np.intp)
        if not self.radius + self.padding > 0:
            raise InvalidSceneError("ego.radius", f"with padding {self.padding} must be > 0 where there are "
                                                  "boundaries: their nodes are spaced by it")
        try:
            return boundary_nodes(self.boundaries, boundary_spacing(self.radius, self.padding))
        except InvalidSceneError as exc:
            if not exc.field.startswith("lines"):
                raise
            raise InvalidSceneError("boundaries" + exc.field.removeprefix("lines"), exc.message, exc.index) from None

    @cached_property
    def _footprint_offsets(self) -> list:
        """Per box object, node offsets along its outline in its own frame (m)."""
        spacing = boundary_spacing(self.radius, self.padding, FOOTPRINT_NODE_RADIUS)
        out = []
        for o in self.objects:
            if not o.is_box:
                out.append(None)
                continue
            if not 2 * (o.length + o.width) / spacing <= MAX_BOUNDARY_NODES:
                raise InvalidSceneError(f"objects[{o.id!r}]", f"a {o.length} x {o.width} m box needs more than "
                                                              f"{MAX_BOUNDARY_NODES} footprint nodes")
            # The outline's nodes are virtual-node placement on the box's ring, in its own frame.
            out.append(boundary_nodes([o.footprint(np.zeros(2), 0.0)], spacing, closed=True)[0])
        return out

    @cached_property
    def object_shapes(self) -> tuple[np.ndarray, np.ndarray]:
        """Each object's radius (O,) m, and its half length and half width (O, 2) m, NaN for a disc."""
        radii = np.array([o.radius for o in self.objects], dtype=float)
        half = np.array([[o.length / 2, o.width / 2] if o.is_box else [np.nan, np.nan] for o in self.objects],
                        dtype=float).reshape(-1, 2)
        radii.flags.writeable = half.flags.writeable = False
        return radii, half

    @cached_property
    def _tracks(self) -> _Tracks:
        return _Tracks.of(self.objects)

    @cached_property
    def _layout(self) -> _NodeLayout:
        return _NodeLayout.of(self.objects, self._footprint_offsets, self._virtual)

    @cached_property
    def _layouts(self) -> dict:
        """The layouts of the sets of present objects met so far, by the set's mask (at most ``_LAYOUTS``)."""
        return {}

    def _layout_at(self, t: float) -> _NodeLayout:
        present = self._tracks.present(_time(t))
        if present.all():
            return self._layout
        key = np.packbits(present).tobytes()
        lay = self._layouts.get(key)
        if lay is None:
            if len(self._layouts) >= _LAYOUTS:
                self._layouts.clear()
            lay = self._layouts[key] = _NodeLayout.of(self.objects, self._footprint_offsets, self._virtual,
                                                      np.flatnonzero(present))
        return lay

    def object_states(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions (O, 2) m, velocities (O, 2) m/s and yaws (O,) rad of all objects at ``t`` s: for each object
        what :meth:`Track.state` gives, computed for all at once.

        Every object, present at ``t`` or not (:meth:`present`).

        Parameters
        ----------
        t : float, s
            A real number; a numpy float wider than a double is read by each track at its own precision.

        Returns
        -------
        positions : (O, 2) ndarray of float64, m
        velocities : (O, 2) ndarray of float64, m/s
        yaws : (O,) ndarray of float64, rad

        Raises
        ------
        InvalidSceneError
            For a time that is not a finite real number.
        """
        t = _time(t)
        if isinstance(t, np.floating) and np.finfo(type(t)).eps < _DOUBLE_EPS:
            # Wider than a double (long double): numpy would round it to the arrays' float64; each track alone
            # keeps its precision.
            states = [o.state(t) for o in self.objects]
            return (np.array([p for p, _, _ in states], dtype=float).reshape(-1, 2),
                    np.array([v for _, v, _ in states], dtype=float).reshape(-1, 2),
                    np.array([y for _, _, y in states], dtype=float))
        return self._tracks.states(t)

    def present(self, t: float) -> np.ndarray:
        """Which objects (O,) bool are in the scene at ``t`` s (:attr:`Track.present_from` to
        :attr:`Track.present_until`).

        Parameters
        ----------
        t : float, s

        Returns
        -------
        (O,) ndarray of bool
            In the order of :attr:`objects`.

        Raises
        ------
        InvalidSceneError
            For a time that is not a finite real number.
        """
        return self._tracks.present(_time(t))

    def scene_at(self, t: float, ego_position: ArrayLike | None = None) -> SceneView:
        """The scene the planner sees at ``t`` s: the present objects' nodes (discs at their centres, boxes on their
        footprints) with their present velocities, in the objects' order, then the virtual nodes, joined by walls.

        Nodes that would coincide exactly (objects at one spot) are moved apart in x, the k-th of them by k * 1e-6 m
        (more where the coordinates are too large for 1e-6 m to show), so the scene stays valid; nothing is dropped.

        Parameters
        ----------
        t : float, s
        ego_position : (2,) array_like, m, optional
            Where the ego is; default the scenario's start. The ego's speed and radius are the scenario's.

        Returns
        -------
        SceneView
            The scene (its area the scenario's), the ego, ``t`` as a float, and each node's object.

        Raises
        ------
        InvalidSceneError
            For a time that is not a finite real number (a bool, or an array of one element or more, is not one:
            ``True`` was taken as 1 s), or where no object is present and there are no boundaries (a scene needs a
            node); for an ``ego_position`` that is not two finite numbers; for
            positions or velocities that are not finite (a track extrapolated past the floats).
        """
        pos, vel, yaw = self.object_states(t)
        lay = self._layout_at(t)
        P = np.empty((lay.n, 2))
        P[lay.disc_rows] = pos[lay.discs]
        if len(lay.boxes):
            c, s = np.cos(yaw[lay.boxes]), np.sin(yaw[lay.boxes])
            turn = np.stack([c, s, -s, c], axis=1).reshape(-1, 2, 2)  # each box's [[c, s], [-s, c]]
            # Boxes of one node count at once: each slice of the stacked product is the box's own (k, 2) @ (2, 2),
            # the same kernel as one box at a time, to the bit.
            for js, objs, rows, offsets in lay.box_groups:
                P[rows] = pos[objs][:, None, :] + np.matmul(offsets, turn[js])
        P[lay.n_objects:] = self._virtual[0]
        V = np.zeros((lay.n, 2))
        V[:lay.n_objects] = vel[lay.node_object[:lay.n_objects]]  # static objects' velocities are zero
        scene = Scene(_separate(P), V, lay.radii, lay.kind_codes, area=self.area, walls=lay.walls)
        ego = Ego(self.start if ego_position is None else ego_position, self.speed, self.radius)
        return SceneView(scene, ego, float(t), lay.node_object.copy())


@dataclass(frozen=True)
class _Tracks:
    """All objects' tracks in flat arrays, for :meth:`Scenario.object_states`.

    ``t`` (S,), ``xy`` (S, 2) and ``yaw`` (S,) (NaN for objects without yaws) hold every sample, object after
    object; ``first`` (O,) and ``count`` (O,) where each object's samples lie. ``moving`` are the objects that
    move (dynamic, two samples or more), split into ``headed`` (a yaw per sample) and ``unheaded`` (yaw along the
    velocity); ``yaw0`` (O,) is the yaw of an object that does not move (its first, or 0); ``present_from`` and
    ``present_until`` (O,) bound each object's presence.
    """

    t: np.ndarray
    xy: np.ndarray
    yaw: np.ndarray
    first: np.ndarray
    count: np.ndarray
    moving: np.ndarray
    headed: np.ndarray
    unheaded: np.ndarray
    yaw0: np.ndarray
    present_from: np.ndarray
    present_until: np.ndarray

    @classmethod
    def of(cls, objects: tuple) -> _Tracks:
        count = np.array([len(o.t) for o in objects], dtype=np.intp)
        first = np.cumsum(count) - count
        t = np.concatenate([np.empty(0)] + [o.t for o in objects])
        xy = np.concatenate([np.empty((0, 2))] + [o.xy for o in objects])
        yaw = np.concatenate([np.empty(0)] + [o.yaw if o.yaw is not None else np.full(len(o.t), np.nan)
                                              for o in objects])
        moves = np.array([o.kind != "static" and len(o.t) > 1 for o in objects], dtype=bool)
        has_yaw = np.array([o.yaw is not None for o in objects], dtype=bool)
        yaw0 = np.array([float(o.yaw[0]) if o.yaw is not None else 0.0 for o in objects])
        return cls(t, xy, yaw, first, count, np.flatnonzero(moves), np.flatnonzero(moves[moves] & has_yaw[moves]),
                   np.flatnonzero(moves[moves] & ~has_yaw[moves]), yaw0,
                   np.array([o.present_from for o in objects], dtype=float),
                   np.array([o.present_until for o in objects], dtype=float))

    def present(self, t: float) -> np.ndarray:
        """Which objects (O,) are in the scene at ``t`` s, as :meth:`Track.present` decides."""
        lo, hi = self.present_from, self.present_until
        if isinstance(t, np.floating) and np.finfo(type(t)).eps < _DOUBLE_EPS:
            lo, hi = lo.astype(type(t)), hi.astype(type(t))  # numpy would round a wider time to the arrays' double
        return (lo <= t) & (t <= hi)

    def states(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions (O, 2), velocities (O, 2) and yaws (O,) at ``t`` s (a float, or a numpy float no wider than a
        double), each computed as :meth:`Track.state` computes it, operation for operation."""
        pos = self.xy[self.first]
        vel = np.zeros_like(pos)
        yaw = self.yaw0.copy()
        m = self.moving
        if not len(m):
            return pos, vel, yaw
        # The last sample at or before t (the count of samples <= t, less one), kept off each track's last sample.
        seen = np.add.reduceat((self.t <= t).astype(np.intp), self.first)[m]
        i = self.first[m] + np.clip(seen - 1, 0, self.count[m] - 2)
        with np.errstate(over="ignore", invalid="ignore"):  # as Track.state
            span = self.t[i + 1] - self.t[i]
            v = (self.xy[i + 1] - self.xy[i]) / span[:, None]
            pos[m] = self.xy[i] + v * (t - self.t[i])[:, None]
            vel[m] = v
            u = self.unheaded
            if len(u):
                # math.atan2, as Track.state: numpy's arctan2 may round otherwise (SIMD).
                yaw[m[u]] = [math.atan2(vy, vx) if (vx != 0 or vy != 0) else 0.0 for vx, vy in v[u].tolist()]
            h = self.headed
            if len(h):
                j = i[h]
                s = np.clip((t - self.t[j]) / span[h], 0.0, 1.0)
                dyaw = np.angle(np.exp(1j * (self.yaw[j + 1] - self.yaw[j])))
                yaw[m[h]] = self.yaw[j] + s * dyaw
        return pos, vel, yaw


@dataclass(frozen=True)
class _NodeLayout:
    """Where each object's nodes go in :meth:`Scenario.scene_at`'s scene, which changes only with the objects
    present.

    Object nodes come first, object after object (a disc's one node, a box's footprint nodes), then the virtual
    nodes: ``n`` in all, ``n_objects`` of objects. ``discs`` are the disc objects and ``disc_rows`` their nodes;
    ``boxes`` are the box objects, and ``box_groups`` holds those of each node count k, as (their positions in
    ``boxes`` (G,), their object indices (G,), the rows their nodes fill (G, k), their footprint offsets
    (G, k, 2)). ``radii``, ``kind_codes`` (:attr:`topochannel.scene.Scene.kind_codes`), ``walls`` and
    ``node_object`` (index into the objects, -1 for virtual nodes) are the scene's, as built once.
    """

    n: int
    n_objects: int
    discs: np.ndarray
    disc_rows: np.ndarray
    boxes: np.ndarray
    box_groups: tuple
    radii: np.ndarray
    kind_codes: np.ndarray
    walls: np.ndarray
    node_object: np.ndarray

    @classmethod
    def of(cls, objects: tuple, offsets: list, virtual: tuple[np.ndarray, np.ndarray],
           which: np.ndarray | None = None) -> _NodeLayout:
        """The layout of ``objects[which]`` (default all), in the objects' order, then the virtual nodes."""
        vpos, vwalls = virtual
        discs, disc_rows, box_rows, radii, kinds, node_obj, walls = [], [], [], [], [], [], []
        count = 0
        for i in range(len(objects)) if which is None else which.tolist():
            o = objects[i]
            kind = DYNAMIC if o.kind == "dynamic" else STATIC
            if o.is_box:
                k = len(offsets[i])
                box_rows.append((i, count, count + k))
                radii.append(np.full(k, FOOTPRINT_NODE_RADIUS))
                walls.append(count + np.column_stack([np.arange(k), (np.arange(k) + 1) % k]))
            else:
                k = 1
                discs.append(i)
                disc_rows.append(count)
                radii.append(np.array([o.radius]))
            kinds += [kind] * k
            node_obj.append(np.full(k, i))
            count += k
        radii.append(np.zeros(len(vpos)))
        kinds += [VIRTUAL] * len(vpos)
        node_obj.append(np.full(len(vpos), -1))
        walls.append(vwalls + count)
        groups = []
        for k in sorted({hi - lo for _, lo, hi in box_rows}):
            js = [j for j, (_, lo, hi) in enumerate(box_rows) if hi - lo == k]
            groups.append((np.array(js, dtype=np.intp), np.array([box_rows[j][0] for j in js], dtype=np.intp),
                           np.array([np.arange(box_rows[j][1], box_rows[j][2]) for j in js], dtype=np.intp),
                           np.ascontiguousarray([offsets[box_rows[j][0]] for j in js], dtype=float)))
        return cls(count + len(vpos), count, np.array(discs, dtype=np.intp), np.array(disc_rows, dtype=np.intp),
                   np.array([b[0] for b in box_rows], dtype=np.intp), tuple(groups), np.concatenate(radii),
                   np.array(kinds, dtype=np.int8), np.vstack(walls).astype(np.intp),
                   np.concatenate(node_obj).astype(np.intp))


def _sequence(value, field: str, what: str) -> tuple:
    """``value``, a sequence (or an iterable, read once), as a tuple; InvalidSceneError naming ``field`` for one
    ``Track``, text, a dict, None or what cannot be iterated (was Python's TypeError from ``tuple``)."""
    if value is None or isinstance(value, (str, bytes, dict, Track)):
        got = "one Track (put it in a list)" if isinstance(value, Track) else type(value).__name__
        raise InvalidSceneError(field, f"must be a sequence of {what}, got {got}")
    try:
        return tuple(value)
    except TypeError:
        raise InvalidSceneError(field, f"must be a sequence of {what}, got {type(value).__name__}") from None


def _time(t) -> float:
    """``t`` as a time: numpy floats as they are (a long double keeps its precision), a 0-d array as its value,
    other reals as a float; InvalidSceneError unless finite, and for a bool or an array of one element or more
    (was: True taken as 1 s, ``np.array([0.])`` read with numpy's deprecation warning)."""
    if type(t) is float:  # the closed loop's own times: the finiteness test alone
        if math.isfinite(t):
            return t
        raise InvalidSceneError("time", f"must be finite, got {t}")
    if isinstance(t, np.ndarray) and t.shape == ():
        t = t[()]
    if not isinstance(t, np.floating):
        try:
            if isinstance(t, (str, bytes, bool, np.bool_, np.ndarray)):
                raise TypeError
            t = float(t)
        except (TypeError, ValueError, OverflowError):
            got = (f"an array of shape {t.shape}" if isinstance(t, np.ndarray) else
                   f"{t!r}, a bool" if isinstance(t, (bool, np.bool_)) else repr(t))
            raise InvalidSceneError("time", f"must be a real number, got {got}") from None
    if not np.isfinite(t):
        raise InvalidSceneError("time", f"must be finite, got {t}")
    return t


def _separate(p: np.ndarray) -> np.ndarray:
    """Move exactly coincident points apart in x, deterministically: the k-th point of a group at one spot (in
    input order) by k steps of 1e-6 m, or of two float steps where the coordinate is too large for 1e-6 m to show.

    A moved point that lands on another one is moved on in the next of at most 8 rounds."""
    if len(p) < 2:
        return p
    p = p.copy()
    for _ in range(8):
        order = np.lexsort((np.arange(len(p)), p[:, 1], p[:, 0]))
        q = p[order]
        new = np.r_[True, np.any(q[1:] != q[:-1], axis=1)]
        if new.all():
            break
        rank = np.arange(len(p)) - np.flatnonzero(new)[np.cumsum(new) - 1]
        step = np.maximum(1e-6, 2.0 * np.spacing(np.abs(q[:, 0])))
        p[order, 0] = q[:, 0] + rank * step
    return p
