"""A Stable-Baselines3 policy trained through the gymnasium view drives a fish in ``fishmj eval``
(``sb3:FILE.zip``) and acts there exactly as it acts in the view."""

import json

import numpy as np
import pytest

from fishmj.cli import main
from fishmj.controllers import controller_from_spec
from fishmj.errors import InputError
from fishmj.gym import FishGymEnv
from fishmj.runner import ControllerPolicy

sb3 = pytest.importorskip("stable_baselines3")


@pytest.fixture(scope="module")
def model_file(tmp_path_factory):
    """TD3 trained for 300 steps on fish/cruise through the flat gymnasium view."""
    env = FishGymEnv("fish/cruise", flat=True, time_limit=10.0)
    model = sb3.TD3(
        "MlpPolicy",
        env,
        learning_starts=100,
        seed=0,
        device="cpu",
        policy_kwargs={"net_arch": [32, 32]},
    )
    model.learn(total_timesteps=300)
    path = tmp_path_factory.mktemp("sb3") / "td3_cruise.zip"
    model.save(path)
    return path


def test_the_policy_acts_as_it_does_in_the_gymnasium_view(model_file):
    view = FishGymEnv("fish/cruise", flat=True, time_limit=10.0)
    obs, _ = view.reset(seed=3)
    model = sb3.TD3.load(model_file, device="cpu")
    policy = ControllerPolicy(view.dm_env.task, [f"sb3:{model_file}"])
    for _ in range(5):
        want, _ = model.predict(obs, deterministic=True)
        got = policy(view.dm_env.task.get_observation(view.dm_env.physics))
        assert np.allclose(got, want, atol=1e-6)
        obs, *_ = view.step(want)


def test_fishmj_eval_scores_it_beside_the_shipped_controllers(
    model_file, tmp_path, capsys, short_cells
):
    specs = f"sb3:{model_file},los,zero"
    args = ["eval", "--tasks", "fish/cruise", "--controllers", specs, "--seeds", "1"]
    args += ["--plant", "analytic"]  # a cell of each on the cheaper plant: the spec is the point
    assert main([*args, "--jobs", "1", "--out", str(tmp_path), "--json"]) == 0
    result = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert result["n_errors"] == 0 and f"sb3:{model_file}" in result["aggregate"]
    assert all(np.isfinite(row["score"]) for row in result["per_task"])


def test_a_file_that_is_not_a_model_names_itself(tmp_path):
    bad = tmp_path / "policy.zip"
    bad.write_bytes(b"not a zip")
    with pytest.raises(InputError, match="not a Stable-Baselines3 model"):
        controller_from_spec(f"sb3:{bad}", "follower")
    with pytest.raises(InputError, match="needs the model file"):
        controller_from_spec("sb3", "follower")
