"""The robustness study's ``report.md``: the headline per controller and the heatmaps first,
then a section per kind of mismatch with its score table, its plot and a sentence, computed
from the scores, on which controller holds up best there (the highest score on the sweep's
lowest condition). Everything is read from the report dict of :func:`fishmj.studies.robustness.run`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from fishmj.studies import plots
from fishmj.studies.tables import markdown_table
from fishmj.suite.rewards import FOLLOW_DISTANCE, POINTING

KINDS = {
    "mass_damping": "mass x damping",
    "current": "water current",
    "lag": "actuator lag",
    "noise": "sensor noise",
    "drag": "quadratic drag",
    "thrust_gain": "thrust gain",
    "moment_gain": "yaw-moment gain",
    "yaw_asym": "asymmetric yaw damping",
    "conditions": "your conditions",
}
SCORE_MAX = 1000.0
BASELINE = "los"  # the controller every headline is also compared with, paired by seed
GAPS = ("vs_baseline", "worst_vs_baseline")  # the headline's mean and worst, less BASELINE's
HEATMAPS = {
    "heatmap_conditions": "score per condition and controller, one panel per task",
    "heatmap_mass_damping": "score over mass x damping, per task and controller",
}


def _finite(v: float | None) -> bool:
    return v is not None and math.isfinite(v)


def _num(v: float | None, fmt: str = ".0f", scale: float = 1.0) -> str:
    """A number for the report ("–" where none: no cell finished, or one seed's interval)."""
    return format(scale * v, fmt) if _finite(v) else "–"


def _interval(v: float | None, ci: list, scale: float = 1.0, fmt: str = ".0f") -> str:
    return f"{_num(v, fmt, scale)} [{_num(ci[0], fmt, scale)}, {_num(ci[1], fmt, scale)}]"


def _pm(row: dict | None) -> str:
    """A condition's mean ± half its interval (the mean alone with one seed)."""
    if row is None or not _finite(row["mean"]):
        return "–"
    if not (_finite(row["ci_low"]) and _finite(row["ci_high"])):
        return _num(row["mean"])
    return f"{row['mean']:.0f} ± {(row['ci_high'] - row['ci_low']) / 2:.0f}"


def headline(report: dict) -> list[str]:
    """The headline table: per controller the exact twin, the mean over the MuJoCo conditions,
    the worst condition, and the drops of both from the twin."""
    level = f"{report['level']:.0%}"
    header = [
        "controller",
        "exact twin",
        f"mean over {report['n_mujoco_conditions']} MuJoCo conditions [{level} CI]",
        "drop from the twin (%)",
        "worst condition",
        f"its score [{level} CI]",
        "its drop (%)",
    ]
    rows = [
        [
            ctrl,
            _num(v["exact"]),
            _interval(v["mean_mujoco_conditions"], v["ci"]),
            _interval(v["drop"], v["drop_ci"], 100, ".1f"),
            v["worst_condition"] or "–",
            _interval(v["worst"], v["worst_ci"]),
            _interval(v["worst_drop"], v["worst_drop_ci"], 100, ".1f"),
        ]
        for ctrl, v in report["sensitivity"].items()
    ]
    if any(GAPS[0] in v for v in report["sensitivity"].values()):  # BASELINE ran too
        header += [f"mean − {BASELINE}'s, paired", f"worst − {BASELINE}'s worst, paired"]
        for row, v in zip(rows, report["sensitivity"].values()):
            row += [_interval(v[k], v[f"{k}_ci"], fmt="+.1f") if k in v else "–" for k in GAPS]
    return markdown_table(header, rows)


def components(report: dict) -> list[str]:
    """The table of what the scores are made of (:func:`fishmj.studies.robustness.components`)."""
    header = ["task", "controller", "score", "steps", "success", "followers' score"]
    header += ["followers' distance (m)", "followers' phi_sg RMSE (°)"]
    rows = [
        [
            c["task"],
            c["controller"],
            _num(c["score"]),
            _num(c["steps"]),
            _num(c["success_rate"], ".0%"),
            _num(c.get("followers_score")),
            _num(c["mean_distance_m"], ".2f"),
            _num(c["phi_rmse_deg"], ".1f"),
        ]
        for c in report.get("components", [])
    ]
    return markdown_table(header, rows)


def sweep(report: dict, axis: str) -> tuple[list[dict], dict[str, list[dict | None]]]:
    """The conditions of ``axis`` and, per controller that ran, each one's mean and interval
    (None where no cell of it finished)."""
    conds = [c for c in report["conditions"] if c["axis"] == axis]
    sens = report["sensitivity"]
    return conds, {
        ctrl: [sens[ctrl]["conditions"].get(c["counted_as"]) for c in conds]
        for ctrl in report["controllers"]
        if ctrl in sens
    }


def lowest_conditions(report: dict, axis: str) -> tuple[dict[str, tuple], dict[str, float | None]]:
    """Per controller the sweep's lowest mismatched condition as (mean, label, its row), and
    its score at the sweep's nominal (None where those did not run)."""
    conds, scores = sweep(report, axis)
    low, nominal = {}, {}
    for ctrl, rows in scores.items():
        ran = [(c, r) for c, r in zip(conds, rows) if r and _finite(r["mean"])]
        mismatched = [(r["mean"], c["label"], r) for c, r in ran if c["mismatched"]]
        nominal[ctrl] = next((r["mean"] for c, r in ran if not c["mismatched"]), None)
        if mismatched:
            low[ctrl] = min(mismatched, key=lambda t: t[0])
    return low, nominal


def verdict(report: dict, axis: str) -> str:
    """One sentence: which controller keeps the highest score on the sweep's lowest condition,
    how much of its nominal that is, the runner-up, the lowest of all, and how many of the
    others' intervals on their lowest condition overlap its own."""
    kind = KINDS[axis]
    low, nominal = lowest_conditions(report, axis)
    if not low:
        return f"No {kind} cell finished, so no controller is ranked on it."
    ranked = sorted(low, key=lambda c: low[c][0], reverse=True)
    best = ranked[0]
    score, label, row = low[best]
    text = f"Under {kind}, {best} holds up best: its lowest condition ({label}) scores {_pm(row)}"
    if _finite(nominal[best]) and nominal[best] > 0:
        text += f", {score / nominal[best]:.0%} of its {nominal[best]:.0f} at the nominal"
    if len(ranked) > 1:
        second, last = ranked[1], ranked[-1]
        other = f"{low[second][0]:.0f}"
        beside = "level with" if other == f"{score:.0f}" else "ahead of"
        text += f", {beside} {second}'s {other} under {low[second][1]}"
        if last != second:
            text += f"; the lowest is {last}'s {low[last][0]:.0f} under {low[last][1]}"
        if _finite(row["ci_low"]):
            near = sum(
                _finite(low[c][2]["ci_high"]) and low[c][2]["ci_high"] >= row["ci_low"]
                for c in ranked[1:]
            )
            text += (
                f"; its {report['level']:.0%} interval overlaps those of {near} of the other "
                f"{len(ranked) - 1}"
            )
    return text + "."


def figures(report: dict, out: Path) -> dict[str, Path]:
    """``sweep_AXIS.png`` per kind of mismatch run: score per condition, one series per
    controller with its interval."""
    files = {}
    for axis in (a for a in report["axes"] if a in KINDS):
        conds, scores = sweep(report, axis)
        curves = {  # intervals clipped to the scores' range
            ctrl: tuple(
                np.clip([r[k] if r and _finite(r[k]) else np.nan for r in rows], 0, SCORE_MAX)
                for k in ("mean", "ci_low", "ci_high")
            )
            for ctrl, rows in scores.items()
        }
        files[f"sweep_{axis}"] = plots.save_sweep(
            out / f"sweep_{axis}.png",
            f"{KINDS[axis]}: mean score over {', '.join(report['tasks'])}",
            [c["label"] for c in conds],
            curves,
            label=f"score ({report['level']:.0%} CI over seeds)",
        )
    return files


def _definition(condition: dict) -> str:
    """What a user's condition sets: its plant, knobs, model edits and hook."""
    changes = condition.get("randomize") or {}
    parts = [f"plant {condition['plant']}"]
    parts += [f"{k} = {v}" for k, v in condition["knobs"].items()]
    parts += [f"model {k} = {v}" for k, v in changes.get("edits", {}).items()]
    if changes.get("hook"):
        parts.append(f"randomize {changes['hook']}")
    return ", ".join(parts)


def section(report: dict, axis: str) -> list[str]:
    """One kind of mismatch: its table (conditions x controllers), plot and verdict."""
    conds, scores = sweep(report, axis)
    rows = [
        [
            c["label"] + ("" if c["mismatched"] else " (nominal)"),
            *(_pm(s[i]) for s in scores.values()),
        ]
        for i, c in enumerate(conds)
    ]
    lines = [f"## {KINDS[axis].capitalize()}", "", *markdown_table(["condition", *scores], rows)]
    if axis == "conditions":  # a user's: what each one sets
        lines += ["", *(f"- {c['label']}: {_definition(c)}" for c in conds)]
    plot = report["files"].get(f"sweep_{axis}")
    if plot:
        lines += ["", f"![{KINDS[axis]}: score per condition]({Path(plot).name})"]
    return [*lines, "", verdict(report, axis), ""]


def markdown(report: dict) -> str:
    """report.md: the headline, the heatmaps, a section per kind of mismatch, the set-up."""
    level = f"{report['level']:.0%}"
    lines = [
        "# Robustness: controllers designed on the analytic model, on perturbed MuJoCo plants",
        "",
        "## Headline",
        "",
        *headline(report),
        "",
        "Scores 0-1000 (the suite's return per step, a term per fish: the cruise's approach, "
        "the circle's following, a school leader's route and its followers' eq (1) points and "
        "pointing, success absorbing; docs/choices.md, Suite reward); "
        f"a seed's score is its mean over {', '.join(report['tasks'])}; "
        f"{level} t-intervals over {report['seeds']} seed{'s' * (report['seeds'] != 1)}; drops "
        f"from the exact twin, and the gaps to {BASELINE} (a controller's mean, and its worst "
        f"condition's score, less {BASELINE}'s), are paired by seed.",
        "",
    ]
    lines += [
        f"![{title}]({Path(report['files'][key]).name})\n"
        for key, title in HEATMAPS.items()
        if key in report["files"]
    ]
    lines += [
        "Each section below: the mean score per condition over the tasks and seeds, ± half "
        f"its {level} interval; the nominal row is the calibrated plant; the controller that "
        "holds up best keeps the highest score on the sweep's lowest condition.",
        "",
    ]
    if report.get("components"):
        lines += [
            "## What the scores are made of",
            "",
            "Over every MuJoCo cell (all conditions, tasks' own windows): the mean score, "
            "the episode's steps (a success ends it early, and so does a fish leaving the "
            "pool), the success rate, and in a school the followers' score, their mean "
            "distance to their eq (1) points and their phi_sg RMSE (a follower's reward pays "
            f"being within {FOLLOW_DISTANCE:g} m of its point times pointing within "
            f"{np.degrees(POINTING):.0f}° of it; the school's score is the mean of its fish's, "
            "the leader's paying its route).",
            "",
            *components(report),
            "",
        ]
    for axis in (a for a in report["axes"] if a in KINDS):
        lines += section(report, axis)
    errors = [f"- {ctrl}: {why}" for ctrl, why in report["errors"].items()]
    lines += [
        "## Set-up and findings",
        "",
        f"{report['n_cells']} cells ({report['n_errors']} failed), "
        f"{report['cell_seconds']:.0f} s of cell time, the run that wrote this "
        f"{report['seconds']:.0f} s (cells already in `cells.jsonl` are not rerun), "
        f"on {report.get('machine', 'an unrecorded machine')}; "
        f"controllers {', '.join(report['controllers'])}; time limits "
        + ", ".join(f"{t} {s:g} s" for t, s in report["time_limits"].items())
        + ". Per-task tables: `robustness.txt`; every cell: `robustness.json`.",
        "",
        *(f"- {f}" for f in report["findings"]),
        *(["", "First error per controller:", "", *errors] if errors else []),
        "",
    ]
    return "\n".join(lines)
