"""Where the real data lives: the data root, its data-set folders, and the errors for what is missing.

A data root is a folder laid out like ``shared/data`` beside the project checkout: ``nuscenes/``, ``ethucy/`` and
``citr/`` inside. It is found, in this order, from an explicit ``--data-root`` argument, the environment variable
``TOPOCHANNEL_DATA_ROOT``, or the folder ``../shared/data`` relative to the current directory or to the repository
checkout, whichever exists first.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

from ..errors import InvalidConfigError, TopochannelError

__all__ = [
    "ENV_VAR",
    "DatasetError",
    "DataNotFoundError",
    "UnknownSceneError",
    "ScenarioList",
    "default_data_roots",
    "resolve_data_root",
    "dataset_dir",
    "select_scenes",
]

ENV_VAR = "TOPOCHANNEL_DATA_ROOT"


class DatasetError(TopochannelError, ValueError):
    """A data set's files are there but their content cannot be turned into scenarios."""


class DataNotFoundError(DatasetError):
    """A data root, a data-set folder or a file it needs does not exist."""


class UnknownSceneError(DatasetError):
    """A scene name that the data set does not hold."""


class ScenarioList(list):
    """A list of scenarios that also names the scenes that gave none, with the reason (``skipped``: name -> why)."""

    def __init__(self, items: Iterable = (), skipped: dict | None = None):
        super().__init__(items)
        self.skipped: dict[str, str] = dict(skipped or {})


def default_data_roots() -> list[Path]:
    """The places searched when neither an argument nor ``TOPOCHANNEL_DATA_ROOT`` names a data root.

    Returns
    -------
    list of Path
        ``../shared/data`` from the current directory, then from the repository checkout, resolved (absolute), in
        that order, each once; whether they exist is not checked.
    """
    repo = Path(__file__).resolve().parents[3]  # src/topochannel/datasets/root.py -> checkout
    places = [Path.cwd() / ".." / "shared" / "data", repo.parent / "shared" / "data"]
    out: list[Path] = []
    for p in places:
        p = p.resolve()
        if p not in out:
            out.append(p)
    return out


def resolve_data_root(data_root: str | os.PathLike | None = None) -> Path:
    """The data root to read from.

    Parameters
    ----------
    data_root : path, optional
        Explicit root; else ``$TOPOCHANNEL_DATA_ROOT``; else the first existing of :func:`default_data_roots`. An
        empty string, or an empty environment variable, counts as not given.

    Returns
    -------
    Path
        The root folder: the named one as given (not resolved), or the default place found.

    Raises
    ------
    DataNotFoundError
        If the named root is not a folder, or no default exists (the message lists the places tried).
    DatasetError
        For a ``data_root`` that is not None, a str or a path (a number was Python's TypeError).
    """
    if data_root is not None and not isinstance(data_root, (str, os.PathLike)):
        raise DatasetError(f"data_root must be a folder's path, a str or a path, got {type(data_root).__name__}")
    if data_root is not None and str(data_root) != "":
        root, origin = Path(data_root), "--data-root"
    elif os.environ.get(ENV_VAR):
        root, origin = Path(os.environ[ENV_VAR]), ENV_VAR
    else:
        tried = default_data_roots()
        for p in tried:
            if p.is_dir():
                return p
        raise DataNotFoundError(
            f"no data root: pass --data-root DIR or set {ENV_VAR}; none of the default places exists: "
            + ", ".join(str(p) for p in tried)
        )
    if not root.is_dir():
        raise DataNotFoundError(f"data root {str(root)!r} (from {origin}) is not a folder")
    return root


def dataset_dir(data_root: str | os.PathLike | None, name: str) -> Path:
    """The folder ``name`` inside the data root.

    Parameters
    ----------
    data_root : path or None
        As :func:`resolve_data_root` takes it.
    name : str
        The data set's folder (``"nuscenes"``, ``"ethucy"``, ``"citr"``).

    Returns
    -------
    Path
        ``<data root>/<name>``.

    Raises
    ------
    DataNotFoundError
        Naming the folder if it is absent, or as :func:`resolve_data_root` for the root.
    """
    root = resolve_data_root(data_root)
    d = root / name
    if not d.is_dir():
        raise DataNotFoundError(f"data root {str(root)!r} has no {name}/ folder (looked for {str(d)!r})")
    return d


def select_scenes(available: list[str], wanted: Iterable[str] | None, dataset: str) -> list[str]:
    """The scenes to load: all of ``available`` (in order) or the ``wanted`` ones, each checked to exist.

    Parameters
    ----------
    available : list of str
        The data set's scene names.
    wanted : str or iterable of str, optional
        One name, or names; default (None) all.
    dataset : str
        The data set's name, for the message.

    Returns
    -------
    list of str
        A copy of ``available``, or the ``wanted`` names in their own order.

    Raises
    ------
    UnknownSceneError
        Naming the first wanted scene not in ``available``, and listing those that are (or saying there are none).
    InvalidConfigError
        For a scene wanted twice (its scenarios would be written, or run, twice under one name); for ``wanted``
        that is not a str or an iterable of them (a number was Python's TypeError, bytes read as numbers).
    """
    if wanted is None:
        return list(available)
    if isinstance(wanted, (bytes, dict)) or not isinstance(wanted, (str, Iterable)):
        raise InvalidConfigError(f"{dataset} scenes must be a scene's name or a sequence of names, got "
                                 f"{type(wanted).__name__}")
    wanted = [wanted] if isinstance(wanted, str) else list(wanted)
    missing = [w for w in wanted if w not in available]
    if missing:
        raise UnknownSceneError(
            f"{dataset} has no scene {missing[0]!r}; its scenes are: {', '.join(available) or 'none'}"
        )
    twice = next((w for k, w in enumerate(wanted) if w in wanted[:k]), None)
    if twice is not None:
        raise InvalidConfigError(f"{dataset} scene {twice!r} is given twice")
    return wanted
