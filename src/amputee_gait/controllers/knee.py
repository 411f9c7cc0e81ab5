"""Passive prosthetic knee mechanisms (paper eq. 5-7), written from their geometry.

Every mechanism here depends on the knee angle theta (flexion +) and its rate
only: its attachment points sit on the thigh (socket) and on the pylon, which
the knee joint connects. Points on the thigh are expressed in the knee's parent
frame at the knee axis; rotating them by -theta about the knee axis expresses
them in the shank (pylon) frame, where the shank's points are fixed. All
geometry comes from the URDF frames (:class:`KneeGeometry`), so a different
prosthesis is a different URDF.

* **Hydraulic damper** (eq. 6): a linear damper between ``damper_upper`` (thigh)
  and ``damper_lower`` (pylon), of length L(theta). Orifice flow gives
  ``F = C |L_dot| L_dot`` along it; with ``L_dot = L'(theta) theta_dot`` its knee
  torque is ``tau = -F L'(theta) = -C |L'|^3 |theta_dot| theta_dot`` -- this is
  what eq. 6's product of the two bracketed terms expands to (both are the
  damper's velocity projected on its axis, written with absolute segment angles).
  It dissipates at every instant: ``tau theta_dot <= 0``. The force is capped at
  ``max_force`` like a cylinder's pressure-relief valve: without a cap the
  damper's slope ``2 C |L'|^3 |theta_dot|`` grows without bound with the knee
  rate and a stiff stance setting would make explicit RK4 unstable at the first
  fast knee motion.
* **Elastic extension aid** (eq. 7): a crank pin on the thigh (radius r1 from
  the knee axis) drives, through a coupler of length l, a slider on a guide line
  of the pylon (offset e from the knee axis); a linear spring K between the
  slider and a seat on the guide is at its free length at ``rest_knee_rad``.
  With ``s(theta)`` the slider's position along the guide (pin coordinates along
  and across the guide a, c: ``s = a - sqrt(l^2 - c^2)``), the spring length is
  ``h - s`` and the torque ``-K (len - len_rest) dlen/dtheta``. Eq. 7's bracket
  ``r1 sin(.) - (e - r1 sin(.)) r1 cos(.) / R`` is this ``ds/dtheta`` written with
  the paper's absolute segment angles (R the coupler's extent along the guide).
  The torque derives from a potential, so the spring alone conserves energy.
* **Constant friction** (eq. 5): ``tau = -D sgn(theta_dot)``, regularised as
  ``-D tanh(theta_dot / omega_reg)`` so explicit RK4 sees a finite slope
  ``D / omega_reg``; it never generates energy.
* **Extension stop**: below ``stop_rad`` a stiff one-sided spring-damper pushes
  the knee back into flexion (the torque is clipped at zero so the stop never
  pulls the knee into hyperextension as it leaves).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
import pinocchio as pin

from ..errors import ModelError
from ..model import GaitModel
from ..prosthesis_urdf import mechanism_frame_names

KNEE_KINDS = ("hydraulic", "elastic", "friction")

# Layout of the geometry vector (metres, in the frames named in the docstring).
_G_UPPER = 0  # damper upper (x, z), thigh frame at the knee
_G_LOWER = 2  # damper lower (x, z), shank frame
_G_PIN = 4  # crank pin (x, z), thigh frame at the knee
_G_SLIDER = 6  # slider at extension (x, z), shank frame
_G_SEAT = 8  # spring seat (x, z), shank frame
_G_COUPLER = 10  # coupler length
N_GEOMETRY = 11


@dataclass(frozen=True)
class KneeGeometry:
    """Knee mechanism attachment points, (x, z) in metres, read from a model's frames.

    Attributes:
        damper_upper: on the thigh, in the knee's parent frame at the knee axis.
        damper_lower: on the pylon, in the knee joint (shank) frame.
        crank_pin: on the thigh, as ``damper_upper``.
        slider_rest: the slider with the knee extended, on the pylon.
        spring_seat: the spring's seat on the guide line, on the pylon.
    """

    damper_upper: tuple[float, float]
    damper_lower: tuple[float, float]
    crank_pin: tuple[float, float]
    slider_rest: tuple[float, float]
    spring_seat: tuple[float, float]

    @classmethod
    def from_model(cls, gait_model: GaitModel, side: str) -> KneeGeometry:
        """Read the mechanism frames of the prosthetic ``side`` (see :mod:`~amputee_gait.prosthesis_urdf`)."""
        model = gait_model.model
        knee = gait_model.joint_id(f"{side}_knee")
        hip = gait_model.joint_id(f"{side}_hip")
        knee_in_thigh = model.jointPlacements[knee]
        points = {}
        for frame in mechanism_frame_names(side):
            fr = model.frames[gait_model.frame_id(frame)]
            if fr.parentJoint == knee:
                p = fr.placement.translation
            elif fr.parentJoint == hip:
                p = knee_in_thigh.actInv(fr.placement).translation
            else:
                raise ModelError(f"{gait_model.path}: frame {frame!r} must be on the {side} thigh or shank")
            points[frame[len(side) + 1 :]] = (float(p[0]), float(p[2]))
        return cls(
            damper_upper=points["knee_damper_upper"], damper_lower=points["knee_damper_lower"],
            crank_pin=points["knee_crank_pin"], slider_rest=points["knee_slider_rest"],
            spring_seat=points["knee_spring_seat"],
        )

    def as_array(self) -> np.ndarray:
        """The geometry vector of the kernels (layout ``_G_*``)."""
        coupler = math.dist(self.crank_pin, self.slider_rest)
        return np.array([*self.damper_upper, *self.damper_lower, *self.crank_pin, *self.slider_rest,
                         *self.spring_seat, coupler])


@numba.njit(cache=True)
def _thigh_point_in_shank(x, z, theta):
    """(x', z', dx'/dtheta, dz'/dtheta) of a thigh point seen from the shank at knee angle theta."""
    c = math.cos(theta)
    s = math.sin(theta)
    xs = x * c - z * s
    zs = x * s + z * c
    return xs, zs, -zs, xs


@numba.njit(cache=True)
def damper_length(theta, g):
    """Damper length L (m) and dL/dtheta (m/rad) at knee angle ``theta``."""
    xs, zs, dxs, dzs = _thigh_point_in_shank(g[_G_UPPER], g[_G_UPPER + 1], theta)
    ux = xs - g[_G_LOWER]
    uz = zs - g[_G_LOWER + 1]
    length = math.sqrt(ux * ux + uz * uz)
    return length, (ux * dxs + uz * dzs) / length


@numba.njit(cache=True)
def spring_length(theta, g):
    """Elastic aid's spring length (m) and its d/dtheta (m/rad) at knee angle ``theta``."""
    px, pz, dpx, dpz = _thigh_point_in_shank(g[_G_PIN], g[_G_PIN + 1], theta)
    gx, gz = g[_G_SLIDER], g[_G_SLIDER + 1]
    hx = g[_G_SEAT] - gx
    hz = g[_G_SEAT + 1] - gz
    h = math.sqrt(hx * hx + hz * hz)
    dx, dz = hx / h, hz / h  # guide direction, slider -> seat
    nx, nz = -dz, dx
    along = (px - gx) * dx + (pz - gz) * dz
    across = (px - gx) * nx + (pz - gz) * nz
    d_along = dpx * dx + dpz * dz
    d_across = dpx * nx + dpz * nz
    l = g[_G_COUPLER]
    root = math.sqrt(max(l * l - across * across, 1e-12))
    slider = along - root
    d_slider = d_along + across * d_across / root
    return h - slider, -d_slider


@numba.njit(cache=True)
def knee_mechanism_torque(kind, theta, theta_dot, g, coefficient, rest_rad, omega_reg, max_force):
    """Knee torque (N*m, flexion +) of one mechanism.

    Args:
        kind: 0 hydraulic (coefficient C, N*s^2/m^2), 1 elastic (K, N/m), 2 friction (D, N*m).
        rest_rad: the elastic spring's free-length knee angle.
        omega_reg: friction regularisation rate, rad/s.
        max_force: the hydraulic damper's relief force, N.
    """
    if kind == 0:
        _, dl = damper_length(theta, g)
        l_dot = dl * theta_dot
        force = min(coefficient * l_dot * l_dot, max_force)
        return -math.copysign(force, l_dot) * dl
    if kind == 1:
        length, dl = spring_length(theta, g)
        rest, _ = spring_length(rest_rad, g)
        return -coefficient * (length - rest) * dl
    return -coefficient * math.tanh(theta_dot / omega_reg)


@numba.njit(cache=True)
def hydraulic_damping_derivative(theta, theta_dot, g, coefficient, max_force):
    """d tau / d theta_dot of the hydraulic damper, N*m*s/rad (<= 0).

    Below the relief force ``tau = -C |L'|^3 |theta_dot| theta_dot``, so the slope is
    ``-2 C |L'|^3 |theta_dot|``; at the relief force the torque no longer depends on the rate.
    """
    _, dl = damper_length(theta, g)
    l_dot = dl * theta_dot
    if coefficient * l_dot * l_dot >= max_force:
        return 0.0
    return -2.0 * coefficient * abs(dl) ** 3 * abs(theta_dot)


@numba.njit(cache=True)
def friction_damping_derivative(theta_dot, coefficient, omega_reg):
    """d tau / d theta_dot of the regularised friction knee, N*m*s/rad: ``-(D / omega_reg) sech^2``."""
    c = math.cosh(theta_dot / omega_reg)
    return -coefficient / (omega_reg * c * c)


@numba.njit(cache=True)
def knee_mechanism_damping_derivative(kind, theta, theta_dot, g, coefficient, omega_reg, max_force):
    """d tau / d theta_dot (N*m*s/rad) of :func:`knee_mechanism_torque`; the elastic aid has none."""
    if kind == 0:
        return hydraulic_damping_derivative(theta, theta_dot, g, coefficient, max_force)
    if kind == 1:
        return 0.0
    return friction_damping_derivative(theta_dot, coefficient, omega_reg)


@numba.njit(cache=True)
def extension_stop_damping_derivative(theta, theta_dot, stop_rad, stiffness, damping):
    """d tau / d theta_dot of :func:`extension_stop_torque`: ``-damping`` while the stop pushes, else 0."""
    if theta >= stop_rad or stiffness * (stop_rad - theta) - damping * theta_dot <= 0.0:
        return 0.0
    return -damping


@numba.njit(cache=True)
def extension_stop_torque(theta, theta_dot, stop_rad, stiffness, damping):
    """One-sided spring-damper below ``stop_rad``: pushes into flexion, never pulls."""
    if theta >= stop_rad:
        return 0.0
    tau = stiffness * (stop_rad - theta) - damping * theta_dot
    return max(0.0, tau)


def damper_length_from_frames(gait_model: GaitModel, side: str, q: np.ndarray, v: np.ndarray):
    """Damper length and rate from Pinocchio's frame kinematics (independent of the kernels).

    Returns:
        (L in m, L_dot in m/s), with L_dot = u . (v_upper - v_lower) from the frames' world velocities.
    """
    model = gait_model.model
    data = model.createData()
    pin.forwardKinematics(model, data, q, v)
    pin.updateFramePlacements(model, data)
    upper = gait_model.frame_id(f"{side}_knee_damper_upper")
    lower = gait_model.frame_id(f"{side}_knee_damper_lower")
    u = data.oMf[upper].translation - data.oMf[lower].translation
    length = float(np.linalg.norm(u))
    vel = (pin.getFrameVelocity(model, data, upper, pin.LOCAL_WORLD_ALIGNED).linear
           - pin.getFrameVelocity(model, data, lower, pin.LOCAL_WORLD_ALIGNED).linear)
    return length, float(u @ vel / length)
