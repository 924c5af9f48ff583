"""Closed-loop simulation: replan every step from the true present, drive one step, record everything.

Each cycle k at ``t_k = k * dt`` (``dt`` from the scenario, 0.1 s for the paper's 10 Hz):

1. the planner sees the scenario's true present positions and velocities, ``scenario.scene_at(t_k, ego)``;
2. if the plan is ok (:attr:`topochannel.Plan.ok`), the ego moves ``speed * dt`` along ``plan.path`` (less if the
   path is shorter); otherwise it stands still for this cycle;
3. at ``t_{k+1}`` the gap between the ego's disc and every object's footprint (its disc, or its box polygon;
   virtual boundary nodes do not count) is measured; a negative gap is a collision, recorded, and the run goes on;
4. the run ends ``reached`` when the ego is within ``goal_tolerance`` of the goal (to ``GOAL_SLACK``), or
   ``timeout`` after ``floor(time_limit / dt)`` cycles, the last of which ends within the time limit.

Collisions are checked at the step times only (the ego moves 0.2 m per step at 2 m/s and 10 Hz).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from enum import Enum

import numpy as np

from ..channel import PlanStatus, polyline_point
from ..config import METHODS, PlannerConfig, configuration, is_finite_number
from ..errors import InvalidConfigError, InvalidSceneError, TopochannelError, check_option
from ..geometry import _polyline_length
from ..planner import Plan, plan
from ..scenario import MAX_STEPS, Scenario
from ..scene import as_point, as_positive, read_floats

GOAL_SLACK = 1e-6
"""m: a goal tolerance is met to within this, for the ego's position is a sum of steps, rounded at each (28 m in
0.2 m steps leave 0.40000000000006963 m of a 0.4 m tolerance after the 138 steps that leave 0.4 m exactly)."""

__all__ = ["SimConfig", "RunLog", "RunStatus", "CycleStatus", "simulate", "footprint_gaps"]


class RecordError(TopochannelError, ValueError):
    """A run record (:meth:`RunLog.from_record`) that no run makes."""


class RunStatus(str, Enum):
    """How a closed-loop run ended."""

    REACHED = "reached"
    """The ego came within ``goal_tolerance`` of the goal within the time limit."""
    TIMEOUT = "timeout"
    """The time limit passed first."""


class CycleStatus(str, Enum):
    """Cycle outcomes that are not a plan status (a plan's own status, e.g. ``success``, is used otherwise)."""

    ERROR = "error"
    """The planner raised one of the library's errors for this cycle's scene; the ego stood still."""


_CYCLE_STATUSES = {v.value for v in PlanStatus} | {v.value for v in CycleStatus}


@configuration
@dataclass(frozen=True)
class SimConfig:
    """Parameters of the closed loop.

    Raises
    ------
    InvalidConfigError
        Naming the field: one the class does not have, or a value outside its range.
    """

    goal_tolerance: float = 0.5
    """The run is complete when the ego's centre is within this distance of the goal (to ``GOAL_SLACK``), m."""
    max_cycles: int | None = None
    """Cycles to run at most, 1 to :data:`~topochannel.scenario.MAX_STEPS`, in place of the time limit's; default
    ``floor(time_limit / dt)`` of the scenario, the cycles that end within its time limit."""
    warm_start: bool = True
    """Each cycle's plan is given to the next (``plan(..., previous=...)``), whose present mesh is then carried on
    by flips instead of triangulated anew where the nodes allow (:attr:`Plan.carried`). The plans are the same
    either way (a carried mesh is the one a new triangulation gives), so this decides the time only: False
    triangulates every cycle anew, as a planner without a loop does."""

    def __post_init__(self) -> None:
        if not (is_finite_number(self.goal_tolerance) and self.goal_tolerance >= 0):
            raise InvalidConfigError(f"goal_tolerance={self.goal_tolerance!r} must be a finite number >= 0")
        m = self.max_cycles
        if m is not None and not (is_finite_number(m) and int(m) == m and 1 <= m <= MAX_STEPS):
            raise InvalidConfigError(f"max_cycles={m!r} must be a whole number from 1 to {MAX_STEPS} (a scenario's "
                                     "most steps)")
        if not isinstance(self.warm_start, bool):
            raise InvalidConfigError(f"warm_start={self.warm_start!r} must be True or False")


@dataclass
class RunLog:
    """Everything one closed-loop run did.

    Attributes
    ----------
    scenario, method : str
    status : str
        A :class:`RunStatus` value.
    time_to_complete : float, s
        Time at which the goal was reached; NaN unless ``status == "reached"``.
    dt : float, s
    times : (K + 1,) ndarray, s
        ``t_0 = 0`` and the time after each of the K cycles.
    ego : (K + 1, 2) ndarray, m
        Ego position at each of ``times``.
    cycle_status : list of str, (K,)
        The plan status of each cycle (``success``, ``no_channel``, ...) or ``error``.
    cycle_ok : (K,) bool ndarray
        Whether the cycle's plan gave a path the ego drove.
    latency : (K,) ndarray, s
        Wall time of each cycle's ``plan()`` call.
    segments : (K,) int ndarray
        Channel segments of each cycle's plan (0 on failure).
    plan_length : (K,) ndarray, m
        Length of each cycle's planned path (NaN on failure).
    gap : (K + 1,) ndarray, m
        Smallest distance between the ego's disc and any object's footprint at each of ``times`` (inf without
        objects); negative while they overlap.
    collided : list of str
        Ids of the objects the ego overlapped at some step, in order of first contact.
    errors : list of str
        Messages of the cycles with status ``error``.
    """

    scenario: str
    method: str
    status: str
    time_to_complete: float
    dt: float
    times: np.ndarray
    ego: np.ndarray
    cycle_status: list
    cycle_ok: np.ndarray
    latency: np.ndarray
    segments: np.ndarray
    plan_length: np.ndarray
    gap: np.ndarray
    collided: list = field(default_factory=list)
    errors: list = field(default_factory=list)

    @property
    def completed(self) -> bool:
        """Whether the ego reached the goal within the time limit."""
        return self.status == RunStatus.REACHED.value

    @property
    def collision(self) -> bool:
        """Whether the ego overlapped an object at any step."""
        return bool(len(self.collided))

    @property
    def min_gap(self) -> float:
        """Smallest gap over the run, m (inf where no object was ever present)."""
        return float(np.min(self.gap)) if len(self.gap) else math.inf

    @property
    def driven_length(self) -> float:
        """Distance the ego drove, m."""
        return _polyline_length(self.ego)

    def to_record(self) -> dict:
        """A JSON-ready dictionary (floats kept exact; inf and NaN as strings in ``time_to_complete``, ``gap``,
        ``plan_length`` and ``latency``, so that the record is strict JSON).

        Returns
        -------
        dict
            The fields by name, arrays as lists, in their units (s, m).
        """
        d = asdict(self)
        for k, v in d.items():
            if isinstance(v, np.ndarray):
                d[k] = v.tolist()
        d["time_to_complete"] = _float_out(self.time_to_complete)
        d["gap"] = [_float_out(g) for g in self.gap.tolist()]
        d["plan_length"] = [_float_out(g) for g in self.plan_length.tolist()]
        d["latency"] = [_float_out(g) for g in self.latency.tolist()]
        return d

    @classmethod
    def from_record(cls, d: dict) -> RunLog:
        """The inverse of :meth:`to_record`.

        Parameters
        ----------
        d : dict
            A record as :meth:`to_record` gives it, or as JSON reads it back.

        Returns
        -------
        RunLog

        Raises
        ------
        RecordError
            For a record that no run makes: not a dict, a field missing, a value that does not read as its
            field's type (numbers, not text; an (N, 2) array of finite positions; finite times; a scenario's name
            as a str), an unknown method, status or cycle status, a time step that is not > 0, or arrays of
            lengths that do not go together (a sample per cycle and one more for the start: times, ego, gap).
        """
        if not isinstance(d, dict):
            raise RecordError(f"a run record must be a dict, got {type(d).__name__}")
        try:
            log = cls._read(d)
        except KeyError as exc:
            raise RecordError(f"a run record needs the field {exc.args[0]!r}") from None
        except (TypeError, ValueError, OverflowError) as exc:
            raise RecordError(f"a run record's fields do not read as their types ({exc})") from None
        flat = [k for k in ("times", "cycle_ok", "latency", "segments", "plan_length", "gap")
                if getattr(log, k).ndim != 1]
        if flat:
            raise RecordError(f"a run record's {', '.join(flat)} must be lists of numbers")
        if log.method not in METHODS or log.status not in [v.value for v in RunStatus]:
            raise RecordError(f"method {log.method!r} and status {log.status!r} must be among {METHODS} and "
                              f"{[v.value for v in RunStatus]}")
        unknown = sorted({str(c) for c in log.cycle_status} - _CYCLE_STATUSES)
        if unknown:
            raise RecordError(f"cycle status {unknown[0]!r} is none a plan has; valid: {sorted(_CYCLE_STATUSES)}")
        if not log.dt > 0:
            raise RecordError(f"dt={log.dt} must be > 0 s")
        if not isinstance(log.scenario, str):
            raise RecordError(f"scenario must be a name (a str), got {type(log.scenario).__name__}")
        if not (np.isfinite(log.times).all() and np.isfinite(log.ego).all()):
            raise RecordError("a run record's times and ego positions must be finite numbers")
        cycles = len(log.cycle_status)
        lengths = {"times": len(log.times), "ego": len(log.ego), "gap": len(log.gap),
                   "cycle_ok": len(log.cycle_ok) + 1, "latency": len(log.latency) + 1,
                   "segments": len(log.segments) + 1, "plan_length": len(log.plan_length) + 1}
        wrong = [k for k, n in lengths.items() if n != cycles + 1]
        if wrong:
            raise RecordError(f"{cycles} cycles, but {', '.join(wrong)} of another length")
        return log

    @classmethod
    def _read(cls, d: dict) -> RunLog:
        return cls(
            scenario=d["scenario"], method=d["method"], status=d["status"],
            time_to_complete=float(d["time_to_complete"]), dt=float(d["dt"]),
            times=read_floats(d["times"], lambda what: RecordError(f"times {what}")),
            ego=read_floats(d["ego"], lambda what: RecordError(f"ego {what}")).reshape(-1, 2),
            cycle_status=list(d["cycle_status"]), cycle_ok=np.asarray(d["cycle_ok"], dtype=bool),
            latency=np.asarray([float(v) for v in d["latency"]], dtype=float),
            segments=np.asarray(d["segments"], dtype=np.int64),
            plan_length=np.asarray([float(v) for v in d["plan_length"]], dtype=float),
            gap=np.asarray([float(v) for v in d["gap"]], dtype=float),
            collided=list(d["collided"]), errors=list(d["errors"]),
        )


def _float_out(v: float):
    return v if math.isfinite(v) else str(v)


def footprint_gaps(scenario: Scenario, t: float, point: np.ndarray, radius: float) -> np.ndarray:
    """Distance (O,) m from a disc at ``point`` of ``radius`` to each object's footprint at ``t`` s.

    A disc object's footprint is its disc; a box's is its rectangle (length along its yaw, width across); the value
    is the signed distance from the footprint to the disc's centre minus ``radius``, so negative values mean
    overlap; inf for an object not present at ``t`` (:meth:`Scenario.present`). Virtual nodes are not objects.

    Parameters
    ----------
    scenario : Scenario
    t : float, s
    point : (2,) array_like, m
        The disc's centre.
    radius : float, m

    Returns
    -------
    (O,) ndarray, m
        One gap per object of ``scenario.objects``, in their order; empty for a scenario without objects.

    Raises
    ------
    InvalidSceneError
        For a point that is not two finite numbers or a radius that is not a finite number >= 0, naming it; for a
        time that is not a finite real number, where the scenario has objects (:meth:`Scenario.object_states`); for
        a ``scenario`` that is not a :class:`~topochannel.scenario.Scenario` (was Python's AttributeError).
    """
    if not isinstance(scenario, Scenario):
        raise InvalidSceneError("scenario", f"must be a Scenario, got {type(scenario).__name__}")
    return _footprint_gaps(scenario, t, as_point(point, "point"), as_positive(radius, "radius", strict=False))


def _footprint_gaps(scenario: Scenario, t: float, point: np.ndarray, radius: float) -> np.ndarray:
    """:func:`footprint_gaps` of a checked point (float64 (2,)) and radius: the loop's own ego, every cycle."""
    if not scenario.objects:
        return np.empty(0)
    pos, _, yaw = scenario.object_states(t)
    d = point - pos
    radii, half = scenario.object_shapes
    box = ~np.isnan(half[:, 0])
    gap = np.hypot(d[:, 0], d[:, 1]) - radii - radius
    if box.any():
        c, s = np.cos(yaw[box]), np.sin(yaw[box])
        local = np.abs(np.column_stack([c * d[box, 0] + s * d[box, 1], -s * d[box, 0] + c * d[box, 1]]))
        q = local - half[box]
        outside = np.hypot(*np.maximum(q, 0.0).T)
        inside = np.minimum(q.max(axis=1), 0.0)
        gap[box] = outside + inside - radius
    gap[~scenario.present(t)] = math.inf
    return gap


def loop_configs(config: PlannerConfig | None, sim: SimConfig | None) -> tuple[PlannerConfig, SimConfig]:
    """The planner's and the loop's configurations, their defaults for None, checked for their types.

    Parameters
    ----------
    config : PlannerConfig or None
    sim : SimConfig or None

    Returns
    -------
    (PlannerConfig, SimConfig)

    Raises
    ------
    InvalidConfigError
        For either of another type (a dict of fields, say), naming it.
    """
    cfg = PlannerConfig() if config is None else config
    sim = SimConfig() if sim is None else sim
    if not isinstance(cfg, PlannerConfig):
        raise InvalidConfigError(f"config must be a PlannerConfig, got {type(cfg).__name__}")
    if not isinstance(sim, SimConfig):
        raise InvalidConfigError(f"sim must be a SimConfig, got {type(sim).__name__}")
    return cfg, sim


def simulate(scenario: Scenario, method: str = "channel-sequence", config: PlannerConfig | None = None,
             sim: SimConfig | None = None, observer: Callable[[int, float, np.ndarray, Plan | None], None] | None = None
             ) -> RunLog:
    """Run one method in closed loop on a scenario.

    Parameters
    ----------
    scenario : Scenario
    method : {"channel-sequence", "timed-astar", "astar"}
    config : PlannerConfig, optional
    sim : SimConfig, optional
    observer : callable(cycle, t, ego_position, plan), optional
        Called after every cycle's planning, before the ego moves, with the cycle's index, its time ``t`` in s, the
        ego's position (2,) in m and the plan (None where the planner raised): for pictures and diagnostics that
        need more than the log keeps.

    Returns
    -------
    RunLog
        Planning failures and collisions are recorded in it, never raised.

    Raises
    ------
    InvalidConfigError
        Before the first cycle: a scenario that is not a Scenario, a method that is not one of
        :data:`topochannel.config.METHODS`, configurations of the wrong types, or an observer that is not
        callable. A library error that a cycle's planner raises later is recorded in the log (status ``error``),
        not raised.
    """
    if not isinstance(scenario, Scenario):
        raise InvalidConfigError(f"scenario must be a Scenario, got {type(scenario).__name__}")
    # Checked here, not in each cycle's plan: a bad one there would be every cycle's error, and the run a timeout.
    check_option("method", method, METHODS)
    cfg, sim = loop_configs(config, sim)
    if observer is not None and not callable(observer):
        raise InvalidConfigError(f"observer must be callable, got {type(observer).__name__}")
    dt = float(scenario.dt)
    n_cycles = int(math.floor(scenario.time_limit / dt + 1e-9)) if sim.max_cycles is None else int(sim.max_cycles)
    step = scenario.speed * dt
    ego = scenario.start.astype(float).copy()
    goal = scenario.goal
    ids = [o.id for o in scenario.objects]
    times, traj, gaps = [0.0], [ego.copy()], []
    statuses, oks, lat, segs, lengths, collided, errors = [], [], [], [], [], [], []

    def check(t: float, p: np.ndarray) -> None:
        g = _footprint_gaps(scenario, t, p, scenario.radius)
        gaps.append(float(g.min()) if len(g) else math.inf)
        for j in np.flatnonzero(g < 0):
            if ids[j] not in collided:
                collided.append(ids[j])

    def at_goal(p: np.ndarray) -> bool:
        return bool(np.hypot(*(p - goal)) <= sim.goal_tolerance + GOAL_SLACK)

    check(0.0, ego)
    status, t_done = RunStatus.TIMEOUT, math.nan
    if at_goal(ego):
        status, t_done, n_cycles = RunStatus.REACHED, 0.0, 0
    last, last_nodes = None, None  # the previous cycle's plan, for a warm start, and its nodes' objects
    for k in range(n_cycles):
        t = k * dt
        try:
            view = scenario.scene_at(t, ego)
            # A plan carries on from the last one only over the same objects (they come and go where
            # Track.present_from / present_until bound them).
            same = last is not None and np.array_equal(view.node_object, last_nodes)
            p = plan(view.scene, view.ego, goal, method=method, config=cfg, previous=last if same else None)
        except TopochannelError as exc:  # a scene the planner refuses: the ego stands still, the run goes on
            p = None
            statuses.append(CycleStatus.ERROR.value)
            errors.append(f"t={t:.3f} s: {exc}")
            oks.append(False), lat.append(math.nan), segs.append(0), lengths.append(math.nan)
        else:
            statuses.append(p.status.value)
            oks.append(bool(p.ok))
            lat.append(float(p.timings.get("total", math.nan)))
            segs.append(len(p.segments) if p.ok else 0)
            lengths.append(_polyline_length(p.path) if p.ok else math.nan)
        if observer is not None:
            observer(k, t, ego.copy(), p)
        if sim.warm_start:
            last, last_nodes = p, (view.node_object if p is not None else None)
        if p is not None and p.ok:
            ego = polyline_point(p.path, step)[0]
        t_next = round((k + 1) * dt, 9)
        times.append(t_next)
        traj.append(ego.copy())
        check((k + 1) * dt, ego)  # at the next cycle's own time, so that both see the same objects present
        if at_goal(ego):
            status, t_done = RunStatus.REACHED, t_next
            break
    return RunLog(scenario.name, method, status.value, t_done, dt, np.array(times), np.array(traj),
                  statuses, np.array(oks, dtype=bool), np.array(lat, dtype=float), np.array(segs, dtype=np.int64),
                  np.array(lengths, dtype=float), np.array(gaps, dtype=float), collided, errors)
