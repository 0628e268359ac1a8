"""Returns rank policies as their missions do (absorbing success), on every plant, and the
runner, the gymnasium view and the eval score agree on them."""

import functools

import numpy as np
import pytest

from fishmj import gym, suite
from fishmj.controllers.los import LOSController
from fishmj.geometry import target_error
from fishmj.runner import ControllerPolicy, run_episode
from fishmj.studies.cells import run_cell
from fishmj.suite.rewards import SHAPING_SPEED

PLANTS = ("analytic", "mujoco-exact", "mujoco")


class Hover(LOSController):
    """LOS until ``stop`` m from the target, then no thrust: the fish glides to rest short of it."""

    name = "hover"

    def __init__(self, stop: float):
        super().__init__(role="leader")
        self.stop = stop

    def control(self, state: np.ndarray, target: np.ndarray) -> np.ndarray:
        action = super().control(state, target)
        return np.array([0.0, action[1]]) if target_error(state, target)[0] < self.stop else action


def _episode(controller, plant: str, seed: int, task: str = "fish/cruise"):
    env = suite.load_name(task, task_kwargs={"random": seed, "plant": plant})
    return env, run_episode(env, ControllerPolicy(env.task, [controller]))


@functools.cache
def _los_episode(plant: str, seed: int):
    """LOS's fish/cruise episode (the same for both ``stop`` cases: run once per process)."""
    return _episode("los", plant, seed)[1]


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("stop", [0.6, 0.8])  # the fish comes to rest at about 0.4 m and 0.6 m
def test_reaching_the_target_outscores_hovering_short_of_it(plant, stop):
    for seed in range(2):
        _, hover = _episode(Hover(stop), plant, seed)
        reach = _los_episode(plant, seed)
        assert not hover.success and reach.success
        assert target_error(hover.states[-1, 0], hover.targets[-1, 0])[0] > 0.3
        assert reach.episode_return > hover.episode_return


@pytest.mark.parametrize("task", ["fish/circle", "school/square"])
def test_swimming_the_route_outscores_parking_short_of_its_first_waypoint(task):
    """A route's fish (the circle's, a school's leader) is paid for the waypoints it reached:
    stopping 0.4 m short of the first one, where it keeps a reward near 1, earns less than
    swimming on (the followers swim LOS either way)."""
    returns = []
    for leader in (Hover(0.6), "los"):
        env = suite.load_name(task, task_kwargs={"random": 0, "plant": "analytic"})
        policy = ControllerPolicy(env.task, [leader] + ["los"] * (env.task.n_controlled - 1))
        episode = run_episode(env, policy)
        returns.append(episode.episode_return)
        reached, length = env.task.route()
        assert length[0] > 1 and bool(reached[0] == 0) == (leader != "los")
    assert returns[1] > returns[0]


@pytest.mark.parametrize("task", ["fish/cruise", "fish/circle", "school/square"])
def test_the_success_step_pays_the_best_reward_to_the_time_limit(task):
    """The mission's fish (a school's leader; its followers: tests/test_scores.py)."""
    env = suite.load_name(task, task_kwargs={"random": 0, "plant": "analytic"})
    ep = run_episode(env, ControllerPolicy(env.task, ["los"] * env.task.n_controlled))
    if task == "school/square":
        ep.rewards = ep.fish_rewards[:, 0]
    assert ep.success
    steps = len(ep.rewards)
    assert steps < env.task.step_limit
    assert ep.rewards[-1] == env.task.step_limit - steps + 1
    assert np.all((ep.rewards[:-1] >= 0) & (ep.rewards[:-1] <= 1))


def test_leaving_the_pool_is_not_absorbed():
    env = suite.load_name(
        "fish/cruise", task_kwargs={"random": 0, "start": (7.9, 4.0, 0.0), "target": (2.0, 4.0)}
    )
    ts = env.reset()
    while not ts.last():
        ts = env.step(np.array([1.0, 0.0]))  # full thrust out of the pool
    assert ts.discount == 0.0 and 0.0 <= ts.reward <= 1.0 and not env.task.success(env.physics)


def _gym_return(view, actions) -> tuple[float, bool, bool]:
    """Run ``actions(obs_dict)`` in a gymnasium view to its end: return, terminated, success."""
    task, physics = view.dm_env.task, view.dm_env.physics
    view.reset()
    done, total = False, 0.0
    while not done:
        obs = {"state": physics.observed_states(), "target": task.targets(physics)}
        _, reward, terminated, truncated, info = view.step(actions(obs))
        total, done = total + reward, terminated or truncated
    return total, terminated, info["is_success"]


def test_runner_gym_and_eval_score_agree():
    _, ep = _episode("los", "mujoco", 5)
    view = gym.make("fish/cruise", random=5)  # the gymnasium view's default plant is mujoco
    total, terminated, success = _gym_return(view, ControllerPolicy(view.dm_env.task, ["los"]))
    assert terminated and success
    assert total == pytest.approx(ep.episode_return)
    cell = run_cell(
        {
            "task": "fish/cruise",
            "controller": "los",
            "plant": "mujoco",
            "plant_kwargs": {},
            "seed": 5,
            "time_limit": 30.0,
        }
    )
    assert cell["success"] and cell["return"] == pytest.approx(ep.episode_return)
    assert cell["score"] == pytest.approx(1000.0 * ep.episode_return / 300)


@pytest.mark.parametrize(
    "case",
    [
        ("success", {"random": 5}, "los"),
        ("exit", {"random": 0, "start": (7.9, 4.0, 0.0), "target": (2.0, 4.0)}, "out"),
        ("time limit", {"random": 0, "start": (2.0, 4.0, 0.0), "target": (6.0, 4.0)}, "still"),
    ],
)
def test_cost_and_progress_forms_against_the_suite_return(case):
    """cost = suite - step limit; progress = cost + (d_sg start - d_sg end) / (0.3 m/s * dt)."""
    kind, kwargs, how = case
    returns, ends = {}, {}
    for form in gym.REWARD_FORMS:
        view = gym.make("fish/cruise", plant="analytic", reward_form=form, **kwargs)
        policy = ControllerPolicy(view.dm_env.task, ["los"])
        act = {"los": policy, "out": lambda o: np.array([1.0, 0.0])}.get(
            how, lambda o: np.array([-1.0, 0.0])
        )
        returns[form], terminated, success = _gym_return(view, act)
        assert success == (kind == "success") and terminated == (kind != "time limit")
        ends[form] = view.dm_env.task.errors(view.dm_env.physics)[0][0]
    fresh = gym.make("fish/cruise", plant="analytic", **kwargs)  # the same first episode
    fresh.reset()
    start = fresh.dm_env.task.errors(fresh.dm_env.physics)[0][0]
    limit = view.dm_env.task.step_limit
    assert returns["cost"] == pytest.approx(returns["suite"] - limit)
    progress = (start - ends["progress"]) / (SHAPING_SPEED * 0.1)
    assert returns["progress"] == pytest.approx(returns["cost"] + progress)


def test_unknown_reward_form_is_refused():
    from fishmj.errors import InputError

    with pytest.raises(InputError, match="reward_form"):
        gym.make("fish/cruise", reward_form="dense")
