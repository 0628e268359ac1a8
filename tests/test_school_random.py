"""school/random: one layout per seed, inside the pool in both eq (1) forms."""

import math

import numpy as np
import pytest

from fishmj import suite
from fishmj.geometry import POOL_SIZE, follower_targets
from fishmj.suite.missions import MissionRanges, random_layout

R = MissionRanges()
HEADINGS = np.linspace(-math.pi, math.pi, 16, endpoint=False)


def test_draws_stay_in_the_pool_and_apart_over_many_seeds():
    counts = set()
    for seed in range(200):
        lay = random_layout(np.random.RandomState(seed))
        n = len(lay.d_f)
        counts.add(n)
        assert R.followers[0] <= n <= R.followers[1]
        assert np.all((lay.d_f >= R.d_f[0]) & (lay.d_f <= R.d_f[1]))
        phi = np.degrees(np.abs(lay.phi_f))
        assert np.all((phi >= R.phi_f_deg[0]) & (phi <= R.phi_f_deg[1]))
        z = lay.d_f * np.exp(1j * lay.phi_f)
        gaps = np.abs(z[:, None] - z[None]) + np.eye(n) * 9
        assert gaps.min() >= R.spacing_m
        # every follower's eq (1) point in either form (the offset turned by +-heading) at the
        # start and at every waypoint, whatever the heading there
        for form in ("rigid", "printed"):
            start = follower_targets(lay.leader_start, lay.d_f, lay.phi_f, form=form)
            assert np.all((start > 0.1) & (start < POOL_SIZE - 0.1)), (seed, form)
        turned = z[None, :] * np.exp(1j * np.concatenate([HEADINGS, -HEADINGS]))[:, None]
        points = (lay.waypoints[:, 0] + 1j * lay.waypoints[:, 1])[:, None, None] + turned
        assert np.all((points.real > 0.1) & (points.real < POOL_SIZE - 0.1)), seed
        assert np.all((points.imag > 0.1) & (points.imag < POOL_SIZE - 0.1)), seed
    assert counts == {1, 2, 3, 4}


@pytest.mark.parametrize("form", ["rigid", "printed"])
def test_each_seed_is_its_own_school_and_starts_inside_the_pool(form):
    starts = {}
    for seed in range(6):
        env = suite.load("school", "random", task_kwargs={"random": seed, "eq1_form": form})
        state = env.reset().observation["state"]
        again = suite.load("school", "random", task_kwargs={"random": seed, "eq1_form": form})
        np.testing.assert_array_equal(again.reset().observation["state"], state)
        assert np.all((state[:, :2] > 0) & (state[:, :2] < POOL_SIZE))
        lay = env.task.layout
        ideal = follower_targets(lay.leader_start, lay.d_f, lay.phi_f, form=form)
        assert np.abs(state[1:, :2] - ideal).max() <= 0.1 + 1e-9  # the start jitter
        starts[seed] = lay.waypoints.tobytes()
    assert len(set(starts.values())) == len(starts)
