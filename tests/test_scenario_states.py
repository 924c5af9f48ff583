"""Scenario.object_states and scene_at: every object at once, as each Track gives it alone."""

import math
import pickle
import re
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from topochannel import InvalidSceneError
from topochannel.scenario import FOOTPRINT_NODE_RADIUS, Scenario, Track
from topochannel.scene import DYNAMIC, STATIC, VIRTUAL

ROAD = [np.array([[-2.0, 0], [32, 0], [32, 7], [-2, 7], [-2, 0]])]


def scenario(objects):
    return Scenario("s", 0.1, 25.0, [1, 3.5], [29, 3.5], 2.0, 1.0, [-2, -5, 32, 12], ROAD, objects)


@st.composite
def tracks(draw):
    """Objects of every sort: static or dynamic, one sample or many, discs or boxes, with or without yaws. The
    structure is drawn, the values come from a seeded generator (generic values, not the round ones hypothesis
    prefers, on which every way of rounding agrees)."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    objects = []
    for k in range(draw(st.integers(0, 6))):
        n = draw(st.integers(1, 5))
        t = np.cumsum(rng.uniform(0.05, 3.0, n)) - rng.uniform(0, 4)
        xy = rng.uniform([-20, -5], [40, 12], (n, 2))
        kind = draw(st.sampled_from(["static", "dynamic"]))
        box = draw(st.booleans())
        yaw = rng.uniform(-7, 7, n) if draw(st.booleans()) else None  # a disc may carry yaws too
        size = dict(length=rng.uniform(0.5, 5), width=rng.uniform(0.5, 2.5)) if box else {}
        objects.append(Track(f"o{k}", kind, rng.uniform(0, 1), t, xy, yaw=yaw, **size))
    return objects


@settings(derandomize=True, max_examples=200, deadline=None)
@given(tracks(), st.lists(st.floats(-6, 30), min_size=1, max_size=4), st.floats(0, 1), st.integers(0, 10**6))
def test_object_states_are_each_tracks_state_bit_for_bit(objects, times, frac, pick):
    sc = scenario(objects)
    extra = []
    if objects:  # a sample's own time (the first, one inside, the last) and a time between two
        o = objects[pick % len(objects)]
        extra = [float(o.t[0]), float(o.t[pick % len(o.t)]), float(o.t[-1]), float(o.t[0]) + frac]
    for t in times + extra:
        pos, vel, yaw = sc.object_states(t)
        assert pos.shape == vel.shape == (len(objects), 2) and yaw.shape == (len(objects),)
        rows = []
        for i, o in enumerate(objects):
            p, v, y = o.state(t)
            assert pos[i].tobytes() == np.asarray(p, float).tobytes(), (i, t)
            assert vel[i].tobytes() == np.asarray(v, float).tobytes(), (i, t)
            assert np.float64(yaw[i]).tobytes() == np.float64(y).tobytes(), (i, t)
            if o.is_box:  # the footprint's nodes turned by the yaw, as the scene's own rows
                c, s = np.cos(y), np.sin(y)
                rows.append(p + sc._footprint_offsets[i] @ np.array([[c, s], [-s, c]]))
            else:
                rows.append(np.asarray(p, float)[None])
        view = sc.scene_at(t)
        assert view.scene.positions.tobytes() == np.vstack(rows + [sc._virtual[0]]).tobytes(), t


def test_object_states_by_hand_and_a_bad_time():
    walker = Track("w", "dynamic", 0.3, [0.0, 2.0, 4.0], [[0.0, 0.0], [4.0, 0.0], [4.0, 3.0]])
    parked = Track("p", "static", 0.5, [0.0, 9.0], [[5.0, 5.0], [6.0, 5.0]])  # static: its first sample, always
    sc = scenario([walker, parked])
    pos, vel, yaw = sc.object_states(3.0)  # on the second leg, 1.5 m/s north
    assert pos.tolist() == [[4.0, 1.5], [5.0, 5.0]] and vel.tolist() == [[0.0, 1.5], [0.0, 0.0]]
    assert yaw.tolist() == [math.pi / 2, 0.0]
    pos, vel, _ = sc.object_states(-1.0)  # before the track: its first leg extrapolated back
    assert pos[0].tolist() == [-2.0, 0.0] and vel[0].tolist() == [2.0, 0.0]
    pos, _, _ = sc.object_states(6.0)  # after it: its last leg extrapolated on
    assert pos[0].tolist() == [4.0, 6.0]
    for bad in (math.nan, math.inf):
        with pytest.raises(InvalidSceneError, match="time"):
            sc.object_states(bad)
    empty = scenario([])
    assert [a.shape for a in empty.object_states(1.0)] == [(0, 2), (0, 2), (0,)]


def test_a_tracks_state_takes_a_finite_time_and_a_disc_has_no_box_footprint():
    """``state(nan)`` gave NaN positions and ``state("x")`` numpy's UFuncTypeError; a disc's footprint was Python's
    TypeError (its length is None)."""
    from topochannel.errors import QueryError

    walker = Track("w", "dynamic", 0.3, [0.0, 2.0], [[0.0, 0.0], [4.0, 0.0]])
    for bad, words in ((math.nan, "time: must be finite, got nan"), (math.inf, "must be finite"),
                       ("x", "time: must be a real number, got 'x'"), (None, "must be a real number")):
        with pytest.raises(InvalidSceneError, match=words):
            walker.state(bad)
    assert walker.state(np.float32(1.0))[0].tolist() == [2.0, 0.0]
    with pytest.raises(QueryError, match="object 'w' is a disc of radius 0.3 m: it has no box footprint"):
        walker.footprint(np.zeros(2), 0.0)


def test_scene_at_places_each_objects_nodes_in_its_rows():
    # A box between two discs: its nodes sit between theirs, and the second disc's row comes after them.
    first = Track("a", "dynamic", 0.3, [0.0, 1.0], [[2.0, 1.0], [3.0, 1.0]])
    car = Track("car", "dynamic", 0.1, [0.0, 1.0], [[10.0, 3.0], [10.0, 5.0]], length=4.0, width=2.0,
                yaw=[np.pi / 2, np.pi / 2])
    last = Track("b", "static", 0.4, [0.0], [[20.0, 2.0]])
    sc = scenario([first, car, last])
    view = sc.scene_at(0.5)
    s, owner = view.scene, view.node_object
    k = int((owner == 1).sum())
    assert k >= 4 and owner[:k + 2].tolist() == [0] + [1] * k + [2] and (owner[k + 2:] == -1).all()
    assert s.positions[0].tolist() == [2.5, 1.0] and s.positions[k + 1].tolist() == [20.0, 2.0]
    # The car stands at (10, 4) heading north: its 4 m lie along y, its 2 m along x, its nodes on that outline.
    box = s.positions[1:k + 1] - [10.0, 4.0]
    on_outline = np.isclose(np.abs(box[:, 0]), 1.0) | np.isclose(np.abs(box[:, 1]), 2.0)
    assert on_outline.all() and np.all(np.abs(box) <= [1.0 + 1e-9, 2.0 + 1e-9])
    corners = car.footprint(np.array([10.0, 4.0]), np.pi / 2)
    assert all(np.isclose(np.hypot(*(s.positions[1:k + 1] - c).T), 0, atol=1e-9).any() for c in corners)
    assert s.radii[:k + 2].tolist() == [0.3] + [FOOTPRINT_NODE_RADIUS] * k + [0.4]
    assert s.kind_codes[:k + 2].tolist() == [DYNAMIC] * (k + 1) + [STATIC]
    assert (s.kind_codes[k + 2:] == VIRTUAL).all()
    assert s.velocities[:k + 1].tolist() == [[1.0, 0.0]] + [[0.0, 2.0]] * k and not s.velocities[k + 1:].any()
    ring = [sorted(w) for w in s.walls.tolist() if max(w) <= k]
    assert sorted(ring) == sorted(sorted([1 + j, 1 + (j + 1) % k]) for j in range(k))  # the car's outline
    # The same layout at another time; only positions and velocities move.
    owner[0] = 7  # each view has its own
    later = sc.scene_at(1.5)
    assert later.node_object[0] == 0 and (later.node_object[1:] == owner[1:]).all()
    assert (later.scene.walls == s.walls).all()
    assert later.scene.positions[0].tolist() == [3.5, 1.0]


def test_a_scenario_keeps_its_own_tracks():
    xy = np.array([[0.0, 0.0], [4.0, 0.0]])
    objects = [Track("w", "dynamic", 0.3, [0.0, 2.0], xy)]
    sc = scenario(objects)
    before = sc.object_states(1.0)[0].copy()
    xy[1] = [40.0, 0.0]  # the caller's arrays and list change; the scenario's tracks do not
    objects.append(Track("x", "static", 0.3, [0.0], [[9.0, 9.0]]))
    assert (sc.object_states(1.0)[0] == before).all() and len(sc.objects) == 1
    with pytest.raises(ValueError, match="read-only"):
        sc.objects[0].xy[0, 0] = 1.0
    with pytest.raises(AttributeError):
        sc.objects.append(objects[1])


def test_times_of_other_types_and_a_pickled_scenario():
    walker = Track("w", "dynamic", 0.3, [0.0, 1.0, 2.0], [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    sc = Scenario("s", 0.1, 25.0, [1, 3.5], [29, 3.5], 2.0, 1.0, [-2, -5, 32, 12], None, [walker])
    assert sc.boundaries == () and sc.scene_at(0.5).scene.n == 1
    # A long double just below a sample keeps to the leg before it, as Track.state does.
    t = np.nextafter(np.longdouble(1), np.longdouble(0))
    if t < 1:  # where long double is wider than double
        assert sc.object_states(t)[1].tolist() == [[1.0, 0.0]] == [walker.state(t)[1].tolist()]
    assert sc.object_states(Fraction(1, 2))[0].tolist() == [[0.5, 0.0]]
    assert sc.object_states(np.float32(1.5))[0].tolist() == [[1.0, 0.5]]
    for bad in (None, "1", 1j, math.nan):
        with pytest.raises(InvalidSceneError, match="time"):
            sc.object_states(bad)
    copy = pickle.loads(pickle.dumps(sc))
    assert "_tracks" not in copy.__dict__ and not copy.objects[0].xy.flags.writeable
    assert copy.object_states(1.5)[0].tobytes() == sc.object_states(1.5)[0].tobytes()


def test_a_track_extrapolated_past_the_floats_is_refused_without_a_warning():
    # 6.6e306 m/s: 4 s on it is at 2.6e307 m, 30 s on past the floats, which the scene refuses by name.
    fast = Track("p0", "dynamic", 0.3, [0.0, 25.0], [[11.2, -3.5], [1.65e308, 4.25]])
    still = Track("p1", "static", 0.3, [0.0], [[5.0, 2.0]])
    sc = Scenario("fast", 0.1, 40.0, np.array([1.0, 1.0]), np.array([9.0, 1.0]), 1.0, 0.3,
                  np.array([0.0, -5.0, 10.0, 5.0]), [], [fast, still])
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert sc.object_states(4.0)[0][0, 0] == pytest.approx(11.2 + (1.65e308 - 11.2) / 25.0 * 4.0)
        assert np.isinf(sc.object_states(30.0)[0][0, 0]) and np.isinf(fast.state(30.0)[0][0])
        with pytest.raises(InvalidSceneError, match=r"positions\[0\]: must be finite"):
            sc.scene_at(30.0)
        # A headed box whose two samples are 1e-200 s apart: 1e110 s on, its yaw's share of the turn overflows
        # before it is held to 1, and its position stays finite (it does not move).
        box = Track("b", "dynamic", 0.3, [0.0, 1e-200], [[5.0, 2.0], [5.0, 2.0]], length=2.0, width=1.0,
                    yaw=[0.0, 1.0])
        assert box.state(1e110)[2] == pytest.approx(1.0)
        assert Scenario("box", 0.1, 40.0, np.array([1.0, 1.0]), np.array([9.0, 1.0]), 1.0, 0.3,
                        np.array([0.0, -5.0, 10.0, 5.0]), [], [box]).object_states(1e110)[2] == pytest.approx([1.0])


def test_a_track_sampled_at_the_ends_of_the_floats_is_read_without_a_warning():
    # From -1e308 s to 1e308 s the step of time overflows to inf s; the check of the times still reads it as
    # increasing, the speed as 0 m/s, and says nothing.
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        track = Track("p0", "dynamic", 0.3, [-1e308, 1e308], [[1.0, 2.0], [3.0, 2.0]])
        assert track.state(0.0)[1] == pytest.approx([0.0, 0.0])
        with pytest.raises(InvalidSceneError, match="times must increase strictly"):
            Track("p1", "dynamic", 0.3, [1e308, -1e308], [[1.0, 2.0], [3.0, 2.0]])


def _track(**over):
    args = {"id": "p0", "kind": "dynamic", "radius": 0.3, "t": [0.0, 1.0], "xy": [[0.0, 0.0], [1.0, 0.0]]}
    args.update(over)
    return Track(**args)


@pytest.mark.parametrize("over, field", [
    ({"t": "abc"}, "objects['p0'].t"),
    ({"t": [[0.0], [1.0, 2.0]]}, "objects['p0'].t"),
    ({"t": np.array([0.0, 1j])}, "objects['p0'].t"),
    ({"xy": "ab"}, "objects['p0'].xy"),
    ({"radius": "x"}, "objects['p0'].radius"),
    ({"radius": None}, "objects['p0'].radius"),
    ({"radius": [1, 2]}, "objects['p0'].radius"),
    ({"radius": 1j}, "objects['p0'].radius"),
    ({"length": "a", "width": 1.0}, "objects['p0'].length"),
    ({"length": 2.0, "width": 0.0}, "objects['p0'].width"),
    ({"length": 2.0, "width": 1.0, "yaw": "ab"}, "objects['p0'].yaw"),
    ({"id": 5}, "objects[5]"),
    ({"kind": ["dynamic"]}, "objects['p0'].kind"),
    ({"kind": np.array("dynamic")}, "objects['p0'].kind"),  # compares equal to "dynamic", but is no str
    # numbers written as text, which numpy and float() read as numbers
    ({"t": ["0", "1"]}, "objects['p0'].t"),
    ({"xy": [["0", "0"], ["1", "0"]]}, "objects['p0'].xy"),
    ({"radius": "0.3"}, "objects['p0'].radius"),
    ({"length": "2", "width": 1.0}, "objects['p0'].length"),
])
def test_a_track_refuses_what_is_not_its_field_by_name(over, field):
    # Each once let Python's own ValueError or TypeError through, or (a complex time) dropped a part with a warning.
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidSceneError) as info:
            _track(**over)
    assert info.value.field == field


@pytest.mark.parametrize("t, shape", [([[0.0, 1.0]], r"\(1, 2\)"), (0.0, r"\(\)")])
def test_a_tracks_times_of_another_rank_are_named_by_their_shape(t, shape):
    # Both said "needs at least one sample", though they hold two and one.
    with pytest.raises(InvalidSceneError, match=r"objects\['p0'\]\.t: must be a 1-d array of sample times, s, got "
                       rf"shape {shape}"):
        _track(t=t)
    with pytest.raises(InvalidSceneError, match="needs at least one sample"):
        _track(t=[], xy=np.empty((0, 2)))


def _scenario(**over):
    args = {"name": "s", "dt": 0.1, "time_limit": 10.0, "start": np.array([1.0, 1.0]), "goal": np.array([9.0, 1.0]),
            "speed": 1.0, "radius": 0.3, "area": np.array([0.0, -5.0, 10.0, 5.0]), "boundaries": [],
            "objects": [_track()]}
    args.update(over)
    return Scenario(**args)


@pytest.mark.parametrize("over, field", [
    ({"dt": "x"}, "dt"),
    ({"dt": None}, "dt"),
    ({"time_limit": 0.05}, "time_limit"),
    ({"dt": 1e-7, "time_limit": 0.5}, "time_limit"),
    ({"area": "abcd"}, "area"),
    ({"padding": "x"}, "padding"),
    ({"goal": [9.0, 1.0, 5.0]}, "ego.goal"),
    ({"goal": [9.0, float("nan")]}, "ego.goal"),
    ({"objects": [{"id": "p0"}]}, "objects"),
    ({"objects": None}, "objects"),
    ({"meta": [1]}, "meta"),
    ({"name": 5}, "name"),
    ({"dt": "0.1"}, "dt"),
    ({"speed": "2"}, "ego.speed"),  # the scenario kept it as the str, and the simulator's product failed
    ({"radius": "0.3"}, "ego.radius"),
    ({"area": ["0", "-5", "10", "5"]}, "area"),
])
def test_a_scenario_refuses_what_is_not_its_field_by_name(over, field):
    with pytest.raises(InvalidSceneError) as info:
        _scenario(**over)
    assert info.value.field == field


def test_a_track_or_a_scenario_past_the_format_s_sizes_is_refused_in_code_too():
    """The file reader refused more than MAX_SAMPLES samples or MAX_OBJECTS objects, a Track and a Scenario built
    in code took them."""
    from topochannel.scenario import MAX_OBJECTS, MAX_SAMPLES

    n = MAX_SAMPLES + 1
    with pytest.raises(InvalidSceneError, match=f"{n} samples are more than {MAX_SAMPLES}"):
        _track(t=np.arange(n, dtype=float), xy=np.zeros((n, 2)))
    assert len(_track(t=np.arange(MAX_SAMPLES, dtype=float), xy=np.zeros((MAX_SAMPLES, 2))).t) == MAX_SAMPLES
    one = _track()
    with pytest.raises(InvalidSceneError, match=f"{MAX_OBJECTS + 1} objects are more than {MAX_OBJECTS}"):
        _scenario(objects=[one] * (MAX_OBJECTS + 1))


def test_a_scenario_keeps_its_speed_and_radius_as_floats():
    """They were kept as given: numpy numbers stayed numpy's (and ``speed=True`` a bool, now refused)."""
    sc = _scenario(speed=np.int64(1), radius=np.float32(0.25))
    assert type(sc.speed) is float and sc.speed == 1.0
    assert type(sc.radius) is float and sc.radius == 0.25
    with pytest.raises(InvalidSceneError, match=r"ego.speed: must be a finite number, got True, a bool"):
        _scenario(speed=True)


def test_a_scenario_takes_its_boundaries_as_an_array_too():
    ring = np.array([[[0.5, -4.0], [9.5, -4.0], [9.5, 4.0], [0.5, 4.0], [0.5, -4.0]]])
    # Objects from a generator are kept (its check once used it up: no object), and a dict is refused even where
    # the boundaries alone would make a scene.
    tracks = [_track(), _track(id="p1")]
    assert [o.id for o in _scenario(boundaries=ring, objects=(t for t in tracks)).objects] == ["p0", "p1"]
    with pytest.raises(InvalidSceneError, match="objects: must be a sequence of Track, got dict"):
        _scenario(boundaries=ring, objects={})
    sc = _scenario(boundaries=ring)  # numpy's truth value of the array once raised
    assert len(sc.boundaries) == 1 and np.array_equal(sc.boundaries[0], ring[0])
    assert _scenario().time_limit == 10.0 and _scenario(time_limit=0.1).time_limit == 0.1  # one step is a run


def test_a_box_footprint_takes_one_finite_point_and_one_finite_yaw():
    """A position of text or of three numbers, and a yaw of text, were numpy's errors; a NaN gave NaN corners, and
    an array of yaws a stack of footprints."""
    from topochannel.errors import QueryError

    box = _track(length=2.0, width=1.0)
    assert np.allclose(box.footprint([1.0, 1.0], 0.0), [[2, 1.5], [0, 1.5], [0, 0.5], [2, 0.5]])
    for pos, words in (("ab", "pos must be numbers, got text"), ([1, 2, 3], r"pos must be a finite point \(x, y\)"),
                       ([math.nan, 2.0], r"pos must be a finite point \(x, y\), m, got \[nan, 2.0\]")):
        with pytest.raises(QueryError, match=f"footprint of 'p0': {words}"):
            box.footprint(pos, 0.0)
    for yaw in ("x", math.nan, math.inf, True, np.array([0.0, 1.0]), None):
        with pytest.raises(QueryError, match="footprint of 'p0': yaw must be a finite number of radians"):
            box.footprint([1.0, 1.0], yaw)


def test_a_scenario_refuses_boundaries_and_objects_that_are_not_sequences():
    """``boundaries=5`` and ``objects=<one Track>`` were Python's TypeError from ``tuple``."""
    with pytest.raises(InvalidSceneError, match="boundaries: must be a sequence of polylines, got int"):
        _scenario(boundaries=5)
    with pytest.raises(InvalidSceneError, match=r"objects: must be a sequence of Track, got one Track \(put it in"):
        _scenario(objects=_track())
    with pytest.raises(InvalidSceneError, match="objects: must be a sequence of Track, got float"):
        _scenario(objects=1.5)


def test_a_scenario_time_is_not_a_bool_or_an_array():
    """``scene_at(True)`` was the scene at 1 s, and ``scene_at(np.array([0.]))`` only numpy's deprecation warning;
    a 0-d array is its value."""
    sc = _scenario()
    for bad, got in ((True, "True, a bool"), (np.bool_(False), "False, a bool"), (np.array(True), "True, a bool"),
                     (np.array([0.0]), "an array of shape (1,)")):
        for ask in (sc.scene_at, sc.present, sc.object_states, sc.objects[0].state):
            with pytest.raises(InvalidSceneError, match=f"time: must be a real number, got {re.escape(got)}"):
                ask(bad)
    assert sc.scene_at(np.array(0.5)).scene.positions.tolist() == sc.scene_at(0.5).scene.positions.tolist()
    assert sc.scene_at(1).time == 1.0
