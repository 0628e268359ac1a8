"""Follow episodes (school/mission): random leader missions, eq (1) targets of a virtual
leader, exact resume, and the moving-target training path on a tiny budget."""

import math

import numpy as np
import pytest
import torch

from fishmj.controllers import make_controller
from fishmj.dynamics import rk4_step
from fishmj.errors import InputError
from fishmj.geometry import follower_targets, wrap_angle
from fishmj.suite.common import WaypointTracker
from fishmj.suite.missions import MissionRanges, random_mission
from fishmj.training.config import TrainConfig
from fishmj.training.env import SuiteBatch
from fishmj.training.trainer import Trainer

FOLLOW = dict(role="follower", task="school/mission", plant="analytic")
TINY = dict(
    FOLLOW,
    task_kwargs={"time_limit": 4.0},
    episodes=3,
    hidden=(64, 48),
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
    env = SuiteBatch(TrainConfig(**FOLLOW), [torch.Generator().manual_seed(4)])
    m, scale = env.envs[0].task.mission, env.envs[0].task.leader_scale
    ctrl = make_controller("pddpg", role="leader", adapt="off")  # the virtual leader's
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
    env = SuiteBatch(
        TrainConfig(**FOLLOW, task_kwargs={"time_limit": 3.0}), [torch.Generator().manual_seed(1)]
    )
    ended = [env.step(np.zeros((1, 2)))["ended"][0] for _ in range(30)]
    assert not any(ended[:-1]) and ended[-1]


RANDOMISED = {
    "time_limit": 4.0,
    "randomise": "mass_scale=0.8:1.2,current=0:0.2,tau_s=0:0.2,noise_std=0:0.02",
}


@pytest.mark.parametrize(
    "extra",
    [
        {},
        {"plant": "mujoco", "observation": "target_velocity"},
        {"plant": "mujoco", "task_kwargs": RANDOMISED},
    ],
    ids=["analytic", "mujoco", "randomised"],
)
def test_follow_resume_continues_identically(tmp_path, extra):
    """Resumes are exact (the leaders' memory restored from the checkpoint; a randomised
    episode's plant rebuilt from its seed)."""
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
    from fishmj.controllers.pddpg.observation import observe, predict, to_torques

    cfg = TrainConfig(**dict(FOLLOW, observation="target_velocity", predict_target=rule))
    env = SuiteBatch(cfg, [torch.Generator().manual_seed(3)])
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


def test_a_controllers_memory_restores_its_next_action():
    """What a checkpoint keeps of a scripted leader: a fresh controller given the memory acts
    as the one that made it (PDDPG's d_max, last action, target, velocity estimate; LOS none)."""
    for name in ("pddpg", "los"):
        a, b = make_controller(name, role="leader"), make_controller(name, role="leader")
        state, target = np.array([2.0, 2.0, 0.3, 0.2, 0.0, 0.4]), np.array([5.0, 4.0])
        for _ in range(3):
            a.act(state, target)
            target = target + 0.01
        b.restore(a.memory())
        np.testing.assert_array_equal(a.act(state, target), b.act(state, target))
    with pytest.raises(InputError, match="memory"):
        make_controller("los").restore(np.ones(3))
