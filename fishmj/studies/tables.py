"""Shared pieces of study reports: per-cell rows, grouping, text and markdown tables, the JSON
file."""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Iterable
from pathlib import Path

import numpy as np

from fishmj.files import atomic_write_text
from fishmj.jsonio import dumps


def headline(result: dict) -> tuple[str, float]:
    """The task's headline error metric of one cell's result (lower is better)."""
    if "followers" in result:
        d = np.array([f["mean_distance_m"] for f in result["followers"]], dtype=float)
        return "follower_distance_m", float(np.nanmean(d)) if np.isfinite(d).any() else np.nan
    if "steady_distance_m" in result:
        return "steady_distance_m", _number(result["steady_distance_m"])
    return "final_distance_m", _number(result.get("final_distance_m"))


def _number(value: float | None) -> float:
    """A metric read back from JSON (where NaN is null) as a float."""
    return float("nan") if value is None else float(value)


ROLE_SCORES = ("leader_score", "followers_score")  # the school tasks' scores per role


def flat_row(record: dict) -> dict:
    """One cell as a flat row: the cell, its score (and its :data:`ROLE_SCORES` where the task
    has them), success, headline metric, error, seconds."""
    row = dict(record["cell"]) | {
        "key": record["key"],
        "error": record["error"],
        "seconds": record["seconds"],
    }
    res = record["result"]
    if res is not None:
        name, value = headline(res)
        row |= {"score": res["score"], "success": res["success"], name: value}
        row |= {k: res[k] for k in ROLE_SCORES if k in res} | {"metrics": res}
    return row


def group_mean(records: Iterable[dict], key: Callable[[dict], tuple]) -> dict[tuple, dict]:
    """Mean score (and :data:`ROLE_SCORES` where the task has them), success rate and headline
    metric of the finished records sharing ``key``."""
    groups: dict[tuple, list[dict]] = defaultdict(list)
    for rec in records:
        if rec["result"] is not None:
            groups[key(rec)].append(rec["result"])
    out = {}
    for k, results in groups.items():
        name = headline(results[0])[0]
        metric = np.array([headline(r)[1] for r in results], dtype=float)
        out[k] = {
            "score": float(np.mean([r["score"] for r in results])),
            "success_rate": float(np.mean([r["success"] for r in results])),
            name: float(np.nanmean(metric)) if np.isfinite(metric).any() else float("nan"),
            "n": len(results),
        }
        for role in ROLE_SCORES:
            if role in results[0]:
                out[k][role] = mean_finite([r[role] for r in results])
    return out


def mean_finite(values: list) -> float:
    """The mean of the finite ``values`` (JSON nulls read as NaN), NaN where none is."""
    v = np.array([np.nan if x is None else x for x in values], dtype=float)
    return float(np.nanmean(v)) if np.isfinite(v).any() else float("nan")


def first_errors(records: Iterable[dict]) -> dict[str, str]:
    """The first error message of each controller whose cells failed."""
    out: dict[str, str] = {}
    for rec in records:
        if rec["error"]:
            out.setdefault(rec["cell"]["controller"], rec["error"])
    return out


def text_table(
    title: str, rows: list[str], cols: list[str], values: np.ndarray, fmt: str = "{:.0f}"
) -> str:
    """A readable fixed-width table (NaN printed as ``-``)."""
    w0 = max(len(title), *(len(r) for r in rows))
    widths = [max(len(c), 6) for c in cols]
    lines = [f"{title:<{w0}}  " + "  ".join(f"{c:>{w}}" for c, w in zip(cols, widths))]
    for r, vals in zip(rows, values):
        cells = [fmt.format(v) if np.isfinite(v) else "-" for v in vals]
        lines.append(f"{r:<{w0}}  " + "  ".join(f"{c:>{w}}" for c, w in zip(cells, widths)))
    return "\n".join(lines)


def markdown_table(header: list[str], rows: list[list[str]]) -> list[str]:
    """A markdown table's lines: the header, its rule, the rows."""
    return [
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
        *("| " + " | ".join(r) + " |" for r in rows),
    ]


def write_json(path: Path, obj: dict) -> Path:
    """``obj`` as strict JSON (NaN as null) into ``path``, atomically."""
    atomic_write_text(path, dumps(obj, indent=1))
    return path
