"""``+adapt``: the model in a water current (every backend, still water bit for bit), the online
estimator of the current and the mass scale, ``nmpc+adapt`` / ``pddpg+adapt`` (and ``=full``)
through the spec grammar and the CLI, and PDDPG's aim in the water."""

import json

import casadi as ca
import numpy as np
import pytest
import torch
from scipy.integrate import solve_ivp

from fishmj.cli import main
from fishmj.controllers import controller_from_spec, parse_spec
from fishmj.controllers.adapt import OnlineEstimator
from fishmj.controllers.nmpc import NMPCController, NMPCOptions
from fishmj.controllers.pddpg.observation import upstream_target
from fishmj.dynamics import rk4_hold, rk4_step
from fishmj.errors import InputError
from fishmj.params import TABLE1 as P

STATE = np.array([0.1, -0.2, 0.7, 0.3, 0.05, 0.4])
ACTION = np.array([5.0, 1.0])
CURRENT = (0.2, -0.1)


@pytest.fixture(autouse=True)
def _no_gcc(monkeypatch):
    """The adapted OCP has its own C code; compiling it takes ~60 s of gcc on these cores, so
    the tests here run it in CasADi's virtual machine (tests/test_nmpc.py covers the compiled
    path of the default OCP)."""
    monkeypatch.setenv("FISHMJ_COMPILE", "0")


def ground_ode(current):
    """The fish in a current written the other way round: ground velocities throughout, the
    water's terms added to eqs (5)-(7) (an independent reference of the module's formulation)."""
    cx, cy = current

    def f(_t, z):
        _, _, phi, u, v, r = z
        co, sn = np.cos(phi), np.sin(phi)
        cu, cv = cx * co + cy * sn, -cx * sn + cy * co
        ur, vr = u - cu, v - cv
        du = (ACTION[0] + P.m22 * vr * r - P.d11 * ur) / P.m11
        dv = (-P.m11 * ur * r - P.d22 * vr) / P.m22
        dr = (ACTION[1] + (P.m11 - P.m22) * ur * vr - P.d33 * r) / P.m33
        return [u * co - v * sn, u * sn + v * co, r, du + r * cv, dv - r * cu, dr]

    return f


def test_still_water_is_the_old_model_bit_for_bit():
    batch = np.random.default_rng(0).normal(size=(20, 6))
    for state in (STATE, batch[:3], batch):
        for still in ((0, 0), np.zeros(2), (0.0, 0.0)):
            assert np.array_equal(
                rk4_hold(state, ACTION, 5, current=still), rk4_hold(state, ACTION, 5)
            )
            assert np.array_equal(rk4_step(state, ACTION, current=still), rk4_step(state, ACTION))
    t = torch.tensor(batch)
    assert torch.equal(rk4_hold(t, ACTION, 3, current=torch.zeros(2)), rk4_hold(t, ACTION, 3))


def test_a_current_matches_the_ground_velocity_reference_on_every_backend():
    ref = solve_ivp(ground_ode(CURRENT), (0, 1.0), STATE, rtol=1e-12, atol=1e-12).y[:, -1]
    got = rk4_hold(STATE, ACTION, 10, current=CURRENT)
    assert np.abs(got - ref).max() < 2e-6  # RK4's error at dt = 0.1
    assert np.abs(got - rk4_hold(STATE, ACTION, 10)).max() > 0.1  # the water moved it
    batch = np.tile(STATE, (12, 1))
    assert np.allclose(rk4_hold(batch, ACTION, 10, current=np.tile(CURRENT, (12, 1))), got)
    t = rk4_hold(torch.tensor(batch), torch.tensor(ACTION), 10, current=torch.tensor(CURRENT))
    assert np.allclose(t.numpy(), got, atol=1e-12)
    x, c = ca.SX.sym("x", 6), ca.SX.sym("c", 2)
    held = ca.Function("h", [x, c], [rk4_hold(x, ca.DM(ACTION), 10, current=c)])
    assert np.allclose(np.asarray(held(STATE, CURRENT)).ravel(), got, atol=1e-12)
    looped = STATE
    for _ in range(10):
        looped = rk4_step(looped, ACTION, current=CURRENT)
    assert np.allclose(looped, got, atol=1e-12)


def run_estimator(current, noise, periods=80, seed=0, mass=None):
    """The estimator after ``periods`` of the analytic fish in ``current`` under varying thrust
    and moment (with ``mass``, the fish's inertias that many times Table 1's, and the mass
    scale estimated too)."""
    rng = np.random.default_rng(seed)
    est, s = OnlineEstimator(mass=mass is not None), np.zeros(6)
    params = P if mass is None else P.scaled(mass=mass)
    for k in range(periods):
        est.observe(s + noise * rng.standard_normal(6))
        a = np.array([4 + 2 * np.sin(0.3 * k), 2 * np.sin(0.5 * k)])
        est.applied(a)
        s = rk4_step(s, a, params, current=current)
    return est


@pytest.mark.parametrize("current", [(0.2, 0.0), (0.0, -0.2), (-0.15, 0.1)])
@pytest.mark.parametrize("noise", [0.0, 0.01])
def test_the_estimator_recovers_a_known_current(current, noise):
    tolerance = 0.025 if noise else 0.01  # m/s; the prior pulls it 1-3 % towards zero
    assert np.abs(run_estimator(current, noise).current - current).max() < tolerance


@pytest.mark.parametrize("mass", [1.3, 0.7])
@pytest.mark.parametrize("noise", [0.0, 0.01])
def test_the_estimator_recovers_a_known_current_and_mass_scale(mass, noise):
    est = run_estimator(CURRENT, noise, mass=mass)
    assert np.abs(est.current - CURRENT).max() < (0.02 if noise else 0.01)
    assert abs(est.mass_scale - mass) < 0.02 * mass
    assert est.params == P.scaled(mass=est.mass_scale)
    still = run_estimator((0.0, 0.0), 0.0, mass=1.0)
    assert np.abs(still.current).max() < 1e-9 and abs(still.mass_scale - 1) < 1e-9


def test_the_estimator_stays_at_zero_in_still_water_and_round_trips_its_memory():
    est = run_estimator((0.0, 0.0), 0.0)
    assert np.abs(est.current).max() < 1e-9
    moved = run_estimator(CURRENT, 0.0, periods=10)
    back = OnlineEstimator()
    back.restore(moved.memory())
    assert np.array_equal(back.current, moved.current)
    assert np.array_equal(back.memory(), moved.memory(), equal_nan=True)
    with pytest.raises(InputError, match="adapt memory"):
        back.restore(np.zeros(3))
    moved = run_estimator(CURRENT, 0.0, periods=10, mass=1.3)
    back = OnlineEstimator(mass=True)
    back.restore(moved.memory())
    assert moved.memory().size == 17 and back.mass_scale == moved.mass_scale
    assert np.array_equal(back.memory(), moved.memory(), equal_nan=True)


def test_nmpc_adapt_plans_in_the_estimated_current():
    ctrl = NMPCController(options=NMPCOptions(adapt=True, compile=False, rescue=None))
    ctrl.estimator.theta = np.array([0.1, -0.2])
    ctrl.act(STATE, np.array([2.0, 1.0]))
    X, U = ctrl.predicted()
    assert np.abs(X[1] - rk4_step(X[0], U[0], current=ctrl.estimator.current)).max() < 1e-9
    assert np.abs(X[1] - rk4_step(X[0], U[0])).max() > 1e-3
    assert ctrl.config.n_p == NMPCController(adapt="off").config.n_p + 2


def test_nmpc_adapt_full_plans_with_the_estimated_mass_scale():
    ctrl = controller_from_spec("nmpc+adapt=full")
    ctrl.estimator.theta = np.array([0.1, -0.2, np.log(1.3)])
    ctrl.act(STATE, np.array([2.0, 1.0]))
    X, U = ctrl.predicted()
    heavy = rk4_step(X[0], U[0], ctrl.model_params(), current=(0.1, -0.2))
    assert ctrl.model_params() == P.scaled(mass=1.3)
    assert np.abs(X[1] - heavy).max() < 1e-9
    assert np.abs(X[1] - rk4_step(X[0], U[0], current=(0.1, -0.2))).max() > 1e-4
    assert ctrl.config.n_p == NMPCController(adapt="off").config.n_p + 3


def test_upstream_target_heads_so_that_the_water_carries_the_fish_onto_its_line():
    states = np.array([[1.0, 1.0, 0.3, 0.2, 0.0, 0.0], [4.0, 2.0, 2.0, 0.1, 0.0, 0.0]])
    targets = np.array([[5.0, 1.0], [4.0, 6.0]])
    current = np.array([[0.0, 0.2], [0.15, -0.1]])
    aim = upstream_target(states, targets, current, 0.35, horizon=np.inf)
    assert np.allclose(np.hypot(*(aim - states[:, :2]).T), np.hypot(*(targets - states[:, :2]).T))
    heading = (aim - states[:, :2]) / np.hypot(*(aim - states[:, :2]).T)[:, None]
    ground = 0.35 * heading + current  # through the water at 0.35 m/s, carried by c
    line = targets - states[:, :2]
    assert np.allclose(ground[:, 0] * line[:, 1] - ground[:, 1] * line[:, 0], 0, atol=1e-12)
    assert np.all(np.sum(ground * line, axis=1) > 0)
    assert np.allclose(upstream_target(states, targets, np.zeros((2, 2)), 0.35), targets)
    capped = upstream_target(states, targets, current, 0.35, horizon=1.0)
    assert np.all(np.abs(capped - targets).sum(1) < np.abs(aim - targets).sum(1))
    near = states[:, :2] + 0.3 * (targets - states[:, :2]) / 4.0  # 0.3 m ahead: no aim
    assert np.array_equal(upstream_target(states, near, current, 0.35), near)
    mid = states[:, :2] + 1.5 * (targets - states[:, :2]) / 4.0  # 1.5 m: half the aim
    half = upstream_target(states, mid, current, 0.35)
    full = upstream_target(states, mid, current, 0.35, fade=(0.0, 1e-9))
    assert np.allclose(half - mid, 0.5 * (full - mid))


def test_adapt_is_an_option_of_nmpc_and_pddpg_only():
    """Each controller's bare ``+adapt`` is its default: the current for NMPC, the current and
    the mass scale for PDDPG (docs/choices.md)."""
    assert controller_from_spec("nmpc+adapt=off").estimator is None
    assert controller_from_spec("pddpg+adapt=off").estimator is None
    assert controller_from_spec("nmpc").estimator.n == 2
    assert controller_from_spec("pddpg").estimator.n == 3
    for text, mode, n, other, m in (
        ("nmpc", "current", 2, "full", 3),
        ("pddpg", "full", 3, "current", 2),
    ):
        bare = text + "+adapt"
        assert controller_from_spec(bare).estimator.n == n
        assert str(parse_spec(bare + "=on")) == str(parse_spec(f"{bare}={mode}")) == bare
        assert controller_from_spec(f"{bare}={other}").estimator.n == m
        assert str(parse_spec(f"{bare}={other}")) == f"{bare}={other}"
    assert str(parse_spec("pddpg+adapt=off")) == "pddpg+adapt=off"
    with pytest.raises(InputError, match="los has no option 'adapt'"):
        parse_spec("los+adapt")
    with pytest.raises(InputError, match=r"\+adapt expects current or full or off"):
        parse_spec("nmpc+adapt=2")
    assert controller_from_spec("pddpg+adapt=current").memory().size == 7 + 13
    assert controller_from_spec("pddpg").memory().size == 7 + 17


@pytest.mark.parametrize("spec", ["nmpc+adapt", "pddpg+adapt", "pddpg+adapt=current"])
def test_adapt_runs_through_the_cli(spec, capsys, monkeypatch):
    argv = ["run", "school/square", "--controller", spec, "--plant", "mujoco"]
    argv += ["--plant-arg", "current=0.2,0", "--task-arg", "time_limit=3", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out.splitlines()[-1])
    assert [f["controller"] for f in out["followers"]] == [spec, spec]
