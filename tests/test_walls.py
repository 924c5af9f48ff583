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


def test_wall_blocking_marks_the_diagonal_a_wall_crosses_and_refuses_rows_past_the_arrays():
    # Was: rows, keys and runs read unchecked by the compiled walk (ids past the points read whatever lay there).
    from topochannel.mesh import Mesh
    from topochannel.walls import wall_blocking

    pts = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.1], [0.0, 4.0]])
    mesh = Mesh(pts, np.zeros(4))
    simp, nbr = mesh.simplices, mesh.neighbors
    for wall in ([[1, 3]], [[0, 2]]):  # across the mesh's diagonal, or along it: that edge blocked, on both sides
        half, split = wall_blocking(pts, simp, nbr, np.array(wall), *wall_keys(wall, 4))
        assert np.array_equal(half, nbr >= 0) and not split.any()
    keys, pairs, first = wall_keys([[1, 3]], 4)
    far, lost = simp.copy(), nbr.copy()
    far[0, 0], lost[0, 0] = 4, 2
    for args, word in (((far, nbr, keys, pairs, first), r"simplices must be ids of the 4 nodes, in \[0, 4\)"),
                       ((simp, lost, keys, pairs, first), r"neighbors must be ids of the 2 triangles or -1"),
                       ((simp, nbr, keys + 1, pairs, first), "keys and pairs must be the walls without repeats"),
                       ((simp, nbr, keys * 1.0, pairs, first), "keys and pairs must be the walls without repeats"),
                       ((simp, nbr, keys[:0], pairs, first), "keys and pairs must be the walls without repeats"),
                       ((simp, nbr, keys, pairs[:, ::-1], first), "keys and pairs must be the walls"),
                       ((simp, nbr, keys, pairs + 5, first), r"pairs must be ids of the 4 nodes"),
                       ((simp, nbr, keys, pairs, first[:-1]), r"first must be the runs of the keys")):
        with pytest.raises(MeshError, match=word):
            wall_blocking(pts, *args[:2], np.array([[1, 3]]), *args[2:])
    with pytest.raises(MeshError, match=r"points must be an \(M, 2\) array of finite numbers"):
        wall_blocking(pts * np.nan, simp, nbr, np.array([[1, 3]]), keys, pairs, first)
