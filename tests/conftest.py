"""Test-session settings: one torch thread per process, so the two xdist workers that README's
test command starts on a 2-core machine do not spin-wait on each other's cores; the processes
the tests start (spawned study workers, ``fishmj`` subprocesses) inherit OMP_NUM_THREADS=1 and
start with one thread too."""

import os

import torch

torch.set_num_threads(1)
os.environ.setdefault("OMP_NUM_THREADS", "1")
