"""The reproduction report: a Markdown table of the paper's numbers beside ours, and figures."""

from __future__ import annotations

import math
from pathlib import Path

from fishmj.paper import paper
from fishmj.reproduce.experiments import SQUARE_FOLLOWERS
from fishmj.studies import protocol


def _fmt(v, digits: int = 2) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    return f"{v:.{digits}f}" if isinstance(v, float) else str(v)


def comparison_rows(results: dict) -> list[tuple[str, object, dict]]:
    """(metric, paper value, {plant: ours}) rows of the headline table."""
    ref = paper()["results"]
    rows = []
    plants = results["plants"]

    def per_plant(get):
        out = {}
        for p in plants:
            try:
                out[p] = get(results["by_plant"][p])
            except (KeyError, IndexError, TypeError):
                out[p] = None
        return out

    rows.append(
        (
            "circle steady following distance (m)",
            ref["circle_steady_distance"],
            per_plant(lambda r: r["circle"]["steady_distance_m"]),
        )
    )
    for form in ("rigid", "printed"):
        for c in SQUARE_FOLLOWERS:
            for key, label, ref_key in (
                ("path_length_m", "follower path (m)", "follower_path"),
                ("energy_j", "follower actuator energy (J)", "-"),
                ("cost_of_transport_j_per_m", "follower cost of transport (J/m)", "-"),
                ("phi_rmse_deg", "phi_sg RMSE 10-20 s (deg)", "phi_rmse_deg"),
                ("phi_mae_deg", "phi_sg MAE 10-20 s (deg)", "phi_mae_deg"),
                ("mean_distance_m", "mean d_sg 10-20 s (m)", "-"),
            ):
                rows.append(
                    (
                        f"square ({form} eq 1) {label}, {c}",
                        ref.get(f"square_{ref_key}_{c}"),
                        per_plant(
                            lambda r, c=c, k=key, f=form: r[f"square_{f}"][c]["followers"][0][k]
                        ),
                    )
                )
    for n_p in results.get("n_ps", []):
        rows.append(
            (
                f"fix-point overshoot, N_p = {n_p} (m / deg)",
                None,
                per_plant(
                    lambda r, n=n_p: "{:.2f} / {:.1f}".format(
                        r["fix_point"][str(n)]["overshoot_m"],
                        r["fix_point"][str(n)]["overshoot_deg"],
                    )
                ),
            )
        )
    return rows


def write_report(results: dict, figures: list[str], out: Path, notes: list[str]) -> Path:
    """``report.md`` in ``out``: setup, the comparison table, choices, figures."""
    plants = results["plants"]
    lines = [
        "# fishmj reproduction of Sec. 4",
        "",
        f"Produced by `{results['command']}` on {results['machine']} ({results['wall_s']:.0f} s).",
        "",
        "| metric | paper | " + " | ".join(f"ours, {p}" for p in plants) + " |",
        "|---|---|" + "---|" * len(plants),
    ]
    for name, ref, ours in comparison_rows(results):
        lines.append(
            f"| {name} | {_fmt(ref)} | " + " | ".join(_fmt(ours.get(p)) for p in plants) + " |"
        )
    if results.get("protocol"):
        lines += [
            "",
            "## Training with the paper's protocol (shipped logs, policies/paper_protocol/)",
            "",
            protocol.markdown(results["protocol"]),
        ]
    lines += ["", "## Choices and set-up", ""] + [f"- {n}" for n in notes]
    lines += ["", "## Figures", ""]
    for fig in figures:
        rel = Path(fig).relative_to(out) if Path(fig).is_relative_to(out) else Path(fig)
        lines += [f"![{rel.stem}]({rel})", ""]
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
