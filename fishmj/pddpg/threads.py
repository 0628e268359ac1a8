"""How a training process should use the CPU: threads that do not collapse, bf16 where native.

torch's CPU threads spin-wait for each other at every small op; with more threads than free
cores one of them waits on a busy core and a DDPG update takes ~9x longer (measured: 90 ms
instead of ~10 ms with 2 threads while another process held one of 2 cores). So the trainer
caps its threads at the cores that are free (the process's CPU affinity less the 1-minute load
average, at least 1) and says so. bf16 matmuls need AVX-512 (bf16) or AMX: on an AVX2-only CPU
torch emulates them, and a 6 x 256 x 400 x 300 batched matmul took 201 ms in bf16 against 5.8 ms
in fp32 (an AMD EPYC with AVX2, one thread, two training jobs on the cores), so the trainer
warns before such a run.
"""

from __future__ import annotations

import os
import sys

import torch


def free_cores() -> int:
    """Cores this process may run on that other processes are not using (at least 1)."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return max(1, int((cores or 1) - os.getloadavg()[0] + 0.5))


def cap_threads(requested: int | None = None) -> int:
    """Set torch's thread count to ``requested`` (default: its current one) capped at
    :func:`free_cores`, warning on stderr when capped; returns the count in force."""
    want = torch.get_num_threads() if requested is None else int(requested)
    free = free_cores()
    if want > free:
        print(
            f"warning: {want} torch threads asked for but only {free} core(s) are free "
            f"(load {os.getloadavg()[0]:.1f}); using {free} (more would spin-wait on busy "
            "cores and slow every update several-fold)",
            file=sys.stderr,
        )
        want = free
    torch.set_num_threads(want)
    return want


def native_bf16() -> bool:
    """Whether this CPU runs bf16 matmuls natively: torch's AVX-512 kernels (with AMX where the
    CPU has it) or ARM's SVE256 ones; AVX2 and older emulate them."""
    return torch.backends.cpu.get_cpu_capability() in ("AVX512", "SVE256")


def warn_emulated_bf16(bf16: bool) -> None:
    """Warn on stderr when bf16 is asked for on a CPU without native bf16 matmuls."""
    if bf16 and not torch.cuda.is_available() and not native_bf16():
        print(
            f"warning: bf16 asked for, but this CPU ({torch.backends.cpu.get_cpu_capability()}) "
            "has no native bf16 matmuls: torch emulates them, tens of times slower than fp32; "
            "leave --bf16 off here",
            file=sys.stderr,
        )
