"""The prosthetic leg's passive controllers: a knee mechanism with an extension stop, and the ankle.

Each coefficient has a stance and a swing value. The phase comes from the
prosthetic foot's vertical ground reaction force through :class:`StanceSwitch`,
whose hysteresis keeps a noisy contact force from flipping it back and forth.

The ankle is the paper's "kinematical driver": a torsional spring-damper about
a rest angle, ``tau = K (theta_rest - theta) - C theta_dot`` (dorsiflexion +).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numba
import numpy as np

from ..errors import ConfigError, reject_unknown_keys
from ..model import GaitModel
from .knee import (
    KNEE_KINDS,
    N_GEOMETRY,
    KneeGeometry,
    extension_stop_damping_derivative,
    extension_stop_torque,
    knee_mechanism_damping_derivative,
    knee_mechanism_torque,
)

# Layout of the kernel's parameter vector.
_P_KNEE_Q, _P_ANKLE_Q, _P_KIND, _P_KNEE_COEFF, _P_REST, _P_OMEGA = 0, 1, 2, 3, 4, 5
_P_STOP, _P_STOP_K, _P_STOP_C = 6, 7, 8
_P_ANKLE_K, _P_ANKLE_C, _P_ANKLE_REST = 9, 10, 11
_P_MAX_FORCE = 12
_P_GEOMETRY = 13
_N_P = _P_GEOMETRY + N_GEOMETRY

COEFFICIENT_UNITS = {"hydraulic": "N*s^2/m^2", "elastic": "N/m", "friction": "N*m"}


@dataclass(frozen=True)
class ProsthesisParameters:
    """Coefficients of the prosthetic knee and ankle.

    Attributes:
        knee: mechanism, one of ``hydraulic``, ``elastic``, ``friction``.
        knee_stance, knee_swing: its coefficient in stance and swing: damping C
            (N*s^2/m^2), spring stiffness K (N/m) or friction moment D (N*m).
        elastic_rest_knee_rad: knee angle at which the elastic aid's spring is free.
        friction_regularisation_rad_s: knee rate at which tanh friction reaches 76 % of D.
        damper_max_force_n: the hydraulic cylinder's relief force, N.
        stop_rad: extension stop angle (knee flexion below it is hyperextension).
        stop_stiffness_nm_per_rad, stop_damping_nm_s_per_rad: the stop's spring-damper.
        ankle_stiffness_stance_nm_per_rad, ankle_stiffness_swing_nm_per_rad: ankle spring.
        ankle_damping_stance_nm_s_per_rad, ankle_damping_swing_nm_s_per_rad: ankle damper.
        ankle_rest_rad: the ankle spring's rest angle (dorsiflexion +).
        stance_on_n, stance_off_n: prosthetic foot vertical GRF that starts / ends stance, N.
    """

    knee: str = "hydraulic"
    knee_stance: float = 2.0e5
    knee_swing: float = 2.0e4
    elastic_rest_knee_rad: float = 0.0
    friction_regularisation_rad_s: float = 0.1
    damper_max_force_n: float = 4000.0
    stop_rad: float = 0.0
    stop_stiffness_nm_per_rad: float = 3000.0
    stop_damping_nm_s_per_rad: float = 30.0
    ankle_stiffness_stance_nm_per_rad: float = 400.0
    ankle_stiffness_swing_nm_per_rad: float = 50.0
    ankle_damping_stance_nm_s_per_rad: float = 5.0
    ankle_damping_swing_nm_s_per_rad: float = 1.0
    ankle_rest_rad: float = 0.0
    stance_on_n: float = 50.0
    stance_off_n: float = 20.0

    def __post_init__(self) -> None:
        if self.knee not in KNEE_KINDS:
            raise ConfigError(f"knee = {self.knee!r}: expected one of {', '.join(KNEE_KINDS)}")
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "knee":
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ConfigError(f"prosthesis parameter {f.name} = {value!r} must be a finite number")
            if not f.name.endswith("_rad") and value < 0:
                raise ConfigError(f"prosthesis parameter {f.name} = {value!r} must be >= 0")
        if self.friction_regularisation_rad_s <= 0:
            raise ConfigError("friction_regularisation_rad_s must be > 0")
        if self.stance_off_n >= self.stance_on_n:
            raise ConfigError(
                f"stance_off_n = {self.stance_off_n} must be below stance_on_n = {self.stance_on_n} (hysteresis)"
            )

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict, source: str = "prosthesis parameters") -> ProsthesisParameters:
        reject_unknown_keys(data, {f.name for f in fields(cls)}, source, "prosthesis")
        return cls(**data)


@dataclass
class StanceSwitch:
    """Stance/swing phase from a contact force, with hysteresis.

    Attributes:
        on_threshold_n: force above which swing turns into stance, N.
        off_threshold_n: force below which stance turns into swing, N.
        stance: the current phase.
    """

    on_threshold_n: float
    off_threshold_n: float
    stance: bool = False

    def update(self, force_n: float) -> bool:
        """Feed the current force; return whether the leg is in stance."""
        if self.stance and force_n < self.off_threshold_n:
            self.stance = False
        elif not self.stance and force_n > self.on_threshold_n:
            self.stance = True
        return self.stance


@numba.njit(cache=True)
def prosthesis_torques(q, v, p, out):
    """Add the prosthetic knee (mechanism + stop) and ankle torques to ``out``."""
    iq = int(p[_P_KNEE_Q])
    theta = q[iq]
    theta_dot = v[iq]
    g = p[_P_GEOMETRY:_N_P]
    out[iq] += knee_mechanism_torque(
        int(p[_P_KIND]), theta, theta_dot, g, p[_P_KNEE_COEFF], p[_P_REST], p[_P_OMEGA], p[_P_MAX_FORCE]
    )
    out[iq] += extension_stop_torque(theta, theta_dot, p[_P_STOP], p[_P_STOP_K], p[_P_STOP_C])
    ia = int(p[_P_ANKLE_Q])
    out[ia] += p[_P_ANKLE_K] * (p[_P_ANKLE_REST] - q[ia]) - p[_P_ANKLE_C] * v[ia]


@numba.njit(cache=True)
def prosthesis_damping(q, v, p, damping):
    """Add the knee's and ankle's damping, -d tau / d v (N*m*s/rad), to the (nv, nv) matrix ``damping``."""
    iq = int(p[_P_KNEE_Q])
    theta = q[iq]
    theta_dot = v[iq]
    g = p[_P_GEOMETRY:_N_P]
    damping[iq, iq] -= knee_mechanism_damping_derivative(
        int(p[_P_KIND]), theta, theta_dot, g, p[_P_KNEE_COEFF], p[_P_OMEGA], p[_P_MAX_FORCE]
    )
    damping[iq, iq] -= extension_stop_damping_derivative(theta, theta_dot, p[_P_STOP], p[_P_STOP_K], p[_P_STOP_C])
    ia = int(p[_P_ANKLE_Q])
    damping[ia, ia] += p[_P_ANKLE_C]


class ProsthesisController:
    """Passive torques of the prosthetic knee and ankle; ``update`` switches stance/swing values."""

    def __init__(self, gait_model: GaitModel, side: str, parameters: ProsthesisParameters):
        self.side = side
        self.parameters = parameters
        self.geometry = KneeGeometry.from_model(gait_model, side)
        self._side_index = 0 if side == "right" else 1
        self.switch = StanceSwitch(parameters.stance_on_n, parameters.stance_off_n)
        self._p = np.zeros(_N_P)
        self._p[_P_KNEE_Q] = gait_model.q_index(f"{side}_knee")
        self._p[_P_ANKLE_Q] = gait_model.q_index(f"{side}_ankle")
        self._p[_P_KIND] = KNEE_KINDS.index(parameters.knee)
        self._p[_P_REST] = parameters.elastic_rest_knee_rad
        self._p[_P_OMEGA] = parameters.friction_regularisation_rad_s
        self._p[_P_MAX_FORCE] = parameters.damper_max_force_n
        self._p[_P_STOP] = parameters.stop_rad
        self._p[_P_STOP_K] = parameters.stop_stiffness_nm_per_rad
        self._p[_P_STOP_C] = parameters.stop_damping_nm_s_per_rad
        self._p[_P_ANKLE_REST] = parameters.ankle_rest_rad
        self._p[_P_GEOMETRY:] = self.geometry.as_array()
        self._set_phase(stance=False)

    def _set_phase(self, stance: bool) -> None:
        pp = self.parameters
        self._p[_P_KNEE_COEFF] = pp.knee_stance if stance else pp.knee_swing
        self._p[_P_ANKLE_K] = pp.ankle_stiffness_stance_nm_per_rad if stance else pp.ankle_stiffness_swing_nm_per_rad
        self._p[_P_ANKLE_C] = pp.ankle_damping_stance_nm_s_per_rad if stance else pp.ankle_damping_swing_nm_s_per_rad

    def update(self, grf: np.ndarray) -> None:
        """Switch to the phase given by the prosthetic foot's vertical GRF (N)."""
        self._set_phase(self.switch.update(float(grf[self._side_index, 1])))

    def add_torques(self, q: np.ndarray, v: np.ndarray, out: np.ndarray) -> None:
        prosthesis_torques(q, v, self._p, out)

    def add_damping(self, q: np.ndarray, v: np.ndarray, damping: np.ndarray) -> None:
        prosthesis_damping(q, v, self._p, damping)
