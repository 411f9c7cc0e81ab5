"""Whole-vector numpy views of Pinocchio's per-joint data, for compiled kernels.

Pinocchio keeps ``data.oMi`` (placements), ``data.v`` (velocities) and an
external-force vector as contiguous ``std::vector``s of fixed-size Eigen
objects. One numpy array over each whole vector lets a numba kernel read the
kinematics of every joint and write every external force through three
arguments instead of a dozen per-element views -- a numba call costs ~80 ns per
argument, as much as the contact maths itself.

The layout is checked against Pinocchio's own per-element views when a view is
made; :class:`PinocchioLayoutError` is raised if a Pinocchio build ever lays the
objects out differently, rather than reading the wrong memory.
"""

from __future__ import annotations

import ctypes

import numpy as np
import pinocchio as pin


class PinocchioLayoutError(RuntimeError):
    """This Pinocchio build does not store its per-joint data as the views expect."""


def _address(array: np.ndarray) -> int:
    return array.__array_interface__["data"][0]


def _whole_vector_view(first: np.ndarray, count: int, row_doubles: int) -> np.ndarray:
    buffer = (ctypes.c_double * (count * row_doubles)).from_address(_address(first))
    return np.ctypeslib.as_array(buffer).reshape(count, row_doubles)


def _check(condition: bool, what: str) -> None:
    if not condition:
        raise PinocchioLayoutError(f"Pinocchio {pin.__version__} stores {what} in an unexpected layout")


def placements_view(data) -> np.ndarray:
    """(njoints, 12) view of ``data.oMi``: columns 0-8 the rotation (column-major), 9-11 the translation."""
    n = len(data.oMi)
    view = _whole_vector_view(data.oMi[0].rotation, n, 12)
    base = _address(view)
    for j in range(n):
        _check(_address(data.oMi[j].rotation) == base + 96 * j, "oMi rotations")
        _check(_address(data.oMi[j].translation) == base + 96 * j + 72, "oMi translations")
    return view


def spatial_vectors_view(vectors, what: str) -> np.ndarray:
    """(n, 6) view of a vector of motions (``data.v``) or forces (``pin.StdVec_Force``).

    Columns 0-2 are the linear part (velocity, force), 3-5 the angular part
    (angular velocity, moment), in each joint's local frame.
    """
    n = len(vectors)
    view = _whole_vector_view(vectors[0].linear, n, 6)
    base = _address(view)
    for j in range(n):
        _check(_address(vectors[j].linear) == base + 48 * j, f"{what} (linear)")
        _check(_address(vectors[j].angular) == base + 48 * j + 24, f"{what} (angular)")
    return view
