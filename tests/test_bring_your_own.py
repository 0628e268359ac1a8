"""A user's own controller and policy: entry-point specs in the studies (``--jobs 2``, the cache
keyed by the source), ``fishmj.run_episode`` on every policy form, errors naming the spec."""

import json
from pathlib import Path

import numpy as np
import pytest

import fishmj
from fishmj import suite
from fishmj.cli import main
from fishmj.controllers import Controller, controller_from_spec, parse_spec
from fishmj.errors import InputError
from fishmj.studies.cells import make_cell

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "my_controller.py"
DELEGATE = """from fishmj.controllers import make_controller


def make(role, **options):
    return make_controller({name!r}, role=role, **options)
"""


def _eval_args(controllers: str, jobs: int) -> list[str]:
    """``fishmj eval`` on fish/cruise, 2 seeds, into ``out``."""
    args = ["eval", "--tasks", "fish/cruise", "--seeds", "2", "--controllers", controllers]
    return args + ["--jobs", str(jobs), "--out", "out", "--json"]


def _scores(result: dict) -> dict[str, float]:
    return {row["controller"]: row["score"] for row in result["per_task"]}


def test_entry_points_run_in_eval_with_two_workers_and_an_edit_reruns(
    tmp_path, monkeypatch, capsys, short_cells
):
    """In-process (a subprocess adds only its imports): the two spawned workers start in the
    study's folder, where they find mine.py."""
    (tmp_path / "mine.py").write_text(DELEGATE.format(name="los"))
    specs = f"mine.py:make,{EXAMPLE}:Pursuit+gain=10,los,zero"
    monkeypatch.chdir(tmp_path)
    assert main(_eval_args(specs, jobs=2)) == 0
    first = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert first["n_errors"] == 0 and "mine.py:make" in first["aggregate"]
    scores = _scores(first)
    assert scores["mine.py:make"] == scores["los"]  # the same episodes, exactly
    assert scores[f"{EXAMPLE}:Pursuit+gain=10"] > 3 * scores["zero"]  # the example swims

    (tmp_path / "mine.py").write_text(DELEGATE.format(name="zero"))
    assert main(_eval_args(specs, jobs=1)) == 0  # the same --out: the edited file is rerun
    again = _scores(json.loads(capsys.readouterr().out.strip().splitlines()[-1]))
    assert again["mine.py:make"] == scores["zero"] and again["los"] == scores["los"]


def test_a_module_entry_point_is_keyed_by_its_source(tmp_path, monkeypatch):
    (tmp_path / "user_ctl.py").write_text(DELEGATE.format(name="los"))
    monkeypatch.syspath_prepend(str(tmp_path))
    spec = parse_spec("user_ctl:make+k_heading=12")
    assert spec.is_entry_point and spec.options == {"k_heading": 12}
    controller = spec.build("leader")
    assert controller.name == "los" and controller.k_heading == 12.0
    cell = make_cell("fish/cruise", str(spec), "mujoco", {}, 0, 5.0)
    key = cell["inputs"]["source"]
    (tmp_path / "user_ctl.py").write_text(DELEGATE.format(name="zero"))
    assert make_cell("fish/cruise", str(spec), "mujoco", {}, 0, 5.0)["inputs"]["source"] != key


def test_a_source_that_cannot_be_hashed_is_never_cached(capsys):
    cell = make_cell("fish/cruise", "builtins:object", "mujoco", {}, 0, 5.0)
    assert cell["inputs"]["source"].startswith("uncached:")
    assert "cannot be read to hash, not cached" in capsys.readouterr().err


@pytest.mark.parametrize(
    "text, needle",
    [
        ("missing.py:make", "no such file"),
        (f"{EXAMPLE}:Nothing", "defines no 'Nothing'"),
        (f"{EXAMPLE}:make+speed=2", "make(role='follower', speed=2) failed: TypeError"),
        ("builtins:dict", "returned dict, expected a fishmj.controllers.Controller"),
        ("os.path:sep", "sep is not callable"),
        ("no_such_module_xyz:make", "no module 'no_such_module_xyz'"),
        (f"{EXAMPLE}:make+role=leader", "KEY a Python name other than role"),
        (f"{EXAMPLE}:make+gain=1+gain=2", "option 'gain' given twice"),
    ],
)
def test_bad_entry_points_are_one_line_errors_naming_the_spec(text, needle):
    with pytest.raises(InputError) as err:
        controller_from_spec(parse_spec(text, "--followers"), "follower")
    message = str(err.value)
    assert needle in message and "\n" not in message
    assert message.startswith(("--followers", "controller")) and text.split("+")[0] in message


def test_run_episode_takes_a_callable_a_spec_list_and_a_controller():
    env = suite.load("fish", "cruise", task_kwargs={"random": 0, "time_limit": 5.0})
    still = fishmj.run_episode(env, lambda time_step: np.array([-1.0, 0.0]))  # zero thrust
    assert np.allclose(still.actions, 0.0) and len(still.rewards) == 50
    assert env.task.metrics(still)["path_length_m"] < 0.05
    swim = fishmj.run_episode(env, controller_from_spec("los", "leader"))
    assert swim.episode_return > still.episode_return
    assert env.task.metrics(swim)["path_length_m"] > 0.5

    school = suite.load("school", "square", task_kwargs={"random": 0, "time_limit": 3.0})
    ep = fishmj.run_episode(school, ["los", "nmpc", "zero"])
    assert ep.controllers == ["los", "nmpc", "zero"]
    followers = school.task.metrics(ep)["followers"]
    assert [f["controller"] for f in followers] == ["nmpc", "zero"]
    assert np.allclose(ep.actions[:, 2], 0.0) and not np.allclose(ep.actions[:, 1], 0.0)
    with pytest.raises(InputError, match="the task controls 3 fish, got 2"):
        fishmj.run_episode(school, ["los", "los"])
    with pytest.raises(InputError, match="neither a controller spec nor"):
        fishmj.run_episode(school, ["los", "los", 3])


class Constant(Controller):
    """A controller that asks for more than the role allows: act clips it."""

    def control(self, state, target):
        return np.array([100.0, -100.0])


def test_the_controller_contract_clips_and_sees_the_task_observation():
    env = suite.load("school", "follow", task_kwargs={"random": 0, "time_limit": 1.0})
    mine = Constant(role="follower")
    ep = fishmj.run_episode(env, mine)
    follower = env.task.controlled[0]
    assert np.allclose(ep.actions[:, follower], [mine.high[0], mine.low[1]])
    seen = mine.task_observation
    assert set(seen) == {"state", "target", "error", "normalised", "reward_terms", "leader"}
    assert seen["state"].shape == (6,) and seen["leader"].shape == (6,)
