"""Segment crossings: by hand, and against the textbook case analysis in exact integers, degenerate cases included."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from topochannel.errors import QueryError
from topochannel.geometry import (
    covering_radius,
    dual_points,
    in_triangles,
    nearest_clear_points,
    polyline_length,
    segments_cross,
)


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


def test_the_public_functions_refuse_arrays_they_cannot_read_with_a_query_error():
    """Each was numpy's or Python's error (a reshape, a broadcast, ``len()`` of a number), or text or a flat list
    read as numbers: ``polyline_length([0, 1, 2])`` was 2 ** 0.5, the steps 1 and 1 taken as one (x, y) step."""
    tri = np.array([[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]])
    cases = [
        (lambda: polyline_length([0.0, 1.0, 2.0]), "xy must be the .K, 2. points"),
        (lambda: polyline_length([[0, 0, 0], [1, 1, 1]]), "xy must be the .K, 2. points"),
        (lambda: polyline_length([["0", "0"], ["1", "1"]]), "xy must be numbers, got text"),
        (lambda: polyline_length(None), "xy must be the .K, 2. points"),
        (lambda: polyline_length([[0, 0], [1]]), "xy cannot be read as numbers"),
        (lambda: in_triangles(np.zeros((2, 2)), [0.0, 0.0]), "tri must be .T, 3, 2. triangles"),
        (lambda: in_triangles(tri.astype(str), [0.1, 0.1]), "tri must be numbers, got text"),
        (lambda: in_triangles(tri, [0.0, 0.0, 0.0]), "p must be one point"),
        (lambda: in_triangles(tri, [0.1, 0.1], tol="x"), "tol='x' must be a finite number"),
        (lambda: in_triangles(tri, [0.1, 0.1], tol=math.nan), "tol=nan must be a finite number"),
        (lambda: nearest_clear_points(np.zeros(6), 0.1, [0.0, 0.0]), "tri must be .T, 3, 2. triangles"),
        (lambda: nearest_clear_points(tri, [0.1, 0.1], [0.0, 0.0]), r"clearances must be \(1, 3\)"),
        (lambda: nearest_clear_points(tri, "0.1", [0.0, 0.0]), "clearances must be numbers, got text"),
        (lambda: dual_points(tri.astype(str), 0.1, [0.0, 0.0]), "tri must be numbers, got text"),
        (lambda: covering_radius(np.zeros((2, 2))), "tri must be .T, 3, 2. triangles"),
        (lambda: covering_radius(tri + 1j), "tri must be real numbers"),
        (lambda: segments_cross(["0", "0"], [1, 1], [0, 1], [1, 0]), "p1 must be numbers, got text"),
        (lambda: segments_cross(np.zeros((2, 2)), np.ones((3, 2)), [0, 1], [1, 0]), "must broadcast together"),
        (lambda: segments_cross([0], [1], [0], [1]), r"must be points \(\.\.\., 2\)"),
    ]
    for call, words in cases:
        with pytest.raises(QueryError, match=words):
            call()
    # what they took, they still take: one triangle (3, 2), a polyline of no point, arrays of triangles
    assert in_triangles(tri[0], [0.1, 0.1]).tolist() == [True]
    assert polyline_length([]) == 0.0 and polyline_length([[0, 0], [3, 4]]) == 5.0
    assert covering_radius(tri).shape == (1,) and segments_cross([0, 0], [1, 1], [0, 1], [1, 0])
