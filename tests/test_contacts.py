"""Fish contacts resolve in the swimming plane, gently, and meet the added mass (issue 13)."""

from __future__ import annotations

import numpy as np
import pytest

from fishmj.params import TABLE1
from fishmj.plants.mujoco import MujocoPlant

TOP_SPEED = 0.465  # m/s, steady surge of the analytic model at 8 N
PLANTS = [False, True]  # exact


def overlap(plant: MujocoPlant) -> float:
    """Deepest fish-fish penetration (m, >= 0) of the current contacts."""
    dist = plant.data.contact.dist[: plant.data.ncon]
    return float(max(0.0, -dist.min())) if len(dist) else 0.0


def glide(plant: MujocoPlant, init, seconds: float) -> tuple[np.ndarray, list[float]]:
    """States (T, n, 6) and overlaps of ``seconds`` of thrust-off gliding from ``init``."""
    plant.reset(np.asarray(init, dtype=float))
    states, overlaps = [], []
    for _ in range(round(seconds / plant.dt)):
        states.append(plant.step(np.zeros((plant.n_fish, 2))))
        overlaps.append(overlap(plant))
    return np.array(states), overlaps


def momentum(states: np.ndarray) -> np.ndarray:
    """World-frame sum of R diag(m11, m22) (u, v) over the fish, per time step (T, 2)."""
    c, s = np.cos(states[..., 2]), np.sin(states[..., 2])
    pu, pv = TABLE1.m11 * states[..., 3], TABLE1.m22 * states[..., 4]
    return np.stack([(c * pu - s * pv).sum(-1), (s * pu + c * pv).sum(-1)], axis=-1)


@pytest.mark.parametrize("exact", PLANTS)
@pytest.mark.parametrize("angle_deg", [45, 90])
def test_crossed_fish_separate_within_5s_below_top_speed(exact, angle_deg):
    init = [[4, 4, 0, 0, 0, 0], [4, 4, np.radians(angle_deg), 0, 0, 0]]
    states, overlaps = glide(MujocoPlant(2, exact=exact), init, 5.0)
    assert overlaps[0] > 0.1  # they started deep inside each other
    assert 0.0 in overlaps  # apart within 5 s
    assert max(overlaps[overlaps.index(0.0) :]) < 0.01  # at most grazing afterwards
    assert np.hypot(states[..., 3], states[..., 4]).max() < 1.2 * TOP_SPEED


@pytest.mark.parametrize("angle_deg", [0, 45, 90])
def test_contact_normals_of_overlapping_fish_lie_in_the_plane(angle_deg):
    plant = MujocoPlant(2)
    plant.reset(np.array([[4, 4, 0, 0, 0, 0], [4.02, 4.03, np.radians(angle_deg), 0, 0, 0]]))
    normals = plant.data.contact.frame[: plant.data.ncon, :3]
    assert len(normals) and np.abs(normals[:, 2]).max() < 1e-2  # (EPA tolerance; the old
    # horizontal capsules gave (0, 0, 1) for crossed fish)


@pytest.mark.parametrize("exact", PLANTS)
def test_side_by_side_overlap_ejects_gently(exact):
    init = [[4, 4, 0, 0, 0, 0], [4, 4.05, 0, 0, 0, 0]]  # 0.09 m overlap
    states, overlaps = glide(MujocoPlant(2, exact=exact), init, 3.0)
    assert overlaps[-1] == 0.0
    assert np.hypot(states[..., 3], states[..., 4]).max() < 1.2 * TOP_SPEED


@pytest.mark.parametrize(
    "exact, init",
    [
        (False, [[4, 3.5, np.pi / 2, 0.3, 0, 0], [4, 4, 0, 0, 0, 0]]),  # nose into a flank
        (True, [[4, 3.5, np.pi / 2, 0.3, 0, 0], [4, 4, 0, 0, 0, 0]]),
        (True, [[3.5, 3.9, 0.3, 0.3, 0, 0], [4, 4, 0, 0, 0, 0]]),  # glancing, both spin
    ],
)
def test_collision_with_thrust_off_conserves_added_mass_momentum(exact, init):
    """Drag off: only the contact acts, and it meets m11 in surge and m22 in sway. (The
    calibrated plant's lift and Magnus forces do not conserve this momentum once fish turn,
    so it is checked on the straight collision only.)"""
    knobs = {"damping_scale": 1e-9} | ({} if exact else {"drag_scale": 0.0})
    states, overlaps = glide(MujocoPlant(2, exact=exact, **knobs), init, 4.0)
    assert max(overlaps) > 0.0  # they did collide
    assert np.abs(states[-1, 1, 3:5]).max() > 0.05  # and the struck fish moves
    p = momentum(states)
    p0 = momentum(np.asarray(init, dtype=float)[None])[0]
    assert np.abs(p - p0).max() / np.hypot(*p0) < 0.02


@pytest.mark.parametrize("exact", PLANTS)
def test_without_fish_contacts_fish_pass_through_each_other_but_not_a_solid_wall(exact):
    """fish_contacts=False: head-on at full thrust, each fish swims as if alone; with solid
    walls a fish still stops at the east wall."""
    init = np.array([[3.0, 4.0, 0.0, 0.3, 0.0, 0.0], [5.0, 4.0, np.pi, 0.3, 0.0, 0.0]])
    push = np.tile([8.0, 0.0], (2, 1))
    ghosts = MujocoPlant(2, exact=exact, fish_contacts=False, walls=True)
    alone = MujocoPlant(1, exact=exact, walls=True)
    ghosts.reset(init)
    alone.reset(init[:1])
    for _ in range(40):  # 4 s: they meet at ~1.5 s
        pair = ghosts.step(push)
        assert ghosts.data.ncon == 0
        np.testing.assert_allclose(pair[0], alone.step(push[:1])[0], atol=1e-9)
    wall = MujocoPlant(1, exact=exact, fish_contacts=False, walls=True)
    wall.reset(np.array([[7.0, 4.0, 0.0, 0.3, 0.0, 0.0]]))
    x = [wall.step(push[:1])[0, 0] for _ in range(50)]
    assert wall.data.ncon > 0 and max(x) < 8.0  # the nose-to-centre half length is 0.30 m
