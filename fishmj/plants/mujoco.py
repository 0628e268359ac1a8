"""MuJoCo plants: the calibrated fish (``mujoco``) and the exact twin (``mujoco-exact``).

One control period is ``substeps`` MuJoCo steps with the actions held (ZOH), run by a single
``mj_step(..., nstep)`` call unless the tail flaps (then the tail servo target is set before
each step) or fish are close enough to touch another fish or a solid wall (then each step's
constraint forces are given the fish's added mass, :mod:`fishmj.plants.contact`; the twin
steps with implicitfast instead of RK4 during such periods: RK4 mixes its stages' contact
forces). Actuator delay, sensor noise, the tail's phases and the wake (:mod:`fishmj.wake`,
forces set once per control period) live here, the model-level knobs in
:class:`fishmj.mjcf.Knobs`.
"""

from __future__ import annotations

import json
import math
from collections import deque
from pathlib import Path

import mujoco
import numpy as np

from fishmj.dynamics import CONTROL_PERIOD, STATE_DIM
from fishmj.errors import InputError, PlantUnstable
from fishmj.mjcf import Knobs, build_model
from fishmj.mjstate import FishIndex, get_states, set_states
from fishmj.params import TABLE1
from fishmj.plants.base import Plant
from fishmj.plants.contact import PushInertia
from fishmj.plants.tail import TailServo, check_phases
from fishmj.validation import check_integer, check_seed
from fishmj.wake import WakeModel

# MuJoCo's warnings that it reset an unphysical simulation (accelerations, positions, speeds)
_UNSTABLE = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
)


def noise_vector(noise_std) -> np.ndarray:
    """``noise_std`` (one value, or one per state component) as 6 finite stds >= 0."""
    try:
        noise = np.asarray(noise_std, dtype=float)
    except (TypeError, ValueError):
        noise = np.full(0, np.nan)
    if noise.size in (1, STATE_DIM) and not isinstance(noise_std, bool | str):
        noise = np.broadcast_to(noise.reshape(-1), (STATE_DIM,)).copy()
    if noise.shape != (STATE_DIM,) or not np.all(np.isfinite(noise)) or (noise < 0).any():
        raise InputError(f"noise_std={noise_std!r}: expected one or 6 finite values >= 0")
    return noise


class MujocoPlant(Plant):
    """N fish in the MuJoCo pool.

    exact: the twin of eqs (2)-(7) instead of the calibrated plant. dt: control period (s), a
    multiple of the model's timestep (which is set to dt / substeps). seed: sensor-noise RNG.
    delay_steps: control periods an action waits before it acts (the plant starts with zero
    actions queued). noise_std: std of Gaussian noise added by ``observe()``, a scalar or one
    per state component (x, y, phi, u, v, r). model: a prebuilt model (e.g. from a user MJCF
    file, see :meth:`from_xml`; its contact forces meet the rigid inertia) instead of building
    one. tail_phase: one tail-beat phase (rad) per fish, with the ``tail_hz`` knob (default all
    0). wake: the neighbours' wake (``"on"``, ``"off"`` (default) or a
    :class:`fishmj.wake.WakeModel`). Other keywords are model knobs
    (:class:`fishmj.mjcf.Knobs`: mass_scale, damping_scale, drag_scale, current, tau_s,
    thrust_gain, moment_gain, yaw_damping_asym, tail_hz, tail_amp, walls, fish_contacts).
    n_markers: mocap target markers in the built model (a task's Physics shows its targets
    with them; they touch nothing).
    """

    def __init__(
        self,
        n_fish: int = 1,
        exact: bool = False,
        dt: float = CONTROL_PERIOD,
        seed: int | None = None,
        delay_steps: int = 0,
        noise_std: float | tuple[float, ...] = 0.0,
        model: mujoco.MjModel | None = None,
        tail_phase=None,
        wake=None,
        n_markers: int = 0,
        **knobs,
    ):
        super().__init__(n_fish, dt)
        self.name = "mujoco-exact" if exact else "mujoco"
        given = {"seed": seed, "delay_steps": delay_steps, "model": model, "n_markers": n_markers}
        self.check_kwargs(given | {"wake": wake} | knobs)
        self.delay_steps = int(delay_steps)
        noise = self.noise_std = noise_vector(noise_std)
        self._noisy = bool(noise.any())
        self._rng = np.random.default_rng(seed)
        self._noise = np.zeros((self.n_fish, STATE_DIM))
        built = model is None
        if built:
            variant = "exact" if exact else "mujoco"
            model = build_model(self.n_fish, variant, n_markers=n_markers, **knobs)
        self.model = model
        self.data = mujoco.MjData(model)
        self.index = FishIndex.of(model)
        if self.index.n_fish != self.n_fish:
            raise InputError(f"n_fish={n_fish}: the model holds {self.index.n_fish} fish")
        params = TABLE1.scaled(
            knobs.get("mass_scale", Knobs.mass_scale),
            knobs.get("damping_scale", Knobs.damping_scale),
        )
        self._pushes = (
            None
            if not built
            else PushInertia(
                model,
                self.index,
                params,
                walls=knobs.get("walls", Knobs.walls),
                fish=knobs.get("fish_contacts", Knobs.fish_contacts),
            )
        )
        self.substeps = max(1, round(self.dt / model.opt.timestep))
        model.opt.timestep = self.dt / self.substeps
        self._moving = np.unique(model.jnt_bodyid)  # bodies with a degree of freedom
        hz = knobs.get("tail_hz", Knobs.tail_hz)
        if tail_phase is not None and hz <= 0:
            check_phases(tail_phase, self.n_fish)
            raise InputError(f"tail_phase={tail_phase!r}: the tail is welded; set tail_hz > 0")
        self._tail = (
            TailServo(model, self.index, hz, knobs.get("tail_amp", Knobs.tail_amp), tail_phase)
            if hz > 0
            else None
        )
        wake = WakeModel.from_knob(wake)
        self._wake = wake if self.n_fish > 1 else None  # a lone fish has no neighbours
        self._wake_params = params
        self._queue: deque[np.ndarray] = deque()
        self._knobs = dict(knobs)
        self.reset()

    @classmethod
    def check_kwargs(cls, kwargs: dict) -> None:
        """The base's checks and those of seed, delay_steps, noise_std, model, n_markers, wake
        and the model knobs (:class:`fishmj.mjcf.Knobs`), without building a model;
        ``tail_phase``, one per fish, is checked when the plant is built."""
        super().check_kwargs(kwargs)
        if kwargs.get("seed") is not None:
            check_seed("seed", kwargs["seed"])
        check_integer("delay_steps", kwargs.get("delay_steps", 0), 0)
        noise_vector(kwargs.get("noise_std", 0.0))
        check_integer("n_markers", kwargs.get("n_markers", 0), 0)
        model = kwargs.get("model")
        if model is not None and not isinstance(model, mujoco.MjModel):
            raise InputError(f"model={model!r}: expected a mujoco.MjModel or None")
        knobs = {k: v for k, v in kwargs.items() if k in Knobs.__dataclass_fields__}
        if model is not None and knobs:
            raise InputError(f"{next(iter(knobs))}: model knobs need a built model, not model=")
        WakeModel.from_knob(kwargs.get("wake"))
        Knobs(**knobs)

    @classmethod
    def from_xml(cls, path: str, dt: float = CONTROL_PERIOD, **kw) -> MujocoPlant:
        """A plant around a user MJCF file whose fish follow fishmj.mjcf's naming."""
        file = Path(path)
        if not file.is_file():
            raise InputError(f"{path}: no such file")
        try:
            model = mujoco.MjModel.from_xml_path(str(file))
        except ValueError as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else "invalid"
            raise InputError(f"{path}: not a valid MJCF model ({first})") from None
        try:
            n = FishIndex.of(model).n_fish
        except InputError as exc:
            raise InputError(f"{path}: {str(exc).removeprefix('model: ')}") from None
        return cls(n_fish=n, dt=dt, model=model, **kw)

    @property
    def state(self) -> np.ndarray:
        return get_states(self.model, self.data, self.index)

    def observe(self) -> np.ndarray:
        """The state plus this control period's sensor noise (drawn once per reset and step,
        so every reader of one period sees the same reading)."""
        return self.state + self._noise if self._noisy else self.state

    def _draw_noise(self) -> None:
        if self._noisy:
            self._noise = self._rng.normal(size=(self.n_fish, STATE_DIM)) * self.noise_std

    def memory(self) -> dict[str, np.ndarray]:
        """Adds MuJoCo's own positions, velocities and solver warm start (the 6-number state
        rounds through the body frame), the actuators' lag states, this period's sensor
        noise, the noise RNG's state (JSON bytes) and the actions still queued by
        ``delay_steps``."""
        rng = json.dumps(self._rng.bit_generator.state).encode()
        return super().memory() | {
            "qpos": self.data.qpos.copy(),
            "qvel": self.data.qvel.copy(),
            "qacc_warmstart": self.data.qacc_warmstart.copy(),
            "act": self.data.act.copy(),
            "noise": self._noise.copy(),
            "rng": np.frombuffer(rng, dtype=np.uint8).copy(),
            "queue": np.array(self._queue).reshape(self.delay_steps, self.n_fish, 2),
        }

    def restore(self, memory: dict[str, np.ndarray]) -> None:
        super().restore(memory)
        for key in ("qpos", "qvel", "qacc_warmstart"):  # absent in checkpoints before them
            if key in memory:
                getattr(self.data, key)[:] = memory[key]
        self.data.act[:] = memory["act"]
        self.data.time = self.time
        self._noise = np.array(memory["noise"], dtype=float)
        self._rng.bit_generator.state = json.loads(bytes(memory["rng"]).decode())
        self._queue = deque(np.array(memory["queue"], dtype=float))

    @property
    def tail_work(self) -> np.ndarray:
        """Work (J) of each fish's tail servo since the last reset (zeros without the tail)."""
        return np.zeros(self.n_fish) if self._tail is None else self._tail.work.copy()

    def warnings(self) -> int:
        """Total MuJoCo warnings raised since the last reset."""
        return int(sum(w.number for w in self.data.warning))

    def _reset(self, states: np.ndarray) -> None:
        mujoco.mj_resetData(self.model, self.data)
        set_states(self.model, self.data, states, self.index)
        self._queue = deque(np.zeros((self.delay_steps, self.n_fish, 2)))
        if self._tail is not None:
            self._tail.work[:] = 0.0
        self._draw_noise()

    def check_edits(self) -> None:
        """InputError naming the field when an edit of ``model`` breaks fishmj's control
        period: ``opt.timestep`` other than ``dt / substeps`` (the period is ``substeps`` MuJoCo
        steps; 0 included), or a moving body's mass that is not > 0."""
        step = float(self.model.opt.timestep)
        if not math.isclose(step * self.substeps, self.dt, rel_tol=1e-9):
            raise InputError(
                f"model.opt.timestep={step!r}: fishmj's {self.dt} s control period is "
                f"{self.substeps} MuJoCo steps of {self.dt / self.substeps:g} s (build the plant "
                "with another dt, or a model with another timestep, to change them)"
            )
        mass = self.model.body_mass[self._moving]
        if not np.all((mass > 0) & np.isfinite(mass)):
            body = int(self._moving[np.argmin(np.where(np.isfinite(mass), mass, -np.inf))])
            name = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, body)
            raise InputError(
                f"model.body_mass[{body}]={float(self.model.body_mass[body])!r} (body {name!r}): "
                "expected a mass > 0 kg"
            )

    def _step(self, actions: np.ndarray) -> None:
        self.check_edits()
        self._queue.append(actions)
        self.data.ctrl[self.index.ctrl] = self._queue.popleft()
        tail = self._tail
        if self._wake is not None:
            self.data.qfrc_applied[self.index.qvel[:, :2]] = self._wake.forces(
                self.state,
                0.0 if tail is None else tail.hz,
                None if tail is None else tail.phase,
                self._wake_params,
            )
        touching = self._pushes is not None and self._pushes.near(self.data)
        if tail is None and not touching:
            mujoco.mj_step(self.model, self.data, self.substeps)
        else:
            self._substeps(touching)
        self._check_stable()
        self._draw_noise()

    def _check_stable(self) -> None:
        """PlantUnstable when MuJoCo found the state unphysical in this period (it then resets
        the simulation to rest and only warns), naming the model arguments in force."""
        bad = [w for w in _UNSTABLE if self.data.warning[w].number]
        if bad:
            knobs = ", ".join(f"{k}={v!r}" for k, v in self._knobs.items())
            what = f"its model arguments ({knobs})" if knobs else "its model"
            raise PlantUnstable(
                f"the {self.name} plant became unstable by t = {self.time + self.dt:.1f} s "
                f"(MuJoCo: {', '.join(mujoco.mjtWarning(w).name for w in bad)}); {what} or "
                "its start make the fish unphysical"
            )

    def _substeps(self, touching: bool) -> None:
        """One control period step by step: the tail's targets, the pushes' inertia."""
        tail = self._tail
        opt = self.model.opt
        integrator = opt.integrator
        if touching:
            opt.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        for _ in range(self.substeps):
            if tail is not None:
                tail.set_targets(self.data)
            mujoco.mj_step(self.model, self.data)
            if tail is not None:
                tail.account(self.model, self.data)
            if touching:
                self._pushes.correct(self.model, self.data)
        opt.integrator = integrator
