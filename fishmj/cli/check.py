"""``fishmj check``: test-time checks of controller specs on the suite's own tasks, fix-point
success on ``fish/cruise`` and the ``fish/circle`` lap (:mod:`fishmj.studies.checks`)."""

from __future__ import annotations

from fishmj.cli.common import add_command, emit
from fishmj.controllers.spec import controller_from_spec, grammar, parse_spec
from fishmj.errors import InputError
from fishmj.plants import PLANTS
from fishmj.studies.options import parse_list
from fishmj.validation import check_seed


def add_parser(sub) -> None:
    p = add_command(
        sub,
        "check",
        "fix-point success (fish/cruise) and circle following (fish/circle) of controller specs, "
        "e.g. a policy with and without its test-time prediction",
        run,
    )
    p.add_argument(
        "controllers",
        help="comma list of controller specs, e.g. pddpg:policies/leader_np5.npz,"
        f"pddpg:policies/leader_np5.npz+predict=off; {grammar()}",
    )
    p.add_argument("--role", choices=["leader", "follower"], default="leader")
    p.add_argument("--plant", default="mujoco", help=f"one of {', '.join(PLANTS)}")
    p.add_argument("--episodes", type=int, default=100, help="fix-point episodes")
    p.add_argument("--seed", type=int, default=12345, help="seed of the fix-point draws")
    p.add_argument("--circle-steps", type=int, default=1000, help="control periods on the circle")
    p.add_argument("--json", action="store_true", help="last stdout line: one JSON object")


def run(args) -> int:
    from fishmj.studies.checks import circle, fix_point

    if args.plant not in PLANTS:
        raise InputError(f"--plant {args.plant!r}: expected one of {', '.join(PLANTS)}")
    for option, value in (("--episodes", args.episodes), ("--circle-steps", args.circle_steps)):
        if value < 1:
            raise InputError(f"{option} {value}: expected >= 1")
    check_seed("--seed", args.seed)
    specs = [parse_spec(c, "controllers") for c in parse_list("controllers", args.controllers)]
    rows = []
    for spec in specs:

        def make(spec=spec):
            return controller_from_spec(spec, args.role)

        rows.append(
            {
                "controller": str(spec),
                "fix_point": fix_point(make, args.plant, args.episodes, args.seed),
                "circle": circle(make, args.plant, args.circle_steps),
            }
        )
    result = {
        "role": args.role,
        "plant": args.plant,
        "seed": args.seed,
        "circle_steps": args.circle_steps,
        "rows": rows,
    }
    return emit(result, args.json, print_table)


def print_table(result: dict) -> None:
    """One row per spec: fix-point success and mean steps, circle points and steady distance."""
    print(f"{result['role']} on {result['plant']}")
    print(f"{'controller':<40} {'fix-point':>9} {'steps':>6} {'circle pts':>10} {'steady m':>8}")
    for r in result["rows"]:
        fp, c = r["fix_point"], r["circle"]
        steps, steady = fp["mean_steps_to_success"], c["steady_distance_m"]
        print(
            f"{r['controller']:<40} {fp['success_rate']:9.2f} "
            f"{'-' if steps is None else f'{steps:.0f}':>6} {c['points_reached']:10d} "
            f"{'-' if steady is None else f'{steady:.3f}':>8}"
        )
