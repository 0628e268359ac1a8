"""Follow episodes for K slots: a follower chasing the eq (1) point of a leader on a mission.

The training task ``school/follow`` (its arguments: ``fishmj.pddpg.tasks.FollowEpisodes``).
Each episode draws a mission from the suite's generator (``fishmj.suite.missions``, seeded from
the slot's torch generator so the slot's RNG stays the only state): the leader's start, its
waypoints, the follower offset (d_f, phi_f), the eq (1) form and the follower's start. The
leader is the analytic model (eqs 2-7, one RK4 control period per step) driven by
``leader_controller`` on its waypoints (switching at 0.3 m) with its thrust scaled by a factor
drawn from ``leader_thrust_scale``; after every plant step of the follower the leader steps too
and the follower's target becomes eq (1) at the leader's new pose. There is no end at success
by default (station keeping to the time limit); leaving the pool truncates as in fix-point
episodes. Everything else -- the predictive buffer, rewards, d_max -- is
:class:`~fishmj.pddpg.env.LockstepEpisodes`'.
"""

from __future__ import annotations

import numpy as np
import torch

from fishmj.controllers import make_controller
from fishmj.controllers.base import act_all
from fishmj.controllers.pddpg.observation import TargetVelocity
from fishmj.dynamics import rk4_step
from fishmj.geometry import follower_targets
from fishmj.pddpg.config import TrainConfig
from fishmj.pddpg.env import LockstepEpisodes
from fishmj.suite.common import WaypointTracker
from fishmj.suite.missions import random_mission


class FollowEnv(LockstepEpisodes):
    """K follow episodes stepped in lockstep (see the module docstring)."""

    def __init__(self, cfg: TrainConfig, generators: list[torch.Generator]):
        k = len(cfg.slots)
        self.leaders = np.zeros((k, 6))
        self.leader_scale = np.ones(k)
        self.mission_seeds = np.zeros(k, dtype=np.int64)
        self.missions: list = [None] * k
        self.trackers: list[WaypointTracker | None] = [None] * k
        leader = cfg.episode_task.leader_controller
        self.leader_ctrls = [make_controller(leader, role="leader") for _ in range(k)]
        self.velocity = [TargetVelocity() for _ in range(k)]
        super().__init__(cfg, generators)

    def reset_slot(self, k: int) -> None:
        self.mission_seeds[k] = int(torch.randint(2**62, (1,), generator=self.gens[k]).item())
        m = self._draw(k)
        self.leaders[k] = np.array([*m.layout.leader_start, 0.0, 0.0, 0.0])
        self.plants[k].reset(m.follower_start)
        self.targets[k] = self._eq1(k)
        self.velocity[k].reset()
        self.target_vel[k] = self.velocity[k].update(self.targets[k])
        self.d_max[k] = self.cfg.d_max  # held: 6 m unless the task's d_max says otherwise
        self.t[k] = 0

    def _draw(self, k: int):
        """Slot k's mission, leader thrust scale, tracker and leader controller from its seed."""
        rng = np.random.default_rng(int(self.mission_seeds[k]))
        m = self.missions[k] = random_mission(rng)
        self.leader_scale[k] = rng.uniform(*self.task.leader_thrust_scale)
        self.trackers[k] = WaypointTracker(m.layout.waypoints, m.layout.switch_distance)
        self.leader_ctrls[k].reset()
        return m

    def _leader_torques(self) -> np.ndarray:
        """Every slot's leader action (K, 2) on its state in ``leaders``, thrust scaled by the
        slot's drawn factor; the leaders act together (``act_all``: one pass for PDDPG)."""
        targets = np.array([t.target for t in self.trackers])
        tau = act_all(self.leader_ctrls, self.leaders, targets)
        return tau * np.column_stack([self.leader_scale, np.ones(self.k)])

    def _eq1(self, k: int) -> np.ndarray:
        m = self.missions[k]
        return follower_targets(self.leaders[k], m.layout.d_f, m.layout.phi_f, m.eq1_form)[0]

    def _advance_targets(self) -> None:
        """One control period of every leader on the analytic model, then the followers' eq (1)
        points and their finite-difference velocities (what ``TargetVelocity`` estimates at
        test time)."""
        taus = self._leader_torques()
        for k in range(self.k):
            self.leaders[k] = rk4_step(self.leaders[k], taus[k], dt=self.plants[k].dt)
            self.trackers[k].update(self.leaders[k, :2])
            self.targets[k] = self._eq1(k)
            self.target_vel[k] = self.velocity[k].update(self.targets[k])

    def state_dict(self) -> dict[str, torch.Tensor]:
        """The base state plus each slot's mission seed, leader state, waypoint index and the
        leader controller's :meth:`~fishmj.controllers.base.Controller.memory`, for exact
        resumes."""
        memory = np.stack([c.memory() for c in self.leader_ctrls])
        return {
            **super().state_dict(),
            "env.mission_seeds": torch.from_numpy(self.mission_seeds.copy()),
            "env.leaders": torch.from_numpy(self.leaders.copy()),
            "env.waypoint_index": torch.tensor([t.index for t in self.trackers]),
            "env.leader_memory": torch.tensor(memory, dtype=torch.float64),
        }

    def load_state_dict(self, sd: dict[str, torch.Tensor]) -> None:
        super().load_state_dict(sd)
        self.leaders = sd["env.leaders"].numpy().copy()
        self.mission_seeds = sd["env.mission_seeds"].numpy().copy()
        for k, ctrl in enumerate(self.leader_ctrls):
            self._draw(k)
            self.velocity[k].update(self.targets[k])  # its memory: the current target
            self.trackers[k].index = int(sd["env.waypoint_index"][k])
            ctrl.restore(_memory_of(sd["env.leader_memory"][k].numpy(), len(ctrl.memory())))


def _memory_of(saved: np.ndarray, width: int) -> np.ndarray:
    """A leader's saved memory for a controller whose memory has ``width`` numbers.
    Checkpoints from before ``Controller.memory`` hold 5 per leader (PDDPG's d_max, last
    action and target; LOS's the same placeholders), without PDDPG's velocity estimate, which
    was not restored then either."""
    if len(saved) == 5 and width == 7:
        return np.concatenate([saved, [np.nan, np.nan]])
    return saved[:width] if len(saved) == 5 else saved
