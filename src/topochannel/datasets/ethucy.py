"""ETH/UCY pedestrian recordings (sgan text format) as crowd-navigation tasks.

Every ``*.txt`` file under ``<data root>/ethucy`` (any depth; files named ``LICENSE*`` or ``README*`` are
documentation) is a scene, named by its path below that folder without the suffix (``eth/biwi_eth``). Each line is
``frame ped_id x y`` (tab or space separated; metres), at ``t = frame / fps`` with ``fps = 25`` (the files step 10
frames = 0.4 s, i.e. 2.5 Hz).

Tasks (``docs/datasets.md`` explains the rule): a robot-sized ego (radius 0.3 m, 1.0 m/s) crosses the working area,
the scene's extent grown by ``margin``. Task ``k`` of ``n`` per scene draws from ``numpy.random.default_rng((seed,
crc32(scene), k))``: a direction ``2 pi (k + u) / n`` (so the n tasks point round the compass), a line in that
direction through the centre shifted sideways by up to ``offset`` of the smaller side of the scene's extent shrunk
by ``inset``, whose crossing of that shrunk extent gives start and goal (``margin + inset`` inside the working
area); and a start time in the k-th of n equal slices of
the recording. A start time with fewer than ``min_pedestrians`` pedestrians present (recorded at that time; with
``recorded_only=False``, recorded within one sample interval of it, at their nearest sample), or whose start point
lies within ``ego radius + pedestrian radius + padding`` of one, is drawn again (at most ``tries`` times; otherwise
the best draw is kept, and its clearance is recorded in the scenario's meta).
Time 0 of the task is its start time; the pedestrians are those recorded within the task's time limit, each a
disc with its whole recorded track (so their velocities come from the tracks), in the scene only while recorded
(``Track.present_from`` and ``present_until`` at its first and last sample): the camera sees the whole working
area, so a pedestrian not recorded is not in it. With ``recorded_only=False`` they are those with a sample within
the time limit plus one sample interval either side, always in the scene, extrapolated with their end velocities
before their first sample and after their last. ``meta["scene_start_clearance_m"]`` is the start's clearance at
time 0 among the pedestrians present then, as the planner meets them. The time limit is twice the straight
crossing time.

Boundaries: the data has no map of walls or obstacles. By default the working area's rectangle carries virtual
nodes (``area_boundary``): outside it no pedestrian is observed, so a path there would leave the crowd the task is
about.
"""

from __future__ import annotations

import os
import zlib
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..config import configuration
from ..errors import InvalidConfigError
from ..scenario import Scenario, Track
from .common import LoaderConfig, check_fps, check_frames, check_sample, grow_box, not_text, read_number, safe_name
from .root import DataNotFoundError, DatasetError, ScenarioList, dataset_dir, select_scenes

if TYPE_CHECKING:
    from collections.abc import Iterable

__all__ = ["EthUcyConfig", "scene_files", "read_recording", "load_ethucy", "recording_tasks"]

FOLDER = "ethucy"


@configuration
@dataclass(frozen=True)
class EthUcyConfig(LoaderConfig):
    """How an ETH/UCY recording becomes crowd-navigation tasks; every value with its unit."""

    NAME = "ethucy"
    POSITIVE = ("fps", "tasks", "ego_speed", "time_factor", "dt", "tries")
    WHOLE = ("tasks", "seed", "tries", "min_pedestrians")
    AT_MOST = {**LoaderConfig.AT_MOST, "tasks": 10_000, "tries": 10_000}  # 1 000 tasks a scene take some 8 s

    fps: float = 25.0  # frames per second of the frame numbers (t = frame / fps), 1/s
    tasks: int = 4  # tasks per scene
    seed: int = 0  # seed of the task rule
    ego_radius: float = 0.3  # m, a small mobile robot
    ego_speed: float = 1.0  # m/s, a little below walking speed
    pedestrian_radius: float = 0.3  # m
    padding: float = 0.2  # m, safety padding (spaces the virtual nodes; start clearance)
    margin: float = 1.0  # m, the working area is the scene's extent grown by this
    inset: float = 1.0  # m, start and goal lie this far inside the scene's extent (margin + inset inside the area)
    offset: float = 0.25  # of the shrunk extent's smaller side, largest sideways shift of a task's line
    time_factor: float = 2.0  # time limit = this times the straight crossing time at ego_speed
    dt: float = 0.1  # s, simulation step
    tries: int = 20  # start-time draws per task at most
    min_pedestrians: int = 1  # pedestrians present at the start time for a draw to count
    area_boundary: bool = True  # virtual nodes on the working area's rectangle
    recorded_only: bool = True  # a pedestrian is in the scene only while recorded (False: always, extrapolated)



def scene_files(data_root: str | os.PathLike | None = None) -> dict[str, Path]:
    """Scene name -> file, for every recording under ``<data root>/ethucy``, sorted by name.

    Parameters
    ----------
    data_root : path, optional
        Data root holding ``ethucy/`` (see :func:`~topochannel.datasets.root.resolve_data_root`).

    Returns
    -------
    dict of str to Path
        By scene name (the path below ``ethucy/`` without ``.txt``, ``"eth/biwi_eth"``); ``LICENSE*`` and
        ``README*`` files are left out.

    Raises
    ------
    DataNotFoundError
        Where the data root or its ``ethucy/`` folder is missing, or the folder holds no recording.
    """
    root = dataset_dir(data_root, FOLDER)
    files = {}
    for p in sorted(root.rglob("*.txt")):
        if p.name.upper().startswith(("LICENSE", "README")) or not p.is_file():
            continue
        files[p.relative_to(root).with_suffix("").as_posix()] = p
    if not files:
        raise DataNotFoundError(f"ETH/UCY folder {str(root)!r} holds no *.txt recording")
    return files


def read_recording(path: str | os.PathLike, fps: float = 25.0) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Pedestrian id -> (times (S,) s, positions (S, 2) m) from one sgan-format file.

    Parameters
    ----------
    path : path
        A UTF-8 text file of ``frame ped_id x y`` lines (blank lines skipped).
    fps : float, 1/s
        Frame rate of the frame numbers: ``t = frame / fps``.

    Returns
    -------
    dict of str to (ndarray, ndarray)
        By pedestrian id (the number formatted with ``:g``, ``"3"``, or in full where ``:g`` would round it,
        ``"1234567"``): times (S,), s, and positions (S, 2), m, sorted by frame.

    Raises
    ------
    DataNotFoundError
        If the file does not exist.
    DatasetError
        Naming the file and line of the first line that is not four numbers in ASCII decimal (``1_0``, which
        Python's ``float`` reads as 10, is not one), or a pedestrian seen twice in a frame; also for a value that
        is not finite, a negative frame, a frame or coordinate past what a recording holds
        (:func:`~.common.check_sample`), a file without a trajectory line, or one that is not UTF-8 text.
    InvalidConfigError
        For an ``fps`` that is not a number from 0.01 to 10 000 (0, negative or NaN made the times inf or NaN;
        text was Python's TypeError).
    """
    fps = check_fps(fps)
    path = Path(path)
    if not path.is_file():
        raise DataNotFoundError(f"ETH/UCY file {str(path)!r} does not exist")
    rows = []
    with path.open(encoding="utf-8-sig") as fh, not_text(path):  # a byte-order mark is not a number
        for lineno, line in enumerate(fh, 1):
            parts = line.split()
            if not parts:
                continue
            try:
                if len(parts) != 4:
                    raise ValueError(f"{len(parts)} fields")
                vals = [read_number(v) for v in parts]
            except ValueError as exc:
                raise DatasetError(f"{path}:{lineno}: expected 'frame ped_id x y' as 4 numbers, got "
                                   f"{line.strip()[:60]!r} ({exc})") from None
            if not all(np.isfinite(vals)):
                raise DatasetError(f"{path}:{lineno}: values must be finite, got {line.strip()[:60]!r}")
            check_sample(f"{path}:{lineno}", vals[0], vals[2], vals[3], repr(line.strip()[:60]))
            rows.append(vals)
    if not rows:
        raise DatasetError(f"{path}: holds no trajectory line")
    a = np.array(rows)
    out = {}
    ids = a[:, 1]
    for pid in np.unique(ids):
        r = a[ids == pid]
        r = r[np.argsort(r[:, 0], kind="stable")]
        name = _id_text(pid)
        check_frames(path, f"pedestrian {name}", r[:, 0])
        out[name] = (r[:, 0] / fps, r[:, 2:4].copy())
    return out


def _id_text(pid: float) -> str:
    """A pedestrian id as its key: ``:g`` where that reads back as the id (``3``, ``1.5``), else the id in full
    (``1234567``: ``:g`` wrote ``1.23457e+06`` for it and for 1234568 alike, and one pedestrian's track replaced
    the other's, silently)."""
    text = f"{pid:g}"
    if float(text) == pid:
        return text
    return str(int(pid)) if pid.is_integer() else repr(float(pid))


def _crossing(area: np.ndarray, centre: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where the line ``centre + s d`` enters and leaves the box ``area``: (start, goal)."""
    lo, hi = area[:2], area[2:]
    with np.errstate(divide="ignore"):
        s1, s2 = (lo - centre) / d, (hi - centre) / d
    smin = np.max(np.where(d != 0, np.minimum(s1, s2), -np.inf))
    smax = np.min(np.where(d != 0, np.maximum(s1, s2), np.inf))
    return centre + smin * d, centre + smax * d


def recording_tasks(name: str, tracks: dict, config: EthUcyConfig) -> list[Scenario]:
    """The ``config.tasks`` crowd-navigation tasks of one recording (see the module notes for the rule).

    Parameters
    ----------
    name : str
        The scene's name (a key of :func:`scene_files`); it seeds the draws with ``config.seed``.
    tracks : dict
        The recording, as :func:`read_recording` gives it (at least one pedestrian).
    config : EthUcyConfig

    Returns
    -------
    list of Scenario
        Tasks 0 to ``config.tasks - 1``, in order; each one's ``meta`` records the draw (start time, s; direction,
        rad; start clearance, m).

    Raises
    ------
    DatasetError
        Where the scene's extent is too small to hold start and goal ``margin + inset`` m inside the working area.
    InvalidSceneError
        From :class:`~topochannel.scenario.Scenario`, where the config leaves a task that is not a valid scenario:
        a time limit under one step, or a task without pedestrians with ``area_boundary=False`` (no node).
    InvalidConfigError
        For a ``name`` that is not a str, ``tracks`` that are not a dict holding a pedestrian (``{}`` was numpy's
        ValueError), or a ``config`` that is not an :class:`EthUcyConfig` (a dict was Python's AttributeError).
    """
    if not isinstance(name, str):
        raise InvalidConfigError(f"name must be the scene's name, a str, got {type(name).__name__}")
    if not isinstance(config, EthUcyConfig):
        raise InvalidConfigError(f"config must be an EthUcyConfig (EthUcyConfig.from_options(**options)), got "
                                 f"{type(config).__name__}")
    if not isinstance(tracks, dict) or not tracks:
        raise InvalidConfigError(f"tracks must be a recording as read_recording gives it, a dict of at least one "
                                 f"pedestrian, got {'{}' if isinstance(tracks, dict) else type(tracks).__name__}")
    all_t = np.concatenate([t for t, _ in tracks.values()])
    all_xy = np.vstack([xy for _, xy in tracks.values()])
    area = grow_box(all_xy, config.margin)
    inner = area + np.array([1, 1, -1, -1]) * (config.margin + config.inset)
    if not (inner[0] < inner[2] and inner[1] < inner[3]):
        raise DatasetError(f"ETH/UCY scene {name!r} is too small for tasks: extent {area.tolist()}")
    centre = 0.5 * (inner[:2] + inner[2:])
    t_first, t_last = float(all_t.min()), float(all_t.max())
    step = float(np.median(np.diff(np.unique(all_t)))) if len(np.unique(all_t)) > 1 else 1.0 / config.fps
    ids = sorted(tracks, key=lambda k: (len(k), k))
    out = []
    for k in range(int(config.tasks)):
        rng = np.random.default_rng((int(config.seed), zlib.crc32(name.encode()), k))
        phi = 2.0 * np.pi * (k + rng.uniform()) / config.tasks
        d = np.array([np.cos(phi), np.sin(phi)])
        side = rng.uniform(-1.0, 1.0) * config.offset * float(min(inner[2] - inner[0], inner[3] - inner[1]))
        start, goal = _crossing(inner, centre + side * np.array([-d[1], d[0]]), d)
        dist = float(np.hypot(*(goal - start)))
        limit = config.time_factor * dist / config.ego_speed
        span = max(t_last - t_first - limit, 0.0)
        best = None
        # The draws look at the pedestrians in the scene at the start time: those recorded then, or (always present)
        # those recorded within a sample interval of it, at their nearest sample.
        reach = 0.0 if config.recorded_only else step
        for attempt in range(int(config.tries)):
            t0 = t_first + span * (k + rng.uniform()) / config.tasks
            clearance, present = np.inf, 0
            for pid in ids:
                t, xy = tracks[pid]
                if t[0] - reach <= t0 <= t[-1] + reach:
                    present += 1
                    p = np.array([np.interp(t0, t, xy[:, 0]), np.interp(t0, t, xy[:, 1])])
                    clearance = min(clearance, float(np.hypot(*(p - start))) - config.ego_radius
                                    - config.pedestrian_radius)
            score = (present >= config.min_pedestrians, min(clearance, 1e9))
            if best is None or score > best[3]:
                best = (t0, clearance, attempt + 1, score)
            if score[0] and clearance >= config.padding:
                break
        t0, clearance, draws, _ = best
        objects = []
        for pid in ids:
            t, xy = tracks[pid]
            if config.recorded_only:  # those recorded within the task, each there while recorded
                if t[-1] >= t0 and t[0] <= t0 + limit:
                    objects.append(Track(f"ped:{pid}", "dynamic", config.pedestrian_radius, t - t0, xy,
                                         present_from=t[0] - t0, present_until=t[-1] - t0))
            elif t[-1] >= t0 - step and t[0] <= t0 + limit + step:
                objects.append(Track(f"ped:{pid}", "dynamic", config.pedestrian_radius, t - t0, xy))
        boundaries = []
        if config.area_boundary:
            a = area
            boundaries = [np.array([[a[0], a[1]], [a[2], a[1]], [a[2], a[3]], [a[0], a[3]], [a[0], a[1]]])]
        meta = {"dataset": "ethucy", "scene": name, "task": k, "seed": int(config.seed),
                "start_time_s": t0, "direction_rad": float(phi),
                "start_clearance_m": float(clearance) if np.isfinite(clearance) else None,  # None: nobody present
                "start_draws": draws, "clear_start": bool(clearance >= config.padding),
                "pedestrians": len(objects),
                "config": asdict(config)}
        task = Scenario(name=f"ethucy-{safe_name(name.replace('/', '-'))}-task{k}", dt=config.dt,
                        time_limit=limit, start=start, goal=goal, speed=config.ego_speed,
                        radius=config.ego_radius, area=area, boundaries=boundaries, objects=objects,
                        padding=config.padding, meta=meta)
        # What the planner meets at time 0, among the pedestrians present then: where recorded_only, those the draws
        # looked at; else all of them, on their tracks extrapolated back.
        at_start = np.hypot(*(task.object_states(0.0)[0] - start).T) - config.ego_radius - config.pedestrian_radius
        at_start = at_start[task.present(0.0)]
        meta["scene_start_clearance_m"] = float(at_start.min()) if len(at_start) else None
        out.append(task)
    return out


def load_ethucy(data_root: str | os.PathLike | None = None, scenes: str | Iterable[str] | None = None,
                **options) -> ScenarioList:
    """Crowd-navigation tasks on every ETH/UCY recording (or the named ``scenes``).

    Parameters
    ----------
    data_root : path, optional
        Data root holding ``ethucy/``.
    scenes : str or list of str, optional
        Scene names (``"eth/biwi_eth"``); default all.
    **options
        Fields of :class:`EthUcyConfig`.

    Returns
    -------
    ScenarioList
        ``config.tasks`` scenarios per scene, scene by scene; ``.skipped`` is empty.

    Raises
    ------
    InvalidConfigError
        For an option that is not a field of :class:`EthUcyConfig`, or a value out of range.
    DataNotFoundError
        As :func:`scene_files` and :func:`read_recording`.
    UnknownSceneError
        For a wanted scene the data does not hold.
    DatasetError
        As :func:`read_recording` and :func:`recording_tasks`.
    InvalidSceneError
        As :func:`recording_tasks`.
    """
    config = EthUcyConfig.from_options(**options)
    files = scene_files(data_root)
    out = ScenarioList()
    for name in select_scenes(list(files), scenes, "ethucy"):
        out.extend(recording_tasks(name, read_recording(files[name], config.fps), config))
    return out
