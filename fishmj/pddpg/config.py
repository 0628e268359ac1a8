"""Every PDDPG training argument, with the paper's value as the named default.

Values come from ``paper.toml`` ([pddpg], [state], [actions]) so the paper's numbers live in one
place; what the paper does not print (exploration noise, buffer size, pool size, episode task)
is a named default here, documented where it is used.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from typing import Literal

from fishmj.errors import InputError
from fishmj.features import D_MAX_COOPERATIVE
from fishmj.geometry import POOL_SIZE
from fishmj.paper import paper
from fishmj.pddpg.observation import OBSERVATIONS, PREDICT_TARGETS

_P = paper()["pddpg"]
_A = paper()["actions"]

Role = Literal["leader", "follower"]


@dataclass
class TrainConfig:
    """Arguments of one (possibly stacked) PDDPG training run.

    ``seeds`` x ``nps`` is the grid of *slots* trained side by side in one process: each slot has
    its own networks, optimiser state, replay buffer, environment and RNG, and its learning curve
    is the one a single run with that seed and N_p would produce (weights are stacked into
    batched matmuls for speed only).
    """

    role: Role = "leader"  # leader: thrust 0-6 N, d_max by eq 8; follower: 0-8 N, d_max 6 m
    seeds: list[int] = field(default_factory=lambda: [0])  # one stacked slot per seed (x N_p)
    # Prediction steps N_p (Sec. 3.1.4), one stacked slot per value (x seeds).
    nps: list[int] = field(default_factory=lambda: [int(_P["np_default"])])
    plant: str = "mujoco"  # acting plant; predictions always use the analytic model
    episodes: int = int(_P["episodes"])  # training episodes per slot
    steps_per_episode: int = int(_P["steps_per_episode"])  # step limit (0.1 s each)
    # Networks and optimisation (Sec. 4). Hidden layer sizes of the actor and the critic.
    hidden: tuple[int, int] = tuple(_P["hidden"])  # type: ignore[assignment]
    gamma: float = float(_P["gamma"])  # discount factor
    lr: float = float(_P["learning_rate"])  # Adam learning rate, actor and critic
    tau: float = float(_P["tau"])  # soft target-network update rate
    batch_size: int = int(_P["batch_size"])  # minibatch size
    updates_per_step: int = 1  # Algorithm 1: one update after every environment step
    # Uniform random actions and no updates for the first steps (CleanRL's convention; not
    # printed): without it the tanh actor saturates at zero thrust before the critic has seen
    # what thrust does, and noise of 0.1 around a saturated output never finds out.
    learning_starts: int = 10_000
    buffer_size: int = 1_000_000  # not printed in the paper
    exploration_noise: float = 0.1  # Gaussian std on the tanh output; not printed
    bf16: bool = False  # bf16 matmuls (fp32 master weights) when True
    # TD3's target policy smoothing (Fujimoto et al. 2018; ours): the critic's target action
    # mu'(s') gets Gaussian noise of this std (clipped to +-2.5 std), so the critic cannot grow
    # narrow peaks that the actor then rides as bang-bang moments; 0: the paper's DDPG.
    target_noise: float = 0.0
    # Predictive buffer (Sec. 3.1.4, Algorithm 1). On by default (it is the paper's method);
    # False stores the real next state always (plain DDPG transitions whatever N_p is). The
    # test-time use of the predicted state is the controller's switch, ``predict_at_test``.
    predictive_buffer: bool = True
    # deg/s: above this |r| the buffer stores the predicted next state (Algorithm 1).
    yaw_rate_threshold_deg_s: float = float(_P["yaw_rate_threshold_deg_s"])
    # Fix-point episodes (the training task; not printed in the paper).
    pool_size: float = POOL_SIZE  # m, square pool [0, pool_size]^2; leaving it ends the episode
    spawn_low: float = 1.0  # start and target x, y uniform in [spawn_low, spawn_high]
    spawn_high: float = 7.0  # m (see spawn_low)
    min_target_distance: float = 1.0  # m between start and target
    success_distance: float = 0.3  # m: Done
    # Done ends the episode as a terminal state (the paper's Done); False keeps the fish at the
    # target until the step limit (station keeping, non-terminal), Done then meaning "reached".
    terminate_on_success: bool = True
    d_max: float | None = None  # None: eq (8) per episode; a number holds it (6 m, Sec. 4.2.3)
    # Moving targets (ours; the paper trains on static targets only): the target swims at
    # ``target_speed`` m/s (0: static) and turns by +-90 deg with probability ``target_turn_prob``
    # per step, bouncing off the spawn square's edges -- a stand-in for a leader's eq (1) point.
    target_speed: float = 0.0
    target_turn_prob: float = 0.01  # see target_speed
    # The episode task. "fixpoint": the fix-point episodes above (the paper's static targets).
    # "follow" (ours, for followers): the target is the eq (1) point of a leader swimming a random
    # waypoint mission (``fishmj.suite.missions``: turns of 60-180 deg, both eq (1) forms, d_f and
    # phi_f drawn), the leader simulated on the analytic model and driven by ``follow_leader``
    # with its thrust scaled by a factor drawn from ``leader_thrust_scale`` (leaders swim at
    # different speeds on different plants); the follower acts in ``plant``.
    task: Literal["fixpoint", "follow"] = "fixpoint"
    follow_leader: str = "pddpg"  # the leader's controller in follow episodes (pddpg or los)
    leader_thrust_scale: tuple[float, float] = (0.8, 1.0)  # follow leader's thrust factor range
    # Follow episodes: the leader swims in the follower's plant (two fish; on mujoco they
    # collide, as in the school tasks) instead of on the analytic model beside it (ours).
    leader_in_plant: bool = False
    # Eq (10)'s r1 = -|d~| rewards sitting on the target (0, the paper); a positive value (m)
    # rewards keeping that distance, r1 = -k1 |d_sg - keep_distance| / d_max (a follower that
    # trails its moving eq (1) point a little points at it steadily; see docs/choices.md).
    keep_distance: float = 0.0
    # Follow episodes (ours): each step costs clearance_penalty times how far the follower's and
    # the leader's bodies reach into each other (fishmj/pddpg/clearance.py; 0: off, the paper),
    # so a follower can learn to swim round its leader rather than into it.
    clearance_penalty: float = 0.0
    # What the networks see: "paper" = eq (9)'s (d~, phi~); "target_velocity" (ours) adds the
    # target's body-frame velocity (finite differences of the targets, the same at test time;
    # fishmj/pddpg/observation.py), so a follower can match a moving point's speed;
    # "velocities" adds the fish's own (u, v) as well, so the closing speed is observable;
    # "motion" adds its yaw rate r too, so a turn can be stopped on the bearing; "leader"
    # (follow episodes) is "target_velocity" plus where the leader is when it is near, so a
    # follower can swim round it (best with ``leader_in_plant``, where the two collide).
    observation: Literal["paper", "target_velocity", "velocities", "motion", "leader"] = "paper"
    # Where a predicted transition puts the target: "hold" (the paper; its targets are static)
    # keeps the target of the real step, so against a moving target the fish's N_p-step
    # prediction looks N_p - 1 periods closer than it can be and the learned thrust falls
    # short; "velocity" (ours) moves the target along its estimated velocity for the same N_p
    # periods (docs/choices.md). The test-time rule is the controller's own option.
    predict_target: Literal["hold", "velocity"] = "hold"
    # The training reward: "paper" = eq (10); "time" (ours, fix-point episodes only) = the suite
    # task's own per-step reward in cost form (reward - 1, so the return pays reaching sooner,
    # as the eval score does) plus the progress towards the target in units of about the top
    # speed, a dense signal far from it (fishmj/pddpg/env.py).
    reward: Literal["paper", "time"] = "paper"
    # Bookkeeping.
    checkpoint_every: int = 50  # episodes (per slot)
    # Every this many episodes (per slot) also keep the actor as it is then, in
    # OUT/snapshots/policy_s{seed}_np{N_p}_ep{episodes}.npz (0: none), so that the policy to
    # ship can be chosen on held-out missions (``fishmj.studies.select``) rather than taken
    # at whatever episode the run stopped.
    snapshot_every: int = 0

    def __post_init__(self) -> None:
        self.hidden = tuple(int(h) for h in self.hidden)  # type: ignore[assignment]
        self.seeds = [int(s) for s in self.seeds]
        self.nps = [int(n) for n in self.nps]
        self.leader_thrust_scale = tuple(float(v) for v in self.leader_thrust_scale)  # type: ignore[assignment]
        checks = {
            "role": self.role in ("leader", "follower"),
            "seeds": len(self.seeds) > 0,
            "nps": len(self.nps) > 0 and all(n >= 0 for n in self.nps),
            "episodes": self.episodes >= 1,
            "steps_per_episode": self.steps_per_episode >= 1,
            "gamma": 0.0 <= self.gamma <= 1.0,
            "lr": math.isfinite(self.lr) and self.lr > 0,
            "tau": 0.0 < self.tau <= 1.0,
            "batch_size": self.batch_size >= 1,
            "updates_per_step": self.updates_per_step >= 0,
            "learning_starts": self.learning_starts >= 0,
            "buffer_size": self.buffer_size >= self.batch_size,
            "exploration_noise": math.isfinite(self.exploration_noise)
            and self.exploration_noise >= 0,
            "target_noise": math.isfinite(self.target_noise) and 0 <= self.target_noise <= 1,
            "d_max": self.d_max is None or (math.isfinite(self.d_max) and self.d_max > 0),
            "checkpoint_every": self.checkpoint_every >= 1,
            "snapshot_every": self.snapshot_every >= 0,
            "spawn_high": self.spawn_low < self.spawn_high <= self.pool_size,
            "target_speed": math.isfinite(self.target_speed) and self.target_speed >= 0,
            "target_turn_prob": 0 <= self.target_turn_prob <= 1,
            "task": self.task in ("fixpoint", "follow"),
            "follow_leader": self.follow_leader in ("pddpg", "los"),
            "leader_thrust_scale": len(self.leader_thrust_scale) == 2
            and 0 < self.leader_thrust_scale[0] <= self.leader_thrust_scale[1] <= 1,
            "leader_in_plant": not self.leader_in_plant or self.task == "follow",
            "keep_distance": math.isfinite(self.keep_distance) and self.keep_distance >= 0,
            "clearance_penalty": math.isfinite(self.clearance_penalty)
            and self.clearance_penalty >= 0
            and (self.clearance_penalty == 0 or self.task == "follow"),
            "observation": self.observation in OBSERVATIONS
            and (self.observation != "leader" or self.task == "follow"),
            "predict_target": self.predict_target in PREDICT_TARGETS,
            "reward": self.reward == "paper" or (self.reward == "time" and self.task == "fixpoint"),
        }
        for name, ok in checks.items():
            if not ok:
                raise InputError(f"{name}={getattr(self, name)!r}: out of range")

    @property
    def thrust_half_range(self) -> float:
        """Half the role's thrust range: the network's thrust is in [-h, h] N, the plant gets +h.

        The leader's 0-6 N gives h = 3 (Sec. 3.1.2, the bilateral correction); the follower's
        0-8 N is handled the same way with h = 4.
        """
        lo, hi = _A["leader_thrust"] if self.role == "leader" else _A["follower_thrust"]
        return 0.5 * (hi - lo)

    @property
    def moment_limit(self) -> float:
        """|tau_r| bound in N m (Sec. 3.1.2)."""
        return float(_A["yaw_moment"][1])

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
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in d.items() if k in names})


def follower_defaults() -> dict:
    """Overrides for the follower: 0-8 N thrust and d_max held at 6 m (cooperative, Sec. 4.2.3)."""
    return {"role": "follower", "d_max": D_MAX_COOPERATIVE}
