"""The NMPC optimal control problem of Sec. 3.2 (eqs 12-17) as a CasADi NLP.

Kept apart from the controller (:mod:`fishmj.controllers.nmpc`) and from the simulator (the
plants), as do-mpc separates model, controller and simulator: this module only turns a
configuration into a CasADi NLP (:mod:`fishmj.controllers.nmpc_solvers` solves it).

Discretisation: direct multiple shooting on the control grid (``horizon`` steps of ``dt``), one
RK4 step of :func:`fishmj.dynamics.rk4_step` per interval on CasADi symbols (the same
discretisation as the analytic plant, so the model matches it exactly). The integral of eq (12)
becomes the sum over the grid of eq (15), plus the terminal penalty eq (16):

    J = sum_{k<T} (e_k' Q e_k + u_k' R u_k) + e_T' K e_T,
    e_k = (x_k - x_g, y_k - y_g, phi_k - phi_d)

Decision vector ``w = (s_0, a_0, s_1, a_1, ..., s_T)`` (stage-interleaved, which keeps the KKT
matrix banded for the sparse QP solver); parameters
``p = (s_measured (6), target (2), phi_d)``: every stage references the target (the paper's
setpoint stabilisation, a moving target taken as still at each sampling instant). With
``adapt`` (``nmpc+adapt``) ``p`` ends with the estimated water current (c_x, c_y), which the
RK4 model steps in (:mod:`fishmj.dynamics`), and with ``adapt="full"`` then with the estimated
mass scale k_m of Table 1's inertias: a different NLP, so different generated C and its
own compiled library (:mod:`fishmj.controllers.codegen` keys them by their source).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import casadi as ca
import numpy as np

from fishmj.dynamics import ACTION_DIM, STATE_DIM, rk4_step
from fishmj.params import FishParams

N_PARAMS = STATE_DIM + 3  # measured state, target (x, y), heading reference
PHI_D = N_PARAMS - 1  # the heading reference's index in p


@dataclass(frozen=True)
class OCPConfig:
    """Everything that fixes the NLP; hashable so that equal configurations share one solver
    (its settings checked as :class:`fishmj.controllers.nmpc.NMPCOptions`)."""

    params: FishParams
    dt: float
    horizon: int
    Q: tuple[float, float, float]
    R: tuple[float, float]
    K: tuple[float, float, float]
    low: tuple[float, float]
    high: tuple[float, float]
    substeps: int = 1
    adapt: str = "off"  # "current": p ends with (c_x, c_y); "full": then with k_m

    @property
    def n_adapted(self) -> int:
        """How many estimated numbers end ``p``: 0, the current (2), or it and k_m (3)."""
        return {"off": 0, "current": 2, "full": 3}[self.adapt]

    @property
    def n_p(self) -> int:
        """The length of the parameter vector ``p``."""
        return N_PARAMS + self.n_adapted

    def step(self, s: Any, a: Any, adapted: Any = None) -> Any:
        """One control period of the model from ``s`` under ``a``, at the estimated numbers
        ``adapted`` (the end of ``p``; None without ``adapt``): in the water current, the
        inertias of Table 1 times k_m."""
        params, current = self.params, None
        if self.n_adapted:
            current = adapted[0:2]
        if self.n_adapted == 3:
            params = _Scaled.of(self.params, adapted[2])
        return rk4_step(s, a, params, self.dt, self.substeps, current)

    @property
    def n_w(self) -> int:
        return self.horizon * (STATE_DIM + ACTION_DIM) + STATE_DIM

    def layout(self) -> tuple[np.ndarray, np.ndarray]:
        """Index arrays into ``w``: states (T+1, 6) and actions (T, 2)."""
        stride = STATE_DIM + ACTION_DIM
        starts = np.arange(self.horizon + 1) * stride
        xi = starts[:, None] + np.arange(STATE_DIM)
        ui = starts[:-1, None] + STATE_DIM + np.arange(ACTION_DIM)
        return xi, ui

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(lbw, ubw): actions inside eq (17), states free."""
        lbw, ubw = np.full(self.n_w, -np.inf), np.full(self.n_w, np.inf)
        _, ui = self.layout()
        lbw[ui], ubw[ui] = self.low, self.high
        return lbw, ubw


class _Scaled(NamedTuple):
    """:class:`FishParams`'s fields as CasADi expressions (what the model's equations read)."""

    m11: Any
    m22: Any
    m33: Any
    d11: Any
    d22: Any
    d33: Any

    @classmethod
    def of(cls, p: FishParams, mass: Any) -> _Scaled:
        """``p`` with its inertias times ``mass`` (as ``p.scaled(mass)``)."""
        return cls(p.m11 * mass, p.m22 * mass, p.m33 * mass, p.d11, p.d22, p.d33)


def objective(cfg: OCPConfig, s: list, a: list, p: ca.SX | ca.MX) -> ca.SX | ca.MX:
    """J of eqs (15)-(16) for states ``s`` (T + 1) and actions ``a`` (T) at parameters ``p``."""
    reference = ca.vertcat(p[STATE_DIM : STATE_DIM + 2], p[PHI_D])
    Q, R, K = (ca.diag(ca.DM(v)) for v in (cfg.Q, cfg.R, cfg.K))

    def err(k: int) -> ca.SX | ca.MX:
        return s[k][:3] - reference

    f = err(cfg.horizon).T @ K @ err(cfg.horizon)
    for k in range(cfg.horizon):
        f += err(k).T @ Q @ err(k) + a[k].T @ R @ a[k]
    return f


def build_nlp(cfg: OCPConfig) -> dict[str, ca.SX]:
    """The multiple-shooting NLP ``{x, p, f, g}``; ``g == 0`` holds the shooting gaps."""
    w = ca.SX.sym("w", cfg.n_w)
    p = ca.SX.sym("p", cfg.n_p)
    xi, ui = cfg.layout()
    s = [w[idx.tolist()] for idx in xi]
    a = [w[idx.tolist()] for idx in ui]
    gaps = [s[0] - p[:STATE_DIM]]
    adapted = p[N_PARAMS:] if cfg.n_adapted else None
    for k in range(cfg.horizon):
        gaps.append(s[k + 1] - cfg.step(s[k], a[k], adapted))
    return {"x": w, "p": p, "f": objective(cfg, s, a, p), "g": ca.vertcat(*gaps)}
