"""The follower comparison study (issue 11) on one real cell: numbers, the win rule, the CLI
(``fishmj follower-table``)."""

import functools
import json

import numpy as np
import pytest

from fishmj.cli import main as fishmj_main
from fishmj.studies.follower_table import follower_table


def main(argv: list[str]) -> int:
    return fishmj_main(["follower-table", *argv])


@functools.cache
def _square_cell(plant: str, leader: str, seed: int = 0, contacts: bool = True) -> dict:
    """``run_cell`` of a LOS follower on the square (eq (1) printed, 21 s, one seed), once per
    process: three tests read the shipped leader's analytic cell of seed 0."""
    from fishmj.studies.follower_table import run_cell

    knobs = None if contacts else {"fish_contacts": False}
    return run_cell("square", plant, "printed", "los", leader, [seed], 21.0, knobs)


def test_one_cell_two_followers():
    out = follower_table(
        ["los", "pddpg"],
        seeds=1,
        layouts=["square"],
        plants=["analytic"],
        forms=["printed"],
        time_limit=21.0,
        progress=False,
    )
    assert [c["follower"] for c in out["cells"]] == ["los", "pddpg"]
    for c in out["cells"]:
        assert 0 < c["phi_mae_deg"] <= c["phi_rmse_deg"] < 180 and 0 < c["mean_distance_m"] < 3
        assert len(c["phi_rmse_deg_per_run"]) == 2  # the layout's two followers
    los, pddpg = out["cells"]
    lowest, close = los["phi_rmse_deg"] < pddpg["phi_rmse_deg"], los["mean_distance_m"] <= 0.6
    cell = {"layout": "square", "plant": "analytic", "eq1_form": "printed"}
    assert out["wins"] == [cell | {"win": lowest and close, "lowest_rmse": lowest, "close": close}]
    assert out["cells_won"] == int(lowest and close) and out["cells_total"] == 1
    assert (out["cells_lowest_rmse"], out["cells_close"]) == (int(lowest), int(close))
    gap = out["rmse_gap_deg"]["pddpg"]  # one cell: the difference, no interval
    assert gap["mean"] == pytest.approx(los["phi_rmse_deg"] - pddpg["phi_rmse_deg"])
    assert np.isnan(gap["ci_low"]) and set(out["cells_close_by_follower"]) == {"los", "pddpg"}
    nearest = min(los["mean_distance_m"], pddpg["mean_distance_m"])
    assert out["cells_any_close"] == int(nearest <= 0.6)


def test_comparison_pairs_the_first_follower_with_each_other_by_cell():
    """The RMSE gap is the mean over cells of first less other, with a t-interval; a cell
    counts as reachable when any follower keeps within the distance; the cells where the
    followers' score and the RMSE pick different followers are listed."""
    from fishmj.studies.follower_table import comparison

    def cell(layout: str, f: str, rmse: float, d: float, score: float) -> dict:
        return {
            "layout": layout,
            "plant": "analytic",
            "eq1_form": "rigid",
            "follower": f,
            "phi_rmse_deg": rmse,
            "mean_distance_m": d,
            "followers_score": score,
        }

    groups = [
        [cell("x", "a", 10.0, 0.7, 800), cell("x", "b", 12.0, 0.5, 700)],
        [cell("y", "a", 20.0, 0.7, 600), cell("y", "b", 24.0, 0.8, 650)],
        [cell("z", "a", 30.0, 0.4, 900), cell("z", "b", 30.0, 0.9, 500)],
    ]
    out = comparison(groups, 0.6)
    gap = out["rmse_gap_deg"]["b"]
    assert gap["mean"] == pytest.approx(-2.0) and gap["ci_low"] < -2.0 < gap["ci_high"]
    assert out["cells_close_by_follower"] == {"a": 1, "b": 1} and out["cells_any_close"] == 2
    assert out["cells_highest_score"] == 2
    assert [(d["layout"], d["best_by_score"]) for d in out["score_rmse_disagree"]] == [("y", "b")]


def test_command_prints_a_table_and_json(capsys):
    assert (
        main(
            [
                "--followers",
                "los",
                "--seeds",
                "1",
                "--layouts",
                "triangle",
                "--plants",
                "analytic",
                "--forms",
                "rigid",
                "--time-limit",
                "21",
                "--json",
            ]
        )
        == 0
    )
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].startswith("| layout | plant | eq (1) | los |")
    assert json.loads(lines[-1])["cells"][0]["layout"] == "triangle"


def test_leader_may_be_a_policy_file_and_is_the_one_that_swims():
    """``--leader pddpg:PATH`` drives the leader with that file: the shipped leader's file gives
    the figures of ``pddpg``, the paper-faithful follower's file (another actor) others."""
    from fishmj.controllers.pddpg import default_policy

    def cell(leader: str) -> dict:
        return _square_cell("analytic", leader)

    shipped = cell("pddpg")
    assert cell(f"pddpg:{default_policy('leader')}") == shipped
    other = str(default_policy("follower")).replace("follower_np5", "follower_np5_paper")
    assert cell(f"pddpg:{other}")["phi_rmse_deg"] != shipped["phi_rmse_deg"]


def test_plant_arg_reaches_the_mujoco_cells_only(capsys):
    """``fish_contacts=off`` changes a MuJoCo cell whose LOS follower bumps the leader at the
    first turn, leaves analytic cells alone, and a knob the plants lack is an error."""

    def cell(plant: str, contacts: bool) -> dict:
        return _square_cell(plant, "pddpg", contacts=contacts)

    ghosts, bumped = (
        cell("mujoco", False)["mean_distance_m"],
        cell("mujoco", True)["mean_distance_m"],
    )
    assert np.isfinite(ghosts) and np.isfinite(bumped) and ghosts != bumped
    assert cell("analytic", False) == cell("analytic", True)
    assert main(["--plant-arg", "contacts=off", "--seeds", "1"]) == 2
    assert "fish_contacts" in capsys.readouterr().err


def test_n_followers_keeps_the_layouts_first_followers():
    """``n_followers=1``: only the square's first follower (the paper's, phi_f 135 deg) swims
    and is scored; the same follower's figures as in the two-follower school on the analytic
    plant only if the jitter draws match, so only the count is checked."""
    from fishmj.studies.follower_table import run_cell

    one = run_cell("square", "analytic", "printed", "los", "pddpg", [0, 1], 21.0, None, 1)
    assert len(one["phi_rmse_deg_per_run"]) == 2  # two seeds x one follower
    assert np.isfinite(one["phi_rmse_deg"])


def test_first_seed_picks_the_episodes_seeds(capsys):
    """``first_seed`` shifts the cell's seeds: seeds 1-2 of a cell are seed 1 then seed 2."""
    from fishmj.studies.follower_table import run_cell

    kw = dict(layouts=["square"], plants=["analytic"], forms=["printed"], progress=False)
    shifted = follower_table(["los"], seeds=1, first_seed=1, time_limit=21.0, **kw)
    assert shifted["first_seed"] == 1
    one = run_cell("square", "analytic", "printed", "los", "pddpg", [1], 21.0)
    assert shifted["cells"][0]["phi_rmse_deg_per_run"] == one["phi_rmse_deg_per_run"]
    zero = _square_cell("analytic", "pddpg")
    assert zero["phi_rmse_deg_per_run"] != one["phi_rmse_deg_per_run"]  # the jitter differs
    assert main(["--first-seed", "-1"]) == 2
    assert "--first-seed" in capsys.readouterr().err
    assert main(["--n-followers", "0"]) == 2
    assert "--n-followers" in capsys.readouterr().err


def test_contact_figures_read_the_metric_window_only():
    """Closest centre distance per follower and the leader's top and slowest surge speed, all
    over t in [10, 20] s: a close pass or a fast or stopped leader outside the window does not
    count."""
    from fishmj.studies.follower_table import contact_figures
    from fishmj.suite.episode import Episode

    t = np.arange(0.0, 25.01, 0.1)
    states = np.zeros((len(t), 3, 6))
    states[:, 0, 3] = 0.3
    states[:, 1, 0], states[:, 2, 1] = 0.8, -0.6
    states[t < 5, 1, 0], states[t < 5, 0, 3] = 0.1, 0.9  # outside the window
    states[np.isclose(t, 15.0), 2, 1] = -0.25
    states[np.isclose(t, 12.0), 0, 3] = 0.42
    states[np.isclose(t, 18.0), 0, 3] = 0.05
    states[np.isclose(t, 21.0), 0, 3] = -0.2  # after the window
    ep = Episode(
        t,
        states,
        np.zeros((len(t), 3, 2)),
        np.zeros((len(t) - 1, 3, 2)),
        np.zeros(len(t) - 1),
        True,
    )
    closest, top, slowest = contact_figures(ep)
    assert np.allclose(closest, [0.8, 0.25]) and top == pytest.approx(0.42)
    assert slowest == pytest.approx(0.05)
    short = Episode(t[:50], states[:50], ep.targets[:50], ep.actions[:49], ep.rewards[:49], True)
    near, top, slowest = contact_figures(short)
    assert np.all(np.isnan(near)) and np.isnan(top) and np.isnan(slowest)


def test_random_layout_is_one_row_per_seed_on_that_seeds_school():
    """``--layouts random``: seed S is row ``random:S``, one episode on school/random's school
    of S (its follower count: one RMSE per follower)."""
    from fishmj import suite
    from fishmj.studies.follower_table import layout_rows, run_cell

    assert layout_rows(["square", "random"], [7, 8]) == [
        ("square", [7, 8]),
        ("random:7", [7]),
        ("random:8", [8]),
    ]
    cell = run_cell("random:7", "analytic", "rigid", "los", "los", [7], 21.0)
    n = suite.load("school", "random", task_kwargs={"random": 7}).task.n_followers
    assert cell["layout"] == "random:7" and len(cell["phi_rmse_deg_per_run"]) == n
