"""The solvers of the NMPC problem (:mod:`fishmj.controllers.nmpc_problem`): the condensed
Newton method (:mod:`fishmj.controllers.nmpc_condensed`) or a CasADi nlpsol, one per setting."""

from __future__ import annotations

from functools import lru_cache

import casadi as ca

from fishmj.controllers.codegen import compiler
from fishmj.controllers.nmpc_condensed import CondensedNewton
from fishmj.controllers.nmpc_problem import OCPConfig, build_nlp
from fishmj.errors import InputError

SOLVERS = ("condensed", "sqp", "ipopt", "fatrop")
"""Solver names: ``condensed`` (exact Newton on the condensed OCP, compiled to C when a compiler
is present; the fast default, :mod:`fishmj.controllers.nmpc_condensed`), ``sqp`` (sqpmethod +
qrqp, exact Hessian), ``ipopt`` (the reference), ``fatrop`` (structure-exploiting interior
point)."""


_QUIET = {"print_time": False, "error_on_fail": False, "show_eval_warnings": False}


def _solver_options(name: str, max_iter: int | None, n_g: int) -> tuple[str, dict]:
    """CasADi plugin and quiet options for the named solver."""
    if name == "sqp":
        opts = {
            "qpsol": "qrqp",
            "hessian_approximation": "exact",
            "print_header": False,
            "print_iteration": False,
            "print_status": False,
            "qpsol_options": {"print_iter": False, "print_header": False, "error_on_fail": False},
        }
        if max_iter is not None:
            opts["max_iter"] = max_iter
        return "sqpmethod", opts
    if name == "ipopt":
        ipopt = {"print_level": 0, "sb": "yes"}
        if max_iter is not None:
            ipopt["max_iter"] = max_iter
        return "ipopt", {"ipopt": ipopt}
    if name == "fatrop":
        fatrop = {"print_level": 0}
        if max_iter is not None:
            fatrop["max_iter"] = max_iter
        return "fatrop", {"structure_detection": "auto", "equality": [True] * n_g, "fatrop": fatrop}
    raise InputError(f"solver={name!r}: expected one of {', '.join(SOLVERS)}")


# C code generation of the NLP's functions: ~20 % faster solves for ~5 s of gcc at construction
_JIT = {"jit": True, "compiler": "shell", "jit_options": {"flags": ["-O1"], "verbose": False}}


def make_solver(
    cfg: OCPConfig,
    name: str = "condensed",
    max_iter: int | None = None,
    jit: bool = False,
    compile: bool | None = None,
):
    """The solver for ``cfg``, shared by every controller with the same settings. ``compile``
    (None = when a C compiler is present) applies to ``condensed``, ``jit`` to the nlpsols."""
    if name != "condensed":
        compile = None
    elif compile is None:
        compile = compiler() is not None
    return _make_solver(cfg, name, max_iter, jit, compile)


@lru_cache(maxsize=32)
def _make_solver(cfg: OCPConfig, name: str, max_iter: int | None, jit: bool, compile: bool | None):
    if name == "condensed":
        return CondensedNewton(cfg, max_iter, compile=compile)
    nlp = build_nlp(cfg)
    plugin, opts = _solver_options(name, max_iter, nlp["g"].numel())
    return ca.nlpsol(f"nmpc_{name}", plugin, nlp, {**_QUIET, **opts, **(_JIT if jit else {})})
