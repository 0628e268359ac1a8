"""The warm-up of a PDDPG run: what acts before the first update, and what it leaves behind.

``TrainConfig.warmup`` names it. ``uniform`` (CleanRL's, the default) fills the buffer with
uniform random actions. A controller spec (ours, e.g. ``los``) is a *demonstrator*: during the
``learning_starts`` warm-up steps its actions on each slot's own plant state and target, mapped
onto the network's [-1, 1] output and perturbed by the exploration noise, fill the buffer; at
the first update the actor is cloned from the buffer's actions (behaviour cloning, MSE of its
tanh output) and the critic is fitted to the cloned actor with the actor held, and only then
do Algorithm 1's updates start. Exploration alone never found the turn in place that NMPC and
LOS start a fix point with (docs/experiments.md, "Faster leaders"); a demonstrator shows it.
"""

from __future__ import annotations

import numpy as np
import torch

from fishmj.actuators import Role
from fishmj.pddpg.agent import DDPG
from fishmj.pddpg.buffer import ReplayBuffer

UNIFORM = "uniform"
CLONE_STEPS = 2000  # minibatch Adam steps of behaviour cloning at the first update
CRITIC_STEPS = 2000  # critic-only updates after it, the cloned actor held


class Demonstrator:
    """One controller of ``spec`` per slot, reset with its slot's episodes."""

    def __init__(self, spec: str, role: Role, k: int, thrust_half_range: float, moment: float):
        from fishmj.controllers.spec import controller_from_spec, parse_spec

        parsed = parse_spec(spec, "warmup")
        self.controllers = [controller_from_spec(parsed, role) for _ in range(k)]
        self.scale = np.array([thrust_half_range, moment])
        self.shift = np.array([1.0, 0.0])

    def actions(self, states: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """The demonstrated actions (K, 2) in the network's [-1, 1] (the inverse of
        ``to_torques``) for the slots' states (K, 6) and targets (K, 2)."""
        torques = np.stack([c.act(s, t) for c, s, t in zip(self.controllers, states, targets)])
        return np.clip(torques / self.scale - self.shift, -1.0, 1.0)

    def reset(self, k: int) -> None:
        self.controllers[k].reset()

    def state_dict(self) -> dict[str, torch.Tensor]:
        return {
            f"warmup.{k}": torch.from_numpy(c.memory().copy())
            for k, c in enumerate(self.controllers)
        }

    def load_state_dict(self, sd: dict[str, torch.Tensor]) -> None:
        for k, c in enumerate(self.controllers):
            c.reset()
            c.restore(sd[f"warmup.{k}"].numpy())


def learn_from_demonstrations(
    agent: DDPG, buffer: ReplayBuffer, generators: list[torch.Generator], batch_size: int
) -> torch.Tensor:
    """Clone the actor from the buffer's actions, then fit the critic to it; returns each
    slot's final cloning loss (K,)."""
    loss = torch.zeros(buffer.k)
    for _ in range(CLONE_STEPS):
        b = buffer.sample(batch_size, generators)
        loss = agent.clone_step(b["obs"], b["act"])
    agent.hold_actor()
    for _ in range(CRITIC_STEPS):
        agent.update(buffer.sample(batch_size, generators), actor=False)
    return loss
