"""Centre of pressure from the five contact points: hand cases, moment balance, and the contact kernel's exact wrench."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from amputee_gait.dynamics.contact import ContactParameters, FeetContact
from amputee_gait.dynamics.pinocchio_views import placements_view, spatial_vectors_view
from amputee_gait.interop.centre_of_pressure import centre_of_pressure, contact_point_states
from amputee_gait.interop.run_input import load_run


@pytest.fixture(scope="module")
def run(short_walk_dir):
    return load_run(short_walk_dir)


def test_recomputed_contact_forces_are_the_recorded_ones(run):
    _, normal = contact_point_states(run.model, run.result)
    np.testing.assert_allclose(normal.sum(axis=2), run.result.grf[:, :, 1], rtol=0, atol=1e-9)
    assert run.result.grf[:, :, 1].max() > 500.0


def test_centre_of_pressure_hand_case():
    # Heel (x 0) and toe (x 0.2) at y 0.1, sunk 1 cm, carrying 300 N and 100 N, friction 40 N each:
    # P_x = (0 * 300 + 0.2 * 100 - (-0.01) * 80) / 400 = 0.052 m; on one line there is no free moment.
    points = np.array([[0.0, 0.1, -0.01], [0.2, 0.1, -0.01]])
    cop, moment = centre_of_pressure(points, [300.0, 100.0], [40.0, 40.0])
    np.testing.assert_allclose(cop, [0.052, 0.1, 0.0], atol=1e-15)
    assert moment == 0.0
    # Side by side (y 0 and 0.2) with opposite friction: P_y midway and a free moment of 2 * 0.1 * 50.
    points = np.array([[0.0, 0.0, 0.0], [0.0, 0.2, 0.0]])
    cop, moment = centre_of_pressure(points, [200.0, 200.0], [50.0, -50.0])
    np.testing.assert_allclose(cop, [0.0, 0.1, 0.0], atol=1e-15)
    assert moment == pytest.approx(10.0, abs=1e-12)
    # A foot in the air: the CoP sits under the points and carries nothing.
    cop, moment = centre_of_pressure(points, [0.0, 0.0], [0.0, 0.0])
    np.testing.assert_allclose(cop, [0.0, 0.1, 0.0])


def test_the_ground_reaction_has_no_horizontal_moment_about_the_centre_of_pressure():
    rng = np.random.default_rng(1)
    points = rng.uniform(-0.1, 0.1, (5, 3))
    normal, friction = rng.uniform(10, 200, 5), rng.uniform(-30, 30, 5)
    cop, free_moment = centre_of_pressure(points, normal, friction)
    forces = np.column_stack([friction, np.zeros(5), normal])
    moment = np.cross(points - cop, forces).sum(axis=0)
    np.testing.assert_allclose(moment, [0.0, 0.0, free_moment], atol=1e-12)


def test_centre_of_pressure_from_shared_friction_is_within_a_millimetre_of_the_exact_wrench(run):
    # The export shares each foot's friction among its points by load; the contact kernel knows the
    # true split. Over random bristle deflections (points sticking and slipping unevenly) at peak
    # load, the sagittal moment of the exported (force at P + free moment) differs from the kernel's
    # exact wrench by less than Fz x 1 mm.
    gm = run.model
    k = int(np.argmax(run.result.grf[:, 0, 1]))
    q = run.result.q[k, [run.result.column(n) for n in gm.joint_names]]
    v = run.result.v[k, [run.result.column(n) for n in gm.joint_names]]
    data = gm.model.createData()
    pin.forwardKinematics(gm.model, data, q, v)
    joint = gm.foot_joint_ids["right"]
    placement = data.oMi[joint]
    local = gm.contact_points_local[0]
    world = placement.translation + local @ placement.rotation.T
    feet = FeetContact([gm.foot_joint_ids[side] for side in ("right", "left")], gm.contact_points_local,
                       ContactParameters())
    placements, motions = placements_view(data), spatial_vectors_view(data.v, "joint velocities")
    forces = np.zeros((gm.model.njoints, 6))
    rng = np.random.default_rng(5)
    worst_m = 0.0
    for _ in range(200):
        feet.anchors[0] = world[:, 0] - rng.uniform(-2e-3, 2e-3, len(local))
        feet.compute(placements, motions, forces, False)
        grf = feet.grf[0]
        exact_moment = placement.rotation @ forces[joint, 3:6]  # about the ankle, world axes
        normal = feet.point_state[0, :, 2]
        cop, free = centre_of_pressure(world, normal, grf[0] * normal / normal.sum())
        moment = np.cross(cop - placement.translation, [grf[0], 0.0, grf[1]]) + [0.0, 0.0, free]
        worst_m = max(worst_m, abs(moment[1] - exact_moment[1]) / grf[1])
    assert grf[1] > 500.0 and worst_m < 1e-3
