"""Real-world data sets as scenarios: nuScenes (paper protocol), ETH/UCY and CITR crowds.

Sits at the edge with the file formats and the CLI; the core never imports it. ``docs/datasets.md`` documents each
loader's choices.
"""

from __future__ import annotations

import os

from ..errors import check_option
from .common import node_counts
from .root import (
    ENV_VAR,
    DataNotFoundError,
    DatasetError,
    ScenarioList,
    UnknownSceneError,
    dataset_dir,
    resolve_data_root,
)

__all__ = ["DATASETS", "load_dataset", "node_counts", "resolve_data_root", "dataset_dir", "ENV_VAR",
           "DatasetError", "DataNotFoundError", "UnknownSceneError", "ScenarioList"]

DATASETS = ("nuscenes", "ethucy", "citr")


def load_dataset(name: str, data_root: str | os.PathLike | None = None, **options) -> ScenarioList:
    """The scenarios of data set ``name`` under ``data_root``.

    Parameters
    ----------
    name : {"nuscenes", "ethucy", "citr"}
    data_root : path, optional
        See :func:`resolve_data_root`.
    **options
        ``scenes`` (names to load; default all) and the fields of the data set's config
        (:class:`~.nuscenes.NuScenesConfig`, :class:`~.ethucy.EthUcyConfig`, :class:`~.citr.CitrConfig`).

    Returns
    -------
    ScenarioList
        A list of :class:`~topochannel.scenario.Scenario`; ``.skipped`` names scenes that gave none and why.

    Raises
    ------
    InvalidConfigError
        For a data set not in :data:`DATASETS`, an option that is not one of its config's fields, or a value out of
        range.
    DataNotFoundError
        Where the data root, the data set's folder or a file it needs is missing.
    UnknownSceneError
        For a wanted scene the data set does not hold.
    DatasetError
        Where the files' content cannot be read as the data set (the message names the file, and the line where
        there is one); for nuScenes also where the ``nuscenes-devkit`` is not installed.
    InvalidSceneError
        From :class:`~topochannel.scenario.Scenario`, where options leave a task that is not a valid scenario (for
        example a time limit under one step).
    """
    check_option("dataset", name, DATASETS)
    if name == "nuscenes":
        from .nuscenes import load_nuscenes as load
    elif name == "ethucy":
        from .ethucy import load_ethucy as load
    else:
        from .citr import load_citr as load
    return load(data_root, **options)
