"""System identification of the 3-DOF model: fit (m11, m22, m33, d11, d22, d33) to any plant.

Excitation: ``segments`` runs of ``steps`` control periods, each from the pool centre with a
random heading and body velocity, under piecewise-constant random actions over the paper's
ranges (tau_u in [0, 8] N, tau_r in [-6, 6] N m) held for 1-8 periods. A run lasts 6 s, so
the fish (at most ~0.5 m/s) stays well inside the pool.

Fit: a linear least-squares guess from eqs (5)-(7) written at each period's midpoint state
with finite-difference derivatives, refined by nonlinear least squares on the one-step RK4
prediction error of (u, v, r) over the control period (log-parameters, so they stay > 0).
For a plant that *is* eqs (5)-(7) the second stage is exact; for the MuJoCo plant it gives the
3-DOF model that best predicts one control period under this excitation.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from fishmj.dynamics import rk4_step
from fishmj.geometry import POOL_SIZE
from fishmj.paper import paper
from fishmj.params import FishParams
from fishmj.plants.base import Plant

POOL_CENTRE = (POOL_SIZE / 2, POOL_SIZE / 2)
TAU_U = tuple(paper()["actions"]["follower_thrust"])  # the widest thrust range, 0-8 N
TAU_R = tuple(paper()["actions"]["yaw_moment"])


@dataclass(frozen=True)
class Transitions:
    """Observed one-period transitions: states before (N, 6), actions (N, 2), states after."""

    before: np.ndarray
    actions: np.ndarray
    after: np.ndarray
    dt: float


def excitation(seed: int = 0, segments: int = 12, steps: int = 60) -> tuple[np.ndarray, np.ndarray]:
    """Initial states (segments, 6) and actions (segments, steps, 2) for :func:`collect`."""
    rng = np.random.default_rng(seed)
    inits = np.column_stack(
        [
            np.full(segments, POOL_CENTRE[0]),
            np.full(segments, POOL_CENTRE[1]),
            rng.uniform(-np.pi, np.pi, segments),
            rng.uniform(0.0, 0.4, segments),
            rng.uniform(-0.15, 0.15, segments),
            rng.uniform(-0.5, 0.5, segments),
        ]
    )
    actions = np.empty((segments, steps, 2))
    for seg in actions:
        t = 0
        while t < steps:
            hold = int(rng.integers(1, 9))
            seg[t : t + hold] = [rng.uniform(*TAU_U), rng.uniform(*TAU_R)]
            t += hold
    return inits, actions


def collect(plant: Plant, seed: int = 0, segments: int = 12, steps: int = 60) -> Transitions:
    """Run the excitation on fish 0 of ``plant`` (other fish, if any, are left idle)."""
    inits, actions = excitation(seed, segments, steps)
    before, acts, after = [], [], []
    idle = np.zeros((plant.n_fish, 2))
    for init, seg in zip(inits, actions):
        states = np.zeros((plant.n_fish, 6))
        states[0] = init
        s = plant.reset(states)[0]
        for a in seg:
            idle[0] = a
            s_next = plant.step(idle)[0]
            before.append(s)
            acts.append(a)
            after.append(s_next)
            s = s_next
    return Transitions(np.array(before), np.array(acts), np.array(after), plant.dt)


def period_error(
    before: np.ndarray,
    actions: np.ndarray,
    after: np.ndarray,
    params: FishParams,
    dt: float,
    substeps: int = 1,
    current: Any = None,
) -> np.ndarray:
    """The model's one-period prediction error, predicted minus observed (..., 6): what
    :func:`fit` minimises offline over a run and ``+adapt``'s estimator
    (:mod:`fishmj.controllers.adapt`) online, one period at a time (in the water ``current``)."""
    return rk4_step(before, actions, params, dt, substeps, current) - after


def linear_guess(tr: Transitions) -> np.ndarray:
    """theta from eqs (5)-(7) at midpoint states and finite-difference derivatives."""
    mid = 0.5 * (tr.before + tr.after)
    du, dv, dr = ((tr.after - tr.before) / tr.dt)[:, 3:].T
    u, v, r = mid[:, 3:].T
    z = np.zeros_like(u)
    rows = np.concatenate(
        [
            np.column_stack([du, -v * r, z, u, z, z]),
            np.column_stack([u * r, dv, z, z, v, z]),
            np.column_stack([-u * v, u * v, dr, z, z, r]),
        ]
    )
    rhs = np.concatenate([tr.actions[:, 0], z, tr.actions[:, 1]])
    w = np.repeat(1.0 / np.array([np.std(du), np.std(dv), np.std(dr)]), len(u))
    theta, *_ = np.linalg.lstsq(rows * w[:, None], rhs * w, rcond=None)
    return theta


def fit(tr: Transitions, substeps: int = 4) -> FishParams:
    """Least-squares 3-DOF parameters for ``tr`` (linear guess, then one-step RK4 refinement)."""
    from scipy.optimize import least_squares  # late: scipy.optimize loads slowly

    scale = np.std(tr.after[:, 3:] - tr.before[:, 3:], axis=0)

    def residual(log_theta: np.ndarray) -> np.ndarray:
        params = FishParams.from_array(np.exp(log_theta))
        err = period_error(tr.before, tr.actions, tr.after, params, tr.dt, substeps)
        return (err[:, 3:] / scale).ravel()

    guess = np.abs(linear_guess(tr)) + 1e-6
    sol = least_squares(residual, np.log(guess), method="lm", xtol=1e-12, ftol=1e-12)
    return FishParams.from_array(np.exp(sol.x))


def prediction_rms(tr: Transitions, params: FishParams, substeps: int = 4) -> dict[str, float]:
    """RMS one-period prediction error of (u, v, r) by eqs (5)-(7) with ``params``: what the
    3-DOF model cannot explain of the plant (zero for the model itself)."""
    err = period_error(tr.before, tr.actions, tr.after, params, tr.dt, substeps)[:, 3:]
    return dict(zip(("u", "v", "r"), np.sqrt(np.mean(err**2, axis=0)).tolist()))


def identify(plant: Plant, seed: int = 0, segments: int = 12, steps: int = 60) -> FishParams:
    """Excite ``plant`` and fit eqs (5)-(7) to what it did."""
    return fit(collect(plant, seed, segments, steps))
