"""PDDPG training, Algorithm 1, for K stacked (seed, N_p) slots in one process.

Per environment step, for every slot at once: act with mu(s) plus Gaussian noise, step the plant,
store (s, a, s', r, terminal) with s' chosen by the predictive rule (``env.SuiteBatch.step``),
then one DDPG update on a sampled batch. Each slot runs its own episode
sequence; a slot's policy is taken when its ``episodes``-th episode ends (later lockstep steps
of a finished slot are discarded), so every slot's result is its single run's: the same
updates up to float round-off of the batched matmuls (which the closed loop amplifies over
episodes, as it would any change of BLAS kernel); see tests/test_pddpg_trainer.py.

Writes ``config.json`` first (so a folder with a log row always says what run it holds), logs
``log.csv`` (one row per slot and episode: return, mean actor and critic loss, Done),
checkpoints ``checkpoint.pt`` every ``checkpoint_every`` episodes and on SIGINT/SIGTERM, and
writes ``policy_s{seed}_np{N_p}.npz`` per slot and ``summary.json`` at the end.
"""

from __future__ import annotations

import json
import signal
import sys
import time
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from fishmj.controllers.pddpg.policy import save_policy
from fishmj.files import atomic_write_text, atomic_writer
from fishmj.training.agent import DDPG
from fishmj.training.buffer import ReplayBuffer
from fishmj.training.checkpoint import load_checkpoint, save_checkpoint
from fishmj.training.config import UPDATES_PER_STEP, YAW_RATE_THRESHOLD_DEG_S, TrainConfig
from fishmj.training.env import SuiteBatch
from fishmj.training.threads import cap_threads, warn_emulated_bf16

LOG_COLUMNS = [
    "slot",
    "seed",
    "np",
    "episode",
    "return",
    "actor_loss",
    "critic_loss",
    "done",
    "steps",
    "predicted_frac",
]
# The files a run writes into its folder (and --force replaces).
RUN_FILES = ("config.json", "log.csv", "checkpoint.pt", "checkpoint.tmp", "summary.json")
# Per-slot running sums of the current episode.
_ACC = ["return", "actor_loss", "critic_loss", "updates", "steps", "predicted", "reached"]


class Trainer:
    """Owns everything a run needs to continue identically after a checkpoint."""

    def __init__(self, cfg: TrainConfig, out_dir: str | Path, resume: bool = False):
        self.cfg, self.out = cfg, Path(out_dir)
        self.out.mkdir(parents=True, exist_ok=True)
        self.k = len(cfg.slots)
        self.gens = [torch.Generator().manual_seed(seed) for seed, _ in cfg.slots]
        self.agent = DDPG(cfg, self.gens)
        self.env = SuiteBatch(cfg, self.gens)
        self.buffer = ReplayBuffer(self.k, cfg.buffer_size, cfg.obs_dim)
        self.acc = torch.zeros(self.k, len(_ACC), dtype=torch.float64)
        self.episodes_done = torch.zeros(self.k, dtype=torch.int64)
        self.rows: list[list[float]] = []
        self.steps = 0
        self.updates = 0
        self.train_seconds = 0.0
        self._stop = False
        if resume:
            self._load(load_checkpoint(self.out / "checkpoint.pt"))
        self._write_config()
        self._write_log_header()

    # ---- the algorithm -------------------------------------------------------------------
    def run(self, max_steps: int | None = None, progress: bool = True) -> str:
        """Train until every slot has ``episodes`` episodes (returns "finished"), ``max_steps``
        environment steps were taken in this call, or a signal arrives ("interrupted")."""
        cfg = self.cfg
        cap_threads()
        warn_emulated_bf16(cfg.bf16)
        old = {s: signal.signal(s, self._on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        bar = tqdm(
            total=cfg.episodes * self.k,
            initial=len(self.rows),
            disable=not progress,
            file=sys.stderr,
            unit="ep",
            dynamic_ncols=True,
        )
        t0, taken, status = time.perf_counter(), 0, "finished"
        try:
            while bool((self.episodes_done < cfg.episodes).any()):
                if self._stop or (max_steps is not None and taken >= max_steps):
                    status = "interrupted"
                    break
                self._step()
                taken += 1
                if len(self.rows) > bar.n:
                    bar.update(len(self.rows) - bar.n)
                    bar.set_postfix_str(self._postfix())
        finally:
            self.train_seconds += time.perf_counter() - t0
            bar.close()
            for s, h in old.items():
                signal.signal(s, h)
        self.save()
        if status == "finished":
            self._write_summary()
        return status

    def _step(self) -> None:
        cfg = self.cfg
        obs = torch.from_numpy(self.env.obs()).float()
        if self.steps < cfg.learning_starts:
            act = torch.stack([torch.rand(2, generator=g) for g in self.gens]) * 2.0 - 1.0
        else:
            noise = torch.stack([torch.randn(2, generator=g) for g in self.gens])
            act = (self.agent.act(obs) + cfg.exploration_noise * noise).clamp(-1.0, 1.0)
        tr = self.env.step(act.numpy().astype(np.float64))
        self.buffer.add(
            **{
                f: torch.as_tensor(tr[f], dtype=torch.float32)
                for f in ("obs", "act", "next_obs", "reward", "terminal")
            }
        )
        self.acc[:, 0] += torch.from_numpy(tr["real_reward"])
        self.acc[:, 4] += 1
        self.acc[:, 5] += torch.from_numpy(tr["predicted"].astype(float))
        self.acc[:, 6] = torch.maximum(self.acc[:, 6], torch.from_numpy(tr["success"] * 1.0))
        if self.steps >= cfg.learning_starts and self.buffer.size >= 1:
            for _ in range(UPDATES_PER_STEP):
                c_loss, a_loss = self.agent.update(self.buffer.sample(cfg.batch_size, self.gens))
                self.acc[:, 1] += a_loss.double()
                self.acc[:, 2] += c_loss.double()
                self.acc[:, 3] += 1
                self.updates += 1
        self.steps += 1
        logged = [k for k in np.flatnonzero(tr["ended"]) if self._end_episode(int(k))]
        if any(int(self.episodes_done[k]) % cfg.checkpoint_every == 0 for k in logged):
            self.save()

    def _end_episode(self, k: int) -> bool:
        """Log slot k's episode, Done = the target was reached (False, and nothing logged, for a
        finished slot idling in lockstep)."""
        if int(self.episodes_done[k]) >= self.cfg.episodes:
            self.acc[k] = 0
            return False
        seed, n_p = self.cfg.slots[k]
        ret, a_sum, c_sum, n_upd, n_steps, n_pred, reached = self.acc[k].tolist()
        row = [
            k,
            seed,
            n_p,
            int(self.episodes_done[k]),
            ret,
            a_sum / max(n_upd, 1),
            c_sum / max(n_upd, 1),
            reached,
            n_steps,
            n_pred / max(n_steps, 1),
        ]
        self.rows.append(row)
        with (self.out / "log.csv").open("a") as fh:
            fh.write(_csv_line(row))
        self.acc[k] = 0
        self.episodes_done[k] += 1
        done = int(self.episodes_done[k])
        if done == self.cfg.episodes:
            self.export_policy(k, self.out / f"policy_s{seed}_np{n_p}.npz")
        return True

    # ---- files -------------------------------------------------------------------------
    def export_policy(self, k: int, path: Path) -> None:
        """Slot k's current actor as a policy ``.npz`` (see ``checkpoint.save_policy``)."""
        save_policy(path, self.agent.slot_actor(k), self.policy_meta(self.cfg.slots[k][1]))

    def policy_meta(self, n_p: int) -> dict[str, float | str]:
        """What a controller needs besides the weights (see ``fishmj.controllers.pddpg``)."""
        c = self.cfg
        return {
            "role": c.role,
            "n_p": n_p,
            "thrust_half_range": c.thrust_half_range,
            "moment_limit": c.moment_limit,
            "d_max": float("nan") if c.d_max is None else c.d_max,
            "yaw_rate_threshold_deg_s": YAW_RATE_THRESHOLD_DEG_S,
            "observation": c.observation,
            "predict_target": c.predict_target,
        }

    def save(self) -> None:
        state = {
            "config": json.dumps(self.cfg.to_dict()),
            "steps": self.steps,
            "updates": self.updates,
            "train_seconds": self.train_seconds,
            "acc": self.acc.clone(),
            "episodes_done": self.episodes_done.clone(),
            "rows": torch.tensor(self.rows, dtype=torch.float64).reshape(-1, len(LOG_COLUMNS)),
            "rng": [g.get_state() for g in self.gens],
            "agent": self.agent.state_dict(),
            **self.buffer.state_dict(),
            **self.env.state_dict(),
        }
        save_checkpoint(self.out / "checkpoint.pt", state)
        self._write_config()

    def _load(self, sd: dict) -> None:
        self.steps, self.updates = int(sd["steps"]), int(sd["updates"])
        self.train_seconds = float(sd["train_seconds"])
        self.acc, self.episodes_done = sd["acc"].clone(), sd["episodes_done"].clone()
        self.rows = [
            [int(v) if i in (0, 1, 2, 3) else v for i, v in enumerate(r)]
            for r in sd["rows"].tolist()
        ]
        for g, s in zip(self.gens, sd["rng"]):
            g.set_state(s)
        self.agent.load_state_dict(sd["agent"])
        self.buffer.load_state_dict(sd)
        self.env.load_state_dict(sd)

    def _write_config(self) -> None:
        atomic_write_text(self.out / "config.json", json.dumps(self.cfg.to_dict(), indent=1))

    def _write_log_header(self) -> None:
        """(Re)write log.csv atomically: the header and the rows up to the checkpoint being
        resumed (a row a kill tore after it is dropped)."""
        with atomic_writer(self.out / "log.csv") as fh:
            fh.write(",".join(LOG_COLUMNS) + "\n")
            fh.writelines(_csv_line(row) for row in self.rows)

    def summary(self) -> dict:
        """Per-slot figures of the run: final Done rate and return over the last 10%."""
        rows = np.array(self.rows, dtype=float).reshape(-1, len(LOG_COLUMNS))
        slots = []
        for k, (seed, n_p) in enumerate(self.cfg.slots):
            r = rows[rows[:, 0] == k]
            tail = r[-max(1, len(r) // 10) :]
            slots.append(
                {
                    "seed": seed,
                    "np": n_p,
                    "episodes": len(r),
                    "final_return": float(tail[:, 4].mean()) if len(r) else None,
                    "final_done_rate": float(tail[:, 7].mean()) if len(r) else None,
                    "done_total": int(r[:, 7].sum()),
                }
            )
        updates = self.updates * self.k
        return {
            "out": str(self.out),
            "slots": slots,
            "env_steps": self.steps,
            "train_seconds": round(self.train_seconds, 1),
            "seed_updates_per_s": round(updates / max(self.train_seconds, 1e-9), 1),
        }

    def _write_summary(self) -> None:
        atomic_write_text(self.out / "summary.json", json.dumps(self.summary(), indent=1))

    def _postfix(self) -> str:
        recent = self.rows[-20 * self.k :]
        ret = np.mean([r[4] for r in recent])
        done = np.mean([r[7] for r in recent])
        return f"ep {int(self.episodes_done.min())} R {ret:.1f} done {done:.2f}"

    def _on_signal(self, signum, frame) -> None:
        self._stop = True


def _csv_line(row: list) -> str:
    return ",".join(repr(float(v)) if isinstance(v, float) else str(v) for v in row) + "\n"


def run_files(out_dir: str | Path) -> list[Path]:
    """The files of an earlier run in ``out_dir`` (empty: none is there)."""
    out = Path(out_dir)
    return [p for p in map(out.joinpath, RUN_FILES) if p.exists()] + sorted(
        out.glob("policy_s*_np*.npz")
    )
