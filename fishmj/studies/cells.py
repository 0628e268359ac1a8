"""One study cell: an episode of a suite task with one controller on one plant, scored.

Cell: ``{"task": "fish/circle", "controller": SPEC, "plant": "mujoco", "plant_kwargs": {...},
"seed": 0, "time_limit": 20.0, "inputs": {...}}``, SPEC a controller spec
(:mod:`fishmj.controllers.spec`, e.g. ``pddpg+np=3+predict=off``: the policy trained with
N_p = 3); a spec that reads the policy folder, given one, adds ``"policies": DIR``. ``inputs``
holds the fishmj version and the content hash of every policy and layout file the cell reads
and, for a user's entry-point controller, of its source file, so that the cell's key
(:func:`fishmj.studies.grid.cell_key`) changes, and a study reruns it, when one of them is
replaced (a source that cannot be read is keyed by the run, so it is never served from cache).
Every fish of the task is driven by SPEC (school/follow: its leader too, as ``fishmj run
--controller`` does), unless the cell names a ``"leader": SPEC`` (tasks with a leader only),
which then drives the leader alone: the cells where only the followers change. SPEC may be a
floor (``zero``, ``random``: :data:`fishmj.runner.REFERENCES`).

Score (suite-style, 0-1000): the task's own episode return times 1000 / T, T the time limit's
steps. Rewards are in [0, 1]; a task that ends early on success (cruise at the target, the
circle's lap done, a school's last waypoint) already paid the steps it did not run (absorbing
success, ``fishmj.suite.common``: the best reward to the fish whose mission it is, a school's
followers their mean), so reaching it sooner never scores lower; an early end by leaving the
pool gets nothing for the remaining steps. School tasks add ``leader_score`` and
``followers_score`` on the same scale.
"""

from __future__ import annotations

import inspect
import re
import sys
import uuid
from pathlib import Path

from fishmj import __version__, entrypoints, suite
from fishmj.controllers import controller_from_spec, parse_spec
from fishmj.controllers.spec import POLICY_FILES
from fishmj.files import file_digest
from fishmj.runner import ControllerPolicy, run_episode
from fishmj.suite.environment import scripted_leader, task_arguments
from fishmj.suite.layouts import layout_path
from fishmj.suite.randomize import Randomization
from fishmj.suite.summary import episode_metrics


def _factory(task: str):
    """The suite factory of ``task`` (DOMAIN/TASK)."""
    domain, name = task.split("/")
    return getattr(suite, domain).SUITE[name]


def _factory_defaults(task: str) -> dict:
    """Keyword defaults of the suite factory of ``task``."""
    defaults = task_arguments(_factory(task))
    return {k: v for k, v in defaults.items() if v is not inspect.Parameter.empty}


def default_time_limit(task: str) -> float:
    """The suite's own time limit of ``task`` (its factory's default), in s."""
    return float(_factory_defaults(task)["time_limit"])


def pddpg_variants(policy_dir: Path) -> list[int]:
    """N_p values with a leader policy in ``policy_dir``, ascending. A missing follower policy
    of the same N_p is stood in for by the leader's (:func:`fishmj.controllers.spec.np_policy`)."""
    found = {
        int(m.group(1))
        for p in policy_dir.glob("leader_np*.npz")
        if (m := re.fullmatch(r"leader_np(\d+)\.npz", p.name))
    }
    return sorted(found)


def expand_controllers(specs: list[str], policy_dir: Path | None = None) -> list[str]:
    """Controller specs with plain ``pddpg``, given a policy folder, replaced per N_p found
    there by ``pddpg+np=N+predict=off`` and (N > 0) ``pddpg+np=N+predict`` (kept as ``pddpg``
    when none is found, so its cells record why); without a folder plain ``pddpg`` is the
    shipped leader and default follower."""
    out: list[str] = []
    for spec in specs:
        variants = pddpg_variants(policy_dir) if spec == "pddpg" and policy_dir else []
        for n in variants:
            out += [f"pddpg+np={n}+predict=off"] + ([f"pddpg+np={n}+predict"] if n > 0 else [])
        if not variants:
            out.append(spec)
    return list(dict.fromkeys(out))


def has_leader(task: str) -> bool:
    """Whether ``task`` has a leader that a cell's ``"leader"`` may drive (the school tasks)."""
    return "leader_controller" in _factory_defaults(task)


def _policy(task, cell: dict) -> ControllerPolicy:
    """A policy driving every controlled fish of ``task`` with the cell's controller (built per
    role), its leader with the cell's ``leader`` where it names one."""
    policy_dir = _policy_dir(cell)
    specs = [cell["controller"]] * task.n_controlled
    if "leader" in cell and task.controlled[0] == task.leader_index:
        specs[0] = cell["leader"]
    return ControllerPolicy(task, specs, seed=cell["seed"], policy_dir=policy_dir)


def make_cell(
    task: str,
    controller: str,
    plant: str,
    plant_kwargs: dict,
    seed: int,
    time_limit: float,
    policy_dir: Path | None = None,
    randomize: dict | None = None,
    leader: str | None = None,
) -> dict:
    """The JSON-native cell of one episode (see the module docstring); ``randomize``: model
    ``edits`` and a ``hook`` entry point applied every episode (:mod:`fishmj.suite.randomize`);
    ``leader``, where the task has one, drives its leader."""
    cell = {
        "task": task,
        "controller": controller,
        "plant": plant,
        "plant_kwargs": dict(plant_kwargs),
        "seed": int(seed),
        "time_limit": float(time_limit),
    }
    specs = [controller]
    if leader is not None and has_leader(task):
        cell["leader"] = leader
        specs.append(leader)
    parsed = [parse_spec(c) for c in specs]
    if policy_dir is not None and any(p.reads_policy_folder for p in parsed):
        cell["policies"] = str(policy_dir.resolve())
    files = [f for c in specs for f in input_files(task, c, policy_dir)]
    cell["inputs"] = {
        "fishmj": __version__,
        "files": {str(p): file_digest(p) if p.is_file() else "missing" for p in files},
    }
    entries = [p.name for p in parsed if p.is_entry_point]
    if entries:  # the controller's source (and the leader's, when it is another one)
        keys = [_source_key(name) for name in entries]
        cell["inputs"]["source"] = keys[0] if len(keys) == 1 else keys
    if randomize:
        cell["randomize"] = dict(randomize)
        if randomize.get("hook"):
            cell["inputs"]["randomize_source"] = _source_key(randomize["hook"])
    return cell


def _source_key(name: str) -> str:
    """What a cell's key holds of entry point ``name``: its source's hash (else never cached)."""
    return entrypoints.source_digest(name) or _uncached(name)


_RUN_TOKEN = uuid.uuid4().hex  # this process's: an unhashable controller's cells never match
_WARNED: set[str] = set()


def _uncached(name: str) -> str:
    """The stand-in key of a controller whose source cannot be hashed (one line says so)."""
    if name not in _WARNED:
        _WARNED.add(name)
        print(f"{name}: its source cannot be read to hash, not cached", file=sys.stderr)
    return "uncached:" + _RUN_TOKEN


def input_files(task: str, controller: str, policy_dir: Path | None = None) -> list[Path]:
    """The policy files (either role's) and the layout file an episode of ``task`` driven by
    ``controller`` reads, resolved."""
    spec = parse_spec(controller)
    files = []
    if spec.name in POLICY_FILES:
        from fishmj.controllers.pddpg import default_policy  # late: torch loads slowly

        for role in ("leader", "follower"):
            policy = spec.kwargs(role, policy_dir).get("policy")
            if policy is None and spec.name == "pddpg":
                policy = default_policy(role)
            if policy is not None:
                files.append(Path(policy))
    layout = _factory_defaults(task).get("layout")
    if isinstance(layout, str):
        files.append(layout_path(layout))
    return [p.resolve() for p in files]


def _policy_dir(cell: dict) -> Path | None:
    return Path(cell["policies"]) if "policies" in cell else None


def cell_environment(cell: dict):
    """The suite environment of ``cell``; a task with a scripted leader (school/follow) gets
    the cell's controller as its leader."""
    kwargs = {
        "plant": cell["plant"],
        "plant_kwargs": cell["plant_kwargs"],
        "random": cell["seed"],
        "time_limit": cell["time_limit"],
    }
    if "randomize" in cell:
        kwargs["randomize"] = Randomization(**cell["randomize"])
    if scripted_leader(_factory(cell["task"])):
        kwargs["leader_controller"] = controller_from_spec(
            cell.get("leader", cell["controller"]), "leader", _policy_dir(cell)
        )
    return suite.load_name(cell["task"], task_kwargs=kwargs)


def run_cell(cell: dict) -> dict:
    """Run ``cell``'s episode; its metrics (``fishmj.suite.summary.episode_metrics``) and score."""
    env = cell_environment(cell)
    episode = run_episode(env, _policy(env.task, cell))
    steps = env.task.step_limit
    return episode_metrics(env.task, episode) | {
        "score": 1000.0 * episode.episode_return / steps,
        "steps": len(episode.rewards),
    }
