"""Scenario files: an exact round trip, and malformed files refused with the JSON path of the bad field."""

import json

import numpy as np
import pytest

from topochannel.formats import ScenarioFormatError, load_scenario, save_scenario, scenario_from_dict, scenario_to_dict
from topochannel.scenario import Scenario, Track
from topochannel.synthetic import synthetic_scenario


def mixed_scenario():
    ped = Track("p1", "dynamic", 0.3, [0.0, 0.4, 0.8], [[1.0, 2.0], [1.2, 2.1], [1.5, 2.1]])
    car = Track("c1", "dynamic", 1.0, [0.0, 0.5], [[10.0, 3.0], [11.0, 3.0]], length=4.5, width=1.9,
                yaw=[0.0, 0.1])
    post = Track("s1", "static", 0.2, [0.0], [[5.0, 5.0]])
    return Scenario("mixed", 0.1, 20.0, [0, 0], [20, 5], 1.5, 0.8, [-5, -5, 25, 10],
                    [np.array([[-5.0, -1], [25, -1]])], [ped, car, post], 0.25, {"source": "test"})


@pytest.mark.parametrize("make", [mixed_scenario, lambda: synthetic_scenario(3)])
def test_round_trip_is_exact(tmp_path, make):
    s = make()
    back = load_scenario(save_scenario(s, tmp_path / "s.json"))
    assert scenario_to_dict(back) == scenario_to_dict(s)
    for t in (0.0, 0.33, 7.0, 30.0):  # past the tracks' ends too
        a, b = s.scene_at(t, [1.0, 1.0]), back.scene_at(t, [1.0, 1.0])
        assert np.array_equal(a.scene.positions, b.scene.positions)
        assert np.array_equal(a.scene.velocities, b.scene.velocities)
        assert np.array_equal(a.node_object, b.node_object)


def write(tmp_path, d):
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(d) if isinstance(d, dict) else d)
    return p


def good():
    return scenario_to_dict(mixed_scenario())


@pytest.mark.parametrize("edit, where", [
    (lambda d: d["ego"].pop("speed"), r"ego\.speed: is missing"),
    (lambda d: d["objects"][1].pop("x"), r"objects\[1\]\.x: is missing"),
    (lambda d: d.update(dt="fast"), r"dt: must be a finite number"),
    (lambda d: d["objects"][0].update(t=5), r"objects\[0\]\.t: must be a list"),
    (lambda d: d["ego"].update(start=[1, 2, 3]), r"ego\.start: must be a point"),
    (lambda d: d.update(version=2), r"version: version 2 is not supported"),
    (lambda d: d.update(version=1.0), r"version: version 1\.0 is not supported"),
    (lambda d: d.update(version="1"), r"version: version \"1\" is not supported"),
    (lambda d: d.update(format="other"), r"format: must be 'topochannel\.scenario'"),
    (lambda d: d["objects"][0].update(t=[]), r"objects\[0\]\.t: needs at least one sample"),
    (lambda d: d["objects"][0].update(x=[1.0, 2.0]), r"objects\[0\]\.x: must have 3 entries"),
    (lambda d: d["objects"][0]["t"].__setitem__(2, 0.1), r"objects\[0\]\.t\[2\]: times must increase"),
    (lambda d: d["objects"][0].update(t=[0.0, 5e-324, 1.0]), r"objects\[0\].*samples 0 and 1 are too close in time"),
    (lambda d: d.update(dt=10**400), r"dt: must be a finite number, got inf"),  # more digits than a float holds
    (lambda d: d.update(objects=[], boundaries=[]), r"objects: a scenario needs at least one object or boundary"),
    # A misspelt field was left out unread: the road's edges gone, an object there always, the ego's radius 1 m.
    (lambda d: d.update(boundries=d.pop("boundaries")), r"bad.json: boundries: is not a field of the format; valid: "
                                                         r"format, version, name, dt"),
    (lambda d: d["ego"].update(radious=5), r"ego\.radious: is not a field of the format; valid: start, goal"),
    (lambda d: d["objects"][1].update(present_untill=1.0), r"objects\[1\]\.present_untill: is not a field"),
])
def test_malformed_file_names_the_field(tmp_path, edit, where):
    d = good()
    edit(d)
    with pytest.raises(ScenarioFormatError, match=where) as exc:
        load_scenario(write(tmp_path, d))
    assert "bad.json" in str(exc.value)


def test_a_path_that_is_no_path_is_refused_by_name():
    for bad in (None, 5, ["a.json"]):  # Python's TypeError from Path()
        with pytest.raises(ScenarioFormatError, match="a scenario file's path must be a str or a path, got"):
            load_scenario(bad)


def test_writing_what_is_no_scenario_or_to_what_is_no_path_is_refused_before_a_write(tmp_path):
    """``scenario_to_dict`` and ``save_scenario`` of a dict were Python's AttributeError; a path of None or an int
    its TypeError."""
    sc = mixed_scenario()
    for bad in (scenario_to_dict(sc), None, "s.json"):
        with pytest.raises(ScenarioFormatError, match=f"scenario_to_dict takes a Scenario, got {type(bad).__name__}"):
            scenario_to_dict(bad)
        with pytest.raises(ScenarioFormatError, match=f"save_scenario takes a Scenario, got {type(bad).__name__}"):
            save_scenario(bad, tmp_path / "new" / "s.json")
    for bad in (None, 5):
        with pytest.raises(ScenarioFormatError, match=f"path must be a str or a path, got {type(bad).__name__}"):
            save_scenario(sc, bad)
    assert list(tmp_path.iterdir()) == []


def test_a_dict_built_in_code_with_numpy_numbers_or_values_json_has_not():
    """The error's own message was made with json.dumps, which raised Python's TypeError for a numpy number, a set
    or bytes; numpy numbers are now read as the numbers they are, the others named with their type."""
    d = good()
    d.update(dt=np.float32(0.125), version=np.int64(1))
    d["objects"][0].update(radius=np.int32(1))
    sc = scenario_from_dict(d)
    assert sc.dt == 0.125 and sc.objects[0].radius == 1.0
    for edit, where in (
            (lambda d: d.update(dt={1, 2}), r"dt: must be a finite number, got \{1, 2\}, of type set"),
            (lambda d: d.update(dt=b"x"), r"dt: must be a finite number, got b'x', of type bytes"),
            (lambda d: d.update(dt=np.bool_(True)), r"dt: must be a finite number, got .*True, of type bool"),
            (lambda d: d["objects"][0].update(id=np.int64(5)), r"objects\[0\]\.id: must be a string, got 5, of type "
                                                                r"int64"),
            (lambda d: d.update(version=np.int64(2)), r"version: version 2, of type int64 is not supported")):
        d = good()
        edit(d)
        with pytest.raises(ScenarioFormatError, match=where):
            scenario_from_dict(d)


def test_sample_times_at_the_ends_of_the_floats_are_read_without_a_warning(tmp_path):
    import warnings

    d = good()
    d["objects"][0].update(t=[-1e308, 1e308, 1.5e308])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # np.diff of the times overflowed, with a warning on every command
        assert load_scenario(write(tmp_path, d)).objects[0].t.tolist() == [-1e308, 1e308, 1.5e308]


def test_a_key_twice_in_one_object_is_refused(tmp_path):
    text = json.dumps(good()).replace('"dt": 0.1', '"dt": 0.1, "dt": 0.5', 1)
    assert text.count('"dt"') == 2
    with pytest.raises(ScenarioFormatError, match=r"bad.json: \$: key \"dt\" appears twice in one object"):
        load_scenario(write(tmp_path, text))
    d = good()
    d["meta"] = {"any": {"nested": [1, {"key": "of its own"}]}}  # meta is free-form: its keys are not checked
    assert load_scenario(write(tmp_path, d)).meta == d["meta"]


def test_nan_is_refused_with_its_path(tmp_path):
    text = json.dumps(good()).replace('"x": [1.0, 1.2, 1.5]', '"x": [1.0, NaN, 1.5]')
    assert "NaN" in text
    with pytest.raises(ScenarioFormatError, match=r"objects\[0\]\.x\[1\]: must be a finite number, got \"NaN\""):
        load_scenario(write(tmp_path, text))


def test_an_integer_of_more_digits_than_python_reads_is_refused(tmp_path):
    text = json.dumps(good()).replace('"dt": 0.1', '"dt": 1' + "0" * 5000)
    assert "0" * 5000 in text
    with pytest.raises(ScenarioFormatError, match=r"dt: must be a finite number, got inf"):
        load_scenario(write(tmp_path, text))


def test_nesting_past_what_can_be_read_is_refused(tmp_path):
    with pytest.raises(ScenarioFormatError, match=r"bad\.json: \$: nested too deeply to read"):
        load_scenario(write(tmp_path, "[" * 100_000 + "]" * 100_000))


def test_an_integer_too_large_for_a_float_in_a_dictionary_is_refused():
    d = good()
    d["ego"]["speed"] = 10**400
    with pytest.raises(ScenarioFormatError, match=r"ego\.speed: must be a finite number, got an integer of 1329 bits"):
        scenario_from_dict(d)


def test_a_file_that_is_not_utf8_is_refused(tmp_path):
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(good()), encoding="utf-16")
    with pytest.raises(ScenarioFormatError, match=r"bad\.json.*not UTF-8 text \(byte 0"):
        load_scenario(p)


def test_not_json_is_refused(tmp_path):
    with pytest.raises(ScenarioFormatError, match=r"\$: not valid JSON"):
        load_scenario(write(tmp_path, "{"))


def test_save_scenario_refuses_meta_that_strict_json_cannot_hold_before_it_writes(tmp_path):
    # Was: Python's ValueError (NaN), TypeError (a set) and RecursionError (deep nesting), from json.
    from dataclasses import replace

    deep: list = []
    for _ in range(100_000):
        deep = [deep]
    base = synthetic_scenario(0)
    for meta, word in (({"gain": float("nan")}, "Out of range float"), ({"ids": {1, 2}}, "set is not JSON"),
                       ({"deep": deep}, "RecursionError|recursion")):
        out = tmp_path / "sub" / "s.json"
        with pytest.raises(ScenarioFormatError, match=rf"s\.json: meta: cannot be written as strict JSON .*({word})"):
            save_scenario(replace(base, meta=meta), out)
        assert not out.parent.exists()  # nothing written, not even the folder
    fine = save_scenario(replace(base, meta={"note": [1, {"k": "v"}]}), tmp_path / "ok.json")
    assert load_scenario(fine).meta == {"note": [1, {"k": "v"}]}
