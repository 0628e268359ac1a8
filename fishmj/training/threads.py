"""How a training process should use the CPU: threads that do not collapse, bf16 where native.

torch's CPU threads spin-wait for each other at every small op; with more threads than free
cores one of them waits on a busy core and a DDPG update takes many times longer
(experiments/retired_in_issue_41/README.md). So the trainer
caps its threads at the cores that are free (the process's CPU affinity less the CPUs busy
over a quarter second, read from /proc/stat while this process sleeps; the 1-minute load
average where there is no /proc/stat, at least 1) and says so. The load average alone lags:
a minute after a job has ended it still counts that job's cores as busy.

bf16 matmuls need AVX-512 (bf16) or AMX: on an AVX2-only CPU torch emulates them, far slower
than fp32 (experiments/retired_in_issue_41/README.md), so the trainer warns before such a run.
"""

from __future__ import annotations

import os
import sys
import time

import torch


def _cpu_times(stat: str = "/proc/stat") -> tuple[int, int, int]:
    """(busy, total) jiffies of all CPUs together and the number of CPUs, from ``stat``."""
    with open(stat) as f:
        lines = f.read().splitlines()
    fields = [int(v) for v in lines[0].split()[1:]]
    idle = fields[3] + (fields[4] if len(fields) > 4 else 0)  # idle + iowait
    cpus = sum(1 for line in lines if line.startswith("cpu") and line[3:4].isdigit())
    return sum(fields[:8]) - idle, sum(fields[:8]), cpus


def busy_cpus(interval: float = 0.25, stat: str = "/proc/stat") -> float:
    """CPUs busy over the next ``interval`` s (this process sleeps through it, so they are
    other processes'); the 1-minute load average where ``stat`` cannot be read."""
    try:
        busy0, total0, cpus = _cpu_times(stat)
        time.sleep(interval)
        busy1, total1, _ = _cpu_times(stat)
    except (OSError, ValueError, IndexError):
        return os.getloadavg()[0]
    return cpus * (busy1 - busy0) / max(total1 - total0, 1)


def free_cores() -> int:
    """Cores this process may run on that other processes are not using (at least 1)."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return max(1, int((cores or 1) - busy_cpus() + 0.5))


def cap_threads(requested: int | None = None) -> int:
    """Set torch's thread count to ``requested`` (default: its current one) capped at
    :func:`free_cores`, warning on stderr when capped; returns the count in force."""
    want = torch.get_num_threads() if requested is None else int(requested)
    free = free_cores()
    if want > free:
        print(
            f"warning: {want} torch threads asked for but only {free} core(s) are free; "
            f"using {free} (more would spin-wait on busy cores and slow every update "
            "several-fold)",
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
