"""A planner in a loop: the present mesh carried from the last cycle by flips (Mesh.carried_to, plan(previous=...))."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import topochannel as tc
from topochannel import channel, planner
from topochannel.examples import road_scene
from topochannel.mesh import Mesh, MeshError, corner_nodes
from topochannel.predicates import orient2d
from topochannel.sim import SimConfig, simulate
from topochannel.synthetic import synthetic_scenario

from helpers import check_valid_mesh, mesh_triangles
from regression import digest


@settings(derandomize=True, max_examples=80, deadline=None)
@given(st.integers(0, 10_000), st.integers(5, 60), st.floats(0.01, 1.5), st.booleans())
def test_a_carried_mesh_is_the_new_positions_delaunay_mesh(seed, n, step, corners_move):
    rng = np.random.default_rng(seed)
    box = corner_nodes(np.array([0.0, 0.0, 10.0, 10.0]), 5.0)
    old = np.vstack([rng.uniform(0.0, 10.0, (n, 2)), box])
    new = old.copy()
    new[:n] += rng.normal(0.0, step, (n, 2))
    if corners_move:  # the helper corners follow a node past the area: the hull moves, and stays the hull
        new[n:] += rng.uniform(-1.0, 1.0, (4, 2))
    mesh = Mesh(old, np.zeros(len(old)))
    carried = mesh.carried_to(new)
    s = mesh.simplices
    upright = np.all(orient2d(new[s[:, 0]], new[s[:, 1]], new[s[:, 2]]) > 0)
    if carried is None:
        # Only where an old triangle turned over (then the motion is followed by flips, which can still fail).
        assert not upright
        return
    assert carried.points.tobytes() == new.tobytes()
    check_valid_mesh(carried)
    # Random positions are in general position: the Delaunay mesh is unique.
    assert mesh_triangles(carried) == mesh_triangles(Mesh(new, np.zeros(len(new)), backend="incremental"))


def test_carried_to_refuses_what_it_cannot_carry():
    pts = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0], [2.0, 2.0]])
    mesh = Mesh(pts, np.zeros(5), walls=np.array([[0, 4]]))
    moved = pts.copy()
    moved[4] = [2.5, 0.3]
    assert 2.0 + (0.3 - 2.0) != 0.3  # old + (new - old) rounds off the new position: it must not be used
    carried = mesh.carried_to(moved, radii=np.full(5, 0.1))
    assert carried is not None and carried.radii.tolist() == [0.1] * 5 and carried.walls.tolist() == [[0, 4]]
    assert carried.points.tobytes() == moved.tobytes()
    assert mesh_triangles(carried) == mesh_triangles(Mesh(moved, np.zeros(5)))
    hull = pts.copy()
    hull[0] = [-0.5, -0.2]  # a hull node moved, and the hull is still the four corners
    assert mesh_triangles(mesh.carried_to(hull)) == mesh_triangles(Mesh(hull, np.zeros(5)))
    out = pts.copy()
    out[4] = [5.0, 2.0]  # a node left the hull
    assert mesh.carried_to(out) is None
    assert mesh.carried_to(pts[:4]) is None  # other nodes
    bad = moved.copy()
    bad[4, 0] = np.nan
    assert mesh.carried_to(bad) is None
    # Radii it is given are checked as Mesh checks them (they were once taken as they came, NaN and all).
    for radii, what in ((np.r_[0.1, 0.1, -0.2, 0.1, 0.1], "radius 2 must be a finite number >= 0 m, got -0.2"),
                        (np.r_[0.1, np.nan, 0.1, 0.1, 0.1], "radius 1 must be a finite number >= 0 m, got nan"),
                        (np.full(4, 0.1), r"radii must be an \(5,\) array, one per point, got shape \(4,\)")):
        with pytest.raises(MeshError, match=what):
            mesh.carried_to(moved, radii=radii)


def test_a_node_past_an_edge_is_followed_by_flips():
    # Node 4 crosses the diagonal between nodes 1 and 5: triangle (1, 5, 4) turns over, so the old triangles are no
    # triangulation at the new positions; the straight motion there is followed by certificate flips instead.
    pts = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0], [1.0, 1.2], [3.0, 2.9]])
    mesh = Mesh(pts, np.zeros(6))
    new = pts.copy()
    new[4] = [3.8, 1.3]
    s = mesh.simplices
    assert np.any(orient2d(new[s[:, 0]], new[s[:, 1]], new[s[:, 2]]) <= 0)
    carried = mesh.carried_to(new)
    assert carried is not None and carried.points.tobytes() == new.tobytes()
    check_valid_mesh(carried)
    assert mesh_triangles(carried) == mesh_triangles(Mesh(new, np.zeros(6), backend="incremental"))


def test_a_node_past_an_edge_with_the_hull_moving_too():
    pts = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0], [1.0, 1.2], [3.0, 2.9]])
    new = pts.copy()
    new[4] = [3.8, 1.3]  # past the edge between nodes 1 and 5, as above
    new[2] = [4.5, 4.3]  # and a hull node moves: moved first, then the others' motion is followed
    carried = Mesh(pts, np.zeros(6)).carried_to(new)
    assert carried is not None
    check_valid_mesh(carried)
    assert mesh_triangles(carried) == mesh_triangles(Mesh(new, np.zeros(6), backend="incremental"))


@pytest.mark.parametrize("backend, old_xy, new_xy, made", [
    ("scipy", [[0.9, 2.1], [1.5, 1.9]], [[2.1, 1.7], [1.5, 1.9]], (False, True)),  # node 0 passes through node 1
    ("incremental", [[2.7, 6.1], [4.2, 6.1]], [[4.2, 6.1], [2.7, 6.1]], (False, False)),  # they swap places exactly
])
def test_nodes_meeting_on_one_spot_give_no_broken_mesh(backend, old_xy, new_xy, made):
    # Where two nodes meet, a certificate fails with its four nodes not in convex position; its flip left the
    # neighbour entries out of step. The update now refuses such a result (None: the plan triangulates anew) or
    # gives the new triangulation's mesh; which of the two each way gives here is pinned (``made``).
    box = [[-5.0, -5.0], [15.0, -5.0], [15.0, 15.0], [-5.0, 15.0]]
    old, new = np.array(old_xy + box), np.array(new_xy + box)
    mesh = Mesh(old, np.zeros(6), backend=backend)
    outs = (mesh.carried_to(new), mesh.moved(old, new - old, 0.0, 1.0))
    assert tuple(out is not None for out in outs) == made
    for out in outs:
        if out is not None:
            check_valid_mesh(out)
            assert mesh_triangles(out) == mesh_triangles(Mesh(new, np.zeros(6), backend="incremental"))


def _views(seed, times):
    sc = synthetic_scenario(seed)
    return sc, [sc.scene_at(t, sc.start) for t in times]


@pytest.mark.parametrize("seed", [1, 3, 6])
def test_plan_carries_the_last_cycles_mesh_and_plans_as_without_it(seed):
    # Seeds 1 and 6 have co-circular boundary rectangles in their meshes where Qhull and the flips took different
    # diagonals before the tie rule.
    sc, views = _views(seed, [0.0, 0.1, 0.2, 0.3])
    prev = None
    for k, v in enumerate(views):
        warm = tc.plan(v.scene, v.ego, sc.goal, previous=prev)
        cold = tc.plan(v.scene, v.ego, sc.goal)
        assert warm.carried == (k > 0) and not cold.carried and cold.mesh is not None
        assert warm.mesh.points.tobytes() == cold.mesh.points.tobytes()
        check_valid_mesh(warm.mesh)
        assert mesh_triangles(warm.mesh) == mesh_triangles(cold.mesh)
        assert warm.status == cold.status and len(warm.segments) == len(cold.segments)
        for a, b in zip(warm.segments, cold.segments):
            assert a.triangles.tolist() == b.triangles.tolist() and a.t_end == b.t_end
        assert np.array_equal(warm.path, cold.path)
        prev = warm


def test_plan_triangulates_anew_where_the_nodes_are_not_the_last_cycles():
    sc, (v0, v1) = _views(3, [0.0, 0.1])
    first = tc.plan(v0.scene, v0.ego, sc.goal)
    s = v1.scene
    fewer = tc.Scene(s.positions[1:], s.velocities[1:], s.radii[1:], s.kinds[1:], area=s.area,
                     walls=s.walls - 1)  # the first node is a pedestrian; walls join boundary nodes after it
    assert not tc.plan(fewer, v1.ego, sc.goal, previous=first).carried
    wider = tc.Scene(s.positions, s.velocities, s.radii, s.kinds, area=s.area + [-1, 0, 0, 0], walls=s.walls)
    warm = tc.plan(wider, v1.ego, sc.goal, previous=first)  # the helper corners moved: still carried
    assert warm.carried and mesh_triangles(warm.mesh) == mesh_triangles(tc.plan(wider, v1.ego, sc.goal).mesh)
    unwalled = tc.Scene(s.positions, s.velocities, s.radii, s.kinds, area=s.area)
    assert not tc.plan(unwalled, v1.ego, sc.goal, previous=first).carried
    other_walls = s.walls.copy()
    other_walls[0] = [other_walls[0, 0], other_walls[2, 1]]  # as many walls, one of them another pair
    rewalled = tc.Scene(s.positions, s.velocities, s.radii, s.kinds, area=s.area, walls=other_walls)
    assert not tc.plan(rewalled, v1.ego, sc.goal, previous=first).carried
    wider_peds = tc.Scene(s.positions, s.velocities, s.radii + 0.1, s.kinds, area=s.area, walls=s.walls)
    warm = tc.plan(wider_peds, v1.ego, sc.goal, previous=first)  # other radii: carried, with the new radii
    assert warm.carried and warm.mesh.radii.tolist() == (s.radii + 0.1).tolist() + [0.0] * 4
    other = tc.PlannerConfig(mesh_backend="scipy")
    assert not tc.plan(s, v1.ego, sc.goal, config=other, previous=first).carried
    assert tc.plan(s, v1.ego, sc.goal, previous=first).carried
    with pytest.raises(tc.InvalidConfigError, match="previous must be a Plan"):
        tc.plan(s, v1.ego, sc.goal, previous=first.mesh)


def test_a_warm_started_run_carries_every_cycle_and_stays_delaunay():
    seen = []

    def observe(k, t, ego, p):
        if p is not None:
            check_valid_mesh(p.mesh)
            seen.append(p.carried)

    sc = synthetic_scenario(5)
    for method in ("astar", "channel-sequence"):
        seen.clear()
        warm = simulate(sc, method, sim=SimConfig(max_cycles=15), observer=observe)  # the default: warm-started
        assert seen[0] is False and all(seen[1:]) and len(seen) == 15
        seen.clear()
        cold = simulate(sc, method, sim=SimConfig(max_cycles=15, warm_start=False), observer=observe)
        assert seen == [False] * 15  # every cycle triangulated anew
        assert warm.cycle_status == cold.cycle_status and np.array_equal(warm.ego, cold.ego)
    with pytest.raises(tc.InvalidConfigError, match="warm_start"):
        SimConfig(warm_start="yes")


def _advanced(scene, t):
    return tc.Scene(scene.positions_at(t), scene.velocities, scene.radii, scene.kind_codes, area=scene.area,
                    walls=scene.walls)


def _spy_warm_carry(monkeypatch):
    """Record each call of channel._warm_carry as (its positions, radii, the mesh it gave)."""
    calls = []
    carry = channel._warm_carry

    def spy(warm, t, at, radii):
        m = carry(warm, t, at, radii)
        calls.append((at.copy(), radii.copy(), m))
        return m

    monkeypatch.setattr(channel, "_warm_carry", spy)
    return calls


@pytest.mark.parametrize("backend", ["incremental", "scipy"])
def test_a_loop_carries_the_last_cycles_predicted_mesh_where_an_update_gives_up(monkeypatch, backend):
    # On these synthetic roads some predicted meshes come after windows of 2.5-4.5 s, past the kinetic update's
    # bound (PlannerConfig.max_due): the loop carries the last cycle's mesh of that time instead of triangulating.
    calls = _spy_warm_carry(monkeypatch)
    cfg = tc.PlannerConfig(mesh_backend=backend)
    made = []
    for seed in (1, 2, 3, 4):
        scene, ego, goal = road_scene(seed)
        first = len(calls)
        last = tc.plan(scene, ego, goal, config=cfg)
        for k in (1, 2, 3):
            here = _advanced(scene, 0.1 * k)
            if k == 2:  # other radii than the last cycle's: the carried meshes take this cycle's
                here = tc.Scene(here.positions, here.velocities, here.radii + 0.05, here.kind_codes, area=here.area,
                                walls=here.walls)
            warm = tc.plan(here, ego, goal, config=cfg, previous=last)
            cold = tc.plan(here, ego, goal, config=cfg)
            assert digest(warm) == digest(cold)
            for a, b in zip(warm.segments, cold.segments):
                assert a.mesh.points.tobytes() == b.mesh.points.tobytes()
                assert a.mesh.radii.tobytes() == b.mesh.radii.tobytes()
                assert mesh_triangles(a.mesh) == mesh_triangles(b.mesh)
            last = warm
        made += [(at, radii, m, scene.walls) for at, radii, m in calls[first:] if m is not None]
    assert len(made) >= 4  # asked for where updates gave up, and carried (6 with the built-in backend, 5 with Qhull)
    for at, radii, m, walls in made:
        check_valid_mesh(m)
        assert m.points.tobytes() == at.tobytes() and m.radii.tobytes() == radii.tobytes()
        assert m.backend == backend and np.array_equal(m.walls, walls)
        new = Mesh(at, radii, walls, backend=backend)
        assert mesh_triangles(m) == mesh_triangles(new)
        assert np.array_equal(m.blocked_edges, new.blocked_edges) and np.array_equal(m.edges, new.edges)


def test_no_warm_carry_where_the_plans_meshes_are_all_new_or_the_last_cycles_are_others(monkeypatch):
    calls = _spy_warm_carry(monkeypatch)
    scene, ego, goal = road_scene(3)
    here = _advanced(scene, 0.1)
    rebuild = tc.PlannerConfig(mesh_updates="rebuild")
    warm = tc.plan(here, ego, goal, config=rebuild, previous=tc.plan(scene, ego, goal, config=rebuild))
    assert len(warm.segments) > 2 and calls == []  # every predicted mesh triangulated anew, as asked
    assert digest(warm) == digest(tc.plan(here, ego, goal))
    other = tc.plan(scene, ego, goal, config=tc.PlannerConfig(mesh_backend="scipy"))
    assert digest(tc.plan(here, ego, goal, previous=other)) == digest(warm) and calls == []  # another backend
    assert len(tc.plan(here, ego, goal, previous=tc.plan(scene, ego, goal)).segments) > 2 and calls  # the same one


def test_a_warm_mesh_is_carried_only_from_near_the_meshes_time(monkeypatch):
    rng = np.random.default_rng(7)
    box = corner_nodes(np.array([0.0, 0.0, 10.0, 10.0]), 5.0)
    pts = np.vstack([rng.uniform(0.0, 10.0, (30, 2)), box])
    a, b = Mesh(pts, np.zeros(len(pts))), Mesh(pts + [0.01, 0.0], np.zeros(len(pts)))
    used = []
    carried_to = Mesh.carried_to

    def spy(self, points, radii=None):
        used.append(self)
        return carried_to(self, points, radii)

    monkeypatch.setattr(Mesh, "carried_to", spy)
    warm = ((1.0, a), (2.0, b))
    at = pts.copy()
    at[:30] += rng.normal(0.0, 0.05, (30, 2))
    radii = np.full(len(pts), 0.2)
    for t, source in ((1.3, a), (1.5, a), (1.6, b), (2.0 + channel.WARM_GAP, b), (0.5, a)):
        used.clear()
        m = channel._warm_carry(warm, t, at, radii)
        assert used == [source] and m.points.tobytes() == at.tobytes() and m.radii.tolist() == radii.tolist()
        assert mesh_triangles(m) == mesh_triangles(Mesh(at, radii))
    for t in (2.51, 0.49, -3.0):
        used.clear()
        assert channel._warm_carry(warm, t, at, radii) is None and used == []


def test_the_warm_meshes_are_the_last_plans_predicted_meshes_once_each():
    scene, ego, goal = road_scene(3)
    first = tc.plan(scene, ego, goal)
    assert len(first.segments) > 2
    warm = planner._warm_meshes(first)
    meshes = {id(s.mesh) for s in first.segments} - {id(first.mesh)}
    assert len(warm) == len(meshes) and {id(m) for _, m in warm} == meshes
    assert [t for t, _ in warm] == sorted({s.mesh_time for s in first.segments if s.mesh is not first.mesh})
    assert planner._warm_meshes(tc.plan(scene, ego, goal, method="astar")) == ()  # one segment, on the present mesh
