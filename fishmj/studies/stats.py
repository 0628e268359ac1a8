"""Aggregate statistics of score matrices, after Agarwal et al. 2021 (rliable), in numpy.

A score matrix is ``(runs, tasks)``: one normalised score per seed and task. The IQM is the mean
of the middle 50 % of all runs x tasks scores (``scipy.stats.trim_mean`` with 0.25 cut, as
rliable). Confidence intervals are percentile intervals over a *stratified* bootstrap: each
replicate resamples runs with replacement independently within each task (so every task keeps
its weight). Probability of improvement P(X > Y) is, per task, the Mann-Whitney statistic over
all run pairs (ties count 1/2), averaged over tasks. rliable itself pulls pandas, statsmodels
and arch, hence this module.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Stat = Callable[[np.ndarray], np.ndarray]


def iqm(scores: np.ndarray) -> np.ndarray:
    """Interquartile mean over the last two axes (runs, tasks); leading axes are kept."""
    from scipy.stats import trim_mean  # here: scipy.stats takes ~1 s to import

    s = np.asarray(scores, dtype=float)
    return trim_mean(s.reshape(*s.shape[:-2], -1), 0.25, axis=-1)


def stratified_resample(scores: np.ndarray, reps: int, rng: np.random.Generator) -> np.ndarray:
    """``reps`` resampled matrices (reps, runs, tasks): runs drawn with replacement per task."""
    s = np.asarray(scores, dtype=float)
    idx = rng.integers(0, s.shape[0], size=(reps, *s.shape))
    return np.take_along_axis(s[None], idx, axis=1)


def percentile_ci(samples: np.ndarray, level: float = 0.95) -> tuple[float, float]:
    """The central ``level`` percentile interval of bootstrap ``samples``."""
    lo, hi = np.percentile(samples, [50 * (1 - level), 50 * (1 + level)])
    return float(lo), float(hi)


def aggregate(
    scores: np.ndarray, stat: Stat = iqm, reps: int = 2000, seed: int = 0, level: float = 0.95
) -> dict:
    """``stat`` of a score matrix with its stratified-bootstrap CI: {value, ci_low, ci_high}."""
    rng = np.random.default_rng(seed)
    lo, hi = percentile_ci(stat(stratified_resample(scores, reps, rng)), level)
    return {"value": float(stat(np.asarray(scores, dtype=float))), "ci_low": lo, "ci_high": hi}


def probability_of_improvement(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """P(X > Y) of score matrices x (n, tasks), y (m, tasks) over their last two axes."""
    x = np.asarray(x, dtype=float)[..., :, None, :]
    y = np.asarray(y, dtype=float)[..., None, :, :]
    per_task = np.mean((x > y) + 0.5 * (x == y), axis=(-3, -2))
    return per_task.mean(axis=-1)


def improvement(
    x: np.ndarray, y: np.ndarray, reps: int = 2000, seed: int = 0, level: float = 0.95
) -> dict:
    """P(X > Y) with a CI from independent stratified bootstraps of x and y."""
    rng = np.random.default_rng(seed)
    boot = probability_of_improvement(
        stratified_resample(x, reps, rng), stratified_resample(y, reps, rng)
    )
    lo, hi = percentile_ci(boot, level)
    return {"value": float(probability_of_improvement(x, y)), "ci_low": lo, "ci_high": hi}


def performance_profile(scores: np.ndarray, taus: np.ndarray) -> np.ndarray:
    """Fraction of runs x tasks scoring above each tau, over the last two axes."""
    s = np.asarray(scores, dtype=float)
    flat = s.reshape(*s.shape[:-2], 1, -1)
    return np.mean(flat > np.asarray(taus, dtype=float)[:, None], axis=-1)


def profile_band(
    scores: np.ndarray, taus: np.ndarray, reps: int = 2000, seed: int = 0, level: float = 0.95
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Performance profile at ``taus`` and its pointwise stratified-bootstrap band (lo, hi)."""
    rng = np.random.default_rng(seed)
    boot = performance_profile(stratified_resample(scores, reps, rng), taus)  # (reps, taus)
    lo, hi = np.percentile(boot, [50 * (1 - level), 50 * (1 + level)], axis=0)
    return performance_profile(scores, taus), lo, hi


def mean_ci(values, level: float = 0.95) -> dict[str, float]:
    """Mean of ``values`` with its two-sided t-interval (NaN bounds for fewer than two)."""
    x = np.asarray(values, dtype=float)
    if len(x) < 2:
        mean = float(x[0]) if len(x) else float("nan")
        return {"mean": mean, "ci_low": float("nan"), "ci_high": float("nan")}
    from scipy.stats import t

    mean = float(np.mean(x))
    half = float(t.ppf(0.5 + level / 2, len(x) - 1) * np.std(x, ddof=1) / np.sqrt(len(x)))
    return {"mean": mean, "ci_low": mean - half, "ci_high": mean + half}
