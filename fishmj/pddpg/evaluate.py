"""Test-time checks of a controller: fix-point success rate and circle following.

* ``fix_point``: ``n`` start/target pairs drawn like the training episodes
  (``env.draw_episode``, from a generator seeded with ``seed``, distinct from training seeds);
  success when d_sg < 0.3 m within 300 steps of 0.1 s; leaving the pool is a failure.
* ``circle``: the Sec. 4.2.2 task as a small loop (centre (4, 4), r = 2 m, 200 points, switch at
  0.3 m), the fish starting at the centre facing +x; reports the points reached and the mean
  distance to the current target point once the first point is reached.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import torch

from fishmj.controllers.base import Controller
from fishmj.geometry import circle_points
from fishmj.paper import paper
from fishmj.pddpg.config import TrainConfig
from fishmj.pddpg.env import draw_episode
from fishmj.plants import make_plant


def fix_point(
    make: Callable[[], Controller], plant: str = "mujoco", n: int = 100, seed: int = 12345,
    cfg: TrainConfig | None = None,
) -> dict:
    """Success rate of fresh controllers from ``make`` over ``n`` random fix-point episodes."""
    cfg = cfg or TrainConfig()
    gen = torch.Generator().manual_seed(seed)
    sim = make_plant(plant, n_fish=1)
    successes, steps = [], []
    for _ in range(n):
        start, target = draw_episode(cfg, gen)
        ctrl = make()
        state = sim.reset(start)[0]
        ok, n_steps = False, 0
        while n_steps < cfg.steps_per_episode and not ok:
            state = sim.step(ctrl.act(sim.observe()[0], target)[None])[0]
            n_steps += 1
            ok = bool(np.hypot(*(target - state[:2])) < cfg.success_distance)
            if np.any((state[:2] < 0) | (state[:2] > cfg.pool_size)):
                break
        successes.append(ok)
        steps.append(n_steps)
    ok_steps = [s for s, o in zip(steps, successes) if o]
    return {"plant": plant, "episodes": n, "success_rate": float(np.mean(successes)),
            "mean_steps_to_success": float(np.mean(ok_steps)) if ok_steps else None}


def circle(make: Callable[[], Controller], plant: str = "mujoco", steps: int = 1000) -> dict:
    """Points of the Sec. 4.2.2 circle reached in ``steps`` control periods, steady distance."""
    sc = paper()["scenarios"]["circle"]
    pts = circle_points(sc["center"], sc["radius"], sc["points"])
    sim = make_plant(plant, n_fish=1)
    ctrl = make()
    sim.reset(np.array([*sc["center"], 0.0, 0.0, 0.0, 0.0]))
    idx, dists = 0, []
    for _ in range(steps):
        state = sim.step(ctrl.act(sim.observe()[0], pts[idx % len(pts)])[None])[0]
        d = float(np.hypot(*(pts[idx % len(pts)] - state[:2])))
        if idx > 0:
            dists.append(d)
        if d < sc["switch_distance"]:
            idx += 1
    return {"plant": plant, "points_reached": idx, "laps": idx / len(pts),
            "steady_distance_m": float(np.mean(dists)) if dists else None}


def main(argv: list[str] | None = None) -> None:
    """``python -m fishmj.pddpg.evaluate POLICY``: both checks, with and without the test-time
    prediction, one JSON line each."""
    import argparse
    import json

    from fishmj.controllers.pddpg import PDDPGController

    ap = argparse.ArgumentParser(description="fix-point success and circle following of a policy")
    ap.add_argument("policy", help="policy .npz")
    ap.add_argument("--role", choices=["leader", "follower"], default="leader")
    ap.add_argument("--plant", default="mujoco")
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--seed", type=int, default=12345)
    a = ap.parse_args(argv)
    for predict_at_test in (False, True):

        def make(p: bool = predict_at_test) -> Controller:
            return PDDPGController(role=a.role, policy=a.policy, predict_at_test=p)

        print(json.dumps({"predict_at_test": predict_at_test,
                          "fix_point": fix_point(make, a.plant, a.episodes, a.seed),
                          "circle": circle(make, a.plant)}))


if __name__ == "__main__":
    main()
