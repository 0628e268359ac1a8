"""Test-session settings: one torch thread per process, so the two xdist workers that README's
test command starts on a 2-core machine do not spin-wait on each other's cores; the processes
the tests start (spawned study workers, ``fishmj`` subprocesses) inherit OMP_NUM_THREADS=1 and
start with one thread too."""

import os

import pytest
import torch

torch.set_num_threads(1)
os.environ.setdefault("OMP_NUM_THREADS", "1")


@pytest.fixture
def short_cells(monkeypatch):
    """A smaller budget, the same cells, for the study commands, which have no time-limit flag:
    ``fishmj eval`` cells end by 20 s (the suite's own limits: 30-60 s; 20 s is the end of the
    followers' metric window, SQUARE_WINDOW_S) and ``fishmj robustness --quick``'s fish/cruise
    ones by 8 s (not 20: LOS reaches its target by then, untrained policies never do)."""
    from fishmj.studies import evaluate, robustness_grid

    monkeypatch.setitem(robustness_grid.QUICK_TIME_LIMITS, "fish/cruise", 8.0)
    default = evaluate.default_time_limit
    monkeypatch.setattr(evaluate, "default_time_limit", lambda t: min(default(t), 20.0))
