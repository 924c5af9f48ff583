"""Hand-built scenes and exact oracles shared by several test files."""

from fractions import Fraction

import numpy as np

import topochannel as tc
from topochannel.predicates import incircle, orient2d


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


def mesh_triangles(mesh) -> set:
    """The mesh's triangles as sorted node-id triples."""
    return row_triangles(mesh.simplices)


def row_triangles(simplices) -> set:
    """The triangles of (T, 3) rows as sorted node-id triples, whichever rows hold them."""
    return set(map(tuple, np.sort(np.asarray(simplices), axis=1).tolist()))


def check_valid_mesh(mesh, points=None) -> None:
    """Counter-clockwise, lowest node first, neighbours symmetric and across the right edge, every node in a
    triangle, the boundary edges the convex hull's (every node on or left of each) and as many triangles as a
    triangulation of the hull has, every interior edge Delaunay (exact sign) at ``points`` (default the mesh's),
    and where its four nodes are co-circular, the diagonal that avoids the highest node id of the four."""
    s, n, p = mesh.simplices, mesh.neighbors, mesh.points if points is None else points
    assert np.all(orient2d(p[s[:, 0]], p[s[:, 1]], p[s[:, 2]]) > 0)
    assert np.array_equal(np.unique(s), np.arange(len(p)))
    t, i = np.nonzero(n < 0)
    hull_b, hull_c = s[t, (i + 1) % 3], s[t, (i + 2) % 3]
    assert len(s) == 2 * len(p) - 2 - len(t)
    for b, c in zip(hull_b, hull_c):
        assert np.all(orient2d(p[b], p[c], p) >= 0)
    assert np.all(s[:, 0] == s.min(axis=1))
    for t, i in zip(*np.nonzero(n >= 0)):
        assert t in n[n[t, i]]
        assert {s[t, (i + 1) % 3], s[t, (i + 2) % 3]} <= set(s[n[t, i]])  # neighbour i is across edge i
    opp = mesh.opposite
    t, i = np.nonzero(opp >= 0)
    sign = incircle(p[s[t, 0]], p[s[t, 1]], p[s[t, 2]], p[opp[t, i]])
    assert np.all(sign <= 0)
    ends = np.maximum(s[t, (i + 1) % 3], s[t, (i + 2) % 3])
    assert np.all(ends[sign == 0] < np.maximum(s[t, i], opp[t, i])[sign == 0])


def _det(m):
    if len(m) == 1:
        return m[0][0]
    return sum((-1) ** j * m[0][j] * _det([row[:j] + row[j + 1:] for row in m[1:]]) for j in range(len(m)))


def exact_incircle(a, b, c, d) -> int:
    """Sign of the 4x4 lifted determinant [x, y, x^2 + y^2, 1] in rationals (positive: d inside ccw abc)."""
    rows = []
    for p in (a, b, c, d):
        x, y = Fraction(float(p[0])), Fraction(float(p[1]))
        rows.append([x, y, x * x + y * y, Fraction(1)])
    det = _det(rows)
    return (det > 0) - (det < 0)
