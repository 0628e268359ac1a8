"""The roofline of ``benchmarks/bench_train.py``: the FLOPs it charges each update are the ones a
DDPG update must do (fishmj) and that plus the critic's weight gradients in the actor step (the
textbook loop), counted by torch on a real update of each."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import torch

from fishmj.training.agent import DDPG
from fishmj.training.config import TrainConfig

_SPEC = importlib.util.spec_from_file_location(
    "bench_train", Path(__file__).parents[1] / "benchmarks" / "bench_train.py"
)
bench = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(bench)


def _passes(dims: list[int], first: bool = True) -> int:
    """FLOPs of one matmul pass through layers of widths ``dims`` for a batch (``first``: the
    first layer included, as a forward, a weight gradient or a needed input gradient)."""
    pairs = list(zip(dims[:-1], dims[1:]))[0 if first else 1 :]
    return 2 * bench.BATCH * sum(a * b for a, b in pairs)


def test_counted_flops_are_the_ddpg_updates_own():
    h1, h2 = bench.HIDDEN
    actor, critic = [2, h1, h2, 2], [4, h1, h2, 1]
    critic_step = (
        _passes(actor)  # target actor
        + 2 * _passes(critic)  # target critic, critic
        + _passes(critic)  # critic weight gradients
        + _passes(critic, first=False)  # its input gradients (inputs need none)
    )
    actor_step = (
        _passes(actor)
        + _passes(critic)
        + _passes(critic)  # input gradients down to the action
        + _passes(actor)  # actor weight gradients
        + _passes(actor, first=False)
    )
    minimum = critic_step + actor_step
    k = 2
    batch = bench._batch(k, torch.Generator().manual_seed(0))
    mine = DDPG(
        TrainConfig(seeds=list(range(k))), [torch.Generator().manual_seed(s) for s in range(k)]
    )
    assert bench.count_flops(lambda: mine.update(batch)) == k * minimum
    book = bench.Textbook(0, bf16=False)
    one = {f: t[0] for f, t in batch.items()}
    assert bench.count_flops(lambda: book.update(one)) == minimum + _passes(critic)


def test_matmul_peak_is_a_positive_rate():
    assert bench.matmul_peak(False, (2, 64, 64, 64), reps=3) > 0.1


def test_end_to_end_rows_time_the_training_step_beside_the_update():
    """Both tasks' rows carry the three rates, timed in alternating chunks, and their ratios."""
    rows = bench.measure_end_to_end(1, 4, "analytic", ks=(1,), flags=(False,))
    assert [(r["task"], r["K"], r["dtype"]) for r in rows] == [
        ("fixpoint", 1, "fp32"),
        ("follow", 1, "fp32"),
    ]
    for r in rows:
        for name in ("update_only", "end_to_end", "same_update"):
            assert r[name] > 0 and r[f"{name}_cpu"] > 0
        assert r["e2e_ratio"] == r["end_to_end"] / r["update_only"]
        assert r["same_ratio"] == r["end_to_end"] / r["same_update"]
