"""LOS baseline on the analytic plant; the circle of Sec. 4.2.2 is checked here for LOS and NMPC."""

from __future__ import annotations

import numpy as np
import pytest

from fishmj.controllers import controller_from_spec, make_controller
from fishmj.controllers.base import action_bounds
from fishmj.errors import InputError
from fishmj.geometry import target_error
from fishmj.paper import paper
from fishmj.plants import make_plant


def fixed_point_run(ctrl, start, target, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Final state and all actions of ``ctrl`` steering one analytic fish to ``target``."""
    plant = make_plant("analytic")
    s = plant.reset(np.asarray(start, float))[0]
    actions = []
    for _ in range(steps):
        actions.append(ctrl.act(s, target))
        s = plant.step(actions[-1])[0]
    return s, np.array(actions)


@pytest.mark.parametrize(
    "target, yaw_deg", [((4.0, 3.0), -100.0), ((-3.0, 2.0), 0.0), ((1.0, -4.0), 90.0)]
)
def test_los_reaches_fixed_points(target, yaw_deg):
    ctrl = make_controller("los")
    s, _ = fixed_point_run(ctrl, [0, 0, np.deg2rad(yaw_deg), 0, 0, 0], np.array(target), 250)
    assert target_error(s, np.array(target))[0] < 0.05


def test_los_respects_leader_bounds():
    ctrl = make_controller("los", role="leader")
    _, actions = fixed_point_run(ctrl, [0, 0, 3.0, 0, 0, 0], np.array([5.0, 1.0]), 120)
    low, high = action_bounds("leader")
    assert np.all(actions >= low) and np.all(actions <= high)
    assert actions[:, 0].max() == pytest.approx(high[0])  # it does use full leader thrust


def test_los_nan_state_raises():
    with pytest.raises(InputError, match="state"):
        make_controller("los").act(np.array([0, 0, np.nan, 0, 0, 0]), np.array([1.0, 1.0]))


@pytest.mark.parametrize("name", ["los", "nmpc+standoff=0"])  # onto each point, as the leader
def test_follows_circle(name):
    """Sec. 4.2.2: 200 points on the circle, the next one once within 0.3 m."""
    c = paper()["scenarios"]["circle"]
    ang = 2 * np.pi * np.arange(c["points"]) / c["points"]
    points = np.array(c["center"]) + c["radius"] * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    ctrl, plant = controller_from_spec(name), make_plant("analytic")
    s, i, dist = plant.reset()[0], 0, []
    for _ in range(600):
        if target_error(s, points[i % len(points)])[0] < c["switch_distance"]:
            i += 1
        s = plant.step(ctrl.act(s, points[i % len(points)]))[0]
        dist.append(target_error(s, points[i % len(points)])[0])
    assert i > 250  # more than a lap in 60 s
    steady = np.mean(dist[200:])
    assert steady < 0.35  # the paper reports 0.32 m for PDDPG
