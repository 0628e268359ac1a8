"""The follower comparison study (issue 11) on one real cell: numbers, the win rule, the CLI."""

import json

from fishmj.studies.follower_table import follower_table, main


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
    expected = los["phi_rmse_deg"] < pddpg["phi_rmse_deg"] and los["mean_distance_m"] <= 0.6
    assert out["wins"] == [
        {"layout": "square", "plant": "analytic", "eq1_form": "printed", "win": expected}
    ]
    assert out["cells_won"] == int(expected) and out["cells_total"] == 1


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
    from fishmj.studies.follower_table import run_cell

    def cell(leader: str) -> dict:
        return run_cell("square", "analytic", "printed", "los", leader, [0], 21.0)

    shipped = cell("pddpg")
    assert cell(f"pddpg:{default_policy('leader')}") == shipped
    other = str(default_policy("follower")).replace("follower_np5", "follower_np5_paper")
    assert cell(f"pddpg:{other}")["phi_rmse_deg"] != shipped["phi_rmse_deg"]
