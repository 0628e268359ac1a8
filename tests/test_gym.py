"""The gymnasium view passes gymnasium's env_checker on every single-agent task."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from fishmj import gym, suite
from fishmj.errors import InputError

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
