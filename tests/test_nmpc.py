"""NMPC (Sec. 3.2) with real CasADi solvers: convergence, bounds, fallback, rescue, agreement."""

from __future__ import annotations

import importlib.util
import logging

import numpy as np
import pytest

from fishmj.controllers import controller_from_spec, make_controller, parse_spec
from fishmj.controllers.base import act_all, action_bounds
from fishmj.controllers.nmpc import (
    FOLLOWER_STANDOFF,
    NMPCController,
    NMPCOptions,
    Q,
    crabbed,
    heading_reference,
    standoff_target,
)
from fishmj.controllers.nmpc_condensed import box_qp
from fishmj.dynamics import rollout
from fishmj.errors import InputError
from fishmj.geometry import target_error
from fishmj.plants import make_plant

START = np.array([0.0, 0.0, np.deg2rad(-100.0), 0.0, 0.0, 0.0])  # Sec. 4.2.1 start yaw
TARGET = np.array([4.0, 3.0])


def run(ctrl, plant_name: str, start, target, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """States (steps + 1, 6) and actions (steps, 2) of ``ctrl`` steering one fish to ``target``."""
    plant = make_plant(plant_name)
    states, actions = [plant.reset(np.asarray(start, float))[0]], []
    for _ in range(steps):
        actions.append(ctrl.act(states[-1], target))
        states.append(plant.step(actions[-1])[0])
    return np.array(states), np.array(actions)


def test_converges_to_fixed_target_analytic():
    ctrl = NMPCController(standoff=0)  # the paper's objective: on the point
    states, actions = run(ctrl, "analytic", START, TARGET, 150)
    assert target_error(states[-1], TARGET)[0] < 0.05
    low, high = action_bounds("follower")
    assert np.all(actions >= low) and np.all(actions <= high)
    assert ctrl.summary()["fallbacks"] == 0


@pytest.mark.skipif(
    importlib.util.find_spec("fishmj.plants.mujoco") is None,
    reason="fishmj.plants.mujoco (the MuJoCo plant) is not in this checkout yet",
)
def test_converges_to_fixed_target_mujoco():
    ctrl = NMPCController(standoff=0)
    states, _ = run(ctrl, "mujoco", START, TARGET, 200)
    assert target_error(states[-1], TARGET)[0] < 0.1
    assert ctrl.summary()["fallbacks"] == 0


def test_a_follower_keeps_its_standoff_short_of_the_target():
    """By default a follower holds station ``FOLLOWER_STANDOFF`` short of its point on the line
    of sight (the leader goes onto its waypoints whatever it is given); the reference is that
    point, or the fish's own position when nearer; a negative or NaN standoff is an
    InputError naming it."""
    assert NMPCController(role="leader", standoff=0.5).standoff == 0 and FOLLOWER_STANDOFF > 0
    state = np.array([1.0, 1.0, 0.0, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(standoff_target(state, np.array([4.0, 5.0]), 0.5), [3.7, 4.6])
    np.testing.assert_allclose(standoff_target(state, np.array([1.1, 1.0]), 0.5), [1.0, 1.0])
    follower = NMPCController()
    states, _ = run(follower, "analytic", START, TARGET, 150)
    d = target_error(states[-1], TARGET)[0]
    assert 0.5 * FOLLOWER_STANDOFF < d < 1.5 * FOLLOWER_STANDOFF
    for bad in (-0.1, float("nan")):
        with pytest.raises(InputError, match="standoff"):
            NMPCController(standoff=bad)


def test_the_crab_turns_the_standoff_so_the_fish_points_at_its_target_through_the_water(
    monkeypatch,
):
    """In a persistent cross-current the standoff point turns about the target by the angle
    from the target's ground velocity to its velocity through the water (so a fish there that
    points at the target swims the course it needs); below the persistence gate (the model's
    still-water mismatch, a collision's push), for a still target, or with the crab off (and
    with ``adapt=off``, which has no estimate), it stays on the line of sight."""
    target, behind = np.array([2.0, 2.0]), np.array([1.8, 2.0])  # the fish 0.2 m behind
    velocity, current = np.array([0.2, 0.0]), np.array([0.0, 0.2])  # 45 deg of crab
    turned = crabbed(target, behind, velocity, current, drift=0.2)
    np.testing.assert_allclose(np.hypot(*(turned - target)), 0.2)
    bearing = np.degrees(np.arctan2(*(target - turned)[::-1]))
    np.testing.assert_allclose(bearing, -45.0)  # heading into the current, at the target
    for drift, v in ((0.05, velocity), (0.2, np.zeros(2))):
        np.testing.assert_allclose(crabbed(target, behind, v, current, drift), behind)
    monkeypatch.setenv("FISHMJ_COMPILE", "0")  # adapt=off is another OCP: no C build
    assert NMPCController().crab and not NMPCController(crab=False).crab
    assert not NMPCController(adapt="off").crab and not NMPCController(standoff=0).crab
    assert parse_spec("nmpc+crab=off").build().crab is False


def test_heading_option_sets_qs_heading_weight(monkeypatch):
    """``nmpc+heading=W`` replaces the paper's 0.2 on the heading error in Q, nothing else."""
    monkeypatch.setenv("FISHMJ_COMPILE", "0")  # a new OCP: CasADi's virtual machine, no C build
    ctrl = controller_from_spec("nmpc+heading=2")
    assert ctrl.config.Q == (Q[0], Q[1], 2.0) and NMPCController().config.Q == Q
    states, _ = run(ctrl, "analytic", START, TARGET, 5)
    assert np.all(np.isfinite(states))


def test_solver_bounds_hold_for_the_leader():
    """The leader's 6 N limit is a constraint of the NLP, not only the final clip."""
    ctrl = make_controller("nmpc", role="leader")
    facing = np.array([0.0, 0.0, np.arctan2(3.0, 4.0), 0.0, 0.0, 0.0])
    for _ in range(5):
        ctrl.act(facing, TARGET)
        _, plan = ctrl.predicted()
        assert plan[:, 0].max() <= 6.0 + 1e-8 and plan[:, 0].min() >= -1e-8
        assert np.abs(plan[:, 1]).max() <= 6.0 + 1e-8
    assert plan[:, 0].max() == pytest.approx(6.0)  # far from the target it swims flat out


def test_fast_solver_agrees_with_ipopt():
    state = np.array([0.5, 0.2, 0.3, 0.2, 0.0, 0.1])
    a = {
        name: NMPCController(options=NMPCOptions(solver=name)).act(state, TARGET)
        for name in ("condensed", "ipopt")
    }
    np.testing.assert_allclose(a["condensed"], a["ipopt"], atol=1e-4)


def test_failed_solve_falls_back_to_the_shifted_plan(caplog):
    """A real failure: an overflowing target makes the objective infinite in CasADi."""
    ctrl = NMPCController(options=NMPCOptions(rescue=None))
    state = np.array([0.0, 0.0, 0.5, 0.2, 0.0, 0.0])
    ctrl.act(state, TARGET)
    _, plan = ctrl.predicted()  # already shifted: plan[j] is what step j + 1 would apply
    with caplog.at_level(logging.WARNING, logger="fishmj.controllers.nmpc"):
        applied = [ctrl.act(state, np.array([1e200, 0.0])) for _ in range(ctrl.config.horizon)]
    assert all(st.status.startswith("fallback:") for st in ctrl.stats[1:])
    np.testing.assert_allclose(applied[:-1], np.clip(plan[:-1], ctrl.low, ctrl.high))
    np.testing.assert_array_equal(applied[-1], [0.0, 0.0])  # plan exhausted: coast
    assert ctrl.summary()["fallbacks"] == ctrl.config.horizon
    assert "solve failed" in caplog.text
    ctrl.act(state, TARGET)  # and it recovers
    assert ctrl.stats[-1].status == "ok"


def test_iteration_cap_fails_safely():
    """max_iter=0 makes every solve fail: the loop keeps running with the safe action."""
    ctrl = NMPCController(options=NMPCOptions(max_iter=0, rescue=None))
    _, actions = run(ctrl, "analytic", START, TARGET, 3)
    np.testing.assert_array_equal(actions, 0.0)
    assert ctrl.summary()["fallbacks"] == 3


def test_cold_start_behind_reaches_the_target():
    """From rest with the target straight behind, every solve succeeds and the fish turns
    round to it."""
    ctrl = NMPCController(standoff=0)
    states, _ = run(ctrl, "analytic", np.zeros(6), np.array([-2.0, 0.0]), 150)
    assert all(st.status == "ok" for st in ctrl.stats)
    assert target_error(states[-1], np.array([-2.0, 0.0]))[0] < 0.05


def test_nan_state_raises():
    with pytest.raises(InputError, match="state"):
        NMPCController().act(np.array([np.nan, 0, 0, 0, 0, 0]), TARGET)


def test_unknown_solver_is_an_input_error():
    with pytest.raises(InputError, match="solver"):
        NMPCOptions(solver="nope")


def test_heading_reference_unwraps_near_current_heading():
    state = np.array([0.0, 0.0, 4 * np.pi + 3.0, 0, 0, 0])
    ref = heading_reference(state, np.array([-1.0, -0.1]))  # bearing ~ -pi + 0.1
    assert abs(ref - state[2]) <= np.pi
    assert np.isclose(np.remainder(ref - np.arctan2(-0.1, -1.0), 2 * np.pi), 0.0)


def test_followers_share_one_solver_and_keep_their_own_plans():
    group = [make_controller("nmpc", standoff=0) for _ in range(3)]
    assert len({id(c._solver) for c in group}) == 1
    plant = make_plant("analytic", n_fish=3)
    states = plant.reset(np.array([[0, 0, 0, 0, 0, 0], [1, 0, 1, 0, 0, 0], [0, 1, 2, 0, 0, 0.0]]))
    targets = np.array([[3.0, 0.0], [1.0, 3.0], [-2.0, 1.0]])
    for _ in range(120):
        states = plant.step(act_all(group, states, targets))
    assert np.all(target_error(states, targets)[0] < 0.05)
    assert all(len(c.stats) == 120 for c in group)


def test_target_velocity_is_a_finite_difference_reset_by_jumps():
    """What ``crab`` reads of the target's motion."""
    c = NMPCController()
    c.act(np.array([1.0, 1.0, 0.0, 0.2, 0.0, 0.0]), np.array([3.0, 1.0]))
    np.testing.assert_allclose(c._target_velocity(np.array([3.02, 1.01])), [0.2, 0.1])
    np.testing.assert_allclose(c._target_velocity(np.array([6.0, 6.0])), [0.0, 0.0])


def test_condensed_is_the_default_and_matches_ipopt_in_closed_loop():
    """The condensed Newton solver (compiled when a compiler is present) follows IPOPT's
    closed loop, from the paper's start, without rescues."""
    runs = {
        name: run(NMPCController(options=NMPCOptions(solver=name)), "analytic", START, TARGET, 120)
        for name in ("condensed", "ipopt")
    }
    (s_c, a_c), (s_ip, a_ip) = runs["condensed"], runs["ipopt"]
    assert NMPCController().solver_name == "condensed"
    assert np.max(np.abs(a_c - a_ip)) < 1e-3
    assert np.max(np.hypot(*(s_c[:, :2] - s_ip[:, :2]).T)) < 1e-3


def test_condensed_plan_is_the_multiple_shooting_solution():
    """Its plan has zero shooting gaps, actions in bounds, and IPOPT's optimum."""
    state = np.array([0.5, 0.2, 0.3, 0.2, 0.0, 0.1])
    plans = {}
    for name in ("condensed", "ipopt"):
        ctrl = NMPCController(options=NMPCOptions(solver=name))
        ctrl.act(state, TARGET)
        plans[name] = ctrl._w  # shifted
    np.testing.assert_allclose(plans["condensed"], plans["ipopt"], atol=1e-4)
    ctrl = NMPCController()
    ctrl.act(state, TARGET)
    xs, us = ctrl.predicted()
    np.testing.assert_allclose(xs[1:-1], rollout(xs[0], us[:-1])[1:], atol=1e-9)
    assert np.all(us >= ctrl.low - 1e-12) and np.all(us <= ctrl.high + 1e-12)


def test_condensed_without_compiler_gives_the_same_numbers(monkeypatch):
    """compile=False and FISHMJ_COMPILE=0 fall back to CasADi's virtual machine, same plan."""
    monkeypatch.setenv("FISHMJ_COMPILE", "0")
    state = np.array([0.5, 0.2, 0.3, 0.2, 0.0, 0.1])
    plain = NMPCController(options=NMPCOptions(compile=None))
    assert all(f.fn.class_name() != "External" for f in plain._solver.functions)
    monkeypatch.delenv("FISHMJ_COMPILE")
    vm = NMPCController(options=NMPCOptions(compile=False))
    assert all(f.fn.class_name() != "External" for f in vm._solver.functions)
    built = NMPCController()
    a_plain, a_vm, a_built = (c.act(state, TARGET) for c in (plain, vm, built))
    np.testing.assert_allclose(a_plain, a_vm, atol=1e-12)
    np.testing.assert_allclose(a_built, a_vm, atol=1e-9)


def test_condensed_cold_start_behind_needs_no_rescue():
    """Where the SQP stalls (test above), the eigenvalue-modified Newton steps converge."""
    ctrl = NMPCController(standoff=0)
    states, _ = run(ctrl, "analytic", np.zeros(6), np.array([-2.0, 0.0]), 150)
    assert all(st.status == "ok" for st in ctrl.stats)
    assert target_error(states[-1], np.array([-2.0, 0.0]))[0] < 0.05


def test_box_qp_matches_a_reference_solution():
    """The active-set box QP against projected gradient descent run to convergence."""
    rng = np.random.default_rng(0)
    m = rng.normal(size=(8, 8))
    H, g = m @ m.T + 0.1 * np.eye(8), rng.normal(size=8) * 5
    lo, hi = -np.ones(8), np.ones(8)
    d, lam, upper, lower = box_qp(H, g, lo, hi, np.zeros(8, bool), np.zeros(8, bool))
    x, step = np.zeros(8), 0.5 / np.linalg.norm(H, 2)  # the step's SVD once, not per iteration
    for _ in range(20000):
        x = np.clip(x - step * (H @ x + g), lo, hi)
    np.testing.assert_allclose(d, x, atol=1e-8)
    np.testing.assert_allclose(H @ d + g + lam, 0.0, atol=1e-10)
    assert np.all(lam[upper] >= 0) and np.all(lam[lower] <= 0)


def test_codegen_falls_back_to_portable_flags(monkeypatch, tmp_path):
    """A compiler that refuses the processor-specific flag still builds the portable library."""
    import casadi as ca

    from fishmj.controllers import codegen

    if codegen.compiler() is None:
        pytest.skip("no C compiler")
    monkeypatch.setenv("FISHMJ_CACHE", str(tmp_path))
    x = ca.SX.sym("x", 2)
    fn = ca.Function("fishmj_test_sq", [x], [x * x])
    monkeypatch.setattr(codegen, "NATIVE", ("-fno-such-flag-for-fishmj",))
    (built,) = codegen.maybe_compiled((fn,), True)
    assert built.class_name() == "External"
    np.testing.assert_allclose(codegen.Buffered(built)(np.array([2.0, 3.0]))[0].ravel(), [4, 9])
    assert len(list(tmp_path.glob("fishmj_test_sq-*.so"))) == 1


def test_box_qp_with_an_indefinite_hessian():
    """Indefinite H: a local minimum where H is positive definite on the free variables of the
    solution (the exact SQP step), None where a free block it meets is not."""
    H = np.diag([2.0, -1.0, 3.0])
    H[0, 2] = H[2, 0] = 0.5
    g = np.array([1.0, -0.5, -2.0])
    lo, hi = -np.ones(3), np.ones(3)
    upper = np.array([False, True, False])  # the negative-curvature variable at its bound
    d, lam, up, low = box_qp(H, g, lo, hi, upper, np.zeros(3, bool))
    free = ~(up | low)
    assert not free[1] and np.all(np.linalg.eigvalsh(H[np.ix_(free, free)]) > 0)
    np.testing.assert_allclose(H @ d + g + lam, 0.0, atol=1e-12)
    assert np.all(lam[up] >= 0) and np.all(lam[low] <= 0) and np.all(lam[free] == 0)
    for e in np.eye(3)[free]:  # no better point along the free directions
        for t in (-1e-3, 1e-3):
            q = lambda x: 0.5 * x @ H @ x + g @ x  # noqa: E731
            assert q(d + t * e) >= q(d)
    assert box_qp(H, g, lo, hi, np.zeros(3, bool), np.zeros(3, bool)) is None


def test_condensed_agrees_with_ipopt_after_target_switches():
    """Target switches (indefinite Hessians, most actions on bounds): the exact SQP steps
    converge in few iterations to IPOPT's closed loop."""
    targets = [np.array([4.0, 3.0]), np.array([1.0, 5.0]), np.array([5.0, 0.0])]
    runs = {}
    for name in ("condensed", "ipopt"):
        ctrl, plant = NMPCController(options=NMPCOptions(solver=name)), make_plant("analytic")
        states, actions = [plant.reset(START)[0]], []
        for k in range(90):
            actions.append(ctrl.act(states[-1], targets[k // 30]))
            states.append(plant.step(actions[-1])[0])
        runs[name] = np.array(states), np.array(actions), ctrl
    (s_c, a_c, c), (s_ip, a_ip, _) = runs["condensed"], runs["ipopt"]
    assert np.max(np.hypot(*(s_c[:, :2] - s_ip[:, :2]).T)) < 1e-3
    assert np.max(np.abs(a_c - a_ip)) < 1e-2
    assert all(st.status == "ok" for st in c.stats)
    assert max(st.iterations for st in c.stats[30:]) <= 3  # after the switches (was 6)
