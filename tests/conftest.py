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


# The files whose tests take longest (CPU seconds on a 2-core machine: reproduce ~20, the
# battery, the trainer ~15, ...) run first, each file's tests together, the rest in the usual
# order: with README's ``-n auto`` and pyproject's ``--dist loadfile`` (a file on one worker, its
# module fixtures built once) the two workers then end on short files together. A name not found
# is no error.
SLOW_FIRST = (
    "test_reproduce.py",
    "test_pddpg_trainer.py",
    "test_bench_train.py",
    "test_sb3.py",
    "test_battery.py",
    "test_pddpg_policies.py",
    "test_follower_table.py",
    "test_returns.py",
    "test_studies_cli.py",
    "test_pddpg_sweep.py",
    "test_robustness_report.py",
    "test_bring_your_own.py",
    "test_front_door.py",
)


def pytest_collection_modifyitems(config, items):
    rank = {name: i for i, name in enumerate(SLOW_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable: the rest as found
