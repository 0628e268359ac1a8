"""The scripts under experiments/ run on the library as it is (tiny budgets)."""

import importlib.util
import json
import sys
from pathlib import Path

import pytest

EXPERIMENTS = Path(__file__).resolve().parents[1] / "experiments"


def _script(name: str):
    path = EXPERIMENTS / name / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"experiment_{name}", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def test_currents_tables_every_condition(tmp_path, capsys):
    argv = ["--controllers", "los,nmpc+adapt", "--seeds", "1", "--time-limit", "1", "--jobs", "1"]
    assert _script("currents").main([*argv, "--out", str(tmp_path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out.splitlines()[-1])
    rows = {(r["controller"], r["condition"]): r for r in out["table"]}
    assert set(rows) == {
        (c, k) for c in ("los", "nmpc+adapt") for k in ("still", "+x", "-x", "+y", "-y")
    }
    assert out["conditions"]["-y"] == {"current": [0.0, -0.2]} and not out["errors"]
    assert rows[("los", "still")]["score_ratio"] == 1.0
    for (_, cond), row in rows.items():  # each score against LOS's under the same current
        assert row["score_vs_los"] == row["score"] / rows[("los", cond)]["score"]
    assert any(t.startswith("score / los's") for t in out["tables"])
    assert (tmp_path / "currents.json").is_file()


@pytest.mark.parametrize(
    "argv, needles",
    [
        (["--speed", "inf"], ["--speed inf"]),
        (["--time-limit", "inf"], ["--time-limit inf"]),
        (["--controllers", "pddpg,los", "--policies", "{tmp}"], ["--policies", "pddpg"]),
    ],
)
def test_currents_refuses_bad_arguments_in_one_line(tmp_path, capsys, argv, needles):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert _script("currents").main([*argv, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and all(n in err[0] for n in needles), err
