"""``fishmj eval``: every BENCHMARKING task x controller x seed, scores with IQM and 95 % CIs."""

from __future__ import annotations

import sys

from fishmj import suite
from fishmj.cli.common import add_command, print_json, study_controllers, study_status
from fishmj.controllers.spec import grammar, parse_spec
from fishmj.errors import InputError
from fishmj.paths import check_output_dir, check_output_file
from fishmj.plants import PLANTS
from fishmj.studies import evaluate, leaderboard
from fishmj.studies.options import add_grid_arguments, check_seeds, parse_list


def add_parser(sub) -> None:
    p = add_command(
        sub,
        "eval",
        "suite-style evaluation: every benchmarking task x controller x "
        "seed, normalised scores, IQM and probability of improvement with 95 percent "
        "stratified-bootstrap CIs, performance profiles",
        run,
    )
    p.add_argument(
        "--controllers",
        default="pddpg,nmpc,los,zero,random",
        help="controller specs, e.g. pddpg (the shipped N_p = 5 policy), pddpg+np=3 "
        "(--policies' leader_np3.npz), pddpg+predict=off, nmpc, or a reference policy "
        "(zero: no thrust; random: uniform actions); " + grammar(),
    )
    p.add_argument(
        "--leader",
        default=evaluate.LEADER,
        help="controller spec of the school tasks' leader in every row (there only the "
        "followers change)",
    )
    p.add_argument(
        "--tasks",
        default=",".join(evaluate.TASKS),
        help="DOMAIN/TASK list (any suite task; the default: the benchmarking ones)",
    )
    p.add_argument("--plant", default="mujoco", help=f"one of {', '.join(PLANTS)}")
    p.add_argument("--reps", type=int, default=2000, help="bootstrap replicates")
    p.add_argument(
        "--policies",
        default=None,
        help="folder of PDDPG policies {leader,follower}_npN.npz for pddpg+np=N; None: the shipped",
    )
    p.add_argument(
        "--leaderboard",
        default=None,
        help="also write this leaderboard page (e.g. docs/leaderboard.md) and its JSON beside it",
    )
    add_grid_arguments(p, out="runs/eval", seeds=evaluate.SEEDS)


def run(args) -> int:
    if args.plant not in PLANTS:
        raise InputError(f"--plant {args.plant!r}: expected one of {', '.join(PLANTS)}")
    if args.reps < 100:
        raise InputError(f"--reps {args.reps}: expected >= 100")
    controllers, policy_dir = study_controllers(args.controllers, args.policies)
    leader = str(parse_spec(args.leader, "--leader"))
    s = evaluate.setup(
        controllers=controllers,
        quick=args.quick,
        plant=args.plant,
        seeds=check_seeds(args.seeds),
        tasks=parse_list("--tasks", args.tasks, suite.task_names()),
        reps=args.reps,
        policy_dir=policy_dir,
        leader=leader,
    )
    board = (
        None if args.leaderboard is None else check_output_file("--leaderboard", args.leaderboard)
    )
    report = evaluate.run(s, check_output_dir("--out", args.out), args.jobs, args.backend)
    if board is not None:
        leaderboard.write(board, report, command(args, s))
    print(report["table"], file=sys.stderr if args.json else sys.stdout)
    if args.json:
        print_json(report)
    return study_status("eval", report)


def command(args, s: evaluate.Setup) -> list[str]:
    """The evaluation's command line, every setting spelled out (the leaderboard's record)."""
    out = ["eval", "--seeds", str(s.seeds), "--plant", s.plant]
    out += ["--controllers", ",".join(s.controllers), "--leader", s.leader]
    if args.tasks != ",".join(evaluate.TASKS):
        out += ["--tasks", ",".join(s.tasks)]
    out += ["--reps", str(s.reps), "--out", args.out, "--leaderboard", args.leaderboard]
    return out
