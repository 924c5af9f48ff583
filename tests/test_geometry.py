"""Segment crossings: by hand, and against the textbook case analysis in exact integers, degenerate cases included."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from topochannel.geometry import segments_cross


def test_segments_cross_by_hand():
    a, b = [0.0, 0.0], [4.0, 0.0]
    assert segments_cross(a, b, [2.0, -1.0], [2.0, 1.0])  # a proper crossing
    assert segments_cross(a, b, [4.0, 0.0], [5.0, 3.0])  # touching at an end
    assert segments_cross(a, b, [3.0, 0.0], [6.0, 0.0])  # collinear overlap
    assert not segments_cross(a, b, [5.0, 0.0], [6.0, 0.0])  # collinear, apart
    assert not segments_cross(a, b, [2.0, 1.0], [3.0, 2.0])  # apart
    # A point (a segment of no length) crosses only where it lies on the other: this one lies in the other's
    # bounding box off its line, which once counted as a crossing.
    assert not segments_cross([1.0, 1.0], [1.0, 1.0], [0.0, 0.0], [4.0, 2.0])
    assert not segments_cross([0.0, 0.0], [4.0, 2.0], [1.0, 1.0], [1.0, 1.0])
    assert segments_cross([2.0, 1.0], [2.0, 1.0], [0.0, 0.0], [4.0, 2.0])
    assert not segments_cross([5.0, 1.0], [5.0, 1.0], [5.0, 1.0 + 1e-9], [5.0, 1.0 + 1e-9])
    assert segments_cross([5.0, 1.0], [5.0, 1.0], [5.0, 1.0], [5.0, 1.0])


def _orient(a, b, c) -> int:
    v = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    return (v > 0) - (v < 0)


def _on(a, b, p) -> bool:
    """p on the closed segment a-b, given that the three are collinear."""
    return min(a[0], b[0]) <= p[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= p[1] <= max(a[1], b[1])


def _cross(p1, p2, q1, q2) -> bool:
    o1, o2, o3, o4 = _orient(p1, p2, q1), _orient(p1, p2, q2), _orient(q1, q2, p1), _orient(q1, q2, p2)
    if p1 == p2 and q1 == q2:
        return p1 == q1
    if p1 == p2:
        return o3 == 0 and _on(q1, q2, p1)
    if q1 == q2:
        return o1 == 0 and _on(p1, p2, q1)
    if o1 * o2 < 0 and o3 * o4 < 0:
        return True
    return ((o1 == 0 and _on(p1, p2, q1)) or (o2 == 0 and _on(p1, p2, q2)) or (o3 == 0 and _on(q1, q2, p1))
            or (o4 == 0 and _on(q1, q2, p2)))


point = st.tuples(st.integers(-3, 3), st.integers(-3, 3))


@settings(derandomize=True, max_examples=400, deadline=None)
@given(point, point, point, point)
def test_segments_cross_is_the_textbook_test_in_exact_integers(p1, p2, q1, q2):
    assert bool(segments_cross(*(np.array(v, dtype=float) for v in (p1, p2, q1, q2)))) == _cross(p1, p2, q1, q2)
