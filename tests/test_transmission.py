"""Motion information transmission, equations (1) and (2), on small examples computed by hand."""

import math

import numpy as np
import pytest

from topochannel.transmission import projected_velocities, transmit


def _one(p_i, p_j, v_i, alpha=1.0, beta=1.0):
    return projected_velocities(np.array([p_i], float), np.array([p_j], float), np.array([v_i], float),
                                alpha, beta)[0]


def test_equation_one_by_hand():
    # Straight ahead at distance 1: theta = 0, gain = 1/(1+1) * (pi/2) * 1 = pi/4.
    assert _one((0, 0), (1, 0), (1, 0)) == pytest.approx([math.pi / 4, 0])
    # theta = pi/4 at distance sqrt 2: gain = 1/(sqrt2 + 1) * (pi/4) * cos(pi/4).
    g = 1 / (math.sqrt(2) + 1) * (math.pi / 4) * math.cos(math.pi / 4)
    assert _one((0, 0), (1, 1), (2, 0)) == pytest.approx([2 * g, 0])
    # alpha = 3 at distance 1: 3/4 * pi/2.
    assert _one((0, 0), (1, 0), (1, 0), alpha=3.0) == pytest.approx([0.75 * math.pi / 2, 0])
    # beta = 2 at theta = pi/4: (pi/4)^2.
    g2 = 1 / (math.sqrt(2) + 1) * (math.pi / 4) ** 2 * math.cos(math.pi / 4)
    assert _one((0, 0), (1, 1), (1, 0), beta=2.0) == pytest.approx([g2, 0])


@pytest.mark.parametrize("p_j", [(0, 1), (0, -1), (-1, 0), (-1, 0.2), (-1, -3)])
def test_perpendicular_or_behind_transmits_nothing(p_j):
    # theta >= pi/2: nothing is transmitted.
    assert np.all(_one((0, 0), p_j, (1, 0)) == 0.0)


def test_zero_velocity_or_coincident_points_transmit_nothing():
    assert np.all(_one((0, 0), (1, 0), (0, 0)) == 0.0)
    assert np.all(_one((0, 0), (0, 0), (1, 0)) == 0.0)


# Four nodes: i at the origin moving (1, 0); j ahead at (1, 0); k beside at (0, 1); l behind at (-1, 0);
# n at (3, 0) moving (-2, 0) towards j. Mesh edges: i-j, i-k, i-l, j-n.
PTS = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [3.0, 0.0]])
EDGES = np.array([[0, 1], [0, 2], [0, 3], [1, 4]])


def test_largest_incoming_wins_and_sideways_gets_nothing():
    vel = np.array([[1.0, 0.0], [0, 0], [0, 0], [0, 0], [-2.0, 0.0]])
    out = transmit(PTS, vel, EDGES, alpha=1.0, beta=1.0, hops=1)
    # j hears i: pi/4 * (1, 0) (0.785 m/s), and n: 1/(2+1) * pi/2 * (-2, 0) = (-pi/3, 0) (1.047 m/s): n wins.
    assert out.velocities[1] == pytest.approx([-math.pi / 3, 0])
    assert out.source[1] == 4
    assert np.all(out.velocities[2] == 0) and out.source[2] == 2  # theta = pi/2
    assert np.all(out.velocities[3] == 0) and out.source[3] == 3  # behind
    # Senders keep their own velocities (nothing moves ahead of them towards them fast enough).
    assert out.velocities[0] == pytest.approx([1, 0]) and out.velocities[4] == pytest.approx([-2, 0])
    assert out.received.tolist() == [False, True, False, False, False]


def test_node_already_faster_keeps_its_velocity():
    vel = np.array([[1.0, 0.0], [0.0, 1.1], [0, 0], [0, 0], [-2.0, 0.0]])
    out = transmit(PTS, vel, EDGES, alpha=1.0, beta=1.0, hops=1)
    assert out.velocities[1] == pytest.approx([0.0, 1.1])  # 1.1 > pi/3
    assert out.source[1] == 1
    vel[1] = (0.0, 1.0)  # 1.0 < pi/3: takes n's
    assert transmit(PTS, vel, EDGES, 1.0, 1.0, 1).velocities[1] == pytest.approx([-math.pi / 3, 0])


def test_hops_propagate_further():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    edges = np.array([[0, 1], [1, 2]])
    vel = np.array([[1.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    one = transmit(pts, vel, edges, 1.0, 1.0, hops=1)
    assert one.velocities[1] == pytest.approx([math.pi / 4, 0])
    assert np.all(one.velocities[2] == 0)
    two = transmit(pts, vel, edges, 1.0, 1.0, hops=2)
    assert two.velocities[1] == pytest.approx([math.pi / 4, 0])
    assert two.velocities[2] == pytest.approx([(math.pi / 4) ** 2, 0])
    assert two.source.tolist() == [0, 0, 0]  # node 2 carries node 0's motion
    zero = transmit(pts, vel, edges, 1.0, 1.0, hops=0)
    assert np.array_equal(zero.velocities, vel)


def test_alpha_and_beta_change_the_gain():
    pts = np.array([[0.0, 0.0], [1.0, 1.0]])
    edges = np.array([[0, 1]])
    vel = np.array([[1.0, 0.0], [0.0, 0.0]])
    base = transmit(pts, vel, edges, 1.0, 1.0).velocities[1, 0]
    far = transmit(pts, vel, edges, 3.0, 1.0).velocities[1, 0]
    sharp = transmit(pts, vel, edges, 1.0, 2.0).velocities[1, 0]
    d = math.sqrt(2)
    assert base == pytest.approx(1 / (d + 1) * (math.pi / 4) * math.cos(math.pi / 4))
    assert far == pytest.approx(3 / (d + 3) * (math.pi / 4) * math.cos(math.pi / 4))
    assert sharp == pytest.approx(1 / (d + 1) * (math.pi / 4) ** 2 * math.cos(math.pi / 4))
    assert far > base > sharp  # larger alpha reaches further; larger beta narrows the cone (pi/4 < 1)


def test_can_receive_mask():
    vel = np.array([[1.0, 0.0], [0, 0], [0, 0], [0, 0], [-2.0, 0.0]])
    mask = np.array([True, False, True, True, True])
    out = transmit(PTS, vel, EDGES, 1.0, 1.0, hops=1, can_receive=mask)
    assert np.all(out.velocities[1] == 0)
