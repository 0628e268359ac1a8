"""The fix-point training environment of K slots (one single-fish plant per slot).

An episode (the training task; the paper does not print it): start pose x, y uniform in
``[spawn_low, spawn_high]`` (1-7 m), yaw uniform in [-pi, pi), at rest; target uniform in the
same square at least ``min_target_distance`` (1 m) away; ``steps_per_episode`` (300) control
periods of 0.1 s. Done (success) when d_sg < ``success_distance`` (0.3 m): the episode ends and
the transition is terminal (with ``terminate_on_success=False`` the episode goes on and nothing
is terminal: station keeping at the target). Leaving the ``pool_size`` (8 m) square pool also
ends the episode, but as a *truncation* (the critic bootstraps through it), so that with eq (10)'s
all-negative rewards escaping the pool can never look better than reaching the target; so does
the step limit.

With ``target_speed > 0`` the target moves (see :class:`TrainConfig`): it is advanced right after
the plant's step, so the stored next observation and Done refer to where it has moved.

The predictive buffer rule (Algorithm 1, Sec. 3.1.4) lives in :meth:`FixPointEnv.step`: after
acting, if the plant's |yaw rate| exceeds the threshold (20 deg/s; the paper prints phi' > 20,
taken symmetric) and N_p > 0, the stored next state is the analytic prediction N_p steps from the
plant's full state s_t (the one a_t was chosen in) with a_t held, normalised with the episode's
d_max, towards the target of the real step (``predict_target="hold"``) or that target moved on
along its velocity for the remaining N_p - 1 periods (``"velocity"``).
Its reward is eq (10) on that predicted state with phi~' = phi~(s_t), the same convention as
an ordinary transition (reward of s' against the state the transition starts from). The terminal
flag is the real outcome of the plant's step.

``reward="time"`` (ours) replaces eq (10) by the suite's per-step reward of ``fish/cruise``
less 1 (its cost form: the return then pays arriving sooner, as the eval score does) plus the
progress (d_sg(s) - d_sg(s')) / (SHAPING_SPEED dt), the closing speed in units of about the
top speed: the potential-based shaping gamma Phi(s') - Phi(s) with Phi = -d_sg / (SHAPING_SPEED
dt) (which leaves the optimal policy unchanged, Ng et al. 1999) plus a penalty (1 - gamma)
d_sg(s') / (SHAPING_SPEED dt) on distance; both favour arriving sooner and give a far-away fish
a dense signal. It is computed on the stored (possibly predicted) next state like eq (10).
"""

from __future__ import annotations

import math

import numpy as np
import torch

from fishmj.features import K1, d_max_from_start, reward
from fishmj.geometry import target_error
from fishmj.pddpg.config import TrainConfig
from fishmj.pddpg.observation import (
    observe_as,
    predict,
    predicted_leader,
    predicted_target,
    to_torques,
)
from fishmj.plants import make_plant
from fishmj.suite.common import REWARD_MARGIN, progress, step_reward
from fishmj.suite.fish import sample_fixpoint


def episode_rng(gen: torch.Generator) -> np.random.Generator:
    """A numpy Generator for one episode, seeded from the slot's torch generator (which stays
    the slot's only RNG state, so checkpoints hold it alone)."""
    return np.random.default_rng(int(torch.randint(2**62, (1,), generator=gen).item()))


def draw_episode(cfg: TrainConfig, gen: torch.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A fix-point episode: start state (6,) at rest and target (2,), drawn by the suite's
    ``fish/cruise`` sampler (one source for the task) from ``gen``."""
    return sample_fixpoint(episode_rng(gen), cfg.spawn_low, cfg.spawn_high, cfg.min_target_distance)


class FixPointEnv:
    """K independent fix-point episodes stepped in lockstep; slot k draws only from ``gens[k]``."""

    n_fish = 1  # fish in each slot's plant; the agent is the last

    def __init__(self, cfg: TrainConfig, generators: list[torch.Generator]):
        self.cfg = cfg
        self.gens = generators
        self.nps = [n for _, n in cfg.slots]
        self.k = len(self.nps)
        self.plants = [make_plant(cfg.plant, n_fish=self.n_fish) for _ in range(self.k)]
        self.targets = np.zeros((self.k, 2))
        self.target_vel = np.zeros((self.k, 2))
        self.d_max = np.ones(self.k)
        self.t = np.zeros(self.k, dtype=np.int64)
        self.yaw_threshold = math.radians(cfg.yaw_rate_threshold_deg_s)
        self._seen: tuple[tuple[int, ...], np.ndarray] | None = None  # (plant revisions, states)
        for k in range(self.k):
            self.reset_slot(k)

    def reset_slot(self, k: int) -> None:
        """Start a new episode in slot k (see :func:`draw_episode`)."""
        start, target = draw_episode(self.cfg, self.gens[k])
        self.plants[k].reset(start)
        self.targets[k] = target
        c = self.cfg
        if c.target_speed > 0:  # static targets draw nothing more (old runs stay reproducible)
            heading = 2 * math.pi * self._uniform(k)
            self.target_vel[k] = c.target_speed * np.array([math.cos(heading), math.sin(heading)])
        self.d_max[k] = c.d_max if c.d_max is not None else d_max_from_start(start[:2], target)
        self.t[k] = 0

    def states(self) -> np.ndarray:
        """Observed full states of the agents (K, 6): each plant state is observed once, so the
        action is chosen on the observation its transition stores (a noisy plant's too) and a
        step reads each plant twice, not four times."""
        revisions = tuple(p.revision for p in self.plants)
        if self._seen is None or self._seen[0] != revisions:
            self._seen = revisions, np.concatenate([p.observe()[-1:] for p in self.plants])
        return self._seen[1].copy()

    def _plant_actions(self, torques: np.ndarray) -> list[np.ndarray]:
        """Each slot's plant actions (n_fish, 2) with the agents acting ``torques`` (K, 2)."""
        return [tau[None] for tau in torques]

    def _reset_plant(self, k: int, agent: np.ndarray) -> None:
        """Place slot k's agent at state ``agent`` (6,) (and any other fish where they are)."""
        self.plants[k].reset(agent)

    def leader_states(self) -> np.ndarray | None:
        """States (K, 6) of the leaders the agents follow (fix-point episodes have none)."""
        return None

    def _observe(
        self,
        states: np.ndarray,
        target_vel: np.ndarray,
        targets: np.ndarray | None = None,
        leader_xy: np.ndarray | None = None,
    ) -> np.ndarray:
        """Observations (K, obs_dim) of ``states`` towards ``targets`` (default: the current
        ones); the target velocity (the random walk's, or follow episodes' finite differences)
        for every observation but ``paper``; the leaders at ``leader_xy`` (default: where they
        are) for ``leader``."""
        targets = self.targets if targets is None else targets
        if leader_xy is None and (leaders := self.leader_states()) is not None:
            leader_xy = leaders[:, :2]
        return observe_as(self.cfg.observation, states, targets, self.d_max, target_vel, leader_xy)

    def obs(self) -> np.ndarray:
        """Normalised observations (K, obs_dim)."""
        return self._observe(self.states(), self.target_vel)

    def step(self, net_action: np.ndarray) -> dict[str, np.ndarray]:
        """Act ``net_action`` (K, 2) in [-1, 1]; return the transitions to store and how each
        slot's episode went. Slots whose episode ended are reset (their next ``obs`` is new)."""
        c = self.cfg
        s_t = self.states()
        d_t = target_error(s_t, self.targets)[0] if c.reward == "time" else None
        obs = self._observe(s_t, self.target_vel)
        torques = to_torques(net_action, c.thrust_half_range, c.moment_limit)
        for plant, actions in zip(self.plants, self._plant_actions(torques)):
            plant.step(actions)
        s_next = self.states()
        self.t += 1
        self._advance_targets()
        d_sg = np.hypot(*(self.targets - s_next[:, :2]).T)
        success = d_sg < c.success_distance
        terminal = success & c.terminate_on_success
        outside = np.any((s_next[:, :2] < 0.0) | (s_next[:, :2] > c.pool_size), axis=1)
        ended = terminal | outside | (self.t >= c.steps_per_episode)
        predicted = (
            (np.abs(s_next[:, 5]) > self.yaw_threshold)
            & (np.array(self.nps) > 0)
            & c.predictive_buffer
        )
        stored, stored_targets = s_next.copy(), self.targets.copy()
        leaders = self.leader_states()
        stored_leaders = None if leaders is None else leaders[:, :2].copy()
        for k in np.flatnonzero(predicted):
            stored[k] = predict(s_t[k], torques[k], self.nps[k])
            stored_targets[k] = predicted_target(
                self.targets[k], self.target_vel[k], self.nps[k] - 1, c.predict_target
            )
            if leaders is not None:  # the leader moves on like the target
                stored_leaders[k] = predicted_leader(leaders[k], self.nps[k] - 1, c.predict_target)
        real_next_obs = self._observe(s_next, self.target_vel)
        next_obs = self._observe(stored, self.target_vel, stored_targets, stored_leaders)
        if d_t is not None:
            rew = self._time_reward(d_t, stored, stored_targets)
            real_rew = self._time_reward(d_t, s_next, self.targets)
        else:
            rew = reward(next_obs, obs[:, 1], d_offset=self.d_offset)
            real_rew = reward(real_next_obs, obs[:, 1], d_offset=self.d_offset)
        penalty = self._clearance_cost(s_next)  # of the step taken, the real and the predicted
        rew, real_rew = rew - penalty, real_rew - penalty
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

    def _clearance_cost(self, states: np.ndarray) -> np.ndarray | float:
        """Per-slot cost of fish ``states`` (K, 6) touching other fish (fix-point: none)."""
        return 0.0

    def _time_reward(self, d_t: np.ndarray, s_next: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """``reward="time"`` (module docstring) of transitions from distance ``d_t`` to
        ``s_next`` (K, 6) towards ``targets`` (K, 2)."""
        d, phi = target_error(s_next, targets)
        shaping = progress(d_t, d, self.plants[0].dt)
        return step_reward(d, phi, self.cfg.success_distance, REWARD_MARGIN) - 1.0 + shaping

    def _uniform(self, k: int) -> float:
        """One U(0, 1) draw from slot k's generator."""
        return torch.rand(1, generator=self.gens[k], dtype=torch.float64).item()

    @property
    def d_offset(self) -> np.ndarray:
        """Eq (10)'s r1 = -|d~ - offset|: 0 (the paper), or k1 keep_distance / d_max per slot."""
        return K1 * self.cfg.keep_distance / self.d_max

    def _advance_targets(self) -> None:
        """One control period of target motion (static targets: none)."""
        if self.cfg.target_speed > 0:
            self._move_targets()

    def _move_targets(self) -> None:
        """One control period of target motion: random right-angle turns, bounces at the edges."""
        c = self.cfg
        for k in range(self.k):
            if self._uniform(k) < c.target_turn_prob:
                vx, vy = self.target_vel[k]
                left = self._uniform(k) < 0.5
                self.target_vel[k] = (-vy, vx) if left else (vy, -vx)
        self.targets += self.target_vel * self.plants[0].dt
        for axis in range(2):
            low = self.targets[:, axis] < c.spawn_low
            high = self.targets[:, axis] > c.spawn_high
            self.target_vel[low | high, axis] *= -1.0
            self.targets[:, axis] = np.clip(self.targets[:, axis], c.spawn_low, c.spawn_high)

    def state_dict(self) -> dict[str, torch.Tensor]:
        return {
            "env.states": torch.from_numpy(np.concatenate([p.state[-1:] for p in self.plants])),
            "env.targets": torch.from_numpy(self.targets.copy()),
            "env.target_vel": torch.from_numpy(self.target_vel.copy()),
            "env.d_max": torch.from_numpy(self.d_max.copy()),
            "env.t": torch.from_numpy(self.t.copy()),
        }

    def load_state_dict(self, sd: dict[str, torch.Tensor]) -> None:
        for k, s in enumerate(sd["env.states"].numpy()):
            self._reset_plant(k, s)
        self.targets = sd["env.targets"].numpy().copy()
        vel = sd.get("env.target_vel")  # absent in checkpoints of static-target runs
        self.target_vel = np.zeros((self.k, 2)) if vel is None else vel.numpy().copy()
        self.d_max = sd["env.d_max"].numpy().copy()
        self.t = sd["env.t"].numpy().copy()
