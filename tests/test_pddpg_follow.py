"""Follow episodes (issue 11): random leader missions, eq (1) targets, exact resume, and the
moving-target training path on a tiny budget."""

import math

import numpy as np
import pytest
import torch

from fishmj.controllers import make_controller
from fishmj.dynamics import rk4_step
from fishmj.errors import InputError
from fishmj.geometry import follower_targets, wrap_angle
from fishmj.pddpg.config import TrainConfig, follower_defaults
from fishmj.pddpg.follow_env import FollowEnv
from fishmj.pddpg.trainer import Trainer
from fishmj.suite.common import WaypointTracker
from fishmj.suite.missions import MissionRanges, random_mission

FOLLOW = dict(follower_defaults(), task="follow", terminate_on_success=False, plant="analytic")
TINY = dict(
    FOLLOW,
    episodes=3,
    steps_per_episode=40,
    learning_starts=30,
    batch_size=32,
    lr=1e-3,
    checkpoint_every=1,
)


@pytest.mark.parametrize("seed", range(20))
def test_missions_stay_in_the_area_and_turn_as_drawn(seed):
    r = MissionRanges()
    m = random_mission(np.random.default_rng(seed), r)
    pts = m.layout.waypoints
    assert pts.shape == (r.legs, 2) and np.all(pts >= r.area[0]) and np.all(pts <= r.area[1])
    assert r.d_f[0] <= m.layout.d_f[0] <= r.d_f[1]
    assert r.phi_f_deg[0] <= abs(math.degrees(m.layout.phi_f[0])) <= r.phi_f_deg[1]
    assert m.eq1_form in r.forms
    legs = np.diff(np.vstack([m.layout.leader_start[:2], pts]), axis=0)
    headings = np.arctan2(legs[:, 1], legs[:, 0])
    turns = np.degrees(np.abs(wrap_angle(np.diff(headings))))
    lengths = np.hypot(*legs.T)
    regular = (lengths[1:] >= r.leg_m[0] - 1e-9) & (lengths[1:] <= r.leg_m[1] + 1e-9)
    # every regular leg (not the rare fallback towards the centre) turns within the range
    assert np.all(turns[regular] >= r.turn_deg[0] - 1e-6)
    assert np.all(turns[regular] <= r.turn_deg[1] + 1e-6)
    assert np.all(np.isfinite(m.follower_start)) and np.all(m.follower_start[3:] == 0)


def test_both_eq1_forms_are_drawn():
    forms = {random_mission(np.random.default_rng(s)).eq1_form for s in range(20)}
    assert forms == {"rigid", "printed"}


def test_follow_targets_are_eq1_points_of_an_analytic_leader():
    """Replay the slot's leader independently (the analytic model driven by its own copy of the
    leader controller on the mission's waypoints): the follower's target after every step is
    eq (1) at that leader's pose."""
    env = FollowEnv(TrainConfig(**FOLLOW), [torch.Generator().manual_seed(4)])
    m, scale = env.missions[0], env.leader_scale[0]
    ctrl = make_controller("pddpg", role="leader")
    tracker = WaypointTracker(m.layout.waypoints, m.layout.switch_distance)
    leader = np.array([*m.layout.leader_start, 0.0, 0.0, 0.0])
    for step in range(80):
        eq1 = follower_targets(leader, m.layout.d_f, m.layout.phi_f, m.eq1_form)[0]
        assert np.allclose(env.targets[0], eq1, atol=1e-9), step
        env.step(np.zeros((1, 2)))
        leader = rk4_step(leader, ctrl.act(leader, tracker.target) * [scale, 1.0], dt=0.1)
        tracker.update(leader[:2])
    assert tracker.index >= 1  # the leader reached a waypoint: the targets really moved


def test_follow_episodes_do_not_end_at_the_target():
    env = FollowEnv(
        TrainConfig(**dict(FOLLOW, steps_per_episode=30)), [torch.Generator().manual_seed(1)]
    )
    ended = [env.step(np.zeros((1, 2)))["ended"][0] for _ in range(30)]
    assert not any(ended[:-1]) and ended[-1]


@pytest.mark.parametrize(
    "extra",
    [{}, {"plant": "mujoco", "leader_in_plant": True, "observation": "leader"}],
    ids=["analytic", "leader_in_plant"],
)
def test_follow_resume_continues_identically(tmp_path, extra):
    """Resumes are exact, also with the leader in a two-fish mujoco plant (placed from the
    checkpoint's leader and follower states) seen by the follower."""
    torch.set_num_threads(1)
    cfg = TrainConfig(seeds=[0], **dict(TINY, **extra))
    Trainer(cfg, tmp_path / "full").run(progress=False)
    part = Trainer(cfg, tmp_path / "cut")
    assert part.run(max_steps=57, progress=False) == "interrupted"
    del part
    assert Trainer(cfg, tmp_path / "cut", resume=True).run(progress=False) == "finished"
    full = np.loadtxt(tmp_path / "full" / "log.csv", delimiter=",", skiprows=1)
    cut = np.loadtxt(tmp_path / "cut" / "log.csv", delimiter=",", skiprows=1)
    assert np.array_equal(full, cut)


def test_keep_distance_rewards_the_kept_distance():
    from fishmj.features import K1, reward

    d_max = 6.0
    keep = 0.45
    at_keep = reward(np.array([K1 * keep / d_max, 0.0]), 0.0, d_offset=K1 * keep / d_max)
    on_target = reward(np.array([0.0, 0.0]), 0.0, d_offset=K1 * keep / d_max)
    assert at_keep == 0.0 and on_target < 0.0
    assert reward(np.array([0.0, 0.0]), 0.0) == 0.0  # the paper's r1 unchanged by default


@pytest.mark.parametrize("rule", ["hold", "velocity"])
def test_predicted_transitions_place_a_moving_target_by_the_rule(rule):
    """A predicted transition's next observation is eq (9) of the N_p-step prediction towards
    the real step's target (``hold``) or that target moved on by its velocity for N_p - 1 more
    periods (``velocity``), whose velocity feature is the same finite difference."""
    from fishmj.pddpg.observation import observe, predict, to_torques

    cfg = TrainConfig(**dict(FOLLOW, observation="target_velocity", predict_target=rule))
    env = FollowEnv(cfg, [torch.Generator().manual_seed(3)])
    env.plants[0].reset(np.array([*env.plants[0].observe()[0, :3], 0.2, 0.0, math.radians(40)]))
    a = np.array([[0.5, 0.9]])
    s_t = env.states()[0]
    tr = env.step(a)
    assert tr["predicted"][0]
    moved = env.targets[0] + (rule == "velocity") * env.target_vel[0] * 0.1 * (5 - 1)
    pred = predict(s_t, to_torques(a[0], cfg.thrust_half_range, cfg.moment_limit), 5)
    want = observe(pred, moved, env.d_max[0], env.target_vel[0])
    assert np.allclose(tr["next_obs"][0], want, atol=1e-12)
    assert (rule == "hold") == np.allclose(
        tr["next_obs"][0], observe(pred, env.targets[0], env.d_max[0], env.target_vel[0])
    )


def test_leader_in_plant_swims_in_the_followers_plant_and_is_the_eq1_source():
    """``leader_in_plant``: each slot's plant holds two fish, the leader first; the follower's
    target after every step is eq (1) at the plant's leader, who swims its mission under the
    drawn thrust scale, and the follower's observed state is the plant's second fish."""
    cfg = TrainConfig(**dict(FOLLOW, plant="mujoco", leader_in_plant=True))
    env = FollowEnv(cfg, [torch.Generator().manual_seed(4)])
    plant, m = env.plants[0], env.missions[0]
    assert plant.n_fish == 2
    np.testing.assert_allclose(plant.state[0], [*m.layout.leader_start, 0, 0, 0])
    for step in range(80):
        eq1 = follower_targets(plant.state[0], m.layout.d_f, m.layout.phi_f, m.eq1_form)[0]
        assert np.allclose(env.targets[0], eq1, atol=1e-9), step
        np.testing.assert_array_equal(env.states()[0], plant.state[1])
        env.step(np.zeros((1, 2)))
    assert env.trackers[0].index >= 1 or np.hypot(*plant.state[0, 3:5]) > 0.1  # it swam


def test_leader_in_plant_needs_follow_episodes():
    with pytest.raises(InputError, match="leader_in_plant"):
        TrainConfig(leader_in_plant=True)


def test_leader_observation_sees_the_leader_also_in_predicted_transitions():
    """``observation="leader"``: the follower sees ``target_velocity``'s inputs and the plant's
    leader by :func:`leader_proximity`; a predicted transition moves the leader on along its own
    velocity for the N_p - 1 periods it moves the target (rule ``velocity``)."""
    from fishmj.pddpg.observation import leader_proximity, leader_velocity, observe, predict

    cfg = TrainConfig(
        **dict(
            FOLLOW,
            plant="mujoco",
            leader_in_plant=True,
            observation="leader",
            predict_target="velocity",
        )
    )
    env = FollowEnv(cfg, [torch.Generator().manual_seed(4)])
    plant = env.plants[0]
    for _ in range(30):  # the leader gets going
        env.step(np.zeros((1, 2)))
    lead = plant.state[0].copy()
    plant.reset(np.stack([lead, [*(lead[:2] + [-0.4, 0.3]), lead[2], 0.2, 0.0, 0.8]]))
    s_t = env.states()[0]
    want = np.concatenate(
        [
            observe(s_t, env.targets[0], env.d_max[0], env.target_vel[0]),
            leader_proximity(s_t, lead[:2]),
        ]
    )
    assert np.allclose(env.obs()[0], want) and np.linalg.norm(want[4:]) > 1.0
    a = np.array([[0.5, 0.9]])
    tr = env.step(a)
    assert tr["predicted"][0]
    lead1 = plant.state[0]
    pred = predict(s_t, to_torques_of(cfg, a[0]), 5)
    moved = lead1[:2] + leader_velocity(lead1) * 0.1 * 4
    assert np.allclose(tr["next_obs"][0, 4:], leader_proximity(pred, moved), atol=1e-12)


def to_torques_of(cfg: TrainConfig, a: np.ndarray) -> np.ndarray:
    from fishmj.pddpg.observation import to_torques

    return to_torques(a, cfg.thrust_half_range, cfg.moment_limit)


def test_leader_observation_needs_follow_episodes():
    with pytest.raises(InputError, match="observation"):
        TrainConfig(observation="leader")


def test_leader_observation_policy_acts_where_the_task_shows_the_leader(tmp_path):
    """A follower trained with the ``leader`` observation acts through the runner on the school
    tasks, which give every controlled fish the leader's state, and names what is missing where
    it is called without it."""
    from fishmj import suite
    from fishmj.runner import ControllerPolicy, run_episode

    torch.set_num_threads(1)
    cfg = TrainConfig(seeds=[0], **dict(TINY, observation="leader"))
    Trainer(cfg, tmp_path).run(progress=False)
    ctrl = make_controller("pddpg", role="follower", policy=tmp_path / "policy_s0_np5.npz")
    state, target = np.array([2.0, 2.0, 0.0, 0.1, 0.0, 0.0]), np.array([3.0, 2.5])
    with pytest.raises(InputError, match="leader"):
        ctrl.act(state, target)
    assert np.all(np.isfinite(ctrl.act(state, target, np.array([2.5, 2.0, 0.0, 0.2, 0.0, 0.0]))))
    env = suite.load(
        "school", "follow", task_kwargs={"plant": "analytic", "random": 0, "time_limit": 3.0}
    )
    ep = run_episode(env, ControllerPolicy(env.task, [ctrl]))
    assert len(ep.rewards) == 30 and np.all(np.isfinite(ep.actions))
