"""Funnel: known shortest paths through hand-built L-shaped corridors, shrunk portals, failure statuses, and the
shortest path through planned channels by an independent oracle."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import Delaunay, QhullError

import topochannel as tc
from topochannel.errors import TopochannelError
from topochannel.examples import road_scene
from topochannel.funnel import funnel_path, shrink_portals, string_pull
from topochannel.geometry import in_triangles, segments_cross

from helpers import gate_scene

# An L-shaped corridor: east along 0 <= y <= 2 for 0 <= x <= 4, then north along 2 <= x <= 4 up to y = 6.
# Its inner corner is (2, 2). Portals (left, right as seen moving through), in order.
L_LEFT = np.array([[1.0, 2.0], [2.0, 2.0], [2.0, 2.0], [2.0, 2.0], [2.0, 4.0]])
L_RIGHT = np.array([[1.0, 0.0], [2.0, 0.0], [4.0, 0.0], [4.0, 2.0], [4.0, 4.0]])
START, GOAL = np.array([0.5, 1.0]), np.array([3.0, 5.5])


def test_l_corridor_left_turn_bends_at_inner_corner():
    path = string_pull(START, GOAL, L_LEFT, L_RIGHT)
    # The straight line start-goal reaches x = 2 at y = 3.7, outside the corridor: the path bends at (2, 2).
    assert np.allclose(path, [START, [2.0, 2.0], GOAL])


def _mirror(p):
    return np.asarray(p) * [1.0, -1.0]


def test_l_corridor_right_turn_mirrored():
    # Mirroring in y swaps left and right.
    path = string_pull(_mirror(START), _mirror(GOAL), _mirror(L_RIGHT), _mirror(L_LEFT))
    assert np.allclose(path, [_mirror(START), [2.0, -2.0], _mirror(GOAL)])


def test_straight_corridor_is_a_straight_line():
    left = np.array([[1.0, 1.0], [2.0, 1.0], [3.0, 1.0]])
    right = np.array([[1.0, -1.0], [2.0, -1.0], [3.0, -1.0]])
    assert np.allclose(string_pull([0, 0], [4, 0.5], left, right), [[0, 0], [4, 0.5]])
    assert np.allclose(string_pull([0, 0], [4, 0.5], np.empty((0, 2)), np.empty((0, 2))), [[0, 0], [4, 0.5]])


def test_zigzag_bends_on_both_sides():
    # Through x = 2 at 2 <= y <= 3, then through x = 4 at -1 <= y <= 1, to (6, 2): the path bends round the
    # right end (2, 2) of portal 0 and the left end (4, 1) of portal 1.
    left = np.array([[2.0, 3.0], [4.0, 1.0]])
    right = np.array([[2.0, 2.0], [4.0, -1.0]])
    path = string_pull([0.0, 0.0], [6.0, 2.0], left, right)
    assert np.allclose(path, [[0, 0], [2, 2], [4, 1], [6, 2]])


def test_shrunk_l_corridor_known_bends():
    clear = np.full(5, 0.5)
    res = funnel_path(START, GOAL, L_LEFT, L_RIGHT, clear, np.zeros(5))
    assert res.ok and res.narrow == -1
    s = 0.5 / np.sqrt(2)
    # Hand-computed: the taut string keeps the shrunk left ends (1, 1.5), (2, 1.5), (2 + s, 2 - s), (2.5, 2),
    # (2.5, 4) on its left; it bends at the second, third and fourth.
    assert np.allclose(res.path, [START, [2.0, 1.5], [2 + s, 2 - s], [2.5, 2.0], GOAL])
    sl, sr, _ = shrink_portals(L_LEFT, L_RIGHT, clear, np.zeros(5))
    # The path crosses every shrunk portal.
    for a, b in zip(sl, sr):
        assert segments_cross(res.path[:-1], res.path[1:], a, b).any()


def test_shrink_portals_by_hand():
    left, right, slack = shrink_portals(np.array([[0.0, 2.0]]), np.array([[0.0, -2.0]]), np.array([0.5]),
                                        np.array([1.0]))
    assert np.allclose(left, [[0.0, 1.5]]) and np.allclose(right, [[0.0, -1.0]])
    assert slack[0] == pytest.approx(2.5)


def test_too_narrow_portal_fails_at_first_one():
    clear = np.array([0.2, 0.2, 0.2, 1.1, 1.1])  # portal 3 is 2 m long: 2 - 2.2 < 0, as is portal 4
    res = funnel_path(START, GOAL, L_LEFT, L_RIGHT, clear, clear)
    assert not res.ok and res.path is None and res.narrow == 3
    # Exactly as wide as needed is still passable.
    ok = funnel_path(START, GOAL, L_LEFT, L_RIGHT, np.full(5, 0.2), np.array([0.2, 0.2, 0.2, 1.8, 1.8]))
    assert ok.ok


@pytest.mark.parametrize("method", ["timed-astar", "channel-sequence"])
def test_plan_reports_funnel_failed_for_a_portal_too_narrow_now(method):
    # Gate A is 1 m wide now (the ego needs 1.4 m) but opens before the ego gets there, so the channel uses
    # it; the first segment is funnelled at the present positions, where it is too narrow.
    scene, ego, goal = gate_scene(opening=True)
    p = tc.plan(scene, ego, goal, method=method)
    assert p.status is tc.PlanStatus.FUNNEL_FAILED
    assert p.path is None and not p.ok
    assert "too narrow" in p.reason


def _string_pull_by_lists(start, goal, left, right):
    """The oracle: the simple stupid funnel on Python lists, one side tightened at a time."""
    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lefts = [tuple(start)] + [tuple(p) for p in left] + [tuple(goal)]
    rights = [tuple(start)] + [tuple(p) for p in right] + [tuple(goal)]
    path, apex, fl, fr = [tuple(start)], tuple(start), lefts[0], rights[0]
    apex_i = li = ri = 0
    i, steps = 1, 0
    while i < len(lefts):
        steps += 1
        if steps > 4 * len(lefts) ** 2 + 16:
            return None  # does not terminate
        pl, pr = lefts[i], rights[i]
        if cross(apex, fr, pr) >= 0:
            if apex == fr or cross(apex, fl, pr) < 0:
                fr, ri = pr, i
            else:
                path.append(fl)
                apex, apex_i = fl, li
                fl = fr = apex
                li = ri = apex_i
                i = apex_i + 1
                continue
        if cross(apex, fl, pl) <= 0:
            if apex == fl or cross(apex, fr, pl) > 0:
                fl, li = pl, i
            else:
                path.append(fr)
                apex, apex_i = fr, ri
                fl = fr = apex
                li = ri = apex_i
                i = apex_i + 1
                continue
        i += 1
    if path[-1] != tuple(goal):
        path.append(tuple(goal))
    kept = [path[0]] + [q for p, q in zip(path, path[1:]) if q != p]
    return np.array(kept, dtype=float)


def test_a_side_tightened_and_crossed_in_one_step():
    # Portal 2 shrinks to the single point (2, 0) (slack exactly 0): the path must bend through it.
    fr = funnel_path([0.0, -2.0], [10.0, 0.0], np.array([[1.0, 0.0], [2.0, 1.0]]), np.array([[1.0, -1.0], [2.0, -1.0]]),
                     np.array([0.0, 1.0]), np.array([0.0, 1.0]))
    assert fr.ok and np.array_equal(fr.path, [[0.0, -2.0], [2.0, 0.0], [10.0, 0.0]])
    # The right side tightens to (0, 2), then the left end (2, 1) lies right of it: the path goes straight on.
    assert np.array_equal(string_pull([1.0, 1.0], [2.0, 0.0], np.array([[2.0, 1.0]]), np.array([[0.0, 2.0]])),
                          [[1.0, 1.0], [2.0, 0.0]])


@given(st.integers(0, 10_000), st.integers(0, 6))
@settings(derandomize=True, max_examples=500, deadline=None)
def test_string_pull_matches_the_list_oracle_on_grids(seed, n):
    # Small integer grids make collinear and coincident ends common: the degenerate branches are all taken.
    rng = np.random.default_rng(seed)
    start, goal = rng.integers(-3, 4, 2).astype(float), rng.integers(-3, 4, 2).astype(float)
    left, right = rng.integers(-3, 4, (n, 2)).astype(float), rng.integers(-3, 4, (n, 2)).astype(float)
    want = _string_pull_by_lists(start, goal, left, right)
    if want is None:
        with pytest.raises(TopochannelError, match="did not terminate"):
            string_pull(start, goal, left, right)
    else:
        assert np.array_equal(string_pull(start, goal, left, right), want)


def _shortest_through(start, goal, left, right):
    """The oracle: the length of the shortest polyline from start to goal that crosses the portals in order, by
    Dijkstra over the start, the goal and the portals' ends (where a shortest such path bends), joining two of them
    where the straight segment between them meets every portal in between (closed segments, exact signs)."""
    import heapq

    m = len(left)
    nodes = [(0, start)] + [(i + 1, q) for i in range(m) for q in (left[i], right[i])] + [(m + 1, goal)]

    def joins(u, v):
        (i, p), (j, q) = nodes[u], nodes[v]
        # portals i+1 .. j-1 (1-based), strictly between
        return j > i and bool(np.all(segments_cross(p, q, left[i:j - 1], right[i:j - 1])))

    dist, heap = {0: 0.0}, [(0.0, 0)]
    while heap:
        d, u = heapq.heappop(heap)
        if u == len(nodes) - 1:
            return d
        if d > dist[u]:
            continue
        for v in range(u + 1, len(nodes)):
            if joins(u, v):
                nd = d + float(np.hypot(*(nodes[v][1] - nodes[u][1])))
                if nd < dist.get(v, np.inf):
                    dist[v] = nd
                    heapq.heappush(heap, (nd, v))
    return np.inf


@given(st.integers(0, 10_000))
@settings(derandomize=True, max_examples=80, deadline=None)
def test_string_pull_is_the_shortest_path_through_a_planned_channels_portals(seed):
    # An independent oracle for the funnel (the list oracle above follows its branches): through the portals of a
    # channel A* found among random posts, the string pulled is as long as the shortest polyline that crosses them
    # in order, and bends at portal ends only.
    rng = np.random.default_rng(seed)
    n = int(rng.integers(5, 40))
    posts = rng.uniform([0.0, 0.0], [20.0, 10.0], (n, 2))
    scene = tc.Scene(posts, np.zeros((n, 2)), np.zeros(n), ["static"] * n, area=[-1.0, -1.0, 21.0, 11.0])
    start, goal = rng.uniform([-0.5, 0.0], [1.0, 10.0]), rng.uniform([19.0, 0.0], [20.5, 10.0])
    p = tc.plan(scene, tc.Ego(start, 1.0, 0.05), goal, method="astar", config=tc.PlannerConfig(padding=0.0))
    assert p.segments  # posts of radius 0 and an ego of 0.05 m leave a channel open
    seg = p.segments[0]
    li, ri = tc.planner.segment_portals(seg)
    left, right = seg.mesh.points[li], seg.mesh.points[ri]
    path = string_pull(start, goal, left, right)
    pulled = np.sum(np.hypot(*np.diff(path, axis=0).T))
    assert pulled == pytest.approx(_shortest_through(start, goal, left, right), rel=1e-9, abs=1e-9)
    ends = np.vstack([left, right])
    for bend in path[1:-1]:
        assert np.min(np.hypot(*(ends - bend).T)) == 0.0


def test_a_funnel_of_points_or_clearances_that_are_not_numbers_is_refused():
    """A NaN clearance once made NaN portal ends, and the string pulling ran to its step bound and said it did not
    end; a NaN or infinite point likewise."""
    left, right = np.array([[1.0, 1.0], [2.0, 1.0]]), np.array([[1.0, -1.0], [2.0, -1.0]])
    ok = funnel_path([0.0, 0.0], [3.0, 0.0], left, right, np.full(2, 0.2), np.full(2, 0.2))
    assert ok.ok and np.allclose(ok.path, [[0.0, 0.0], [3.0, 0.0]])
    with pytest.raises(tc.QueryError, match="clearances must be numbers"):
        funnel_path([0.0, 0.0], [3.0, 0.0], left, right, np.array([0.2, np.nan]), np.full(2, 0.2))
    # A negative clearance widened the portals past their nodes, and the funnel said ok; shrink_portals gave NaN
    # ends for a NaN or infinite one without a word.
    with pytest.raises(tc.QueryError, match="clearances must be numbers >= 0 .m., not NaN or negative, got -1.0"):
        funnel_path([0.0, 0.0], [3.0, 0.0], left, right, np.full(2, 0.2), np.array([0.2, -1.0]))
    with pytest.raises(tc.QueryError, match="got -0.5"):
        shrink_portals(left, right, -0.5, 0.2)
    for cl, lf in ((np.nan, left), (np.inf, left), (0.2, np.array([[1.0, 1.0], [np.nan, 1.0]]))):
        with pytest.raises(tc.QueryError, match="must be finite"):
            shrink_portals(lf, right, cl, 0.2)
    for start, goal, lf in (([np.nan, 0.0], [3.0, 0.0], left), ([0.0, 0.0], [np.inf, 0.0], left),
                            ([0.0, 0.0], [3.0, 0.0], np.array([[1.0, 1.0], [np.nan, 1.0]]))):
        with pytest.raises(tc.QueryError, match="must be finite"):
            string_pull(start, goal, lf, right)


def test_portals_and_clearances_of_shapes_that_do_not_go_together_are_refused():
    """The compiled kernels read the right ends and the clearances row for row with the left ends: a shorter array
    was read (and, in shrink_portals, written) past its end: a heap corruption abort, garbage slack, a path bent
    round a portal end that was not there, ok=True paths from garbage; a (2, 3) array was read as 3 portals and a
    start of one coordinate past its end."""
    left, right = np.array([[1.0, 1.0], [2.0, 1.0], [3.0, 1.0]]), np.array([[1.0, -1.0], [2.0, -1.0], [3.0, -1.0]])
    c = np.full(3, 0.2)
    ends = r"left and right must be \(P, 2\) arrays of one shape, one row per portal end, got "
    clear = r"clear_left and clear_right must be \(3,\) arrays, one clearance per portal \(or scalars\), got shapes "
    with pytest.raises(tc.QueryError, match=ends + r"\(3, 2\) and \(1, 2\)"):
        shrink_portals(left, right[:1], c, c)
    with pytest.raises(tc.QueryError, match=clear + r"\(1,\) and \(3,\)"):
        shrink_portals(left, right, c[:1], c)
    with pytest.raises(tc.QueryError, match=ends + r"\(3, 2\) and \(1, 2\)"):
        string_pull([0.0, 0.0], [4.0, 0.0], left, right[:1])
    with pytest.raises(tc.QueryError, match=ends + r"\(3, 2\) and \(2, 2\)"):
        funnel_path([0.0, 0.0], [4.0, 0.0], left, right[:2], c, c)
    with pytest.raises(tc.QueryError, match=clear + r"\(3,\) and \(1,\)"):
        funnel_path([0.0, 0.0], [4.0, 0.0], left, right, c, c[:1])
    with pytest.raises(tc.QueryError, match=clear + r"\(3, 1\) and \(3,\)"):
        funnel_path([0.0, 0.0], [4.0, 0.0], left, right, c[:, None], c)
    with pytest.raises(tc.QueryError, match=ends + r"\(2, 3\) and \(3, 2\)"):
        funnel_path([0.0, 0.0], [4.0, 0.0], np.ones((2, 3)), right, c, c)
    with pytest.raises(tc.QueryError, match=ends + r"\(6,\) and \(3, 2\)"):
        string_pull([0.0, 0.0], [4.0, 0.0], left.ravel(), right)
    for start, goal, name, shape in (([0.0], [4.0, 0.0], "start", r"\(1,\)"),
                                     ([0.0, 0.0], [4.0, 0.0, 1.0], "goal", r"\(3,\)"),
                                     (0.0, [4.0, 0.0], "start", r"\(\)")):
        for f in (lambda: funnel_path(start, goal, left, right, c, c), lambda: string_pull(start, goal, left, right)):
            with pytest.raises(tc.QueryError, match=rf"{name} must be one point, a \(2,\) array in m, got shape "
                                                    rf"{shape}"):
                f()
    with pytest.raises(tc.QueryError, match="clear_left must be numbers, got text"):
        funnel_path([0.0, 0.0], [4.0, 0.0], left, right, ["a", 0.2, 0.2], c)
    with pytest.raises(tc.QueryError, match="right must be real numbers"):
        string_pull([0.0, 0.0], [4.0, 0.0], left, right + 1j)
    # What goes together still answers: a scalar clearance for every portal, no portal as an empty sequence.
    sl, sr, slack = shrink_portals(left, right, 0.2, c)
    assert np.allclose(slack, 1.6) and np.allclose(sl[:, 1], 0.8) and np.allclose(sr[:, 1], -0.8)
    assert np.array_equal(funnel_path([0.0, 0.0], [4.0, 0.0], left, right, 0.2, 0.2).path, [[0.0, 0.0], [4.0, 0.0]])
    assert np.array_equal(string_pull([0.0, 0.0], [4.0, 0.5], [], []), [[0.0, 0.0], [4.0, 0.5]])


def _length(path):
    return float(np.sum(np.hypot(*np.diff(path, axis=0).T)))


@pytest.mark.parametrize("seed, mode", [(403, "exact"), (110, "sampled"), (46, "exact"), (205, "sampled"),
                                        (68, "exact"), (282, "sampled")])
def test_a_plans_pieces_are_the_shortest_paths_in_the_triangles_between_start_and_subgoal(seed, mode):
    # A cut segment's subgoal is placed where the nodes are at its window's end; at its mesh's time it can lie in an
    # earlier triangle of the segment. The piece was pulled through every portal of the segment, so it crossed the
    # later portals and came back (the simple funnel's corner tests assume a goal past the last portal): on the
    # road of seed 403, segment 6 went 3.58 m round the far end of its portal to a subgoal 4.8 cm from its start;
    # on seed 110 (sampled) the first segment, the path the ego drives, bent round a pedestrian's portal end, 1.4 m
    # longer than the straight line to its subgoal. Each piece is now the shortest path, through the shrunk
    # portals, in the triangles (at the mesh's time) from the start's to the subgoal's.
    scene, ego, goal = road_scene(seed)
    cfg = tc.PlannerConfig(event_mode=mode)
    p = tc.plan(scene, ego, goal, config=cfg)
    extra = ego.radius + cfg.padding
    before = 0
    for seg, piece in zip(p.segments, p.segment_paths):
        pts, rad = seg.mesh.points, seg.mesh.radii
        tri = pts[seg.triangles]
        held = [np.flatnonzero([in_triangles(tri[i:i + 1], q, tol=0.0)[0] for i in range(len(tri))])
                for q in (seg.start, seg.subgoal)]
        if not (len(held[0]) and len(held[1])):
            continue
        a, b = min(((i, j) for i in held[0] for j in held[1]), key=lambda ij: (abs(ij[1] - ij[0]), ij))
        before += b < len(tri) - 1
        li, ri = tc.planner.segment_portals(seg)
        li, ri = (li[a:b], ri[a:b]) if a <= b else (ri[b:a][::-1], li[b:a][::-1])
        left, right, _ = shrink_portals(pts[li], pts[ri], rad[li] + extra, rad[ri] + extra)
        assert _length(piece) == pytest.approx(_shortest_through(seg.start, seg.subgoal, left, right), rel=1e-9,
                                               abs=1e-9)
    assert before  # each of these plans has a piece whose subgoal lies before its segment's last triangle
    if seed == 403:
        seg = p.segments[6]
        assert _length(p.segment_paths[6]) < np.hypot(*(seg.subgoal - seg.start)) + 1e-4  # was 3.58 m
    if seed == 110:
        assert np.array_equal(p.segment_paths[0], [ego.position, p.segments[0].subgoal])


@settings(derandomize=True, max_examples=300, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 12), st.sampled_from([1.0, 1e-30, 1e45]))
def test_the_sleeve_ends_are_the_triangles_holding_start_and_goal_nearest_each_other(seed, k, scale):
    """The compiled sleeve ends (float filter, then exact signs; past the exact range the integer path) against a
    plain scan with exact orientations, on a walk of adjacent triangles of a Delaunay mesh on a coarse grid (so
    points fall on edges and at vertices, held by two triangles or more)."""
    rng = np.random.default_rng(seed)
    pts = np.unique(rng.integers(-5, 6, (14, 2)), axis=0) * 0.2 * scale
    try:
        mesh = Delaunay(pts)
    except QhullError:  # fewer than three points, or all on one line
        return
    walk = [int(rng.integers(len(mesh.simplices)))]
    while len(walk) < k:
        nxt = [int(t) for t in mesh.neighbors[walk[-1]] if t >= 0 and t not in walk]
        if not nxt:
            break
        walk.append(nxt[int(rng.integers(len(nxt)))])
    tris = mesh.simplices[walk]
    ccw = tc.predicates.orient2d(pts[tris[:, 0]], pts[tris[:, 1]], pts[tris[:, 2]])
    tris[ccw < 0] = tris[ccw < 0][:, ::-1]
    tri = pts[tris]
    picks = [pts[rng.integers(len(pts))], 0.5 * (tri[0, 0] + tri[0, 1]), 0.5 * (tri[-1, 1] + tri[-1, 2]),
             tri[0].mean(0), tri[-1].mean(0), rng.integers(-5, 6, 2) * 0.2 * scale]
    start, goal = picks[rng.integers(len(picks))], picks[rng.integers(len(picks))]
    held = [np.flatnonzero(np.all([tc.predicates.orient2d(tri[:, i], tri[:, (i + 1) % 3], q) >= 0
                                   for i in range(3)], axis=0)) for q in (start, goal)]
    held = [h if len(h) else [_nearest_triangle_index(tri, q, latest)]
            for h, q, latest in zip(held, (start, goal), (False, True))]
    want = min(((i, j) for i in held[0] for j in held[1]), key=lambda ij: (abs(ij[1] - ij[0]), ij))
    assert tc.funnel._sleeve_ends(pts, tris, start, goal) == want


def _nearest_triangle_index(tri, q, latest):
    """Of the (K, 3, 2) triangles, the one nearest the point q (which none holds), by distance to their edges and
    vertices; of equals (to a relative 1e-9) the first, or the last where ``latest``."""
    a, b = tri, np.roll(tri, -1, axis=1)
    d = b - a
    ll = (d ** 2).sum(-1)
    u = np.where(ll > 0, ((q - a) * d).sum(-1) / np.where(ll > 0, ll, 1.0), 0.0)
    e = np.where((u <= 0)[..., None], q - a, np.where((u >= 1)[..., None], q - b, q - a - u[..., None] * d))
    dist = (e[..., 0] * e[..., 0] + e[..., 1] * e[..., 1]).min(axis=1)
    near = np.flatnonzero(dist <= dist.min() * (1 + 1e-9))
    return int(near[-1] if latest else near[0])


def test_a_subgoal_in_no_triangle_of_its_segment_ends_the_sleeve_at_the_nearest_one():
    # Closed loop, synthetic seed 42 at t = 3.7 s (exact events): segment 3's subgoal, placed where the nodes are at
    # its window's end, lies in none of its six triangles at its mesh's time, 0.56 m from the fourth. The sleeve
    # took the last triangle, so the piece was pulled through portals 3-4 and came back across portal 3 to the
    # subgoal, 0.34 m from a pedestrian's centre there (1.16 m inside the clearance the funnel keeps at a portal
    # end). It now ends at the triangle nearest the subgoal: the piece crosses each portal once, clear of its ends.
    from topochannel.synthetic import synthetic_scenario
    sc = synthetic_scenario(42)
    view = sc.scene_at(3.7, np.array([6.436450035281377, 1.7589908415997406]))
    cfg = tc.PlannerConfig()
    p = tc.plan(view.scene, view.ego, sc.goal, config=cfg)
    assert p.ok and len(p.segment_paths) > 3
    seg, piece = p.segments[3], p.segment_paths[3]
    pts, rad = seg.mesh.points, seg.mesh.radii
    assert not any(in_triangles(pts[seg.triangles][i:i + 1], seg.subgoal, tol=0.0)[0]
                   for i in range(len(seg.triangles)))
    extra = view.ego.radius + cfg.padding
    for left, right in zip(*tc.planner.segment_portals(seg)):
        a, b = pts[left], pts[right]
        hits = []
        for p0, p1 in zip(piece[:-1], piece[1:]):
            den = (p1[0] - p0[0]) * (b[1] - a[1]) - (p1[1] - p0[1]) * (b[0] - a[0])
            if den == 0:
                continue
            s_ = ((a[0] - p0[0]) * (b[1] - a[1]) - (a[1] - p0[1]) * (b[0] - a[0])) / den
            u = ((a[0] - p0[0]) * (p1[1] - p0[1]) - (a[1] - p0[1]) * (p1[0] - p0[0])) / den
            if 0 <= s_ <= 1 and 0 <= u <= 1:
                hits.append(p0 + s_ * (p1 - p0))
        assert len(hits) <= 1
        for q in hits:
            assert np.hypot(*(q - a)) >= rad[left] + extra - 1e-9
            assert np.hypot(*(q - b)) >= rad[right] + extra - 1e-9
