"""The protocol study: Done onsets on hand-made sequences, and the study end to end on the logs
of a real (tiny) two-seed training run."""

import csv
import json

import numpy as np
import pytest

from fishmj.cli import main as fishmj_main
from fishmj.studies.sweep import done_onset


@pytest.mark.parametrize(
    "done, first, holds",
    [
        ([0, 0, 1, 0, 1, 1, 1, 1], 2, 4),
        ([1, 1, 1], 0, 0),
        ([0, 0, 0], None, None),
        ([0, 1, 1, 0], 1, None),  # Done is lost at the end: it never holds
    ],
)
def test_done_onset(done, first, holds):
    assert done_onset(np.array(done, dtype=float)) == {"first": first, "holds_from": holds}


def test_done_onset_tolerates_one_miss_in_a_thousand():
    done = np.ones(3000)
    done[:40] = 0
    done[2000] = 0  # one miss in the last 1000 episodes: 99.9% from episode 1000 on
    assert done_onset(done)["holds_from"] <= 1001
    assert done_onset(done, share=1.0)["holds_from"] == 2001


@pytest.fixture(scope="module")
def two_seed_log(tmp_path_factory):
    """log.csv of a real two-seed stacked training run (analytic plant, tiny budget)."""
    out = tmp_path_factory.mktemp("protocol") / "run"
    argv = [
        "train",
        "--seed",
        "0,1",
        "--plant",
        "analytic",
        "--episodes",
        "3",
        "--task-arg",
        "time_limit=2.5",
    ]
    argv += ["--learning-starts", "20", "--batch-size", "16", "--out", str(out), "--no-progress"]
    assert fishmj_main(argv) == 0
    return out / "log.csv"


def test_protocol_on_a_real_training_log(two_seed_log, tmp_path, capsys):
    with two_seed_log.open() as fh:
        rows = list(csv.DictReader(fh))
    rc = fishmj_main(
        ["protocol", str(two_seed_log), "--out", str(tmp_path), "--smooth", "2", "--json"]
    )
    assert rc == 0
    out = capsys.readouterr().out.strip().splitlines()
    result = json.loads(out[-1])
    assert result["np"] == 5 and [s["seed"] for s in result["seeds"]] == [0, 1]
    for s in result["seeds"]:
        mine = [r for r in rows if int(r["seed"]) == s["seed"]]
        done = np.array([float(r["done"]) for r in mine])
        assert s["episodes"] == len(mine) == 3
        assert {k: s[k] for k in ("first", "holds_from")} == done_onset(done)
        assert s["last_steps"] == pytest.approx(np.mean([float(r["steps"]) for r in mine]))
    assert (tmp_path / "fig3.png").stat().st_size > 0
    assert out[0].startswith("| seed |") and "the paper: first convergence ~500" in "\n".join(out)


def test_protocol_refuses_a_seed_twice_and_a_missing_log(two_seed_log, capsys):
    assert fishmj_main(["protocol", str(two_seed_log), str(two_seed_log)]) == 2
    assert "seed 0 is already in another log" in capsys.readouterr().err
    assert fishmj_main(["protocol", str(two_seed_log.parent / "nope.csv")]) == 2
    assert "no such training log" in capsys.readouterr().err


def test_protocol_refuses_a_file_that_is_not_a_training_log(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    assert fishmj_main(["protocol", str(bad)]) == 2
    assert "not a fishmj training log" in capsys.readouterr().err
