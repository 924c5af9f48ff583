"""The pinned plans of tests/data/regression_plans.json are reproduced: node ids exactly, times, subgoals and paths
to 1e-7 (see tests/regression.py for how and why the file is rewritten)."""

import json

import numpy as np
import pytest

from regression import PATH, compute

PINNED = json.loads(PATH.read_text())["plans"]


@pytest.fixture(scope="module")
def current():
    return compute()


@pytest.mark.parametrize("key", sorted(PINNED))
def test_plan_matches_pinned(current, key):
    want, got = PINNED[key], current[key]
    assert got["status"] == want["status"]
    assert len(got["segments"]) == len(want["segments"])
    for g, w in zip(got["segments"], want["segments"]):
        assert g["triangles"] == w["triangles"]
        assert np.allclose(g["t"], w["t"], atol=1e-7)
        assert np.allclose(g["subgoal"], w["subgoal"], atol=1e-7)
        assert (g["event"] is None) == (w["event"] is None)
        if w["event"] is not None:
            assert g["event"][:2] == w["event"][:2]
            assert g["event"][2] == pytest.approx(w["event"][2], abs=1e-7)
    if want["path"] is None:
        assert got["path"] is None
    else:
        assert np.allclose(got["path"], want["path"], atol=1e-7)


def test_pinned_set_is_not_trivial():
    statuses = {v["status"] for v in PINNED.values()}
    assert "success" in statuses and len(statuses) >= 3
    assert sum(len(v["segments"]) for v in PINNED.values()) > len(PINNED)
