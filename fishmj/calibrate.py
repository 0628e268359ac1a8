"""Calibration of the realistic MuJoCo plant: fit its fluid to Table 1 through system id.

The unknowns are the fish's rigid mass and yaw inertia and MuJoCo's ellipsoid fluid model
(semi-axes of the fluid ellipsoid, density, viscosity, the five fluidcoef). For each candidate
the plant is built, excited and identified with :func:`fishmj.sysid.identify` (same seed as
``fishmj sysid``), and the residuals are the log-ratios identified / Table 1. A small pull
(``REG``) towards the physical starting point keeps the 12-unknown, 6-residual problem well
posed. The result is stored in models/calibration.json, which ``build_model("mujoco")`` reads.
"""

from __future__ import annotations

import platform
import sys
from pathlib import Path

import mujoco
import numpy as np
from scipy.optimize import least_squares
from tqdm import tqdm

from fishmj.files import atomic_write_text
from fishmj.jsonio import dumps
from fishmj.mjcf import CALIBRATION_JSON, FluidCalibration, build_model
from fishmj.params import PARAM_NAMES, TABLE1, FishParams
from fishmj.plants.mujoco import MujocoPlant
from fishmj.sysid import identify

UNKNOWNS = (
    "mass",
    "izz",
    "a",
    "b",
    "c",
    "density",
    "viscosity",
    "blunt",
    "slender",
    "angular",
    "kutta",
    "magnus",
)
# Starting point: 9.9 kg, m33, a slender ellipsoid whose lateral virtual mass is ~m22 - m11,
# water, the viscosity that gives d11, small quadratic-drag and lift coefficients.
INITIAL = FluidCalibration(9.9, 1.8, (0.30, 0.055, 0.065), 1000.0, 5.5, (0.1, 0.05, 0.5, 0.1, 0.3))
LOWER = np.array([3.0, 0.3, 0.05, 0.02, 0.02, 998.0, 0.1, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4])
UPPER = np.array([20.0, 6.0, 0.5, 0.3, 0.3, 1025.0, 50.0, 5.0, 5.0, 5.0, 5.0, 5.0])
REG = 0.02


def to_vector(cal: FluidCalibration) -> np.ndarray:
    return np.array(
        [cal.mass, cal.izz, *cal.fluid_size, cal.density, cal.viscosity, *cal.fluidcoef]
    )


def from_vector(x: np.ndarray) -> FluidCalibration:
    x = [float(v) for v in x]
    return FluidCalibration(x[0], x[1], tuple(x[2:5]), x[5], x[6], tuple(x[7:12]))


def identified(cal: FluidCalibration, seed: int = 0) -> FishParams:
    """The 3-DOF parameters ``fishmj sysid`` finds on the plant built from ``cal``."""
    return identify(MujocoPlant(model=build_model(1, "mujoco", calibration=cal)), seed)


def calibrate(
    initial: FluidCalibration = INITIAL, seed: int = 0, max_evals: int = 200
) -> tuple[FluidCalibration, FishParams]:
    """Least-squares fit of the plant's fluid so that its identified parameters match Table 1."""
    x0 = np.log(np.clip(to_vector(initial), LOWER, UPPER))
    bar = tqdm(desc="calibrate (plant identifications)", unit="id", file=sys.stderr)

    def residual(logx: np.ndarray) -> np.ndarray:
        theta = identified(from_vector(np.exp(logx)), seed).as_array()
        bar.update(1)
        return np.concatenate([np.log(theta / TABLE1.as_array()), REG * (logx - x0)])

    with bar:
        sol = least_squares(
            residual,
            x0,
            bounds=(np.log(LOWER), np.log(UPPER)),
            diff_step=1e-3,
            max_nfev=max_evals,
            x_scale=1.0,
        )
    cal = from_vector(np.exp(sol.x))
    return cal, identified(cal, seed)


def save(
    cal: FluidCalibration, ident: FishParams, seed: int, path: Path = CALIBRATION_JSON
) -> dict:
    """Write the calibration (and what it achieves) to ``path``; return what was written."""
    record = {
        **cal.as_dict(),
        "identified": ident.as_dict(),
        "rel_err": ident.rel_err(TABLE1),
        "seed": seed,
        "mujoco": mujoco.__version__,
        "python": platform.python_version(),
        "note": "written by `fishmj calibrate`; read by fishmj.mjcf.build_model(variant='mujoco')",
    }
    atomic_write_text(path, dumps(record, indent=2) + "\n")
    return record


__all__ = ["INITIAL", "PARAM_NAMES", "UNKNOWNS", "calibrate", "identified", "save"]
