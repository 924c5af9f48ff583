"""The geometry of benchmarks/check_walls.py, whose counts docs/design.md quotes: walls that meet, and a point
stepping across a moving wall, by hand."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parents[1] / "benchmarks"))
check_walls = pytest.importorskip("check_walls", reason="benchmarks/check_walls.py is not beside the tests")

P = np.array([[0.0, 0.0], [2.0, 2.0], [0.0, 2.0], [2.0, 0.0], [1.0, 1.0], [3.0, 3.0], [5.0, 0.0], [6.0, 0.0]])


@pytest.mark.parametrize("walls, want", [
    ([[0, 1], [2, 3]], 1),  # an X: the diagonals of a square cross at (1, 1)
    ([[0, 1], [1, 5]], 0),  # a chain: they share node 1
    ([[0, 1], [2, 4]], 1),  # one ends on the other's middle, at node 4, which is not the other's
    ([[0, 1], [6, 7]], 0),  # apart
    ([[0, 3], [6, 7]], 0),  # on one line, apart
    ([[0, 6], [3, 7]], 1),  # on one line, overlapping from x = 2 to 5
    ([[0, 1]], 0),
])
def test_walls_meeting_away_from_their_nodes_by_hand(walls, want):
    assert check_walls.walls_meeting(P, np.array(walls)) == want


def _across(a0, b0, a1, b1, r0, r1):
    return bool(check_walls.steps_across(*(np.atleast_2d(np.asarray(x, float)) for x in (a0, b0, a1, b1)),
                                         np.asarray(r0, float), np.asarray(r1, float))[0])


def test_a_point_steps_across_a_still_wall_only_within_its_length():
    wall = ([0, 0], [2, 0], [0, 0], [2, 0])
    assert _across(*wall, [1, 1], [1, -1])
    assert _across(*wall, [1.9, -0.5], [0.1, 0.5])
    assert not _across(*wall, [3, 1], [3, -1])  # crosses the wall's line, beyond its end
    assert not _across(*wall, [1, 1], [1, 0.1])  # comes near and stays on its side
    assert _across(*wall, [1, 1], [1, 0])  # ends on it: counts
    assert not _across(*wall, [1, 0], [1, 1])  # starts on it: does not


def test_a_moving_wall_crosses_a_point_it_sweeps_over_and_not_one_it_carries_along():
    assert _across([0, -1], [2, -1], [0, 1], [2, 1], [1, 0], [1, 0])  # the wall sweeps up over a still point
    assert not _across([0, -1], [2, -1], [0, 1], [2, 1], [3, 0], [3, 0])  # beside its path
    # Point and wall moving together: a piece fixed in space would cross the wall's first place, the point not.
    assert not _across([0, -1], [2, -1], [0, 1], [2, 1], [1, 0], [1, 2])
    # A wall that moves along its own line past a point beside it: no change of side.
    assert not _across([0, 0], [2, 0], [4, 0], [6, 0], [3, 0.5], [3, 0.5])
