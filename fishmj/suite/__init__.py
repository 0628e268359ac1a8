"""fishmj's task suite, dm_control style: ``load("fish", "circle", task_kwargs={...})``.

Every task factory takes ``random=`` (seed or RandomState) and ``plant=`` (``analytic``,
``mujoco``, ``mujoco-exact``) plus ``plant_kwargs=`` (the MuJoCo plants' mismatch knobs) as
task kwargs; specs are identical on every plant. Factories are plain functions, dm_control
style; :func:`task_arguments` lists every argument of one with its default
(``task_arguments(fishmj.suite.school.follow)``).
Episodes end on success, which is absorbing (``fishmj.suite.common``): returns rank policies as
their missions do.
"""

from __future__ import annotations

from fishmj.errors import InputError
from fishmj.suite import fish, school
from fishmj.suite.environment import task_arguments as task_arguments

_DOMAINS = {"fish": fish, "school": school}

ALL_TASKS = tuple((domain, task) for domain, module in _DOMAINS.items() for task in module.SUITE)
BENCHMARKING = tuple(
    (domain, task)
    for domain, module in _DOMAINS.items()
    for task in module.SUITE.tagged("benchmarking")
)


def task_names() -> list[str]:
    return [f"{d}/{t}" for d, t in ALL_TASKS]


def load(
    domain_name: str,
    task_name: str,
    task_kwargs: dict | None = None,
    environment_kwargs: dict | None = None,
):
    """Build the environment ``domain_name/task_name``; unknown names list what exists."""
    if domain_name not in _DOMAINS:
        raise InputError(f"domain {domain_name!r}: expected one of {', '.join(_DOMAINS)}")
    suite = _DOMAINS[domain_name].SUITE
    if task_name not in suite:
        raise InputError(
            f"task {domain_name + '/' + task_name!r}: expected one of {', '.join(task_names())}"
        )
    kwargs = dict(task_kwargs or {})
    if environment_kwargs is not None:
        kwargs["environment_kwargs"] = environment_kwargs
    try:
        return suite[task_name](**kwargs)
    except TypeError as exc:
        raise InputError(f"task_kwargs for {domain_name}/{task_name}: {exc}") from None


def load_name(name: str, **kwargs):
    """``load`` from ``"domain/task"``."""
    if name.count("/") != 1:
        raise InputError(f"task {name!r}: expected DOMAIN/TASK, one of {', '.join(task_names())}")
    domain, task = name.split("/")
    return load(domain, task, **kwargs)
