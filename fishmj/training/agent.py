"""DDPG learner of K stacked slots: actor, critic, their targets, Adam, one update step.

The update is the textbook DDPG one (critic to the one-step TD target, actor up the critic's
gradient, Polyak-averaged targets); per-slot losses are means over that slot's batch and their
sum is minimised, so slot gradients stay independent. Speed measures that do not change the
numbers a slot computes: gradients by the explicit chain rule (``networks.backward``: no
autograd graph, no critic weight gradients in the actor step, no zero_grad), bf16 weight copies
refreshed once per step (fp32 master weights), fused Adam and ``torch._foreach_lerp_`` soft
updates. ``benchmarks/bench_train.py`` records what each bought.
"""

from __future__ import annotations

import torch

from fishmj.training import networks as nets
from fishmj.training.adam import FusedAdam
from fishmj.training.config import TrainConfig

Params = nets.Params


class DDPG:
    """Networks and optimisers of ``len(generators)`` slots, initialised per slot generator."""

    def __init__(self, cfg: TrainConfig, generators: list[torch.Generator]):
        self.cfg = cfg
        self.actor = nets.init_mlp(nets.actor_sizes(cfg.hidden, cfg.obs_dim), generators)
        self.critic = nets.init_mlp(nets.critic_sizes(cfg.hidden, cfg.obs_dim), generators)
        self.actor_target = [p.detach().clone() for p in self.actor]
        self.critic_target = [p.detach().clone() for p in self.critic]
        self.actor_opt = FusedAdam(self.actor, cfg.lr)
        self.critic_opt = FusedAdam(self.critic, cfg.lr)
        dtype = torch.bfloat16 if cfg.bf16 else torch.float32
        self._low = {
            name: [p.detach().to(dtype) for p in getattr(self, name)]
            for name in ("actor", "critic", "actor_target", "critic_target")
        }

    def _sync(self, name: str) -> None:
        """Refresh the compute-dtype copy of network ``name`` after its fp32 weights changed
        (in fp32 the copies are views of the weights and need nothing)."""
        if self.cfg.bf16:
            torch._foreach_copy_(self._low[name], [p.detach() for p in getattr(self, name)])

    def act(self, obs: torch.Tensor) -> torch.Tensor:
        """Deterministic mu(s) for one observation per slot: (K, obs_dim) -> (K, 2), fp32."""
        with torch.no_grad():
            return nets.actor(self.actor, obs[:, None, :])[:, 0]

    def update(self, b: dict[str, torch.Tensor]) -> tuple[torch.Tensor, torch.Tensor]:
        """One critic and one actor step on batch ``b`` (fields (K, B, dim)); per-slot
        (critic_loss, actor_loss), each (K,)."""
        with torch.no_grad():
            critic_loss = self._critic_step(b)
            actor_loss = self._actor_step(b["obs"])
            torch._foreach_lerp_(self.actor_target, self.actor, self.cfg.tau)
            torch._foreach_lerp_(self.critic_target, self.critic, self.cfg.tau)
        self._sync("actor_target")
        self._sync("critic_target")
        return critic_loss, actor_loss

    def _critic_step(self, b: dict[str, torch.Tensor]) -> torch.Tensor:
        """Critic to y = r + gamma (1 - done) Q'(s', mu'(s')); per-slot MSE (K,)."""
        low = self._low
        next_act = nets.actor(low["actor_target"], b["next_obs"])
        q_next = nets.critic(low["critic_target"], b["next_obs"], next_act)
        y = b["reward"] + self.cfg.gamma * (1.0 - b["terminal"]) * q_next
        q, inputs = nets.forward(low["critic"], torch.cat([b["obs"], b["act"]], dim=-1))
        diff = q.float() - y
        d_q = diff * (2.0 / diff[0].numel())  # d(mean (q - y)^2) / dq
        grads, _ = nets.backward(low["critic"], inputs, d_q)
        self._step(self.critic, grads, self.critic_opt)
        self._sync("critic")
        return diff.square().mean(dim=(1, 2))

    def _actor_step(self, obs: torch.Tensor) -> torch.Tensor:
        """Actor up Q(s, mu(s)) of the just-updated critic; per-slot -mean Q (K,)."""
        low = self._low
        pre, a_inputs = nets.forward(low["actor"], obs)
        act = torch.tanh(pre.float())
        q, c_inputs = nets.forward(low["critic"], torch.cat([obs, act], dim=-1))
        d_q = torch.full(q.shape, -1.0 / q[0].numel())  # d(-mean Q) / dQ
        _, dx = nets.backward(low["critic"], c_inputs, d_q, weight_grads=False, input_grad=True)
        d_act = torch.ops.aten.tanh_backward(dx.float()[..., obs.shape[-1] :], act)
        grads, _ = nets.backward(low["actor"], a_inputs, d_act)
        self._step(self.actor, grads, self.actor_opt)
        self._sync("actor")
        return -q.float().mean(dim=(1, 2))

    @staticmethod
    def _step(params: Params, grads: Params, opt: FusedAdam) -> None:
        """One Adam step of the fp32 master ``params`` on ``grads`` (any float dtype)."""
        opt.step([g.to(p.dtype) for p, g in zip(params, grads)])

    def slot_actor(self, k: int) -> list[torch.Tensor]:
        """Slot k's actor weights, unstacked: [W (in, out), b (out,), ...]."""
        return [
            p[k].detach().clone().reshape(p.shape[1:] if i % 2 == 0 else p.shape[-1:])
            for i, p in enumerate(self.actor)
        ]

    def state_dict(self) -> dict:
        sd: dict = {}
        for name in ("actor", "critic", "actor_target", "critic_target"):
            for i, p in enumerate(getattr(self, name)):
                sd[f"{name}.{i}"] = p.detach().clone()
        sd["actor_opt"] = self.actor_opt.state_dict()
        sd["critic_opt"] = self.critic_opt.state_dict()
        return sd

    def load_state_dict(self, sd: dict) -> None:
        with torch.no_grad():
            for name in ("actor", "critic", "actor_target", "critic_target"):
                for i, p in enumerate(getattr(self, name)):
                    p.copy_(sd[f"{name}.{i}"])
                self._sync(name)
        self.actor_opt.load_state_dict(sd["actor_opt"])
        self.critic_opt.load_state_dict(sd["critic_opt"])
