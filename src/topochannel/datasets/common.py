"""Helpers the data-set loaders share: travelled length, node counts, file-safe names."""

from __future__ import annotations

import contextlib
import re
from dataclasses import fields, replace
from typing import TYPE_CHECKING

import numpy as np

from ..config import MAX_COUNT, ascii_float, is_finite_number
from ..errors import InvalidConfigError
from ..geometry import polyline_length as path_length
from ..scenario import Scenario
from ..scene import DYNAMIC, STATIC, VIRTUAL
from .root import DatasetError

if TYPE_CHECKING:
    import os
    from collections.abc import Iterator
    from typing import Self

__all__ = ["path_length", "node_counts", "safe_name", "grow_box"]


def grow_box(points: np.ndarray, margin: float) -> np.ndarray:
    """The bounding box (xmin, ymin, xmax, ymax) of ``points`` (K, 2), grown by ``margin`` m on every side.

    Parameters
    ----------
    points : (K, 2) array_like, m
        At least one point; any shape whose values read as (x, y) pairs is taken as (K, 2).
    margin : float, m
        Added on every side (a negative one shrinks the box).

    Returns
    -------
    (4,) ndarray, m
        ``xmin - margin, ymin - margin, xmax + margin, ymax + margin``.

    Raises
    ------
    ValueError
        For no points (numpy's: a minimum of nothing).
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    return np.concatenate([p.min(axis=0) - margin, p.max(axis=0) + margin])


def node_counts(scenario: Scenario, t: float = 0.0) -> dict:
    """How many nodes the planner sees in ``scenario`` at ``t`` s.

    Parameters
    ----------
    scenario : Scenario
    t : float, s
        Scenario time of the scene counted.

    Returns
    -------
    dict
        ``scenario`` (its name), ``nodes`` (all scene nodes), ``objects`` (objects in the scenario), ``present``
        (those in the scene at ``t``: :meth:`Scenario.present`), ``object_nodes`` (nodes on the present objects: one
        per disc, the footprint's nodes per box), ``static``, ``dynamic`` and ``virtual`` node counts; all but the
        name are int.

    Raises
    ------
    InvalidSceneError
        Where the scene at ``t`` has no node (no object present, no boundaries), as :meth:`Scenario.scene_at`.
    DatasetError
        For a ``scenario`` that is no Scenario.
    """
    if not isinstance(scenario, Scenario):
        raise DatasetError(f"scenario must be a topochannel Scenario, got {type(scenario).__name__}")
    view = scenario.scene_at(t)
    counts = np.bincount(view.scene.kind_codes, minlength=3)
    return {
        "scenario": scenario.name,
        "nodes": int(view.scene.n),
        "objects": len(scenario.objects),
        "present": int(scenario.present(t).sum()),
        "object_nodes": int(counts[STATIC] + counts[DYNAMIC]),
        "static": int(counts[STATIC]),
        "dynamic": int(counts[DYNAMIC]),
        "virtual": int(counts[VIRTUAL]),
    }


def safe_name(text: str) -> str:
    """``text`` with every run of characters other than letters, digits, ``.``, ``_`` and ``-`` replaced by ``-``.

    Parameters
    ----------
    text : str
        A scene, clip or object name.

    Returns
    -------
    str
        The replaced text with leading and trailing ``-`` removed (ASCII letters and digits only; empty where
        ``text`` has none of the kept characters).
    """
    return re.sub(r"[^A-Za-z0-9._-]+", "-", text).strip("-")


MAX_COORD = 1e6  # m: a recorded position past it is no scene of people or a street (ETH/UCY, CITR)
MAX_FRAME = 1e9  # frame numbers at most (over a year at 25 fps)


MIN_FPS, MAX_FPS = 0.01, 10_000.0  # 1/s: the frame rates LoaderConfig takes


def read_number(text: object) -> float:
    """A recorded value written in ASCII decimal (``-1.5``, ``2e3``; ``nan`` and ``inf`` too, which the readers
    then refuse as not finite), as a float.

    Parameters
    ----------
    text : str
        One field of a recording, blanks around it allowed.

    Returns
    -------
    float

    Raises
    ------
    ValueError
        For anything else: Python's ``float`` also reads ``1_0`` as 10 and other scripts' digits, which no
        recording writes; None (a CSV row short of the field) too.
    """
    try:
        if isinstance(text, str):
            return ascii_float(text)
    except ValueError:
        pass
    raise ValueError(f"{text!r} is not a decimal number")


def check_fps(fps: object) -> float:
    """``fps`` (frames per second of a recording's frame numbers) as a float, or :class:`InvalidConfigError`.

    Parameters
    ----------
    fps : float, 1/s
        A real number from :data:`MIN_FPS` to :data:`MAX_FPS`, as the loaders' options take it.

    Returns
    -------
    float, 1/s

    Raises
    ------
    InvalidConfigError
        For text, a bool, NaN, 0, a negative rate or one out of that range (times would be inf, NaN or negative).
    """
    if not (is_finite_number(fps) and MIN_FPS <= fps <= MAX_FPS):
        raise InvalidConfigError(f"fps={fps!r} must be a number of frames per second from {MIN_FPS:g} to "
                                 f"{MAX_FPS:g}")
    return float(fps)


def check_sample(where: str, frame: float, x: float, y: float, text: object) -> None:
    """Refuse a recorded sample (``where``: file and line) whose frame or position no recording has.

    Parameters
    ----------
    where : str
        File and line of the sample (``"path:12"``), the start of the message.
    frame : float, dimensionless
        Frame number; refused below 0 (``t = frame / fps`` counts from the recording's start) or past
        :data:`MAX_FRAME`.
    x, y : float, m
        Recorded position; refused past :data:`MAX_COORD` in size.
    text : object
        The sample as read, shown in the message (formatted with ``str``).

    Returns
    -------
    None

    Raises
    ------
    DatasetError
        For a frame or a coordinate past its bound, or one that is NaN; for a negative frame (was taken).
    """
    if frame < 0:
        raise DatasetError(f"{where}: a frame number must be >= 0, got {text}")
    if not (abs(frame) <= MAX_FRAME and abs(x) <= MAX_COORD and abs(y) <= MAX_COORD):
        raise DatasetError(f"{where}: a frame past {MAX_FRAME:g} or a coordinate past {MAX_COORD:g} m is no "
                           f"recording of a street, got {text}")


def check_frames(path: str | os.PathLike, who: str, frames: np.ndarray) -> None:
    """Refuse a track whose sorted ``frames`` hold one frame twice, naming the file, ``who`` and the frame.

    Parameters
    ----------
    path : path
        The file the track was read from (named in the message only).
    who : str
        The object, for the message (``"pedestrian 3"``).
    frames : (S,) ndarray, dimensionless
        The track's frame numbers, sorted.

    Returns
    -------
    None

    Raises
    ------
    DatasetError
        For two equal neighbours in ``frames``, naming the first such frame.
    """
    twice = frames[1:] == frames[:-1]
    if twice.any():
        raise DatasetError(f"{path}: {who} appears twice in frame {frames[1:][twice][0]:g}")


@contextlib.contextmanager
def not_text(path: str | os.PathLike) -> Iterator[None]:
    """Turn a file's undecodable bytes into a :class:`DatasetError` naming it (Python's error names no file).

    Parameters
    ----------
    path : path
        The file read in the ``with`` block (named in the message only).

    Returns
    -------
    context manager
        ``with not_text(path): ...`` runs the block; other exceptions pass unchanged.

    Raises
    ------
    DatasetError
        In place of a :class:`UnicodeDecodeError` raised in the block.
    """
    try:
        yield
    except UnicodeDecodeError as exc:
        # The reader's offset counts from its last chunk, not the file's start: the reason alone.
        raise DatasetError(f"{path}: not UTF-8 text ({exc.reason})") from None


class LoaderConfig:
    """Shared checks of the loaders' option dataclasses.

    A subclass is a frozen dataclass that sets ``NAME`` (the data set), ``POSITIVE`` (fields that must be > 0),
    ``WHOLE`` (fields that must be whole numbers) and ``AT_MOST`` (field: the largest value it may take). A bool
    field must be a bool and a str field a str; every other field must be a finite number >= 0.
    """

    NAME = ""
    POSITIVE: tuple = ()
    WHOLE: tuple = ()
    AT_MOST: dict = {"fps": MAX_FPS}  # 1/s: past it, frame numbers read as times of nothing a recording holds

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(f.default, bool):
                if not isinstance(v, bool):
                    raise InvalidConfigError(f"{self.NAME} option {f.name}={v!r} must be true or false")
                continue
            if isinstance(f.default, str):
                if not isinstance(v, str):
                    raise InvalidConfigError(f"{self.NAME} option {f.name}={v!r} must be a string")
                continue
            positive = f.name in self.POSITIVE
            if not is_finite_number(v) or v < 0 or (positive and v == 0):
                raise InvalidConfigError(f"{self.NAME} option {f.name}={v!r} must be a finite number "
                                         f"{'>' if positive else '>='} 0")
            if f.name in self.WHOLE and int(v) != v:
                raise InvalidConfigError(f"{self.NAME} option {f.name}={v!r} must be a whole number")
            if f.name in self.WHOLE and v > MAX_COUNT:
                raise InvalidConfigError(f"{self.NAME} option {f.name}={v!r} must be at most 2**62")
            if f.name in self.AT_MOST and v > self.AT_MOST[f.name]:
                raise InvalidConfigError(f"{self.NAME} option {f.name}={v!r} must be at most {self.AT_MOST[f.name]:g}")
            if f.name == "fps" and v < MIN_FPS:
                raise InvalidConfigError(f"{self.NAME} option fps={v!r} must be at least 0.01 frames per second")

    @classmethod
    def from_options(cls, **options) -> Self:
        """The default config with ``options`` applied; an unknown option raises an error listing the valid ones.

        Parameters
        ----------
        **options
            Field values by field name, each in the field's unit.

        Returns
        -------
        LoaderConfig
            An instance of ``cls``.

        Raises
        ------
        InvalidConfigError
            For an option that is not a field (the message lists the valid ones), or a value the field refuses.
        """
        valid = [f.name for f in fields(cls)]
        unknown = sorted(set(options) - set(valid))
        if unknown:
            raise InvalidConfigError(f"unknown {cls.NAME} option(s) {unknown}; valid: {valid}")
        return replace(cls(), **options)
