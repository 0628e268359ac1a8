"""How fast leaders reach fix-points: control steps to success on the suite's ``fish/cruise`` and
``fish/cruise_paper`` (Sec. 4.2.1's 145 deg turn), and the mean thrust, per leader controller.

    python -m fishmj.studies.leader_speed [--leaders pddpg,nmpc,los] [--seeds 5] [--json]

A leader spec is a controller name or ``pddpg:PATH`` (a policy file). Each task runs ``seeds``
episodes (seed = start jitter / fix-point draw) on ``--plant``; a leader that does not reach the
target within the task's time limit counts the limit's steps (and shows in ``successes``). Why
it exists: the suite's score pays reaching sooner, and this is where the shipped PDDPG leader
loses to NMPC and LOS (``policies/README.md``). ``--ceiling`` adds, per
episode, the fewest steps a minimum-time search finds from the fastest leader's own trajectory
(``fishmj.studies.min_time``): how much faster any controller could be. On the analytic plant it
is IPOPT's minimum-time OCP; on any other plant the cross-entropy method over the first 3 s of
actions (LOS steering after them) rolled out in that plant.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np
from tqdm import tqdm

from fishmj import suite
from fishmj.controllers import controller_from_spec, make_controller
from fishmj.errors import InputError
from fishmj.plants import make_plant
from fishmj.runner import ControllerPolicy, Episode, run_episode
from fishmj.studies.min_time import fewest_steps, search_fewest_steps

TASKS = ("cruise_paper", "cruise")


CEILING = "min-time OCP"  # the leader name of --ceiling's rows on the analytic plant
SEARCH = "min-time CEM"  # ... and on any other plant
PREFIX = 30  # periods the CEM search sets open loop (the turn and the speed-up), then LOS steers


def leader_speed(
    leaders: list[str],
    seeds: int = 5,
    plant: str = "mujoco",
    ceiling: bool = False,
    first_seed: int = 0,
) -> list[dict]:
    """One row per (task, leader): mean steps to success, per-seed steps, successes, thrust;
    with ``ceiling`` a last row per task of the min-time search's steps (the analytic plant:
    the OCP, ``CEILING``; another: the cross-entropy search over the first ``PREFIX`` periods,
    LOS steering after them, or the fastest episode itself where that is sooner, ``SEARCH``).
    Seeds run from ``first_seed`` (another range: held-out episodes to choose a policy on)."""
    rows = []
    # built once: every episode resets its controller
    controllers = {spec: controller_from_spec(spec, role="leader") for spec in leaders}
    for task in TASKS:
        fastest: dict[int, Episode] = {}  # per seed, the successful episode with fewest steps
        for spec, ctrl in controllers.items():
            steps, thrust, successes = [], [], 0
            for seed in range(first_seed, first_seed + seeds):
                env = suite.load("fish", task, task_kwargs={"plant": plant, "random": seed})
                ep = run_episode(env, ControllerPolicy(env.task, [ctrl], seed=seed, names=[spec]))
                steps.append(len(ep.rewards))
                thrust.append(float(ep.actions[:, 0, 0].mean()))
                successes += bool(ep.success)
                if ep.success and (
                    seed not in fastest or len(ep.rewards) < len(fastest[seed].rewards)
                ):
                    fastest[seed] = ep
            rows.append(
                {
                    "task": f"fish/{task}",
                    "leader": spec,
                    "plant": plant,
                    "mean_steps": float(np.mean(steps)),
                    "steps": steps,
                    "successes": successes,
                    "mean_thrust_n": float(np.mean(thrust)),
                }
            )
        if ceiling:
            rows.append(_ceiling_row(task, fastest, env.task.success_distance, plant))
    return rows


def _ceiling_row(task: str, fastest: dict[int, Episode], radius: float, plant: str) -> dict:
    """The min-time search's steps per seed, warm-started from that seed's fastest episode:
    IPOPT's OCP on the analytic plant, the cross-entropy search in any other plant."""
    episodes = [ep for _, ep in sorted(fastest.items())]
    if plant == "analytic":
        steps = [
            fewest_steps(ep.states[:, 0], ep.actions[:, 0], ep.targets[0, 0], radius)
            for ep in episodes
        ]
    else:
        sim, los = make_plant(plant), make_controller("los", role="leader")
        steps = [
            min(
                len(ep.rewards),
                search_fewest_steps(
                    sim,
                    ep.states[0, 0],
                    ep.actions[:PREFIX, 0],
                    ep.targets[0, 0],
                    radius,
                    los,
                    limit=len(ep.rewards) + PREFIX,
                )[0],
            )
            for ep in tqdm(episodes, desc=f"fish/{task} min-time CEM", unit="ep", file=sys.stderr)
        ]
    return {
        "task": f"fish/{task}",
        "leader": CEILING if plant == "analytic" else SEARCH,
        "plant": plant,
        "mean_steps": float(np.mean(steps)) if steps else None,
        "steps": steps,
        "successes": len(steps),
        "mean_thrust_n": None,
    }


def fastest(rows: list[dict]) -> str | None:
    """The leader with the fewest steps summed over the tasks among those reaching every
    target (None if none does): the one to ship when the rows are held-out episodes."""
    leaders = [r["leader"] for r in rows if r["leader"] not in (CEILING, SEARCH)]
    ok = [
        spec
        for spec in dict.fromkeys(leaders)
        if all(r["successes"] == len(r["steps"]) for r in rows if r["leader"] == spec)
    ]
    total = {spec: sum(r["mean_steps"] for r in rows if r["leader"] == spec) for spec in ok}
    return min(total, key=total.get) if total else None


def _number(value: float | None, digits: int = 2) -> str:
    """A table cell of 7 characters; a dash where there is no figure."""
    return f"{'-':>7s}" if value is None else f"{value:7.{digits}f}"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m fishmj.studies.leader_speed", description=__doc__.split("\n\n")[0]
    )
    p.add_argument("--leaders", default="pddpg,nmpc,los", help="comma list of leader specs")
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--first-seed", type=int, default=0, help="seeds run from this one")
    p.add_argument("--plant", default="mujoco")
    p.add_argument(
        "--ceiling",
        action="store_true",
        help="add the fewest steps a min-time search finds (analytic: IPOPT's OCP; else CEM)",
    )
    p.add_argument("--json", action="store_true")
    args = p.parse_args(argv)
    if args.seeds < 1:
        print("error: --seeds: expected >= 1", file=sys.stderr)
        return 2
    try:
        rows = leader_speed(
            args.leaders.split(","), args.seeds, args.plant, args.ceiling, args.first_seed
        )
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{'task':18s} {'leader':48s} {'steps':>7s} {'reached':>7s} {'thrust':>7s}")
    for r in rows:
        print(
            f"{r['task']:18s} {r['leader']:48s} {_number(r['mean_steps'], 1)} "
            f"{r['successes']:4d}/{len(r['steps']):<2d} {_number(r['mean_thrust_n'])}"
        )
    print(f"fastest reaching every target: {fastest(rows)}")
    if args.json:
        print(json.dumps(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
