"""Constant-friction knee (paper eq. 5, Fig. 4d): ``tau = -D sgn(theta_dot)``, regularised.

The sign is replaced by ``tanh(theta_dot / omega_reg)`` so that explicit RK4 sees
a finite slope ``D / omega_reg``; the torque never generates energy.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ...vector_layout import vector_layout
from .leg_kernel import LEG, add_ankle_damping, add_stop_and_ankle, stop_damping
from .mechanism import KneeMechanism, KneeSchedule

COEFFICIENTS = vector_layout("FrictionCoefficients", moment=1, regularisation_rad_s=1)


@numba.njit(cache=True)
def torque(theta, theta_dot, g, k):
    """Knee torque (N*m, flexion +) of the friction moment k.moment (N*m)."""
    return -k[COEFFICIENTS.moment] * math.tanh(theta_dot / k[COEFFICIENTS.regularisation_rad_s])


@numba.njit(cache=True)
def damping(theta, theta_dot, g, k):
    """d tau / d theta_dot = -(D / omega) (1 - tanh^2), N*m*s/rad."""
    omega = k[COEFFICIENTS.regularisation_rad_s]
    t = math.tanh(theta_dot / omega)
    return -k[COEFFICIENTS.moment] / omega * (1.0 - t * t)


@numba.njit(cache=True)
def add_torques(q, v, p, out):
    """This knee's torque, then the extension stop and the ankle (layout :data:`.leg_kernel.LEG`)."""
    iq = int(p[LEG.knee_q])
    out[iq] += torque(q[iq], v[iq], p[LEG.geometry : LEG.coefficients], p[LEG.coefficients :])
    add_stop_and_ankle(q, v, p, out)


@numba.njit(cache=True)
def add_damping(q, v, p, out):
    """Add -d tau / d v of this knee (with its stop) and the ankle to the damping matrix ``out`` (nv, nv)."""
    iq = int(p[LEG.knee_q])
    out[iq, iq] -= damping(q[iq], v[iq], p[LEG.geometry : LEG.coefficients], p[LEG.coefficients :]) + stop_damping(q, v, p)
    add_ankle_damping(p, out)


def schedule(parameters, g: np.ndarray) -> KneeSchedule:
    """Swing and stance friction moments, one regularisation rate."""
    omega = parameters.friction_regularisation_rad_s
    return KneeSchedule(np.array([(parameters.knee_swing, omega), (parameters.knee_stance, omega)]))


MECHANISM = KneeMechanism(
    name="friction",
    title="constant friction (eq. 5)",
    order=2,
    coefficient_unit="N*m",
    frames=(),
    settings=(),
    torque=torque,
    add_torques=add_torques,
    damping=damping,
    add_damping=add_damping,
    schedule=schedule,
    paper_figure="Fig. 4d",
    paper_knee_mean_abs_diff_deg=13.2,
)
