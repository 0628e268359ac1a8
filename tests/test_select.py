"""``python -m fishmj.studies.select``: follower policies scored on held-out random missions."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fishmj.controllers.pddpg import default_policy
from fishmj.studies.select import choose, main, score, validation_episodes
from fishmj.suite.layouts import load_layout


def test_choice_wins_the_most_missions_then_points_best():
    baselines = [
        {"phi_rmse_deg": [10.0, 10.0, 10.0, 10.0]},
        {"phi_rmse_deg": [8.0, 20.0, 9.0, 30.0]},
    ]
    runs = {
        "far": {"phi_rmse_deg": [1.0, 1.0, 1.0, 1.0], "mean_distance_m": [0.9, 0.9, 0.9, 0.9]},
        "two": {"phi_rmse_deg": [7.0, 9.0, 50.0, 50.0], "mean_distance_m": [0.5] * 4},
        "two_better": {"phi_rmse_deg": [7.0, 9.0, 20.0, 20.0], "mean_distance_m": [0.5] * 4},
    }
    scores = [score(name, r, baselines, 0.6) for name, r in runs.items()]
    assert [s["won"] for s in scores] == [0, 2, 2]
    assert scores[1]["analytic_phi_rmse_deg"] == 8.0 and scores[1]["mujoco_phi_rmse_deg"] == 50.0
    assert choose(scores)["policy"] == "two_better"
    assert score("far", runs["far"], baselines, 1.0)["won"] == 4


def test_validation_missions_are_not_the_test_layouts_and_repeat_per_plant():
    analytic = validation_episodes("analytic", 3, 1000)
    mujoco = validation_episodes("mujoco", 3, 1000)
    square = load_layout("square").waypoints
    for a, m in zip(analytic, mujoco):
        assert np.array_equal(a["layout"].waypoints, m["layout"].waypoints)
        assert a["eq1_form"] == m["eq1_form"] and (a["plant"], m["plant"]) == ("analytic", "mujoco")
        assert a["layout"].waypoints.shape != square.shape or not np.allclose(
            a["layout"].waypoints, square
        )
    assert not np.array_equal(analytic[0]["layout"].waypoints, analytic[1]["layout"].waypoints)


def test_paper_formation_keeps_the_paths_and_sets_the_layouts_offsets():
    drawn = validation_episodes("analytic", 4, 1000)
    paper = validation_episodes("analytic", 4, 1000, formation="paper")
    for d, p in zip(drawn, paper):
        assert np.array_equal(d["layout"].waypoints, p["layout"].waypoints)
        assert p["layout"].d_f.tolist() == [0.5]
        assert np.isclose(abs(np.degrees(p["layout"].phi_f[0])), 135.0)
    assert {
        np.sign(p["layout"].phi_f[0]) for p in validation_episodes("analytic", 12, 1000, "paper")
    } == {-1.0, 1.0}


def test_select_command_scores_real_episodes(capsys):
    shipped = str(default_policy("follower"))
    paper = shipped.replace("follower_np5", "follower_np5_paper")
    assert main([shipped, paper, "--missions", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["chosen"] in (shipped, paper)
    assert [b["policy"] for b in out["baselines"]] == ["nmpc", "los"]
    for s in out["scores"]:
        assert s["missions"] == 2 and 0 <= s["won"] <= 2
        for key in ("phi_rmse_deg", "analytic_mean_distance_m", "mujoco_mean_distance_m"):
            assert np.isfinite(s[key]) and s[key] > 0
    assert out["scores"][0]["phi_rmse_deg"] != out["scores"][1]["phi_rmse_deg"]


@pytest.mark.parametrize(
    "argv, word",
    [
        (["nope.npz"], "no such policy"),
        (["--missions", "0", "x.npz"], "--missions"),
        (["--max-distance", "nan", "x.npz"], "--max-distance"),
        (["--formation", "vee", "x.npz"], "--formation"),
    ],
)
def test_select_bad_input_exits_2(argv, word, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's own refusal of a choice it does not list
        code = exc.code
    assert code == 2
    assert word in capsys.readouterr().err
