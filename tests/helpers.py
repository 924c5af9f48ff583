"""Hand-built scenes shared by several test files."""

import numpy as np

import topochannel as tc


def gate_scene(opening: bool):
    """A column of posts on x = 10 with two gates; see tests/test_search.py for the layout and its timings.

    Returns scene, ego, goal.
    """
    lo_top, up_bot, s = (-0.5, 0.5, 0.25) if opening else (-1.5, 1.5, -0.25)
    lower = [(10.0, y) for y in np.arange(lo_top, -12.01, -1.0)]
    upper = [(10.0, y) for y in np.arange(up_bot, 6.01, 1.0)]
    top = [(10.0, y) for y in np.arange(9.0, 12.01, 1.0)]
    pos = np.array(lower + upper + top)
    vel = np.zeros_like(pos)
    vel[: len(lower), 1] = -s
    vel[len(lower): len(lower) + len(upper), 1] = s
    kinds = ["dynamic"] * (len(lower) + len(upper)) + ["static"] * len(top)
    scene = tc.Scene(pos, vel, np.zeros(len(pos)), kinds, area=[-2, -15, 22, 15])
    return scene, tc.Ego([0.0, 0.0], 2.0, 0.5), np.array([20.0, 0.0])
