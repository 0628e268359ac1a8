"""Actuator energy and cost of transport: the formulas, and their keys in ``fishmj run``."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fishmj.cli import main
from fishmj.energy import actuator_power, cost_of_transport, distance_swum, episode_energy
from fishmj.errors import InputError


def test_power_energy_and_cost_of_transport_of_a_steady_swimmer():
    t = np.arange(101) * 0.1  # 10 s
    states = np.zeros((101, 2, 6))
    states[:, 0, 0] = 0.5 * t  # fish 0: 0.5 m/s straight ahead on 2 N
    states[:, 0, 3] = 0.5
    states[:, 1, 5] = -0.5  # fish 1: turning on the spot, moment +1 N m against r < 0
    actions = np.tile([[2.0, 0.0], [0.0, 1.0]], (100, 1, 1))
    np.testing.assert_allclose(actuator_power(states, actions), np.tile([1.0, 0.5], (100, 1)))
    energy = episode_energy(t, states, actions, extra_j=[0.5, 0.0])
    np.testing.assert_allclose(energy, [10.5, 5.0])
    cot = cost_of_transport(energy, distance_swum(states))
    assert cot[0] == pytest.approx(10.5 / 5.0) and math.isnan(cot[1])


def test_mismatched_actions_are_input_errors():
    with pytest.raises(InputError, match="actions"):
        actuator_power(np.zeros((10, 2, 6)), np.zeros((10, 2, 2)))


def _run_json(capsys, argv: list[str]) -> dict:
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out.strip().splitlines()[-1])


def _positive_energy(entry: dict) -> None:
    for key in ("energy_j", "cost_of_transport_j_per_m"):
        assert math.isfinite(entry[key]) and entry[key] > 0, (key, entry)


def test_school_metrics_hold_every_fishs_energy(capsys):
    out = _run_json(
        capsys,
        [
            "run",
            "school/square",
            "--leader",
            "los",
            "--followers",
            "los,nmpc",
            "--plant",
            "mujoco",
            "--task-arg",
            "time_limit=20",  # the followers' metric window's end (the task's own: 60 s)
            "--json",
        ],
    )
    for entry in [out["leader"], *out["followers"]]:
        _positive_energy(entry)


def test_single_fish_metrics_hold_its_energy(capsys):
    _positive_energy(
        _run_json(
            capsys,
            ["run", "fish/cruise_paper", "--controller", "los", "--plant", "analytic", "--json"],
        )
    )
