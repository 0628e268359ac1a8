"""Adam for the stacked slots: torch's fused CPU kernel called directly.

``torch.optim.Adam(fused=True)`` runs ``torch._fused_adam_`` too, but building one imports
``torch._dynamo`` (2.5 s of every ``fishmj train`` start on these CPUs) and steps through
Python hooks each update. This calls the same kernel with the same state, so the numbers are
torch's bit for bit (tests/test_pddpg_trainer.py), and reads and writes torch's
``state_dict`` layout, so checkpoints of either load into the other.
"""

from __future__ import annotations

import torch

BETAS = (0.9, 0.999)  # torch's defaults, as the paper's DDPG used them
EPS = 1e-8


class FusedAdam:
    """Adam (no weight decay, no amsgrad) of ``params`` with learning rate ``lr``."""

    def __init__(self, params: list[torch.Tensor], lr: float):
        self.params, self.lr = list(params), float(lr)
        self.steps = [torch.tensor(0.0) for _ in self.params]
        self.exp_avgs = [torch.zeros_like(p) for p in self.params]
        self.exp_avg_sqs = [torch.zeros_like(p) for p in self.params]

    @torch.no_grad()
    def step(self, grads: list[torch.Tensor]) -> None:
        """One update of every parameter in place with its gradient in ``grads``."""
        torch._foreach_add_(self.steps, 1)
        torch._fused_adam_(
            self.params,
            grads,
            self.exp_avgs,
            self.exp_avg_sqs,
            [],
            self.steps,
            amsgrad=False,
            lr=self.lr,
            beta1=BETAS[0],
            beta2=BETAS[1],
            weight_decay=0.0,
            eps=EPS,
            maximize=False,
        )

    def state_dict(self) -> dict:
        """torch.optim.Adam's layout (parameters without a step yet have no entry)."""
        state = {
            i: {"step": s.clone(), "exp_avg": m.clone(), "exp_avg_sq": v.clone()}
            for i, (s, m, v) in enumerate(zip(self.steps, self.exp_avgs, self.exp_avg_sqs))
            if s.item() > 0
        }
        group = {
            "lr": self.lr,
            "betas": BETAS,
            "eps": EPS,
            "weight_decay": 0,
            "amsgrad": False,
            "maximize": False,
            "foreach": None,
            "capturable": False,
            "differentiable": False,
            "fused": True,
            "decoupled_weight_decay": False,
            "params": list(range(len(self.params))),
        }
        return {"state": state, "param_groups": [group]}

    def load_state_dict(self, sd: dict) -> None:
        """Take back a :meth:`state_dict` (or torch.optim.Adam's)."""
        for i, entry in sd["state"].items():
            self.steps[i] = entry["step"].clone().float()
            self.exp_avgs[i].copy_(entry["exp_avg"])
            self.exp_avg_sqs[i].copy_(entry["exp_avg_sq"])
