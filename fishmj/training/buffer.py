"""Replay buffers of K slots, each a ring of (s, a, s', r, terminal) transitions.

The predictive rule of Algorithm 1 decides *what* s' is (see ``env.SuiteBatch.step``); the
buffer only stores and samples. Sampling draws each slot's indices from that slot's generator,
so a stacked run samples exactly what K single runs would.
"""

from __future__ import annotations

import torch


def fields(obs_dim: int = 2) -> dict[str, int]:
    """Stored fields and their widths."""
    return {"obs": obs_dim, "act": 2, "next_obs": obs_dim, "reward": 1, "terminal": 1}


class ReplayBuffer:
    """Ring buffers ``(K, capacity, dim)`` per field, one write index shared by all slots
    (slots step in lockstep, one transition each per environment step)."""

    def __init__(self, k: int, capacity: int, obs_dim: int = 2):
        self.k, self.capacity = k, capacity
        self.fields = fields(obs_dim)
        self.data = {f: torch.zeros(k, capacity, d) for f, d in self.fields.items()}
        self.ptr = 0
        self.size = 0

    def add(self, **batch: torch.Tensor) -> None:
        """Store one transition per slot: each field ``(K, dim)``."""
        for f, dim in self.fields.items():
            self.data[f][:, self.ptr] = batch[f].reshape(self.k, dim)
        self.ptr = (self.ptr + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int, generators: list[torch.Generator]) -> dict[str, torch.Tensor]:
        """``batch_size`` transitions per slot (uniform with replacement), fields (K, B, dim)."""
        idx = torch.stack(
            [torch.randint(self.size, (batch_size,), generator=g) for g in generators]
        )
        return {
            f: torch.gather(t, 1, idx[..., None].expand(-1, -1, t.shape[-1]))
            for f, t in self.data.items()
        }

    def state_dict(self) -> dict[str, torch.Tensor]:
        """Filled part only (a ring that has wrapped is stored whole)."""
        out = {f"buffer.{f}": t[:, : self.size].clone() for f, t in self.data.items()}
        out["buffer.ptr_size"] = torch.tensor([self.ptr, self.size])
        return out

    def load_state_dict(self, sd: dict[str, torch.Tensor]) -> None:
        self.ptr, self.size = (int(v) for v in sd["buffer.ptr_size"])
        for f in self.fields:
            self.data[f][:, : self.size] = sd[f"buffer.{f}"]
