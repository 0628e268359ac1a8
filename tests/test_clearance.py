"""The follow episodes' clearance penalty: the body overlap by hand, its MJCF source, and the
cost it takes from a real follow step."""

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import torch

from fishmj.errors import InputError
from fishmj.pddpg.clearance import BODY_HALF, MARGIN, overlap
from fishmj.pddpg.config import TrainConfig, follower_defaults
from fishmj.pddpg.follow_env import FollowEnv
from fishmj.resources import data_path

LEADER = np.array([0.0, 0.0, 0.0])
HALF_WIDTH = BODY_HALF[1]


@pytest.mark.parametrize(
    ("pose", "want"),
    [
        ((5.0, 5.0, 0.0), 0.0),  # far apart
        ((0.0, 0.0, 0.0), 1.0),  # one through the other
        ((0.0, 2 * HALF_WIDTH + MARGIN, 0.0), 0.0),  # side by side, MARGIN apart
        ((0.0, 2 * HALF_WIDTH, 0.0), 1 - 2 * HALF_WIDTH / (2 * HALF_WIDTH + MARGIN)),  # touching
        ((2 * BODY_HALF[0], 0.0, 0.0), 1 - BODY_HALF[0] / (BODY_HALF[0] + HALF_WIDTH + MARGIN)),
    ],
)
def test_overlap_by_hand(pose, want):
    got = overlap(np.array(pose), LEADER)
    assert got == pytest.approx(want) and overlap(LEADER, np.array(pose)) == pytest.approx(got)


def test_overlap_is_per_row_and_symmetric_for_turned_fish():
    a = np.array([[0.3, 0.33, math.radians(-113)], [4.0, 4.0, 1.0]])
    b = np.array([[0.0, 0.0, 0.0], [4.0, 4.5, 0.0]])
    got = overlap(a, b)
    assert got.shape == (2,) and 0 < got[0] < 1 and got[1] == 0.0
    np.testing.assert_allclose(got, overlap(b, a))
    np.testing.assert_allclose(got, [overlap(a[i], b[i]) for i in range(2)])


def test_body_is_the_mjcf_collision_section():
    root = ET.parse(data_path("models", "fish.xml")).getroot()
    geom = next(g for g in root.iter("geom") if g.get("name") == "collision")
    assert tuple(float(v) for v in geom.get("size").split()[:2]) == BODY_HALF


def test_a_follow_step_pays_the_overlap_with_its_leader():
    """The same follow step with and without the penalty: the rewards differ by exactly
    clearance_penalty x overlap(follower, leader) after the step, real and stored alike."""
    base = dict(follower_defaults(), task="follow", terminate_on_success=False, plant="analytic")
    steps = []
    for c in (0.0, 7.0):
        cfg = TrainConfig(**base, clearance_penalty=c)
        env = FollowEnv(cfg, [torch.Generator().manual_seed(5)])
        env.plants[0].reset(np.array([*env.leaders[0, :2] + [0.05, 0.0], 0.0, 0.2, 0.0, 0.0]))
        steps.append((env.step(np.array([[0.2, 0.0]])), env))
    (free, _), (paid, env) = steps
    cost = 7.0 * overlap(env.states()[0], env.leaders[0])
    assert cost > 0.5  # it starts inside the leader
    assert paid["reward"][0] == pytest.approx(free["reward"][0] - cost)
    assert paid["real_reward"][0] == pytest.approx(free["real_reward"][0] - cost)
    with pytest.raises(InputError, match="clearance_penalty"):
        TrainConfig(clearance_penalty=1.0)  # fix-point episodes have no leader
    with pytest.raises(InputError, match="clearance_penalty"):
        TrainConfig(**base, clearance_penalty=-1.0)
