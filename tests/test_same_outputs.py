"""Equal outputs (``same_as``): found on known equal and known different estimates, named
after the earlier method, and marked in the ranking and the report."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from hexsep.separation.replay import SAME_TOLERANCE, Replay, same_outputs
from hexsep.studies.compare.report import render
from hexsep.studies.compare.run import aggregate, ranking

N = 200
MASK = np.arange(N) >= 50  # the "state-3" samples: the last 150


def fake_replay(F_inte_hat: np.ndarray) -> Replay:
    """A Replay holding only an estimate (a state with no fit and no failure)."""
    state = SimpleNamespace(stream=SimpleNamespace(method=None), failure="")
    return Replay(F_inte_hat=np.asarray(F_inte_hat, dtype=float),
                  F_aero_hat=np.zeros((N, 3)), phase=np.zeros(N), state=state,
                  cost_per_sample=0.0)


@pytest.fixture
def estimate():
    rng = np.random.default_rng(3)
    return rng.normal(0.0, 1.0, (N, 3))


def test_identical_outputs_are_the_same(estimate):
    got = same_outputs({"a": fake_replay(estimate), "b": fake_replay(estimate.copy())}, MASK)
    assert set(got) == {"b"}
    assert got["b"]["same_as"] == "a" and got["b"]["max_difference"] == 0.0
    assert got["b"]["why"]


def test_outputs_equal_within_the_tolerance_are_the_same(estimate):
    other = estimate.copy()
    other[MASK] += 0.9 * SAME_TOLERANCE * np.sign(np.sin(np.arange(MASK.sum())))[:, None]
    got = same_outputs({"a": fake_replay(estimate), "b": fake_replay(other)}, MASK)
    assert got["b"]["same_as"] == "a"
    assert got["b"]["max_difference"] == pytest.approx(0.9 * SAME_TOLERANCE, rel=1e-3)


@pytest.mark.parametrize("axis", [0, 1, 2])
def test_one_sample_beyond_the_tolerance_makes_them_different(estimate, axis):
    other = estimate.copy()
    other[120, axis] += 3 * SAME_TOLERANCE  # one state-3 sample, one axis
    assert same_outputs({"a": fake_replay(estimate), "b": fake_replay(other)}, MASK) == {}
    # a visible difference, too
    other[120, axis] += 0.2
    assert same_outputs({"a": fake_replay(estimate), "b": fake_replay(other)}, MASK) == {}


def test_only_the_masked_samples_count(estimate):
    other = estimate.copy()
    other[:50] += 5.0  # before state-3
    got = same_outputs({"a": fake_replay(estimate), "b": fake_replay(other)}, MASK)
    assert got["b"]["same_as"] == "a" and got["b"]["max_difference"] == 0.0


def test_the_earlier_method_is_named(estimate):
    """The method first in ``order`` is the reference; a third equal one is named after the
    first of the group, not after the second; a different one is left out."""
    replays = {"z": fake_replay(estimate), "y": fake_replay(estimate.copy()),
               "x": fake_replay(estimate.copy()), "w": fake_replay(estimate + 1.0)}
    got = same_outputs(replays, MASK, order=["y", "w", "x", "z"])
    assert {m: v["same_as"] for m, v in got.items()} == {"x": "y", "z": "y"}
    got = same_outputs(replays, MASK, order=["x", "z", "y", "w"])
    assert {m: v["same_as"] for m, v in got.items()} == {"z": "x", "y": "x"}
    got = same_outputs(replays, MASK)  # default: the dict's order
    assert {m: v["same_as"] for m, v in got.items()} == {"y": "z", "x": "z"}


def _record(name: str, i: int, totals: dict, same: dict) -> dict:
    methods = {m: {"total": t, "separation": t, "same_as": same.get(m)}
               for m, t in totals.items()}
    return {"key": f"{name}/s{i}", "name": name, "seed_index": i, "seed": i, "status": "done",
            "raw": 2.0, "observer": 0.1, "samples": 10, "wall_time": 1.0, "methods": methods}


def test_the_ranking_and_the_report_mark_equal_outputs(estimate):
    """'b' equals hover_baseline in every run (found by same_outputs on equal estimates): no
    rank of its own, listed after the ranked methods, and the report says whose output it is
    and in how many runs; 'c', equal in one run of two, keeps its rank."""
    base = fake_replay(estimate)
    found = same_outputs({"hover_baseline": base, "b": fake_replay(estimate.copy()),
                          "c": fake_replay(estimate.copy())}, MASK)
    assert {m: v["same_as"] for m, v in found.items()} == {"b": "hover_baseline",
                                                            "c": "hover_baseline"}
    methods = ["a", "b", "c", "hover_baseline"]
    records = [_record("wind_0", 0, {"a": 0.2, "b": 0.5, "c": 0.5, "hover_baseline": 0.5},
                       found),
               _record("wind_0", 1, {"a": 0.3, "b": 0.6, "c": 0.7, "hover_baseline": 0.6},
                       {"b": found["b"]})]
    agg = aggregate(records, methods)
    assert agg["scenarios"]["wind_0"]["methods"]["b"]["same_as"] == "hover_baseline"
    assert agg["scenarios"]["wind_0"]["methods"]["b"]["same_as_runs"] == 2
    assert agg["scenarios"]["wind_0"]["methods"]["c"]["same_as"] is None
    assert agg["scenarios"]["wind_0"]["methods"]["c"]["same_as_runs"] == 1
    ranked = ranking(agg, methods)
    assert [(r["method"], r["rank"]) for r in ranked] == [
        ("a", 1), ("hover_baseline", 2), ("c", 3), ("b", None)]
    result = {"seeds": 2, "methods": methods, "records": records, **agg, "ranking": ranked,
              "available": ["wind_0"], "wall_time": 1.0, "jobs": 1, "cpu_count": 2,
              "duration": None, "overrides": []}
    text = render(result)
    table = text[text.index("## Ranking"):text.index("## By family")]
    rows = {line.split("|")[2].strip(): line for line in table.splitlines()
            if line.startswith("| ") and "rank" not in line}
    assert set(rows) == set(methods)
    assert rows["b"].startswith("| - | b |")
    assert rows["b"].rstrip(" |").endswith("hover_baseline (2 of 2)")
    assert rows["c"].startswith("| 3 | c |")
    assert rows["c"].rstrip(" |").endswith("hover_baseline (1 of 2)")
    for m in ("a", "hover_baseline"):
        assert rows[m].endswith("|  |")
