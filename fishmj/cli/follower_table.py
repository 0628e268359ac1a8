"""``fishmj follower-table``: every follower spec on every school layout, plant and eq (1) form
behind one leader (:mod:`fishmj.studies.follower_table`)."""

from __future__ import annotations

from fishmj.arguments import parse_key_values
from fishmj.cli.common import add_command, print_json
from fishmj.controllers.spec import grammar, parse_spec
from fishmj.errors import InputError
from fishmj.plants import PLANTS, check_plant_kwargs, model_knobs
from fishmj.studies import follower_table as study
from fishmj.studies.options import parse_list
from fishmj.validation import check_seed


def add_parser(sub) -> None:
    p = add_command(
        sub,
        "follower-table",
        "the follower comparison: every follower spec on every school layout, plant and "
        "eq (1) form behind one leader; phi_sg RMSE / MAE over 10-20 s and mean distance",
        run,
    )
    p.add_argument(
        "--followers",
        default=",".join(study.FOLLOWERS),
        help=f"comma list of follower specs, the first is the one compared; {grammar()}",
    )
    p.add_argument("--leader", default="pddpg", help="the leader's controller spec")
    p.add_argument("--seeds", type=int, default=3, help="episodes per cell")
    p.add_argument(
        "--first-seed",
        type=int,
        default=0,
        help="seed of the first episode of each cell (+1 each); 0-2 are the ones the "
        "shipped follower was chosen on",
    )
    p.add_argument(
        "--layouts",
        default=",".join(study.LAYOUTS),
        help="layouts or layout JSONs; random: school/random, one drawn school per seed; "
        "random:S: seed S's school alone",
    )
    p.add_argument("--plants", default=",".join(study.PLANTS), help=f"of {', '.join(PLANTS)}")
    p.add_argument("--forms", default=",".join(study.FORMS), help="eq (1) forms")
    p.add_argument(
        "--time-limit", type=float, default=25.0, help="s per episode (the window ends at 20 s)"
    )
    p.add_argument(
        "--plant-arg",
        action="append",
        default=None,
        metavar="KEY=VALUE",
        help="a model knob of the MuJoCo plants (repeatable), e.g. fish_contacts=off",
    )
    p.add_argument(
        "--n-followers",
        type=int,
        default=None,
        help="each layout's first N followers (default: all); square's first is the paper's "
        "(d_f 0.5 m, phi_f 135 deg)",
    )
    p.add_argument("--json", action="store_true", help="last stdout line: one JSON object")


def run(args) -> int:
    if args.seeds < 1:
        raise InputError(f"--seeds {args.seeds}: expected >= 1")
    check_seed("--first-seed", args.first_seed, count=args.seeds)
    if args.n_followers is not None and args.n_followers < 1:
        raise InputError(f"--n-followers {args.n_followers}: expected >= 1")
    followers = [
        str(parse_spec(f, "--followers")) for f in parse_list("--followers", args.followers)
    ]
    leader = str(parse_spec(args.leader, "--leader"))
    knobs = parse_key_values("--plant-arg", args.plant_arg or [], model_knobs())
    check_plant_kwargs("mujoco", knobs, "--plant-arg")
    out = study.follower_table(
        followers,
        leader,
        args.seeds,
        parse_list("--layouts", args.layouts),  # a name of tasks/ or a layout JSON
        parse_list("--plants", args.plants, PLANTS),
        parse_list("--forms", args.forms, study.FORMS),
        args.time_limit,
        knobs=knobs,
        n_followers=args.n_followers,
        first_seed=args.first_seed,
    )
    print(study.markdown(out))
    print(
        f"cells won by {followers[0]}: {out['cells_won']}/{out['cells_total']} "
        f"(lowest phi_sg RMSE and mean distance <= {out['max_distance_m']} m; "
        f"{args.seeds} seeds from {args.first_seed}, leader {leader}"
        + (f", first {args.n_followers} follower(s)" if args.n_followers is not None else "")
        + "".join(f", {k}={v}" for k, v in knobs.items())
        + ")"
    )
    n = out["cells_total"]
    print(
        f"{followers[0]}: lowest phi_sg RMSE in {out['cells_lowest_rmse']}/{n} cells, "
        f"mean distance <= {out['max_distance_m']} m in {out['cells_close']}/{n}"
    )
    for other, gap in out["rmse_gap_deg"].items():
        print(
            f"{followers[0]} - {other} phi_sg RMSE, paired by cell: {gap['mean']:+.1f} deg "
            f"[{gap['ci_low']:+.1f}, {gap['ci_high']:+.1f}] (95% t-interval over {n} cells)"
        )
    close = ", ".join(f"{f} {k}" for f, k in out["cells_close_by_follower"].items())
    print(
        f"mean distance <= {out['max_distance_m']} m: {close}; "
        f"any of them {out['cells_any_close']}/{n}"
    )
    disagree = out["score_rmse_disagree"]
    print(
        f"{followers[0]}: highest followers' score in {out['cells_highest_score']}/{n} cells; "
        f"the highest score and the lowest phi_sg RMSE pick different followers in "
        f"{len(disagree)}/{n}"
        + "".join(
            f"; {d['layout']} {d['plant']} {d['eq1_form']}: score {d['best_by_score']}, "
            f"RMSE {d['best_by_rmse']}"
            for d in disagree
        )
    )
    if args.json:
        print_json(out)
    return 0
