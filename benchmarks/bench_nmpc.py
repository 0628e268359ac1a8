"""NMPC solve time and agreement with IPOPT in closed loop on the analytic plant.

Runs, for IPOPT (the reference) and the fast default solver:

* ``fixpoints``: from (0, 0, -100 deg) to five fixed targets in turn, each held ``--hold`` steps
  (targets ahead, beside and behind the fish);
* ``circle``: the Sec. 4.2.2 circle (centre (4, 4), radius 2, 200 points, switch at 0.3 m);

and reports median / p95 time per step, its speed-up over IPOPT in the same run, the largest
action difference and closed-loop position difference against IPOPT's run, then the cost of one
control period for ``--followers`` followers behind a LOS-driven leader on the Sec. 4.2.3
square. Prints a table, then one JSON line. Goals: median >= 12x faster than IPOPT in every
scenario, p95 <= 0.6 ms, the followers' period <= 2 ms, closed loop within 1 cm of IPOPT's.
Times are wall clock per ``act`` call; the CPU-time columns (this thread's) leave out what the
OS gave other processes, which on a shared machine dominates the wall-clock tail.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import platform
import sys
import time
from collections.abc import Callable

import casadi
import numpy as np

from fishmj.controllers import make_controller
from fishmj.controllers.base import Controller, act_all
from fishmj.controllers.nmpc import NMPCOptions
from fishmj.geometry import follower_targets, target_error
from fishmj.paper import paper
from fishmj.plants import make_plant

FIXPOINTS = np.array([[4.0, 3.0], [1.0, 5.0], [5.0, 0.0], [0.0, 0.0], [3.0, -3.0]])
START = np.array(
    [0.0, 0.0, np.deg2rad(paper()["scenarios"]["fix_point"]["initial_yaw_deg"]), 0.0, 0.0, 0.0]
)


class Waypoints:
    """Targets taken in turn, switching when the fish comes within ``switch`` m (cyclic)."""

    def __init__(self, points: np.ndarray, switch: float):
        self.points, self.switch, self.index = np.asarray(points, float), switch, 0

    def __call__(self, k: int, state: np.ndarray) -> np.ndarray:
        if target_error(state, self.points[self.index % len(self.points)])[0] < self.switch:
            self.index += 1
        return self.points[self.index % len(self.points)]


def circle_points() -> np.ndarray:
    c = paper()["scenarios"]["circle"]
    ang = 2 * np.pi * np.arange(c["points"]) / c["points"]
    return np.array(c["center"]) + c["radius"] * np.stack([np.cos(ang), np.sin(ang)], axis=1)


def closed_loop(ctrl: Controller, target_at: Callable, steps: int) -> tuple[np.ndarray, ...]:
    """States (steps + 1, 6), actions (steps, 2) and CPU ms per step of ``ctrl`` on the analytic
    plant. CPU time (of this thread) leaves out the time the OS gave other processes, which on a
    shared machine dominates the wall-clock tail."""
    plant = make_plant("analytic")
    states, actions, cpu = [plant.reset(START)[0]], [], []
    for k in range(steps):
        target = target_at(k, states[-1])
        t0 = time.thread_time()
        actions.append(ctrl.act(states[-1], target))
        cpu.append(time.thread_time() - t0)
        states.append(plant.step(actions[-1])[0])
    return np.array(states), np.array(actions), np.array(cpu) * 1e3


def scenarios(hold: int) -> dict[str, Callable[[], Callable]]:
    """Name -> a factory of fresh target sequences (each run gets its own switching state)."""
    switch = paper()["scenarios"]["circle"]["switch_distance"]
    return {
        "fixpoints": lambda: lambda k, s: FIXPOINTS[min(k // hold, len(FIXPOINTS) - 1)],
        "circle": lambda: Waypoints(circle_points(), switch),
    }


def compare(fast: str, steps: int, hold: int, compile: bool | None) -> list[dict]:
    rows = []
    for name, targets in scenarios(hold).items():
        runs = {}
        for solver in ("ipopt", fast):
            ctrl = make_controller("nmpc", options=NMPCOptions(solver=solver, compile=compile))
            runs[solver] = (*closed_loop(ctrl, targets(), steps), ctrl.summary())
        (s_ref, a_ref, cpu_ref, ref), (s, a, cpu, fst) = runs["ipopt"], runs[fast]
        rows.append(
            {
                "scenario": name,
                "steps": steps,
                "ipopt_median_ms": ref["median_ms"],
                "ipopt_p95_ms": ref["p95_ms"],
                "fast_median_ms": fst["median_ms"],
                "fast_p95_ms": fst["p95_ms"],
                "speedup_median": ref["median_ms"] / fst["median_ms"],
                "speedup_cpu_median": float(np.median(cpu_ref) / np.median(cpu)),
                "ipopt_cpu_median_ms": float(np.median(cpu_ref)),
                "fast_cpu_median_ms": float(np.median(cpu)),
                "fast_cpu_p95_ms": float(np.percentile(cpu, 95)),
                "fast_mean_iterations": fst["mean_iterations"],
                "fast_rescues": fst["rescues"],
                "fast_fallbacks": fst["fallbacks"],
                "max_action_diff": float(np.max(np.abs(a - a_ref))),
                "max_position_diff_m": float(np.max(np.hypot(*(s[:, :2] - s_ref[:, :2]).T))),
            }
        )
    return rows


def school_period(fast: str, n: int, steps: int, compile: bool | None) -> dict:
    """Per-period solve cost of ``n`` NMPC followers (eq 1 targets in a V behind the leader)."""
    sq = paper()["scenarios"]["square_school"]
    leader = make_controller("los", role="leader")
    followers = [
        make_controller("nmpc", options=NMPCOptions(solver=fast, compile=compile)) for _ in range(n)
    ]
    waypoints = Waypoints(np.array(sq["leader_waypoints"]), sq["switch_distance"])
    rank = 1 + np.arange(n) // 2
    d_f = sq["follower_distance"] * rank
    phi_f = np.deg2rad(sq["follower_direction_deg"]) * np.where(np.arange(n) % 2, -1.0, 1.0)
    plant = make_plant("analytic", n_fish=n + 1)
    start = np.zeros((n + 1, 6))
    start[:, 0] = 2.0 - 0.3 * np.arange(n + 1)
    start[:, 1] = 2.0
    states = plant.reset(start)
    wall, cpu = [], []
    for k in range(steps):
        t0, c0 = time.perf_counter(), time.thread_time()
        targets = follower_targets(states[0], d_f, phi_f)
        acts = act_all(followers, states[1:], targets, [states[0]] * n)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.thread_time() - c0)
        states = plant.step(np.vstack([leader.act(states[0], waypoints(k, states[0])), acts]))
    solve = np.sum([[st.solve_time_s for st in c.stats] for c in followers], axis=0) * 1e3
    wall, cpu = np.array(wall) * 1e3, np.array(cpu) * 1e3
    return {
        "followers": n,
        "steps": steps,
        "period_median_ms": float(np.median(solve)),
        "period_p95_ms": float(np.percentile(solve, 95)),
        "period_wall_median_ms": float(np.median(wall)),
        "period_wall_p95_ms": float(np.percentile(wall, 95)),
        "period_cpu_median_ms": float(np.median(cpu)),
        "period_cpu_p95_ms": float(np.percentile(cpu, 95)),
        "rescues": int(sum(c.summary()["rescues"] for c in followers)),
        "fallbacks": int(sum(c.summary()["fallbacks"] for c in followers)),
    }


def machine() -> dict:
    return {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "casadi": casadi.__version__,
        "numpy": np.__version__,
    }


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--steps", type=int, default=500, help="closed-loop steps per run")
    ap.add_argument("--hold", type=int, default=100, help="steps each fixed target is held")
    ap.add_argument("--followers", type=int, default=8, help="followers in the period test")
    ap.add_argument("--solver", default="condensed", help="the fast solver compared with IPOPT")
    ap.add_argument(
        "--no-compile",
        dest="compile",
        action="store_false",
        default=None,
        help="condensed: CasADi's virtual machine instead of compiled C",
    )
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.ERROR, stream=sys.stderr)

    rows = compare(args.solver, args.steps, args.hold, args.compile)
    school = school_period(args.solver, args.followers, args.steps, args.compile)
    fast = args.solver + (" (not compiled)" if args.compile is False else "")
    print(
        f"NMPC closed loop on the analytic plant, {fast} against ipopt; ms per step, "
        "wall clock (cpu = this thread's CPU time)"
    )
    head = (
        "scenario",
        "ipopt med",
        "ipopt cpu",
        "fast med",
        "fast p95",
        "cpu med",
        "cpu p95",
        "speedup",
        "cpu x",
        "iters",
        "rescues",
        "fallbk",
        "max |da|",
        "max |dp| m",
    )
    print(("{:<10}" + "{:>11}" * (len(head) - 1)).format(*head))
    for r in rows:
        print(
            (
                "{:<10}"
                + "{:>11.3f}" * 6
                + "{:>11.1f}" * 2
                + "{:>11.2f}{:>11d}{:>11d}"
                + "{:>11.1e}{:>11.1e}"
            ).format(
                r["scenario"],
                r["ipopt_median_ms"],
                r["ipopt_cpu_median_ms"],
                r["fast_median_ms"],
                r["fast_p95_ms"],
                r["fast_cpu_median_ms"],
                r["fast_cpu_p95_ms"],
                r["speedup_median"],
                r["speedup_cpu_median"],
                r["fast_mean_iterations"],
                r["fast_rescues"],
                r["fast_fallbacks"],
                r["max_action_diff"],
                r["max_position_diff_m"],
            )
        )
    print(
        f"{school['followers']} followers, one control period ({school['steps']} periods): "
        f"wall median {school['period_wall_median_ms']:.2f} ms, p95 "
        f"{school['period_wall_p95_ms']:.2f} ms; cpu median {school['period_cpu_median_ms']:.2f}"
        f" ms, p95 {school['period_cpu_p95_ms']:.2f} ms; rescues {school['rescues']}, "
        f"fallbacks {school['fallbacks']}"
    )
    goals = {
        "median_ge_12x_ipopt": all(r["speedup_median"] >= 12.0 for r in rows),
        "cpu_median_ge_12x_ipopt": all(r["speedup_cpu_median"] >= 12.0 for r in rows),
        "fast_p95_le_0.6ms": all(r["fast_p95_ms"] <= 0.6 for r in rows),
        "fast_cpu_p95_le_0.6ms": all(r["fast_cpu_p95_ms"] <= 0.6 for r in rows),
        "closed_loop_within_1cm": all(r["max_position_diff_m"] <= 0.01 for r in rows),
        "followers_period_le_2ms": school["period_wall_median_ms"] <= 2.0,
        "followers_period_cpu_le_2ms": school["period_cpu_median_ms"] <= 2.0,
    }
    print("goals: " + ", ".join(f"{k} {'yes' if v else 'NO'}" for k, v in goals.items()))
    print(
        json.dumps(
            {
                "solver": args.solver,
                "compile": args.compile,
                "closed_loop": rows,
                "school": school,
                "goals": goals,
                "load_average": os.getloadavg(),
                "machine": machine(),
            }
        )
    )


if __name__ == "__main__":
    main()
