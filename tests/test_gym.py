"""The gymnasium view passes gymnasium's env_checker on every single-agent task and follows
Stable-Baselines3's conventions."""

import json
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from fishmj import gym, suite
from fishmj.errors import InputError
from fishmj.state import PHI
from fishmj.suite.layouts import TASKS_DIR

SINGLE = [
    f"{d}/{t}"
    for d, t in suite.ALL_TASKS
    if suite.load(d, t, task_kwargs={"random": 0}).task.n_controlled == 1
]


@pytest.mark.parametrize("task", SINGLE)
def test_env_checker(task):
    gym.register_all()
    env = gymnasium.make(gym.env_id(task), render_mode="rgb_array").unwrapped
    check_env(env)
    obs, _ = env.reset(seed=4)
    again, _ = env.reset(seed=4)
    np.testing.assert_array_equal(obs["state"], again["state"])
    assert env.render().shape == (480, 640, 3)


def test_multi_agent_task_is_refused():
    with pytest.raises(InputError, match="single-agent"):
        gym.make("school/square")


def test_sb3_conventions_float32_flat_success_and_mujoco_default():
    env = gym.make("fish/cruise", flat=True, random=1)
    assert env.dm_env.physics.plant_name == "mujoco"
    assert env.observation_space.dtype == np.float32 and env.action_space.dtype == np.float32
    assert env.observation_space.shape == (15,)
    obs, info = env.reset(seed=1)
    assert obs.dtype == np.float32 and env.observation_space.contains(obs)
    assert info == {"is_success": False}
    _, _, _, _, info = env.step(env.action_space.sample())
    assert info["is_success"] is False


def test_spaces_are_bounded_so_nothing_warns():
    gym.register_all()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gymnasium.make(gym.env_id("fish/circle"), plant="analytic")
        check_env(env.unwrapped)
        env.reset(seed=0)
        env.step(env.action_space.sample())
    assert [str(w.message) for w in caught] == []


def test_heading_is_wrapped_into_its_space():
    env = gym.make("fish/cruise", plant="analytic", start=(4.0, 4.0, 7.0), target=(6.0, 6.0))
    obs, _ = env.reset(seed=0)
    assert obs["state"][PHI] == pytest.approx(7.0 - 2 * np.pi, abs=1e-5)


def test_school_follow_shows_the_agent_its_leader():
    """The follower's gymnasium view has the leader's sensed state under ``leader`` (flat: 6
    more floats), its heading wrapped like the fish's own."""
    layout = json.loads((TASKS_DIR / "square.json").read_text())
    layout["leader_start"] = [2.0, 2.0, 7.0]
    env = gym.make("school/follow", plant="analytic", layout=layout)
    obs, _ = env.reset(seed=1)
    assert obs["leader"][PHI] == pytest.approx(7.0 - 2 * np.pi, abs=0.1)  # start jitter 5 deg
    obs, *_ = env.step(np.zeros(2, np.float32))
    leader = env.dm_env.physics.observed_states()[0]
    leader[PHI] -= 2 * np.pi
    np.testing.assert_allclose(obs["leader"], leader, rtol=1e-5, atol=1e-5)
    flat = gym.make("school/follow", plant="analytic", flat=True)
    assert flat.observation_space.shape == (21,)
