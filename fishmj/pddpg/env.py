"""The trainer's episodes: K slots stepped in lockstep, with Algorithm 1's rules.

:class:`LockstepEpisodes` holds the rules every training task shares (observations, the
predictive buffer, eq (10)'s rewards, Done, checkpoints) over one single-fish plant per slot.
:class:`SuiteBatch` plays a suite task: the fix-point episodes *are* ``fish/cruise``
environments of ``fishmj.suite`` (a batched view, as ``fishmj.gym`` is a view), each episode
drawn by the suite task itself from a numpy Generator seeded from the slot's torch generator,
the fish stepped through ``env.step``.

``fish/cruise`` (the training task; the paper does not print it; its arguments are
``fishmj.pddpg.tasks.CruiseEpisodes``): start pose x, y uniform in [1, 7] m, yaw uniform in
[-pi, pi), at rest; target uniform in the same square at least ``min_distance`` (1 m) away;
``time_limit`` (30 s: 300 control periods of 0.1 s). Done (success) when d_sg <
``success_distance`` (0.3 m): the episode ends and the transition is terminal (with
``terminate_on_success=False`` the episode goes on and nothing is terminal: station keeping at
the target). Leaving the 8 m square pool also ends the episode, but as a *truncation* (the
critic bootstraps through it), so that with eq (10)'s all-negative rewards escaping the pool can
never look better than reaching the target; so does the step limit.

Algorithm 1's rules stay the trainer's: it counts the episode's steps itself, and its Done
(success on the observed state) decides what is terminal; the suite's own termination (leaving
the pool) ends the episode as a truncation.

The predictive buffer rule (Algorithm 1, Sec. 3.1.4) lives in :meth:`LockstepEpisodes.step`:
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

from fishmj.controllers.pddpg.observation import observe_as, predict, predicted_target, to_torques
from fishmj.features import K1, d_max_from_start, reward
from fishmj.geometry import POOL_SIZE
from fishmj.pddpg.config import YAW_RATE_THRESHOLD_DEG_S, TrainConfig
from fishmj.plants import Plant, make_plant
from fishmj.suite import load_name


def episode_rng(gen: torch.Generator) -> np.random.Generator:
    """A numpy Generator for one episode, seeded from the slot's torch generator (which stays
    the slot's only RNG state, so checkpoints hold it alone)."""
    return np.random.default_rng(int(torch.randint(2**62, (1,), generator=gen).item()))


class LockstepEpisodes:
    """K independent episodes stepped in lockstep, one plant per slot; slot k draws only from
    ``gens[k]``. Subclasses draw the episodes (:meth:`reset_slot`) and may step the plants
    their own way (:meth:`_apply`)."""

    def __init__(self, cfg: TrainConfig, generators: list[torch.Generator]):
        self.cfg = cfg
        self.task = cfg.episode_task
        self.gens = generators
        self.nps = [n for _, n in cfg.slots]
        self.k = len(self.nps)
        self.plants = self._make_plants()
        self.targets = np.zeros((self.k, 2))
        self.target_vel = np.zeros((self.k, 2))  # static targets (follow episodes: their own)
        self.d_max = np.ones(self.k)
        self.t = np.zeros(self.k, dtype=np.int64)
        self.yaw_threshold = math.radians(YAW_RATE_THRESHOLD_DEG_S)
        self._seen: tuple[tuple[int, ...], np.ndarray] | None = None  # (plant revisions, states)
        for k in range(self.k):
            self.reset_slot(k)

    def _make_plants(self) -> list[Plant]:
        return [make_plant(self.cfg.plant, n_fish=1) for _ in range(self.k)]

    def reset_slot(self, k: int) -> None:
        """Start a new episode in slot k."""
        raise NotImplementedError

    def _apply(self, net_action: np.ndarray, torques: np.ndarray) -> np.ndarray:
        """Step every slot's plant one control period; which slots' episodes the simulation
        itself ended (K,) bool (none here)."""
        for plant, tau in zip(self.plants, torques):
            plant.step(tau[None])
        return np.zeros(self.k, dtype=bool)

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
        simulation_ended = self._apply(np.asarray(net_action, float), torques)
        s_next = self.states()
        self.t += 1
        self._advance_targets()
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


class SuiteBatch(LockstepEpisodes):
    """The fix-point episodes as K ``fish/cruise`` environments of the suite (see the module
    docstring): each slot's plant is its environment's, each episode the task's own draw."""

    def _make_plants(self) -> list[Plant]:
        task, c = self.cfg.episode_task, self.cfg
        kwargs = {
            "plant": c.plant,
            "role": c.role,
            "min_distance": task.min_distance,
            "success_distance": task.success_distance,
            "terminate_on_success": False,  # Done is Algorithm 1's rule, the trainer's
            "time_limit": math.inf,  # the trainer counts the episode's steps
        }
        self.envs = [load_name(c.task, task_kwargs=kwargs) for _ in range(self.k)]
        return [env.physics.plant for env in self.envs]

    def reset_slot(self, k: int) -> None:
        """A new episode of slot k: the suite task draws its start and target from a numpy
        Generator seeded by the slot's torch generator (its only RNG state)."""
        env = self.envs[k]
        env.task.reseed(episode_rng(self.gens[k]))
        env.reset()
        start = env.physics.fish_states()[0]
        self.targets[k] = env.task.targets(env.physics)[0]
        held = self.cfg.d_max
        self.d_max[k] = held if held is not None else d_max_from_start(start[:2], self.targets[k])
        self.t[k] = 0

    def _apply(self, net_action: np.ndarray, torques: np.ndarray) -> np.ndarray:
        """``env.step`` with the network's action (the suite maps [-1, 1] to the role's
        range as Sec. 3.1.2's correction does); the suite ends an episode when the fish
        leaves the pool."""
        return np.array([env.step(a).last() for env, a in zip(self.envs, net_action)])
