"""The robustness study's conditions and headline, on synthetic records (no episodes run)."""

import numpy as np
import pytest
from scipy import stats

from fishmj.studies.robustness import EXACT, QUICK_GRID, Condition, conditions, sensitivity


def test_every_new_knob_is_a_condition_and_its_nominal_is_the_calibrated_plant():
    conds = {c.label: c for c in conditions(QUICK_GRID)}
    assert conds["drag 2x"].knobs == {"drag_scale": 2.0}
    assert conds["thrust gain 0.7"].knobs == {"thrust_gain": 0.7}
    assert conds["moment gain 1.3"].knobs == {"moment_gain": 1.3}
    assert conds["yaw damping asym -1"].knobs == {"yaw_damping_asym": -1.0}
    for nominal in ("drag 1x", "thrust gain 1", "moment gain 1", "yaw damping asym +0"):
        assert conds[nominal].knobs == {} and conds[nominal].plant == "mujoco"


def _record(cond: Condition, seed: int, task: str, score: float) -> dict:
    cell = {"controller": "c", "seed": seed, "task": task}
    return {"condition": cond, "cell": cell, "result": {"score": score}}


def test_headline_means_intervals_worst_and_drop():
    exact, nominal = Condition("plant", EXACT, EXACT), Condition("plant", "mujoco")
    weak = Condition("thrust_gain", "thrust gain 0.7", knobs={"thrust_gain": 0.7})
    same = Condition("drag", "drag 1x")  # the calibrated plant again: counted once
    scores = [(exact, (1000, 1000)), (nominal, (900, 800)), (weak, (600, 500)), (same, (900, 800))]
    records = [
        _record(cond, seed, task, s + (10 if task == "b" else -10))
        for cond, per_seed in scores
        for seed, s in enumerate(per_seed)
        for task in ("a", "b")
    ]
    head = sensitivity(records)["c"]
    assert set(head["conditions"]) == {EXACT, "mujoco", "thrust gain 0.7"}
    assert head["mean_mujoco_conditions"] == pytest.approx(700.0)  # seeds 750 and 650
    half = stats.t.ppf(0.975, 1) * np.std([750, 650], ddof=1) / np.sqrt(2)
    assert head["ci"] == pytest.approx([700 - half, 700 + half])
    assert head["worst_condition"] == "thrust gain 0.7" and head["worst"] == pytest.approx(550)
    assert head["drop"] == pytest.approx(0.3) and head["worst_drop"] == pytest.approx(0.45)
