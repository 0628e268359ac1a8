"""The paper's training protocol run seed by seed (Sec. 4: lr 1e-5, 3000 episodes x 300 steps,
N_p = 5): Fig. 3's panels over the seeds' training logs, and for each seed the episode where
Done first appears and the one from which it holds, beside the paper's convergence episodes.

    fishmj protocol LOG.csv [LOG.csv ...] [--out DIR] [--smooth 10] [--json]

A log is a ``fishmj train`` log.csv (one or more seeds of one N_p). "Holds from" is the first
episode from which Done is reached in at least 99.9% of the episodes to the end
(``fishmj.studies.sweep.done_onset``); the paper reports first convergence around episode 500 and
full convergence around 3000 (its Fig. 3).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fishmj.errors import InputError
from fishmj.paper import paper
from fishmj.studies import sweep

TAIL = 100  # episodes of the "last episodes" columns


def seed_rows(logs: list[Path]) -> tuple[int, dict[int, np.ndarray]]:
    """(N_p, {seed: rows (episodes, COLUMNS + steps)}) of ``logs``, which must share one N_p
    and name each seed once."""
    by_seed: dict[int, np.ndarray] = {}
    nps = set()
    for path in logs:
        if not Path(path).is_file():
            raise InputError(f"{path}: no such training log")
        for (n_p, seed), rows in sweep.read_log(path, (*sweep.COLUMNS, "steps")).items():
            if seed in by_seed:
                raise InputError(f"{path}: seed {seed} is already in another log")
            nps.add(n_p)
            by_seed[seed] = rows
    if len(nps) != 1:
        raise InputError(f"the logs hold N_p {sorted(nps)}: expected one N_p")
    return nps.pop(), by_seed


def protocol(logs: list[Path], out: Path | None = None, smooth: int = 10) -> dict:
    """Per-seed Done onsets and last-episode figures of ``logs``, the seeds' median onset, and
    (with ``out``) fig3.png over all seeds with that median and the paper's first convergence
    marked on the Done panel."""
    n_p, by_seed = seed_rows(logs)
    ref = paper()["results"]
    seeds = []
    for seed, rows in sorted(by_seed.items()):
        done = rows[:, 3]
        tail = rows[-TAIL:]
        seeds.append(
            {
                "seed": seed,
                "episodes": len(rows),
                **sweep.done_onset(done),
                "done_share": float(done.mean()),
                "last_steps": float(tail[:, 4].mean()),
                "last_return": float(tail[:, 0].mean()),
                "last_done_share": float(tail[:, 3].mean()),
            }
        )
    holds = [s["holds_from"] for s in seeds if s["holds_from"] is not None]
    result = {
        "np": n_p,
        "seeds": seeds,
        "median_holds_from": float(np.median(holds)) if holds else None,
        "seeds_holding": len(holds),
        "paper_first_convergence": ref["training_first_convergence_episodes"],
        "paper_full_convergence": ref["training_full_convergence_episodes"],
        "figures": [],
    }
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        c = sweep.curves({n_p: {s: r[:, :4] for s, r in by_seed.items()}}, smooth)[n_p]
        first, median = result["paper_first_convergence"], result["median_holds_from"]
        marks = {f"paper: first convergence ({first})": first}
        if median is not None:
            marks[f"median holds from ({median:.0f})"] = median
        result["figures"].append(sweep.plot_fig3(c, out, n_p, marks))
    return result


def markdown(result: dict) -> str:
    """The per-seed table, with the paper's episodes beneath it."""

    def ep(v: int | None) -> str:
        return "never" if v is None else str(v)

    lines = [
        f"| seed | episodes | Done first | Done holds from | Done share | last {TAIL}: steps "
        f"| last {TAIL}: return | last {TAIL}: Done |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for s in result["seeds"]:
        lines.append(
            f"| {s['seed']} | {s['episodes']} | {ep(s['first'])} | {ep(s['holds_from'])} "
            f"| {s['done_share']:.3f} | {s['last_steps']:.1f} | {s['last_return']:.1f} "
            f"| {s['last_done_share']:.2f} |"
        )
    median = result["median_holds_from"]
    median = "-" if median is None else f"{median:.0f}"
    lines.append(
        f"\nN_p = {result['np']}; {result['seeds_holding']} of {len(result['seeds'])} seeds hold "
        f"Done, median from episode {median}; the paper: first convergence "
        f"~{result['paper_first_convergence']}, full ~{result['paper_full_convergence']} episodes"
    )
    return "\n".join(lines)
