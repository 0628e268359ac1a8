"""The leader-speed study (steps to a fix-point per leader) on real episodes and its CLI."""

import json

import numpy as np

from fishmj.studies.leader_speed import CEILING
from fishmj.studies.leader_speed import main as leader_main
from fishmj.studies.min_time import reaches


def test_leader_speed_counts_steps_to_the_fix_point(capsys):
    assert leader_main(["--leaders", "los", "--seeds", "1", "--plant", "analytic", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert [r["task"] for r in rows] == ["fish/cruise_paper", "fish/cruise"]
    for r in rows:
        assert r["successes"] == 1 and 20 < r["mean_steps"] < 300 and 0 < r["mean_thrust_n"] <= 6
    assert leader_main(["--leaders", "pddpg:/no/such.npz", "--seeds", "1"]) == 2


def test_ceiling_is_a_min_time_ocp_no_slower_than_the_fastest_leader(capsys):
    args = ["--leaders", "los", "--seeds", "1", "--plant", "analytic", "--ceiling", "--json"]
    assert leader_main(args) == 0
    rows = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    by = {(r["task"], r["leader"]): r for r in rows}
    for task in ("fish/cruise_paper", "fish/cruise"):
        los, ocp = by[(task, "los")], by[(task, CEILING)]
        assert ocp["successes"] == 1 and 0 < ocp["mean_steps"] <= los["mean_steps"]
    assert leader_main(["--leaders", "los", "--seeds", "1", "--ceiling"]) == 2  # mujoco: refused
    assert "analytic model" in capsys.readouterr().err


def test_min_time_ocp_refuses_what_the_bounds_cannot_reach():
    # From rest, 10 periods (1 s) cannot cover 4 m at a top speed of ~0.3 m/s.
    states = np.linspace([1.0, 1.0, 0, 0, 0, 0], [5.0, 1.0, 0, 0.3, 0, 0], 11)
    actions = np.tile([6.0, 0.0], (10, 1))
    assert not reaches(10, states, actions, np.array([5.0, 1.0]), 0.3)
    assert reaches(10, states, actions, np.array([1.2, 1.0]), 0.3)
