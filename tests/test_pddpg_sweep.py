"""``fishmj sweep`` end to end on a tiny grid (one real training process), and its figures."""

import json
import os

import pytest

from fishmj.cli import main


def test_sweep_tiny_grid_writes_curves(tmp_path, capsys):
    out = tmp_path / "sweep"
    argv = [
        "sweep",
        "--seeds",
        "0,1",
        "--np",
        "0,5",
        "--episodes",
        "2",
        "--stack",
        "all",
        "--smooth",
        "1",
        "--out",
        str(out),
        "--json",
        "--",
        "--hidden",
        "64,48",
        "--task-arg",
        "time_limit=3",
        "--learning-starts",
        "20",
        "--batch-size",
        "16",
        "--plant",
        "analytic",
    ]
    assert main(argv) == 0
    result = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert set(result["per_np"]) == {"0", "5"}
    assert all(v["seeds"] == 2 and v["episodes"] == 2 for v in result["per_np"].values())
    assert (out / "fig3.png").stat().st_size > 0 and (out / "fig4.png").stat().st_size > 0
    # A second call finds the finished job and only re-aggregates.
    assert main(argv) == 0
    assert json.loads(capsys.readouterr().out.strip().splitlines()[-1])["status"] == {}


def test_sweep_without_logs_exits_2(tmp_path, capsys):
    assert main(["sweep", "--plot-only", "--out", str(tmp_path)]) == 2
    assert "no training logs" in capsys.readouterr().err


@pytest.mark.skipif(
    not os.environ.get("FISHMJ_TEST_RAY"),
    reason="starts a local Ray instance (~15 s idle, ~2 min on a loaded machine); "
    "set FISHMJ_TEST_RAY=1",
)
def test_sweep_on_a_local_ray_instance(tmp_path, capsys):
    pytest.importorskip("ray")
    out = tmp_path / "ray"
    argv = [
        "sweep",
        "--seeds",
        "0",
        "--np",
        "0,5",
        "--episodes",
        "1",
        "--backend",
        "ray",
        "--jobs",
        "2",
        "--smooth",
        "1",
        "--out",
        str(out),
        "--json",
        "--",
        "--task-arg",
        "time_limit=2",
        "--learning-starts",
        "10",
        "--batch-size",
        "8",
        "--plant",
        "analytic",
    ]
    assert main(argv) == 0
    result = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert set(result["status"].values()) == {0} and len(result["status"]) == 2
