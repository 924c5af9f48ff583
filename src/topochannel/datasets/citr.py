"""CITR (and DUT-format) vehicle-crowd clips as scenarios: each recorded vehicle in turn is the ego.

Under ``<data root>/citr`` (any depth), every ``<clip>_traj_ped_filtered.csv`` with its
``<clip>_traj_veh_filtered.csv`` is a clip, named by its folder below that root and the clip prefix
(``vci_front/front_interaction_01``). Pedestrian rows are ``id,frame,label,x_est,y_est,vx_est,vy_est``, vehicle rows
``id,frame,label,x_est,y_est,psi_est,vel_est``; metres, ``t = frame / fps`` (CITR 29.97 fps, DUT 23.98 fps). The
files use image axes (y down); y and the heading are mirrored (``y -> -y``, ``psi -> -psi``) for a right-handed
frame. Clips without a vehicle file (``p2p_*``) give no task.

Per vehicle of a clip: time 0 is its first frame; it drives from its first to its last recorded position at its
average speed (path length over duration), as a disc of ``ego_radius`` (0.6 m: half the golf cart's 1.2 m width).
The other vehicles are boxes of the cart's footprint (2.2 m x 1.2 m, centred 0.1 m behind the tracked point
P_c, which lies 1.0 m from the front and 1.2 m from the rear bumper), the pedestrians discs of 0.3 m. Each is in
the scene only while recorded (``Track.present_from`` / ``present_until``; the camera sees the whole working
area), except that a track running to the clip's end goes on after it, extrapolated with its last velocity
(``recorded_only=False``: every track always, extrapolated both ways). The working
area is the extent of all the clip's tracks grown by ``margin``; by default its rectangle carries virtual nodes
(``area_boundary``: no one is observed outside it).
"""

from __future__ import annotations

import csv
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..config import configuration
from ..scenario import Scenario, Track
from .common import (
    LoaderConfig,
    check_fps,
    check_frames,
    check_sample,
    grow_box,
    not_text,
    path_length,
    read_number,
    safe_name,
)
from .root import DataNotFoundError, DatasetError, ScenarioList, dataset_dir, select_scenes

if TYPE_CHECKING:
    from collections.abc import Iterable

__all__ = ["CitrConfig", "clip_files", "read_tracks", "load_citr", "clip_scenarios"]

FOLDER = "citr"
PED_SUFFIX = "_traj_ped_filtered.csv"
VEH_SUFFIX = "_traj_veh_filtered.csv"
PED_COLUMNS = ("id", "frame", "x_est", "y_est")
VEH_COLUMNS = ("id", "frame", "x_est", "y_est", "psi_est")
CART_LENGTH, CART_WIDTH, CART_CENTRE_OFFSET = 2.2, 1.2, 0.1  # m: footprint, box centre behind P_c


@configuration
@dataclass(frozen=True)
class CitrConfig(LoaderConfig):
    """How a CITR/DUT clip becomes scenarios; every value with its unit."""

    NAME = "citr"
    POSITIVE = ("fps", "time_limit", "dt")
    WHOLE = ()

    fps: float = 29.97  # frames per second of the video the frame numbers count (DUT: 23.98), 1/s
    ego_radius: float = 0.6  # m, half the golf cart's width
    pedestrian_radius: float = 0.3  # m
    padding: float = 0.2  # m, safety padding (spaces the virtual nodes)
    margin: float = 2.0  # m, the working area is the clip's track extent grown by this
    time_limit: float = 30.0  # s (the carts' recorded runs last 5.5-14 s)
    dt: float = 0.1  # s, simulation step
    min_travel: float = 2.0  # m, a vehicle travelling less gives no task
    area_boundary: bool = True  # virtual nodes on the working area's rectangle
    recorded_only: bool = True  # an object is in the scene only while recorded, or on after the clip's end



def clip_files(data_root: str | os.PathLike | None = None) -> dict[str, tuple[Path, Path | None]]:
    """Clip name -> (pedestrian CSV, vehicle CSV or None), for every clip under ``<data root>/citr``.

    Parameters
    ----------
    data_root : path, optional
        Data root holding ``citr/`` (see :func:`~topochannel.datasets.root.resolve_data_root`).

    Returns
    -------
    dict of str to (Path, Path or None)
        By clip name (folder below ``citr/`` and clip prefix, ``"vci_front/front_interaction_01"``), in order of the
        pedestrian files' paths; None where the clip has no vehicle file.

    Raises
    ------
    DataNotFoundError
        Where the data root or its ``citr/`` folder is missing, a vehicle file has no pedestrian file beside it, or
        the folder holds no pedestrian file.
    """
    root = dataset_dir(data_root, FOLDER)
    clips = {}
    for ped in sorted(root.rglob("*" + PED_SUFFIX)):
        prefix = ped.name[: -len(PED_SUFFIX)]
        veh = ped.with_name(prefix + VEH_SUFFIX)
        rel = ped.parent.relative_to(root)
        name = (rel / prefix).as_posix()
        clips[name] = (ped, veh if veh.is_file() else None)
    for veh in sorted(root.rglob("*" + VEH_SUFFIX)):
        if not veh.with_name(veh.name[: -len(VEH_SUFFIX)] + PED_SUFFIX).is_file():
            raise DataNotFoundError(f"CITR vehicle file {str(veh)!r} has no pedestrian file "
                                    f"{veh.name[: -len(VEH_SUFFIX)] + PED_SUFFIX!r} beside it")
    if not clips:
        raise DataNotFoundError(f"CITR folder {str(root)!r} holds no *{PED_SUFFIX} file")
    return clips


def read_tracks(path: str | os.PathLike, columns: tuple[str, ...], fps: float) -> dict[str, dict]:
    """Per object id: ``t`` (S,) s, ``xy`` (S, 2) m with y mirrored, and ``yaw`` (S,) rad (mirrored) if read.

    Parameters
    ----------
    path : path
        A ``*_traj_ped_filtered.csv`` or ``*_traj_veh_filtered.csv`` file (UTF-8 CSV with a header).
    columns : tuple of str
        The id column, then the frame, x (m) and y (m) columns, and optionally a heading column (rad):
        :data:`PED_COLUMNS` or :data:`VEH_COLUMNS`. Other columns are not read.
    fps : float, 1/s
        Frame rate of the frame numbers: ``t = frame / fps``.

    Returns
    -------
    dict of str to dict
        By object id (the id column's text, stripped): ``t`` (S,) ndarray, s; ``xy`` (S, 2) ndarray, m, with y
        negated; and, where ``columns`` has a heading, ``yaw`` (S,) ndarray, rad, unwrapped and negated. Samples
        are sorted by frame.

    Raises
    ------
    DataNotFoundError
        If the file does not exist.
    DatasetError
        Naming the file and the missing column, or the line of a value that is not a finite number in ASCII decimal
        (``1_0``, which Python's ``float`` reads as 10, is not one), of a negative frame, of a frame or coordinate
        past what a recording holds (:func:`~.common.check_sample`) or of a row without an id; an object seen
        twice in one frame; a file of its header alone, no row (was an empty dict, silently); a file that is not
        UTF-8 text.
    InvalidConfigError
        For an ``fps`` that is not a number from 0.01 to 10 000 (0, negative or NaN made the times inf or NaN;
        text was Python's TypeError).
    """
    out = _read_tracks(path, columns, check_fps(fps))
    if not out:
        raise DatasetError(f"{path}: holds no row after its header")
    return out


def _read_tracks(path: str | os.PathLike, columns: tuple[str, ...], fps: float) -> dict[str, dict]:
    """:func:`read_tracks` of a checked ``fps``, an empty dict for a file of its header alone (a vehicle file
    without a vehicle row: :func:`load_citr` lists its clip as skipped)."""
    path = Path(path)
    if not path.is_file():
        raise DataNotFoundError(f"CITR file {str(path)!r} does not exist")
    rows: dict[str, list] = {}
    with path.open(newline="", encoding="utf-8-sig") as fh, not_text(path):  # a byte-order mark is no header text
        reader = csv.DictReader(fh)
        missing = [c for c in columns if c not in (reader.fieldnames or [])]
        if missing:
            raise DatasetError(f"{path}: missing column(s) {missing}; header is {reader.fieldnames}")
        for lineno, row in enumerate(reader, 2):
            try:
                vals = [read_number(row[c]) for c in columns[1:]]
            except ValueError:
                raise DatasetError(f"{path}:{lineno}: {', '.join(columns[1:])} must be numbers, got "
                                   f"{[row[c] for c in columns[1:]]}") from None
            if not all(np.isfinite(vals)):
                raise DatasetError(f"{path}:{lineno}: values must be finite, got {vals}")
            check_sample(f"{path}:{lineno}", vals[0], vals[1], vals[2], vals)
            if not isinstance(row["id"], str) or not row["id"].strip():  # None: a header with a column twice
                raise DatasetError(f"{path}:{lineno}: no id (header {reader.fieldnames})")
            rows.setdefault(row["id"].strip(), []).append(vals)
    out = {}
    for oid, r in rows.items():
        a = np.array(r)
        a = a[np.argsort(a[:, 0], kind="stable")]
        check_frames(path, f"object {oid}", a[:, 0])
        rec = {"t": a[:, 0] / fps, "xy": a[:, 1:3] * np.array([1.0, -1.0])}
        if a.shape[1] > 3:
            rec["yaw"] = -np.unwrap(a[:, 3])
        out[oid] = rec
    return out


def _cart_centre(rec: dict) -> np.ndarray:
    heading = np.column_stack([np.cos(rec["yaw"]), np.sin(rec["yaw"])])
    return rec["xy"] - CART_CENTRE_OFFSET * heading


def clip_scenarios(name: str, peds: dict, vehs: dict, config: CitrConfig) -> tuple[list[Scenario], dict]:
    """Scenarios of one clip, one per vehicle, and ``{vehicle: reason}`` for vehicles that give none.

    Parameters
    ----------
    name : str
        The clip's name (a key of :func:`clip_files`).
    peds, vehs : dict
        The clip's pedestrian and vehicle tracks, as :func:`read_tracks` gives them; every vehicle needs ``yaw``,
        and the two together at least one track.
    config : CitrConfig

    Returns
    -------
    scenarios : list of Scenario
        One per vehicle that travels at least ``config.min_travel`` m, in order of vehicle id (shorter ids first).
    skipped : dict of str to str
        ``"<clip>:veh<id>"`` -> why that vehicle gives no scenario.

    Raises
    ------
    InvalidSceneError
        From :class:`~topochannel.scenario.Scenario`, where the config leaves a task that is not a valid scenario:
        a time limit under one step, a vehicle that does not move (so has no speed; only with ``min_travel=0``),
        or one alone in a clip without pedestrians with ``area_boundary=False`` (no node).
    """
    out, skipped = [], {}
    every = np.vstack([r["xy"] for r in (*peds.values(), *vehs.values())])
    area = grow_box(every, config.margin)
    boundaries = []
    if config.area_boundary:
        a = area
        boundaries = [np.array([[a[0], a[1]], [a[2], a[1]], [a[2], a[3]], [a[0], a[3]], [a[0], a[1]]])]
    # A track that runs to the clip's end (to within half a frame) goes on past it, extrapolated: the recording
    # ended, not the object's presence.
    clip_end = max(float(r["t"][-1]) for r in (*peds.values(), *vehs.values())) - 0.5 / config.fps

    def presence(t: np.ndarray, t0: float) -> dict:
        if not config.recorded_only:
            return {}
        return {"present_from": float(t[0] - t0), "present_until": float(t[-1] - t0) if t[-1] < clip_end else np.inf}

    for vid in sorted(vehs, key=lambda k: (len(k), k)):
        ego = vehs[vid]
        t0, duration = float(ego["t"][0]), float(ego["t"][-1] - ego["t"][0])
        travel = path_length(ego["xy"])
        if duration <= 0 or travel < config.min_travel:
            skipped[f"{name}:veh{vid}"] = (f"vehicle {vid} travels {travel:.1f} m in {duration:.1f} s, less than "
                                           f"min_travel={config.min_travel:g} m")
            continue
        objects = []
        for oid in sorted(vehs, key=lambda k: (len(k), k)):
            if oid == vid:
                continue
            r = vehs[oid]
            objects.append(Track(f"veh:{oid}", "dynamic", 0.5 * CART_WIDTH, r["t"] - t0, _cart_centre(r),
                                 length=CART_LENGTH, width=CART_WIDTH, yaw=r["yaw"], **presence(r["t"], t0)))
        for oid in sorted(peds, key=lambda k: (len(k), k)):
            r = peds[oid]
            objects.append(Track(f"ped:{oid}", "dynamic", config.pedestrian_radius, r["t"] - t0, r["xy"],
                                 **presence(r["t"], t0)))
        meta = {"dataset": "citr", "clip": name, "vehicle": vid, "start_frame_s": t0,
                "recorded_duration_s": duration, "recorded_path_m": travel, "config": asdict(config)}
        out.append(Scenario(name=f"citr-{safe_name(name.replace('/', '-'))}-veh{safe_name(vid)}", dt=config.dt,
                            time_limit=config.time_limit, start=ego["xy"][0], goal=ego["xy"][-1],
                            speed=travel / duration, radius=config.ego_radius, area=area, boundaries=boundaries,
                            objects=objects, padding=config.padding, meta=meta))
    return out, skipped


def load_citr(data_root: str | os.PathLike | None = None, scenes: str | Iterable[str] | None = None,
              **options) -> ScenarioList:
    """One scenario per recorded vehicle of every CITR clip (or of the named ``scenes``, i.e. clips).

    Parameters
    ----------
    data_root : path, optional
        Data root holding ``citr/``.
    scenes : str or list of str, optional
        Clip names (``"vci_front/front_interaction_01"``); default all. Clips without vehicles are listed in
        ``.skipped``.
    **options
        Fields of :class:`CitrConfig`.

    Returns
    -------
    ScenarioList
        The scenarios, clip by clip; ``.skipped`` names the clips without a vehicle file or vehicle row, and the
        vehicles (``"<clip>:veh<id>"``) that travel less than ``min_travel``, each with the reason.

    Raises
    ------
    InvalidConfigError
        For an option that is not a field of :class:`CitrConfig`, or a value out of range.
    DataNotFoundError
        As :func:`clip_files` and :func:`read_tracks`.
    UnknownSceneError
        For a wanted clip the data does not hold.
    DatasetError
        As :func:`read_tracks`, for a file whose content is not a CITR track file (a pedestrian file of its header
        alone among them; a vehicle file of its header alone lists its clip in ``.skipped``).
    InvalidSceneError
        As :func:`clip_scenarios`.
    """
    config = CitrConfig.from_options(**options)
    clips = clip_files(data_root)
    out = ScenarioList()
    for name in select_scenes(list(clips), scenes, "citr"):
        ped_file, veh_file = clips[name]
        if veh_file is None:
            out.skipped[name] = "no vehicle file (pedestrians only)"
            continue
        peds = read_tracks(ped_file, PED_COLUMNS, config.fps)
        vehs = _read_tracks(veh_file, VEH_COLUMNS, config.fps)
        if not vehs:
            out.skipped[name] = f"{veh_file.name} holds no vehicle row"
            continue
        scenarios, skipped = clip_scenarios(name, peds, vehs, config)
        out.extend(scenarios)
        out.skipped.update(skipped)
    return out
