"""Every registered task, dm_control suite_test style, on every plant."""

import numpy as np
import pytest
from absl.testing import absltest
from dm_env import test_utils

from fishmj import suite
from fishmj.errors import InputError
from fishmj.runner import ControllerPolicy, run_episode
from fishmj.suite import fish
from fishmj.suite.summary import episode_metrics

TASKS = suite.ALL_TASKS
PLANTS = ("analytic", "mujoco-exact", "mujoco")


def _load(domain, task, seed=0, plant="analytic", **kw):
    return suite.load(domain, task, task_kwargs=dict(random=seed, plant=plant, **kw))


def _rollout(env, steps, seed=0):
    rng = np.random.default_rng(seed)
    spec = env.action_spec()
    ts = env.reset()
    out = [ts]
    for _ in range(steps):
        ts = env.step(rng.uniform(spec.minimum, spec.maximum))
        out.append(ts)
        if ts.last():
            break
    return out


@pytest.mark.parametrize("domain, task", TASKS)
def test_specs_identical_on_every_plant(domain, task):
    envs = [_load(domain, task, plant=p) for p in PLANTS]
    a0, o0 = envs[0].action_spec(), envs[0].observation_spec()
    assert np.all(a0.minimum == -1) and np.all(a0.maximum == 1)
    keys = {"state", "target", "error", "normalised", "reward_terms"}
    assert set(o0) == keys | ({"leader"} if domain == "school" else set())
    for env in envs[1:]:
        assert env.action_spec() == a0
        assert env.observation_spec() == o0


@pytest.mark.parametrize("domain, task", TASKS)
def test_rewards_observations_and_reproducibility(domain, task):
    env = _load(domain, task, seed=3)
    steps = _rollout(env, 80, seed=1)
    for ts in steps[1:]:  # in [0, 1], except an absorbing success (1 per step left)
        assert 0.0 <= ts.reward <= 1.0 or (env.task.absorbed(env.physics) and ts.last())
    first = {k: v.copy() for k, v in steps[0].observation.items()}
    for ts in steps:
        for v in ts.observation.values():
            assert np.all(np.isfinite(v))
    # observations are fresh arrays: later steps did not change the first one
    for k, v in first.items():
        np.testing.assert_array_equal(steps[0].observation[k], v)
    again = _rollout(_load(domain, task, seed=3), 80, seed=1)
    assert len(again) == len(steps)
    for a, b in zip(steps, again):
        np.testing.assert_array_equal(a.observation["state"], b.observation["state"])


@pytest.mark.parametrize("domain, task", TASKS)
def test_initial_state_is_randomised(domain, task):
    s0 = _load(domain, task, seed=0).reset().observation["state"]
    s1 = _load(domain, task, seed=1).reset().observation["state"]
    assert s0.shape != s1.shape or not np.allclose(s0, s1)  # school/random: another school


@pytest.mark.parametrize("domain, task", TASKS)
def test_at_least_two_cameras_render(domain, task):
    env = _load(domain, task)
    env.reset()
    physics = env.physics
    assert physics.model.ncam >= 2
    for cam in ("top", "track"):
        frame = physics.render(48, 64, camera_id=cam)
        assert frame.shape == (48, 64, 3) and frame.std() > 1.0


def _mixin_case(domain, task):
    class Case(test_utils.EnvironmentTestMixin, absltest.TestCase):
        def make_object_under_test(self):
            return _load(domain, task)

        def make_action_sequence(self):
            spec = self.environment.action_spec()
            rng = np.random.default_rng(0)
            for _ in range(60):
                yield rng.uniform(spec.minimum, spec.maximum)

    Case.__name__ = Case.__qualname__ = f"TestEnvironmentMixin_{domain}_{task}"
    return Case


for _domain, _task in TASKS:
    _case = _mixin_case(_domain, _task)
    globals()[_case.__name__] = _case
del _case


def test_unknown_names_list_what_exists():
    with pytest.raises(InputError, match="fish, school"):
        suite.load("whale", "cruise")
    with pytest.raises(InputError, match="fish/circle"):
        suite.load("fish", "spiral")
    with pytest.raises(InputError, match="plant 'lake'"):
        _load("fish", "cruise", plant="lake")


@pytest.mark.parametrize(
    "domain, task, kwargs, needle",
    [
        ("fish", "circle", {"radius": -2.0}, "radius"),
        ("fish", "circle", {"points": 2}, "points"),
        ("fish", "cruise", {"success_distance": float("nan")}, "success_distance"),
        (
            "school",
            "square",
            {
                "layout": {
                    "waypoints": [],
                    "switch_distance": 0.3,
                    "leader_start": [2, 2, 0],
                    "followers": [],
                }
            },
            "waypoints",
        ),
        ("school", "square", {"layout": "hexagon"}, "layout 'hexagon'"),
        ("school", "square", {"n_followers": 5}, "n_followers"),
        ("school", "square", {"eq1_form": "mirror"}, "eq1_form"),
        ("school", "follow", {"leader_controller": "autopilot"}, "controller 'autopilot'"),
        ("fish", "cruise", {"speed": 3}, "speed"),
    ],
)
def test_bad_task_kwargs_name_the_argument(domain, task, kwargs, needle):
    with pytest.raises(InputError, match=needle):
        _load(domain, task, **kwargs)


def test_nan_action_raises_naming_it():
    env = _load("fish", "cruise")
    env.reset()
    with pytest.raises(InputError, match="action"):
        env.step(np.array([np.nan, 0.0]))


def test_actions_map_to_role_ranges():
    env = _load("school", "square")
    env.reset()
    task = env.task
    phys = task.physical_action(np.array([[-1, -1], [1, 1], [0, 0]]))
    np.testing.assert_allclose(phys, [[0, -6], [8, 6], [4, 0]])
    task_l = _load("fish", "cruise").task
    np.testing.assert_allclose(task_l.physical_action(np.array([1.0, 0.0])), [[6, 0]])


def test_eq1_targets_follow_the_leader():
    env = _load("school", "square")
    env.reset()
    targets = env.task.all_targets(env.physics)
    leader = env.physics.fish_states()[0]
    rel = targets[1] - leader[:2]
    assert np.hypot(*rel) == pytest.approx(0.5)
    ang = np.arctan2(rel[1], rel[0]) - leader[2]
    assert np.cos(ang) == pytest.approx(np.cos(np.deg2rad(135.0)))
    assert np.sin(ang) == pytest.approx(np.sin(np.deg2rad(135.0)))


@pytest.mark.parametrize(
    "task, kwargs, needle",
    [
        ("cruise", {"start": (1.0, 2.0)}, "start"),
        ("cruise", {"start": (9.0, 2.0, 0.0)}, "start"),
        ("cruise", {"target": (3.0, float("nan"))}, "target"),
        ("circle", {"start": (1.0, 1.0, float("inf"))}, "start"),
    ],
)
def test_bad_poses_name_the_argument(task, kwargs, needle):
    with pytest.raises(InputError, match=needle):
        _load("fish", task, **kwargs)


def test_cruise_draws_its_episodes_with_sample_fixpoint():
    for seed in range(3):
        ts = _load("fish", "cruise", seed=seed).reset()
        start, target = fish.sample_fixpoint(np.random.RandomState(seed))
        np.testing.assert_array_equal(ts.observation["state"], start)
        np.testing.assert_array_equal(ts.observation["target"], target)


def test_sample_fixpoint_takes_a_generator_and_keeps_its_ranges():
    rng = np.random.default_rng(0)
    for _ in range(50):
        start, target = fish.sample_fixpoint(
            rng, spawn_low=2.0, spawn_high=6.0, min_target_distance=2.5
        )
        assert np.all((2 <= start[:2]) & (start[:2] <= 6)) and np.all(start[3:] == 0)
        assert np.all((2 <= target) & (target <= 6)) and np.hypot(*(target - start[:2])) >= 2.5


def test_follower_role_cruise_has_the_follower_thrust_range():
    task = _load("fish", "cruise", role="follower").task
    np.testing.assert_allclose(task.physical_action(np.array([1.0, 0.0])), [[8, 0]])
    with pytest.raises(InputError, match="role"):
        _load("fish", "cruise", role="whale")


@pytest.mark.parametrize(
    "name, keys",
    [
        ("fish/cruise", {"overshoot_m", "overshoot_deg", "final_distance_m", "path_length_m"}),
        ("fish/circle", {"steady_distance_m", "path_length_m"}),
        ("school/square", {"leader", "followers"}),
    ],
)
def test_each_task_reports_its_own_metrics(name, keys):
    env = suite.load_name(name, task_kwargs={"random": 0, "time_limit": 25.0})
    ep = run_episode(env, ControllerPolicy(env.task, ["los"] * env.task.n_controlled))
    m = episode_metrics(env.task, ep)
    assert m == env.task.metrics(ep)
    assert keys | {"return", "success", "duration_s"} <= set(m)
    if "followers" in m:
        assert "path_length_m" in m["leader"] and len(m["followers"]) == 2
        assert all(f["controller"] == "los" and f["mean_distance_m"] < 1.0 for f in m["followers"])


@pytest.mark.parametrize("task", ["square", "follow"])
def test_school_observations_show_every_controlled_fish_the_leader(task):
    env = _load("school", task)
    ts = env.reset()
    for _ in range(3):
        ts = env.step(np.zeros(env.action_spec().shape))
    n = env.task.n_controlled
    leaders = np.asarray(ts.observation["leader"]).reshape(n, 6)
    np.testing.assert_array_equal(leaders, np.tile(env.physics.observed_states()[0], (n, 1)))
    assert "leader" not in _load("fish", "cruise").reset().observation


def test_leader_observation_is_the_same_noisy_reading_as_the_leaders_state():
    """With sensor noise, every fish's ``leader`` entry is the reading the leader's own
    ``state`` entry got (one sensor read per observation, not a second noise draw)."""
    env = _load("school", "square", plant="mujoco", plant_kwargs={"noise_std": 0.01})
    ts = env.reset()
    ts = env.step(np.zeros(env.action_spec().shape))
    states, leaders = np.asarray(ts.observation["state"]), np.asarray(ts.observation["leader"])
    assert not np.array_equal(states[0], env.physics.fish_states()[0])  # noise is on
    np.testing.assert_array_equal(leaders, np.tile(states[0], (len(leaders), 1)))
