"""Helpers shared by CLI commands: sub-command parsers, writing CSV, printing JSON.

Input checks live in :mod:`fishmj.validation`.
"""

from __future__ import annotations

import argparse
import csv
import importlib
import sys
from collections.abc import Callable
from contextlib import nullcontext
from pathlib import Path
from typing import Any

import numpy as np

from fishmj.controllers.spec import CONTROLLERS, POLICY_FILES, Spec, parse_spec
from fishmj.errors import InputError
from fishmj.files import atomic_writer
from fishmj.jsonio import dumps
from fishmj.paths import check_output_file


def add_command(sub, name: str, help: str, func) -> argparse.ArgumentParser:
    """Add sub-command ``name`` whose --help shows defaults."""
    p = sub.add_parser(
        name, help=help, description=help, formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    p.set_defaults(func=func)
    return p


def write_csv(path: str | None, columns: list[str], rows: np.ndarray) -> None:
    """Write ``rows`` under ``columns`` to ``path`` (stdout when None)."""
    with (
        nullcontext(sys.stdout)
        if path is None
        else atomic_writer(check_output_file("--out", path), newline="")
    ) as fh:
        w = csv.writer(fh)
        w.writerow(columns)
        w.writerows([[repr(float(v)) for v in row] for row in rows])


def check_options(spec: Spec, option: str) -> None:
    """InputError naming ``option`` and ``spec`` when an option of it cannot take effect for a
    leader or a follower (its controller's ``check_arguments``), before anything is built."""
    if spec.name not in CONTROLLERS:
        return
    module, name = CONTROLLERS[spec.name].split(":")
    controller = getattr(importlib.import_module(module), name)
    for role in ("leader", "follower"):
        try:
            controller.check_arguments(role, **spec.kwargs(role))
        except InputError as exc:
            raise InputError(f"{option} {spec}: {exc}") from None


def study_controllers(text: str, policies: str | None) -> tuple[list[str], Path | None]:
    """A study's ``--controllers`` specs (canonical) and ``--policies`` folder, checked: every
    PDDPG policy they name is loaded for both roles now, so a missing or damaged file is an
    error naming the spec rather than failed cells."""
    from fishmj.studies.options import parse_list

    policy_dir = Path(policies) if policies else None
    if policy_dir is not None and not policy_dir.is_dir():
        raise InputError(f"--policies {policies}: no such folder")
    specs = [parse_spec(c, "--controllers") for c in parse_list("--controllers", text)]
    for spec in specs:
        check_options(spec, "--controllers")
        for role in ("leader", "follower") if spec.name in POLICY_FILES else ():
            try:
                spec.build(role, policy_dir)
            except InputError as exc:
                raise InputError(f"--controllers {spec}: {exc}") from None
    return list(dict.fromkeys(map(str, specs))), policy_dir


def study_status(command: str, report: dict) -> int:
    """A study's exit status once its tables are out: 0 when every cell ran, else 1 after one
    stderr line saying how many cells failed and each controller's first reason (the tables
    leave them out; the same command retries them)."""
    if not report["n_errors"]:
        return 0
    why = "; ".join(f"{c}: {e}" for c, e in report["errors"].items())
    print(
        f"fishmj {command}: error: {report['n_errors']} cell(s) failed and are left out of the "
        f"tables ({why}); the same command retries them",
        file=sys.stderr,
    )
    return 1


def print_json(obj: Any) -> None:
    """Print ``obj`` as one strict JSON line on stdout (the last line of a --json command):
    numpy values native, NaN and infinity null (:mod:`fishmj.jsonio`)."""
    print(dumps(obj))


def emit(result: dict, as_json: bool, table: Callable[[dict], None]) -> int:
    """A command's figures: one JSON line with ``--json``, else its readable ``table``; 0."""
    if as_json:
        print_json(result)
    else:
        table(result)
    return 0
