"""The Sec. 4 test experiments as suite episodes with the shipped (or given) policies.

Choices stated (the paper does not print them): the fix-point case is ``fish/cruise_paper``
(start (2, 2), yaw -100 deg, target (6, 6)); the circle is ``fish/circle`` (start near (6, 3)
heading north); the square school runs one follower at the paper's d_f = 0.5 m, phi_f = 135 deg
per mission behind a PDDPG leader: the default PDDPG follower (trained on follow episodes), the
paper-faithful one (trained on static fix-points), an NMPC and a LOS follower and the
event-triggered selector, each with eq (1) in both forms (the printed one is how the paper's
numbers are best matched, see the report). Every run uses seed ``seed``, so the start jitter is
the same for each controller. PDDPG and NMPC fly the paper's fixed model (``+adapt=off``, not
fishmj's default online estimate): this is the reproduction of the paper's method.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from fishmj import suite
from fishmj.controllers import Controller, controller_from_spec, make_controller
from fishmj.controllers.pddpg import POLICY_DIR, PDDPGController
from fishmj.runner import ControllerPolicy, run_episode
from fishmj.suite.episode import Episode
from fishmj.suite.summary import episode_metrics

SWEEP_POLICIES = POLICY_DIR / "sweep"
PAPER_PDDPG = "pddpg+adapt=off"  # the shipped PDDPG policy of the fish's role on the paper's model
PAPER_NMPC = "nmpc+adapt=off+standoff=0"  # eqs 12-17 as printed: the fixed model, on the point


def leader_policy(n_p: int, folder: Path = SWEEP_POLICIES) -> Path | None:
    """The N_p-ablation leader policy (seed 0 of the stored sweep, the same budget for every
    N_p) trained with ``n_p`` prediction steps, if present."""
    path = folder / f"leader_np{n_p}.npz"
    return path if path.is_file() else None


def _episode(
    task: str,
    controllers: list[str | Controller],
    plant: str,
    seed: int,
    names: list[str] | None = None,
    time_limit: float | None = None,
    **task_kwargs,
) -> tuple[Episode, dict]:
    """One episode of ``task`` (capped at ``time_limit`` s; None: the task's own) and its
    metrics."""
    if time_limit is not None:
        task_kwargs["time_limit"] = time_limit
    env = suite.load_name(task, task_kwargs={"plant": plant, "random": seed, **task_kwargs})
    ep = run_episode(env, ControllerPolicy(env.task, controllers, seed=seed, names=names))
    return ep, episode_metrics(env.task, ep)


def fix_point(
    plant: str,
    n_ps: list[int],
    seed: int = 0,
    folder: Path = SWEEP_POLICIES,
    time_limit: float | None = None,
) -> dict[int, tuple[Episode, dict]]:
    """Figs 5-6: ``fish/cruise_paper`` with the leader policy of each available N_p."""
    out = {}
    for n_p in n_ps:
        path = leader_policy(n_p, folder)
        if path is not None:
            ctrl = PDDPGController(role="leader", policy=path, adapt="off")
            out[n_p] = _episode("fish/cruise_paper", [ctrl], plant, seed, time_limit=time_limit)
    return out


def circle(plant: str, seed: int = 0, time_limit: float | None = None) -> tuple[Episode, dict]:
    """Figs 7-8: the shipped PDDPG leader on the circle."""
    return _episode("fish/circle", [PAPER_PDDPG], plant, seed, time_limit=time_limit)


# The paper-faithful follower: the paper's state, reward and episodes (static fix-points, Done
# ends them), d_max 6 m (policies/README.md); the default "pddpg" follower is trained on follow
# episodes (moving eq (1) targets).
PAPER_FOLLOWER = POLICY_DIR / "follower_np5_paper.npz"
SQUARE_FOLLOWERS: dict[str, Callable[[], Controller]] = {
    "pddpg": lambda: make_controller("pddpg", role="follower", adapt="off"),
    "pddpg_paper": lambda: PDDPGController(role="follower", policy=PAPER_FOLLOWER, adapt="off"),
    "nmpc": lambda: controller_from_spec(PAPER_NMPC, "follower"),
    "los": lambda: make_controller("los", role="follower"),
    "selector": lambda: make_controller(
        "selector", role="follower", primary=PAPER_PDDPG, secondary=PAPER_NMPC
    ),
}


EQ1_FORMS = ("rigid", "printed")


def square(
    plant: str,
    follower: str,
    seed: int = 0,
    eq1_form: str = "rigid",
    time_limit: float | None = None,
) -> tuple[Episode, dict]:
    """Figs 9-11: PDDPG leader on the square, one follower (d_f 0.5 m, phi_f 135 deg), eq (1)
    in its rigid-offset (default) or printed form."""
    return _episode(
        "school/square",
        [PAPER_PDDPG, SQUARE_FOLLOWERS[follower]()],
        plant,
        seed,
        names=["pddpg", follower],
        time_limit=time_limit,
        n_followers=1,
        eq1_form=eq1_form,
    )
