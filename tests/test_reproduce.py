"""``fishmj reproduce --quick`` on the analytic plant: stored sweep logs, shipped policies, real
episodes; every figure written, the report's table beside the paper's numbers."""

import json
from pathlib import Path

from fishmj.cli import main
from fishmj.cli.reproduce import PROTOCOL_DIR
from fishmj.reproduce.experiments import SQUARE_FOLLOWERS


def test_reproduce_quick_analytic(tmp_path, capsys):
    out = tmp_path / "repro"
    argv = ["reproduce", "--quick", "--plants", "analytic", "--time-limit", "20", "--out", str(out)]
    assert main([*argv, "--json"]) == 0
    result = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    r = result["by_plant"]["analytic"]
    assert result["n_ps"] == [0, 3, 5, 8, 10]
    assert set(result["training"]) == {"0", "3", "5", "8", "10"}
    assert 0.25 < r["circle"]["steady_distance_m"] < 0.45
    for form in ("rigid", "printed"):
        for c in SQUARE_FOLLOWERS:
            f = r[f"square_{form}"][c]["followers"][0]
            assert f["controller"] == c and f["phi_rmse_deg"] >= f["phi_mae_deg"] > 0
    report = (out / "report.md").read_text()
    assert "## Circle (Figs 7-8)" in report and "## Square school (Figs 9-11), eq (1) as" in report
    circle = [ln for ln in report.splitlines() if ln.startswith("| steady following distance")]
    assert circle and circle[0].endswith("| 0.32 |")
    figs = [line.split("(")[1].rstrip(")") for line in report.splitlines() if line.startswith("![")]
    assert {"fig3.png", "fig4.png", "fig5_fixpoint_analytic.png"} <= set(figs)
    assert all((out / f).stat().st_size > 10_000 for f in figs)
    assert json.loads((out / "metrics.json").read_text())["plants"] == ["analytic"]
    assert Path(out / "fig11_square_controls_analytic_printed.png").is_file()
    # The shipped paper-protocol logs: one row per seed, every seed holding Done, its Fig. 3.
    seeds = result["protocol"]["seeds"]
    assert len(seeds) == len(list(PROTOCOL_DIR.glob("log*.csv"))) >= 1
    assert all(s["episodes"] == 3000 and s["holds_from"] is not None for s in seeds)
    assert "## Training with the paper's protocol" in report and "protocol/fig3.png" in figs
