"""Partial meshes (:mod:`topochannel.partial`): their certified triangles are the whole mesh's, and plans made with
them are the plans made with whole predicted meshes."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import topochannel as tc
from topochannel import channel, partial
from topochannel.examples import district_scene
from topochannel.mesh import Mesh, MeshError, corner_nodes, delaunay_contains
from topochannel.partial import PartialMesh, neighbourhood

SIDE = 30.0  # m: the nodes' square


def _nodes(seed: int, n: int, lattice: bool):
    """``n`` nodes in a square of SIDE m (on a 1.5 m lattice, full of co-circular fours, or scattered), a third of
    them walking at up to about 1 m/s, and the four still corner nodes after them (the hull)."""
    rng = np.random.default_rng(seed)
    if lattice:
        g = np.arange(0.0, SIDE, 1.5)
        pts = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
        pts = pts[rng.permutation(len(pts))[:n]]
    else:
        pts = rng.uniform(0.0, SIDE, (n, 2))
    vel = np.where(rng.random((len(pts), 1)) < 1 / 3, rng.normal(0.0, 0.5, (len(pts), 2)), 0.0)
    corners = corner_nodes(np.array([0.0, 0.0, SIDE, SIDE]), 5.0)
    return np.vstack([pts, corners]), np.vstack([vel, np.zeros((4, 2))]), np.arange(len(pts), len(pts) + 4)


def _rows(simplices) -> set:
    return set(map(tuple, np.asarray(simplices).tolist()))


def _circles_inside(points, simplices, box, margin):
    """Whether each triangle's circumcircle lies inside ``box`` by ``margin`` m (a plain float test)."""
    a, b, c = (points[simplices[:, i]] for i in range(3))
    b, c = b - a, c - a
    d = 2.0 * (b[:, 0] * c[:, 1] - b[:, 1] * c[:, 0])
    ux = (c[:, 1] * (b * b).sum(1) - b[:, 1] * (c * c).sum(1)) / d
    uy = (b[:, 0] * (c * c).sum(1) - c[:, 0] * (b * b).sum(1)) / d
    r = np.hypot(ux, uy) + margin
    ox, oy = a[:, 0] + ux, a[:, 1] + uy
    return (ox - r > box[0]) & (ox + r < box[2]) & (oy - r > box[1]) & (oy + r < box[3])


@settings(max_examples=60, deadline=None, derandomize=True)
@given(seed=st.integers(0, 10_000), lattice=st.booleans(), x0=st.floats(0.0, 15.0), y0=st.floats(0.0, 15.0),
       w=st.floats(4.0, 15.0), h=st.floats(4.0, 15.0), t=st.floats(0.0, 3.0))
def test_a_partial_meshs_certified_triangles_are_the_whole_meshs(seed, lattice, x0, y0, w, h, t):
    base, vel, corners = _nodes(seed, 300, lattice)
    radii = np.zeros(len(base))
    box = np.array([x0, y0, x0 + w, y0 + h])
    hood = neighbourhood(base, vel, box, 0.0, 3.0, corners)
    pm = hood.mesh_at(base, vel, radii, np.empty((0, 2), np.int64), t, "incremental")
    at = base + vel * t
    whole = Mesh(at, radii)
    # Every node left out is outside the box at t; every certified row is a row of the whole mesh (the same
    # rotation), and every whole triangle well inside the box is certified.
    out = np.setdiff1d(np.arange(len(base)), hood.nodes)
    assert not ((at[out, 0] >= box[0]) & (at[out, 0] <= box[2]) & (at[out, 1] >= box[1]) & (at[out, 1] <= box[3])).any()
    assert _rows(pm.simplices[pm.certified]) <= _rows(whole.simplices)
    inside = whole.simplices[_circles_inside(at, whole.simplices, box, 1e-6)]
    assert _rows(inside) <= _rows(pm.simplices[pm.certified])
    assert len(inside) > 0 or w * h < 100.0  # a box of some size holds some triangles


@pytest.mark.parametrize("lattice", [False, True])
def test_a_partial_mesh_moves_to_the_mesh_its_nodes_have_then(lattice):
    base, vel, corners = _nodes(7, 200, lattice)
    radii = np.full(len(base), 0.2)
    hood = neighbourhood(base, vel, np.array([5.0, 5.0, 25.0, 25.0]), 0.0, 4.0, corners)
    pm = hood.mesh_at(base, vel, radii, np.empty((0, 2), np.int64), 0.5, "incremental")
    moves = 0
    for t_from, t_to in [(0.5, 0.6), (0.6, 1.8), (1.8, 1.8), (1.8, 3.9)]:
        nxt = pm.moved(base, vel, t_from, t_to)
        anew = hood.mesh_at(base, vel, radii, np.empty((0, 2), np.int64), t_to, "scipy")
        if nxt is not None:
            moves += 1
            assert isinstance(nxt, PartialMesh) and nxt.time == t_to and nxt.neighbourhood is hood
            assert _rows(nxt.simplices) == _rows(anew.simplices)
            assert np.array_equal(nxt.certified, _certified_rows(nxt, anew))
            pm = nxt
        else:
            pm = anew
    assert moves >= 3
    assert pm.carried_to(pm.points) is None  # a partial mesh is its neighbourhood's only
    assert pm.carried(base, vel, radii, 3.9, hood) is not None  # the same motion: the same mesh again
    with pytest.raises(MeshError, match="radius 3 must be a finite number >= 0 m"):
        pm.carried(base, vel, np.r_[radii[:3], -1.0, radii[4:]], 3.9, hood)


def _certified_rows(mesh, other):
    """``mesh``'s rows' certified flags as ``other`` (the same rows in another order) has them."""
    flag = dict(zip(map(tuple, other.simplices.tolist()), other.certified.tolist()))
    return np.array([flag[r] for r in map(tuple, mesh.simplices.tolist())])


def test_nothing_is_certified_past_the_neighbourhoods_span():
    base, vel, corners = _nodes(3, 150, False)
    hood = neighbourhood(base, vel, np.array([0.0, 0.0, SIDE, SIDE]), 0.0, 2.0, corners)
    radii = np.zeros(len(base))
    walls = np.empty((0, 2), np.int64)
    assert hood.mesh_at(base, vel, radii, walls, 2.0, "incremental").certified.any()
    late = hood.mesh_at(base, vel, radii, walls, 2.5, "incremental")
    assert not late.certified.any() and late._walk_box() is None


def test_a_walk_in_a_partial_mesh_answers_as_a_test_of_every_node():
    # delaunay_contains with a partial mesh as ``near`` walks it only where the reach lies inside the box (the
    # nodes left out are outside it): every row's answer, certified or not, at three later times, is the full one.
    base, vel, corners = _nodes(11, 250, False)
    radii = np.zeros(len(base))
    hood = neighbourhood(base, vel, np.array([6.0, 6.0, 24.0, 24.0]), 0.0, 3.0, corners)
    pm = hood.mesh_at(base, vel, radii, np.empty((0, 2), np.int64), 1.0, "incremental")
    top = float(np.hypot(vel[:, 0], vel[:, 1]).max())
    walked = 0
    for tri, nodes in enumerate(pm.simplices):
        for t in (1.0, 1.3, 2.2):
            full = delaunay_contains(base, nodes, vel, t)
            assert delaunay_contains(base, nodes, vel, t, near=(pm, tri, 1.0, top)) is full
        walked += pm.certified[tri]
    assert walked > 50


def _signature(p: tc.Plan):
    return (p.status, p.reason, p.expansions, None if p.path is None else p.path.tolist(),
            [(s.triangles.tolist(), s.t_start, s.t_end, s.start.tolist(), s.subgoal.tolist(), s.mesh_time,
              s.channel.sides.tolist(), None if s.event is None else (s.event.time, s.event.index), s.cut)
             for s in p.segments])


def _plans(seed: int, mode: str, cycles: int):
    """A fresh plan on a district of 5 000 nodes and ``cycles`` more of a 10 Hz loop, each given the last."""
    scene, ego, goal = district_scene(5000, seed)
    cfg = tc.PlannerConfig(predicted_meshes=mode)
    out, last = [], None
    for k in range(cycles + 1):
        here = tc.Scene(scene.positions_at(0.1 * k), scene.velocities, scene.radii, scene.kind_codes,
                        area=scene.area, walls=scene.walls)
        last = tc.plan(here, ego, goal, method="channel-sequence", config=cfg, previous=last)
        out.append(last)
    return out


@pytest.mark.parametrize("seed", [0, 3, 4])
def test_plans_with_partial_meshes_are_the_plans_with_whole_ones(seed):
    auto, whole = _plans(seed, "auto", 2), _plans(seed, "whole", 2)
    assert [_signature(p) for p in auto] == [_signature(p) for p in whole]
    assert not any(isinstance(s.mesh, PartialMesh) for p in whole for s in p.segments)
    partial_segments = [s for p in auto for s in p.segments if isinstance(s.mesh, PartialMesh)]
    assert partial_segments
    for s in partial_segments:  # each segment's triangles and its channel's are certified rows of its mesh
        assert s.mesh.certifies(s.channel.triangles) and s.mesh.certifies(s.mesh_triangles)


def _spy(monkeypatch, name):
    calls = []
    real = getattr(channel, name)

    def spy(*args):
        out = real(*args)
        calls.append(out)
        return out

    monkeypatch.setattr(channel, name, spy)
    return calls


@pytest.mark.parametrize("margin, growths", [(2.0, 2), (8.0, 0), (4.0, 1)])
def test_searches_that_leave_the_box_are_made_again_and_give_the_same_plans(monkeypatch, margin, growths):
    # A narrow box: later searches read past what their partial mesh vouches for, and are made again on a grown
    # neighbourhood's mesh or on the whole mesh; the plans are still those of whole meshes.
    monkeypatch.setattr(channel, "MARGIN", margin)
    monkeypatch.setattr(channel, "MAX_GROWTHS", growths)
    held = _spy(monkeypatch, "_held")
    grown = _spy(monkeypatch, "_grown")
    for seed in (0, 4):
        auto = _plans(seed, "auto", 0)
        assert [_signature(p) for p in auto] == [_signature(p) for p in _plans(seed, "whole", 0)]
        for s in auto[0].segments:  # the events read the opposite nodes of the channel's neighbours
            if isinstance(s.mesh, PartialMesh):
                assert s.mesh.certifies(s.channel.reached) and s.mesh.certifies(s.mesh.neighbors[s.channel.triangles])
    assert False in held and True in held
    if growths:
        assert any(g is not None for g in grown)
    else:
        assert not grown


def test_small_scenes_and_the_whole_option_make_no_partial_mesh():
    scene, ego, goal = district_scene(1000, 0)
    p = tc.plan(scene, ego, goal, method="channel-sequence")
    assert len(p.segments) > 1 and not any(isinstance(s.mesh, PartialMesh) for s in p.segments)
    assert partial.MIN_NODES > scene.n + 4
    with pytest.raises(tc.InvalidConfigError, match="'auto', 'whole'"):
        tc.PlannerConfig(predicted_meshes="some")


def test_a_point_well_inside_its_triangle_and_one_on_its_edge():
    # Point location in a partial mesh stands where the point is inside its triangle by more than the margin the
    # whole mesh's location leaves for rounding; on an edge or a vertex another triangle may hold it there.
    pts = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 4.0], [4.0, 4.0]])
    mesh = Mesh(pts, np.zeros(4))
    tri = int(mesh.locate(np.array([1.0, 1.0])))
    assert channel._well_inside(mesh, tri, np.array([1.0, 1.0]))
    for q in ([2.0, 2.0], [1.0, 0.0], [0.0, 0.0], [5.0, 1.0]):  # the diagonal, an edge, a vertex, outside
        assert not channel._well_inside(mesh, tri, np.array(q))


def test_entry_times_by_hand():
    box = np.array([0.0, -1.0, 2.0, 1.0])
    base = np.array([[-5.0, 0.0], [1.0, 0.5], [-5.0, 0.0], [1.0, 5.0], [-3.0, -2.0], [-3.0, -6.5]])
    vel = np.array([[1.0, 0.0], [0.0, 0.0], [-1.0, 0.0], [0.0, -2.0], [1.0, 1.0], [1.0, 1.0]])
    t = partial._entries(base, vel, box, 0.0, 10.0)
    # x = 0 at 5 s; inside from the start; moving away; y = 1 at 2 s; by the corner (0, -1) at 3 s; past the corner,
    # its path's bounding box over the box (x in the box from 3 s to 5 s, y only from 5.5 s to 7.5 s)
    assert t[:4] == pytest.approx([5.0, 0.0, np.inf, 2.0]) and t[4] == pytest.approx(3.0) and t[5] == np.inf
    assert partial._entries(base[:1], vel[:1], box, 0.0, 4.0)[0] == np.inf  # not by then
    assert partial._entries(base[1:2], vel[1:2], box, 0.5, 1.0)[0] == 0.5
    with pytest.raises(MeshError, match="finite"):
        partial._entries(base, vel, box, 0.0, np.inf)
    for since, until in ((1.0, 0.0), (0.0, np.nan), ("0", 1.0)):  # a ValueError, or numpy's TypeError for text
        with pytest.raises(MeshError, match="a neighbourhood's span must be finite and forward"):
            neighbourhood(base, vel, box, since, until, np.empty(0, dtype=np.intp))
    hood = neighbourhood(base, vel, box, 0.0, 10.0, np.empty(0, dtype=np.intp))
    assert hood.nodes.tolist() == [0, 1, 3, 4]


def test_the_last_cycles_neighbourhood_is_kept_only_where_it_holds():
    base, vel, corners = _nodes(5, 250, False)
    box = np.array([8.0, 8.0, 22.0, 22.0])
    last = neighbourhood(base, vel, box, 0.0, 6.0, corners)
    later = base + vel * 0.1  # the next cycle's positions, the same motion
    kept = partial.reused(last, later, vel, 0.0, 6.0)
    assert kept is not None and kept.nodes is last.nodes and 3.0 <= kept.until <= 6.0
    direct = neighbourhood(later, vel, box, 0.0, kept.until, corners).nodes
    assert np.isin(direct, last.nodes).all()  # every node that comes into the box by then is one of them
    if kept.until < 6.0:  # cut short just before another node's path comes in
        assert not np.isin(neighbourhood(later, vel, box, 0.0, 6.0, corners).nodes, last.nodes).all()
    moved = later.copy()
    moved[np.setdiff1d(np.arange(len(base) - 4), last.nodes)[0]] = [15.0, 15.0]  # another node, in the box now
    assert partial.reused(last, moved, vel, 0.0, 6.0) is None
    assert partial.reused(last, later[:-1], vel[:-1], 0.0, 6.0) is None  # other nodes


def test_plans_past_the_neighbourhoods_span_take_a_later_one(monkeypatch):
    monkeypatch.setattr(channel, "SPAN", 2.0)
    for seed in (0, 4):
        auto, whole = _plans(seed, "auto", 0), _plans(seed, "whole", 0)
        assert [_signature(p) for p in auto] == [_signature(p) for p in whole]
        spans = {(s.mesh.neighbourhood.since, s.mesh.neighbourhood.until) for s in auto[0].segments
                 if isinstance(s.mesh, PartialMesh)}
        assert any(since > 0 for since, _ in spans) and all(until - since <= 2.0 + 1e-9 for since, until in spans)


def test_a_loop_carries_the_last_cycles_partial_meshes(monkeypatch):
    carried = []
    real = PartialMesh.carried

    def spy(self, *args):
        out = real(self, *args)
        carried.append(out is not None)
        return out

    monkeypatch.setattr(PartialMesh, "carried", spy)
    for seed in (0, 4):
        auto = _plans(seed, "auto", 3)
        assert [_signature(p) for p in auto] == [_signature(p) for p in _plans(seed, "whole", 3)]
        for p in auto:  # every predicted mesh of a segment is one the plan hands on
            made = {id(m) for _, m in p.predicted}
            assert all(id(s.mesh) in made for s in p.segments if s.mesh is not p.mesh)
    assert any(carried)


def test_a_kept_neighbourhood_holds_for_a_finite_span_only():
    # A path past the box's corner, whose bounding box meets the box, and a node that comes in after the span: the
    # last cycle's neighbourhood, without either, is kept for a finite span in which no other node is in the box.
    # (A review found the corner's path read as an entry at an infinite time, and the span made endless.)
    box = np.array([0.0, 0.0, 10.0, 10.0])
    base = np.array([[5.0, 5.0], [-3.0, 8.0], [5.0, 40.0], [50.0, 50.0], [-50.0, -50.0]])
    vel = np.array([[0.0, 0.0], [1.0, 5.0], [0.0, -2.0], [0.0, 0.0], [0.0, 0.0]])
    last = partial.Neighbourhood(np.array([0, 3, 4]), box, 0.0, 10.0, len(base), np.array([3, 4]))
    for end in (10.0, 20.0):
        kept = partial.reused(last, base, vel, 0.0, end)
        assert kept is not None and kept.nodes is last.nodes and np.isfinite(kept.until) and kept.until <= end
        for t in np.linspace(0.0, kept.until, 50):
            at = base + vel * t
            inside = (at[:, 0] >= 0) & (at[:, 0] <= 10) & (at[:, 1] >= 0) & (at[:, 1] <= 10)
            assert np.isin(np.flatnonzero(inside), kept.nodes).all()
    assert 14.0 < partial.reused(last, base, vel, 0.0, 20.0).until < 15.0  # node 2 comes in at 15 s


def test_a_triangle_on_the_partial_meshs_hull_is_not_vouched_for():
    # The neighbourhood's nodes make a square whose bottom edge is a hull edge of their mesh; a node left out lies
    # below it, outside the box, so the whole mesh goes on across that edge. The triangle on it, whose circle lies
    # inside the box, is the whole mesh's, but not with the same neighbours: it is not certified.
    pts = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0], [5.0, 5.0], [3.0, 8.0], [5.0, -30.0]])
    vel = np.zeros_like(pts)
    radii = np.zeros(len(pts))
    hood = neighbourhood(pts, vel, np.array([-6.0, -6.0, 16.0, 16.0]), 0.0, 1.0, np.empty(0, dtype=np.intp))
    assert hood.nodes.tolist() == [0, 1, 2, 3, 4, 5]
    pm = hood.mesh_at(pts, vel, radii, np.empty((0, 2), np.int64), 0.5, "incremental")
    whole = Mesh(pts, radii)
    bottom = pm.find_triangle([0, 1, 4])
    assert bottom >= 0 and whole.find_triangle([0, 1, 4]) >= 0 and not pm.certified[bottom]
    rows = {tuple(r): i for i, r in enumerate(whole.simplices.tolist())}
    for t in np.flatnonzero(pm.certified):  # a certified triangle's certified neighbours are the whole mesh's
        w = rows[tuple(pm.simplices[t].tolist())]
        for i in range(3):
            n = pm.neighbors[t, i]
            assert n >= 0 and whole.neighbors[w, i] >= 0
            if pm.certified[n]:
                assert whole.simplices[whole.neighbors[w, i]].tolist() == pm.simplices[n].tolist()


def _coinciding_pair(y: float):
    """A district of 2 000 nodes with two more nodes at ``y`` m that coincide (in floats) for t in about [1, 3] s:
    the second starts one unit in the last place from the first and drifts back."""
    scene, ego, goal = district_scene(2000, 3)
    x = 50.0
    u = np.spacing(x)
    pos = np.vstack([scene.positions, [[x, y], [x + u, y]]])
    vel = np.vstack([scene.velocities, [[0.0, 0.0], [-u / 2, 0.0]]])
    n = scene.n
    return tc.Scene(pos, vel, np.append(scene.radii, [0.3, 0.3]), list(scene.kinds) + ["dynamic"] * 2,
                    area=scene.area, walls=scene.walls), ego, goal, n


def test_nodes_that_coincide_in_a_predicted_mesh():
    # Near the route both ways refuse the plan, naming the scene's nodes; far from it (outside every box) only a
    # whole predicted mesh holds them, and a plan with partial meshes goes on: the one deliberate difference.
    cfg = {"hops": 0, "max_segments": 30}
    scene, ego, goal, n = _coinciding_pair(-8.0)
    for mode in ("auto", "whole"):
        with pytest.raises(tc.MeshError, match=f"{n} and {n + 1} coincide"):
            tc.plan(scene, ego, goal, config=tc.PlannerConfig(predicted_meshes=mode, **cfg))
    scene, ego, goal, n = _coinciding_pair(-45.0)
    with pytest.raises(tc.MeshError, match=f"{n} and {n + 1} coincide"):
        tc.plan(scene, ego, goal, config=tc.PlannerConfig(predicted_meshes="whole", **cfg))
    p = tc.plan(scene, ego, goal, config=tc.PlannerConfig(predicted_meshes="auto", **cfg))
    assert len(p.segments) > 1 and all(n not in s.mesh.neighbourhood.nodes for s in p.segments[1:]
                                       if isinstance(s.mesh, PartialMesh))


def test_circumcircles_by_hand():
    pts = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0], [4.0, 0.0], [1.0, 1.0]])
    out = partial.circumcircles(pts, np.array([[0, 1, 2], [0, 2, 1], [0, 3, 1], [0, 1, 4]]))
    assert out[0] == pytest.approx([1.0, 1.0, np.sqrt(2.0)])  # a right angle: the hypotenuse's midpoint
    assert np.isnan(out[1]).all() and np.isnan(out[2]).all()  # clockwise; flat (three on the x axis)
    assert out[3] == pytest.approx([1.0, 0.0, 1.0])  # the right angle at (1, 1)


def test_a_warm_neighbourhood_is_taken_where_its_box_holds_the_new_one_and_a_mesh_is_near():
    # Two neighbourhoods of the last cycle (a small box, then a large one, for [0, 1] s) of still nodes, each with
    # a partial mesh at its time; one more node walks into the large box at 1.6 s. A box inside the large one only
    # takes the large one, over [0, 1.2] s; over [0, 2] s cut short before that node comes in, and only where no
    # time is asked for; where one is, only if a mesh of it lies within WARM_GAP of it. A box past both takes none.
    base, _, corners = _nodes(7, 250, False)
    base = np.vstack([base, [[3.4, 15.0]]])
    vel = np.zeros_like(base)
    vel[-1] = [1.0, 0.0]
    radii, walls = np.zeros(len(base)), np.empty((0, 2), np.int64)
    small = neighbourhood(base, vel, np.array([10.0, 10.0, 16.0, 16.0]), 0.0, 1.0, corners)
    large = neighbourhood(base, vel, np.array([5.0, 5.0, 25.0, 25.0]), 0.0, 1.0, corners)
    assert len(base) - 1 not in large.nodes
    warm = ((0.2, small.mesh_at(base, vel, radii, walls, 0.2, "incremental")),
            (0.9, large.mesh_at(base, vel, radii, walls, 0.9, "incremental")))
    later = base + vel * 0.1  # the next cycle: the same motion; the node comes in 1.5 s after it
    lo, hi = np.array([6.0, 6.0]), np.array([20.0, 20.0])
    for at in (None, 1.1):
        got = channel._warm_hood(warm, lo, hi, later, vel, 0.0, 1.2, at)
        assert got is not None and got.nodes is large.nodes and got.until == 1.2
    cut = channel._warm_hood(warm, lo, hi, later, vel, 0.0, 2.0)
    assert cut is not None and cut.nodes is large.nodes and 1.4 < cut.until < 1.5
    assert channel._warm_hood(warm, lo, hi, later, vel, 0.0, 2.0, 1.1) is None  # not over the whole span
    assert channel._warm_hood(warm, lo, hi, later, vel, 0.0, 1.2, 0.2) is None  # no mesh of it near 0.2 s
    inner = channel._warm_hood(warm, np.array([11.0, 11.0]), np.array([15.0, 15.0]), later, vel, 0.0, 1.0, 0.3)
    assert inner is not None and inner.nodes is small.nodes
    assert channel._warm_hood(warm, lo - 5.0, hi, later, vel, 0.0, 1.0) is None  # past both boxes
    assert channel._warm_hood((), lo, hi, later, vel, 0.0, 1.0) is None


@pytest.mark.parametrize("seed", [3, 4])
def test_a_loop_takes_later_and_grown_neighbourhoods_from_the_last_cycle(monkeypatch, seed):
    # On these districts a plan's later searches leave the first neighbourhood (grown ones) or its span (later
    # ones); the next cycle's plan takes the last cycle's where it holds, and carries a mesh of it.
    later, grown, carried = _spy(monkeypatch, "_later"), _spy(monkeypatch, "_grown"), []
    real = PartialMesh.carried

    def spy(self, base, velocities, radii, t, hood):
        out = real(self, base, velocities, radii, t, hood)
        if out is not None:
            carried.append(hood)
        return out

    monkeypatch.setattr(PartialMesh, "carried", spy)
    scene, ego, goal = district_scene(5000, seed)
    last, taken = None, 0
    for k in range(3):
        del later[:], grown[:], carried[:]
        here = tc.Scene(scene.positions_at(0.1 * k), scene.velocities, scene.radii, scene.kind_codes,
                        area=scene.area, walls=scene.walls)
        p = tc.plan(here, ego, goal, method="channel-sequence", previous=last)
        if last is not None:
            before = {id(m.neighbourhood.nodes) for _, m in last.predicted if isinstance(m, PartialMesh)}
            for hood in (h for h in later + grown if h is not None and id(h.nodes) in before):
                taken += 1
                assert any(c is hood for c in carried)
        last = p
    assert taken > 0


def test_circumcircles_refuses_node_ids_past_the_points():
    # Was: a circle made of whatever lay past the points' end (node 99 of 5 read silently).
    pts = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0], [2.0, 1.0]])
    assert partial.circumcircles(pts, [[0, 1, 2]])[0] == pytest.approx([2.0, 2.0, np.sqrt(8.0)])
    with pytest.raises(MeshError, match=r"rows must be ids of the 5 nodes, in \[0, 5\), got 0\.\.99"):
        partial.circumcircles(pts, [[0, 1, 99]])
    with pytest.raises(MeshError, match=r"rows must be ids of the 5 nodes, in \[0, 5\), got -1\.\.1"):
        partial.circumcircles(pts, [[0, 1, -1]])
    with pytest.raises(MeshError, match=r"rows must be a \(K, 3\) array of ids of the 5 nodes"):
        partial.circumcircles(pts, [0, 1, 2])
    with pytest.raises(MeshError, match="rows must be integer ids of the . nodes"):
        partial.circumcircles(pts, [[0, 1, 2.5]])
    with pytest.raises(MeshError, match=r"points must be an \(M, 2\) array"):
        partial.circumcircles(pts.ravel(), [[0, 1, 2]])


def test_neighbourhood_refuses_motion_and_kept_nodes_that_do_not_fit():
    base = np.array([[0.0, 0.0], [1.0, 0.5], [5.0, 5.0]])
    box = np.array([-1.0, -1.0, 2.0, 2.0])
    # Was: velocities shorter than the nodes read past their end by the compiled entry times.
    with pytest.raises(MeshError, match=r"base and velocities must be \(M, 2\) arrays of one shape and box \(4,\)"):
        neighbourhood(base, np.zeros((1, 2)), box, 0.0, 1.0, [])
    with pytest.raises(MeshError, match=r"base and velocities must be \(M, 2\) arrays of one shape and box \(4,\)"):
        neighbourhood(base, np.zeros((3, 2)), box[:2], 0.0, 1.0, [])
    # Was: numpy's IndexError, and -1 kept the last node.
    with pytest.raises(MeshError, match=r"keep must be ids of the 3 nodes, in \[0, 3\), got 0\.\.7"):
        neighbourhood(base, np.zeros((3, 2)), box, 0.0, 1.0, [0, 7])
    with pytest.raises(MeshError, match=r"also must be ids of the 3 nodes, in \[0, 3\), got -1\.\.-1"):
        neighbourhood(base, np.zeros((3, 2)), box, 0.0, 1.0, [], also=[-1])
    assert neighbourhood(base, np.zeros((3, 2)), box, 0.0, 1.0, [2]).nodes.tolist() == [0, 1, 2]
