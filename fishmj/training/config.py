"""Every PDDPG training argument, with the paper's value as the named default.

Values come from ``paper.toml`` ([pddpg], [state], [actions]) so the paper's numbers live in one
place; what the paper does not print (exploration noise, buffer size, the episode task) is a
named default here, documented where it is used. The episodes are a suite task and
its arguments (``task``, ``task_kwargs``; ``fishmj/training/episodes.py``). Each field's
``help`` is what ``fishmj train --help`` prints for it.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from functools import cached_property
from typing import Literal

from fishmj.actuators import Role, action_bounds
from fishmj.controllers.pddpg.observation import OBSERVATIONS, PREDICT_TARGETS
from fishmj.errors import InputError
from fishmj.features import D_MAX_COOPERATIVE
from fishmj.paper import paper
from fishmj.training.episodes import Episodes, episode_task
from fishmj.training.legacy import migrate

_P = paper()["pddpg"]

# Fixed by Algorithm 1 and never varied by a shipped command: one update after every
# environment step, and the |r| (deg/s) above which the buffer stores the predicted next state.
UPDATES_PER_STEP = 1
YAW_RATE_THRESHOLD_DEG_S = float(_P["yaw_rate_threshold_deg_s"])


def _opt(default, help: str, **kw):
    """A field with its default and the help text the CLI shows."""
    if isinstance(default, list | dict):
        return field(default_factory=lambda: type(default)(default), metadata={"help": help}, **kw)
    return field(default=default, metadata={"help": help}, **kw)


@dataclass
class TrainConfig:
    """Arguments of one (possibly stacked) PDDPG training run.

    ``seeds`` x ``nps`` is the grid of *slots* trained side by side in one process: each slot has
    its own networks, optimiser state, replay buffer, environment and RNG, and its learning curve
    is the one a single run with that seed and N_p would produce (weights are stacked into
    batched matmuls for speed only).
    """

    role: Role = _opt("leader", "leader: thrust 0-6 N, d_max by eq (8); follower: 0-8 N, 6 m")
    seeds: list[int] = _opt([0], "one stacked slot per seed (x N_p)")
    nps: list[int] = _opt(
        [int(_P["np_default"])], "prediction steps N_p (Sec. 3.1.4), one slot per value (x seeds)"
    )
    plant: str = _opt("mujoco", "acting plant; predictions always use the analytic model")
    task: str = _opt(
        "fish/cruise",
        "the episodes, a suite task: fish/cruise (fix points, the paper's) or school/mission "
        "(the eq (1) point of a leader on a random mission, ours)",
    )
    task_kwargs: dict = _opt(
        {},
        "one argument of the task (fishmj/training/episodes.py), repeat for each: time_limit (s), "
        "success_distance, terminate_on_success, d_max, keep_distance, randomise "
        "(KNOB=LO:HI,...: mass_scale, damping_scale, drag_scale, thrust_gain, moment_gain, "
        "tau_s, current (a speed, any direction), noise_std drawn per episode); fish/cruise also "
        "min_distance, school/mission leader_controller, leader_thrust_scale",
    )
    episodes: int = _opt(int(_P["episodes"]), "training episodes per slot")
    hidden: tuple[int, int] = _opt(
        tuple(_P["hidden"]), "hidden layer sizes of the actor and the critic"
    )
    gamma: float = _opt(float(_P["gamma"]), "discount factor")
    lr: float = _opt(float(_P["learning_rate"]), "Adam learning rate, actor and critic")
    tau: float = _opt(float(_P["tau"]), "soft target-network update rate")
    batch_size: int = _opt(int(_P["batch_size"]), "minibatch size")
    # Without the warm-up the tanh actor saturates at zero thrust before the critic has seen
    # what thrust does, and noise of 0.1 around a saturated output never finds out.
    learning_starts: int = _opt(
        10_000, "steps of uniform random actions and no updates first (CleanRL's; not printed)"
    )
    buffer_size: int = _opt(1_000_000, "replay buffer transitions per slot (not printed)")
    exploration_noise: float = _opt(0.1, "Gaussian std on the tanh output (not printed)")
    bf16: bool = _opt(False, "bf16 matmuls with fp32 master weights")
    predictive_buffer: bool = _opt(
        True,
        "Algorithm 1's predictive buffer (off: the real next state always; the test-time "
        "prediction is the controller's predict_at_test)",
    )
    observation: Literal["paper", "target_velocity"] = _opt(
        "paper",
        "paper: eq (9)'s (d~, phi~); target_velocity (ours): plus the target's body-frame "
        "velocity from successive targets, in training and at test time alike",
    )
    predict_target: Literal["hold", "velocity"] = _opt(
        "hold",
        "where a predicted transition puts the target: hold (the paper) or moved along its "
        "velocity for the N_p periods (ours, for moving targets)",
    )
    checkpoint_every: int = _opt(50, "episodes (per slot) between checkpoints")

    def __post_init__(self) -> None:
        self.hidden = tuple(int(h) for h in self.hidden)  # type: ignore[assignment]
        self.seeds = [int(s) for s in self.seeds]
        self.nps = [int(n) for n in self.nps]
        if not isinstance(self.task_kwargs, dict):
            raise InputError(f"task_kwargs={self.task_kwargs!r}: expected a dict")
        # the JSON form (a tuple is a list), so a config equals itself after config.json
        self.task_kwargs = {
            str(k): list(v) if isinstance(v, tuple) else v for k, v in self.task_kwargs.items()
        }
        checks = {
            "role": self.role in ("leader", "follower"),
            "hidden": len(self.hidden) == 2 and min(self.hidden) >= 1,
            "seeds": len(self.seeds) > 0,
            "nps": len(self.nps) > 0 and all(n >= 0 for n in self.nps),
            "episodes": self.episodes >= 1,
            "gamma": 0.0 <= self.gamma <= 1.0,
            "lr": math.isfinite(self.lr) and self.lr > 0,
            "tau": 0.0 < self.tau <= 1.0,
            "batch_size": self.batch_size >= 1,
            "learning_starts": self.learning_starts >= 0,
            "buffer_size": self.buffer_size >= self.batch_size,
            "exploration_noise": math.isfinite(self.exploration_noise)
            and self.exploration_noise >= 0,
            "checkpoint_every": self.checkpoint_every >= 1,
            "observation": self.observation in OBSERVATIONS,
            "predict_target": self.predict_target in PREDICT_TARGETS,
        }
        for name, ok in checks.items():
            if not ok:
                raise InputError(f"{name}={getattr(self, name)!r}: out of range")
        if self.episode_task.ranges and not self.plant.startswith("mujoco"):
            raise InputError(
                f"task_kwargs randomise: draws MuJoCo plant knobs; plant={self.plant!r} has none"
            )

    @cached_property
    def episode_task(self) -> Episodes:
        """The task's episode rules (``fishmj/training/episodes.py``)."""
        return episode_task(self.task, self.task_kwargs)

    @property
    def d_max(self) -> float | None:
        """The held d_max (m), or None for eq (8) per episode: the task's ``d_max``, else 6 m
        (cooperative, Sec. 4.2.3) for a follower and in follow episodes."""
        held = self.episode_task.d_max
        if held is None and (self.role == "follower" or self.task == "school/mission"):
            return D_MAX_COOPERATIVE
        return held

    @property
    def thrust_half_range(self) -> float:
        """Half the role's thrust range: the network's thrust is in [-h, h] N, the plant gets +h.

        The leader's 0-6 N gives h = 3 (Sec. 3.1.2, the bilateral correction); the follower's
        0-8 N is handled the same way with h = 4.
        """
        low, high = action_bounds(self.role)
        return float(0.5 * (high[0] - low[0]))

    @property
    def moment_limit(self) -> float:
        """|tau_r| bound in N m (Sec. 3.1.2)."""
        return float(action_bounds(self.role)[1][1])

    @property
    def obs_dim(self) -> int:
        """Network inputs of ``observation``."""
        return OBSERVATIONS[self.observation]

    @property
    def slots(self) -> list[tuple[int, int]]:
        """(seed, N_p) of every stacked slot, seeds outermost."""
        return [(s, n) for s in self.seeds for n in self.nps]

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> TrainConfig:
        """The config a ``config.json`` holds; one written before the episodes were a suite task
        (fishmj up to 1e313b1) is migrated, or InputError names its retired option."""
        d = migrate(d)
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            raise InputError(f"{', '.join(unknown)}: not a TrainConfig field")
        return cls(**d)
