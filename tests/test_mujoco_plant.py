"""The MuJoCo plants behind the shared plant interface: the twin is eqs (2)-(7), a school is N
independent fish unless they touch, and the mismatch knobs do what they say."""

from __future__ import annotations

import numpy as np
import pytest

from fishmj.errors import InputError
from fishmj.plants import make_plant
from fishmj.plants.analytic import AnalyticPlant
from fishmj.plants.mujoco import MujocoPlant

RNG_LIMITS = ([0.0, -6.0], [8.0, 6.0])


def random_actions(n_steps: int, n_fish: int = 1, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(*RNG_LIMITS, size=(n_steps, n_fish, 2))


def run(plant, init, actions) -> np.ndarray:
    plant.reset(init)
    return np.array([plant.step(a) for a in actions])


def test_exact_twin_tracks_the_analytic_model_over_300_random_actions():
    init = np.array([[4.0, 4.0, 0.3, 0.1, 0.0, 0.0]])
    actions = random_actions(300)
    twin = make_plant("mujoco-exact")
    got = run(twin, init, actions)
    paper = run(make_plant("analytic"), init, actions)
    assert np.abs(got[..., :2] - paper[..., :2]).max() < 0.01
    assert np.degrees(np.abs(got[..., 2] - paper[..., 2]).max()) < 0.5
    same_steps = run(AnalyticPlant(substeps=twin.substeps), init, actions)
    assert np.abs(got - same_steps).max() < 1e-6


@pytest.mark.parametrize("exact", [False, True])
def test_a_school_of_8_is_8_independent_fish_when_apart(exact):
    xy = [(1.0 + 2.0 * (i % 4), 2.0 + 4.0 * (i // 4)) for i in range(8)]
    init = np.array([[x, y, 0.5 * i, 0.1, 0.0, 0.0] for i, (x, y) in enumerate(xy)])
    actions = random_actions(40, 8, seed=3) * [0.5, 0.3]  # gentle: the fish stay apart
    school = run(MujocoPlant(8, exact=exact), init, actions)
    for i in (0, 5):
        alone = run(MujocoPlant(1, exact=exact), init[i], actions[:, i : i + 1])
        np.testing.assert_allclose(school[:, i], alone[:, 0], atol=1e-9)


def test_fish_that_touch_push_each_other():
    """Head-on at full thrust: they stop each other nose to nose (hulls never more than 3 cm
    into each other), then slide past, frictionless, and swim on."""
    init = np.array([[3.0, 4.0, 0.0, 0.3, 0.0, 0.0], [5.0, 4.0, np.pi, 0.3, 0.0, 0.0]])
    plant = MujocoPlant(2)
    plant.reset(init)
    pair, overlap = [], []
    for _ in range(40):
        pair.append(plant.step(np.tile([8.0, 0.0], (2, 1))))
        dist = plant.data.contact.dist[: plant.data.ncon]
        overlap.append(-dist.min() if len(dist) else 0.0)
    pair = np.array(pair)
    alone = run(MujocoPlant(1), init[0], np.tile([8.0, 0.0], (40, 1, 1)))
    assert pair[:, 0, 3].min() < 0.05 < alone[:, 0, 3].min()  # stopped by the other fish
    assert max(overlap) < 0.03


def test_delay_lag_noise_and_current():
    init = np.array([[4.0, 4.0, 0.0, 0.0, 0.0, 0.0]])
    push = np.tile([8.0, 0.0], (5, 1, 1))
    base = run(MujocoPlant(), init, push)
    delayed = run(MujocoPlant(delay_steps=2), init, push)
    np.testing.assert_allclose(delayed[1, 0, :2], init[0, :2], atol=1e-12)  # nothing acts yet
    np.testing.assert_allclose(delayed[2:, 0, 3], base[:3, 0, 3], atol=1e-12)
    lagged = run(MujocoPlant(tau_s=0.3), init, push)
    assert 0 < lagged[0, 0, 3] < 0.5 * base[0, 0, 3]
    drifting = run(MujocoPlant(current=(0.0, 0.2)), init, np.zeros((30, 1, 2)))
    assert drifting[-1, 0, 1] > 4.2  # carried north by the current
    a, b = (MujocoPlant(noise_std=0.01, seed=7) for _ in range(2))
    obs_a, obs_b = a.observe(), b.observe()
    np.testing.assert_array_equal(obs_a, obs_b)
    assert 0 < np.abs(obs_a - a.state).max() < 0.1


@pytest.mark.parametrize("exact", [False, True])
def test_gain_and_asymmetric_damping_knobs_act_in_their_direction(exact):
    """A thrust gain > 1 swims faster, a moment gain < 1 turns slower, and the asymmetric yaw
    damping slows only the turns to its side (the other side bit for bit as without it)."""
    init = np.array([[4.0, 4.0, 0.0, 0.0, 0.0, 0.0]])

    def last(action, **knobs):
        return run(MujocoPlant(exact=exact, **knobs), init, np.tile(action, (10, 1, 1)))[-1, 0]

    port, starboard = last([8.0, 3.0]), last([8.0, -3.0])
    assert last([8.0, 3.0], thrust_gain=1.2)[3] > 1.1 * port[3]
    assert 0 < last([8.0, 3.0], moment_gain=0.5)[5] < 0.6 * port[5]
    for side, (slowed, free) in ((1.0, (port, starboard)), (-1.0, (starboard, port))):
        damped = last([8.0, 3.0 * side], yaw_damping_asym=side)
        assert 0 < damped[5] / slowed[5] < 0.9
        np.testing.assert_array_equal(last([8.0, -3.0 * side], yaw_damping_asym=side), free)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"mass_scale": 0.0}, "mass_scale"),
        ({"damping_scale": float("nan")}, "damping_scale"),
        ({"drag_scale": -1.0}, "drag_scale"),
        ({"current": (0.1,)}, "current"),
        ({"tau_s": -0.1}, "tau_s"),
        ({"thrust_gain": 0.0}, "thrust_gain"),
        ({"moment_gain": -1.0}, "moment_gain"),
        ({"yaw_damping_asym": float("inf")}, "yaw_damping_asym"),
        ({"tail_hz": "fast"}, "tail_hz"),
        ({"tail_amp": 2.0}, "tail_amp"),
        ({"walls": "yes"}, "walls"),
        ({"fish_contacts": 0}, "fish_contacts"),
        ({"delay_steps": 1.5}, "delay_steps"),
        ({"noise_std": (0.1, 0.2)}, "noise_std"),
        ({"bogus": 1}, "bogus"),
        ({"exact": True, "current": (0.1, 0.0)}, "current"),
    ],
)
def test_bad_knobs_are_input_errors_naming_the_knob(kwargs, name):
    with pytest.raises(InputError, match=name):
        MujocoPlant(**kwargs)


def test_plant_interface_shapes_and_time():
    plant = make_plant("mujoco", n_fish=2)
    assert plant.state.shape == (2, 6)
    plant.reset(np.array([[2.0, 2.0, 0, 0, 0, 0], [6.0, 6.0, 0, 0, 0, 0]]))
    plant.step(np.zeros((2, 2)))
    assert plant.time == pytest.approx(0.1)
    with pytest.raises(InputError, match="actions"):
        plant.step(np.zeros((1, 2)))
