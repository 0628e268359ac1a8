"""The PDDPG controller's ``distance_lead``: d~ to where a moving target will be, by hand, its
defaults per policy, the ``+lead=K`` spec, and what it does on a real school cell."""

import json

import numpy as np
import pytest

from fishmj.cli import main
from fishmj.controllers import controller_from_spec, make_controller
from fishmj.controllers.pddpg.observation import LEAD_RAMP_M, lead_distance, observe
from fishmj.errors import InputError
from fishmj.studies.follower_table import run_cell

FISH = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0])  # at the origin, heading +x
VEL = np.array([0.3, 0.1])  # the target's velocity, m/s


@pytest.mark.parametrize(
    ("distance", "share"), [(0.2, 0.0), (LEAD_RAMP_M[0], 0.0), (0.4, 0.5), (0.6, 1.0)]
)
def test_d_tilde_is_taken_to_the_target_ahead_by_the_ramped_lead(distance, share):
    target = np.array([distance, 0.0])
    obs = observe(FISH, target, 2.0, VEL)
    out = lead_distance(obs, FISH, target, VEL, 2.0, periods=5, dt=0.1)
    ahead = target + VEL * 0.5 * share  # 5 periods of 0.1 s, times the ramp's share
    assert out[0] == pytest.approx(10 * np.hypot(*ahead) / 2.0)  # eq (9): k1 d / d_max
    np.testing.assert_array_equal(out[1:], obs[1:])  # phi~ (where the target is) and the rest


def test_a_still_target_sees_no_lead():
    target = np.array([1.0, 0.5])
    obs = observe(FISH, target, 2.0, np.zeros(2))
    np.testing.assert_array_equal(lead_distance(obs, FISH, target, np.zeros(2), 2.0, 5), obs)


def test_lead_rows_are_ramped_one_by_one():
    states = np.stack([FISH, FISH])
    targets = np.array([[0.2, 0.0], [0.6, 0.0]])
    vel = np.stack([VEL, VEL])
    obs = observe(states, targets, 2.0, vel)
    out = lead_distance(obs, states, targets, vel, 2.0, 5)
    for i in range(2):
        row = lead_distance(obs[i], states[i], targets[i], vel[i], 2.0, 5)
        np.testing.assert_allclose(out[i], row)


def test_defaults_follow_the_policy_and_the_spec_sets_it():
    assert make_controller("pddpg", role="follower").distance_lead == 5  # moving targets: N_p
    assert make_controller("pddpg", role="leader").distance_lead == 0  # eq (9)'s paper pair
    assert controller_from_spec("pddpg+lead=0").distance_lead == 0
    assert controller_from_spec("pddpg+lead=2.5", "leader").distance_lead == 2.5
    for bad in ("pddpg+lead=-1", "pddpg+lead=far"):
        with pytest.raises(InputError, match=r"\+lead expects a finite number >= 0"):
            controller_from_spec(bad)


def test_the_lead_closes_the_gap_on_a_school_cell():
    """The shipped follower on the analytic square, seed 0: the default (lead N_p) keeps nearer
    its eq (1) point than the same policy without it, both followers of the layout."""
    cell = {
        f: run_cell("square", "analytic", "rigid", f, "pddpg", [0], 21.0)
        for f in ("pddpg", "pddpg+lead=0")
    }
    assert cell["pddpg"]["mean_distance_m"] < cell["pddpg+lead=0"]["mean_distance_m"] - 0.02
    assert cell["pddpg"]["phi_rmse_deg_per_run"] != cell["pddpg+lead=0"]["phi_rmse_deg_per_run"]


def test_fishmj_run_takes_the_spec_and_names_a_bad_one(capsys):
    args = ["run", "school/follow", "--plant", "analytic", "--json"]
    args += ["--task-arg", "time_limit=20", "--controller"]  # 20 s: the metric window's end
    assert main([*args, "pddpg+lead=0"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["followers"][0]["controller"] == "pddpg+lead=0"
    assert 0 < out["followers"][0]["mean_distance_m"] < 1
    assert main([*args, "pddpg+lead=far"]) == 2
    assert "'pddpg+lead=far': +lead expects a finite number >= 0" in capsys.readouterr().err
