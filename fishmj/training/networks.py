"""Actor and critic MLPs of K independent seeds, stacked so one batched matmul serves all K.

Each layer's weight is a ``(K, in, out)`` tensor and its bias ``(K, 1, out)``; inputs are
``(K, B, in)``. Slot k's numbers never mix with slot j's, so the K networks learn exactly as K
separate ones would (Adam is element-wise, the losses are summed over slots). Every slot is
initialised like ``torch.nn.Linear`` (uniform +-1/sqrt(fan_in)) from its own generator.

Training does not use autograd: ``forward`` keeps each layer's input and ``backward`` applies
the chain rule with the very ops autograd would run (``bmm`` with transposes, a bias sum,
``threshold_backward``), so gradients are the same numbers without a graph, and bf16 training
runs on bf16 weight copies made once per step instead of autocast casting at every matmul.
"""

from __future__ import annotations

import math

import torch

Params = list[torch.Tensor]


def init_mlp(sizes: list[int], generators: list[torch.Generator]) -> Params:
    """[W0, b0, W1, b1, ...] for layer ``sizes``, one slice per generator (slot)."""
    params: Params = []
    for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
        bound = 1.0 / math.sqrt(fan_in)
        w = torch.stack([_uniform((fan_in, fan_out), bound, g) for g in generators])
        b = torch.stack([_uniform((1, fan_out), bound, g) for g in generators])
        params += [w, b]
    return [p.requires_grad_() for p in params]


def _uniform(shape: tuple[int, int], bound: float, g: torch.Generator) -> torch.Tensor:
    return (torch.rand(shape, generator=g) * 2.0 - 1.0) * bound


def forward(params: Params, x: torch.Tensor) -> tuple[torch.Tensor, list[torch.Tensor]]:
    """ReLU MLP over stacked slots in the dtype of ``params``: ``x`` (K, B, in) -> (K, B, out),
    last layer linear, and the input of every layer (what ``backward`` needs). The ReLU is in
    place: its backward only needs its output, which is the next layer's input."""
    x = x.to(params[0].dtype)
    inputs = []
    n = len(params) // 2
    for i in range(n):
        inputs.append(x)
        x = torch.baddbmm(params[2 * i + 1], x, params[2 * i])
        if i < n - 1:
            x = _relu_(x)
    return x, inputs


def backward(
    params: Params,
    inputs: list[torch.Tensor],
    grad: torch.Tensor,
    weight_grads: bool = True,
    input_grad: bool = False,
) -> tuple[Params, torch.Tensor | None]:
    """Chain rule through ``forward`` from d(loss)/d(output) ``grad`` (cast to the params'
    dtype): the gradients [dW0, db0, ...] when ``weight_grads`` (else []) and d(loss)/d(input)
    when ``input_grad`` (else None). Nothing else is computed, as autograd would not."""
    g = grad.to(params[0].dtype)
    n = len(params) // 2
    grads: Params = [g] * len(params) if weight_grads else []
    for i in reversed(range(n)):
        if weight_grads:
            grads[2 * i] = torch.bmm(inputs[i].transpose(1, 2), g)
            grads[2 * i + 1] = g.sum(1, keepdim=True)
        if i == 0 and not input_grad:
            return grads, None
        g = torch.bmm(g, params[2 * i].transpose(1, 2))
        if i > 0:
            g = _relu_backward_(g, inputs[i])
    return grads, g


def _relu_(x: torch.Tensor) -> torch.Tensor:
    """In-place ReLU. bf16 goes through its int16 bits (negative patterns clamped to +0), which
    CPUs run faster than the bf16 kernel (``benchmarks/bench_train.py``); same numbers, except
    that a NaN with the sign bit set becomes 0."""
    if x.dtype == torch.bfloat16:
        x.view(torch.int16).clamp_min_(0)
        return x
    return torch.relu_(x)


def _relu_backward_(grad: torch.Tensor, out: torch.Tensor) -> torch.Tensor:
    """``grad`` where the ReLU output ``out`` > 0, else 0 (autograd's threshold_backward), in
    place in the just-made ``grad`` (no fresh output); bf16 through int16 bits (faster, and
    exact because ``out`` >= +0)."""
    if grad.dtype == torch.bfloat16:
        g16 = grad.view(torch.int16)
        torch.ops.aten.threshold_backward(g16, out.view(torch.int16), 0, grad_input=g16)
        return grad
    return torch.ops.aten.threshold_backward(grad, out, 0, grad_input=grad)


def mlp(params: Params, x: torch.Tensor) -> torch.Tensor:
    """``forward``'s output in fp32, without keeping the layer inputs."""
    return forward(params, x)[0].float()


def actor(params: Params, obs: torch.Tensor) -> torch.Tensor:
    """mu(s) in [-1, 1]^2 (tanh); scaled to (tau_u, tau_r) by the environment."""
    return torch.tanh(mlp(params, obs))


def critic(params: Params, obs: torch.Tensor, act: torch.Tensor) -> torch.Tensor:
    """Q(s, a), (K, B, 1)."""
    return mlp(params, torch.cat([obs, act], dim=-1))


def actor_sizes(hidden: tuple[int, int], obs_dim: int = 2) -> list[int]:
    """``obs_dim`` inputs (eq 9: d~, phi~), hidden 400/300, 2 outputs (Sec. 4: four fully
    connected layers)."""
    return [obs_dim, *hidden, 2]


def critic_sizes(hidden: tuple[int, int], obs_dim: int = 2) -> list[int]:
    """State and action in, hidden 400/300, Q out."""
    return [obs_dim + 2, *hidden, 1]
