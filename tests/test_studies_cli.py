"""``fishmj robustness`` and ``fishmj eval`` on tiny grids: every cell in the JSON, PDDPG policies
found by N_p, user errors (a missing policy among them) exit 2."""

import json

import numpy as np
import pytest
import torch

from fishmj.cli import main
from fishmj.controllers.pddpg.policy import save_policy
from fishmj.studies import leaderboard


@pytest.fixture(scope="module")
def policies(tmp_path_factory):
    """Untrained N_p = 3 policies of both roles (the format of ``fishmj train``)."""
    folder = tmp_path_factory.mktemp("policies")
    gen = torch.Generator().manual_seed(0)
    for role, half, d_max in (("leader", 3.0, float("nan")), ("follower", 4.0, 6.0)):
        layers = [
            torch.randn(2, 8, generator=gen),
            torch.zeros(8),
            torch.randn(8, 2, generator=gen),
            torch.zeros(2),
        ]
        save_policy(
            folder / f"{role}_np3.npz",
            layers,
            {
                "role": role,
                "n_p": 3,
                "thrust_half_range": half,
                "moment_limit": 6.0,
                "d_max": d_max,
                "yaw_rate_threshold_deg_s": 30.0,
            },
        )
    return folder


def _json(capsys) -> dict:
    return json.loads(capsys.readouterr().out.strip().splitlines()[-1])


def test_robustness_tiny_grid_holds_every_cell(tmp_path, capsys, policies, short_cells):
    args = [
        "robustness",
        "--quick",
        "--tasks",
        "fish/cruise",
        "--axes",
        "plant,lag",
        "--controllers",
        "los,pddpg",
        "--policies",
        str(policies),
        "--seeds",
        "1",
        "--out",
        str(tmp_path),
        "--jobs",
        "1",
        "--json",
    ]
    assert main(args) == 0
    out = _json(capsys)
    # pddpg -> the N_p policies of --policies, with and without test-time prediction
    assert out["controllers"] == ["los", "pddpg+np=3+predict=off", "pddpg+np=3+predict"]
    # conditions: exact, mujoco (= lag 0), lag 0.15, lag 0.3 -> 4 plants x 3 controllers
    assert out["n_cells"] == len(out["cells"]) == 12
    assert out["n_errors"] == 0 and not out["errors"]
    assert all(0 <= c["score"] <= 1000 for c in out["cells"])
    assert [(r["n_p"], r["predict_at_test"]) for r in out["n_p"]] == [(3, False), (3, True)]
    assert len(out["findings"]) == 3
    # what the scores are made of: per controller, the mean over its MuJoCo cells (3 here)
    los = [c for c in out["cells"] if c["controller"] == "los" and c["plant"] == "mujoco"]
    part = next(c for c in out["components"] if c["controller"] == "los")
    assert part["n"] == len(los) == 3 and part["mean_distance_m"] is None  # no followers
    assert part["score"] == pytest.approx(np.mean([c["score"] for c in los]))
    assert part["steps"] == pytest.approx(np.mean([c["metrics"]["steps"] for c in los]))
    assert "## What the scores are made of" in (tmp_path / "report.md").read_text()
    for f in out["files"].values():
        assert (tmp_path / f.split("/")[-1]).stat().st_size > 1000
    assert main(args) == 0  # a rerun: the finished cells come from cells.jsonl
    again = _json(capsys)
    lines = (tmp_path / "cells.jsonl").read_text().splitlines()
    assert len(lines) == 12  # nothing was run again
    assert [c.get("score") for c in again["cells"]] == [c.get("score") for c in out["cells"]]
    # the cells' own time is kept across the resume (the report says it beside the run's own)
    assert again["cell_seconds"] == out["cell_seconds"] > 0
    assert f"{out['cell_seconds']:.0f} s of cell time" in (tmp_path / "report.md").read_text()


def test_robustness_tiny_grid_runs_the_new_knobs_and_the_headline(tmp_path, capsys, short_cells):
    """Drag, thrust and moment gain and asymmetric yaw damping each reach their cells' plant
    (every condition its own plant, each scored differently from the calibrated one), and
    the headline has each controller's mean, worst condition and drop from the twin."""
    axes = "plant,drag,thrust_gain,moment_gain,yaw_asym"
    args = ["robustness", "--quick", "--tasks", "fish/cruise", "--axes", axes]
    args += ["--controllers", "los", "--seeds", "1", "--out", str(tmp_path), "--jobs", "1"]
    assert main([*args, "--json"]) == 0
    out = _json(capsys)
    knobs = {json.dumps([c["plant"], c["plant_kwargs"]], sort_keys=True) for c in out["cells"]}
    assert out["n_cells"] == len(knobs) == 10 and out["n_errors"] == 0
    for name in ("drag_scale", "thrust_gain", "moment_gain", "yaw_damping_asym"):
        assert sum(name in k for k in knobs) == 2
    scores = {c["score"] for c in out["cells"] if c["plant"] == "mujoco"}
    assert len(scores) == 9  # the calibrated plant and 8 mismatches, all different
    head = out["sensitivity"]["los"]
    assert head["worst"] == min(
        v["mean"] for k, v in head["conditions"].items() if k != "mujoco-exact"
    )
    assert head["drop"] == pytest.approx(
        (head["exact"] - head["mean_mujoco_conditions"]) / head["exact"]
    )


@pytest.mark.parametrize(
    "controllers, folder, needle",
    [
        ("los,pddpg+np=8", "policies", "leader_np8.npz: no such policy file"),
        ("los,pddpg", "empty", "no PDDPG policy leader_npN.npz"),
    ],
)
def test_robustness_missing_policy_exits_2_naming_the_file(
    tmp_path, capsys, policies, controllers, folder, needle
):
    """Checked up front as ``fishmj eval`` does: no cells are run, none recorded as failed."""
    folder = policies if folder == "policies" else tmp_path / folder
    folder.mkdir(exist_ok=True)
    assert (
        main(
            [
                "robustness",
                "--quick",
                "--tasks",
                "fish/cruise",
                "--axes",
                "plant",
                "--controllers",
                controllers,
                "--policies",
                str(folder),
                "--out",
                str(tmp_path / "out"),
                "--jobs",
                "1",
                "--json",
            ]
        )
        == 2
    )
    captured = capsys.readouterr()
    err = captured.err.strip().splitlines()
    assert len(err) == 1 and needle in err[0] and str(folder) in err[0], err
    assert not captured.out and not (tmp_path / "out" / "cells.jsonl").exists()


def test_eval_tiny_grid_scores_and_statistics(tmp_path, capsys, policies, short_cells):
    """On the analytic plant, in this process (the spawned workers of ``--jobs 2``:
    test_bring_your_own's eval and test_battery's SIGTERM)."""
    assert (
        main(
            [
                "eval",
                "--tasks",
                "fish/cruise,school/follow",
                "--controllers",
                "los,pddpg+np=3",
                "--policies",
                str(policies),
                "--plant",
                "analytic",
                "--seeds",
                "2",
                "--reps",
                "200",
                "--out",
                str(tmp_path),
                "--jobs",
                "1",
                "--leaderboard",
                str(tmp_path / "board.md"),
                "--json",
            ]
        )
        == 0
    )
    out = _json(capsys)
    assert out["n_cells"] == len(out["cells"]) == 2 * 2 * 2 and out["n_errors"] == 0
    board = json.loads((tmp_path / "board.json").read_text())
    assert (tmp_path / "board.md").read_text() == leaderboard.markdown(board)
    assert (
        board["controllers"] == ["los", "pddpg+np=3"]
        and "## How to enter" in (tmp_path / "board.md").read_text()
    )
    follow = [r for r in out["per_task"] if r["task"] == "school/follow"]
    assert all(r["followers_score"] == pytest.approx(r["score"]) for r in follow)  # its follower
    assert set(out["aggregate"]) == {"los", "pddpg+np=3"}
    for a in out["aggregate"].values():
        assert a["iqm"]["ci_low"] <= a["iqm"]["value"] <= a["iqm"]["ci_high"]
    poi = {(p["x"], p["y"]): p["value"] for p in out["probability_of_improvement"]}
    assert poi[("los", "pddpg+np=3")] + poi[("pddpg+np=3", "los")] == pytest.approx(1.0)
    los = sorted(c["score"] for c in out["cells"] if c["controller"] == "los")
    assert out["aggregate"]["los"]["mean"]["value"] == pytest.approx(np.mean(los))
    assert (tmp_path / "performance_profile.png").stat().st_size > 1000


@pytest.mark.parametrize(
    "args, name",
    [
        (["robustness", "--controllers", "los,foo"], "--controllers 'foo'"),
        (["robustness", "--tasks", "fish/nope"], "--tasks"),
        (["robustness", "--axes", "plant,size"], "--axes"),
        (["robustness", "--seeds", "0"], "--seeds"),
        (
            ["eval", "--backend", "dask", "--tasks", "fish/cruise", "--controllers", "los"],
            "--backend",
        ),
        (["eval", "--plant", "pond"], "--plant"),
    ],
)
def test_bad_input_exits_2_naming_the_argument(tmp_path, capsys, args, name):
    assert main([*args, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and name in err[0]


def test_headline_metric_reads_json_nulls():
    from fishmj.studies.tables import headline

    school = {"followers": [{"mean_distance_m": None}, {"mean_distance_m": 0.5}]}
    assert headline(school) == ("follower_distance_m", 0.5)
    name, value = headline({"steady_distance_m": None})
    assert name == "steady_distance_m" and np.isnan(value)
