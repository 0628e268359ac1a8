"""Real (tiny) PDDPG training: stacked slots equal single runs, resume continues identically,
and the ``fishmj train`` command end to end."""

import copy
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import torch

from fishmj.cli import main
from fishmj.controllers import make_controller
from fishmj.training.agent import DDPG
from fishmj.training.config import TrainConfig
from fishmj.training.threads import warn_emulated_bf16
from fishmj.training.trainer import Trainer

TINY = dict(
    episodes=3,
    hidden=(64, 48),  # the paper's 400 x 300 cost ~10x more per update, and resumes are the same
    task_kwargs={"time_limit": 4.0},
    learning_starts=30,
    batch_size=32,
    lr=1e-3,
    checkpoint_every=1,
    plant="analytic",
)


def _log(path: Path) -> np.ndarray:
    return np.loadtxt(path / "log.csv", delimiter=",", skiprows=1, ndmin=2)


def _same_policy(a: Path, b: Path) -> bool:
    za, zb = np.load(a), np.load(b)
    return za.files == zb.files and all(
        np.array_equal(za[k], zb[k], equal_nan=za[k].dtype.kind == "f") for k in za.files
    )


def _random_batch(g: torch.Generator, k: int, n: int = 64) -> dict[str, torch.Tensor]:
    return {
        "obs": torch.randn(k, n, 2, generator=g) * 5,
        "act": torch.rand(k, n, 2, generator=g),
        "next_obs": torch.randn(k, n, 2, generator=g) * 5,
        "reward": -torch.rand(k, n, 1, generator=g) * 5,
        "terminal": (torch.rand(k, n, 1, generator=g) < 0.1).float(),
    }


@pytest.mark.parametrize("bf16", [False, True])
def test_stacked_updates_equal_single_updates(bf16):
    """K = 3 stacked slots and three K = 1 agents, same seeds and same batches: after 20 DDPG
    updates every slot's weights agree (float round-off only). Hidden layers 64 x 48 as in
    TINY: the paper's 400 x 300 run the same code ~10x slower (emulated bf16: ~12 s)."""
    torch.set_num_threads(1)
    hidden = TINY["hidden"]
    cfg = TrainConfig(seeds=[0, 1, 2], lr=1e-3, bf16=bf16, hidden=hidden)
    stacked = DDPG(cfg, [torch.Generator().manual_seed(s) for s in cfg.seeds])
    singles = [
        DDPG(
            TrainConfig(seeds=[s], lr=1e-3, bf16=bf16, hidden=hidden),
            [torch.Generator().manual_seed(s)],
        )
        for s in cfg.seeds
    ]
    g = torch.Generator().manual_seed(99)
    for _ in range(20):
        b = _random_batch(g, 3)
        losses = stacked.update(b)
        for k, agent in enumerate(singles):
            single_losses = agent.update({f: t[k : k + 1] for f, t in b.items()})
            for a, s in zip(losses, single_losses):
                assert torch.allclose(a[k], s[0], rtol=1e-5)
    # Round-off depends on the CPU's matmul kernels (at 400 x 300: 1.3e-6 on an AVX2 CPU, below
    # 1e-6 with AVX-512; at 64 x 48 less); a wrong update is off by about one Adam step,
    # lr = 1e-3, a hundred times more.
    for k, agent in enumerate(singles):
        for name in ("actor", "critic", "actor_target", "critic_target"):
            for p_k, p_1 in zip(getattr(stacked, name), getattr(agent, name)):
                assert torch.allclose(p_k[k], p_1[0], atol=1e-5)


def _autograd_mlp(params: list[torch.Tensor], x: torch.Tensor, bf16: bool) -> torch.Tensor:
    with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
        for i in range(0, len(params), 2):
            x = torch.baddbmm(params[i + 1], x, params[i])
            x = torch.relu(x) if i < len(params) - 2 else x
    return x.float()


def _autograd_update(agent: DDPG, b: dict[str, torch.Tensor]) -> None:
    """The DDPG update written with autograd and autocast (what DDPG.update replaces)."""
    cfg, mlp = agent.cfg, _autograd_mlp
    with torch.no_grad():
        next_act = torch.tanh(mlp(agent.actor_target, b["next_obs"], cfg.bf16))
        q_next = mlp(agent.critic_target, torch.cat([b["next_obs"], next_act], -1), cfg.bf16)
        y = b["reward"] + cfg.gamma * (1.0 - b["terminal"]) * q_next
    q = mlp(agent.critic, torch.cat([b["obs"], b["act"]], -1), cfg.bf16)
    agent.critic_opt.zero_grad(set_to_none=True)
    (q - y).square().mean(dim=(1, 2)).sum().backward()
    agent.critic_opt.step()
    act = torch.tanh(mlp(agent.actor, b["obs"], cfg.bf16))
    frozen = [p.detach() for p in agent.critic]
    actor_loss = -mlp(frozen, torch.cat([b["obs"], act], -1), cfg.bf16).mean(dim=(1, 2))
    agent.actor_opt.zero_grad(set_to_none=True)
    actor_loss.sum().backward()
    agent.actor_opt.step()
    with torch.no_grad():
        torch._foreach_lerp_(agent.actor_target, agent.actor, cfg.tau)
        torch._foreach_lerp_(agent.critic_target, agent.critic, cfg.tau)


@pytest.mark.parametrize("bf16", [False, True])
def test_update_equals_autograd_update(bf16):
    """The explicit chain rule, bf16 weight copies, the int16 ReLU and FusedAdam give autograd's
    and torch.optim.Adam's numbers: after 10 updates of K = 2 slots the weights agree with an
    autograd + autocast run."""
    torch.set_num_threads(1)
    cfg = TrainConfig(seeds=[0, 1], lr=1e-3, bf16=bf16, hidden=(64, 48))
    ours, ref = (DDPG(cfg, [torch.Generator().manual_seed(s) for s in cfg.seeds]) for _ in "ab")
    ref.actor_opt = torch.optim.Adam(ref.actor, lr=cfg.lr, fused=True)  # torch's own Adam
    ref.critic_opt = torch.optim.Adam(ref.critic, lr=cfg.lr, fused=True)
    g = torch.Generator().manual_seed(7)
    for _ in range(10):
        b = _random_batch(g, 2)
        ours.update(b)
        _autograd_update(ref, b)
    for name in ("actor", "critic", "actor_target", "critic_target"):
        for p, r in zip(getattr(ours, name), getattr(ref, name)):
            assert torch.allclose(p, r, rtol=1e-5, atol=1e-6)


def test_bf16_agent_state_dict_round_trip():
    """A bf16 agent loaded from another's state dict continues with the same numbers (its bf16
    weight copies are refreshed from the loaded fp32 weights)."""
    torch.set_num_threads(1)
    cfg = TrainConfig(seeds=[0, 1], lr=1e-3, bf16=True)
    a = DDPG(cfg, [torch.Generator().manual_seed(s) for s in cfg.seeds])
    g = torch.Generator().manual_seed(3)
    for _ in range(3):
        a.update(_random_batch(g, 2))
    b = DDPG(cfg, [torch.Generator().manual_seed(s + 10) for s in cfg.seeds])
    b.load_state_dict(copy.deepcopy(a.state_dict()))  # as through a checkpoint file: no sharing
    batch = _random_batch(g, 2)
    for x, y in zip(a.update(batch), b.update(batch)):
        assert torch.equal(x, y)
    assert all(torch.equal(p, q) for p, q in zip(a.critic, b.critic))


def test_stacked_run_matches_single_run_curve(tmp_path):
    """A stacked 2-slot run logs the same first episodes as each slot's single run (the closed
    loop amplifies float round-off, so later episodes only agree approximately)."""
    torch.set_num_threads(1)
    cfg = dict(TINY, episodes=2)
    stacked = Trainer(TrainConfig(seeds=[3], nps=[0, 5], **cfg), tmp_path / "k2")
    stacked.run(progress=False)
    rows = _log(tmp_path / "k2")
    for k, (seed, n_p) in enumerate(stacked.cfg.slots):
        Trainer(TrainConfig(seeds=[seed], nps=[n_p], **cfg), tmp_path / f"s{k}").run(progress=False)
        assert np.allclose(rows[rows[:, 0] == k][:, 1:], _log(tmp_path / f"s{k}")[:, 1:], rtol=1e-4)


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
        assert _same_policy(tmp_path / "full" / f, tmp_path / "cut" / f)


def _train_cmd(out: Path, *extra: str) -> list[str]:
    return [
        str(Path(sys.executable).parent / "fishmj"),
        "train",
        "--episodes",
        "4",
        "--hidden",
        "64,48",
        "--task-arg",
        "time_limit=4",
        "--learning-starts",
        "30",
        "--batch-size",
        "32",
        "--lr",
        "1e-3",
        "--seed",
        "2",
        "--checkpoint-every",
        "1",
        "--plant",
        "analytic",
        "--no-progress",
        "--out",
        str(out),
        *extra,
    ]


@pytest.fixture(scope="module")
def full_run(tmp_path_factory) -> Path:
    """The uninterrupted 4-episode run of ``_train_cmd`` (in-process): the baseline that the
    killed and the grown runs must reproduce (each xdist worker runs its own)."""
    out = tmp_path_factory.mktemp("train") / "full"
    assert main(_train_cmd(out)[1:]) == 0
    return out


def test_resume_after_sigkill_of_real_command(tmp_path, full_run):
    """The ``fishmj train`` process killed hard after a periodic checkpoint, then the same
    command with ``--resume`` (in-process, as is the baseline): same log, same policy."""
    proc = subprocess.Popen(_train_cmd(tmp_path / "cut"), stderr=subprocess.DEVNULL)
    log = tmp_path / "cut" / "log.csv"
    while proc.poll() is None and (not log.exists() or len(log.read_text().splitlines()) < 3):
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    if proc.returncode == 0:
        pytest.skip("run finished before the signal")
    assert main(_train_cmd(tmp_path / "cut", "--resume")[1:]) == 0
    assert np.array_equal(_log(full_run), _log(tmp_path / "cut"))
    assert _same_policy(full_run / "policy_s2_np5.npz", tmp_path / "cut/policy_s2_np5.npz")


def test_sigint_checkpoints_and_resumes_identically(tmp_path):
    torch.set_num_threads(1)
    cfg = TrainConfig(**TINY)
    Trainer(cfg, tmp_path / "full").run(progress=False)
    cut = Trainer(cfg, tmp_path / "cut")

    def interrupt() -> None:
        while cut.steps < 45:
            time.sleep(0.001)
        os.kill(os.getpid(), signal.SIGINT)

    threading.Thread(target=interrupt, daemon=True).start()
    assert cut.run(progress=False) == "interrupted"
    assert Trainer(cfg, tmp_path / "cut", resume=True).run(progress=False) == "finished"
    assert np.array_equal(_log(tmp_path / "full"), _log(tmp_path / "cut"))
    assert _same_policy(tmp_path / "full/policy_s0_np5.npz", tmp_path / "cut/policy_s0_np5.npz")


def test_checkpoint_loads_without_unpickling_code(tmp_path):
    Trainer(TrainConfig(**TINY), tmp_path).run(max_steps=35, progress=False)
    sd = torch.load(tmp_path / "checkpoint.pt", weights_only=True)
    assert {"agent", "rng", "buffer.obs", "env.states"} <= set(sd)


def test_train_command_tiny_budget(tmp_path, capsys):
    out = tmp_path / "run"
    rc = main(
        [
            "train",
            "--role",
            "follower",
            "--episodes",
            "2",
            "--task-arg",
            "time_limit=3",
            "--learning-starts",
            "20",
            "--batch-size",
            "16",
            "--out",
            str(out),
            "--no-progress",
            "--json",
        ]
    )
    assert rc == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["status"] == "finished" and summary["slots"][0]["episodes"] == 2
    header = (out / "log.csv").read_text().splitlines()[0].split(",")
    assert {"return", "actor_loss", "critic_loss", "done"} <= set(header)
    ctrl = make_controller("pddpg", role="follower", policy=out / "policy_s0_np5.npz")
    action = ctrl.act(np.array([2.0, 2.0, 0.0, 0.0, 0.0, 0.0]), np.array([5.0, 5.0]))
    assert 0.0 <= action[0] <= 8.0 and -6.0 <= action[1] <= 6.0
    assert ctrl.fixed_d_max == 6.0


@pytest.mark.parametrize(
    "argv, word",
    [
        (["train", "--plant", "nope"], "--plant"),
        (["train", "--seed", "x"], "--seed"),
        (["train", "--lr", "nan"], "lr"),
    ],
)
def test_train_bad_input_exits_2(argv, word, capsys, tmp_path):
    assert main([*argv, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and word in err[0]


def test_resume_with_more_episodes_is_the_longer_run(tmp_path, full_run):
    """A finished run of 2 episodes, resumed with ``--episodes 4``, gives the log and policy of
    the 4-episode run; fewer episodes than the run's is refused."""
    short = [a if a != "4" else "2" for a in _train_cmd(tmp_path / "grown")[1:]]
    assert main(short) == 0
    assert main([*_train_cmd(tmp_path / "grown", "--resume")[1:]]) == 0
    assert np.array_equal(_log(full_run), _log(tmp_path / "grown"))
    assert _same_policy(full_run / "policy_s2_np5.npz", tmp_path / "grown/policy_s2_np5.npz")
    fewer = [a if a != "4" else "3" for a in _train_cmd(tmp_path / "grown", "--resume")[1:]]
    assert main(fewer) == 2


def test_bf16_on_a_cpu_without_native_bf16_is_warned(capsys, monkeypatch):
    monkeypatch.setattr(torch.backends.cpu, "get_cpu_capability", lambda: "AVX2")
    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    warn_emulated_bf16(True)
    assert "no native bf16" in capsys.readouterr().err
    warn_emulated_bf16(False)
    monkeypatch.setattr(torch.backends.cpu, "get_cpu_capability", lambda: "AVX512")
    warn_emulated_bf16(True)
    assert capsys.readouterr().err == ""


def test_fused_adam_is_torchs_adam_bit_for_bit():
    """FusedAdam calls torch's fused kernel itself (no torch._dynamo import): the same
    parameters as torch.optim.Adam(fused=True) after 5 steps, and each loads the other's
    state_dict."""
    from fishmj.training.adam import FusedAdam

    g = torch.Generator().manual_seed(0)
    shapes = [(2, 4, 8), (2, 1, 8)]
    ours = [torch.randn(s, generator=g) for s in shapes]
    theirs = [torch.nn.Parameter(p.clone()) for p in ours]
    mine, torch_adam = FusedAdam(ours, 1e-3), torch.optim.Adam(theirs, lr=1e-3, fused=True)
    for _ in range(5):
        grads = [torch.randn(s, generator=g) for s in shapes]
        mine.step([x.clone() for x in grads])
        for p, x in zip(theirs, grads):
            p.grad = x.clone()
        torch_adam.step()
    assert all(torch.equal(p, q) for p, q in zip(ours, theirs))
    again = FusedAdam([p.clone() for p in ours], 1e-3)
    again.load_state_dict(torch_adam.state_dict())
    assert all(torch.equal(a, b) for a, b in zip(again.exp_avg_sqs, mine.exp_avg_sqs))
    torch.optim.Adam([torch.nn.Parameter(p.clone()) for p in ours]).load_state_dict(
        mine.state_dict()
    )
