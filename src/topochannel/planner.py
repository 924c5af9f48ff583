"""``plan()``: the three planners behind one call, and the :class:`Plan` they return."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from .channel import PlanStatus, Segment, SequenceResult, channel_sequence, polyline_point, single_channel
from .config import METHODS, PlannerConfig, is_whole_number
from .corridor import Corridor, _segment_corridor, _segment_portals, check_time, segment_portals
from .errors import InvalidConfigError, InvalidSceneError, PlanningError, QueryError, check_option
from .funnel import _pulled, _shrunk_ends, _sleeve_ends
from .geometry import _polyline_length
from .mesh import Mesh, corner_nodes
from .scene import Ego, Scene
from .search import DistanceStrategy, TimedStrategy
from .transmission import Transmission, transmit_mesh

__all__ = ["Plan", "plan", "plan_points", "segment_portals"]


@dataclass
class Plan:
    """What a planner returns.

    Attributes
    ----------
    method : str
    status : PlanStatus
        ``success``, a partial result (``max_segments``, ``horizon``, ...) or a failure (``no_channel``, ...).
    reason : str
        Human-readable detail of the status.
    segments : list of Segment
        Channel segments in time order; one for the baselines.
    path : (P, 2) ndarray or None, m
        The funnel path start → subgoals → goal (or to the last usable subgoal); None on failure.
    timings : dict of str to float, s
        Time spent per stage: ``triangulation`` (the present mesh, by the backend), ``transmission``, ``search``
        (the wall tests of each mesh included), ``events``, ``prediction`` (the predicted meshes: kinetic updates or
        new triangulations), ``anchors`` (whether an anchor triangle exists at a time: empty-circle tests),
        ``funnel``, ``total``; a stage with no work is absent.
    points : (M, 2) ndarray, m
        Present positions of all nodes, the scene's first and helper nodes after them.
    velocities : (M, 2) ndarray, m/s
        Velocities the planner predicted with (after motion transmission for ``channel-sequence``).
    transmission : Transmission or None
    n_scene_nodes : int
    expansions : int
        Search expansions over all segments.
    mesh : Mesh or None
        The present mesh (of ``points``), which the next cycle's plan can carry on (``plan(..., previous=...)``).
    carried : bool
        Whether the present mesh was carried from the previous plan's rather than triangulated anew.
    predicted : tuple of (float, Mesh)
        Every predicted mesh the plan made (its segments' and those it made to check anchors or that a search
        could not use), with its time in s, in the order made: a next cycle's plan given this one carries them
        (``plan(..., previous=...)``).
    segment_paths : tuple of (P_j, 2) ndarray, m
        Each segment's piece of :attr:`path`, from its start to its subgoal (read-only), as a local planner
        following segment ``j`` within :meth:`corridor` takes it; for a ``funnel_partial`` plan, those of the
        segments before the one whose funnel failed; empty where there is no path.
    """

    method: str
    status: PlanStatus
    reason: str
    segments: list[Segment]
    path: np.ndarray | None
    timings: dict
    points: np.ndarray = field(repr=False)
    velocities: np.ndarray = field(repr=False)
    transmission: Transmission | None = field(default=None, repr=False)
    n_scene_nodes: int = 0
    expansions: int = 0
    mesh: Mesh | None = field(default=None, repr=False)
    carried: bool = False
    predicted: tuple = field(default=(), repr=False)
    segment_paths: tuple = field(default=(), repr=False)

    def __post_init__(self):
        # Its corridors read these arrays: an edit in place would move every corridor made after it.
        for a in (self.points, self.velocities, self.path):
            if a is not None:
                a.flags.writeable = False

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self.__post_init__()  # a pickle or a deep copy brings the arrays back writeable

    @property
    def ok(self) -> bool:
        """Whether the plan has a path the ego can drive now."""
        return self.status.ok

    def raise_for_status(self) -> Plan:
        """Return the plan if it is usable (:attr:`ok`).

        Returns
        -------
        Plan
            This plan itself, so that ``plan(...).raise_for_status()`` chains.

        Raises
        ------
        PlanningError
            With the plan's status and reason, where it has no path to drive now.
        """
        if not self.ok:
            raise PlanningError(self.status.value, self.reason)
        return self

    def positions_at(self, t: float) -> np.ndarray:
        """Node positions (M, 2) in m predicted for ``t`` s after the present.

        Parameters
        ----------
        t : float, s after the present
            Any finite time, also outside the segments' windows (and negative): ``points + velocities * t``.

        Returns
        -------
        (M, 2) ndarray of float64, m
            The scene's nodes, then the helper nodes; entries may be infinite for a time so far off.

        Raises
        ------
        QueryError
            If ``t`` is not a finite number.
        """
        return self.points + self.velocities * check_time(t)

    def segment_at(self, t: float) -> int:
        """The index of the segment in force at ``t`` s after the present: the last whose window starts at or before
        ``t`` (at a cut, where one segment ends and the next begins, the next).

        Parameters
        ----------
        t : float, s after the present

        Returns
        -------
        int
            Index into :attr:`segments`.

        Raises
        ------
        QueryError
            If ``t`` is not a finite number in ``[0, segments[-1].t_end]``, or the plan has no segment. (An ego
            too slow to arrive, such as 1e-320 m/s, has windows that end at inf.)
        """
        if not self.segments:
            raise QueryError(f"the plan has no segment ({self.status.value}) in force at t={t!r}")
        t = check_time(t)
        end = self.segments[-1].t_end
        if not self.segments[0].t_start <= t <= end:
            raise QueryError(f"t={t!r} must be a time in the plan's segments' windows [0, {end!r}] s")
        starts = np.array([s.t_start for s in self.segments])
        return int(np.searchsorted(starts, t, side="right")) - 1

    def reference_at(self, t: float | ArrayLike) -> np.ndarray:
        """Where the ego is to be at ``t`` s after the present, for a local planner that tracks the path in time.

        Segment ``j`` holds from ``t_start`` to ``t_end``, the times the method estimates the ego along the channel's
        dual-node polyline (method.md items 6-7); its piece of the funnel path (:attr:`segment_paths`), shorter, is
        spread over that window at a constant speed, so the reference is at the segment's start at ``t_start`` and at
        its subgoal at ``t_end``, and lies in the corridor in force then (:meth:`segment_at`) but where the nodes'
        motion over the window moved the corridor off the piece, string-pulled at the segment's ``mesh_time``.
        Driving :attr:`path` at the ego's own speed instead runs ahead of the windows: past a segment's subgoal
        before its ``t_end``, outside every corridor then.

        Parameters
        ----------
        t : float or (T,) array_like, s after the present
            Times in the windows of the segments with a piece of path: ``[0, segments[-1].t_end]``, or for a
            ``funnel_partial`` plan up to the end of the last segment before the narrow portal.

        Returns
        -------
        (2,) or (T, 2) ndarray, m

        Raises
        ------
        QueryError
            For a time that is not a finite number or lies outside those windows, or a plan without a path.
        """
        try:
            times = np.asarray(t)
        except ValueError:  # ragged
            raise QueryError(f"t={t!r:.60} must be a time or an array of times, s") from None
        flat = times.reshape(-1)
        if not self.segment_paths:
            raise QueryError(f"the plan has no path ({self.status.value}) to give a reference on")
        out = np.empty((len(flat), 2))
        last = len(self.segment_paths) - 1
        for i, ti in enumerate(flat):
            j = self.segment_at(ti)
            ti = float(ti)
            if j > last and ti == self.segments[last].t_end:
                j = last  # the subgoal before the narrow portal, at its time
            if j > last:
                raise QueryError(f"t={ti!r} falls in segment {j}, past the path's end at segment {last}'s t_end="
                                 f"{self.segments[last].t_end!r} s ({self.status.value})")
            seg, piece = self.segments[j], self.segment_paths[j]
            span = seg.t_end - seg.t_start
            share = 1.0 if not span > 0 else min(max((ti - seg.t_start) / span, 0.0), 1.0)
            out[i] = piece[-1] if share == 1.0 else polyline_point(piece, share * _polyline_length(piece))[0]
        return out.reshape(times.shape + (2,))

    def corridor(self, segment: int, t: float | None = None) -> Corridor:
        """The free space of one channel segment at time ``t``, for a local planner: its triangles with their
        nodes where the plan predicted them (:meth:`positions_at`), as half-planes, portals or shapely geometry.

        Parameters
        ----------
        segment : int
            Index into :attr:`segments`.
        t : float, optional, s after the present
            In the segment's window ``[t_start, t_end]``; default its ``mesh_time``, the time of the mesh it was
            found in, where its triangles are that mesh's (the window's end where the horizon cut it shorter).

        Returns
        -------
        Corridor

        Raises
        ------
        QueryError
            For a segment the plan does not have, a time outside its window, or nodes of its triangles predicted
            past the floats at that time.
        """
        n = len(self.segments)
        if not is_whole_number(segment) or not 0 <= segment < n:
            raise QueryError(f"segment={segment!r} must be an index from 0 to {n - 1} (the plan has {n} "
                                     f"segment(s))" if n else f"segment={segment!r}: the plan has no segment "
                                                             f"({self.status.value})")
        return _segment_corridor(self.segments[segment], int(segment), self.points, self.velocities,
                                 self.mesh.radii, t)

    def summary(self) -> dict:
        """A JSON-ready digest: status, segments with time windows and subgoals, path, timings.

        Returns
        -------
        dict
            ``method``, ``status`` (its value), ``reason``; ``segments``, a list of ``t_start`` and ``t_end`` (s,
            rounded to 1e-6), ``triangles`` (count) and ``subgoal`` (m, rounded to 1e-4); ``path`` (a list of
            points, m, rounded to 1e-4, or None) and ``path_length_m`` (m, or None); ``expansions``; and
            ``timings_ms``, each stage's time in ms (rounded to 1e-3).
        """
        return {
            "method": self.method,
            "status": self.status.value,
            "reason": self.reason,
            "segments": [
                {
                    "t_start": round(s.t_start, 6),
                    "t_end": round(s.t_end, 6),
                    "triangles": len(s.triangles),
                    "subgoal": [round(float(v), 4) for v in s.subgoal],
                }
                for s in self.segments
            ],
            "path": None if self.path is None else np.round(self.path, 4).tolist(),
            "path_length_m": None if self.path is None else round(_polyline_length(self.path), 4),
            "expansions": self.expansions,
            "timings_ms": {k: round(v * 1e3, 3) for k, v in self.timings.items()},
        }


_DEFAULT_CONFIG = PlannerConfig()  # frozen: shared by every plan that passes no config


def plan_points(scene: Scene, config: PlannerConfig) -> np.ndarray:
    """The points a plan triangulates, (N + 4, 2) in m: the scene's nodes, then the four helper corner nodes
    (:func:`topochannel.mesh.corner_nodes`) around the working area and every node.

    Parameters
    ----------
    scene : Scene
    config : PlannerConfig
        Its ``corner_margin`` (m) sets the corners' least distance outside the box.

    Returns
    -------
    (N + 4, 2) ndarray of float64, m
    """
    # The corners enclose the nodes too: nodes outside the area (a boundary running past it) must not form long
    # collinear rows on the convex hull, which Qhull drops.
    # Column by column: numpy reduces an (N, 2) array along its long axis some 30 times slower (1 ms at 20 000
    # nodes for the two).
    x, y = scene.positions[:, 0], scene.positions[:, 1]
    lo = np.minimum(scene.area[:2], [x.min(), y.min()])
    hi = np.maximum(scene.area[2:], [x.max(), y.max()])
    return np.vstack([scene.positions, corner_nodes(np.concatenate([lo, hi]), config.corner_margin)])


def plan(scene: Scene, ego: Ego, goal: ArrayLike, method: str = "channel-sequence", config: PlannerConfig | None = None,
         previous: Plan | None = None) -> Plan:
    """Plan from the ego's position to ``goal`` through the scene.

    Parameters
    ----------
    scene : Scene
    ego : Ego
    goal : (2,) array_like, m
    method : {"channel-sequence", "timed-astar", "astar"}
        ``channel-sequence``: the paper's method (motion transmission, Timed A* per segment, event prediction,
        segment cuts on predicted meshes). ``timed-astar``: one channel, portals checked at the ego's arrival under
        the nodes' own velocities. ``astar``: one channel, portals checked at the present.
    config : PlannerConfig, optional
    previous : Plan, optional
        The last cycle's plan, for a planner in a loop. Where the scene has the same nodes (count and walls; they
        may have moved), its present mesh is carried to the new positions by flips
        (:meth:`Mesh.carried_to`), much cheaper than a new triangulation for the small motions of a loop's period;
        else, and where the flips do not apply, the mesh is triangulated anew (see :attr:`Plan.carried`). So too a
        channel-sequence plan's predicted mesh whose kinetic update gives up (a long window): it is carried from the
        previous plan's predicted mesh nearest in time, where one is within :data:`topochannel.channel.WARM_GAP`.
        A carried mesh is the one a new triangulation gives (exactly Delaunay, co-circular ties broken by one rule),
        so the plan is the one made without ``previous``. Give it only where each row is the same object as in the
        last cycle (objects that come and go change the rows): the plan is still right otherwise, but a node that
        jumps to another object's place makes the carry cost more than a new triangulation.

    Returns
    -------
    Plan
        Failures are reported in :attr:`Plan.status`, not raised; see :meth:`Plan.raise_for_status`.

    Raises
    ------
    InvalidSceneError
        When the ego or the goal is invalid or outside the working area, or the scene has more than
        ``config.max_nodes`` nodes.
    InvalidConfigError
        For an unknown method; a config, scene, ego or ``previous`` of the wrong type; or a scene whose motion model
        has no linear velocities.
    MeshError
        Where a mesh cannot be made: two nodes on one spot at a predicted time (in a whole mesh, or in a partial
        one among its nodes), positions past the floats, or the ``"triangle"`` backend without its package.
    """
    t_total = time.perf_counter()
    check_option("method", method, METHODS)
    cfg = _DEFAULT_CONFIG if config is None else config
    if not isinstance(cfg, PlannerConfig):
        raise InvalidConfigError(f"config must be a PlannerConfig, got {type(cfg).__name__}")
    if not isinstance(scene, Scene):
        raise InvalidConfigError(f"scene must be a Scene, got {type(scene).__name__}")
    if not isinstance(ego, Ego):
        raise InvalidConfigError(f"ego must be an Ego, got {type(ego).__name__}")
    if scene.n > cfg.max_nodes:
        raise InvalidSceneError("positions", f"the scene has {scene.n} nodes, more than PlannerConfig.max_nodes = "
                                             f"{cfg.max_nodes}")
    start = scene.check_point(ego.position, "ego.position")
    goal = scene.check_point(goal, "goal")
    timings: dict = {}

    t0 = time.perf_counter()
    n = scene.n
    points = plan_points(scene, cfg)
    radii = np.concatenate([scene.radii, np.zeros(4)])
    lin = scene.linear_velocities
    if lin is None:
        raise InvalidConfigError(
            f"the planners predict under linear motion; scene.motion is a {type(scene.motion).__name__} without "
            "linear_velocities (give the scene a LinearMotion, or a model that exposes its linear velocities)")
    own = np.vstack([lin, np.zeros((4, 2))])
    same = previous is not None and _same_nodes(previous, points, scene.walls, cfg)
    mesh = previous.mesh.carried_to(points, radii) if same else None
    carried = mesh is not None
    if mesh is None:
        mesh = Mesh(points, radii, scene.walls, backend=cfg.mesh_backend)
    timings["triangulation"] = time.perf_counter() - t0
    extra = ego.radius + cfg.padding
    trans = None
    if method == "channel-sequence":
        t0 = time.perf_counter()
        receive = np.arange(len(points)) < n
        trans = transmit_mesh(points, own, mesh.simplices, mesh.neighbors, cfg.alpha, cfg.beta, cfg.hops,
                              can_receive=receive)
        velocities = trans.velocities
        timings["transmission"] = time.perf_counter() - t0
        budget = (t_total, t_total + cfg.time_budget) if cfg.time_budget > 0 else None
        res = channel_sequence(points, velocities, radii, scene.walls, start, goal, ego.speed, ego.radius, cfg,
                               mesh0=mesh, timings=timings, budget=budget,
                               warm=_warm_meshes(previous) if same else ())
    else:
        velocities = own
        strategy = (DistanceStrategy(2 * extra) if method == "astar"
                    else TimedStrategy(2 * extra, ego.speed, velocities))
        res = single_channel(mesh, start, goal, ego.speed, ego.radius, strategy, cfg, timings)
    t0 = time.perf_counter()
    path, status, reason, pieces = _funnel(res, ego.radius, cfg.padding)
    timings["funnel"] = time.perf_counter() - t0
    timings["total"] = time.perf_counter() - t_total
    return Plan(method, status, reason, res.segments, path, timings, points, velocities, trans, n, res.expansions,
                mesh, carried, tuple(res.predicted) if method == "channel-sequence" else (), pieces)


def _same_nodes(previous: Plan, points: np.ndarray, walls: np.ndarray, cfg: PlannerConfig) -> bool:
    """Whether the previous plan's meshes are of the nodes ``points`` (they may have moved) and ``walls``, by the
    configured backend."""
    if not isinstance(previous, Plan):
        raise InvalidConfigError(f"previous must be a Plan, got {type(previous).__name__}")
    old = previous.mesh
    return old is not None and old.backend == cfg.mesh_backend and old.points.shape == points.shape \
        and np.array_equal(old.walls, walls)


def _warm_meshes(previous: Plan) -> tuple[tuple[float, Mesh], ...]:
    """The previous plan's predicted meshes (whole and partial), each once, with their times (s after its
    present), in the order it made them."""
    out: dict[int, tuple[float, Mesh]] = {}
    for when, m in previous.predicted:
        out.setdefault(id(m), (when, m))
    return tuple(out.values())


def _funnel(res: SequenceResult, ego_radius: float, padding: float):
    """The path, the plan's status and reason, and each segment's piece of the path."""
    if not res.status.ok or not res.segments:
        return None, res.status, res.reason, ()
    pieces = []
    for j, seg in enumerate(res.segments):
        left, right = _segment_portals(seg)
        pts, rad = seg.mesh.points, seg.mesh.radii
        extra = ego_radius + padding
        lefts, rights, narrow = _shrunk_ends(seg.start, seg.subgoal, pts[left], pts[right], rad[left] + extra,
                                             rad[right] + extra)  # every portal checked for width
        if narrow >= 0:
            where = (f"portal {narrow} of segment {j} (nodes {int(left[narrow])}-{int(right[narrow])}) "
                     f"is too narrow for the ego at t={seg.mesh_time:.3f} s")
            if j == 0:
                return None, PlanStatus.FUNNEL_FAILED, where, ()
            # The channel sequence's own ending (stalled, horizon, ...) stays in the reason.
            return (_joined(pieces), PlanStatus.FUNNEL_PARTIAL, f"{where}; the segments ended {res.status.value}: "
                    f"{res.reason}", tuple(pieces))
        first, last = _sleeve(seg)
        if (first, last) != (0, len(left)):
            # The start or the subgoal lies in another of the segment's triangles at the mesh's time: pull the
            # string through the portals between those two only (backwards where the subgoal's comes first).
            mid = (lefts[1 + first:1 + last], rights[1 + first:1 + last]) if first <= last else \
                (rights[1 + last:1 + first][::-1], lefts[1 + last:1 + first][::-1])
            lefts, rights = (np.concatenate([ends[:1], m, ends[-1:]]) for ends, m in zip((lefts, rights), mid))
        path = _pulled(lefts, rights)
        path.flags.writeable = False
        pieces.append(path)
    return _joined(pieces), res.status, res.reason, tuple(pieces)


def _sleeve(seg: Segment) -> tuple[int, int]:
    """The triangles of ``seg`` (channel indices) that hold its start and its subgoal at its mesh's positions, the
    pair nearest each other along the channel; for a start or a subgoal in none of them, the one nearest it.

    The funnel is the shortest path in the sleeve of triangles from the one that holds the start to the one that
    holds the goal (Hershberger and Snoeyink): string pulling through portals past the goal's triangle (a cut
    segment's subgoal is placed at its window's end, where the nodes have moved, so at the mesh's time it can lie
    in an earlier triangle of the segment) makes the path cross them and come back, a detour that the simple
    funnel's corner tests do not even keep shortest.
    """
    return _sleeve_ends(seg.mesh.points, seg.triangles, seg.start, seg.subgoal)


def _joined(pieces: list) -> np.ndarray:
    """The segments' pieces as one path: each piece after the first starts where the one before ends."""
    return np.vstack([pieces[0]] + [q[1:] for q in pieces[1:]])
