"""IQM, stratified bootstrap, probability of improvement and profiles against hand computations."""

import numpy as np
import pytest

from fishmj.studies import stats


def test_iqm_is_the_mean_of_the_middle_half_of_all_scores():
    scores = np.array([[1, 2], [3, 4], [5, 6], [7, 100]])  # 8 values: drop 1, 2 and 7, 100
    assert stats.iqm(scores) == pytest.approx((3 + 4 + 5 + 6) / 4)
    assert stats.iqm(np.stack([scores, scores + 1])) == pytest.approx([4.5, 5.5])


def test_stratified_resample_draws_runs_within_each_task():
    scores = np.array([[0.0, 10.0], [1.0, 11.0], [2.0, 12.0]])
    boot = stats.stratified_resample(scores, 200, np.random.default_rng(3))
    assert boot.shape == (200, 3, 2)
    assert set(np.unique(boot[..., 0])) <= {0.0, 1.0, 2.0}
    assert set(np.unique(boot[..., 1])) <= {10.0, 11.0, 12.0}
    idx = np.random.default_rng(3).integers(0, 3, size=(200, 3, 2))
    by_hand = [[[scores[idx[b, r, t], t] for t in range(2)] for r in range(3)] for b in range(200)]
    assert np.array_equal(boot, by_hand)


def test_ci_collapses_when_every_run_of_a_task_scores_the_same():
    scores = np.column_stack([np.full(4, 5.0), np.full(4, 7.0)])  # [5 5 5 5 7 7 7 7] -> 6
    assert stats.aggregate(scores, reps=300) == {"value": 6.0, "ci_low": 6.0, "ci_high": 6.0}


def test_percentile_ci_is_the_central_95_percent():
    assert stats.percentile_ci(np.arange(101.0)) == pytest.approx((2.5, 97.5))


def test_probability_of_improvement_by_hand():
    x = np.array([[1.0, 0.0], [2.0, 0.0], [3.0, 0.0]])
    y = np.array([[2.0, 1.0], [2.0, 1.0], [0.0, 1.0]])
    # task 0: x=1 wins 1 of 3 (vs 0), x=2 ties twice and wins once (2), x=3 wins all (3): 6/9
    # task 1: x always loses: 0.  Mean over tasks: 1/3.
    assert stats.probability_of_improvement(x, y) == pytest.approx(1 / 3)
    assert stats.probability_of_improvement(y, x) == pytest.approx(2 / 3)
    out = stats.improvement(x, y, reps=500)
    assert out["ci_low"] <= out["value"] <= out["ci_high"]


def test_performance_profile_counts_scores_above_tau():
    scores = np.array([[100.0, 500.0], [900.0, 1000.0]])
    taus = np.array([0.0, 500.0, 950.0])
    assert stats.performance_profile(scores, taus) == pytest.approx([1.0, 0.5, 0.25])
    frac, lo, hi = stats.profile_band(np.full((3, 2), 400.0), taus, reps=200)
    assert np.array_equal(frac, [1.0, 0.0, 0.0]) and np.array_equal(lo, hi)
