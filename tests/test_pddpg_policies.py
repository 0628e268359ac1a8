"""The shipped policies load by default and still do their job on the MuJoCo plant."""

import numpy as np
import pytest

from fishmj.controllers import make_controller
from fishmj.errors import InputError
from fishmj.reproduce.experiments import PAPER_FOLLOWER
from fishmj.resources import data_path
from fishmj.studies.checks import circle, fix_point

PROTOCOL_POLICIES = sorted(data_path("policies", "paper_protocol").glob("leader_np5*.npz"))

# role -> (held d_max, observation) of the shipped default policy (policies/README.md)
DEFAULTS = {"leader": (None, "paper"), "follower": (2.0, "target_velocity")}
TRAINED_TARGET_RULE = {"leader": "hold", "follower": "velocity"}  # TrainConfig.predict_target


@pytest.mark.parametrize("role", ["leader", "follower"])
def test_shipped_policy_is_the_default_and_reaches_fix_points(role):
    ctrl = make_controller("pddpg", role=role)
    assert ctrl.policy_path.name == f"{role}_np5.npz" and ctrl.n_p == 5
    assert ctrl.predict_at_test
    assert (ctrl.fixed_d_max, ctrl.observation) == DEFAULTS[role]
    assert ctrl.meta["predict_target"] == TRAINED_TARGET_RULE[role]
    assert ctrl.predict_target == "hold"  # the test-time rule is the controller's (the paper's)
    res = fix_point(lambda: make_controller("pddpg", role=role), plant="mujoco", n=5, seed=7)
    assert res["success_rate"] == 1.0


def test_paper_faithful_follower_is_shipped_with_the_papers_state():
    ctrl = make_controller("pddpg", role="follower", policy=PAPER_FOLLOWER)
    assert (ctrl.fixed_d_max, ctrl.observation, ctrl.n_p) == (6.0, "paper", 5)
    res = fix_point(
        lambda: make_controller("pddpg", role="follower", policy=PAPER_FOLLOWER),
        plant="mujoco",
        n=5,
        seed=7,
    )
    assert res["success_rate"] == 1.0


@pytest.mark.parametrize("path", PROTOCOL_POLICIES, ids=lambda p: p.stem)
def test_paper_protocol_policies_load_and_reach_fix_points(path):
    """Every seed's policy of the paper's protocol (policies/paper_protocol/) loads as arrays
    only, with the paper's state and N_p = 5, and reaches fix-points on the MuJoCo plant."""
    ctrl = make_controller("pddpg", role="leader", policy=path)
    assert (ctrl.n_p, ctrl.observation, ctrl.fixed_d_max) == (5, "paper", None)
    make = lambda: make_controller("pddpg", role="leader", policy=path)  # noqa: E731
    assert fix_point(make, plant="mujoco", n=3, seed=7)["success_rate"] == 1.0


def test_shipped_leader_follows_the_circle():
    res = circle(lambda: make_controller("pddpg", role="leader"), plant="mujoco", steps=600)
    assert res["points_reached"] >= 200  # a full lap of the 200 points within 60 s
    assert res["steady_distance_m"] < 0.35


def test_policy_file_errors_are_input_errors(tmp_path):
    bad = tmp_path / "bad.npz"
    np.savez(bad, x=np.zeros(3))
    with pytest.raises(InputError, match="bad.npz"):
        make_controller("pddpg", role="leader", policy=bad)
    with pytest.raises(InputError, match="no such policy"):
        make_controller("pddpg", role="leader", policy=tmp_path / "missing.npz")


@pytest.mark.parametrize("rule", ["hold", "velocity"])
def test_test_time_prediction_places_the_target_by_the_controllers_rule(rule):
    """Above the yaw-rate threshold the actor sees the fish's N_p-step prediction (previous
    action held) against the current target (``hold``) or that target moved N_p periods along
    its finite-difference velocity (``velocity``); the distance lead is off here (its own tests:
    tests/test_distance_lead.py)."""
    from fishmj.controllers.pddpg.observation import observe, predict

    ctrl = make_controller(
        "pddpg", role="follower", predict_target=rule, distance_lead=0, adapt="off"
    )
    seen = []
    act = ctrl.network_action
    ctrl.network_action = lambda obs: seen.append(obs) or act(obs)
    state = np.array([3.0, 3.0, 0.2, 0.25, 0.0, np.radians(40.0)])
    ctrl.act(state, np.array([4.0, 3.5]))
    torques = ctrl.applied.copy()
    ctrl.act(state, np.array([4.03, 3.5]))  # the target moves at 0.3 m/s along x
    v = np.array([0.3, 0.0])
    target = np.array([4.03, 3.5]) + (rule == "velocity") * v * 0.1 * ctrl.n_p
    want = observe(predict(state, torques, ctrl.n_p), target, ctrl.fixed_d_max, v)
    assert np.allclose(seen[-1], want, atol=1e-9)
    with pytest.raises(InputError, match="predict_target"):
        make_controller("pddpg", role="follower", predict_target="ahead")


def test_actor_acts_in_float64_with_the_files_float32_weights():
    """The controller keeps float64 copies of the file's float32 layers (one cast at load, not
    one per matmul): the same actions as the products numpy promotes, bit for bit."""
    from fishmj.controllers.pddpg.policy import load_policy

    ctrl = make_controller("pddpg", role="leader")
    stored, _ = load_policy(ctrl.policy_path)
    assert {w.dtype for w in stored} == {np.dtype(np.float32)}
    assert {w.dtype for w in ctrl.layers} == {np.dtype(np.float64)}
    for obs in np.random.default_rng(0).normal(0.0, 5.0, (50, 2)):  # one at a time, as it acts
        x = obs
        for i in range(0, len(stored), 2):
            x = x @ stored[i] + stored[i + 1]  # float64 @ float32: numpy casts the weights
            if i < len(stored) - 2:
                x = np.maximum(x, 0.0)
        assert np.array_equal(ctrl.network_action(obs), np.tanh(x))


def test_controllers_of_one_file_share_its_read_only_layers(tmp_path):
    """Controllers of the same policy file share one read-only float64 copy of its layers (one
    in cache for a school or a trainer's leaders); a file written anew is read anew."""
    import shutil

    a, b = (make_controller("pddpg", role="leader") for _ in range(2))
    assert all(wa is wb for wa, wb in zip(a.layers, b.layers))
    assert not any(w.flags.writeable for w in a.layers)
    assert a.meta == b.meta and a.meta is not b.meta
    copy = tmp_path / "leader.npz"
    shutil.copy(a.policy_path, copy)
    first = make_controller("pddpg", role="leader", policy=copy)
    shutil.copy(make_controller("pddpg", role="follower").policy_path, copy)
    again = make_controller("pddpg", role="leader", policy=copy)
    assert first.layers[0] is not again.layers[0]
    assert again.observation != "paper" and first.observation == "paper"


@pytest.mark.parametrize("role", ["leader", "follower"])
def test_a_group_acts_as_its_controllers_one_by_one(role):
    """PDDPG controllers of one policy acting together (``act_all``, as schools and the
    trainer's leaders do) give each fish the actions it gets alone, bit for bit, step after
    step (memory: target velocity, d_max, last action); a controller with other settings acts
    with them, one by one."""
    from fishmj.controllers.base import act_all

    rng = np.random.default_rng(7)
    n = 12
    states = np.column_stack(
        [rng.uniform(1, 7, (n, 2)), rng.uniform(-3, 3, n), rng.uniform(0, 0.3, n),
         rng.normal(0, 0.02, n), rng.uniform(-0.8, 0.8, n)]
    )  # fmt: skip
    targets = rng.uniform(1, 7, (n, 2))
    leaders = states[::-1].copy()
    kinds = [{}] * (n - 1) + [{"distance_lead": 0.0}]  # the last: other settings
    together = [make_controller("pddpg", role=role, **kw) for kw in kinds]
    alone = [make_controller("pddpg", role=role, **kw) for kw in kinds]
    for step in range(4):
        moved = targets + 0.03 * step  # moving targets: the velocity memory matters
        got = act_all(together, states, moved, list(leaders))
        want = np.array([c.act(s, t, lead) for c, s, t, lead in zip(alone, states, moved, leaders)])
        assert np.array_equal(got, want), step
        states = states + 0.01
    assert all(len(c.stats) == 4 for c in together)
