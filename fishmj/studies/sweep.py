"""Grids of PDDPG training runs (seeds x N_p) and their Fig. 3 / Fig. 4 curves.

Each job is one ``fishmj train`` process (one thread) writing into its own folder under the
sweep folder; by default a job trains all seeds of one N_p stacked (``stack="seeds"``), or one
(seed, N_p) slot per job (``"none"``), or the whole grid in one process (``"all"``). A job with a
``summary.json`` is skipped and one with a run started resumes, so a sweep can be re-run after a
kill. Jobs run as local processes (``backend="local"``, ``jobs`` at a time) or as Ray tasks of
one CPU each (``backend="ray"``; ``ray.init(address=...)`` joins a cluster, default local).
Curves are the mean over seeds with min-max shading, Done summed over seeds (Fig. 3).
"""

from __future__ import annotations

import csv
import math
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fishmj.errors import InputError
from fishmj.files import atomic_path
from fishmj.paths import read_text
from fishmj.studies import stats


@dataclass
class Job:
    """One training process: its slots and its output folder."""

    seeds: list[int]
    nps: list[int]
    out: Path

    def command(self, train_args: list[str]) -> list[str]:
        exe = Path(sys.executable).parent / "fishmj"
        cmd = [
            str(exe),
            "train",
            "--seed",
            ",".join(map(str, self.seeds)),
            "--np",
            ",".join(map(str, self.nps)),
            "--out",
            str(self.out),
            "--threads",
            "1",
            "--no-progress",
            "--json",
            *train_args,
        ]
        if (self.out / "config.json").is_file():  # a run was started there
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


def run(
    jobs: list[Job],
    train_args: list[str],
    backend: str = "local",
    workers: int = 2,
    ray_address: str | None = None,
) -> dict:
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
            raise InputError(
                "--backend ray: ray is not installed (pip install 'fishmj[ray]')"
            ) from None
        ray.init(
            address=ray_address,
            num_cpus=None if ray_address else workers,
            include_dashboard=False,
            ignore_reinit_error=True,
            log_to_driver=False,
        )
        task = ray.remote(num_cpus=1)(_run_one)
        codes = ray.get([task.remote(*c) for c in cmds])
        ray.shutdown()
    else:
        raise InputError(f"--backend {backend!r}: expected local or ray")
    return {
        "status": {str(j.out): c for j, c in zip(todo, codes)},
        "wall_s": round(time.perf_counter() - t0, 1),
    }


COLUMNS = ("return", "actor_loss", "critic_loss", "done")


def read_log(path: Path, columns: tuple[str, ...] = COLUMNS) -> dict[tuple[int, int], np.ndarray]:
    """{(N_p, seed): rows (episodes, columns)} of one ``fishmj train`` log.csv; InputError
    naming ``path`` (and the line) for a log without episodes, a value that is no number, a
    return or step count that is not finite, or a Done other than 0 or 1 (losses may be NaN:
    before learning starts)."""
    rows = list(csv.DictReader(read_text("training log", path).splitlines()))
    if not rows:
        raise InputError(f"{path}: no episodes (expected a fishmj train log.csv)")
    missing = [k for k in ("seed", "np", *columns) if k not in rows[0]]
    if missing:
        raise InputError(f"{path}: not a fishmj training log (no column {', '.join(missing)})")
    out: dict[tuple[int, int], list] = {}
    for line, r in enumerate(rows, start=2):
        try:
            key, values = (int(r["np"]), int(r["seed"])), [float(r[k]) for k in columns]
        except (TypeError, ValueError):
            raise InputError(f"{path}: line {line} holds a value that is no number") from None
        row = dict(zip(columns, values))
        finite = all(math.isfinite(row[k]) for k in ("return", "steps") if k in row)
        if not finite or row.get("done", 0.0) not in (0.0, 1.0):
            raise InputError(
                f"{path}: line {line}: expected a finite return and steps, and Done 0 or 1"
            )
        out.setdefault(key, []).append(values)
    return {key: np.array(v) for key, v in out.items()}


def read_logs(jobs: list[Job]) -> dict[int, dict[int, np.ndarray]]:
    """{N_p: {seed: rows (episodes, COLUMNS)}} of all jobs."""
    out: dict[int, dict[int, np.ndarray]] = {}
    for j in jobs:
        path = j.out / "log.csv"
        if path.is_file():
            for (n_p, seed), rows in read_log(path).items():
                out.setdefault(n_p, {})[seed] = rows
    return out


def done_onset(done: np.ndarray, share: float = 0.999) -> dict[str, int | None]:
    """The first episode with Done, and the first from which Done holds in at least ``share``
    of every later stretch to the end (None where it never does): where a run converges."""
    done = np.asarray(done, dtype=float) > 0
    if not done.any():
        return {"first": None, "holds_from": None}
    tail_share = np.cumsum(done[::-1])[::-1] / np.arange(len(done), 0, -1)
    ok = tail_share >= share
    return {"first": int(np.argmax(done)), "holds_from": int(np.argmax(ok)) if ok.any() else None}


def curves(
    logs: dict[int, dict[int, np.ndarray]], smooth: int = 1, reps: int = 2000
) -> dict[int, dict]:
    """Per N_p: mean over seeds of each column with its 95% bootstrap band (seeds resampled with
    replacement, ``reps`` times), min and max, after a moving average ``smooth``, over the
    episodes every seed has; Done summed over seeds; ``stack`` keeps the per-seed curves and
    ``onsets`` each seed's ``done_onset`` over all its episodes (unsmoothed)."""
    result = {}
    rng = np.random.default_rng(0)
    for n_p, by_seed in sorted(logs.items()):
        n = min(len(r) for r in by_seed.values())
        if n == 0:
            continue
        stack = np.stack([r[:n] for _, r in sorted(by_seed.items())])  # (seeds, episodes, 4)
        onsets = {seed: done_onset(r[:, 3]) for seed, r in sorted(by_seed.items())}
        if smooth > 1:
            stack = np.apply_along_axis(_moving_average, 1, stack, smooth)
        lo, hi = np.percentile(_bootstrap_means(stack, rng, reps), [2.5, 97.5], axis=0)
        result[n_p] = {
            "seeds": len(by_seed),
            "episodes": n,
            "mean": stack.mean(0),
            "ci_low": lo,
            "ci_high": hi,
            "min": stack.min(0),
            "max": stack.max(0),
            "done_sum": stack[..., 3].sum(0),
            "stack": stack,
            "onsets": onsets,
        }
    return result


def _bootstrap_means(stack: np.ndarray, rng: np.random.Generator, reps: int) -> np.ndarray:
    """Means over seeds resampled with replacement, ``reps`` times: (reps, *stack.shape[1:]).
    Each resample is its seeds' counts times the stack (one matmul, not a reps-fold copy of
    the stack: 1.2 GB for the paper protocol's six 3000-episode logs)."""
    seeds = len(stack)
    idx = rng.integers(0, seeds, size=(reps, seeds))
    counts = np.zeros((reps, seeds))
    np.add.at(counts, (np.arange(reps)[:, None], idx), 1.0)
    return (counts @ stack.reshape(seeds, -1) / seeds).reshape(reps, *stack.shape[1:])


def _moving_average(x: np.ndarray, window: int) -> np.ndarray:
    """Trailing mean over ``window`` episodes (the first ones padded with the first value)."""
    padded = np.pad(x, (window - 1, 0), mode="edge")
    return np.convolve(padded, np.ones(window) / window, "valid")


def plot(c: dict[int, dict], out: Path, fig3_np: int) -> list[str]:
    """fig3.png (``plot_fig3`` of ``fig3_np``, where it ran) and fig4.png (reward per N_p)."""
    written = [plot_fig3(c[fig3_np], out, fig3_np)] if fig3_np in c else []
    return [*written, plot_fig4(c, out)]


def plot_fig3(d: dict, out: Path, n_p: int, marks: dict[str, float] | None = None) -> str:
    """fig3.png: reward, actor loss, critic loss (mean over seeds, 95% bootstrap band and the
    min-max range, as the paper shades it) and Done summed over seeds, of one N_p's ``curves``
    entry; ``marks`` ({label: episode}) are drawn as vertical lines on the Done panel."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 4, figsize=(16, 3.5))
    x = np.arange(d["episodes"])
    for i, (ax, name) in enumerate(zip(axes, ("reward", "actor loss", "critic loss"))):
        ax.plot(x, d["mean"][:, i], label="mean")
        ax.fill_between(
            x, d["ci_low"][:, i], d["ci_high"][:, i], alpha=0.35, label="95% bootstrap CI"
        )
        ax.fill_between(x, d["min"][:, i], d["max"][:, i], alpha=0.12, label="min-max")
        ax.set(title=name, xlabel="episode")
    axes[0].legend(fontsize=7)
    axes[3].plot(d["done_sum"])
    for (label, episode), style in zip((marks or {}).items(), ("--", ":", "-.", (0, (1, 3)))):
        axes[3].axvline(episode, color="k", linestyle=style, linewidth=0.8, label=label)
    if marks:
        axes[3].legend(fontsize=7, loc="lower right")
    axes[3].set(title=f"Done (sum of {d['seeds']} seeds)", xlabel="episode")
    fig.suptitle(f"PDDPG training, N_p = {n_p} (Fig. 3)")
    fig.tight_layout()
    with atomic_path(out / "fig3.png") as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return str(out / "fig3.png")


def plot_fig4(c: dict[int, dict], out: Path) -> str:
    """fig4.png: the reward per N_p, mean and 95% bootstrap band over seeds (Fig. 4a)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    for n_p, d in c.items():
        x = np.arange(d["episodes"])
        ax.plot(x, d["mean"][:, 0], label=f"N_p = {n_p}")
        ax.fill_between(x, d["ci_low"][:, 0], d["ci_high"][:, 0], alpha=0.2)
    ax.set(
        xlabel="episode",
        ylabel="episode reward",
        title="Reward under different N_p, mean and 95% bootstrap CI over seeds (Fig. 4a)",
    )
    ax.legend()
    fig.tight_layout()
    with atomic_path(out / "fig4.png") as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return str(out / "fig4.png")


def _pyplot():
    """matplotlib's pyplot on the file-only Agg backend."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def summarise(c: dict[int, dict], tail: int = 50) -> dict:
    """Per N_p: mean return and Done rate over the last ``tail`` episodes (mean over seeds),
    the IQM of the seeds' final returns with its stratified-bootstrap 95% CI, and each seed's
    Done onset (``done_onset``)."""
    out = {}
    for n_p, d in c.items():
        t = min(tail, d["episodes"])
        out[str(n_p)] = {
            "seeds": d["seeds"],
            "episodes": d["episodes"],
            "final_return": float(d["mean"][-t:, 0].mean()),
            "final_done_rate": float(d["mean"][-t:, 3].mean()),
            "final_return_iqm": stats.aggregate(_final_returns(d, tail)),
            "done_onsets": {str(seed): o for seed, o in d["onsets"].items()},
        }
    return out


def _final_returns(d: dict, tail: int) -> np.ndarray:
    """(seeds, 1) score matrix: each seed's mean return over its last ``tail`` episodes."""
    t = min(tail, d["episodes"])
    return d["stack"][:, -t:, 0].mean(axis=1)[:, None]


def ranking(c: dict[int, dict], tail: int = 50) -> dict:
    """N_p values by IQM of the seeds' final returns (best first), and P(N_p = a beats N_p = b)
    with its bootstrap CI for the best against every other (fishmj.studies.stats)."""
    scores = {n_p: _final_returns(d, tail) for n_p, d in c.items()}
    order = sorted(scores, key=lambda n: -float(stats.iqm(scores[n])))
    best = order[0] if order else None
    return {
        "order": order,
        "best": best,
        "p_best_beats": {str(n): stats.improvement(scores[best], scores[n]) for n in order[1:]},
    }
