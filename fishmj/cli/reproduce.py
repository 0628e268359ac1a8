"""``fishmj reproduce``: every experiment of Sec. 4 — figures, metrics JSON and a report.

``--quick`` uses the shipped policies (``policies/``) and the stored sweep logs
(``policies/sweep/``) for the training curves; the full mode first re-runs the sweep
(``fishmj sweep``: 6 seeds x N_p in {0, 3, 5, 8, 10}, the paper's budget unless
``--episodes`` says otherwise), then evaluates. Both modes also table the shipped logs of the
paper's training protocol (``policies/paper_protocol/``: each seed's Done onset beside the
paper's, ``fishmj.studies.protocol``) and draw their Fig. 3 in ``OUT/protocol/``.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from tqdm import tqdm

from fishmj.cli.common import add_command, print_json
from fishmj.errors import InputError
from fishmj.files import atomic_write_text
from fishmj.jsonio import dumps
from fishmj.paper import paper
from fishmj.paths import check_output_dir
from fishmj.plants import PLANTS
from fishmj.resources import data_path
from fishmj.validation import check_number, check_seed

_P = paper()["pddpg"]
SWEEP_DIR = data_path("policies", "sweep")
PROTOCOL_DIR = data_path("policies", "paper_protocol")


def add_parser(sub) -> None:
    p = add_command(sub, "reproduce", "every experiment of Sec. 4: figures and a report", run)
    p.add_argument(
        "--quick", action="store_true", help="shipped policies and stored sweep logs (no training)"
    )
    p.add_argument("--out", default="runs/reproduce", help="output folder")
    p.add_argument("--plants", default="analytic,mujoco", help="plants to evaluate on")
    p.add_argument("--seed", type=int, default=0, help="task seed (start jitter)")
    p.add_argument(
        "--episodes",
        type=int,
        default=_P["episodes"],
        help="full mode: training episodes per sweep run",
    )
    p.add_argument(
        "--sweep",
        default=None,
        help="--quick: read the training curves from this sweep folder "
        "(default: the shipped policies/sweep)",
    )
    p.add_argument(
        "--time-limit",
        type=float,
        default=None,
        help="cap every evaluation episode at this many seconds (default: each task's own); "
        "a smoke test's budget: the square's metrics need >= 20 s",
    )
    p.add_argument(
        "--render",
        metavar="METRICS_JSON",
        default=None,
        help="run nothing: render an earlier run's metrics.json (e.g. docs/results.json) as "
        "the results Markdown (stdout, or --docs, --readme)",
    )
    p.add_argument(
        "--docs",
        metavar="DIR",
        default=None,
        help="also write DIR/results.json (the metrics) and DIR/results.md (one table per "
        "experiment, the paper beside)",
    )
    p.add_argument(
        "--readme",
        metavar="FILE",
        default=None,
        help="replace the generated results table in FILE (README.md) with this run's",
    )
    p.add_argument("--json", action="store_true", help="last stdout line: one JSON object")


def _training_curves(args, out: Path) -> tuple[dict, list[str]]:
    from fishmj.studies import sweep

    seeds = list(range(_P["seeds_per_setting"]))
    nps = list(_P["np_ablation"])
    sweep_dir = Path(args.sweep or SWEEP_DIR) if args.quick else out / "sweep"
    jobs = sweep.plan(seeds, nps, sweep_dir)
    if not args.quick:
        sweep.run(jobs, ["--episodes", str(args.episodes)])
    curves = sweep.curves(sweep.read_logs(jobs), smooth=10)
    if not curves:
        raise InputError(f"{sweep_dir}: no sweep logs found (run `fishmj sweep --out {sweep_dir}`)")
    return sweep.summarise(curves), sweep.plot(curves, out, fig3_np=_P["np_default"])


def publish(results: dict, docs: str | None, readme: str | None) -> str:
    """Write ``docs``/results.json and results.md and README's table where asked; the
    results Markdown."""
    from fishmj.reproduce import report

    text = report.results_markdown(results)
    if docs is not None:
        folder = check_output_dir("--docs", docs)
        atomic_write_text(folder / "results.json", dumps(results, indent=1, default=float) + "\n")
        atomic_write_text(folder / "results.md", text)
        print(f"results: {folder / 'results.md'}", file=sys.stderr)
    if readme is not None:
        path = Path(readme)
        try:
            old = path.read_text()
            new = report.replace_readme_table(old, report.readme_table(results))
        except (OSError, ValueError) as e:
            raise InputError(f"--readme {readme}: {e}") from e
        atomic_write_text(path, new)
    return text


def _render(args) -> int:
    import json

    path = Path(args.render)
    try:
        results = json.loads(path.read_text())
        text = publish(results, args.docs, args.readme)
    except (OSError, json.JSONDecodeError, KeyError, TypeError) as e:
        raise InputError(
            f"--render {args.render}: not a fishmj reproduce metrics file ({e})"
        ) from e
    if args.docs is None and args.readme is None:
        print(text, end="")
    return 0


def run(args) -> int:
    from fishmj.machine import describe
    from fishmj.reproduce import experiments, figures
    from fishmj.reproduce.report import write_report
    from fishmj.studies import protocol

    if args.render is not None:
        return _render(args)

    plants = args.plants.split(",")
    for p in plants:
        if p not in PLANTS:
            raise InputError(f"--plants: {p!r} is not one of {', '.join(PLANTS)}")
    check_seed("--seed", args.seed)
    cap = (
        None
        if args.time_limit is None
        else check_number("--time-limit", args.time_limit, 0.0, True)
    )
    out = check_output_dir("--out", args.out)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    t0 = time.perf_counter()
    training, figs = _training_curves(args, out)
    protocol_logs = sorted(PROTOCOL_DIR.glob("log*.csv"))
    protocol_run = protocol.protocol(protocol_logs, out / "protocol") if protocol_logs else None
    figs += protocol_run["figures"] if protocol_run else []
    n_ps = list(_P["np_ablation"])
    by_plant: dict = {}
    steps = [
        (p, what)
        for p in plants
        for what in ("fix_point", "circle", *(f"square_{f}" for f in experiments.EQ1_FORMS))
    ]
    for plant, what in tqdm(steps, desc="reproduce", file=sys.stderr):
        r = by_plant.setdefault(plant, {})
        if what == "fix_point":
            eps = experiments.fix_point(plant, n_ps, args.seed, time_limit=cap)
            r["fix_point"] = {str(k): m for k, (_, m) in eps.items()}
            figs += figures.fix_point({k: e for k, (e, _) in eps.items()}, out, plant)
        elif what == "circle":
            ep, r["circle"] = experiments.circle(plant, args.seed, time_limit=cap)
            figs += figures.circle(ep, out, plant)
        else:
            form = what.removeprefix("square_")
            eps = {
                f: experiments.square(plant, f, args.seed, form, time_limit=cap)
                for f in experiments.SQUARE_FOLLOWERS
            }
            r[what] = {f: m for f, (_, m) in eps.items()}
            figs += figures.square({f: e for f, (e, _) in eps.items()}, out, f"{plant}_{form}")
    results = {
        "command": f"fishmj reproduce{' --quick' if args.quick else ''} --plants {args.plants} "
        f"--seed {args.seed}" + ("" if cap is None else f" --time-limit {cap:g}"),
        "machine": describe(),
        "load": load,
        "seed": args.seed,
        "plants": plants,
        "n_ps": [n for n in n_ps if str(n) in by_plant[plants[0]]["fix_point"]],
        "training": training,
        "protocol": protocol_run,
        "by_plant": by_plant,
        "paper": paper()["results"],
    }
    results["notes"] = [
        "Fix-point (Figs 5-6): fish/cruise_paper, start (2, 2), yaw -100 deg, target (6, 6); the "
        "paper prints only the start yaw. One leader policy per N_p from policies/.",
        "Circle (Figs 7-8): fish/circle, centre (4, 4), r = 2 m, 200 points, switch 0.3 m; start "
        "near (6, 3) heading north; steady distance = mean d_sg over t >= 10 s.",
        "Square (Figs 9-11): school/square with one follower at d_f = 0.5 m, phi_f = 135 deg "
        "behind the shipped PDDPG leader; one mission per follower controller (PDDPG, trained "
        "on follow episodes; 'pddpg_paper', the paper-faithful follower trained on static "
        "fix-points; NMPC; LOS; the event-triggered selector) "
        "and per eq (1) form: 'rigid' (phi_l + phi_f, fishmj's default, the follower keeps its "
        "place beside the leader) and 'printed' (phi_f - phi_l as the paper prints it: the "
        "offset mirrors at every turn, so the follower crosses sides and swims farther); "
        "RMSE/MAE of phi_sg over t in [10 s, 20 s] as in Sec. 4.2.3.",
        "The paper's figures come from its own simulation of eqs 2-7; 'analytic' is that model, "
        "'mujoco' the calibrated MuJoCo fish (a different plant; see models/README.md).",
        "Training curves (Figs 3-4): "
        + (
            "stored sweep logs in policies/sweep/ (see policies/README.md for their budget)."
            if args.quick
            else f"re-trained here, {args.episodes} episodes/run."
        ),
    ]
    if results["protocol"]:
        results["protocol"] = {k: v for k, v in results["protocol"].items() if k != "figures"}
    results["wall_s"] = time.perf_counter() - t0
    atomic_write_text(out / "metrics.json", dumps(results, indent=1, default=float))
    report = write_report(results, figs, out)
    print(f"report: {report}", file=sys.stderr)
    publish(results, args.docs, args.readme)
    if args.json:
        print_json(results)
    else:
        print(report.read_text())
    return 0
