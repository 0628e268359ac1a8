"""A user's perturbations: ``randomize=`` on every task (hooks and model edits, restored each
episode, seeded), the analytic plant's warning, and ``fishmj robustness --conditions FILE``."""

import json
import textwrap
import warnings

import numpy as np
import pytest

from fishmj import run_episode, suite
from fishmj.cli import main
from fishmj.errors import InputError
from fishmj.studies.cells import make_cell
from fishmj.studies.conditions import read_conditions
from fishmj.suite.randomize import Randomization


def heavier(physics, rng):
    physics.named.model.body_mass["fish0"] *= rng.uniform(2.0, 3.0)


def _cruise(**kwargs):
    return suite.load("fish", "cruise", task_kwargs={"random": 0, "time_limit": 4.0} | kwargs)


def test_a_hook_acts_on_the_mujoco_fish_each_episode_from_the_built_model():
    nominal = _cruise()
    built = float(nominal.physics.named.model.body_mass["fish0"])
    plain = run_episode(nominal, "los").episode_return
    env = _cruise(randomize=heavier)
    masses, returns = [], []
    for _ in range(3):
        returns.append(run_episode(env, "los").episode_return)
        masses.append(float(env.physics.named.model.body_mass["fish0"]))
    assert all(2 * built <= m <= 3 * built for m in masses)  # drawn afresh, never compounded
    assert len(set(masses)) == 3 and all(r != plain for r in returns)
    again = _cruise(randomize=heavier)
    run_episode(again, "los")
    assert float(again.physics.named.model.body_mass["fish0"]) == masses[0]  # seeded


def test_model_edits_set_and_scale_named_rows():
    env = _cruise(randomize=Randomization({"body_mass[fish0]": 12.0, "opt.wind": [0.1, 0, 0]}))
    env.reset()
    assert env.physics.named.model.body_mass["fish0"] == 12.0
    assert np.allclose(env.physics.model.opt.wind, [0.1, 0.0, 0.0])
    with pytest.raises(InputError, match="body_mass must stay > 0"):
        _cruise(randomize=Randomization({"body_mass": {"scale": -1.0}})).reset()
    with pytest.raises(InputError, match="FIELD one of body_mass"):
        Randomization({"geom_rgba": 1.0})


def test_an_unfelt_edit_on_the_analytic_plant_warns_once_naming_the_plant():
    env = _cruise(plant="analytic")
    env.physics.named.model.body_mass["fish0"] *= 3.0
    with pytest.warns(UserWarning, match="plant 'analytic': physics.model edits of body_mass"):
        env.reset()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env.reset()  # once


def test_robustness_runs_a_users_conditions_file(tmp_path, monkeypatch, capsys):
    (tmp_path / "dr.py").write_text(
        "def viscous(physics, rng):\n    physics.model.opt.viscosity = 0.01\n"
    )
    (tmp_path / "mine.toml").write_text(
        textwrap.dedent(
            """
            [[condition]]
            name = "heavy fish in a current"
            knobs = { mass_scale = 1.3, current = [0.1, 0.0] }

            [[condition]]
            name = "stiff and viscous"
            model = { dof_damping = { scale = 1.5 } }
            randomize = "dr.py:viscous"
            """
        )
    )
    monkeypatch.chdir(tmp_path)
    args = ["robustness", "--quick", "--tasks", "fish/cruise", "--controllers", "los"]
    args += ["--seeds", "1", "--jobs", "1", "--conditions", "mine.toml", "--out", "out", "--json"]
    assert main(args) == 0
    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert report["n_errors"] == 0 and report["axes"] == ["plant", "conditions"]
    labels = [c["label"] for c in report["conditions"]]
    assert labels == ["mujoco-exact", "mujoco", "heavy fish in a current", "stiff and viscous"]
    scores = {r["condition"]: r["score"] for r in report["table"]}
    assert len(set(scores.values())) == 4  # every condition changes the episode
    markdown = (tmp_path / "out" / "report.md").read_text()
    assert "## Your conditions" in markdown and "randomize dr.py:viscous" in markdown


def test_a_changed_hook_source_changes_the_cell(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "dr.py").write_text("def hook(physics, rng):\n    pass\n")
    changes = {"edits": {}, "hook": "dr.py:hook"}
    first = make_cell("fish/cruise", "los", "mujoco", {}, 0, 5.0, randomize=changes)
    (tmp_path / "dr.py").write_text("def hook(physics, rng):\n    physics.model.opt.wind[0] = 1\n")
    second = make_cell("fish/cruise", "los", "mujoco", {}, 0, 5.0, randomize=changes)
    assert first["inputs"]["randomize_source"] != second["inputs"]["randomize_source"]


@pytest.mark.parametrize(
    "text, needle",
    [
        ('[[condition]]\nname = "a"\nknobs = { mass_scal = 2 }', "knobs 'mass_scal': unknown key"),
        ('[[condition]]\nname = "a"\nmodel = { body_mas = 2 }', "'body_mas': expected FIELD"),
        ('[[condition]]\nname = "a"\n[[condition]]\nname = "a"', "name 'a' given twice"),
        ('[[condition]]\nname = "a"\nplant = "analytic"', "plant 'analytic': expected one of"),
        ('[[condition]]\nname = "a"\nrandomize = "nope.py:f"', "no such file"),
        ("[[condition]]\nknobs = {}", "needs a name"),
        ("x = 1", "expected one or more [[condition]]"),
        ("[[condition", "not valid TOML"),
    ],
)
def test_a_bad_conditions_file_is_one_line_naming_it(tmp_path, text, needle):
    path = tmp_path / "c.toml"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        read_conditions(path)
    assert needle in str(err.value) and str(path) in str(err.value)
