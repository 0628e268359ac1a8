"""Test-session settings: one torch thread per process, so the two xdist workers that README's
test command starts on a 2-core machine do not spin-wait on each other's cores."""

import torch

torch.set_num_threads(1)
