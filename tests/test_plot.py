"""Pictures: plan figures, latency plots, closed-loop animations and the show / animate commands."""

import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

import topochannel as tc
from topochannel.examples import road_scene
from topochannel.formats import save_scenario
from topochannel.plot import (
    Frame,
    MethodState,
    PlotError,
    channel_collections,
    closed_loop_frames,
    colliding_objects,
    draw_frame,
    new_figure,
    plot_corridor,
    plot_latency,
    plot_plan,
    render_animation,
    save_figure,
)
from topochannel.scenario import Scenario, Track
from topochannel.synthetic import synthetic_scenario

ROAD = np.array([[-1.0, 0.0], [11.0, 0.0], [11.0, 4.0], [-1.0, 4.0], [-1.0, 0.0]])


def tiny_scenario(objects=None, start=(1.0, 2.0), goal=(9.0, 2.0)) -> Scenario:
    """A 12 m by 4 m closed road: one pedestrian crossing and one parked car unless told otherwise."""
    if objects is None:
        objects = [
            Track("ped", "dynamic", 0.3, [0.0, 10.0], [[5.0, -2.0], [5.0, 8.0]]),
            Track("car", "static", 0.3, [0.0], [[8.0, 5.5]], length=2.0, width=1.0, yaw=[0.0]),
        ]
    return Scenario("tiny", 0.1, 10.0, np.array(start), np.array(goal), 2.0, 0.5, np.array([-1.0, -3.0, 11.0, 7.0]),
                    [ROAD], objects)


def image_stats(path):
    im = Image.open(path)
    a = np.asarray(im.convert("RGB"), dtype=float)
    return im.size, a.std(), len(np.unique(a.reshape(-1, 3), axis=0))


@pytest.fixture(scope="module")
def multi_segment():
    scene, ego, goal = road_scene(3)
    p = tc.plan(scene, ego, goal, method="channel-sequence")
    assert len(p.segments) >= 2, "the fixture needs a plan with several segments"
    return scene, ego, goal, p


def test_plan_figure_has_requested_size_and_is_not_blank(multi_segment, tmp_path):
    scene, ego, goal, p = multi_segment
    fig = plot_plan(p, scene, ego=ego, goal=goal, size_px=(640, 360), dpi=80)
    out = save_figure(fig, tmp_path / "plan.png")
    size, std, colours = image_stats(out)
    assert size == (640, 360)
    assert std > 10 and colours > 20


def test_drawn_channel_polygons_are_the_plans_triangles(multi_segment):
    scene, ego, goal, p = multi_segment
    fig = plot_plan(p, scene)
    colls = channel_collections(fig)
    assert len(colls) == len(p.segments)
    for seg, coll in zip(p.segments, colls):
        expected = seg.mesh.points[seg.triangles]
        drawn = np.array([path.vertices[:3] for path in coll.get_paths()])
        np.testing.assert_array_equal(drawn, expected)
        assert f"[{seg.t_start:.2f}, {seg.t_end:.2f}] s" in coll.get_label()
    anchors = {c.get_gid(): c for c in fig.axes[0].collections if (c.get_gid() or "").startswith("anchor-")}
    assert len(anchors) == len(p.segments) - 1
    for j in range(1, len(p.segments)):
        prev, seg = p.segments[j - 1], p.segments[j]
        # The anchor is the triangle both segments share: the same three node ids.
        assert sorted(prev.triangles[-1]) == sorted(seg.triangles[0])
        drawn = anchors[f"anchor-{j}"].get_paths()[0].vertices[:3]
        np.testing.assert_array_equal(drawn, seg.mesh.points[seg.triangles[0]])


def test_transmitted_velocities_are_drawn_at_the_receiving_nodes(multi_segment):
    scene, ego, goal, p = multi_segment
    received = p.transmission.received[: p.n_scene_nodes]
    assert received.any()
    ax = plot_plan(p, scene).axes[0]
    q = next(c for c in ax.collections if c.get_gid() == "transmitted")
    np.testing.assert_array_equal(q.get_offsets(), p.points[: p.n_scene_nodes][received])
    np.testing.assert_allclose(np.column_stack([q.U, q.V]), p.velocities[: p.n_scene_nodes][received])
    own = next(c for c in ax.collections if c.get_gid() == "velocity")
    assert len(own.get_offsets()) == int(np.any(scene.velocities != 0, axis=1).sum())


def test_plan_without_segments_still_draws():
    scene, ego, goal = road_scene(0)
    p = tc.plan(scene, ego, goal, method="channel-sequence")
    assert not p.segments  # seed 0 has no channel now
    fig = plot_plan(p, scene)
    assert channel_collections(fig) == []
    mesh = next(c for c in fig.axes[0].collections if c.get_gid() == "mesh")
    assert len(mesh.get_segments()) > len(p.points)


def test_save_rejects_bad_paths(tmp_path):
    fig = new_figure((100, 100))
    with pytest.raises(PlotError, match="does not exist"):
        save_figure(fig, tmp_path / "missing" / "plan.png")
    (tmp_path / "file").write_text("x")
    with pytest.raises(PlotError, match="file is not a directory"):
        save_figure(fig, tmp_path / "file" / "plan.png")
    with pytest.raises(PlotError, match=r"\.png, \.svg, \.pdf"):
        save_figure(fig, tmp_path / "plan.jpg")
    with pytest.raises(PlotError, match="10000x10000"):
        new_figure((5, 100))


def test_latency_plot_draws_milliseconds_and_percentiles(tmp_path):
    lat = {"astar": [0.001, 0.002, 0.004], "channel-sequence": np.full(100, 0.01)}
    fig = plot_latency(lat, size_px=(400, 300), dpi=50)
    lines = {ln.get_gid(): ln for ln in fig.axes[0].lines}
    np.testing.assert_allclose(lines["latency-astar"].get_ydata(), [1.0, 2.0, 4.0])
    assert "p50 2.00 ms" in lines["latency-astar"].get_label()
    assert "p99 10.00 ms" in lines["latency-channel-sequence"].get_label()
    assert lines["latency-channel-sequence"].get_color() == "tab:red"
    size, std, _ = image_stats(save_figure(fig, tmp_path / "lat.png"))
    assert size == (400, 300) and std > 5


@pytest.mark.parametrize("bad, match", [({}, "at least one"), ({"astar": []}, "no cycles"),
                                        ({"astar": [0.1, -1.0]}, r"\['astar'\]\[1\]"),
                                        ({"astar": [np.nan]}, r"\['astar'\]\[0\]")])
def test_latency_plot_rejects_bad_input(bad, match):
    with pytest.raises(PlotError, match=match):
        plot_latency(bad)


def test_colliding_objects_hand_checked():
    car = Track("car", "static", 0.3, [0.0], [[1.9, 0.0]], length=2.0, width=1.0, yaw=[0.0])
    turned = Track("turned", "static", 0.3, [0.0], [[0.0, 1.4]], length=2.0, width=1.0, yaw=[0.0])
    ped = Track("ped", "dynamic", 0.3, [0.0, 1.0], [[-1.2, 0.0], [-1.2, 10.0]])
    sc = Scenario("c", 0.1, 5.0, np.zeros(2), np.array([3.0, 3.0]), 1.0, 1.0, np.array([-5.0, -5.0, 5.0, 5.0]),
                  [], [car, turned, ped])
    # Ego disc of radius 1 at the origin: the car's near edge is at x = 0.9, the turned car's at y = 0.9 (its
    # half width 0.5 along y), the pedestrian's disc edge at 1.2 - 0.3 = 0.9 until it walks away.
    assert colliding_objects(sc, 0.0, [0.0, 0.0]) == (0, 1, 2)
    assert colliding_objects(sc, 0.0, [0.0, 0.0], radius=0.85) == ()
    assert colliding_objects(sc, 1.0, [0.0, 0.0]) == (0, 1)
    assert colliding_objects(sc, 0.0, [-0.2, -0.2]) == (2,)
    assert colliding_objects(sc, 0.0, [1.9, 0.0]) == (0,)  # inside the box


def test_driver_moves_at_speed_and_stops_at_the_goal():
    sc = tiny_scenario(objects=[])
    frames = closed_loop_frames(sc, ["astar"], duration=10.0)
    # 8 m at 2 m/s in steps of 0.2 m: 0.4 m from the goal after 38 steps, inside the simulator's 0.5 m goal
    # tolerance, where the run ends.
    assert len(frames) == 39
    np.testing.assert_allclose([f.t for f in frames], 0.1 * np.arange(39))
    pos = np.array([f.methods["astar"].position for f in frames])
    np.testing.assert_allclose(pos[:, 0], 1.0 + 0.2 * np.arange(39), atol=1e-9)
    np.testing.assert_allclose(pos[:, 1], 2.0)
    assert frames[-1].methods["astar"].reached and not frames[-2].methods["astar"].reached
    assert frames[-1].methods["astar"].plan is None


def test_driver_records_collisions_and_frame_count():
    # A pedestrian standing on the ego's start: collision at t = 0 for every method, and the run goes on.
    ped = Track("ped", "static", 0.3, [0.0], [[1.5, 2.0]])
    sc = tiny_scenario(objects=[ped])
    frames = closed_loop_frames(sc, "astar,timed-astar", duration=0.45)
    assert len(frames) == 6  # t = 0 .. 0.5 s in steps of 0.1 s
    assert list(frames[0].methods) == ["astar", "timed-astar"]
    for s in frames[0].methods.values():
        assert s.collision and s.colliding == (0,)


def test_animation_has_expected_frames_and_size(tmp_path):
    sc = tiny_scenario()
    frames = closed_loop_frames(sc, ["channel-sequence", "astar"], duration=0.5)
    assert len(frames) == 6
    n = render_animation(sc, frames, tmp_path / "run.gif", every=2, size_px=(320, 160), dpi=40, progress=False)
    assert n == 3
    im = Image.open(tmp_path / "run.gif")
    assert im.n_frames == 3 and im.size == (320, 160)
    pixels = []
    for k in range(im.n_frames):
        im.seek(k)
        pixels.append(np.asarray(im.convert("RGB"), dtype=float))
    assert all(p.std() > 10 for p in pixels)
    assert not np.array_equal(pixels[0], pixels[1])  # the clock and the egos move


def test_a_frame_of_an_area_past_the_floats_is_refused_by_name():
    """An area of +-1e308 m is a valid scenario, but its sides are past what a float holds: the animation once drew
    it to the end with eight lines of matplotlib's overflow warnings."""
    tiny = tiny_scenario()
    sc = Scenario("huge", 0.1, 10.0, tiny.start, tiny.goal, 2.0, 0.5, np.array([-1e308, -1e308, 1e308, 1e308]),
                  [ROAD], tiny.objects)
    ax = new_figure((300, 150), 50).add_subplot()
    state = MethodState(np.array([5.0, 2.0]), None, True, ())
    with pytest.raises(PlotError, match=r"the view \(-1e\+308, -1e\+308\) to \(1e\+308, 1e\+308\) m cannot be drawn"):
        draw_frame(ax, sc, Frame(1.0, {"astar": state}), "astar")


def test_frame_outlines_the_colliding_object_in_red():
    sc = tiny_scenario()
    fig = new_figure((300, 150), 50)
    ax = fig.add_subplot()
    state = MethodState(np.array([5.0, 2.0]), None, True, (0,))
    art = draw_frame(ax, sc, Frame(1.0, {"astar": state}), "astar")
    from matplotlib.colors import to_rgba

    assert art["objects"][0].get_edgecolor()[:3] == to_rgba("red")[:3]
    assert art["objects"][1].get_edgecolor()[:3] != to_rgba("red")[:3]
    assert art["clock"].get_text().strip() == "t =   1.0 s"
    assert art["egos"]["astar"].get_linestyle() == "--"


def test_animation_rejects_bad_input(tmp_path):
    sc = tiny_scenario()
    frames = [Frame(0.0, {"astar": MethodState(sc.start, None, False)})]
    with pytest.raises(PlotError, match="does not exist"):
        render_animation(sc, frames, tmp_path / "nope" / "run.gif", progress=False)
    with pytest.raises(PlotError, match=r"\.gif, \.mp4"):
        render_animation(sc, frames, tmp_path / "run.avi", progress=False)
    with pytest.raises(PlotError, match="no frames"):
        render_animation(sc, [], tmp_path / "run.gif", progress=False)
    with pytest.raises(PlotError, match="'channel-sequence' is not one of"):
        render_animation(sc, frames, tmp_path / "run.gif", "channel-sequence", progress=False)
    # Each was Python's AttributeError or TypeError, or a value cut to a whole one
    with pytest.raises(PlotError, match="frames must be a sequence of Frame, got int at index 1"):
        render_animation(sc, [frames[0], 2], tmp_path / "run.gif", progress=False)
    with pytest.raises(PlotError, match="frames must be a sequence of Frame, got int$"):
        render_animation(sc, 3, tmp_path / "run.gif", progress=False)
    with pytest.raises(PlotError, match="every must be a whole number >= 1, got 2.5"):
        render_animation(sc, frames, tmp_path / "run.gif", every=2.5, progress=False)
    with pytest.raises(tc.InvalidConfigError, match="duration must be a finite number > 0 s, got '1'"):
        closed_loop_frames(sc, "astar", duration="1")
    assert not (tmp_path / "run.gif").exists()
    assert render_animation(sc, (f for f in frames), tmp_path / "run.gif", progress=False) == 1  # a generator
    with pytest.raises(tc.InvalidConfigError, match="'dijkstra' is not valid"):
        closed_loop_frames(sc, "astar,dijkstra", duration=0.1)
    with pytest.raises(tc.InvalidConfigError, match="each method once"):
        closed_loop_frames(sc, "astar,astar", duration=0.1)


def run_cli(capsys, *argv):
    from topochannel.cli import main

    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


def test_cli_show_writes_requested_size(tmp_path, capsys):
    out = tmp_path / "plan.png"
    rc, stdout, err = run_cli(capsys, "show", "--synthetic", "1", "--method", "astar", "--size", "500x300",
                              "--dpi", "60", "--out", str(out))
    assert rc == 0, err
    assert "astar" in stdout
    size, std, _ = image_stats(out)
    assert size == (500, 300) and std > 10


@pytest.mark.parametrize("argv, match", [
    (["show", "--synthetic", "0", "--method", "dijkstra", "--out", "{tmp}/p.png"], "'dijkstra' is not valid"),
    (["show", "--synthetic", "0", "--out", "{tmp}/missing/p.png"], "does not exist"),
    (["show", "--synthetic", "0", "--size", "big", "--out", "{tmp}/p.png"], "WIDTHxHEIGHT"),
    (["show", "{tmp}/none.json", "--out", "{tmp}/p.png"], "none.json"),
    (["show", "--synthetic", "3", "--corridor", "8", "--out", "{tmp}/p.png"], "segment=8 must be an index from 0 to 7"),
    (["show", "--synthetic", "3", "--corridor", "1", "--at", "99", "--out", "{tmp}/p.png"], "segment 1's window"),
    (["show", "--synthetic", "3", "--at", "1", "--out", "{tmp}/p.png"], "give --corridor"),
    (["animate", "--synthetic", "0", "--methods", "astar,rrt", "--out", "{tmp}/r.gif"], "'rrt' is not valid"),
    (["animate", "--synthetic", "0", "--out", "{tmp}/missing/r.gif"], "does not exist"),
    # a folder that is a file (it said the folder does not exist)
    (["show", "--synthetic", "0", "--out", "{tmp}/afile.txt/p.png"], r"afile\.txt is not a directory"),
    (["animate", "--synthetic", "0", "--methods", "astar", "--select", "timed-astar", "--out", "{tmp}/r.gif"],
     "not one of --methods"),
])
def test_cli_bad_input_is_one_line_and_exit_2(tmp_path, capsys, argv, match):
    (tmp_path / "afile.txt").write_text("")
    rc, _, err = run_cli(capsys, *[a.format(tmp=tmp_path) for a in argv])
    assert rc == 2
    assert len(err.strip().splitlines()) == 1
    assert err.startswith("topochannel: error:") and __import__("re").search(match, err)


def test_corridor_figure_draws_the_free_space_and_the_portals(multi_segment, tmp_path):
    import shapely

    _, ego, _, p = multi_segment
    c = p.corridor(1)
    fig = plot_corridor(c, ego.radius + 0.2, size_px=(600, 400), dpi=80)
    ax = fig.axes[0]
    by_gid = {a.get_gid(): a for a in ax.collections}
    # Each patch is a piece of the free space: its outer ring, then its holes.
    rings = [q.to_polygons() for q in by_gid["free-space"].get_paths()]
    drawn = [shapely.Polygon(r[0], r[1:]) for r in rings]
    free = c.free_space(ego.radius + 0.2)
    assert len(drawn) == len(shapely.get_parts(free))
    assert shapely.union_all(drawn).symmetric_difference(free).area < 1e-9
    assert np.allclose(np.array([q.vertices[:3] for q in by_gid["corridor-triangles"].get_paths()]), c.vertices)
    assert np.allclose(np.array(by_gid["portals"].get_segments()), c.portal_points)
    assert [t.get_text() for t in ax.texts] == [f"{w:.2f}" for w in c.portal_widths()]
    size, std, colours = image_stats(save_figure(fig, tmp_path / "corridor.png"))
    assert size == (600, 400) and std > 10 and colours > 20
    with pytest.raises(PlotError, match="Corridor"):
        plot_corridor(p, 1.0)
    with pytest.raises(PlotError, match="margin"):
        plot_corridor(c, 1.0, margin=-1.0)


def test_corridor_figure_with_holes_and_triangles_turned_over():
    import shapely

    # Synthetic road 4, A*: its one segment spans the whole path on the present mesh; 15 s on, walkers have turned
    # 6 of its triangles over and their grown discs hold holes in the free space.
    sc = synthetic_scenario(4)
    view = sc.scene_at(0.0)
    c = tc.plan(view.scene, view.ego, sc.goal, method="astar").corridor(0, 15.0)
    free = c.free_space(1.2)
    assert (~c.upright).sum() == 6 and sum(len(g.interiors) for g in shapely.get_parts(free)) == 3
    ax = plot_corridor(c, 1.2).axes[0]
    by_gid = {a.get_gid(): a for a in ax.collections}
    rings = [q.to_polygons() for q in by_gid["free-space"].get_paths()]
    drawn = shapely.union_all([shapely.Polygon(r[0], r[1:]) for r in rings])
    assert drawn.symmetric_difference(free).area < 1e-9 and drawn.area < shapely.union_all(
        [shapely.Polygon(r[0]) for r in rings]).area  # the holes are drawn as holes
    turned = np.array([q.vertices[:3] for q in by_gid["turned-triangles"].get_paths()])
    assert np.allclose(turned, c.vertices[~c.upright])
    assert ax.get_title().endswith(", 6 turned over")
    assert plot_corridor(c, 1.2, title="").axes[0].get_title() == ""


def test_corridor_figure_of_a_node_of_1e300_m(tmp_path):
    from topochannel.corridor import Corridor

    nodes, pos = np.array([[0, 1, 2]]), np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 3.0], [2.0, -1.0]])
    c = Corridor(0, 0.0, 0.0, 1.0, nodes, np.empty((0, 2), int), pos, np.array([0.1, 0.1, 0.1, 1e300]),
                 np.array([1.0, 1.0]), np.array([1.0, 1.0]))
    fig = plot_corridor(c, 0.5)  # Agg's renderer hangs on a circle of 1e15 m and more: it gets one that covers
    save_figure(fig, tmp_path / "huge.png")
    assert not fig.axes[0].collections[1].get_paths()  # no free space to draw


def test_cli_show_draws_a_corridor(tmp_path, capsys):
    out = tmp_path / "corridor.png"
    rc, stdout, err = run_cli(capsys, "show", "--synthetic", "3", "--corridor", "1", "--at", "2.0", "--size",
                              "500x300", "--dpi", "60", "--out", str(out))
    assert rc == 0, err
    assert "segment 1 of 8" in stdout and "t = 2.000 s after the plan" in stdout
    assert image_stats(out)[0] == (500, 300)
    # The clearance drawn is the plan's: the ego's radius and the planner's padding (not the scenario's, which
    # spaces its boundary nodes).
    padded = tiny_scenario()
    padded = Scenario(padded.name, padded.dt, padded.time_limit, padded.start, padded.goal, padded.speed,
                      padded.radius, padded.area, padded.boundaries, padded.objects, padding=1.0)
    path = save_scenario(padded, tmp_path / "padded.json")
    rc, stdout, err = run_cli(capsys, "show", str(path), "--corridor", "0", "--out", str(tmp_path / "c.png"))
    assert rc == 0, err
    assert "free space at clearance 0.7 m" in stdout  # radius 0.5 m and the default padding 0.2


def test_cli_animate_scenario_file_end_to_end(tmp_path, capsys):
    path = save_scenario(tiny_scenario(), tmp_path / "tiny.json")
    out = tmp_path / "run.gif"
    rc, stdout, err = run_cli(capsys, "animate", str(path), "--methods", "astar,timed-astar", "--duration", "0.3",
                              "--size", "240x120", "--dpi", "40", "--no-progress", "--out", str(out))
    assert rc == 0, err
    assert "4 frames" in stdout
    im = Image.open(out)
    assert im.n_frames == 4 and im.size == (240, 120)


def test_core_and_cli_do_not_import_matplotlib():
    code = "import sys, topochannel, topochannel.cli, topochannel.plot; assert 'matplotlib' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_mp4_without_ffmpeg_fails_before_simulating(tmp_path, capsys, monkeypatch):
    from matplotlib import animation

    monkeypatch.setattr(animation.writers, "is_available", lambda name: False)
    rc, _, err = run_cli(capsys, "animate", "--synthetic", "0", "--out", str(tmp_path / "run.mp4"))
    assert rc == 2 and "needs ffmpeg" in err and len(err.strip().splitlines()) == 1


def test_a_disc_far_larger_than_the_view_is_drawn_as_one_that_still_covers_it():
    # Agg hung drawing a circle of 1e15 m; a disc that covers the view is drawn with the radius that just does.
    from topochannel.plot._common import disc

    view = (0.0, 0.0, 30.0, 40.0)  # 50 m across
    assert disc((15.0, 20.0), 1e300, view).radius == 100.0  # at the view's centre: twice its size
    assert disc((15.0, 60.0), 1e15, view).radius == 140.0  # 40 m off the centre
    assert disc((15.0, 20.0), 3.0, view).radius == 3.0  # one the view shows is drawn as it is
    c = disc((15.0, 20.0), 1e300, view)
    for x, y in [(0, 0), (30, 0), (0, 40), (30, 40)]:  # the centre moved to a corner of the view still covers it
        assert np.hypot(x - 30.0, y - 40.0) < c.radius


def test_frame_draws_only_the_objects_present():
    # The pedestrian is recorded from 2 s: at 1 s only the car is drawn, at 3 s both.
    sc = tiny_scenario([Track("ped", "dynamic", 0.3, [2.0, 10.0], [[5.0, -2.0], [5.0, 8.0]], present_from=2.0),
                        Track("car", "static", 0.3, [0.0], [[8.0, 5.5]], length=2.0, width=1.0, yaw=[0.0])])
    for t, gids in ((1.0, ["object-1"]), (3.0, ["object-0", "object-1"])):
        fig = new_figure((300, 150), 50)
        state = MethodState(np.array([1.0, 2.0]), None, False, ())
        art = draw_frame(fig.add_subplot(), sc, Frame(t, {"astar": state}), "astar")
        assert [p.get_gid() for p in art["objects"]] == gids


def test_the_benchmark_chart_leaves_the_process_matplotlib_backend_alone(tmp_path):
    """It once set the Agg backend on import and drew with pyplot: a notebook or GUI user's plotting changed."""
    code = ("import matplotlib; matplotlib.use('svg'); from topochannel.plot.bench_chart import bench_chart; "
            "import matplotlib.pyplot as plt; "
            f"p = bench_chart({{'astar': {{'completion_rate': 0.5, 'collision_rate': 0.1}}}}, r'{tmp_path}/c.png', "
            "{'astar': {'completion_rate': 0.6}}); "
            "print(matplotlib.get_backend(), len(plt.get_fignums()))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["svg", "0"]
    with Image.open(tmp_path / "c.png") as im:
        assert im.size == (1760, 396)  # 16 x 3.6 in at 110 dpi


def test_arguments_of_other_types_are_a_plot_error(multi_segment, tmp_path):
    """Each was Python's AttributeError or ValueError from inside matplotlib or the figure's code."""
    scene, ego, goal, p = multi_segment
    for call, words in ((lambda: plot_plan(p, scene, ego=5), "ego must be a topochannel Ego, got int"),
                        (lambda: plot_plan(p, "x"), "scene must be a topochannel Scene, got str"),
                        (lambda: plot_latency([1, 2]), "latencies must be a mapping of method names"),
                        (lambda: save_figure(5, tmp_path / "x.png"), "fig must be a matplotlib Figure, got int"),
                        (lambda: new_figure("ab"), r"size must be two whole numbers of pixels \(width, height\)"),
                        (lambda: new_figure(dpi="x"), "dpi must be a number, got 'x'"),
                        # a fraction of a pixel was cut off, a bool read as 1; matplotlib's TypeError for 3 numbers
                        (lambda: new_figure((100.5, 60)), r"two whole numbers of pixels .*, got \(100.5, 60\)"),
                        (lambda: new_figure((True, 60)), "two whole numbers of pixels"),
                        (lambda: plot_plan(p, scene, goal=[1, 2, 3]), r"goal must be a point \(x, y\) in m, got shape"),
                        (lambda: plot_plan(p, scene, goal=["1", "2"]), "goal must be numbers, got text"),
                        # pathlib's TypeError; a trailing slash was dropped and the file written
                        (lambda: save_figure(new_figure(), None), "the output must be a path .*, got NoneType"),
                        (lambda: save_figure(new_figure(), f"{tmp_path}/x.png/"), "names a directory")):
        with pytest.raises(PlotError, match=words):
            call()
    assert not (tmp_path / "x.png").exists()
    assert new_figure((np.int64(100), 60)).get_size_inches() * 100 == pytest.approx([100, 60])
