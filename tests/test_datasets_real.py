"""The loaders on the real data in ../shared/data (skipped where it is absent), with a planning smoke check."""

import math

import numpy as np
import pytest

import topochannel as tc
from topochannel.config import METHODS
from topochannel.datasets import DataNotFoundError, load_dataset, resolve_data_root

try:
    ROOT = resolve_data_root()
except DataNotFoundError as exc:
    ROOT = None
    REASON = f"real data not found ({exc})"
else:
    REASON = ""

pytestmark = pytest.mark.skipif(ROOT is None, reason=REASON or "real data not found")


@pytest.fixture(scope="module")
def nuscenes():
    return load_dataset("nuscenes", ROOT)


@pytest.fixture(scope="module")
def ethucy():
    return load_dataset("ethucy", ROOT)


@pytest.fixture(scope="module")
def citr():
    return load_dataset("citr", ROOT)


def _speeds(scenario):
    return np.concatenate([np.hypot(*np.diff(o.xy, axis=0).T) / np.diff(o.t) for o in scenario.objects
                           if len(o.t) > 1] or [np.zeros(1)])


def test_nuscenes_every_scene_loads(nuscenes):
    names = [s.meta["scene"] for s in nuscenes] + list(nuscenes.skipped)
    assert sorted(names) == ["scene-0103", "scene-0553", "scene-0655", "scene-0757", "scene-0796", "scene-1100"]
    assert set(nuscenes.skipped) == {"scene-0553", "scene-1100"}  # the recording vehicle stands (nearly) still
    for s in nuscenes:
        assert s.meta["start_on_drivable_area"] and s.meta["goal_on_drivable_area"]
        assert 1.0 < s.speed < 20.0  # m/s, a car in town
        assert len(s.boundaries) >= 1 and len(s.objects) >= 5
        assert np.percentile(_speeds(s), 99) < 25.0  # m/s: metres and seconds, not centimetres or microseconds


def test_ethucy_every_file_loads_with_walking_speeds(ethucy):
    scenes = sorted({s.meta["scene"] for s in ethucy})
    assert scenes == ["eth/biwi_eth", "hotel/biwi_hotel", "univ_students001/students001",
                      "univ_students003/students003", "zara1/crowds_zara01"]
    assert len(ethucy) == 4 * len(scenes)
    for s in ethucy:
        assert s.meta["pedestrians"] >= 1
        # eth reads faster than walking (about 2.4 m/s median) under the documented 0.4 s per 10 frames
        assert 0.0 <= np.median(_speeds(s)) < 3.0


def test_ethucy_pedestrians_are_there_while_recorded(ethucy):
    # Seed 1, students001 task 2: its start is clear of the pedestrians recorded at the start time. Pedestrian 414,
    # first recorded 21.9 s later, is not in the scene before then; with recorded_only=False it stands on its track
    # extrapolated back, overlapping the ego at time 0.
    def task(**options):
        return load_dataset("ethucy", ROOT, seed=1, scenes=["univ_students001/students001"], **options)[2]

    def clearance_at_0(s):
        return np.hypot(*(s.object_states(0.0)[0] - s.start).T) - 0.3 - 0.3

    recorded, always = task(), task(recorded_only=False)
    assert recorded.meta["clear_start"] and recorded.meta["start_clearance_m"] == pytest.approx(0.378, abs=1e-3)
    for s in (recorded, always):
        assert s.meta["scene_start_clearance_m"] == pytest.approx(clearance_at_0(s)[s.present(0.0)].min(), abs=1e-12)
    assert recorded.meta["scene_start_clearance_m"] == pytest.approx(recorded.meta["start_clearance_m"], abs=1e-12)
    ped = next(o for o in recorded.objects if o.id == "ped:414")
    assert ped.present_from == pytest.approx(21.9, abs=0.05) and ped.present_until == ped.t[-1]
    assert not recorded.present(0.0)[recorded.objects.index(ped)]
    assert always.meta["scene_start_clearance_m"] == pytest.approx(-0.347, abs=1e-3)
    assert always.objects[int(np.argmin(clearance_at_0(always)))].id == "ped:414" and always.present(0.0).all()
    # Every pedestrian of the default tasks is recorded within its task, and there only then.
    for s in (recorded, *ethucy):
        for o in s.objects:
            assert o.present_from == o.t[0] and o.present_until == o.t[-1]
            assert o.t[-1] >= 0 and o.t[0] <= s.time_limit


def test_citr_every_vehicle_clip_loads(citr):
    assert len(citr) == 26 and len(citr.skipped) == 12  # 26 vci clips with the cart; 12 pedestrian-only runs
    for s in citr:
        assert 0.5 < s.speed < 6.0  # m/s, the golf cart
        assert 0.5 < np.median(_speeds(s)) < 2.0  # m/s, walking pedestrians
        assert s.start[1] < 0 and s.goal[1] < 0  # image y (down, positive) mirrored
        # There while recorded; a track that runs to the clip's end (its last frame, within half of one) goes on.
        end = max([o.t[-1] for o in s.objects] + [s.meta["recorded_duration_s"]])
        for o in s.objects:
            assert o.present_from == o.t[0]
            assert math.isinf(o.present_until) if o.t[-1] >= end - 0.5 / 29.97 else o.present_until == o.t[-1]
    # The clips are cut to the cart's run: every track runs to its clip's end, and goes on past it.
    assert all(math.isinf(o.present_until) and o.t[0] == 0.0 for s in citr for o in s.objects)


def _smoke(scenarios):
    # A short closed loop per scenario and method: three 10 Hz cycles, the ego moving along its plans. Every cycle
    # plans (no error), and the ego never leaves the working area.
    from topochannel.sim import SimConfig, simulate

    for s in scenarios:
        for m in METHODS:
            log = simulate(s, m, sim=SimConfig(max_cycles=3))
            assert log.errors == [] and len(log.cycle_status) == 3
            assert all(st in {v.value for v in tc.PlanStatus} for st in log.cycle_status)
            lo, hi = s.area[:2], s.area[2:]
            assert np.all((log.ego >= lo - 1e-9) & (log.ego <= hi + 1e-9))


def test_planning_smoke_nuscenes(nuscenes):
    _smoke(nuscenes)


def test_planning_smoke_ethucy(ethucy):
    _smoke(ethucy[::4])  # one task per scene keeps the run short


def test_planning_smoke_citr(citr):
    _smoke(citr[::5])
