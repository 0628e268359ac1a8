"""``fishmj robustness``: controllers designed on the analytic model, on perturbed MuJoCo plants."""

from __future__ import annotations

import sys
from pathlib import Path

from fishmj import suite
from fishmj.cli.common import add_command, print_json, study_controllers, study_status
from fishmj.controllers.spec import grammar
from fishmj.errors import InputError
from fishmj.paths import check_output_dir
from fishmj.studies import robustness
from fishmj.studies.cells import expand_controllers
from fishmj.studies.conditions import read_conditions
from fishmj.studies.options import add_grid_arguments, check_seeds, parse_list


def add_parser(sub) -> None:
    p = add_command(
        sub,
        "robustness",
        "sim-to-sim study: the shipped controllers on mujoco-exact, mujoco and a grid of the "
        "mujoco plant's knobs; report.md (headline, heatmaps, a section per mismatch), JSON",
        run,
    )
    p.add_argument(
        "--controllers",
        default=",".join(robustness.CONTROLLERS),
        help="controller specs; plain pddpg = the shipped leader and default follower, with "
        "--policies every N_p policy of that folder without (pddpg+np=N+predict=off) and, for "
        "N_p > 0, with the analytic prediction at test time (pddpg+np=N+predict); " + grammar(),
    )
    p.add_argument("--tasks", default=",".join(robustness.TASKS), help="DOMAIN/TASK list")
    p.add_argument(
        "--axes",
        default=None,
        help=f"condition sweeps, of {', '.join(robustness.AXES)} and, with --conditions, "
        f"{robustness.USER}; None: all of them, or with --conditions plant,{robustness.USER}",
    )
    p.add_argument(
        "--conditions",
        default=None,
        metavar="FILE",
        help="a TOML or JSON file of your own named conditions ([[condition]] tables of name, "
        "plant, knobs, model edits, randomize hook; docs/interfaces.md), run as the axis "
        f"{robustness.USER!r}",
    )
    p.add_argument(
        "--policies",
        default=None,
        help="folder of PDDPG policies {leader,follower}_npN.npz; None: the shipped",
    )
    add_grid_arguments(p, out="runs/robustness", seeds=robustness.SEEDS)


def study_policies(args) -> tuple[list[str], Path | None]:
    """The study's controllers (plain ``pddpg`` expanded to the N_p policies found) and the
    ``--policies`` folder, every policy they name loaded now as ``fishmj eval`` does: a missing
    or damaged file, or a ``--policies`` folder without a PDDPG policy, exits 2 naming it
    instead of running as failed cells."""
    specs, policy_dir = study_controllers(args.controllers, args.policies)
    controllers = expand_controllers(specs, policy_dir)
    if policy_dir is not None and "pddpg" in controllers:
        raise InputError(
            f"--policies {args.policies}: no PDDPG policy leader_npN.npz for --controllers pddpg"
        )
    return study_controllers(",".join(controllers), args.policies)


def run(args) -> int:
    controllers, policy_dir = study_policies(args)
    user = read_conditions(args.conditions) if args.conditions else []
    allowed = [*robustness.AXES, robustness.USER] if user else list(robustness.AXES)
    axes = parse_list("--axes", args.axes, allowed) if args.axes is not None else None
    s = robustness.setup(
        controllers=controllers,
        quick=args.quick,
        tasks=parse_list("--tasks", args.tasks, suite.task_names()),
        seeds=check_seeds(args.seeds),
        axes=axes,
        policy_dir=policy_dir,
        user_conditions=user,
    )
    report = robustness.run(s, check_output_dir("--out", args.out), args.jobs, args.backend)
    print("\n\n".join(report["tables"]), file=sys.stderr if args.json else sys.stdout)
    print("\n".join(report["findings"]), file=sys.stderr if args.json else sys.stdout)
    if args.json:
        print_json(report)
    return study_status("robustness", report)
