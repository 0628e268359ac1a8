"""Seed-updates per second: fishmj's PDDPG learner against a textbook PyTorch DDPG loop.

Both do the same DDPG update (batch 256, actor and critic 400/300, Adam, Polyak targets) on the
same pre-made batches, so only the update is timed. The textbook loop is ``nn.Sequential``
networks, default Adam, the critic's weights taking gradients in the actor step and a Python
loop of soft updates, run once per seed for K seeds; fishmj's learner stacks K seeds into batched
matmuls with gradients by the explicit chain rule (no autograd), bf16 weight copies refreshed once
per step, fused Adam and foreach soft updates. fp32 and bf16 (bf16 matmuls, fp32 master weights)
for K = 1, 6, 30; medians over timed chunks. bf16 rows are measured where the CPU runs bf16
matmuls natively (``--bf16 native``, the default: AVX-512 or AMX); an AVX2-only CPU emulates them
13-35x slower than fp32, which measures nothing useful (``--bf16 always`` still does).
``--procs 2`` runs the whole measurement in that many processes at once and adds their rates
(two cores, one thread each).

The end-to-end rows time the real training loop (``Trainer._step``: act, the plant, the N_p-step
analytic predictor, the buffer and one update per slot) on ``--plant`` for fix-point and follow
episodes, in chunks that alternate with chunks of the update-only learner of the rows above (same K
and dtype, a fresh synthetic batch per chunk; ``e2e_ratio``) and of the training loop's own learner
updating alone on batches of its buffer (``same_ratio``: the same learner and memory, so what it
shows is the cost of everything but the update). Alternating chunks see the same load and the same
drift of the VM's speed, which between rows timed minutes apart moved bf16 ratios from 0.69 to 0.89
in two runs. Each timed learner gets fresh batches, as real training does: repeated for hundreds of
updates on one fixed batch, an update slowed down.
The roofline rows say how far any update could go: the matmul FLOPs of one seed-update as torch's
FlopCounterMode counts them on a real update (621.9 M for fishmj, the least a DDPG update of these
networks does; 684.3 M for the textbook loop, whose actor step also takes the critic's weight
gradients), the rate that achieves, and two roofs measured in the same run at the same threads and
dtype (one 2048^3 matmul; the update's own K = 6 x 256x400x300 bmm); ``ceiling`` is the most an
update doing fishmj's FLOPs at a roof, with nothing else to do, could beat the textbook loop by.
Readable tables, then one JSON line.

    python benchmarks/bench_train.py [--threads 1] [--procs 1] [--updates 240] [--ks 1,6,30]
                                     [--e2e-steps 300] [--bf16 native|always|never]

What each measure of the stacked update bought (issue 14), as speed-up of the update over the
autograd + autocast version before it, cumulative, CPU ms per update interleaved in one process,
1 thread, the 2-core machine under load ~4.5 from other jobs; every row gives the same numbers
(bit for bit here; ``tests/test_pddpg_trainer.py`` checks against autograd):

    measure                                       fp32 K=1/6/30       bf16 K=1/6/30
    explicit chain rule, bf16 copies once a step  1.06 1.04 0.98      1.16 1.01 1.01
    + ReLU (and its backward) on int16 bits       1.07 1.03 1.01      1.27 1.11 1.16
    + ReLU backward in place                      1.07 1.06 1.04      1.25 1.12 1.19

Dropped: torch.compile (inductor on the gradient function: 13 s to compile, then 2.1x slower
than eager at bf16 K = 6); fp32 grad buffers reused across steps (0.6%, in the noise); weight
or activation copies laid out for the backward's transposed matmuls (the transposing copy costs
what the faster matmul saves). Not done because they change the numbers: one fused critic+actor
backward (the actor step must see the stepped critic), a split first-layer weight in place of
the (K, B, 4) cat (~0.3% of an update; another summation order), bias folded into the matmul.
Limits: fp32 is matmul-bound (on the AVX-512 machine its ten 256x400x300 bmm per slot ran at
~140 GFLOP/s, about that core's peak, ~26 of the ~37 ms at K = 6), so 2.5x the textbook loop is
below its floor; bf16 spends ~11 ms in the network passes and ~4.4 ms in Adam, casts and soft
updates, which run at memory bandwidth (~22 GB/s), against the 8 ms that 5x the textbook loop
would need. On a 2-core AVX2 EPYC (quiet, K = 6) the roofline rows give: 1 thread, fishmj at 0.74
of the peak and ceilings 1.74 (peak) / 1.62 (layer) against its 1.29x; 2 threads, 0.67 of the
peak and ceilings 2.76 / 2.51 against its 1.85x: 2.5x there needs every matmul of the update at
the layer roof and nothing else costing anything.
"""

from __future__ import annotations

import argparse
import copy
import json
import multiprocessing as mp
import os
import platform
import statistics
import time
from collections.abc import Callable
from functools import partial

import torch
from torch import nn

from fishmj.training.agent import DDPG
from fishmj.training.config import TrainConfig

HIDDEN = (400, 300)
BATCH = 256


class Textbook:
    """One seed's DDPG as tutorials write it."""

    def __init__(
        self, seed: int, bf16: bool, lr: float = 1e-3, gamma: float = 0.9, tau: float = 0.005
    ):
        torch.manual_seed(seed)
        h1, h2 = HIDDEN
        self.actor = nn.Sequential(
            nn.Linear(2, h1), nn.ReLU(), nn.Linear(h1, h2), nn.ReLU(), nn.Linear(h2, 2), nn.Tanh()
        )
        self.critic = nn.Sequential(
            nn.Linear(4, h1), nn.ReLU(), nn.Linear(h1, h2), nn.ReLU(), nn.Linear(h2, 1)
        )
        self.actor_t = copy.deepcopy(self.actor).requires_grad_(False)
        self.critic_t = copy.deepcopy(self.critic).requires_grad_(False)
        self.a_opt = torch.optim.Adam(self.actor.parameters(), lr=lr)
        self.c_opt = torch.optim.Adam(self.critic.parameters(), lr=lr)
        self.bf16, self.gamma, self.tau = bf16, gamma, tau

    def update(self, b: dict[str, torch.Tensor]) -> None:
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=self.bf16):
            with torch.no_grad():
                q_next = self.critic_t(torch.cat([b["next_obs"], self.actor_t(b["next_obs"])], 1))
                y = b["reward"] + self.gamma * (1 - b["terminal"]) * q_next.float()
            q = self.critic(torch.cat([b["obs"], b["act"]], 1)).float()
            c_loss = nn.functional.mse_loss(q, y)
        self.c_opt.zero_grad()
        c_loss.backward()
        self.c_opt.step()
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=self.bf16):
            a_loss = -self.critic(torch.cat([b["obs"], self.actor(b["obs"])], 1)).float().mean()
        self.a_opt.zero_grad()
        a_loss.backward()
        self.a_opt.step()
        for net, tgt in ((self.actor, self.actor_t), (self.critic, self.critic_t)):
            for p, pt in zip(net.parameters(), tgt.parameters()):
                pt.data.mul_(1 - self.tau).add_(self.tau * p.data)


CLOCKS = ((0, ""), (1, "_cpu"))  # a rate pair's (wall, CPU) entries and their key suffixes


def _learner(k: int, bf16: bool) -> DDPG:
    """fishmj's learner of the update-only rows: K stacked seeds, the paper's networks."""
    return DDPG(
        TrainConfig(seeds=list(range(k)), lr=1e-3, bf16=bf16),
        [torch.Generator().manual_seed(s) for s in range(k)],
    )


def _batch(k: int, g: torch.Generator) -> dict[str, torch.Tensor]:
    return {
        "obs": torch.randn(k, BATCH, 2, generator=g) * 5,
        "act": torch.rand(k, BATCH, 2, generator=g) * 2 - 1,
        "next_obs": torch.randn(k, BATCH, 2, generator=g) * 5,
        "reward": -torch.rand(k, BATCH, 1, generator=g) * 5,
        "terminal": torch.zeros(k, BATCH, 1),
    }


def _rate(step, seeds: int, n: int, chunks: int = 5) -> tuple[float, float]:
    """Median seed-updates/s of ``step`` (one update of ``seeds`` seeds) over timed chunks, per
    wall second and per CPU second of this process (the latter is robust to other load on a
    shared machine when threads = 1)."""
    step()
    step()
    per = max(1, n // chunks)
    wall, cpu = [], []
    for _ in range(chunks):
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(per):
            step()
        wall.append(per * seeds / (time.perf_counter() - t0))
        cpu.append(per * seeds / (time.process_time() - c0))
    return statistics.median(wall), statistics.median(cpu)


def _interleaved(
    makers: dict[str, Callable[[], Callable[[], object]]], seeds: int, n: int, chunks: int = 5
) -> dict[str, tuple[float, float]]:
    """Median seed-updates/s (wall, CPU) of each of ``makers`` (name -> a function giving the
    call to time, built untimed before each chunk, e.g. on fresh batches), timed in chunks of
    ``n // chunks`` calls that alternate between them in one process, so that all see the same
    load, caches and machine speed."""
    per = max(1, n // chunks)
    rates: dict[str, tuple[list[float], list[float]]] = {name: ([], []) for name in makers}
    for _ in range(chunks):
        for name, make in makers.items():
            fn = make()
            t0, c0 = time.perf_counter(), time.process_time()
            for _ in range(per):
                fn()
            rates[name][0].append(per * seeds / (time.perf_counter() - t0))
            rates[name][1].append(per * seeds / (time.process_time() - c0))
    return {name: (statistics.median(w), statistics.median(c)) for name, (w, c) in rates.items()}


def count_flops(fn) -> float:
    """Matmul FLOPs of one call of ``fn``, as torch's FlopCounterMode counts them (the call
    runs, so an update counted is an update done)."""
    from torch.utils.flop_counter import FlopCounterMode

    with FlopCounterMode(display=False) as counter:
        fn()
    return float(counter.get_total_flops())


def matmul_peak(bf16: bool, shape: tuple[int, int, int, int], reps: int = 7) -> float:
    """GFLOP/s of one (k, m, n) x (k, n, p) batched matmul ``shape`` = (k, m, n, p) at the
    current thread count, median of ``reps``: a roof for updates doing their FLOPs in matmuls."""
    dtype = torch.bfloat16 if bf16 else torch.float32
    k, m, n, p = shape
    g = torch.Generator().manual_seed(0)
    a = torch.randn(k, m, n, generator=g).to(dtype)
    b = torch.randn(k, n, p, generator=g).to(dtype)
    per = max(1, int(2e9 // (2 * k * m * n * p)))  # about 2 GFLOP timed per repeat
    torch.bmm(a, b)
    times = []
    for _ in range(reps):
        t0 = time.perf_counter()
        for _ in range(per):
            torch.bmm(a, b)
        times.append((time.perf_counter() - t0) / per)
    return 2 * k * m * n * p / statistics.median(times) / 1e9


# The roofs: one large square matmul (the CPU's best), and the update's widest layer for K = 6
# (its ten 256 x 400 x 300 matmuls per seed-update do ~99% of its FLOPs).
PEAK_SHAPES = {"peak_gflops": (1, 2048, 2048, 2048), "layer_gflops": (6, BATCH, *HIDDEN)}


def dtypes(bf16: str) -> tuple[bool, ...]:
    """The bf16 flags to measure: fp32 always, bf16 per ``--bf16`` (``native``: where this CPU
    runs bf16 matmuls natively; emulated ones are tens of times slower and say nothing)."""
    from fishmj.training.threads import native_bf16

    return (False, True) if bf16 == "always" or (bf16 == "native" and native_bf16()) else (False,)


def measure(
    threads: int,
    updates: int,
    ks: tuple[int, ...] = (1, 6, 30),
    flags: tuple[bool, ...] = (False, True),
) -> list[dict]:
    torch.set_num_threads(threads)
    g = torch.Generator().manual_seed(0)
    peaks = {
        bf16: {key: matmul_peak(bf16, shape) for key, shape in PEAK_SHAPES.items()}
        for bf16 in flags
    }
    rows = []
    for k in ks:
        n = max(10, updates // k)
        b = _batch(k, g)
        for bf16 in flags:
            books = [Textbook(s, bf16) for s in range(k)]
            slices = [{f: t[i] for f, t in b.items()} for i in range(k)]

            def textbook_step(books=books, slices=slices):
                for agent, s in zip(books, slices):
                    agent.update(s)

            mine = _learner(k, bf16)
            base = _rate(textbook_step, k, n)
            ours = _rate(lambda mine=mine, b=b: mine.update(b), k, n)
            rows.append(
                {
                    "K": k,
                    "dtype": "bf16" if bf16 else "fp32",
                    "textbook": base[0],
                    "fishmj": ours[0],
                    "textbook_cpu": base[1],
                    "fishmj_cpu": ours[1],
                    "textbook_flops": count_flops(textbook_step) / k,
                    "fishmj_flops": count_flops(lambda mine=mine, b=b: mine.update(b)) / k,
                    **peaks[bf16],
                }
            )
    return rows


def measure_end_to_end(
    threads: int,
    steps: int,
    plant: str,
    ks: tuple[int, ...] = (1, 6),
    flags: tuple[bool, ...] = (False, True),
) -> list[dict]:
    """Seed-updates/s of the whole training step, of the rows' update-only learner and of the
    loop's own learner alone, in alternating chunks (see the module docstring), for K = 1 and 6,
    those of them in ``ks``."""
    import tempfile

    from fishmj.training.trainer import Trainer

    torch.set_num_threads(threads)  # the update rows' count (capped once, before they ran)
    g = torch.Generator().manual_seed(1)
    rows = []
    for label, task in (("fixpoint", "fish/cruise"), ("follow", "school/mission")):
        for k in sorted({1, 6} & set(ks)):
            for bf16 in flags:
                role = "follower" if task == "school/mission" else "leader"
                cfg = TrainConfig(
                    seeds=list(range(k)),
                    plant=plant,
                    role=role,
                    task=task,
                    bf16=bf16,
                    learning_starts=BATCH,
                    lr=1e-3,
                )
                alone = _learner(k, bf16)
                with tempfile.TemporaryDirectory() as out:
                    tr = Trainer(cfg, out)
                    while tr.steps < cfg.learning_starts:  # warm-up: no updates yet
                        tr._step()
                    tr._step()
                    r = _interleaved(
                        {
                            "update_only": lambda a=alone, k=k: partial(a.update, _batch(k, g)),
                            "end_to_end": lambda tr=tr: tr._step,
                            "same_update": lambda tr=tr: partial(
                                tr.agent.update, tr.buffer.sample(BATCH, tr.gens)
                            ),
                        },
                        k,
                        steps,
                    )
                rows.append(
                    {
                        "task": label,
                        "K": k,
                        "dtype": "bf16" if bf16 else "fp32",
                        "threads": threads,
                        **{f"{name}{sfx}": v[i] for name, v in r.items() for i, sfx in CLOCKS},
                        **{
                            f"{ratio}{sfx}": r["end_to_end"][i] / r[base][i]
                            for ratio, base in (
                                ("e2e_ratio", "update_only"),
                                ("same_ratio", "same_update"),
                            )
                            for i, sfx in CLOCKS
                        },
                    }
                )
    return rows


def _worker(args: tuple[int, int, tuple[int, ...], tuple[bool, ...]]) -> list[dict]:
    return measure(*args)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=1, help="torch threads per process")
    ap.add_argument("--procs", type=int, default=1, help="processes measured at once")
    ap.add_argument("--updates", type=int, default=240, help="timed seed-updates per cell")
    ap.add_argument(
        "--ks",
        type=lambda v: tuple(int(k) for k in v.split(",")),
        default=(1, 6, 30),
        help="stacked seeds K of the update rows, comma-separated (default 1,6,30)",
    )
    ap.add_argument(
        "--e2e-steps",
        type=int,
        default=300,
        help="timed training steps per end-to-end cell (0: skip those rows)",
    )
    ap.add_argument("--plant", default="mujoco", help="acting plant of the end-to-end rows")
    ap.add_argument(
        "--bf16",
        choices=("native", "always", "never"),
        default="native",
        help="bf16 rows: where the CPU runs bf16 natively (AVX-512/AMX), always, or never",
    )
    a = ap.parse_args()
    flags = dtypes(a.bf16)
    if a.procs == 1:
        from fishmj.training.threads import cap_threads

        a.threads = cap_threads(a.threads)  # as Trainer.run does, once, before measuring
        results = [measure(a.threads, a.updates, a.ks, flags)]
    else:
        with mp.get_context("spawn").Pool(a.procs) as pool:
            results = pool.map(_worker, [(a.threads, a.updates, a.ks, flags)] * a.procs)
    keys = ("textbook", "fishmj", "textbook_cpu", "fishmj_cpu", *PEAK_SHAPES)
    rows = [
        {**r, **{key: sum(res[i][key] for res in results) for key in keys}}
        for i, r in enumerate(results[0])
    ]
    print("seed-updates/s per wall second (and per CPU second of the measuring processes)")
    print(
        f"{'K':>3} {'dtype':>5} {'textbook':>9} {'fishmj':>8} {'ratio':>6}   "
        f"{'textbook_cpu':>12} {'fishmj_cpu':>10} {'ratio':>6}"
    )
    for r in rows:
        r["ratio"] = r["fishmj"] / r["textbook"]
        r["ratio_cpu"] = r["fishmj_cpu"] / r["textbook_cpu"]
        print(
            f"{r['K']:>3} {r['dtype']:>5} {r['textbook']:>9.1f} {r['fishmj']:>8.1f} "
            f"{r['ratio']:>6.2f}   {r['textbook_cpu']:>12.1f} {r['fishmj_cpu']:>10.1f} "
            f"{r['ratio_cpu']:>6.2f}"
        )
    print(
        "\nroofline (matmul FLOPs per seed-update counted by torch; roofs measured in the same "
        "run, same dtype and threads: peak, one 2048^3 matmul; layer, the update's own K=6 x "
        "256x400x300 bmm; ceiling: the most an update doing fishmj's FLOPs at that roof could "
        "beat the textbook loop by)"
    )
    print(
        f"{'K':>3} {'dtype':>5} {'MFLOP tb/fm':>13} {'GFLOP/s tb/fm':>14} {'peak':>6} "
        f"{'layer':>6} {'fm/peak':>7} {'ceiling peak/layer':>18}"
    )
    for r in rows:
        r["textbook_gflops"] = r["textbook"] * r["textbook_flops"] / 1e9
        r["fishmj_gflops"] = r["fishmj"] * r["fishmj_flops"] / 1e9
        r["fishmj_of_peak"] = r["fishmj_gflops"] / r["peak_gflops"]
        for roof in PEAK_SHAPES:
            r[f"ceiling_{roof}"] = r[roof] * 1e9 / r["fishmj_flops"] / r["textbook"]
        print(
            f"{r['K']:>3} {r['dtype']:>5} {r['textbook_flops'] / 1e6:>6.1f}/"
            f"{r['fishmj_flops'] / 1e6:<6.1f} {r['textbook_gflops']:>6.1f}/"
            f"{r['fishmj_gflops']:<7.1f} {r['peak_gflops']:>6.1f} {r['layer_gflops']:>6.1f} "
            f"{r['fishmj_of_peak']:>7.2f} {r['ceiling_peak_gflops']:>9.2f}/"
            f"{r['ceiling_layer_gflops']:<8.2f}"
        )
    e2e = (
        measure_end_to_end(a.threads, a.e2e_steps, a.plant, a.ks, flags) if a.e2e_steps > 0 else []
    )
    if e2e:
        print(
            f"\nend to end on {a.plant} (seed-updates/s per wall second, and per CPU second; "
            "update: the update-only learner of the rows above, end to end: the whole training "
            "step, same: the training loop's own learner updating alone, each timed in chunks "
            "that alternate with the others'; ratios: end to end over update and over same)"
        )
        print(
            f"{'task':>8} {'K':>3} {'dtype':>5} {'update':>8} {'e2e':>8} {'ratio':>6}   "
            f"{'upd_cpu':>8} {'e2e_cpu':>8} {'ratio':>6}   {'same':>8} {'ratio':>6}"
        )
    for r in e2e:
        print(
            f"{r['task']:>8} {r['K']:>3} {r['dtype']:>5} {r['update_only']:>8.1f} "
            f"{r['end_to_end']:>8.1f} {r['e2e_ratio']:>6.2f}   {r['update_only_cpu']:>8.1f} "
            f"{r['end_to_end_cpu']:>8.1f} {r['e2e_ratio_cpu']:>6.2f}   "
            f"{r['same_update']:>8.1f} {r['same_ratio']:>6.2f}"
        )
    machine = {
        "cpu": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "threads": a.threads,
        "procs": a.procs,
        "torch": torch.__version__,
        "load_avg_1m": os.getloadavg()[0],
        "torch_cpu_capability": torch.backends.cpu.get_cpu_capability(),
    }
    print(
        json.dumps(
            {
                "unit": "seed-updates/s",
                "batch": BATCH,
                "hidden": HIDDEN,
                "rows": rows,
                "end_to_end": e2e,
                "machine": machine,
            }
        )
    )


if __name__ == "__main__":
    main()
