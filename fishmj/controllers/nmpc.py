"""NMPC target following (Sec. 3.2): receding-horizon solves of :mod:`nmpc_problem`, warm-started.

:class:`NMPCOptions` holds the solver and objective settings, checked once; the heading
reference, the follower's standoff and crab, the online adaptation and what a failed solve
does are decisions recorded in docs/choices.md (its NMPC rows and "Online estimation").
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from fishmj.controllers.adapt import adapt_mode, make_estimator
from fishmj.controllers.base import Controller, Role
from fishmj.controllers.nmpc_problem import OCPConfig
from fishmj.controllers.nmpc_solvers import SOLVERS, make_solver
from fishmj.dynamics import ACTION_DIM, CONTROL_PERIOD, STATE_DIM
from fishmj.errors import InputError
from fishmj.geometry import wrap_angle
from fishmj.paper import paper
from fishmj.params import TABLE1, FishParams
from fishmj.validation import check_integer, check_number

log = logging.getLogger(__name__)

_PAPER = paper()["nmpc"]
HORIZON = int(_PAPER["horizon_steps"])
Q = tuple(_PAPER["Q"])
R = tuple(_PAPER["R"] * 2)  # printed diag{0.005}: the same weight on both inputs
K = tuple(_PAPER["K"] * 3)  # printed diag{0.5}: on the three error components
FOLLOWER_STANDOFF = 0.2  # m: a follower's default standoff (docs/choices.md)
CRAB_CAP = np.radians(60.0)  # the largest crab angle ``crab`` turns the standoff by
CRAB_SPEED = 0.1  # m/s: target speed from which the crab angle applies in full
CRAB_CURRENT = (0.1, 0.15)  # m/s: the persistent estimated current over which it fades in
CRAB_PERSIST = 30  # control periods: time constant of the estimate's speed that gates the crab
JUMP_DISTANCE = 0.5  # m: a target step longer than this in one period is a switch, not motion
SPEC_FIELDS = ("adapt", "standoff", "Q", "crab")  # the options a spec's +option sets


@dataclass(frozen=True)
class NMPCOptions:
    """NMPC's solver and objective settings, checked when made (InputError naming the field).

    horizon: control periods of the OCP. Q, R, K: eqs 15-16's diagonal weights (Table 1's).
    solver: ``condensed`` or ``ipopt`` (:data:`fishmj.controllers.nmpc_solvers.SOLVERS`);
    max_iter caps its iterations (None: the solver's own cap); rescue: the solver that retries
    a failed solve (None: none); substeps: RK4 steps per period of the model; compile:
    ``condensed``'s functions built as C (None: when a C compiler is present; False, or
    ``FISHMJ_COMPILE=0``: CasADi's virtual machine, the same numbers). adapt: ``current``,
    ``full`` or ``off`` (True: current, False: off), the online estimate in the OCP. standoff:
    metres a follower keeps short of its target (a leader uses 0). crab: the standoff turned by
    the crab angle (None: on where it can act, with ``adapt`` and a standoff).
    """

    horizon: int = HORIZON
    Q: tuple[float, float, float] = Q
    R: tuple[float, float] = R
    K: tuple[float, float, float] = K
    solver: str = "condensed"
    max_iter: int | None = None
    rescue: str | None = "ipopt"
    substeps: int = 1
    compile: bool | None = None
    adapt: bool | str = "current"
    standoff: float = FOLLOWER_STANDOFF
    crab: bool | None = None

    def __post_init__(self) -> None:
        for name, lo in (("horizon", 1), ("substeps", 1), ("max_iter", 0)):
            value = getattr(self, name)
            if value is not None or name != "max_iter":
                object.__setattr__(self, name, check_integer(name, value, lo))
        for name, n in (("Q", 3), ("R", 2), ("K", 3)):
            object.__setattr__(self, name, _weights(name, getattr(self, name), n))
        for name, allowed in (("solver", SOLVERS), ("rescue", (*SOLVERS, None))):
            if getattr(self, name) not in allowed:
                words = ", ".join(map(str, allowed))
                raise InputError(f"{name}={getattr(self, name)!r}: expected one of {words}")
        for name in ("compile", "crab"):
            if getattr(self, name) not in (None, True, False):
                raise InputError(f"{name}={getattr(self, name)!r}: expected on, off or None")
        object.__setattr__(self, "standoff", check_number("standoff", self.standoff, 0.0, False))
        mode = adapt_mode(self.adapt)
        if self.crab and mode == "off":
            raise InputError(
                f"crab=on with adapt={self.adapt!r}: the crab angle needs the estimated current "
                "(+adapt=current or full)"
            )
        object.__setattr__(self, "adapt", mode)

    def for_role(self, role: Role, **spec) -> NMPCOptions:
        """These options with ``spec`` (fields of :data:`SPEC_FIELDS`, what a controller spec
        sets) replaced, checked for a fish of ``role``: a follower's crab needs a standoff."""
        unknown = [k for k in spec if k not in SPEC_FIELDS]
        if unknown:
            raise InputError(
                f"nmpc: no argument {unknown[0]!r} (expected options=NMPCOptions(...) or one of "
                f"{', '.join(SPEC_FIELDS)})"
            )
        out = replace(self, **spec) if spec else self
        if out.crab and role == "follower" and out.standoff == 0:
            raise InputError("crab=on with standoff=0: a follower has no standoff to turn")
        return out


def _weights(name: str, value, n: int) -> tuple[float, ...]:
    """``value`` as ``n`` finite weights >= 0, else InputError naming ``name``."""
    try:
        w = tuple(float(v) for v in value)
    except (TypeError, ValueError):
        w = ()
    if len(w) != n or not all(math.isfinite(v) and v >= 0 for v in w):
        raise InputError(f"{name}={value!r}: expected {n} finite weights >= 0")
    return w


def standoff_target(state: np.ndarray, target: np.ndarray, standoff: float) -> np.ndarray:
    """The point ``standoff`` m short of ``target`` on the fish's line of sight to it (the
    fish's own position when nearer): the position reference of a follower that keeps station
    behind its moving eq (1) point instead of on it (``standoff``, docs/choices.md)."""
    offset = np.asarray(target, float) - state[:2]
    d = float(np.hypot(*offset))
    return target - offset * min(standoff / d, 1.0) if d > 0 else np.array(target, float)


def crabbed(
    target: np.ndarray,
    reference: np.ndarray,
    velocity: np.ndarray,
    current: np.ndarray,
    drift: float,
) -> np.ndarray:
    """``reference`` turned about ``target`` by the crab angle a current asks for: the angle from
    the target's ground velocity to its velocity through the water, capped at CRAB_CAP, faded
    in over CRAB_SPEED of target speed and over CRAB_CURRENT of ``drift``, the estimate's
    persistent speed (below it the estimate reads the model's still-water mismatch or a
    collision's brief push), so that a fish on the reference that points at the target swims
    with the water-relative course it needs to keep pace."""
    speed = float(np.hypot(*velocity))
    lo, hi = CRAB_CURRENT
    fade = min(speed / CRAB_SPEED, 1.0) * float(np.clip((drift - lo) / (hi - lo), 0.0, 1.0))
    if fade == 0.0:
        return reference
    through = np.asarray(velocity, float) - np.asarray(current, float)
    delta = wrap_angle(np.arctan2(through[1], through[0]) - np.arctan2(velocity[1], velocity[0]))
    delta = float(np.clip(delta, -CRAB_CAP, CRAB_CAP)) * fade
    c, s = np.cos(delta), np.sin(delta)
    off = np.asarray(reference, float) - target
    return target + np.array([c * off[0] - s * off[1], s * off[0] + c * off[1]])


def heading_reference(state: np.ndarray, target: np.ndarray) -> float:
    """Bearing from the fish to ``target``, unwrapped to within pi of the fish's heading."""
    bearing = np.arctan2(target[1] - state[1], target[0] - state[0])
    return float(state[2] + wrap_angle(bearing - state[2]))


class NMPCController(Controller):
    """Multiple-shooting NMPC with Table 1 weights, set by ``options`` (:class:`NMPCOptions`);
    ``spec`` are the fields a controller spec sets (``adapt``, ``standoff``, ``Q``, ``crab``:
    ``nmpc+adapt=off``, ``+standoff=M``, ``+heading=W``, ``+crab=off``), replacing options'.

    When the solver fails, the same problem is solved once more by ``options.rescue`` before
    falling back to the shifted previous plan: Newton's method can stall on an indefinite
    Hessian from a cold start with the target behind the fish, and IPOPT's solution then
    warm-starts it. Controllers built with equal settings share one compiled solver and keep
    their own warm starts, so a school of followers is a list of these.
    """

    name = "nmpc"

    def __init__(
        self,
        role: Role = "follower",
        params: FishParams = TABLE1,
        dt: float = CONTROL_PERIOD,
        options: NMPCOptions | None = None,
        **spec,
    ):
        super().__init__(role, params, dt)
        self.options = opts = (options or NMPCOptions()).for_role(role, **spec)
        self.standoff = opts.standoff if role == "follower" else 0.0  # a leader reaches waypoints
        self.estimator = make_estimator(opts.adapt, params, self.dt)
        self.crab = opts.crab is not False and self.estimator is not None and self.standoff > 0
        self.config = OCPConfig(
            params,
            self.dt,
            opts.horizon,
            opts.Q,
            opts.R,
            opts.K,
            tuple(self.low.tolist()),
            tuple(self.high.tolist()),
            opts.substeps,
            adapt=opts.adapt,
        )
        self.solver_name = opts.solver
        self.rescue = None if opts.rescue == opts.solver else opts.rescue
        self._solver = make_solver(self.config, opts.solver, opts.max_iter, opts.compile)
        self._lbw, self._ubw = self.config.bounds()
        self._xi, self._ui = self.config.layout()
        self.reset()

    @classmethod
    def check_arguments(cls, role: Role, **kwargs) -> None:
        """The options a spec sets (``kwargs``) checked for a fish of ``role``
        (:meth:`NMPCOptions.for_role`)."""
        options = kwargs.pop("options", None) or NMPCOptions()
        options.for_role(role, **kwargs)

    def reset(self) -> None:
        super().reset()
        self._w: np.ndarray | None = None  # warm start, already shifted to the next instant
        self._lam_x = np.zeros(self.config.n_w)
        self._lam_g = np.zeros(STATE_DIM * (self.config.horizon + 1))
        self._stale = 0  # steps since the last successful solve
        self._prev_target: np.ndarray | None = None
        self._drift = 0.0  # the estimated current's persistent speed (``crab``)

    def predicted(self) -> tuple[np.ndarray, np.ndarray]:
        """The warm start for the next step: predicted states (T+1, 6) and actions (T, 2)."""
        if self._w is None:
            raise RuntimeError("nmpc: no solution yet; call act() first")
        return self._w[self._xi], self._w[self._ui]

    def summary(self) -> dict[str, float]:
        """The base summary, with fallbacks and rescues counted apart."""
        out = super().summary()
        if self.stats:
            out["fallbacks"] = sum(st.status.startswith("fallback") for st in self.stats)
            out["rescues"] = sum(st.status.startswith("rescued") for st in self.stats)
        return out

    def control(self, state: np.ndarray, target: np.ndarray) -> np.ndarray:
        w0 = self._initial_guess(state)
        velocity = self._target_velocity(target)
        reference = standoff_target(state, target, self.standoff)
        if self.crab:
            c = self.estimator.current
            self._drift += (float(np.hypot(*c)) - self._drift) / CRAB_PERSIST
            reference = crabbed(target, reference, velocity, c, self._drift)
        p = np.concatenate([state, reference, [heading_reference(state, target)], *self._adapted()])
        sol, why, self._last_iterations = self._solve(self._solver, w0, p)
        if sol is None and self.rescue is not None:
            log.info(
                "nmpc %s solve failed (%s); re-solving with %s", self.solver_name, why, self.rescue
            )
            rescue = make_solver(self.config, self.rescue)
            sol, why_rescue, iters = self._solve(rescue, w0, p)
            self._last_iterations += iters
            if sol is not None:
                self._last_status = f"rescued:{why}"
            else:
                why = f"{why}, {self.rescue} {why_rescue}"
        if sol is None:
            self._stale += 1
            self._last_status = f"fallback:{why}"
            log.warning("nmpc solve failed (%s); applying the shifted previous plan", why)
            w = w0
        else:
            self._stale = 0
            w = np.asarray(sol["x"]).ravel()
            self._lam_x = np.asarray(sol["lam_x"]).ravel()
            self._lam_g = np.asarray(sol["lam_g"]).ravel()
        # a plan older than the horizon says nothing: coast with zero thrust and moment
        action = w[self._ui[0]].copy() if self._stale < self.config.horizon else np.zeros(2)
        self._w, self._lam_x = self._shift(w), self._shift(self._lam_x)
        self._lam_g = np.concatenate([self._lam_g[STATE_DIM:], self._lam_g[-STATE_DIM:]])
        return action

    def _adapted(self) -> list[np.ndarray]:
        """The estimates that end the NLP's parameters: none, the current, or it and the
        mass scale (``adapt``)."""
        est = self.estimator
        if est is None:
            return []
        return [est.current] + ([[est.mass_scale]] if self.config.adapt == "full" else [])

    def _solve(
        self, solver: ca.Function, w0: np.ndarray, p: np.ndarray
    ) -> tuple[dict | None, str, int]:
        """One solve from ``w0``: (the solution, or None if it failed; status; iterations)."""
        try:
            sol = solver(
                x0=w0,
                p=p,
                lbx=self._lbw,
                ubx=self._ubw,
                lbg=0.0,
                ubg=0.0,
                lam_x0=self._lam_x,
                lam_g0=self._lam_g,
            )
        except RuntimeError as exc:  # evaluation errors can raise even with error_on_fail off
            return None, f"exception {exc}".splitlines()[0], 0
        stats = solver.stats()
        iters = int(stats.get("iter_count", 0))
        if not stats["success"]:
            return None, str(stats["return_status"]), iters
        if not np.all(np.isfinite(np.asarray(sol["x"]))):
            return None, "nonfinite-solution", iters
        return sol, "ok", iters

    def _target_velocity(self, target: np.ndarray) -> np.ndarray:
        """Finite-difference velocity of the target (zero when first, or after a jump farther
        than ``JUMP_DISTANCE``: a waypoint switch), for ``crab``."""
        prev, self._prev_target = self._prev_target, target.copy()
        if prev is None:
            return np.zeros(2)
        step = target - prev
        return np.zeros(2) if np.hypot(*step) > JUMP_DISTANCE else step / self.dt

    def _initial_guess(self, state: np.ndarray) -> np.ndarray:
        """The shifted previous solution, its headings moved by whole turns onto the measured
        one; on the first step, the measured state held with zero actions."""
        if self._w is None:
            w = np.zeros(self.config.n_w)
            w[self._xi] = state
            return w
        w = self._w.copy()
        turns = np.round((state[2] - w[self._xi[0, 2]]) / (2 * np.pi))
        w[self._xi[:, 2]] += 2 * np.pi * turns
        return w

    def _shift(self, w: np.ndarray) -> np.ndarray:
        """Move a plan (or its bound multipliers) one step ahead, repeating the last stage: in
        the stage-interleaved layout, dropping the first (state, action) pair and repeating
        the last one does both."""
        stride = STATE_DIM + ACTION_DIM
        return np.concatenate([w[stride:], w[-stride:]])


__all__ = ["HORIZON", "K", "NMPCController", "NMPCOptions", "Q", "R", "heading_reference"]
