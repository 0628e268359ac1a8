"""Grids of PDDPG training runs (seeds x N_p) and their Fig. 3 / Fig. 4 curves.

Each job is one ``fishmj train`` process (one thread) writing into its own folder under the
sweep folder; by default a job trains all seeds of one N_p stacked (``stack="seeds"``), or one
(seed, N_p) slot per job (``"none"``), or the whole grid in one process (``"all"``). A job with a
``summary.json`` is skipped and one with a checkpoint resumes, so a sweep can be re-run after a
kill. Jobs run as local processes (``backend="local"``, ``jobs`` at a time) or as Ray tasks of
one CPU each (``backend="ray"``; ``ray.init(address=...)`` joins a cluster, default local).
Curves are the mean over seeds with min-max shading, Done summed over seeds (Fig. 3).
"""

from __future__ import annotations

import csv
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fishmj.errors import InputError


@dataclass
class Job:
    """One training process: its slots and its output folder."""

    seeds: list[int]
    nps: list[int]
    out: Path

    def command(self, train_args: list[str]) -> list[str]:
        exe = Path(sys.executable).parent / "fishmj"
        cmd = [str(exe), "train", "--seed", ",".join(map(str, self.seeds)),
               "--np", ",".join(map(str, self.nps)), "--out", str(self.out), "--threads", "1",
               "--no-progress", "--json", *train_args]
        if (self.out / "checkpoint.pt").is_file():
            cmd.append("--resume")
        return cmd


def plan(seeds: list[int], nps: list[int], out: Path, stack: str = "seeds") -> list[Job]:
    """The jobs of a sweep (see the module docstring for ``stack``)."""
    if stack == "seeds":
        return [Job(seeds, [n], out / f"np{n}") for n in nps]
    if stack == "none":
        return [Job([s], [n], out / f"s{s}_np{n}") for n in nps for s in seeds]
    if stack == "all":
        return [Job(seeds, nps, out / "all")]
    raise InputError(f"--stack {stack!r}: expected seeds, none or all")


def _run_one(cmd: list[str], log: Path) -> int:
    log.parent.mkdir(parents=True, exist_ok=True)
    with log.open("a") as fh:
        return subprocess.run(cmd, stdout=fh, stderr=subprocess.STDOUT).returncode


def run(jobs: list[Job], train_args: list[str], backend: str = "local", workers: int = 2,
        ray_address: str | None = None) -> dict:
    """Run the jobs not yet finished; returns {job folder: exit status} and the wall time."""
    todo = [j for j in jobs if not (j.out / "summary.json").is_file()]
    t0 = time.perf_counter()
    cmds = [(j.command(train_args), j.out / "train.out") for j in todo]
    if backend == "local":
        with ThreadPoolExecutor(max_workers=workers) as pool:
            codes = list(pool.map(lambda c: _run_one(*c), cmds))
    elif backend == "ray":
        try:
            import ray
        except ImportError:
            raise InputError("--backend ray: ray is not installed (pip install 'fishmj[ray]')") \
                from None
        ray.init(address=ray_address, num_cpus=None if ray_address else workers,
                 include_dashboard=False, ignore_reinit_error=True, log_to_driver=False)
        task = ray.remote(num_cpus=1)(_run_one)
        codes = ray.get([task.remote(*c) for c in cmds])
        ray.shutdown()
    else:
        raise InputError(f"--backend {backend!r}: expected local or ray")
    return {"status": {str(j.out): c for j, c in zip(todo, codes)},
            "wall_s": round(time.perf_counter() - t0, 1)}


def read_logs(jobs: list[Job]) -> dict[int, dict[int, np.ndarray]]:
    """{N_p: {seed: rows (episodes, [return, actor_loss, critic_loss, done])}} of all jobs."""
    out: dict[int, dict[int, np.ndarray]] = {}
    for j in jobs:
        path = j.out / "log.csv"
        if not path.is_file():
            continue
        with path.open() as fh:
            rows = list(csv.DictReader(fh))
        for seed in {int(r["seed"]) for r in rows}:
            for n_p in {int(r["np"]) for r in rows}:
                mine = [r for r in rows if int(r["seed"]) == seed and int(r["np"]) == n_p]
                out.setdefault(n_p, {})[seed] = np.array(
                    [[float(r[k]) for k in ("return", "actor_loss", "critic_loss", "done")]
                     for r in mine])
    return out


def curves(logs: dict[int, dict[int, np.ndarray]], smooth: int = 1) -> dict[int, dict]:
    """Per N_p: mean, min and max over seeds of each column (moving average ``smooth``), over
    the episodes every seed has; Done summed over seeds."""
    result = {}
    for n_p, by_seed in sorted(logs.items()):
        n = min(len(r) for r in by_seed.values())
        if n == 0:
            continue
        stack = np.stack([r[:n] for r in by_seed.values()])  # (seeds, episodes, 4)
        if smooth > 1:
            stack = np.apply_along_axis(_moving_average, 1, stack, smooth)
        result[n_p] = {"seeds": len(by_seed), "episodes": n, "mean": stack.mean(0),
                       "min": stack.min(0), "max": stack.max(0), "done_sum": stack[..., 3].sum(0)}
    return result


def _moving_average(x: np.ndarray, window: int) -> np.ndarray:
    """Trailing mean over ``window`` episodes (the first ones padded with the first value)."""
    padded = np.pad(x, (window - 1, 0), mode="edge")
    return np.convolve(padded, np.ones(window) / window, "valid")


def plot(c: dict[int, dict], out: Path, fig3_np: int) -> list[str]:
    """fig3.png (reward, actor loss, critic loss, Done of ``fig3_np``) and fig4.png (reward per
    N_p); mean lines with min-max shading."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    if fig3_np in c:
        d = c[fig3_np]
        fig, axes = plt.subplots(1, 4, figsize=(16, 3.5))
        for i, (ax, name) in enumerate(zip(axes, ("reward", "actor loss", "critic loss"))):
            x = np.arange(d["episodes"])
            ax.plot(x, d["mean"][:, i])
            ax.fill_between(x, d["min"][:, i], d["max"][:, i], alpha=0.3)
            ax.set(title=name, xlabel="episode")
        axes[3].plot(d["done_sum"])
        axes[3].set(title=f"Done (sum of {d['seeds']} seeds)", xlabel="episode")
        fig.suptitle(f"PDDPG training, N_p = {fig3_np} (Fig. 3)")
        fig.tight_layout()
        fig.savefig(out / "fig3.png", dpi=110)
        plt.close(fig)
        written.append(str(out / "fig3.png"))
    fig, ax = plt.subplots(figsize=(7, 4))
    for n_p, d in c.items():
        x = np.arange(d["episodes"])
        ax.plot(x, d["mean"][:, 0], label=f"N_p = {n_p}")
        ax.fill_between(x, d["min"][:, 0], d["max"][:, 0], alpha=0.2)
    ax.set(xlabel="episode", ylabel="episode reward", title="Reward under different N_p (Fig. 4a)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "fig4.png", dpi=110)
    plt.close(fig)
    written.append(str(out / "fig4.png"))
    return written


def summarise(c: dict[int, dict], tail: int = 50) -> dict:
    """Per N_p: mean return and Done rate over the last ``tail`` episodes (mean over seeds)."""
    out = {}
    for n_p, d in c.items():
        t = min(tail, d["episodes"])
        out[str(n_p)] = {"seeds": d["seeds"], "episodes": d["episodes"],
                         "final_return": float(d["mean"][-t:, 0].mean()),
                         "final_done_rate": float(d["mean"][-t:, 3].mean())}
    return out
