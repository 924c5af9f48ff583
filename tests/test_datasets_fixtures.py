"""Each loader on its hand-made fixture (tests/fixtures/make_fixtures.py documents the made-up worlds)."""

import math
import re
from pathlib import Path

import numpy as np
import pytest

from topochannel.cli import main
from topochannel.datasets import (
    DataNotFoundError,
    DatasetError,
    UnknownSceneError,
    load_dataset,
    node_counts,
    resolve_data_root,
)
from topochannel.datasets.citr import CitrConfig, clip_scenarios
from topochannel.errors import InvalidConfigError
from topochannel.formats import load_scenario, save_scenario

FIX = Path(__file__).parent / "fixtures" / "data"


@pytest.fixture(scope="module")
def nusc():
    return load_dataset("nuscenes", FIX)


def test_nuscenes_protocol_on_fixture(nusc):
    assert [s.name for s in nusc] == ["nuscenes-scene-a"]
    assert "scene-b" in nusc.skipped and "min_travel" in nusc.skipped["scene-b"]
    s = nusc[0]
    # 6 s recording, shorter than 20 s: the goal is the last pose; 30 m in 6 s.
    assert np.allclose(s.start, [0, 0]) and np.allclose(s.goal, [30, 0]) and s.speed == pytest.approx(5.0)
    assert s.time_limit == 30.0 and s.dt == pytest.approx(0.1)
    assert np.allclose(s.area, [-10, -10, 40, 10])  # start-goal box grown by the 10 m margin
    ids = sorted(o.id.split(":")[0] for o in s.objects)  # the far car never enters the area
    assert ids == ["human.pedestrian.adult", "movable_object.trafficcone", "vehicle.car"]
    rings = sorted(s.boundaries, key=lambda r: -np.ptp(r[:, 0]))
    assert np.allclose([rings[0][:, 0].min(), rings[0][:, 1].min(), rings[0][:, 0].max(), rings[0][:, 1].max()],
                       [-10, -5, 40, 5])  # road clipped to the rectangle
    assert np.allclose([rings[1][:, 0].min(), rings[1][:, 1].max()], [20, 4])  # the island hole


def test_nuscenes_tracks_interpolate_and_extrapolate(nusc):
    s = nusc[0]
    car = next(o for o in s.objects if o.id.startswith("vehicle.car"))
    assert car.is_box and (car.length, car.width) == (4.0, 2.0) and car.kind == "dynamic"
    pos, vel, _ = car.state(0.25)  # between 2 Hz samples
    assert np.allclose(pos, [10.5, -3]) and np.allclose(vel, [2, 0])
    pos, _, _ = car.state(3.0)  # after its last annotation (t = 2 s): extrapolated
    assert np.allclose(pos, [16, -3])
    ped = next(o for o in s.objects if o.id.startswith("human"))
    assert not ped.is_box and ped.radius == pytest.approx(0.45)
    cone = next(o for o in s.objects if o.id.startswith("movable"))
    assert cone.kind == "static"
    c = node_counts(s)
    assert c["objects"] == c["present"] == 3 and c["nodes"] == c["object_nodes"] + c["virtual"]
    assert c["static"] == 4 and c["dynamic"] == 7  # cone: 4 footprint nodes; car: 6, pedestrian: 1
    assert s.meta["start_on_drivable_area"] and s.meta["goal_on_drivable_area"]


def test_nuscenes_goal_time_option():
    s = load_dataset("nuscenes", FIX, goal_time=4.0)[0]
    assert np.allclose(s.goal, [20, 0]) and s.speed == pytest.approx(5.0)


def test_ethucy_every_file_is_a_scene_with_seeded_tasks():
    a = load_dataset("ethucy", FIX)
    names = sorted({s.meta["scene"] for s in a})
    assert names == ["corridor/corridor", "nested/deep/two"]  # LICENSE.txt is not a scene
    assert len(a) == 8
    assert [s.start.tolist() for s in a] == [s.start.tolist() for s in load_dataset("ethucy", FIX)]
    other = load_dataset("ethucy", FIX, seed=1)
    assert [s.start.tolist() for s in a] != [s.start.tolist() for s in other]
    for s in (x for x in a if x.meta["scene"] == "corridor/corridor"):
        k = s.meta["task"]
        assert 2 * np.pi * k / 4 <= s.meta["direction_rad"] < 2 * np.pi * (k + 1) / 4
        d = s.goal - s.start
        assert np.isclose(np.arctan2(d[1], d[0]) % (2 * np.pi), s.meta["direction_rad"])
        assert s.time_limit == pytest.approx(2 * np.hypot(*d) / 1.0)
        for p in (s.start, s.goal):  # on the area shrunk by the 1 m inset
            assert min(p[0] - s.area[0], s.area[2] - p[0], p[1] - s.area[1], s.area[3] - p[1]) == pytest.approx(2.0)
        ped1 = next(o for o in s.objects if o.id == "ped:1")
        _, vel, _ = ped1.state(0.3)
        assert np.allclose(vel, [1.0, 0.0])  # 0.4 m per 10 frames at 25 fps
        pos, _, _ = ped1.state(0.0)
        assert np.allclose(pos, [s.meta["start_time_s"], 2.0])  # time 0 is the task's start time


def test_ethucy_task_with_nobody_present_at_its_start_is_written(tmp_path):
    # Two walkers, at the first and the last second of a 100 s recording: the middle tasks' start times find no one
    # in any draw. Their start clearance was inf, which a scenario file cannot hold.
    (tmp_path / "ethucy").mkdir()
    lines = [f"{f}\t1\t{0.04 * f:.2f}\t2.0" for f in range(0, 210, 10)]  # 0-8 m in the first 8 s
    lines += [f"{f}\t2\t{0.04 * (2700 - f):.2f}\t6.0" for f in range(2500, 2710, 10)]  # back, from 100 s on
    (tmp_path / "ethucy" / "gap.txt").write_text("\n".join(lines) + "\n")
    tasks = load_dataset("ethucy", tmp_path, tasks=4, time_factor=0.5)
    nobody = [s for s in tasks if s.meta["start_clearance_m"] is None]
    assert nobody and all(s.meta["clear_start"] for s in nobody)
    for s in tasks:
        back = load_scenario(save_scenario(s, tmp_path / f"{s.name}.json"))
        assert back.meta["start_clearance_m"] == s.meta["start_clearance_m"]
        # At time 0 the planner meets the walkers recorded then; each is in the scene while recorded, the whole
        # of its window that it is recorded.
        gaps = [np.hypot(*(o.state(0.0)[0] - s.start)) - 0.3 - 0.3 for o in s.objects if o.present(0.0)]
        assert s.meta["scene_start_clearance_m"] == (pytest.approx(min(gaps), abs=1e-12) if gaps else None)
        assert all(o.present_from == o.t[0] and o.present_until == o.t[-1] for o in s.objects)
        assert all(o.t[-1] >= 0 and o.t[0] <= s.time_limit for o in s.objects)


def test_ethucy_pedestrians_are_in_the_scene_while_recorded(tmp_path):
    # Walker 1 is recorded for the whole 40 s, walker 2 from 20 s to 30 s; one task, whose time limit (20 times the
    # crossing time, at least 2 m at 1 m/s) covers the recording, so it starts at 0 s.
    (tmp_path / "ethucy").mkdir()
    lines = [f"{f}\t1\t{0.016 * f:.3f}\t2.0" for f in range(0, 1010, 10)]
    lines += [f"{f}\t2\t{16 - 0.04 * (f - 500):.3f}\t6.0" for f in range(500, 760, 10)]
    (tmp_path / "ethucy" / "late.txt").write_text("\n".join(sorted(lines, key=lambda r: int(r.split()[0]))) + "\n")
    task = load_dataset("ethucy", tmp_path, tasks=1, time_factor=20.0)[0]
    assert task.meta["start_time_s"] == 0.0 and task.time_limit >= 40.0
    assert [(o.id, o.present_from, o.present_until) for o in task.objects] == [("ped:1", 0.0, 40.0),
                                                                                ("ped:2", 20.0, 30.0)]
    assert task.present(10.0).tolist() == [True, False] and task.present(25.0).tolist() == [True, True]
    assert task.present(30.5).tolist() == [True, False] and task.scene_at(10.0).node_object[1] == -1
    c = node_counts(task, 10.0)
    assert (c["objects"], c["present"], c["object_nodes"], c["dynamic"]) == (2, 1, 1, 1)
    assert node_counts(task, 25.0)["present"] == 2
    with pytest.raises(DatasetError, match="scenario must be a topochannel Scenario, got int"):  # AttributeError
        node_counts(5)
    always = load_dataset("ethucy", tmp_path, tasks=1, time_factor=20.0, recorded_only=False)[0]
    assert always.present(10.0).all() and always.present(45.0).all()
    # Extrapolated back 10 s at its first 1 m/s westward.
    assert always.scene_at(10.0).scene.positions[1] == pytest.approx([26.0, 6.0], abs=1e-9)


def test_ethucy_start_draws_look_at_the_pedestrians_in_the_scene(tmp_path):
    # Walker i is recorded for 0.8 s from 1.2 i s (three samples), so a third of the recording's moments have nobody
    # in the scene, each within one sample interval (0.4 s) of a walker's first or last sample. A draw at such a
    # moment meets nobody and is drawn again; the kept draw's clearance is the one the planner meets at time 0.
    (tmp_path / "ethucy").mkdir()
    lines = [f"{30 * i + 10 * j}\t{i}\t{10 * (i % 3) + 0.4 * j:.1f}\t{4 * (i % 4)}"
             for i in range(100) for j in range(3)]
    (tmp_path / "ethucy" / "blinks.txt").write_text("\n".join(lines) + "\n")
    tasks = load_dataset("ethucy", tmp_path, tasks=8, time_factor=0.5)
    for s in tasks:
        assert s.meta["scene_start_clearance_m"] is not None, s.name
        assert s.meta["start_clearance_m"] == pytest.approx(s.meta["scene_start_clearance_m"], abs=1e-12), s.name
    # Always present, every walker recorded within a sample interval of the start time counts, at its nearest sample.
    always = load_dataset("ethucy", tmp_path, tasks=8, time_factor=0.5, recorded_only=False)
    assert all(s.meta["start_clearance_m"] is not None for s in always)


def test_ethucy_bad_line_names_file_and_line(tmp_path):
    (tmp_path / "ethucy").mkdir()
    (tmp_path / "ethucy" / "bad.txt").write_text("0\t1\t0.0\t0.0\n10\t1\tx\t0.0\n")
    with pytest.raises(DatasetError, match=r"bad.txt:2: expected 'frame ped_id x y'"):
        load_dataset("ethucy", tmp_path)


def test_ethucy_a_pedestrian_twice_in_a_frame_names_the_frame(tmp_path):
    (tmp_path / "ethucy").mkdir()
    (tmp_path / "ethucy" / "twice.txt").write_text("0\t1\t0.0\t0.0\n10\t1\t1.0\t0.0\n10\t1\t1.5\t0.0\n"
                                                  "20\t1\t2.0\t0.0\n")
    with pytest.raises(DatasetError, match=r"twice.txt: pedestrian 1 appears twice in frame 10$"):
        load_dataset("ethucy", tmp_path)


def test_citr_each_vehicle_is_the_ego_in_turn():
    c = load_dataset("citr", FIX, fps=10.0)
    assert [s.name for s in c] == ["citr-vci_test-clip_01-veh1", "citr-vci_test-clip_01-veh2"]
    assert c.skipped == {"p2p/walk": "no vehicle file (pedestrians only)"}
    v1, v2 = c
    assert np.allclose(v1.start, [1, -5]) and np.allclose(v1.goal, [5.9, -5])  # y mirrored
    assert v1.speed == pytest.approx(1.0) and v2.speed == pytest.approx(2.0)  # 0.1 and 0.2 m per frame at 10 fps
    other = next(o for o in v1.objects if o.id == "veh:2")
    assert other.is_box and (other.length, other.width) == (2.2, 1.2)
    pos, vel, yaw = other.state(1.0 + 0.5)  # vehicle 2 starts at frame 10 = 1 s after vehicle 1
    assert yaw == pytest.approx(-np.pi / 2) and np.allclose(vel, [0, -2])
    assert np.allclose(pos, [12, -1 - 0.2 * 5 + 0.1])  # box centre 0.1 m behind the tracked point
    assert sorted(o.id for o in v2.objects) == ["ped:1", "ped:2", "veh:1"]
    # Each object is there while recorded: vehicle 2 from frame 10 to 39; the pedestrians, recorded to the clip's
    # last frame (49), go on after it. With recorded_only=False every object is always there.
    assert [(o.id, o.present_from, o.present_until) for o in v1.objects] == [
        ("veh:2", 1.0, pytest.approx(3.9)), ("ped:1", 0.0, math.inf), ("ped:2", 0.0, math.inf)]
    assert v1.present(0.5).tolist() == [False, True, True] and v1.present(100.0).tolist() == [False, True, True]
    always = load_dataset("citr", FIX, fps=10.0, recorded_only=False)[0]
    assert all((o.present_from, o.present_until) == (-math.inf, math.inf) for o in always.objects)
    assert load_dataset("citr", FIX)[0].speed == pytest.approx(0.1 * 29.97)  # default frame rate


def test_missing_root_file_and_scene_give_clear_errors(tmp_path, monkeypatch):
    with pytest.raises(DataNotFoundError, match="is not a folder"):
        load_dataset("citr", tmp_path / "nope")
    with pytest.raises(DataNotFoundError, match="has no ethucy/ folder"):
        load_dataset("ethucy", tmp_path)
    (tmp_path / "nuscenes").mkdir()
    with pytest.raises(DataNotFoundError, match="no v1.0-mini/ table folder"):
        load_dataset("nuscenes", tmp_path)
    with pytest.raises(UnknownSceneError, match="no scene 'scene-zzz'.*scene-a, scene-b"):
        load_dataset("nuscenes", FIX, scenes=["scene-zzz"])
    with pytest.raises(UnknownSceneError, match="corridor/corridor"):
        load_dataset("ethucy", FIX, scenes="corridor")
    # A scene given twice: its scenario files were written twice under one name, and counted as two.
    with pytest.raises(InvalidConfigError, match="nuscenes scene 'scene-a' is given twice"):
        load_dataset("nuscenes", FIX, scenes=["scene-a", "scene-a"])
    with pytest.raises(InvalidConfigError, match="'nuscenes', 'ethucy', 'citr'"):
        load_dataset("kitti", FIX)
    with pytest.raises(InvalidConfigError, match="valid: .*margin"):
        load_dataset("nuscenes", FIX, margn=3)
    for opts, words in [(dict(seed=2**64), r"seed=18446744073709551616 must be at most 2\*\*62"),
                        (dict(tasks=-1), "tasks=-1 must be a finite number > 0"),
                        (dict(tasks=0), "tasks=0 must be a finite number > 0"),
                        (dict(margin=-1.0), "margin=-1.0 must be a finite number >= 0"),
                        (dict(tasks=10**400), "tasks=10* must be a finite number > 0"),  # was: a TypeError
                        # 100 000 tasks of one scene ran for minutes; 1e300 fps made times of 1e300 s
                        (dict(tasks=100_000), "tasks=100000 must be at most 10000"),
                        (dict(fps=1e300), "fps=1e\\+300 must be at most 10000"),
                        (dict(fps=1e-300), "fps=1e-300 must be at least 0.01 frames per second")]:
        with pytest.raises(InvalidConfigError, match=f"ethucy option {words}"):
            load_dataset("ethucy", FIX, **opts)
    with pytest.raises(InvalidConfigError, match="citr option fps=1e-05 must be at least 0.01"):
        load_dataset("citr", FIX, fps=1e-5)
    monkeypatch.setenv("TOPOCHANNEL_DATA_ROOT", str(FIX))
    assert resolve_data_root() == FIX
    monkeypatch.setenv("TOPOCHANNEL_DATA_ROOT", str(tmp_path / "gone"))
    with pytest.raises(DataNotFoundError, match="TOPOCHANNEL_DATA_ROOT"):
        resolve_data_root()


def test_cli_writes_scenario_files_and_node_counts(tmp_path, capsys):
    assert main(["scenarios", "nuscenes", "--data-root", str(FIX), "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "skipped scene-b" in out and "nuscenes-scene-a" in out
    loaded = load_scenario(tmp_path / "nuscenes-scene-a.json")
    assert np.allclose(loaded.goal, [30, 0]) and len(loaded.objects) == 3
    assert main(["scenarios", "citr", "--data-root", str(tmp_path / "none"), "--out", str(tmp_path)]) == 2
    assert "is not a folder" in capsys.readouterr().err
    # Presence bounds go into the files; --always-present leaves every object unbounded.
    for flag, bounded in (([], True), (["--always-present"], False)):
        out = tmp_path / f"citr{len(flag)}"
        assert main(["scenarios", "citr", "--data-root", str(FIX), "--fps", "10", "--out", str(out), *flag]) == 0
        veh2 = next(o for o in load_scenario(out / "citr-vci_test-clip_01-veh1.json").objects if o.id == "veh:2")
        assert (veh2.present_from, veh2.present_until) == ((1.0, pytest.approx(3.9)) if bounded
                                                           else (-math.inf, math.inf))


def test_citr_a_track_within_half_a_frame_of_the_clip_end_goes_on():
    # At 10 fps the clip ends at 5.0 s (the cart's last frame). A pedestrian last seen at 4.96 s (less than half a
    # frame before) counts as recorded to the end and goes on; one last seen at 4.9 s (a frame before) is gone.
    t = np.arange(0, 51) / 10.0
    cart = {"t": t, "xy": np.column_stack([t, np.zeros_like(t)]), "yaw": np.zeros_like(t)}
    late = np.r_[t[:-1], 4.96]
    peds = {"1": {"t": late, "xy": np.column_stack([np.full_like(late, 3.0), late])},
            "2": {"t": t[:-1], "xy": np.column_stack([np.full_like(t[:-1], 4.0), t[:-1]])}}
    (task,), skipped = clip_scenarios("clip", peds, {"1": cart}, CitrConfig(fps=10.0))
    assert not skipped
    assert [(o.id, o.present_from, o.present_until) for o in task.objects] == [("ped:1", 0.0, math.inf),
                                                                                ("ped:2", 0.0, 4.9)]


def _copy(tmp_path, name):
    import shutil

    shutil.copytree(FIX / name, tmp_path / name)
    return tmp_path / name


def test_unreadable_recordings_name_their_file(tmp_path):
    # Each was Python's error naming no file (a codec's, or AttributeError for a header with a column twice).
    (tmp_path / "ethucy").mkdir()
    (tmp_path / "ethucy" / "bytes.txt").write_bytes(b"\x9b\x00\x01 1 2 3\n")
    with pytest.raises(DatasetError, match=r"bytes.txt: not UTF-8 text \(invalid start byte\)"):
        load_dataset("ethucy", tmp_path)
    citr = _copy(tmp_path, "citr") / "vci_test" / "clip_01_traj_ped_filtered.csv"
    header, *rest = citr.read_text().splitlines()
    citr.write_text("\n".join([header + ",id"] + rest) + "\n")  # the rows one field short: id None
    with pytest.raises(DatasetError, match=r"clip_01_traj_ped_filtered.csv:2: no id"):
        load_dataset("citr", tmp_path)
    # an empty id was taken, the rows of every object without one read as one object ''
    citr.write_text("\n".join([header] + [" ," + r.split(",", 1)[1] for r in rest]) + "\n")
    with pytest.raises(DatasetError, match=r"clip_01_traj_ped_filtered.csv:2: no id"):
        load_dataset("citr", tmp_path)
    citr.write_bytes(b"\xff\xfe" + citr.read_bytes())
    with pytest.raises(DatasetError, match=r"clip_01_traj_ped_filtered.csv: not UTF-8 text"):
        load_dataset("citr", tmp_path)


def test_recordings_past_any_street_name_their_line(tmp_path):
    # An ETH/UCY position of 1e308 m once gave four overflow warnings and "time_limit: must be > 0, got nan".
    (tmp_path / "ethucy").mkdir()
    for line in ("10\t1\t1e308\t0.0", "10\t1\t0.0\t-2e6", "2e9\t1\t1.0\t0.0"):  # x, y, the frame
        (tmp_path / "ethucy" / "far.txt").write_text(f"0\t1\t0.0\t0.0\n{line}\n")
        with pytest.raises(DatasetError, match=r"far.txt:2: a frame past 1e\+09 or a coordinate past 1e\+06 m"):
            load_dataset("ethucy", tmp_path)
    citr = _copy(tmp_path, "citr") / "vci_test" / "clip_01_traj_ped_filtered.csv"
    lines = citr.read_text().splitlines()
    lines[1] = "1,0,ped,3e7,2.000,0.0,1.0"
    citr.write_text("\n".join(lines) + "\n")
    with pytest.raises(DatasetError, match=r"clip_01_traj_ped_filtered.csv:2: a frame past 1e\+09 or a coordinate"):
        load_dataset("citr", tmp_path)


@pytest.mark.parametrize("table, text, words", [
    ("instance", "", "a table is not valid JSON"),
    ("scene", "[{\"token\": ", "a table is not valid JSON"),
    ("instance", "[1, 2]", "cannot load|tables do not join"),
    ("ego_pose", "[]", "cannot load|tables do not join"),
    ("category", "\udcff", "not UTF-8|not valid JSON"),
    ("scene", "[" * 100_000 + "]" * 100_000, "a table is nested too deeply to read"),  # was a RecursionError
])
def test_malformed_nuscenes_tables_are_a_dataset_error(tmp_path, table, text, words):
    pytest.importorskip("nuscenes", reason="the nuscenes-devkit is not installed (extra 'nuscenes')")
    tables = _copy(tmp_path, "nuscenes") / "v1.0-mini"
    (tables / f"{table}.json").write_bytes(text.encode("utf-8", "surrogateescape"))
    with pytest.raises(DatasetError, match=words):
        load_dataset("nuscenes", tmp_path)


def test_nuscenes_scene_of_no_name_is_refused_and_one_pose_gives_no_task(monkeypatch):
    """A name that is no scene once escaped as a bare StopIteration; a recording of one pose with
    ``min_travel=0`` once divided by its zero duration."""
    from topochannel.datasets import nuscenes as nu

    nusc = nu.open_nuscenes(FIX, "v1.0-mini")
    with pytest.raises(UnknownSceneError, match="nuScenes has no scene .scene-zzz."):
        nu.scene_scenario(nusc, "scene-zzz", nu.NuScenesConfig(), FIX)
    monkeypatch.setattr(nu, "_ego_track", lambda nusc, scene, t0: (np.array([0.0]), np.zeros((1, 2))))
    assert nu.scene_scenario(nusc, "scene-a", nu.NuScenesConfig(min_travel=0.0), FIX) == (
        None, "the recording vehicle has no pose after t=0")


def test_nuscenes_map_without_the_devkit_is_a_dataset_error(monkeypatch):
    import sys

    from topochannel.datasets.nuscenes import drivable_area

    monkeypatch.setitem(sys.modules, "nuscenes.map_expansion.map_api", None)  # its import raises ImportError
    with pytest.raises(DatasetError, match=r"needs the official nuscenes-devkit: pip install 'topochannel\[nuscenes"):
        drivable_area(FIX, "boston-seaport", np.array([-10.0, -10.0, 40.0, 10.0]))


def test_a_nuscenes_scene_record_without_a_name_is_refused_by_its_place(tmp_path):
    """A scene record without ``name`` was Python's KeyError, from loading and from asking for a scene."""
    pytest.importorskip("nuscenes", reason="the nuscenes-devkit is not installed (extra 'nuscenes')")
    import json

    from topochannel.datasets import nuscenes as nu

    tables = _copy(tmp_path, "nuscenes") / "v1.0-mini"
    records = json.loads((tables / "scene.json").read_text())
    token = records[1].pop("name") and records[1]["token"]
    (tables / "scene.json").write_text(json.dumps(records))
    words = rf"scene.json: scene record 1 \(token '{token}'\) has no name"
    with pytest.raises(DatasetError, match=words):
        load_dataset("nuscenes", tmp_path)
    with pytest.raises(DatasetError, match=words):
        nu.scene_scenario(nu.open_nuscenes(tmp_path, "v1.0-mini"), "scene-a", nu.NuScenesConfig(), tmp_path)
    records[1]["name"] = 7
    (tables / "scene.json").write_text(json.dumps(records))
    with pytest.raises(DatasetError, match="has the name 7, not a str"):
        load_dataset("nuscenes", tmp_path)


@pytest.mark.parametrize("fps", [0, -25.0, math.nan, math.inf, "25", True, None])
def test_the_readers_refuse_a_frame_rate_that_gives_no_times(fps):
    """An fps of 0, negative or NaN made the times inf, negative or NaN; text was Python's TypeError."""
    from topochannel.datasets.citr import PED_COLUMNS, read_tracks
    from topochannel.datasets.ethucy import read_recording

    words = f"fps={re.escape(repr(fps))} must be a number of frames per second from 0.01 to 10000"
    with pytest.raises(InvalidConfigError, match=words):
        read_recording(FIX / "ethucy" / "corridor" / "corridor.txt", fps)
    with pytest.raises(InvalidConfigError, match=words):
        read_tracks(FIX / "citr" / "vci_test" / "clip_01_traj_ped_filtered.csv", PED_COLUMNS, fps)


def test_recorded_numbers_are_ascii_decimals_and_frames_are_not_negative(tmp_path):
    """Python's float read ``1_0`` as 10 (and other scripts' digits); a negative frame was taken, a time before the
    recording's start."""
    (tmp_path / "ethucy").mkdir()
    for line, words in (("1_0\t1\t1.0\t0.0", r"far.txt:2: expected 'frame ped_id x y' as 4 numbers, got '1_0"),
                        ("10\t1\t1_0.5\t0.0", "'1_0.5' is not a decimal number"),
                        ("10\t1\t\u0661\t0.0", "is not a decimal number"),  # an Arabic-Indic 1
                        ("-10\t1\t1.0\t0.0", r"far.txt:2: a frame number must be >= 0, got '-10")):
        (tmp_path / "ethucy" / "far.txt").write_text(f"0\t1\t0.0\t0.0\n{line}\n", encoding="utf-8")
        with pytest.raises(DatasetError, match=words):
            load_dataset("ethucy", tmp_path)
    citr = _copy(tmp_path, "citr") / "vci_test" / "clip_01_traj_ped_filtered.csv"
    lines = citr.read_text().splitlines()
    for row, words in (("1,1_0,ped,3.0,2.000,0.0,1.0", r"frame, x_est, y_est must be numbers, got \['1_0'"),
                       ("1,-3,ped,3.0,2.000,0.0,1.0", "clip_01_traj_ped_filtered.csv:2: a frame number must be >= 0")):
        citr.write_text("\n".join([lines[0], row] + lines[2:]) + "\n")
        with pytest.raises(DatasetError, match=words):
            load_dataset("citr", tmp_path)


def test_a_citr_file_of_its_header_alone_is_refused_or_its_clip_skipped(tmp_path):
    """``read_tracks`` of a file of its header alone gave ``{}`` silently, and a clip's tasks went without its
    pedestrians; a vehicle file of its header alone lists the clip as skipped, as the loader says."""
    from topochannel.datasets.citr import PED_COLUMNS, read_tracks

    clip = _copy(tmp_path, "citr") / "vci_test"
    ped, veh = clip / "clip_01_traj_ped_filtered.csv", clip / "clip_01_traj_veh_filtered.csv"
    ped.write_text(ped.read_text().splitlines()[0] + "\n")
    with pytest.raises(DatasetError, match="clip_01_traj_ped_filtered.csv: holds no row after its header"):
        read_tracks(ped, PED_COLUMNS, 29.97)
    with pytest.raises(DatasetError, match="clip_01_traj_ped_filtered.csv: holds no row after its header"):
        load_dataset("citr", tmp_path)
    _copy(tmp_path / "again", "citr")
    veh = tmp_path / "again" / "citr" / "vci_test" / "clip_01_traj_veh_filtered.csv"
    veh.write_text(veh.read_text().splitlines()[0] + "\n")
    got = load_dataset("citr", tmp_path / "again")
    assert len(got) == 0 and got.skipped["vci_test/clip_01"] == "clip_01_traj_veh_filtered.csv holds no vehicle row"


def test_the_ethucy_loader_refuses_arguments_of_other_types():
    """``recording_tasks({})`` was numpy's ValueError and a dict config Python's AttributeError;
    ``load_ethucy(5)`` and ``scenes=5`` Python's TypeError."""
    from topochannel.datasets.ethucy import EthUcyConfig, load_ethucy, read_recording, recording_tasks

    tracks = read_recording(FIX / "ethucy" / "corridor" / "corridor.txt")
    assert recording_tasks("corridor/corridor", tracks, EthUcyConfig())
    with pytest.raises(InvalidConfigError, match="tracks must be a recording as read_recording gives it, a dict of at "
                                                 "least one pedestrian, got {}"):
        recording_tasks("corridor/corridor", {}, EthUcyConfig())
    with pytest.raises(InvalidConfigError, match="tracks must be .*, got list"):
        recording_tasks("corridor/corridor", [], EthUcyConfig())
    with pytest.raises(InvalidConfigError, match=r"config must be an EthUcyConfig \(EthUcyConfig.from_options"):
        recording_tasks("corridor/corridor", tracks, {"tasks": 2})
    with pytest.raises(InvalidConfigError, match="name must be the scene's name, a str, got int"):
        recording_tasks(5, tracks, EthUcyConfig())
    with pytest.raises(DatasetError, match="data_root must be a folder's path, a str or a path, got int"):
        load_ethucy(5)
    for bad in (5, b"corridor/corridor"):
        with pytest.raises(InvalidConfigError, match=f"ethucy scenes must be a scene's name or a sequence of names, "
                                                     f"got {type(bad).__name__}"):
            load_ethucy(FIX, scenes=bad)


@pytest.mark.parametrize("table, field, value, words", [
    # a NaN pose made a NaN area, and shapely's GEOSException was a traceback from the CLI
    ("ego_pose", "translation", [math.nan, 0.0, 0.0], r"scene 'scene-a': an ego pose's translation is not finite"),
    # an instance all of whose translations were NaN was left out as outside the area, silently
    ("sample_annotation", "translation", [math.nan, 0.0, 0.0], r"an annotation of instance .* is not finite"),
    # Python's ValueError from the yaw's unpacking and from float('a'), and an AttributeError (a traceback)
    ("sample_annotation", "rotation", [1], r"scene 'scene-a': its tables do not join \(ValueError"),
    ("ego_pose", "translation", ["a", "b", "c"], r"scene 'scene-a': its tables do not join \(ValueError"),
    ("category", "name", 5, r"scene 'scene-a': its tables do not join \(AttributeError"),
])
def test_nuscenes_records_of_other_values_are_a_dataset_error(tmp_path, table, field, value, words):
    pytest.importorskip("nuscenes", reason="the nuscenes-devkit is not installed (extra 'nuscenes')")
    import json

    tables = _copy(tmp_path, "nuscenes") / "v1.0-mini"
    records = json.loads((tables / f"{table}.json").read_text())
    for r in records:
        r[field] = value
    (tables / f"{table}.json").write_text(json.dumps(records))
    with pytest.raises(DatasetError, match=words):
        load_dataset("nuscenes", tmp_path)


def test_ethucy_pedestrians_whose_ids_differ_past_six_digits_stay_apart(tmp_path):
    """Ids were keyed by ``:g``, which writes 1234567 and 1234568 alike as ``1.23457e+06``: the second pedestrian's
    track replaced the first's, silently."""
    from topochannel.datasets.ethucy import read_recording

    path = tmp_path / "big_ids.txt"
    path.write_text("0\t1234567\t1.0\t2.0\n10\t1234567\t1.5\t2.0\n0\t1234568\t5.0\t6.0\n10\t1234568\t5.5\t6.0\n"
                    "0\t3\t9.0\t9.0\n0\t1.5\t8.0\t8.0\n")
    tracks = read_recording(path)
    assert sorted(tracks) == ["1.5", "1234567", "1234568", "3"]  # short ids keep their names
    assert np.allclose(tracks["1234567"][1], [[1.0, 2.0], [1.5, 2.0]])
    assert np.allclose(tracks["1234568"][1], [[5.0, 6.0], [5.5, 6.0]])


def test_scenarios_of_one_name_are_refused_before_any_file_is_written(tmp_path, capsys):
    """CITR vehicles ``a b`` and ``a-b`` make one scenario name: the second file replaced the first, and the
    command said "wrote 2 scenario file(s)"."""
    clip = _copy(tmp_path, "citr") / "vci_test" / "clip_01_traj_veh_filtered.csv"
    lines = clip.read_text().splitlines()
    lines = [lines[0]] + [("a b" if ln.startswith("1,") else "a-b") + ln[ln.index(","):] for ln in lines[1:]]
    clip.write_text("\n".join(lines) + "\n")
    out = tmp_path / "out"
    assert main(["scenarios", "citr", "--data-root", str(tmp_path), "--fps", "10", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "citr: 2 scenarios are named 'citr-vci_test-clip_01-veha-b'" in err
    assert not out.exists()


def test_a_byte_order_mark_at_a_files_start_is_read_past(tmp_path):
    """A CITR file saved with one said "missing column(s) ['id']", its first header being '\ufeffid'; an ETH/UCY
    file's first frame was no number."""
    from topochannel.datasets.citr import PED_COLUMNS, read_tracks
    from topochannel.datasets.ethucy import read_recording

    ped = FIX / "citr" / "vci_test" / "clip_01_traj_ped_filtered.csv"
    marked = tmp_path / ped.name
    marked.write_bytes(b"\xef\xbb\xbf" + ped.read_bytes())
    plain, read = read_tracks(ped, PED_COLUMNS, 29.97), read_tracks(marked, PED_COLUMNS, 29.97)
    assert plain.keys() == read.keys() and all(np.array_equal(plain[k]["xy"], read[k]["xy"]) for k in plain)
    eth = FIX / "ethucy" / "corridor" / "corridor.txt"
    marked = tmp_path / eth.name
    marked.write_bytes(b"\xef\xbb\xbf" + eth.read_bytes())
    plain, read = read_recording(eth), read_recording(marked)
    assert plain.keys() == read.keys() and all(np.array_equal(plain[k][0], read[k][0]) for k in plain)
