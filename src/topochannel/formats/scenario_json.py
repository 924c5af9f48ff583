"""Scenario files: JSON, versioned, validated field by field.

A malformed file raises :class:`ScenarioFormatError` naming the JSON path of the first bad field, for example
``objects[3].x[7]: must be a finite number, got "NaN"``. The format is documented in ``docs/scenario-format.md``.
"""

from __future__ import annotations

import json
import math
import os
import reprlib
from pathlib import Path

import numpy as np

from ..config import is_whole_number
from ..errors import InvalidSceneError, TopochannelError
from ..scenario import MAX_OBJECTS, MAX_SAMPLES, Scenario, Track

__all__ = ["FORMAT", "VERSION", "ScenarioFormatError", "load_scenario", "save_scenario", "scenario_from_dict",
           "scenario_to_dict"]

FORMAT = "topochannel.scenario"
VERSION = 1
MAX_BYTES = 1 << 30  # a file larger than 1 GiB is refused before it is read


class ScenarioFormatError(TopochannelError, ValueError):
    """A scenario file or dictionary that does not follow the format; ``path`` is the JSON path of the bad field."""

    def __init__(self, path: str, message: str, source: str | None = None):
        self.path = path
        prefix = f"{source}: " if source else ""
        super().__init__(f"{prefix}{path}: {message}")


def _shown(v) -> str:
    """``v`` as JSON for a message, or its type and repr where it is no JSON value (a numpy number, a set)."""
    try:
        return json.dumps(v)
    except (TypeError, ValueError, RecursionError):
        return f"{reprlib.repr(v)}, of type {type(v).__name__}"


def _num(v, path: str, positive: bool = False, non_negative: bool = False) -> float:
    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
        raise ScenarioFormatError(path, f"must be a finite number, got {_shown(v)}")
    try:
        f = float(v)
    except OverflowError:
        raise ScenarioFormatError(path, f"must be a finite number, got an integer of {int(v).bit_length()} bits") \
            from None
    if not math.isfinite(f):
        raise ScenarioFormatError(path, f"must be a finite number, got {v}")
    if positive and f <= 0:
        raise ScenarioFormatError(path, f"must be > 0, got {v}")
    if non_negative and f < 0:
        raise ScenarioFormatError(path, f"must be >= 0, got {v}")
    return f


def _list(v, path: str, min_len: int = 0, max_len: int | None = None) -> list:
    if not isinstance(v, list):
        raise ScenarioFormatError(path, f"must be a list, got {type(v).__name__}")
    if len(v) < min_len:
        raise ScenarioFormatError(path, f"needs at least {min_len} entries, got {len(v)}")
    if max_len is not None and len(v) > max_len:
        raise ScenarioFormatError(path, f"has {len(v)} entries, more than the {max_len} allowed")
    return v


def _numbers(v, path: str, n: int | None = None) -> np.ndarray:
    v = _list(v, path, max_len=MAX_SAMPLES)
    if n is not None and len(v) != n:
        raise ScenarioFormatError(path, f"must have {n} entries (one per time sample), got {len(v)}")
    return np.array([_num(x, f"{path}[{i}]") for i, x in enumerate(v)], dtype=float)


def _point(v, path: str) -> np.ndarray:
    v = _list(v, path)
    if len(v) != 2:
        raise ScenarioFormatError(path, f"must be a point [x, y], got {len(v)} values")
    return np.array([_num(v[0], f"{path}[0]"), _num(v[1], f"{path}[1]")])


def _get(d: dict, key: str, path: str):
    if key not in d:
        raise ScenarioFormatError(f"{path}.{key}" if path else key, "is missing")
    return d[key]


_FIELDS = {
    "": ("format", "version", "name", "dt", "time_limit", "ego", "area", "padding", "boundaries", "objects", "meta"),
    "ego": ("start", "goal", "speed", "radius"),
    "object": ("id", "kind", "radius", "t", "x", "y", "length", "width", "yaw", "present_from", "present_until"),
}


def _known(d: dict, kind: str, path: str) -> None:
    """Refuse the first key of ``d`` that the format does not have (a misspelt one would be left out unread)."""
    valid = _FIELDS[kind]
    for key in d:
        if key not in valid:
            where = f"{path}.{key}" if path else str(key)
            raise ScenarioFormatError(where, f"is not a field of the format; valid: {', '.join(valid)}")


def _no_twice(pairs: list) -> dict:
    """A JSON object as a dict, refusing a key it has twice (json keeps the last one, silently)."""
    d = dict(pairs)
    if len(d) != len(pairs):
        seen = set()
        for key, _ in pairs:
            if key in seen:
                raise _TwiceError(key)
            seen.add(key)
    return d


class _TwiceError(ValueError):
    pass


def _str(v, path: str) -> str:
    if not isinstance(v, str):
        raise ScenarioFormatError(path, f"must be a string, got {_shown(v)}")
    return v


def scenario_from_dict(d: dict, source: str | None = None) -> Scenario:
    """Build a :class:`Scenario` from the parsed JSON of a scenario file.

    Parameters
    ----------
    d : dict
        The file's top-level JSON object (anything else is refused); lengths in m, times in s, speeds in m/s, as
        ``docs/scenario-format.md`` gives them.
    source : str, optional
        The file's name, put before the JSON path in an error's message.

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioFormatError
        Naming the JSON path of the first field that is missing, of the wrong type, out of range, or inconsistent.
    """
    try:
        return _from_dict(d)
    except ScenarioFormatError as exc:
        if source:
            raise ScenarioFormatError(exc.path, str(exc).split(": ", 1)[1], source) from None
        raise


def _from_dict(d) -> Scenario:
    if not isinstance(d, dict):
        raise ScenarioFormatError("$", f"must be a JSON object, got {type(d).__name__}")
    _known(d, "", "")
    fmt = _get(d, "format", "")
    if fmt != FORMAT:
        raise ScenarioFormatError("format", f"must be {FORMAT!r}, got {_shown(fmt)}")
    version = _get(d, "version", "")
    if not is_whole_number(version) or version != VERSION:
        raise ScenarioFormatError("version", f"version {_shown(version)} is not supported (this reads {VERSION})")
    name = _str(_get(d, "name", ""), "name")
    dt = _num(_get(d, "dt", ""), "dt", positive=True)
    limit = _num(_get(d, "time_limit", ""), "time_limit", positive=True)
    ego = _get(d, "ego", "")
    if not isinstance(ego, dict):
        raise ScenarioFormatError("ego", "must be an object")
    _known(ego, "ego", "ego")
    start = _point(_get(ego, "start", "ego"), "ego.start")
    goal = _point(_get(ego, "goal", "ego"), "ego.goal")
    speed = _num(_get(ego, "speed", "ego"), "ego.speed", positive=True)
    radius = _num(_get(ego, "radius", "ego"), "ego.radius", non_negative=True)
    area_v = _list(_get(d, "area", ""), "area")
    if len(area_v) != 4:
        raise ScenarioFormatError("area", f"must be [xmin, ymin, xmax, ymax], got {len(area_v)} values")
    area = np.array([_num(v, f"area[{i}]") for i, v in enumerate(area_v)])
    if not (area[0] < area[2] and area[1] < area[3]):
        raise ScenarioFormatError("area", f"needs xmin < xmax and ymin < ymax, got {area.tolist()}")
    bounds = []
    for i, line in enumerate(_list(d.get("boundaries", []), "boundaries")):
        pts = _list(line, f"boundaries[{i}]", min_len=2, max_len=MAX_SAMPLES)
        bounds.append(np.array([_point(p, f"boundaries[{i}][{j}]") for j, p in enumerate(pts)]))
    objects = []
    for i, o in enumerate(_list(d.get("objects", []), "objects", max_len=MAX_OBJECTS)):
        p = f"objects[{i}]"
        if not isinstance(o, dict):
            raise ScenarioFormatError(p, "must be an object")
        _known(o, "object", p)
        oid = _str(_get(o, "id", p), f"{p}.id")
        kind = _str(o.get("kind", "dynamic"), f"{p}.kind")
        if kind not in ("static", "dynamic"):
            raise ScenarioFormatError(f"{p}.kind", f"must be 'static' or 'dynamic', got {kind!r}")
        r = _num(o.get("radius", 0.3), f"{p}.radius", non_negative=True)
        t = _numbers(_get(o, "t", p), f"{p}.t")
        if len(t) == 0:
            raise ScenarioFormatError(f"{p}.t", "needs at least one sample")
        bad = np.flatnonzero(t[1:] <= t[:-1])  # not np.diff: from -1e308 to 1e308 s it overflows, with a warning
        if len(bad):
            raise ScenarioFormatError(f"{p}.t[{bad[0] + 1}]", "times must increase strictly")
        x = _numbers(_get(o, "x", p), f"{p}.x", len(t))
        y = _numbers(_get(o, "y", p), f"{p}.y", len(t))
        has_box = "length" in o or "width" in o
        length = width = yaw = None
        if has_box:
            length = _num(_get(o, "length", p), f"{p}.length", positive=True)
            width = _num(_get(o, "width", p), f"{p}.width", positive=True)
        if "yaw" in o:
            yaw = _numbers(o["yaw"], f"{p}.yaw", len(t))
        # Left out: unbounded (the object is there before, or after, whatever its samples say).
        bounds_in_time = {k: _num(o[k], f"{p}.{k}") for k in ("present_from", "present_until") if k in o}
        try:
            objects.append(Track(oid, kind, r, t, np.column_stack([x, y]), length, width, yaw, **bounds_in_time))
        except InvalidSceneError as exc:  # its field is named by the object's id: objects['p0'].t
            field = p + exc.field.removeprefix(f"objects[{oid!r}]")
            raise ScenarioFormatError(field if exc.index is None else f"{field}[{exc.index}]", exc.message) from None
    ids = [o.id for o in objects]
    if len(set(ids)) != len(ids):
        j = next(k for k, v in enumerate(ids) if ids.index(v) != k)
        raise ScenarioFormatError(f"objects[{j}].id", f"{ids[j]!r} is used by an earlier object too")
    meta = d.get("meta", {})
    if not isinstance(meta, dict):
        raise ScenarioFormatError("meta", "must be an object")
    padding = _num(d.get("padding", 0.2), "padding", non_negative=True)
    try:
        return Scenario(name, dt, limit, start, goal, speed, radius, area, bounds, objects, padding, meta)
    except InvalidSceneError as exc:
        field = exc.field if exc.index is None else f"{exc.field}[{exc.index}]"
        raise ScenarioFormatError(field, exc.message) from None


def scenario_to_dict(s: Scenario) -> dict:
    """The JSON-ready dictionary of a scenario (the inverse of :func:`scenario_from_dict`).

    Parameters
    ----------
    s : Scenario

    Returns
    -------
    dict
        ``format``, ``version``, ``name``, ``dt`` (s), ``time_limit`` (s), ``ego`` (``start``, ``goal`` in m,
        ``speed`` in m/s, ``radius`` in m), ``area``, ``padding`` and ``boundaries`` (m), ``objects`` and ``meta``
        (a shallow copy of the scenario's). Numbers are Python floats and lists; an object's ``present_from`` and
        ``present_until`` are there only where finite, and ``length``, ``width``, ``yaw`` only where it has them.

    Raises
    ------
    ScenarioFormatError
        For an ``s`` that is not a :class:`~topochannel.scenario.Scenario` (a dict of the file's form, say; was
        Python's AttributeError).
    """
    if not isinstance(s, Scenario):
        raise ScenarioFormatError("$", f"scenario_to_dict takes a Scenario, got {type(s).__name__}")
    objects = []
    for o in s.objects:
        od = {"id": o.id, "kind": o.kind, "radius": float(o.radius), "t": o.t.tolist(),
              "x": o.xy[:, 0].tolist(), "y": o.xy[:, 1].tolist()}
        if o.is_box:
            od["length"], od["width"] = float(o.length), float(o.width)
        if o.yaw is not None:
            od["yaw"] = o.yaw.tolist()
        for k in ("present_from", "present_until"):
            if math.isfinite(getattr(o, k)):
                od[k] = getattr(o, k)
        objects.append(od)
    return {
        "format": FORMAT,
        "version": VERSION,
        "name": s.name,
        "dt": float(s.dt),
        "time_limit": float(s.time_limit),
        "ego": {"start": s.start.tolist(), "goal": s.goal.tolist(), "speed": float(s.speed),
                "radius": float(s.radius)},
        "area": s.area.tolist(),
        "padding": float(s.padding),
        "boundaries": [np.asarray(b, dtype=float).tolist() for b in s.boundaries],
        "objects": objects,
        "meta": dict(s.meta),
    }


def _json_int(text: str) -> int | float:
    return int(text) if len(text) <= 20 else float(text)


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file.

    Parameters
    ----------
    path : path
        A UTF-8 JSON file in the format of ``docs/scenario-format.md``.

    Returns
    -------
    Scenario

    Raises
    ------
    ScenarioFormatError
        For invalid JSON or an invalid field (the message names the file and the JSON path); also for a file that
        is not UTF-8 text, a key given twice in one object, nesting too deep to read, a path that is not a regular
        file (a pipe or a device, which could block or never end), a file over :data:`MAX_BYTES`, or a ``path``
        that is not a str or a path (None, say).
    FileNotFoundError
        When the file does not exist.
    OSError
        When it cannot be read otherwise (a folder, no permission).
    """
    if not isinstance(path, (str, os.PathLike)):
        raise ScenarioFormatError("$", f"a scenario file's path must be a str or a path, got {type(path).__name__}")
    path = Path(path)
    if path.exists() and not path.is_dir():
        if not path.is_file():
            raise ScenarioFormatError("$", "not a regular file (a pipe or a device)", str(path))
        if path.stat().st_size > MAX_BYTES:
            raise ScenarioFormatError("$", f"larger than {MAX_BYTES >> 20} MiB: not read", str(path))
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioFormatError("$", f"not UTF-8 text (byte {exc.start}: {exc.reason})", str(path)) from None
    except OSError as exc:
        if exc.filename is None:  # a read that failed after the open ("[Errno 5]" of /proc/self/mem) names no file
            raise type(exc)(exc.errno, exc.strerror, str(path)) from None
        raise
    try:
        # NaN/Infinity stay strings and are refused by field; an integer of more digits than a float holds is read
        # as the float it rounds to (inf past 1e308), refused by field as well
        d = json.loads(text, parse_constant=lambda c: c, parse_int=_json_int, object_pairs_hook=_no_twice)
    except _TwiceError as exc:
        raise ScenarioFormatError("$", f"key {_shown(exc.args[0])} appears twice in one object (JSON would keep "
                                       "the last)", str(path)) from None
    except json.JSONDecodeError as exc:
        raise ScenarioFormatError("$", f"not valid JSON ({exc.msg} at line {exc.lineno} column {exc.colno})",
                                  str(path)) from None
    except RecursionError:
        raise ScenarioFormatError("$", "nested too deeply to read", str(path)) from None
    return scenario_from_dict(d, source=str(path))


def save_scenario(scenario: Scenario, path: str | Path) -> Path:
    """Write a scenario file (UTF-8 JSON); returns the path.

    The file's folder is created where it does not exist; a file there is replaced.

    Parameters
    ----------
    scenario : Scenario
    path : path

    Returns
    -------
    Path
        ``path``, as a :class:`~pathlib.Path`.

    Raises
    ------
    ScenarioFormatError
        For a ``scenario`` that is not a :class:`~topochannel.scenario.Scenario`, or a ``path`` that is not a str
        or a path (None, an int), before anything is written (were Python's AttributeError and TypeError).
        For a ``scenario.meta`` that strict JSON cannot hold: a non-finite float, a value that is not a dict, list,
        tuple, str, number, bool or None, or one nested past Python's recursion limit (were Python's
        ``ValueError``, ``TypeError`` and ``RecursionError``), before anything is written.
    OSError
        When the folder or the file cannot be written.
    """
    if not isinstance(scenario, Scenario):
        raise ScenarioFormatError("$", f"save_scenario takes a Scenario, got {type(scenario).__name__}")
    if not isinstance(path, (str, os.PathLike)):
        raise ScenarioFormatError("$", f"a scenario file's path must be a str or a path, got {type(path).__name__}")
    path = Path(path)
    try:
        text = json.dumps(scenario_to_dict(scenario), indent=1, allow_nan=False) + "\n"
    except (TypeError, ValueError, RecursionError) as exc:  # the rest of the dict is checked numbers and text
        raise ScenarioFormatError("meta", f"cannot be written as strict JSON ({str(exc)[:120] or type(exc).__name__})",
                                  str(path)) from None
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text, encoding="utf-8")
    return path
