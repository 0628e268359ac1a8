"""The solvers of the NMPC problem (:mod:`fishmj.controllers.nmpc_problem`): the condensed
Newton method (:mod:`fishmj.controllers.nmpc_condensed`) or a CasADi nlpsol, one per setting."""

from __future__ import annotations

from functools import lru_cache

import casadi as ca

from fishmj.controllers.codegen import compiler
from fishmj.controllers.nmpc_condensed import CondensedNewton
from fishmj.controllers.nmpc_problem import OCPConfig, build_nlp

SOLVERS = ("condensed", "ipopt")
"""Solver names: ``condensed`` (exact Newton on the condensed OCP, compiled to C when a compiler
is present; the fast default, :mod:`fishmj.controllers.nmpc_condensed`) and ``ipopt`` (the
reference, and the rescue of a failed condensed solve)."""


def _ipopt_options(max_iter: int | None) -> dict:
    """Quiet IPOPT options, ``max_iter`` capping its iterations."""
    ipopt = {"print_level": 0, "sb": "yes"} | ({"max_iter": max_iter} if max_iter else {})
    return {
        "print_time": False,
        "error_on_fail": False,
        "show_eval_warnings": False,
        "ipopt": ipopt,
    }


def make_solver(
    cfg: OCPConfig,
    name: str = "condensed",
    max_iter: int | None = None,
    compile: bool | None = None,
):
    """The solver for ``cfg``, shared by every controller with the same settings. ``compile``
    (None = when a C compiler is present) applies to ``condensed``; ``name`` is one of
    :data:`SOLVERS` (checked by :class:`fishmj.controllers.nmpc.NMPCOptions`)."""
    if name != "condensed":
        compile = None
    elif compile is None:
        compile = compiler() is not None
    return _make_solver(cfg, name, max_iter, compile)


@lru_cache(maxsize=32)
def _make_solver(cfg: OCPConfig, name: str, max_iter: int | None, compile: bool | None):
    if name == "condensed":
        return CondensedNewton(cfg, max_iter, compile=compile)
    return ca.nlpsol("nmpc_ipopt", "ipopt", build_nlp(cfg), _ipopt_options(max_iter))
