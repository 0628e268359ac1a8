"""The leaderboard (``docs/leaderboard.md``): an evaluation's scores as a page others can enter.

``fishmj eval ... --leaderboard PATH`` writes PATH and, beside it, the JSON it is rendered from
(:func:`board`: the evaluation's per-task means, aggregates with their 95 % stratified-bootstrap
CIs, performance profiles at a few thresholds, probability of improvement, the machine, the
commit and the command). :func:`markdown` is a pure function of that JSON, so the committed page
can be regenerated from the committed JSON and a test compares the two.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np

from fishmj.files import atomic_write_text
from fishmj.machine import describe
from fishmj.runner import REFERENCES
from fishmj.studies.tables import markdown_table, write_json

PROFILE_TAUS = (250.0, 500.0, 750.0, 900.0)  # scores whose profile fractions the page prints
SB3_BASELINE = "pddpg:policies/sb3/td3_cruise.npz+adapt=off"  # policies/sb3/README.md
DESCRIPTIONS = {
    "pddpg": "shipped",
    "nmpc": "shipped",
    "los": "shipped",
    "zero": "floor: no thrust",
    "random": "floor: uniform random actions",
    SB3_BASELINE: "SB3 TD3 baseline, trained on fish/cruise",
}


def commit() -> str:
    """The commit of the checkout the command runs in (short hash, ``+changes`` when its
    tracked files differ from it), or ``unknown`` outside a git checkout."""

    def git(*args: str) -> str:
        return subprocess.run(
            ["git", *args], capture_output=True, text=True, check=True
        ).stdout.strip()

    try:
        head = git("rev-parse", "--short", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + ("+changes" if dirty else "")


def board(report: dict, command: list[str]) -> dict:
    """What the page shows of the evaluation ``report`` (``fishmj.studies.evaluate.run``), run
    by ``command`` (fishmj's arguments); the entries :data:`DESCRIPTIONS` knows are labelled."""
    taus = np.asarray(report["profile_taus"], float)
    picks = [int(np.argmin(np.abs(taus - t))) for t in PROFILE_TAUS]
    return {
        "plant": report["plant"],
        "seeds": report["seeds"],
        "leader": report["leader"],
        "tasks": report["tasks"],
        "controllers": report["controllers"],
        "labels": {c: DESCRIPTIONS.get(c, "") for c in report["controllers"]},
        "per_task": [
            {k: r[k] for k in ("task", "controller", "score", "followers_score") if k in r}
            for r in report["per_task"]
        ],
        "aggregate": report["aggregate"],
        "profile_taus": [float(taus[i]) for i in picks],
        "profile": {
            c: {k: [float(v[k][i]) for i in picks] for k in ("fraction", "ci_low", "ci_high")}
            for c, v in report["profile"].items()
        },
        "probability_of_improvement": report["probability_of_improvement"],
        "bootstrap_reps": report["bootstrap_reps"],
        "machine": describe(),
        "commit": commit(),
        "command": "fishmj " + " ".join(command),
    }


def _ci(q: dict, fmt: str = ".0f") -> str:
    return f"{q['value']:{fmt}} [{q['ci_low']:{fmt}}, {q['ci_high']:{fmt}}]"


def _score(value: float | None) -> str:
    return "–" if value is None else f"{value:.0f}"


def _entry(data: dict, c: str) -> str:
    label = data["labels"].get(c)
    return f"`{c}`" + (f" ({label})" if label else "")


def markdown(data: dict) -> str:
    """The page of :func:`board`'s ``data``: ranked by IQM, the aggregates, each task's mean
    score and the followers' score, performance profiles, probability of improvement, how
    the page was made and how to enter."""
    agg = data["aggregate"]
    ranked = sorted(data["controllers"], key=lambda c: -agg[c]["iqm"]["value"] if c in agg else 0)
    per_task = {(r["task"], r["controller"]): r for r in data["per_task"]}
    head = [
        [str(i + 1), _entry(data, c), _ci(agg[c]["iqm"]), _ci(agg[c]["mean"])]
        for i, c in enumerate(ranked)
        if c in agg
    ]

    def table(key: str) -> list[str]:
        tasks = [t for t in data["tasks"] if any(key in per_task.get((t, c), {}) for c in ranked)]
        rows = [
            [_entry(data, c), *(_score(per_task.get((t, c), {}).get(key)) for t in tasks)]
            for c in ranked
        ]
        return markdown_table(["entry", *tasks], rows)

    taus = data["profile_taus"]
    profile = [
        [
            _entry(data, c),
            *(
                f"{p['fraction'][i]:.2f} [{p['ci_low'][i]:.2f}, {p['ci_high'][i]:.2f}]"
                for i in range(len(taus))
            ),
        ]
        for c in ranked
        if (p := data["profile"].get(c))
    ]
    top = ranked[0]
    poi = [
        [f"P(`{p['x']}` > `{p['y']}`)", _ci(p, ".2f")]
        for p in data["probability_of_improvement"]
        if p["x"] == top
    ]
    floors = ", ".join(f"`{r}`" for r in REFERENCES)
    lines = [
        f"# fishmj leaderboard: {len(data['tasks'])} benchmarking tasks on `{data['plant']}`, "
        f"{data['seeds']} seeds",
        "",
        "Generated by the command below; do not edit by hand (a test re-renders this page from "
        "[leaderboard.json](leaderboard.json) and fails when they differ).",
        "",
        f"- machine: {data['machine']}",
        f"- commit: `{data['commit']}`",
        f"- command: `{data['command']}`",
        "",
        "Scores are 0-1000 per episode (1000 x the return / the time limit's steps; rewards in "
        "[0, 1] per step, so 1000 is every task's ceiling), docs/choices.md says what each task "
        f"pays. On the school tasks the leader is `{data['leader']}` in every row and only the "
        f"followers change. {floors} are the floors.",
        "",
        "## Ranking (IQM over every task and seed)",
        "",
        *markdown_table(["rank", "entry", "IQM [95% CI]", "mean [95% CI]"], head),
        "",
        f"95% stratified-bootstrap CIs ({data['bootstrap_reps']} resamples; rliable's "
        "definitions, as `fishmj eval` computes them).",
        "",
        "## Mean score per task",
        "",
        *table("score"),
        "",
        f"## Followers' score per task (leader `{data['leader']}`)",
        "",
        *table("followers_score"),
        "",
        "## Performance profiles",
        "",
        "The fraction of (task, seed) runs scoring above each threshold [95% CI].",
        "",
        *markdown_table(["entry", *(f"> {t:.0f}" for t in taus)], profile),
        "",
        f"## Probability of improvement: the top entry, `{top}`, against each other",
        "",
        *markdown_table(["pair", "P [95% CI]"], poi),
        "",
        "## How to enter",
        "",
        "Add your controller spec (a registered controller with its options, or a PDDPG-format "
        "policy file, `pddpg:PATH.npz+adapt=off`) to the command's `--controllers` and run it "
        "from the repository root; the page and its JSON are rewritten with your entry ranked "
        "among the others:",
        "",
        "```",
        data["command"].replace("--controllers ", "--controllers YOUR_SPEC,", 1),
        "```",
        "",
        "A Stable-Baselines3 TD3 or DDPG actor trained on the eq (9) pair through the gymnasium "
        "view becomes such a file with `benchmarks/sb3_cruise.py --obs eq9 --export PATH.npz` "
        "(its docstring; the SB3 baseline here was made so, `policies/sb3/README.md`).",
        "",
    ]
    return "\n".join(lines)


def write(path: Path, report: dict, command: list[str]) -> Path:
    """The page at ``path`` and its JSON beside it (``.json``) for ``report``, run by
    ``command`` (fishmj's arguments)."""
    data = board(report, command)
    write_json(path.with_suffix(".json"), data)
    atomic_write_text(path, markdown(data))
    return path
