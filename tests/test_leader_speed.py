"""The leader-speed study (steps to a fix-point per leader) on real episodes and its CLI."""

import json

from fishmj.studies.leader_speed import main as leader_main


def test_leader_speed_counts_steps_to_the_fix_point(capsys):
    assert leader_main(["--leaders", "los", "--seeds", "1", "--plant", "analytic", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert [r["task"] for r in rows] == ["fish/cruise_paper", "fish/cruise"]
    for r in rows:
        assert r["successes"] == 1 and 20 < r["mean_steps"] < 300 and 0 < r["mean_thrust_n"] <= 6
    assert leader_main(["--leaders", "pddpg:/no/such.npz", "--seeds", "1"]) == 2
