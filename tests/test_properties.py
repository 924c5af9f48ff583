"""Property tests on random road scenes: invariants every plan must keep, whatever the pedestrians do."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import topochannel as tc
from topochannel.boundary import boundary_nodes, boundary_spacing
from topochannel.geometry import in_triangles
from topochannel.planner import segment_portals

LENGTH, WIDTH = 30.0, 7.0
EGO = tc.Ego([1.0, WIDTH / 2], 2.0, 1.0)
GOAL = np.array([LENGTH - 1.0, WIDTH / 2])
PADDING = 0.2
ROAD = np.array([[-2.0, 0.0], [LENGTH + 2, 0.0], [LENGTH + 2, WIDTH], [-2.0, WIDTH], [-2.0, 0.0]])


def random_scene(seed: int, n: int, max_speed: float) -> tc.Scene:
    """Pedestrians anywhere around the road with velocities in any direction, and the closed road boundary."""
    rng = np.random.default_rng(seed)
    pos = np.column_stack([rng.uniform(4.0, LENGTH - 2.0, n), rng.uniform(-4.0, WIDTH + 4.0, n)])
    ang = rng.uniform(0, 2 * np.pi, n)
    vel = rng.uniform(0, max_speed, n)[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])
    bpos, walls = boundary_nodes([ROAD], boundary_spacing(EGO.radius, PADDING))
    return tc.Scene(np.vstack([pos, bpos]), np.vstack([vel, np.zeros_like(bpos)]),
                    np.concatenate([np.full(n, 0.3), np.zeros(len(bpos))]),
                    ["dynamic"] * n + ["virtual"] * len(bpos), area=[-2.0, -5.0, LENGTH + 2, WIDTH + 5],
                    walls=walls + n)


scenes = st.tuples(st.integers(0, 10**6), st.integers(0, 16), st.sampled_from([0.5, 1.0, 1.5]))
methods = st.sampled_from(["channel-sequence", "channel-sequence", "timed-astar", "astar"])
modes = st.sampled_from(tc.config.EVENT_MODES)
SETTINGS = settings(derandomize=True, max_examples=40, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def _check_plan(p: tc.Plan, scene: tc.Scene) -> None:
    assert isinstance(p.status, tc.PlanStatus)
    if not p.ok:
        assert p.path is None
    else:
        assert p.path is not None and np.allclose(p.path[0], EGO.position)
        if p.status is tc.PlanStatus.SUCCESS:
            assert np.allclose(p.path[-1], GOAL)
        # The path never leaves the road (a convex rectangle): no path crosses a boundary polyline.
        assert np.all((p.path[:, 1] > 0) & (p.path[:, 1] < WIDTH))
        assert np.all((p.path[:, 0] > -2.0) & (p.path[:, 0] < LENGTH + 2))
    segs = p.segments
    extra = EGO.radius + PADDING
    radii = np.concatenate([scene.radii, np.zeros(4)])
    for j, seg in enumerate(segs):
        tri = np.asarray(seg.triangles)
        assert tri.ndim == 2 and tri.shape[1] == 3 and np.issubdtype(tri.dtype, np.integer)
        # Consecutive channel triangles share an edge: exactly two node ids.
        for a, b in zip(tri[:-1], tri[1:]):
            assert len(set(a.tolist()) & set(b.tolist())) == 2
        # The portals crossed are never walls or edges crossing walls.
        tris, sides = seg.mesh_triangles, seg.exit_sides
        assert not seg.mesh.blocked[tris[:-1], sides].any()
        left, right = segment_portals(seg)
        wall_keys = set(map(tuple, np.sort(scene.walls, axis=1).tolist()))
        assert not any(tuple(sorted((int(a), int(b)))) in wall_keys for a, b in zip(left, right))
        assert seg.t_end >= seg.t_start
        if j:
            prev = segs[j - 1]
            assert sorted(tri[0].tolist()) == sorted(prev.triangles[-1].tolist())  # the anchor triangle
            assert seg.t_start > prev.t_start
            assert seg.t_start == prev.t_end
            assert np.allclose(seg.start, prev.subgoal)
        else:
            assert seg.t_start == 0.0 and np.allclose(seg.start, EGO.position)
        if not np.array_equal(seg.subgoal, GOAL):
            at = p.positions_at(seg.t_end)
            corners = at[tri[-1]]
            assert in_triangles(corners[None], seg.subgoal, tol=1e-7)[0]
            dist = np.linalg.norm(corners - seg.subgoal, axis=1)
            assert np.all(dist >= radii[tri[-1]] + extra - 1e-7)


@SETTINGS
@given(scenes, methods, modes)
def test_plan_invariants_on_random_scenes(params, method, mode):
    seed, n, max_speed = params
    scene = random_scene(seed, n, max_speed)
    cfg = tc.PlannerConfig(padding=PADDING, event_mode=mode, event_resolution=0.1)
    p = tc.plan(scene, EGO, GOAL, method=method, config=cfg)
    _check_plan(p, scene)


@settings(derandomize=True, max_examples=25, deadline=None)
@given(st.integers(0, 10**6), st.integers(0, 12), st.integers(1, 3))
def test_invariants_with_more_hops_and_few_segments(seed, n, hops):
    scene = random_scene(seed, n, 1.0)
    cfg = tc.PlannerConfig(padding=PADDING, hops=hops, max_segments=3)
    p = tc.plan(scene, EGO, GOAL, config=cfg)
    _check_plan(p, scene)
    assert len(p.segments) <= 3


def test_random_scenes_exercise_the_interesting_cases():
    """The property tests are only as good as the plans they see: successes and several segments occur."""
    seen = set()
    multi = 0
    for seed in range(12):
        p = tc.plan(random_scene(seed, seed % 8, 1.0), EGO, GOAL, config=tc.PlannerConfig(padding=PADDING))
        seen.add(p.status)
        multi += len(p.segments) > 1
    assert tc.PlanStatus.SUCCESS in seen and len(seen) >= 3
    assert multi >= 4
