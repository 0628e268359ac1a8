"""The fix-point training environment of K slots (one single-fish plant per slot).

An episode is ``fish/cruise``'s (the training task; the paper does not print it; its arguments
are ``fishmj.pddpg.tasks.CruiseEpisodes``): start pose x, y uniform in [1, 7] m, yaw uniform in
[-pi, pi), at rest; target uniform in the same square at least ``min_distance`` (1 m) away;
``time_limit`` (30 s: 300 control periods of 0.1 s). Done (success) when d_sg <
``success_distance`` (0.3 m): the episode ends and the transition is terminal (with
``terminate_on_success=False`` the episode goes on and nothing is terminal: station keeping at
the target). Leaving the 8 m square pool also ends the episode, but as a *truncation* (the
critic bootstraps through it), so that with eq (10)'s all-negative rewards escaping the pool can
never look better than reaching the target; so does the step limit.

The predictive buffer rule (Algorithm 1, Sec. 3.1.4) lives in :meth:`FixPointEnv.step`: after
acting, if the plant's |yaw rate| exceeds the threshold (20 deg/s; the paper prints phi' > 20,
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

from fishmj.controllers.pddpg.observation import observe_as, predict, predicted_target, to_torques
from fishmj.features import K1, d_max_from_start, reward
from fishmj.geometry import POOL_SIZE
from fishmj.pddpg.config import YAW_RATE_THRESHOLD_DEG_S, TrainConfig
from fishmj.plants import make_plant
from fishmj.suite.fish import sample_fixpoint


def episode_rng(gen: torch.Generator) -> np.random.Generator:
    """A numpy Generator for one episode, seeded from the slot's torch generator (which stays
    the slot's only RNG state, so checkpoints hold it alone)."""
    return np.random.default_rng(int(torch.randint(2**62, (1,), generator=gen).item()))


def draw_episode(cfg: TrainConfig, gen: torch.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A fix-point episode: start state (6,) at rest and target (2,), drawn by the suite's
    ``fish/cruise`` sampler (one source for the task) from ``gen``."""
    return sample_fixpoint(episode_rng(gen), min_target_distance=cfg.episode_task.min_distance)


class FixPointEnv:
    """K independent fix-point episodes stepped in lockstep; slot k draws only from ``gens[k]``."""

    def __init__(self, cfg: TrainConfig, generators: list[torch.Generator]):
        self.cfg = cfg
        self.task = cfg.episode_task
        self.gens = generators
        self.nps = [n for _, n in cfg.slots]
        self.k = len(self.nps)
        self.plants = [make_plant(cfg.plant, n_fish=1) for _ in range(self.k)]
        self.targets = np.zeros((self.k, 2))
        self.target_vel = np.zeros((self.k, 2))  # static targets (follow episodes: their own)
        self.d_max = np.ones(self.k)
        self.t = np.zeros(self.k, dtype=np.int64)
        self.yaw_threshold = math.radians(YAW_RATE_THRESHOLD_DEG_S)
        self._seen: tuple[tuple[int, ...], np.ndarray] | None = None  # (plant revisions, states)
        for k in range(self.k):
            self.reset_slot(k)

    def reset_slot(self, k: int) -> None:
        """Start a new episode in slot k (see :func:`draw_episode`)."""
        start, target = draw_episode(self.cfg, self.gens[k])
        self.plants[k].reset(start)
        self.targets[k] = target
        held = self.cfg.d_max
        self.d_max[k] = held if held is not None else d_max_from_start(start[:2], target)
        self.t[k] = 0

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
        for plant, tau in zip(self.plants, torques):
            plant.step(tau[None])
        s_next = self.states()
        self.t += 1
        self._advance_targets()
        d_sg = np.hypot(*(self.targets - s_next[:, :2]).T)
        success = d_sg < task.success_distance
        terminal = success & task.terminate_on_success
        outside = np.any((s_next[:, :2] < 0.0) | (s_next[:, :2] > POOL_SIZE), axis=1)
        ended = terminal | outside | (self.t >= task.steps)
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

    def _advance_targets(self) -> None:
        """One control period of target motion (fix points: none)."""

    def state_dict(self) -> dict[str, torch.Tensor]:
        return {
            "env.states": torch.from_numpy(np.concatenate([p.state[-1:] for p in self.plants])),
            "env.targets": torch.from_numpy(self.targets.copy()),
            "env.target_vel": torch.from_numpy(self.target_vel.copy()),
            "env.d_max": torch.from_numpy(self.d_max.copy()),
            "env.t": torch.from_numpy(self.t.copy()),
        }

    def load_state_dict(self, sd: dict[str, torch.Tensor]) -> None:
        for plant, s in zip(self.plants, sd["env.states"].numpy()):
            plant.reset(s)
        self.targets = sd["env.targets"].numpy().copy()
        vel = sd.get("env.target_vel")  # absent in checkpoints of static-target runs
        self.target_vel = np.zeros((self.k, 2)) if vel is None else vel.numpy().copy()
        self.d_max = sd["env.d_max"].numpy().copy()
        self.t = sd["env.t"].numpy().copy()
