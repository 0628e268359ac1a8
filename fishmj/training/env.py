"""The trainer's episodes: K suite environments stepped in lockstep, with Algorithm 1's rules.

:class:`SuiteBatch` is a batched view of a suite task (as ``fishmj.gym`` is a view): the
training episodes *are* ``fish/cruise`` or ``school/mission`` environments of ``fishmj.suite``,
each episode drawn by the suite task itself from a numpy Generator seeded from the slot's torch
generator, the fish stepped through ``env.step``; the rules every training task shares
(observations, the predictive buffer, eq (10)'s rewards, Done, checkpoints) are the view's.

``fish/cruise`` (the paper's training task; the paper does not print it; its arguments are
``fishmj.training.episodes.CruiseEpisodes``): start pose x, y uniform in [1, 7] m, yaw uniform in
[-pi, pi), at rest; target uniform in the same square at least ``min_distance`` (1 m) away;
``time_limit`` (30 s: 300 control periods of 0.1 s). Done (success) when d_sg <
``success_distance`` (0.3 m): the episode ends and the transition is terminal (with
``terminate_on_success=False`` the episode goes on and nothing is terminal: station keeping at
the target). Leaving the 8 m square pool also ends the episode, but as a *truncation* (the
critic bootstraps through it), so that with eq (10)'s all-negative rewards escaping the pool can
never look better than reaching the target; so does the step limit. ``school/mission``
(``fishmj.training.episodes.MissionEpisodes``, ``fishmj.suite.follow_mission.FollowMission``): the
target is the eq (1) point of a virtual leader on a random mission, moving every step; no end at
success.

Algorithm 1's rules stay the trainer's: it counts the episode's steps itself, and its Done
(success on the observed state) decides what is terminal; the suite's own termination (leaving
the pool) ends the episode as a truncation.

The predictive buffer rule (Algorithm 1, Sec. 3.1.4) lives in :meth:`SuiteBatch.step`:
after acting, if the plant's |yaw rate| exceeds the threshold (20 deg/s; the paper prints phi' > 20,
taken symmetric) and N_p > 0, the stored next state is the analytic prediction N_p steps from the
plant's full state s_t (the one a_t was chosen in) with a_t held, normalised with the episode's
d_max, towards the target of the real step (``predict_target="hold"``) or that target moved on
along its velocity for the remaining N_p - 1 periods (``"velocity"``).
Its reward is eq (10) on that predicted state with phi~' = phi~(s_t), the same convention as
an ordinary transition (reward of s' against the state the transition starts from). The terminal
flag is the real outcome of the plant's step.
"""

from __future__ import annotations

import math

import numpy as np
import torch

from fishmj.controllers.pddpg.observation import (
    TargetVelocity,
    observe_as,
    predict,
    predicted_target,
    to_torques,
)
from fishmj.features import K1, d_max_from_start, reward
from fishmj.geometry import POOL_SIZE
from fishmj.suite import load_name
from fishmj.training.config import YAW_RATE_THRESHOLD_DEG_S, TrainConfig
from fishmj.training.legacy import upgrade_state_dict


def episode_seed(gen: torch.Generator) -> int:
    """The seed of one episode's numpy Generator, drawn from the slot's torch generator (which
    stays the slot's only RNG state, so checkpoints hold it and the episode's seed alone)."""
    return int(torch.randint(2**62, (1,), generator=gen).item())


class SuiteBatch:
    """K independent episodes of the training task stepped in lockstep, one suite environment
    per slot; slot k draws only from ``gens[k]`` (see the module docstring)."""

    def __init__(self, cfg: TrainConfig, generators: list[torch.Generator]):
        self.cfg = cfg
        self.task = cfg.episode_task
        self.gens = generators
        self.nps = [n for _, n in cfg.slots]
        self.k = len(self.nps)
        self._env_kwargs = {"plant": cfg.plant, "role": cfg.role, **self.task.suite_kwargs()}
        self.envs = [load_name(cfg.task, task_kwargs=self._env_kwargs) for _ in range(self.k)]
        self.plants = [env.physics.plant for env in self.envs]
        self.velocity = [TargetVelocity() for _ in range(self.k)]
        self.episode_seeds = np.zeros(self.k, dtype=np.int64)
        self.targets = np.zeros((self.k, 2))
        self.target_vel = np.zeros((self.k, 2))
        self.d_max = np.ones(self.k)
        self.t = np.zeros(self.k, dtype=np.int64)
        self.yaw_threshold = math.radians(YAW_RATE_THRESHOLD_DEG_S)
        self._seen: tuple[tuple[int, ...], np.ndarray] | None = None  # (plant revisions, states)
        for k in range(self.k):
            self.reset_slot(k)

    def reset_slot(self, k: int) -> None:
        """A new episode of slot k: the suite task draws it from a numpy Generator seeded by
        the slot's torch generator (its only RNG state)."""
        self.episode_seeds[k] = episode_seed(self.gens[k])
        self._redraw(k)
        start = self.envs[k].physics.fish_states()[0]
        held = self.cfg.d_max
        self.d_max[k] = held if held is not None else d_max_from_start(start[:2], self.targets[k])
        self.t[k] = 0

    def _redraw(self, k: int) -> None:
        """Slot k's episode from its seed: its plant (a new one per episode with
        ``randomise``, its knobs drawn from the seed), the task's draw, the targets and their
        velocity."""
        if self.task.ranges:
            knobs = self.task.plant_kwargs(int(self.episode_seeds[k]))
            kwargs = {**self._env_kwargs, "plant_kwargs": knobs}
            self.envs[k] = load_name(self.cfg.task, task_kwargs=kwargs)
            self.plants[k] = self.envs[k].physics.plant
            self._seen = None
        env = self.envs[k]
        env.task.reseed(np.random.default_rng(int(self.episode_seeds[k])))
        env.reset()
        self.targets[k] = env.task.targets(env.physics)[0]
        self.velocity[k].reset()
        self.target_vel[k] = self.velocity[k].update(self.targets[k])

    def states(self) -> np.ndarray:
        """Observed full states of the agents (K, 6): each plant state is observed once, so the
        action is chosen on the observation its transition stores (a noisy plant's too) and a
        step reads each plant twice, not four times."""
        revisions = tuple(p.revision for p in self.plants)
        if self._seen is None or self._seen[0] != revisions:
            self._seen = revisions, np.concatenate([p.observe()[-1:] for p in self.plants])
        return self._seen[1].copy()

    def _observe(self, states: np.ndarray, targets: np.ndarray | None = None) -> np.ndarray:
        """Observations (K, obs_dim) of ``states`` towards ``targets`` (default: the current
        ones), with the targets' velocity for ``target_velocity``."""
        targets = self.targets if targets is None else targets
        return observe_as(self.cfg.observation, states, targets, self.d_max, self.target_vel)

    def obs(self) -> np.ndarray:
        """Normalised observations (K, obs_dim)."""
        return self._observe(self.states())

    def step(self, net_action: np.ndarray) -> dict[str, np.ndarray]:
        """Act ``net_action`` (K, 2) in [-1, 1]; return the transitions to store and how each
        slot's episode went. Slots whose episode ended are reset (their next ``obs`` is new)."""
        c, task = self.cfg, self.task
        s_t = self.states()
        obs = self._observe(s_t)
        torques = to_torques(net_action, c.thrust_half_range, c.moment_limit)
        # env.step maps [-1, 1] onto the role's range as Sec. 3.1.2's correction does (the
        # torques above); the suite ends an episode when the fish leaves the pool
        simulation_ended = np.array([e.step(a).last() for e, a in zip(self.envs, net_action)])
        s_next = self.states()
        self.t += 1
        for k, env in enumerate(self.envs):  # the task's targets (a mission's leader swam)
            self.targets[k] = env.task.targets(env.physics)[0]
            self.target_vel[k] = self.velocity[k].update(self.targets[k])
        d_sg = np.hypot(*(self.targets - s_next[:, :2]).T)
        success = d_sg < task.success_distance
        terminal = success & task.terminate_on_success
        outside = np.any((s_next[:, :2] < 0.0) | (s_next[:, :2] > POOL_SIZE), axis=1)
        ended = terminal | outside | (self.t >= task.steps) | simulation_ended
        predicted = (
            (np.abs(s_next[:, 5]) > self.yaw_threshold)
            & (np.array(self.nps) > 0)
            & c.predictive_buffer
        )
        stored, stored_targets = s_next.copy(), self.targets.copy()
        for k in np.flatnonzero(predicted):
            stored[k] = predict(s_t[k], torques[k], self.nps[k])
            stored_targets[k] = predicted_target(
                self.targets[k], self.target_vel[k], self.nps[k] - 1, c.predict_target
            )
        real_next_obs = self._observe(s_next)
        next_obs = self._observe(stored, stored_targets)
        rew = reward(next_obs, obs[:, 1], d_offset=self.d_offset)
        real_rew = reward(real_next_obs, obs[:, 1], d_offset=self.d_offset)
        out = {
            "obs": obs,
            "act": np.asarray(net_action, float),
            "next_obs": next_obs,
            "reward": rew,
            "terminal": terminal.astype(float),
            "real_reward": real_rew,
            "success": success,
            "ended": ended,
            "predicted": predicted,
            "predicted_state": stored,
        }
        for k in np.flatnonzero(ended):
            self.reset_slot(k)
        return out

    @property
    def d_offset(self) -> np.ndarray:
        """Eq (10)'s r1 = -|d~ - offset|: 0 (the paper), or k1 keep_distance / d_max per slot."""
        return K1 * self.task.keep_distance / self.d_max

    def state_dict(self) -> dict[str, torch.Tensor]:
        """Each slot's plant state and hidden state (``Plant.memory``), targets, d_max, step
        count and episode seed, and what its task holds beyond the draw and the plant
        (``memory``: a mission's leader), for exact resumes."""
        sd = {
            "env.states": torch.from_numpy(np.concatenate([p.state[-1:] for p in self.plants])),
            "env.targets": torch.from_numpy(self.targets.copy()),
            "env.target_vel": torch.from_numpy(self.target_vel.copy()),
            "env.d_max": torch.from_numpy(self.d_max.copy()),
            "env.t": torch.from_numpy(self.t.copy()),
            "env.episode_seeds": torch.from_numpy(self.episode_seeds.copy()),
        }
        if hasattr(self.envs[0].task, "memory"):
            sd["env.task_memory"] = torch.tensor(np.stack([e.task.memory() for e in self.envs]))
        for k, plant in enumerate(self.plants):
            for key, value in plant.memory().items():
                sd[f"env.plant.{k}.{key}"] = torch.from_numpy(value)
        return sd

    def load_state_dict(self, sd: dict[str, torch.Tensor]) -> None:
        """Each slot's episode redrawn from its seed, then its plant state, targets and task
        memory put back (a checkpoint without seeds, fix points of fishmj before the suite
        view: the plant and targets alone, which is all those episodes held)."""
        sd = upgrade_state_dict(sd)
        if "env.episode_seeds" in sd:
            self.episode_seeds = sd["env.episode_seeds"].numpy().copy()
            for k in range(self.k):
                self._redraw(k)
        for k, (plant, s) in enumerate(zip(self.plants, sd["env.states"].numpy())):
            plant.reset(s)
            prefix = f"env.plant.{k}."
            memory = {n[len(prefix) :]: v.numpy() for n, v in sd.items() if n.startswith(prefix)}
            if memory:  # (absent in checkpoints of fishmj before plants had a memory)
                plant.restore(memory)
        self.targets = sd["env.targets"].numpy().copy()
        self.target_vel = sd["env.target_vel"].numpy().copy()
        self.d_max = sd["env.d_max"].numpy().copy()
        self.t = sd["env.t"].numpy().copy()
        for k, env in enumerate(self.envs):
            if "env.task_memory" in sd:
                env.task.restore(sd["env.task_memory"][k].numpy())
            self.velocity[k].update(self.targets[k])  # its memory: the current target
