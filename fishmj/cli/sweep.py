"""``fishmj sweep``: seeds x N_p training runs, local processes or Ray, and their curves."""

from __future__ import annotations

from fishmj.arguments import parse_int_list
from fishmj.cli.common import add_command, print_json
from fishmj.errors import InputError
from fishmj.files import atomic_write_text
from fishmj.jsonio import dumps
from fishmj.paper import paper
from fishmj.paths import check_output_dir
from fishmj.validation import check_seed

_P = paper()["pddpg"]


def add_parser(sub) -> None:
    p = add_command(sub, "sweep", "seeds x N_p PDDPG training runs and Fig. 3 / Fig. 4 curves", run)
    p.add_argument("--seeds", default=",".join(map(str, range(_P["seeds_per_setting"]))))
    p.add_argument("--np", default=",".join(map(str, _P["np_ablation"])), help="N_p values")
    p.add_argument("--episodes", type=int, default=_P["episodes"])
    p.add_argument("--out", default="runs/sweep", help="sweep folder (one sub-folder per job)")
    p.add_argument(
        "--stack",
        choices=["seeds", "none", "all"],
        default="seeds",
        help="seeds: one process per N_p with its seeds stacked; none: one per run",
    )
    p.add_argument("--backend", choices=["local", "ray"], default="local")
    p.add_argument("--ray-address", default=None, help="join this Ray cluster (default: local)")
    p.add_argument("--jobs", type=int, default=2, help="processes at once (local/Ray CPUs)")
    p.add_argument("--smooth", type=int, default=10, help="moving-average window of the curves")
    p.add_argument("--fig3-np", type=int, default=_P["np_default"], help="N_p shown in fig3.png")
    p.add_argument("--plot-only", action="store_true", help="only aggregate existing runs")
    p.add_argument("--json", action="store_true", help="last stdout line: the figures as JSON")
    p.add_argument(
        "train_args",
        nargs="*",
        metavar="-- TRAIN_ARGS",
        help="`fishmj train` options after --, e.g. -- --lr 1e-3 --plant analytic",
    )


def run(args) -> int:
    from fishmj.studies import sweep

    if args.jobs < 1:
        raise InputError(f"--jobs {args.jobs}: expected >= 1")
    if args.smooth < 1:
        raise InputError(f"--smooth {args.smooth}: expected >= 1")
    out = check_output_dir("--out", args.out)
    nps = parse_int_list("--np", args.np)
    if min(nps) < 0:
        raise InputError(f"--np {args.np}: expected prediction steps >= 0")
    seeds = [check_seed("--seeds", s) for s in parse_int_list("--seeds", args.seeds)]
    jobs = sweep.plan(seeds, nps, out, args.stack)
    ran = {"status": {}, "wall_s": 0.0}
    if not args.plot_only:
        ran = sweep.run(
            jobs,
            ["--episodes", str(args.episodes), *args.train_args],
            args.backend,
            args.jobs,
            args.ray_address,
        )
    c = sweep.curves(sweep.read_logs(jobs), args.smooth)
    if not c:
        raise InputError(f"--out {out}: no training logs to aggregate")
    out.mkdir(parents=True, exist_ok=True)
    figures = sweep.plot(c, out, args.fig3_np)
    result = {"per_np": sweep.summarise(c), "ranking": sweep.ranking(c), "figures": figures, **ran}
    atomic_write_text(out / "sweep.json", dumps(result, indent=1))
    if args.json:
        print_json(result)
    else:
        for n_p, s in result["per_np"].items():
            holds = [o["holds_from"] for o in s["done_onsets"].values()]
            held = [h for h in holds if h is not None]
            onset = f"Done holds from episode {sorted(held)} in {len(held)} of {len(holds)} seeds"
            print(
                f"N_p {n_p}: {s['seeds']} seeds x {s['episodes']} episodes, final return "
                f"{s['final_return']:.1f}, final Done rate {s['final_done_rate']:.2f}; {onset}"
            )
        print(f"figures: {', '.join(figures)}; wall {ran['wall_s']} s")
    return 0 if all(code == 0 for code in ran["status"].values()) else 1
