"""Real (tiny) PDDPG training: stacked slots equal single runs, resume continues identically,
and the ``fishmj train`` command end to end."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch

from fishmj.cli import main
from fishmj.controllers import make_controller
from fishmj.pddpg.config import TrainConfig
from fishmj.pddpg.trainer import Trainer

TINY = dict(episodes=3, steps_per_episode=40, learning_starts=30, batch_size=32, lr=1e-3,
            checkpoint_every=1)


def _log(path: Path) -> np.ndarray:
    return np.loadtxt(path / "log.csv", delimiter=",", skiprows=1, ndmin=2)


def test_stacked_slots_equal_single_runs(tmp_path):
    torch.set_num_threads(1)
    stacked = Trainer(TrainConfig(seeds=[3, 4], nps=[0, 5], **TINY), tmp_path / "k4")
    stacked.run(progress=False)
    rows = _log(tmp_path / "k4")
    for k, (seed, n_p) in enumerate(stacked.cfg.slots):
        single = Trainer(TrainConfig(seeds=[seed], nps=[n_p], **TINY), tmp_path / f"s{k}")
        single.run(progress=False)
        mine = rows[rows[:, 0] == k][:, 1:]
        assert np.allclose(mine, _log(tmp_path / f"s{k}")[:, 1:], rtol=1e-5, atol=1e-5)
        w_stacked = np.load(tmp_path / "k4" / f"policy_s{seed}_np{n_p}.npz")["W2"]
        w_single = np.load(tmp_path / f"s{k}" / f"policy_s{seed}_np{n_p}.npz")["W2"]
        assert np.allclose(w_stacked, w_single, atol=1e-5)


def test_resume_in_process_continues_identically(tmp_path):
    torch.set_num_threads(1)
    cfg = TrainConfig(seeds=[0, 1], **TINY)
    Trainer(cfg, tmp_path / "full").run(progress=False)
    part = Trainer(cfg, tmp_path / "cut")
    assert part.run(max_steps=57, progress=False) == "interrupted"
    del part
    assert Trainer(cfg, tmp_path / "cut", resume=True).run(progress=False) == "finished"
    assert np.array_equal(_log(tmp_path / "full"), _log(tmp_path / "cut"))
    for f in ("policy_s0_np5.npz", "policy_s1_np5.npz"):
        a, b = np.load(tmp_path / "full" / f), np.load(tmp_path / "cut" / f)
        assert all(np.array_equal(a[k], b[k]) for k in a.files)


def _train_cmd(out: Path, *extra: str) -> list[str]:
    return [sys.executable, "-m", "fishmj.cli", "train", "--episodes", "6", "--steps", "40",
            "--learning-starts", "30", "--batch-size", "32", "--lr", "1e-3", "--seed", "2",
            "--checkpoint-every", "1", "--no-progress", "--out", str(out), *extra]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_resume_after_kill_of_real_command(tmp_path, sig):
    full = subprocess.run(_train_cmd(tmp_path / "full"), capture_output=True, text=True)
    assert full.returncode == 0, full.stderr
    proc = subprocess.Popen(_train_cmd(tmp_path / "cut"), stderr=subprocess.PIPE, text=True)
    log = tmp_path / "cut" / "log.csv"
    while proc.poll() is None and (not log.exists() or len(log.read_text().splitlines()) < 3):
        time.sleep(0.02)
    os.kill(proc.pid, sig)
    proc.wait()
    if proc.returncode == 0:
        pytest.skip("run finished before the signal")
    resumed = subprocess.run(_train_cmd(tmp_path / "cut", "--resume"), capture_output=True,
                             text=True)
    assert resumed.returncode == 0, resumed.stderr
    assert np.array_equal(_log(tmp_path / "full"), _log(tmp_path / "cut"))
    a, b = np.load(tmp_path / "full/policy_s2_np5.npz"), np.load(tmp_path / "cut/policy_s2_np5.npz")
    assert all(np.array_equal(a[k], b[k]) for k in a.files)


def test_checkpoint_loads_without_unpickling_code(tmp_path):
    Trainer(TrainConfig(**TINY), tmp_path).run(max_steps=35, progress=False)
    sd = torch.load(tmp_path / "checkpoint.pt", weights_only=True)
    assert {"agent", "rng", "buffer.obs", "env.states"} <= set(sd)


def test_train_command_tiny_budget(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(["train", "--role", "follower", "--episodes", "2", "--steps", "30",
               "--learning-starts", "20", "--batch-size", "16", "--out", str(out),
               "--no-progress", "--json"])
    assert rc == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["status"] == "finished" and summary["slots"][0]["episodes"] == 2
    header = (out / "log.csv").read_text().splitlines()[0].split(",")
    assert {"return", "actor_loss", "critic_loss", "done"} <= set(header)
    ctrl = make_controller("pddpg", role="follower", policy=out / "policy_s0_np5.npz")
    action = ctrl.act(np.array([2.0, 2.0, 0.0, 0.0, 0.0, 0.0]), np.array([5.0, 5.0]))
    assert 0.0 <= action[0] <= 8.0 and -6.0 <= action[1] <= 6.0
    assert ctrl.fixed_d_max == 6.0


@pytest.mark.parametrize("argv, word", [
    (["train", "--plant", "nope"], "--plant"),
    (["train", "--seed", "x"], "--seed"),
    (["train", "--lr", "nan"], "lr"),
])
def test_train_bad_input_exits_2(argv, word, capsys, tmp_path):
    assert main([*argv, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and word in err[0]
