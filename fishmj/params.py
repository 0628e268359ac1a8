"""Table 1 mass and damping parameters of the 3-DOF fish model, validated."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np

from fishmj.errors import InputError
from fishmj.paper import paper

PARAM_NAMES = ("m11", "m22", "m33", "d11", "d22", "d33")


@dataclass(frozen=True)
class FishParams:
    """Surge/sway/yaw inertia (m11, m22 in kg; m33 in kg m^2) and linear damping (d11, d22 in
    kg/s; d33 in kg m^2/s) of eqs (5)-(7). Every value must be finite and strictly positive."""

    m11: float
    m22: float
    m33: float
    d11: float
    d22: float
    d33: float

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            try:
                value = float(value)
            except (TypeError, ValueError):
                raise InputError(f"fish parameter {f.name}={value!r}: expected a number") from None
            if not math.isfinite(value) or value <= 0.0:
                raise InputError(f"fish parameter {f.name}={value}: expected a finite value > 0")
            object.__setattr__(self, f.name, value)

    @classmethod
    def paper(cls) -> FishParams:
        """The values of Table 1."""
        model = paper()["model"]
        return cls(**{k: model[k] for k in PARAM_NAMES})

    @classmethod
    def from_array(cls, values: np.ndarray | list[float]) -> FishParams:
        values = np.asarray(values, dtype=float).reshape(-1)
        if values.shape != (6,):
            raise InputError(f"fish parameters: expected 6 values {PARAM_NAMES}, got {values.size}")
        return cls(*values.tolist())

    def as_array(self) -> np.ndarray:
        return np.array([getattr(self, k) for k in PARAM_NAMES])

    def as_dict(self) -> dict[str, float]:
        return asdict(self)

    def scaled(self, mass: float = 1.0, damping: float = 1.0) -> FishParams:
        """All inertias times ``mass`` and all damping terms times ``damping``."""
        return FishParams(
            self.m11 * mass,
            self.m22 * mass,
            self.m33 * mass,
            self.d11 * damping,
            self.d22 * damping,
            self.d33 * damping,
        )

    def rel_err(self, reference: FishParams) -> dict[str, float]:
        """Relative error of each parameter against ``reference``."""
        return {
            k: (getattr(self, k) - getattr(reference, k)) / getattr(reference, k)
            for k in PARAM_NAMES
        }


TABLE1 = FishParams.paper()
