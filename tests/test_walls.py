"""Walls (:mod:`topochannel.walls`): bad input to its public functions is refused by name."""

import numpy as np
import pytest

from topochannel.errors import MeshError
from topochannel.walls import wall_keys


def test_wall_keys_refuses_node_ids_past_the_count():
    # Was: keys of other walls: [0, 99] among 5 nodes came out as the wall (19, 4).
    with pytest.raises(MeshError, match=r"walls must hold ids of the 5 nodes, in \[0, 5\), got 0\.\.99"):
        wall_keys([[0, 99]], 5)
    with pytest.raises(MeshError, match=r"walls must hold ids of the 5 nodes, in \[0, 5\), got -1\.\.2"):
        wall_keys([[2, -1]], 5)
    with pytest.raises(MeshError, match=r"walls must be a \(W, 2\) array of integer node ids"):
        wall_keys([[0.0, 1.5]], 5)
    with pytest.raises(MeshError, match=r"walls must be a \(W, 2\) array of integer node ids"):
        wall_keys([0, 1, 2], 5)
    for m in (-1, 2.0, "5", None, 2**40):
        with pytest.raises(MeshError, match="m must be a node count"):
            wall_keys([[0, 1]], m)
    keys, pairs, first = wall_keys(np.empty((0, 2)), 5)
    assert len(keys) == len(pairs) == 0 and first.tolist() == [0] * 6
    keys, pairs, first = wall_keys([[1, 0], [0, 1], [3, 4]], np.int64(5))
    assert keys.tolist() == [1, 19] and pairs.tolist() == [[0, 1], [3, 4]] and first.tolist() == [0, 1, 1, 1, 2, 2]
