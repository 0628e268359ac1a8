"""``fishmj simulate``: open-loop run of a plant under a CSV of actions."""

from __future__ import annotations

import numpy as np

from fishmj.arguments import parse_vector
from fishmj.cli.common import add_command, write_csv
from fishmj.errors import InputError, PlantUnstable
from fishmj.paper import paper
from fishmj.paths import check_not_input, read_csv_columns
from fishmj.plants import PLANTS, make_plant
from fishmj.validation import check_state


def add_parser(sub) -> None:
    p = add_command(sub, "simulate", "open-loop run: actions CSV in, state CSV out", run)
    p.add_argument("--plant", default="analytic", help=f"one of {', '.join(PLANTS)}")
    p.add_argument(
        "--actions", required=True, help="CSV with header tau_u,tau_r, one row per 0.1 s"
    )
    p.add_argument("--init", default="0,0,0,0,0,0", help="initial state x,y,phi,u,v,r")
    p.add_argument("--out", default=None, help="output CSV (t,x,y,phi,u,v,r); stdout if omitted")


def check_action_limits(path: str, actions: np.ndarray) -> None:
    """Reject actions outside the paper's actuator ranges (follower thrust, yaw moment)."""
    lim = paper()["actions"]
    (t_lo, t_hi), (m_lo, m_hi) = lim["follower_thrust"], lim["yaw_moment"]
    bad = np.flatnonzero(
        (actions[:, 0] < t_lo)
        | (actions[:, 0] > t_hi)
        | (actions[:, 1] < m_lo)
        | (actions[:, 1] > m_hi)
    )
    if bad.size:
        row = bad[0]
        raise InputError(
            f"{path} line {row + 2}: action {actions[row].tolist()} outside "
            f"tau_u in [{t_lo}, {t_hi}] N, tau_r in [{m_lo}, {m_hi}] N m"
        )


def run(args) -> int:
    check_not_input("--out", args.out, {"--actions": args.actions})
    actions = read_csv_columns(args.actions, ["tau_u", "tau_r"], "--actions")
    check_action_limits(args.actions, actions)
    init = check_state("--init", parse_vector("--init", args.init, 6))
    plant = make_plant(args.plant, n_fish=1)
    rows = [np.concatenate([[0.0], plant.reset(init)[0]])]
    for a in actions:
        try:
            state = plant.step(a[None])
        except (ArithmeticError, ValueError) as exc:  # e.g. cos of an overflowed heading
            if isinstance(exc, InputError) and not isinstance(exc, PlantUnstable):
                raise
            state = np.full((1, 6), np.nan)  # the start is the only argument here
        if not np.all(np.isfinite(state)):
            raise InputError(
                f"--init {args.init}: the {args.plant} plant diverged by "
                f"t = {plant.time:.1f} s; expected a state the fish can swim "
                "(speeds of a few m/s, yaw rates of a few rad/s)"
            )
        rows.append(np.concatenate([[plant.time], state[0]]))
    write_csv(args.out, ["t", "x", "y", "phi", "u", "v", "r"], np.array(rows))
    return 0
