"""PDDPG observation, reward and the predictive buffer rule, against hand computations."""

import math

import numpy as np
import pytest
import torch

from fishmj.controllers.pddpg.observation import observe, observe_as, to_torques
from fishmj.dynamics import rk4_step
from fishmj.errors import InputError
from fishmj.training.config import TrainConfig
from fishmj.training.env import SuiteBatch, episode_seed


def test_normalisation_and_reward_by_hand():
    # Fish at (1, 1) facing +x, target (4, 5): d = 5, bearing atan2(4, 3).
    state = np.array([1.0, 1.0, 0.0, 0.0, 0.0, 0.0])
    obs = observe(state, np.array([4.0, 5.0]), d_max=10.0)
    assert np.allclose(obs, [10 * 5 / 10, 20 * math.atan2(4, 3) / (2 * math.pi)])
    env = SuiteBatch(TrainConfig(nps=[0], plant="analytic"), [torch.Generator().manual_seed(0)])
    _place(env, state, [4.0, 5.0], d_max=10.0)
    tr = env.step(np.array([[0.5, -0.25]]))
    s1 = rk4_step(state, np.array([3 * 1.5, 6 * -0.25]))
    d1 = math.hypot(4 - s1[0], 5 - s1[1])
    phi1 = math.atan2(5 - s1[1], 4 - s1[0]) - s1[2]
    dn, pn = 10 * d1 / 10, 20 * phi1 / (2 * math.pi)
    expected = -0.4 * abs(dn) - 0.4 * abs(pn) - 0.2 * abs(pn - obs[1])
    assert np.allclose(tr["next_obs"][0], [dn, pn])
    assert math.isclose(tr["reward"][0], expected, rel_tol=1e-12)


def test_bilateral_thrust_correction():
    assert np.allclose(to_torques(np.array([-1.0, -1.0]), 3.0, 6.0), [0.0, -6.0])
    assert np.allclose(to_torques(np.array([1.0, 1.0]), 3.0, 6.0), [6.0, 6.0])
    assert TrainConfig(role="follower").thrust_half_range == 4.0
    assert TrainConfig().thrust_half_range == 3.0


def _place(env: SuiteBatch, state, target, d_max: float | None = None) -> None:
    """Put slot 0's fish at ``state`` and its fish/cruise episode's target at ``target``."""
    env.plants[0].reset(np.asarray(state, float))
    env.envs[0].task._target = np.asarray(target, float)
    env.targets[0] = target
    if d_max is not None:
        env.d_max[0] = d_max


def _env_at(r0: float, n_p: int, **cfg) -> tuple[SuiteBatch, np.ndarray]:
    env = SuiteBatch(
        TrainConfig(nps=[n_p], plant="analytic", **cfg), [torch.Generator().manual_seed(1)]
    )
    state = np.array([2.0, 3.0, 0.3, 0.2, 0.01, r0])
    _place(env, state, [6.0, 6.0], d_max=5.0)
    return env, state


def test_predictive_buffer_stores_np_step_prediction_above_threshold():
    a = np.array([[0.2, 0.9]])
    torques = to_torques(a[0], 3.0, 6.0)
    fast = math.radians(40.0)  # stays above 20 deg/s after one step under +5.4 N m
    env, s_t = _env_at(fast, n_p=5)
    tr = env.step(a)
    pred = s_t
    for _ in range(5):
        pred = rk4_step(pred, torques)
    assert tr["predicted"][0]
    obs_pred = observe(pred, np.array([6.0, 6.0]), 5.0)
    assert np.array_equal(tr["next_obs"][0], obs_pred)
    obs_t = observe(s_t, np.array([6.0, 6.0]), 5.0)
    assert math.isclose(
        tr["reward"][0],
        -0.4 * abs(obs_pred[0]) - 0.4 * abs(obs_pred[1]) - 0.2 * abs(obs_pred[1] - obs_t[1]),
    )
    # The real step differs from the prediction, and is what the real reward uses.
    real = observe(rk4_step(s_t, torques), np.array([6.0, 6.0]), 5.0)
    assert not np.allclose(real, obs_pred)


def test_no_prediction_below_threshold_or_with_np_zero():
    a = np.array([[0.2, 0.0]])
    torques = to_torques(a[0], 3.0, 6.0)
    slow_env, s_t = _env_at(math.radians(5.0), n_p=5)
    tr = slow_env.step(a)
    real = observe(rk4_step(s_t, torques), np.array([6.0, 6.0]), 5.0)
    assert not tr["predicted"][0] and np.array_equal(tr["next_obs"][0], real)
    env0, s_t = _env_at(math.radians(40.0), n_p=0)
    tr0 = env0.step(np.array([[0.2, 0.9]]))
    assert not tr0["predicted"][0]
    real = observe(
        rk4_step(s_t, to_torques(np.array([0.2, 0.9]), 3.0, 6.0)), np.array([6.0, 6.0]), 5.0
    )
    assert np.array_equal(tr0["next_obs"][0], real)


def test_negative_yaw_rate_crosses_threshold_too():
    env, _ = _env_at(-math.radians(40.0), n_p=3)
    assert env.step(np.array([[0.0, -0.9]]))["predicted"][0]


def test_success_is_terminal_and_leaving_the_pool_is_not():
    env, _ = _env_at(0.0, n_p=5)
    env.plants[0].reset(np.array([5.9, 6.0, 0.0, 0.3, 0.0, 0.0]))
    tr = env.step(np.array([[0.0, 0.0]]))
    assert tr["success"][0] and tr["ended"][0] and tr["terminal"][0] == 1.0
    _place(env, [7.99, 4.0, 0.0, 0.35, 0.0, 0.0], [2.0, 2.0])
    tr = env.step(np.array([[1.0, 0.0]]))
    assert tr["ended"][0] and not tr["success"][0] and tr["terminal"][0] == 0.0


def test_station_keeping_option_does_not_end_at_the_target():
    env = SuiteBatch(
        TrainConfig(nps=[5], plant="analytic", task_kwargs={"terminate_on_success": False}),
        [torch.Generator().manual_seed(1)],
    )
    _place(env, [5.9, 6.0, 0.0, 0.3, 0.0, 0.0], [6.0, 6.0], d_max=5.0)
    tr = env.step(np.array([[0.0, 0.0]]))
    assert tr["success"][0] and not tr["ended"][0] and tr["terminal"][0] == 0.0


def test_predictive_buffer_switch_off_stores_the_real_step():
    a = np.array([[0.2, 0.9]])
    env, s_t = _env_at(math.radians(40.0), n_p=5, predictive_buffer=False)
    tr = env.step(a)
    real = observe(rk4_step(s_t, to_torques(a[0], 3.0, 6.0)), np.array([6.0, 6.0]), 5.0)
    assert not tr["predicted"][0] and np.array_equal(tr["next_obs"][0], real)


def test_target_velocity_observation_by_hand():
    # Fish facing +y (phi = pi/2); target moving +x at 0.1 m/s: -0.1 m/s sideways in its frame.
    state = np.array([1.0, 1.0, math.pi / 2, 0.2, -0.05, 1.5])
    target, vel = np.array([4.0, 5.0]), np.array([0.1, 0.0])
    base = observe(state, target, d_max=10.0)
    expected = [*base, 0.0, 10 * -0.1 / 0.5]
    assert np.allclose(observe_as("target_velocity", state, target, 10.0, vel), expected)
    assert np.allclose(observe_as("paper", state, target, 10.0, vel), base)


def test_static_targets_draw_no_extra_random_numbers():
    g1, g2 = torch.Generator().manual_seed(5), torch.Generator().manual_seed(5)
    SuiteBatch(TrainConfig(plant="analytic"), [g1])
    episode_seed(g2)  # an episode takes one draw of the slot's generator, to seed its own
    assert torch.rand(1, generator=g1).item() == torch.rand(1, generator=g2).item()


@pytest.mark.parametrize("plant", ["analytic", "mujoco"])
@pytest.mark.parametrize("task, role", [("fish/cruise", "leader"), ("school/mission", "follower")])
def test_a_training_episode_is_the_suite_episode_of_its_seed(plant, task, role):
    """Train on the suite: slot k's episode is the task's own, drawn from the same seed: the
    same start, targets and (school/mission) leader as a plain suite environment reseeded
    alike and given the same actions, and the fish it swims is that environment's plant."""
    from fishmj import suite

    cfg = TrainConfig(plant=plant, task=task, role=role)
    batch = SuiteBatch(cfg, [torch.Generator().manual_seed(3)])
    env = suite.load_name(task, task_kwargs={"plant": plant, "role": role})
    env.task.reseed(np.random.default_rng(episode_seed(torch.Generator().manual_seed(3))))
    env.reset()
    actions = np.random.default_rng(0).uniform(-1, 1, (20, 2))
    for a in actions:
        np.testing.assert_array_equal(batch.plants[0].state, env.physics.fish_states())
        np.testing.assert_array_equal(batch.targets[0], env.task.targets(env.physics)[0])
        if task == "school/mission":
            np.testing.assert_array_equal(batch.envs[0].task.leader, env.task.leader)
            np.testing.assert_array_equal(
                batch.envs[0].task.mission.layout.waypoints, env.task.mission.layout.waypoints
            )
        batch.step(a[None])
        env.step(a)
    assert batch.plants[0] is batch.envs[0].physics.plant


def test_the_action_is_chosen_on_the_observation_its_transition_stores():
    """A noisy plant reads the same within a control period (noise is drawn once a period), so
    the observation a step's action was chosen on is the one its transition stores; a plant
    moved from outside is observed anew."""
    gens = [torch.Generator().manual_seed(s) for s in (0, 1)]
    cfg = TrainConfig(seeds=[0, 1], plant="mujoco", task_kwargs={"time_limit": 5.0})
    env = SuiteBatch(cfg, gens)
    for plant in env.plants:
        plant.noise_std[:], plant._noisy = 0.02, True
    for _ in range(3):
        obs = env.obs()
        tr = env.step(np.zeros((2, 2)))
        assert np.array_equal(tr["obs"], obs)
        assert np.array_equal(env.obs(), env.obs())
    env.plants[0].reset(np.array([4.0, 4.0, 0.0, 0.0, 0.0, 0.0]))
    assert np.array_equal(env.states()[0], env.plants[0].observe()[0])
    assert np.allclose(env.states()[0, :2], [4.0, 4.0], atol=0.1)


def test_randomised_episodes_draw_their_knobs_from_the_episode_seed():
    """Domain randomisation: each episode's plant carries knobs drawn in their ranges from the
    episode's seed (the same seed, the same plant), and a non-MuJoCo plant is refused."""
    ranges = "mass_scale=0.8:1.2,current=0.1:0.2,tau_s=0:0.2"
    cfg = TrainConfig(role="follower", task="school/mission", task_kwargs={"randomise": ranges})
    batch = SuiteBatch(cfg, [torch.Generator().manual_seed(0)])
    knobs = []
    for _ in range(3):
        k = batch.plants[0]._knobs
        assert 0.8 <= k["mass_scale"] <= 1.2 and 0 <= k["tau_s"] <= 0.2
        assert 0.1 <= np.hypot(*k["current"]) <= 0.2
        assert batch.plants[0] is batch.envs[0].physics.plant
        assert k == cfg.episode_task.plant_kwargs(int(batch.episode_seeds[0]))
        knobs.append(k["mass_scale"])
        batch.reset_slot(0)
    assert len(set(knobs)) == 3
    with pytest.raises(InputError, match="randomise"):
        TrainConfig(plant="analytic", task_kwargs={"randomise": ranges})
    with pytest.raises(InputError, match="randomise 'mass=1:2'"):
        TrainConfig(task_kwargs={"randomise": "mass=1:2"})
