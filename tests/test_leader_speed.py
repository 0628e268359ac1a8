"""The leader-speed study (steps to a fix-point per leader) on real episodes and its CLI."""

import json
import math

import numpy as np
import pytest

from fishmj import suite
from fishmj.controllers import make_controller
from fishmj.plants import make_plant
from fishmj.runner import ControllerPolicy, run_episode
from fishmj.studies.leader_speed import CEILING
from fishmj.studies.leader_speed import main as leader_main
from fishmj.studies.min_time import arrival_time, reaches, search_fewest_steps


def test_leader_speed_counts_steps_to_the_fix_point(capsys):
    assert leader_main(["--leaders", "los", "--seeds", "1", "--plant", "analytic", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert [r["task"] for r in rows] == ["fish/cruise_paper", "fish/cruise"]
    for r in rows:
        assert r["successes"] == 1 and 20 < r["mean_steps"] < 300 and 0 < r["mean_thrust_n"] <= 6
    assert leader_main(["--leaders", "pddpg:/no/such.npz", "--seeds", "1"]) == 2


def test_first_seed_runs_the_later_episodes_of_the_same_draw():
    from fishmj.studies.leader_speed import leader_speed

    both = leader_speed(["los"], seeds=2, plant="analytic")
    later = leader_speed(["los"], seeds=1, plant="analytic", first_seed=1)
    assert [r["steps"] for r in later] == [r["steps"][1:] for r in both]


def test_fastest_is_the_quickest_leader_that_reaches_every_target():
    from fishmj.studies.leader_speed import fastest

    def row(leader, steps, successes):
        return {
            "leader": leader,
            "steps": steps,
            "successes": successes,
            "mean_steps": float(np.mean(steps)),
        }

    rows = [row("quick", [50, 60], 1), row("steady", [80, 90], 2), row("slow", [90, 99], 2)]
    rows += [row("quick", [40, 40], 2), row("steady", [70, 70], 2), row("slow", [75, 75], 2)]
    assert fastest(rows) == "steady"  # quick missed one target; slow is slower summed
    assert fastest([row("quick", [50], 0)]) is None


def test_ceiling_is_a_min_time_ocp_no_slower_than_the_fastest_leader(capsys):
    args = ["--leaders", "los", "--seeds", "1", "--plant", "analytic", "--ceiling", "--json"]
    assert leader_main(args) == 0
    rows = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    by = {(r["task"], r["leader"]): r for r in rows}
    for task in ("fish/cruise_paper", "fish/cruise"):
        los, ocp = by[(task, "los")], by[(task, CEILING)]
        assert ocp["successes"] == 1 and 0 < ocp["mean_steps"] <= los["mean_steps"]


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
def test_cem_search_finds_a_run_the_plant_allows_no_later_than_its_warm_start(plant):
    env = suite.load("fish", "cruise", task_kwargs={"plant": plant, "random": 3})
    ep = run_episode(env, ControllerPolicy(env.task, ["los"], seed=3))
    start, target, limit = ep.states[0, 0], ep.targets[0, 0], len(ep.rewards) + 10
    los, sim = make_controller("los", role="leader"), make_plant(plant)
    warm = arrival_time(sim, start, ep.actions[:20, 0], target, 0.3, los, limit)
    assert len(ep.rewards) - 1 < warm <= len(ep.rewards)  # the episode again: the plant replays
    steps, prefix = search_fewest_steps(
        sim, start, ep.actions[:20, 0], target, 0.3, los, limit, iterations=2, samples=6
    )
    assert steps <= len(ep.rewards) and prefix.shape == (20, 2)
    assert np.all(prefix >= los.low) and np.all(prefix <= los.high)
    assert math.ceil(arrival_time(sim, start, prefix, target, 0.3, los, limit)) == steps
    assert arrival_time(sim, start, prefix, target, 0.3, los, steps - 1) > steps - 1  # not sooner


def test_min_time_ocp_refuses_what_the_bounds_cannot_reach():
    # From rest, 10 periods (1 s) cannot cover 4 m at a top speed of ~0.3 m/s.
    states = np.linspace([1.0, 1.0, 0, 0, 0, 0], [5.0, 1.0, 0, 0.3, 0, 0], 11)
    actions = np.tile([6.0, 0.0], (10, 1))
    assert not reaches(10, states, actions, np.array([5.0, 1.0]), 0.3)
    assert reaches(10, states, actions, np.array([1.2, 1.0]), 0.3)
