"""nuScenes scenes as scenarios, by the paper's protocol, read with the official ``nuscenes-devkit``.

Per scene (``docs/datasets.md`` has the reasoning behind each choice):

- time 0 is the scene's first keyframe; objects are the annotated instances, one :class:`~topochannel.scenario.Track`
  each from their 2 Hz keyframe boxes. A track interpolates linearly between samples, so it gives exactly the
  10 Hz linear interpolation of the protocol, and extrapolates with its end velocity after the last annotation
  (and before the first one).
- vehicles and every other non-human box keep their footprint (length, width, yaw per sample); pedestrians
  (``human.*``) are discs of radius max(0.3 m, half their larger box side). An instance whose centre never moves
  more than ``static_threshold`` from its first position is ``static``.
- the ego starts at the recording vehicle's pose at t = 0 and drives to its pose at ``goal_time`` (20 s, or its
  last pose) at the recording's average speed (path length of the 10 Hz poses over that time).
- the working area is the bounding box of start and goal grown by ``margin``; the map's drivable area is clipped
  to it with shapely and every ring (outer and holes) of the clipped polygons carries virtual nodes. Where a road
  leaves the rectangle, the rectangle's edge is part of the ring, so no channel leaves the area.
- only instances whose annotated centre lies inside the working area at some keyframe are objects.
- a scene whose recording vehicle travels less than ``min_travel`` gives no task; it is listed in
  :attr:`ScenarioList.skipped` with the reason.
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np

from ..config import configuration
from ..errors import TopochannelError
from ..scenario import Scenario, Track
from .common import LoaderConfig, grow_box, path_length
from .root import DataNotFoundError, DatasetError, ScenarioList, UnknownSceneError, dataset_dir, select_scenes

if TYPE_CHECKING:
    from collections.abc import Iterable

    import shapely
    from nuscenes.nuscenes import NuScenes

__all__ = ["NuScenesConfig", "open_nuscenes", "scene_names", "load_nuscenes", "drivable_area", "scene_scenario"]

FOLDER = "nuscenes"
DEVKIT_MISSING = "reading nuScenes needs the official nuscenes-devkit: pip install 'topochannel[nuscenes]'"


@configuration
@dataclass(frozen=True)
class NuScenesConfig(LoaderConfig):
    """How a nuScenes scene becomes a scenario; every value with its unit."""

    NAME = "nuscenes"
    POSITIVE = ("goal_time", "time_limit", "dt")
    WHOLE = ()

    version: str = "v1.0-mini"  # devkit table version (folder under the nuScenes root)
    goal_time: float = 20.0  # s, the ego's goal is the recording vehicle's pose at this time (or its last)
    time_limit: float = 30.0  # s, simulation time limit
    dt: float = 0.1  # s, simulation step (10 Hz)
    ego_radius: float = 1.0  # m, disc of the ego: half of a 2.0 m width (the Renault Zoe is 1.73 m plus mirrors)
    padding: float = 0.2  # m, safety padding that spaces the virtual nodes
    margin: float = 10.0  # m, the working rectangle is the start-goal bounding box grown by this on each side
    pedestrian_radius: float = 0.3  # m, least radius of a pedestrian disc
    static_threshold: float = 0.5  # m, an instance moving less than this from its first position is static
    min_travel: float = 5.0  # m, a recording vehicle travelling less (start to goal) gives no task



def open_nuscenes(data_root: str | os.PathLike | None = None, version: str = "v1.0-mini") -> NuScenes:
    """The devkit's ``NuScenes`` over ``<data root>/nuscenes``.

    Parameters
    ----------
    data_root : path, optional
        Data root holding ``nuscenes/`` (see :func:`~topochannel.datasets.root.resolve_data_root`).
    version : str
        Table version: the folder under ``nuscenes/`` that holds the JSON tables.

    Returns
    -------
    nuscenes.nuscenes.NuScenes
        The loaded tables (quiet: ``verbose=False``).

    Raises
    ------
    DataNotFoundError
        If the folder, the version's table folder or one of its tables is missing.
    DatasetError
        Where the ``nuscenes-devkit`` is not installed, or a table is not UTF-8 text, not JSON, or not the records
        the devkit reads.
    """
    root = dataset_dir(data_root, FOLDER)
    tables = root / version
    if not tables.is_dir():
        have = sorted(p.name for p in root.iterdir() if p.is_dir() and p.name.startswith("v"))
        raise DataNotFoundError(f"nuScenes root {str(root)!r} has no {version}/ table folder (found: {have or 'none'})")
    try:
        from nuscenes.nuscenes import NuScenes
    except ImportError:
        raise DatasetError(DEVKIT_MISSING) from None

    for table in ("scene", "sample", "sample_annotation", "instance", "category", "log", "ego_pose",
                  "sample_data"):
        if not (tables / f"{table}.json").is_file():
            raise DataNotFoundError(f"nuScenes table {str(tables / (table + '.json'))!r} is missing")
    try:
        return NuScenes(version=version, dataroot=str(root), verbose=False)
    except UnicodeDecodeError as exc:
        raise DatasetError(f"nuScenes tables {str(tables)!r}: a table is not UTF-8 text (byte {exc.start}: "
                           f"{exc.reason})") from None
    except json.JSONDecodeError as exc:
        raise DatasetError(f"nuScenes tables {str(tables)!r}: a table is not valid JSON ({exc.msg} at line "
                           f"{exc.lineno} column {exc.colno})") from None
    except RecursionError:
        raise DatasetError(f"nuScenes tables {str(tables)!r}: a table is nested too deeply to read") from None
    except (AssertionError, FileNotFoundError, KeyError, TypeError, IndexError, ValueError) as exc:
        # A table that is JSON but not the devkit's records (a list of numbers, a record without its keys).
        raise DatasetError(f"nuscenes-devkit cannot load {str(tables)!r}: {type(exc).__name__}: {exc}") from None


def scene_names(nusc: NuScenes) -> list[str]:
    """Names of the scenes in a loaded ``NuScenes``, in table order.

    Parameters
    ----------
    nusc : nuscenes.nuscenes.NuScenes

    Returns
    -------
    list of str
        ``"scene-0103"`` and so on.

    Raises
    ------
    DatasetError
        For a record of the scene table without a ``name``, or whose name is not a str, naming its place and token
        (was Python's KeyError).
    """
    names = []
    for i, s in enumerate(nusc.scene):
        name = s.get("name") if isinstance(s, dict) else None
        if not isinstance(name, str):
            token = s.get("token") if isinstance(s, dict) else None
            raise DatasetError(f"nuScenes table scene.json: scene record {i} (token {token!r}) has "
                               f"{'no name' if name is None else f'the name {name!r}, not a str'}")
        names.append(name)
    return names


def _yaw(q: np.ndarray) -> np.ndarray:
    """Heading about z (rad) of (K, 4) w, x, y, z quaternions."""
    w, x, y, z = q.T
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def _ego_track(nusc, scene: dict, t0_us: int) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and positions (m) of the recording vehicle over the scene, from its sample data's ego poses."""
    first = nusc.get("sample", scene["first_sample_token"])
    last = nusc.get("sample", scene["last_sample_token"])
    channel = "LIDAR_TOP" if "LIDAR_TOP" in first["data"] else sorted(first["data"])[0]
    sd = nusc.get("sample_data", first["data"][channel])
    ts, xy = [], []
    for _ in range(100_000):  # bound: a scene has a few hundred sample-data records
        if sd["timestamp"] > last["timestamp"]:
            break
        pose = nusc.get("ego_pose", sd["ego_pose_token"])
        ts.append(sd["timestamp"])
        xy.append(pose["translation"][:2])
        if not sd["next"]:
            break
        sd = nusc.get("sample_data", sd["next"])
    t = (np.array(ts, dtype=float) - t0_us) * 1e-6
    xy = np.array(xy, dtype=float)
    keep = np.concatenate([[True], np.diff(t) > 0])
    return t[keep], xy[keep]


def _instances(nusc, scene: dict, t0_us: int) -> dict:
    """Per instance token: (category, times s, centres m, sizes (w, l) m, yaws rad) over the scene's keyframes."""
    out: dict = {}
    token = scene["first_sample_token"]
    for _ in range(100_000):
        if not token:
            break
        sample = nusc.get("sample", token)
        t = (sample["timestamp"] - t0_us) * 1e-6
        for ann_token in sample["anns"]:
            ann = nusc.get("sample_annotation", ann_token)
            rec = out.setdefault(ann["instance_token"], {"t": [], "xy": [], "wl": [], "q": []})
            rec["t"].append(t)
            rec["xy"].append(ann["translation"][:2])
            rec["wl"].append(ann["size"][:2])
            rec["q"].append(ann["rotation"])
        token = sample["next"]
    for inst, rec in out.items():
        rec["category"] = nusc.get("category", nusc.get("instance", inst)["category_token"])["name"]
    return out


def drivable_area(data_root: str | os.PathLike | None, location: str, rect: np.ndarray,
                  cache: dict | None = None) -> shapely.Geometry:
    """The map's drivable area inside ``rect`` (xmin, ymin, xmax, ymax) m, as a shapely geometry.

    Parameters
    ----------
    data_root : path or None
        Data root holding ``nuscenes/maps/expansion/<location>.json``.
    location : str
        The map's name, a log's ``location`` (``"singapore-onenorth"``).
    rect : (4,) ndarray, m
        The window (xmin, ymin, xmax, ymax).
    cache : dict, optional
        Location -> the map's drivable-area polygons, filled on a location's first use; pass one dict to several
        calls to read each map once. The map file is not read where ``location`` is in it.

    Returns
    -------
    shapely.Geometry, m
        The union of the drivable-area polygons that meet the window, clipped to it (a Polygon, a MultiPolygon, or
        a collection that may hold lines and points where the area only touches the window); an empty polygon
        where none meets it.

    Raises
    ------
    DataNotFoundError
        Where the data root, ``nuscenes/`` or the map file is missing.
    DatasetError
        Where the devkit cannot load the map (an old map version, a damaged file), or without the
        ``nuscenes-devkit``, for a location not yet in ``cache``.
    """
    from shapely.geometry import box
    from shapely.ops import unary_union

    cache = {} if cache is None else cache
    if location not in cache:
        root = dataset_dir(data_root, FOLDER)
        path = root / "maps" / "expansion" / f"{location}.json"
        if not path.is_file():
            raise DataNotFoundError(f"nuScenes map {str(path)!r} for location {location!r} is missing")
        try:
            from nuscenes.map_expansion.map_api import NuScenesMap
        except ImportError:
            raise DatasetError(DEVKIT_MISSING) from None
        try:
            nmap = NuScenesMap(dataroot=str(root), map_name=location)
        except Exception as exc:  # noqa: BLE001 - the devkit raises a bare Exception for an old map version
            raise DatasetError(f"nuscenes-devkit cannot load the map {str(path)!r}: {type(exc).__name__}: "
                               f"{exc}") from None
        polys = [nmap.extract_polygon(tok) for rec in nmap.drivable_area for tok in rec["polygon_tokens"]]
        cache[location] = [p.buffer(0) if not p.is_valid else p for p in polys]
    window = box(*rect)
    parts = [p for p in cache[location] if p.intersects(window)]
    return unary_union(parts).intersection(window) if parts else window.intersection(window.buffer(-1e9))


def boundary_rings(geom: shapely.Geometry) -> list[np.ndarray]:
    """Every ring (exterior and interiors) of the polygons in a shapely geometry, as closed (K, 2) arrays.

    Lines and points (where the area only touches the window's edge) carry no area and are left out.

    Parameters
    ----------
    geom : shapely.Geometry, m
        A polygon, or any (nested) collection of geometries, as :func:`drivable_area` gives.

    Returns
    -------
    list of (K, 2) ndarray, m
        Per polygon, in order of its bounds, its exterior then its interiors; each ring's first point repeated at
        its end. Empty for a geometry without polygons.
    """
    polys = []
    stack = [geom]
    while stack:
        g = stack.pop()
        if g.is_empty:
            continue
        if g.geom_type == "Polygon":
            polys.append(g)
        elif hasattr(g, "geoms"):
            stack.extend(g.geoms)
    rings = []
    for p in sorted(polys, key=lambda p: p.bounds):
        for ring in (p.exterior, *p.interiors):
            rings.append(np.asarray(ring.coords, dtype=float)[:, :2])
    return rings


def scene_scenario(nusc: NuScenes, name: str, config: NuScenesConfig, data_root: str | os.PathLike | None = None,
                   map_cache: dict | None = None) -> tuple[Scenario | None, str]:
    """One scene as a scenario: ``(scenario, "")``, or ``(None, reason)`` where it gives no task.

    Parameters
    ----------
    nusc : nuscenes.nuscenes.NuScenes
        The loaded tables.
    name : str
        A scene of ``nusc`` (``"scene-0103"``).
    config : NuScenesConfig
    data_root : path, optional
        Data root holding the maps (``nuscenes/maps/expansion``).
    map_cache : dict, optional
        As :func:`drivable_area`'s ``cache``.

    Returns
    -------
    scenario : Scenario or None
        None where the recording vehicle's pose at the goal time lies less than ``config.min_travel`` m (straight
        line) from its pose at t = 0.
    reason : str
        Why there is no scenario; "" where there is one.

    Raises
    ------
    DatasetError
        For a scene without ego poses, an ego pose or an annotation whose translation is not finite (NaN), as
        :func:`scene_names` for a scene record without a name, or as :func:`drivable_area`.
    UnknownSceneError
        For a ``name`` that is not a scene of ``nusc`` (a :class:`DatasetError`).
    DataNotFoundError
        As :func:`drivable_area`.
    KeyError, TypeError, IndexError, ValueError, AttributeError
        Where the tables do not join (a record names a token that is not there) or hold values of other types (a
        rotation that is not 4 numbers, a translation of text, a category name that is no str).
        :func:`load_nuscenes` turns these into a :class:`DatasetError` naming the scene.
    InvalidSceneError
        From :class:`~topochannel.scenario.Scenario`, where the config leaves a task that is not a valid scenario
        (a time limit under one step, or with ``min_travel=0`` a recording vehicle that does not move, so has no
        speed).
    """
    scene = next((s for s, n in zip(nusc.scene, scene_names(nusc)) if n == name), None)
    if scene is None:
        raise UnknownSceneError(f"nuScenes has no scene {name!r} (see scene_names)")
    first = nusc.get("sample", scene["first_sample_token"])
    t0_us = first["timestamp"]
    location = nusc.get("log", scene["log_token"])["location"]
    et, exy = _ego_track(nusc, scene, t0_us)
    if len(et) == 0:
        raise DatasetError(f"nuScenes scene {name!r} has no ego poses")
    if not np.isfinite(exy).all():  # NaN went on to a NaN area: shapely's GEOSException, a traceback from the CLI
        raise DatasetError(f"nuScenes scene {name!r}: an ego pose's translation is not finite, got "
                           f"{exy[~np.isfinite(exy).all(axis=1)][0].tolist()}")
    t_goal = min(config.goal_time, float(et[-1]))
    upto = et <= t_goal + 1e-9
    start = exy[0]
    goal = np.array([np.interp(t_goal, et, exy[:, 0]), np.interp(t_goal, et, exy[:, 1])])
    travel = float(np.hypot(*(goal - start)))
    if not t_goal > 0:
        return None, "the recording vehicle has no pose after t=0"
    if travel < config.min_travel:
        return None, (f"the recording vehicle moves {travel:.1f} m from t=0 to t={t_goal:g} s, less than "
                      f"min_travel={config.min_travel:g} m")
    path = np.vstack([exy[upto], goal])
    speed = path_length(path) / t_goal
    rect = grow_box(np.vstack([start, goal]), config.margin)
    area_geom = drivable_area(data_root, location, rect, map_cache)
    rings = boundary_rings(area_geom)

    objects = []
    n_static = 0
    for inst, rec in sorted(_instances(nusc, scene, t0_us).items(), key=lambda kv: kv[0]):
        t = np.array(rec["t"])
        order = np.argsort(t, kind="stable")
        t, xy = t[order], np.array(rec["xy"])[order]
        if not np.isfinite(xy).all():  # was left out as lying outside the area, silently
            raise DatasetError(f"nuScenes scene {name!r}: an annotation of instance {inst!r} has a translation "
                               f"that is not finite, got {xy[~np.isfinite(xy).all(axis=1)][0].tolist()}")
        inside = ((xy[:, 0] >= rect[0]) & (xy[:, 0] <= rect[2]) & (xy[:, 1] >= rect[1]) & (xy[:, 1] <= rect[3]))
        if not inside.any():
            continue
        wl = np.array(rec["wl"])[order]
        yaw = np.unwrap(_yaw(np.array(rec["q"], dtype=float)[order]))
        moved = float(np.max(np.hypot(*(xy - xy[0]).T)))
        kind = "static" if moved < config.static_threshold else "dynamic"
        n_static += kind == "static"
        cat = rec["category"]
        oid = f"{cat}:{inst}"
        if cat.startswith("human."):
            r = max(config.pedestrian_radius, 0.5 * float(np.max(wl)))
            objects.append(Track(oid, kind, r, t, xy))
        else:
            w, length = np.median(wl, axis=0)
            objects.append(Track(oid, kind, 0.5 * float(min(w, length)), t, xy, length=float(length),
                                 width=float(w), yaw=yaw))
    from shapely.geometry import Point

    meta = {
        "dataset": "nuscenes",
        "version": config.version,
        "scene": name,
        "scene_token": scene["token"],
        "location": location,
        "goal_time_s": t_goal,
        "ego_path_length_m": path_length(path),
        "start_on_drivable_area": bool(area_geom.buffer(1e-6).contains(Point(start))),
        "goal_on_drivable_area": bool(area_geom.buffer(1e-6).contains(Point(goal))),
        "static_objects": n_static,
        "config": asdict(config),
    }
    return Scenario(name=f"nuscenes-{name}", dt=config.dt, time_limit=config.time_limit, start=start, goal=goal,
                    speed=speed, radius=config.ego_radius, area=rect, boundaries=rings, objects=objects,
                    padding=config.padding, meta=meta), ""


def load_nuscenes(data_root: str | os.PathLike | None = None, scenes: str | Iterable[str] | None = None,
                  nusc: NuScenes | None = None, **options) -> ScenarioList:
    """Every nuScenes scene (or the named ``scenes``) as a scenario.

    Parameters
    ----------
    data_root : path, optional
        Data root holding ``nuscenes/`` (see :func:`topochannel.datasets.root.resolve_data_root`).
    scenes : str or list of str, optional
        Scene names (``"scene-0103"``); default all.
    nusc : NuScenes, optional
        An already loaded devkit object (saves the table load).
    **options
        Fields of :class:`NuScenesConfig`.

    Returns
    -------
    ScenarioList
        Scenarios in table order; scenes that give no task are in ``.skipped`` with the reason.

    Raises
    ------
    InvalidConfigError
        For an option that is not a field of :class:`NuScenesConfig`, or a value out of range.
    DataNotFoundError
        As :func:`open_nuscenes` (where ``nusc`` is not given) and :func:`drivable_area`.
    UnknownSceneError
        For a wanted scene the tables do not hold.
    DatasetError
        As :func:`open_nuscenes` and :func:`scene_scenario`, and for a scene whose tables do not join.
    InvalidSceneError
        As :func:`scene_scenario`.
    """
    config = NuScenesConfig.from_options(**options)
    if nusc is None:
        nusc = open_nuscenes(data_root, config.version)
    names = select_scenes(scene_names(nusc), scenes, "nuscenes")
    out = ScenarioList()
    cache: dict = {}
    for name in names:
        try:
            sc, why = scene_scenario(nusc, name, config, data_root, cache)
        except TopochannelError:  # InvalidSceneError is a ValueError too, and names its field itself
            raise
        except (KeyError, TypeError, IndexError, ValueError, AttributeError) as exc:
            # Tables the devkit loaded but whose records do not join (an ego pose or a sample a record names is
            # not there) or hold values of other types (a rotation of one number, a translation of text, a
            # category's name that is no str): the scene's data, not the code, is at fault.
            raise DatasetError(f"nuScenes scene {name!r}: its tables do not join ({type(exc).__name__}: "
                               f"{exc})") from None
        if sc is None:
            out.skipped[name] = why
        else:
            out.append(sc)
    return out
