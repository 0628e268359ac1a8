"""Choose the follower policy to ship on held-out missions, not on the table it is judged by.

    python -m fishmj.studies.select POLICY.npz [POLICY.npz ...] [--missions 16] [--seed 1000]
                                    [--formation drawn|paper] [--baselines nmpc,los]
                                    [--max-distance 0.6] [--json]

DDPG's actor changes from one episode to the next, so the policy a run ends with is one draw
among its snapshots (``fishmj train --snapshot-every N``). Each candidate, and each baseline
controller, follows the leader (the shipped PDDPG leader) on ``--missions`` random missions per
plant (analytic and mujoco), drawn from ``fishmj.suite.missions`` with a generator seeded
``--seed``: the follower-training distribution (waypoint legs turning 60-180 deg, d_f and phi_f
drawn, either eq (1) form; ``--formation paper`` keeps the paths and gives every follower the
shipped layouts' offset instead), none of them the square, triangle or zigzag of
``fishmj.studies.follower_table``, so the table stays a test the choice never saw. A candidate
wins a mission as the table's cells are won: a lower phi_sg RMSE over t in [10, 20] s than
every baseline on that mission, at a mean distance to the eq (1) point of at most
``--max-distance``. The chosen policy wins the most missions (both plants), ties broken by
the lower mean RMSE.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from fishmj.errors import InputError
from fishmj.paper import paper
from fishmj.studies.follower_table import PLANTS, follower_figures
from fishmj.suite.missions import MissionRanges, random_mission

TIME_LIMIT_S = 25.0  # the metric window ends at 20 s
_SCHOOL = paper()["scenarios"]["square_school"]
# Where the missions' follower offsets come from: "drawn", the training ranges (d_f in
# [0.4, 0.8] m, |phi_f| in [90, 180] deg); "paper", Sec. 4.2.3's formation that the shipped
# layouts use (d_f = 0.5 m, |phi_f| = 135 deg, the sign drawn), on random waypoints still.
FORMATIONS = {
    "drawn": MissionRanges(),
    "paper": MissionRanges(
        d_f=(_SCHOOL["follower_distance"],) * 2,
        phi_f_deg=(_SCHOOL["follower_direction_deg"],) * 2,
    ),
}


def validation_episodes(
    plant: str, missions: int, seed: int, formation: str = "drawn"
) -> list[dict]:
    """``school`` task arguments of ``missions`` random missions on ``plant`` (the same missions
    on every plant: one generator seeded ``seed``; offsets per ``FORMATIONS[formation]``)."""
    if formation not in FORMATIONS:
        raise InputError(f"formation {formation!r}: expected one of {', '.join(FORMATIONS)}")
    rng = np.random.default_rng(seed)
    episodes = []
    for i in range(missions):
        m = random_mission(rng, FORMATIONS[formation])
        episodes.append(
            {
                "layout": m.layout,
                "eq1_form": m.eq1_form,
                "plant": plant,
                "random": seed + i,
                "time_limit": TIME_LIMIT_S,
            }
        )
    return episodes


def figures(
    spec: str, missions: int, seed: int, leader: str = "pddpg", formation: str = "drawn"
) -> dict:
    """Per-mission phi_sg RMSE / MAE and distance of follower ``spec`` on the validation
    missions of both plants (missions in order, analytic first)."""
    out: dict[str, list[float]] = {}
    for plant in PLANTS:
        for key, values in follower_figures(
            validation_episodes(plant, missions, seed, formation), spec, leader
        ).items():
            out.setdefault(key, []).extend(values)
    return out


def score(
    policy: str, runs: dict[str, list[float]], baselines: list[dict], max_distance: float
) -> dict:
    """Missions won by ``policy`` (its per-mission ``runs``) against ``baselines``' runs, and
    its means per plant."""
    rmse, dist = np.asarray(runs["phi_rmse_deg"]), np.asarray(runs["mean_distance_m"])
    best = np.min([b["phi_rmse_deg"] for b in baselines], axis=0)
    won = (rmse < best) & (dist <= max_distance)
    half = len(rmse) // len(PLANTS)
    out: dict = {"policy": policy, "won": int(won.sum()), "missions": int(won.size)}
    for key, values in runs.items():
        out[key] = float(np.nanmean(values))
        for i, plant in enumerate(PLANTS):
            out[f"{plant}_{key}"] = float(np.nanmean(values[i * half : (i + 1) * half]))
    return out


def choose(scores: list[dict]) -> dict:
    """The candidate winning the most missions, ties broken by the lower mean RMSE."""
    return min(scores, key=lambda s: (-s["won"], s["phi_rmse_deg"]))


def _report(s: dict, verdict: str) -> None:
    print(
        f"{s['policy']:60s} {verdict:9s} {s['phi_rmse_deg']:6.1f} {s['phi_mae_deg']:6.1f}  "
        + "  ".join(f"{pl} {s[f'{pl}_mean_distance_m']:.2f} m" for pl in PLANTS),
        file=sys.stderr,
    )


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m fishmj.studies.select", description=__doc__.split("\n\n")[0]
    )
    p.add_argument("policies", nargs="+", help="candidate follower policy files (.npz)")
    p.add_argument("--missions", type=int, default=16, help="random missions per plant")
    p.add_argument("--seed", type=int, default=1000, help="the missions' generator seed")
    p.add_argument(
        "--formation",
        choices=tuple(FORMATIONS),
        default="drawn",
        help="follower offsets: drawn (the training ranges) or paper (d_f 0.5 m, phi_f 135 deg)",
    )
    p.add_argument("--baselines", default="nmpc,los", help="follower controllers to beat")
    p.add_argument("--max-distance", type=float, default=0.6, help="m, per mission")
    p.add_argument("--leader", default="pddpg")
    p.add_argument("--json", action="store_true", help="last line: every score and the choice")
    args = p.parse_args(argv)
    try:
        if args.missions < 1:
            raise InputError(f"--missions {args.missions}: expected >= 1")
        if not np.isfinite(args.max_distance) or args.max_distance <= 0:
            raise InputError(f"--max-distance {args.max_distance}: expected a distance > 0 m")
        missing = [f for f in args.policies if not Path(f).is_file()]
        if missing:
            raise InputError(f"no such policy file: {', '.join(missing)}")
        names = args.baselines.split(",")
        base = [figures(b, args.missions, args.seed, args.leader, args.formation) for b in names]
        baseline_scores = [score(b, r, base, args.max_distance) for b, r in zip(names, base)]
        for b in baseline_scores:
            _report(b, "baseline")
        scores = []
        for f in args.policies:
            runs = figures(f"pddpg:{f}", args.missions, args.seed, args.leader, args.formation)
            scores.append(score(f, runs, base, args.max_distance))
            _report(scores[-1], f"won {scores[-1]['won']:>2}/{scores[-1]['missions']}")
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    best = choose(scores)
    print(
        f"chosen: {best['policy']} (won {best['won']}/{best['missions']} missions against "
        f"{args.baselines}; phi_sg RMSE {best['phi_rmse_deg']:.1f} deg, MAE "
        f"{best['phi_mae_deg']:.1f} deg; "
        + ", ".join(f"{pl} {best[f'{pl}_mean_distance_m']:.2f} m" for pl in PLANTS)
        + f"; {args.missions} missions per plant, seed {args.seed})"
    )
    if args.json:
        print(
            json.dumps(
                {
                    "missions": args.missions,
                    "seed": args.seed,
                    "formation": args.formation,
                    "baselines": baseline_scores,
                    "scores": scores,
                    "chosen": best["policy"],
                }
            )
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
