"""OpenSim export, checked by OpenSim itself: the model's mass matrix, the motion and the ground reactions."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from amputee_gait.interop.centre_of_pressure import contact_point_states, foot_loads
from amputee_gait.interop.opensim_export import export_opensim, grf_labels
from amputee_gait.interop.osim_model import OURS_TO_OPENSIM, osim_model_xml
from amputee_gait.interop.run_input import load_run
from amputee_gait.interop.storage_files import read_storage
from amputee_gait.model.gait_model import load_model

osim = pytest.importorskip("opensim", reason='OpenSim round trips need pip install ".[opensim]"')


def _vec(v) -> np.ndarray:
    return np.array([v.get(i) for i in range(3)])


@pytest.fixture(scope="module")
def exported(short_walk_dir, tmp_path_factory):
    run = load_run(short_walk_dir)
    out = tmp_path_factory.mktemp("opensim")
    return run, dict(zip(("model", "motion", "grf", "loads"), export_opensim(run, out)))


def _opensim_model(tmp_path, urdf):
    path = tmp_path / "model.osim"
    path.write_text(osim_model_xml(urdf))
    model = osim.Model(str(path))
    return model, model.initSystem()


def _mobility_of(model, state) -> dict[str, int]:
    """Position of each coordinate's speed in OpenSim's u (the multibody order, not the coordinate set's)."""
    coords = model.getCoordinateSet()
    names = [coords.get(i).getName() for i in range(coords.getSize())]
    order = {}
    for name in names:
        for other in names:
            coords.get(other).setSpeedValue(state, 1.0 if other == name else 0.0)
        u = np.array([state.getU().get(i) for i in range(state.getNU())])
        assert np.count_nonzero(u) == 1
        order[name] = int(np.argmax(u))
    return order


@pytest.mark.parametrize("urdf", ["normal", "transfemoral"])
def test_opensim_mass_matrix_equals_pinocchio(tmp_path, urdf):
    gait_model = load_model(urdf)
    model, state = _opensim_model(tmp_path, gait_model.path)
    order = _mobility_of(model, state)
    assert sorted(order) == sorted(gait_model.joint_names)
    perm = [order[name] for name in gait_model.joint_names]
    coords = model.getCoordinateSet()
    rng = np.random.default_rng(7)
    previous = None
    for _ in range(3):
        q = rng.uniform(-1.2, 1.2, gait_model.model.nq)
        for name in gait_model.joint_names:
            coords.get(name).setValue(state, float(q[gait_model.q_index(name)]), False)
        model.realizePosition(state)
        matrix = osim.Matrix()
        model.getMatterSubsystem().calcM(state, matrix)
        m_osim = np.array([[matrix.get(i, j) for j in range(matrix.ncol())] for i in range(matrix.nrow())])
        m_pin = pin.crba(gait_model.model, gait_model.model.createData(), q)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        np.testing.assert_allclose(m_osim[np.ix_(perm, perm)], m_pin, rtol=0, atol=1e-8)
        # The poses differ enough that a matrix ignoring q would fail.
        assert previous is None or np.abs(m_pin - previous).max() > 0.1
        previous = m_pin


def test_opensim_markers_are_the_contact_frames_in_y_up_axes(tmp_path, gm):
    model, state = _opensim_model(tmp_path, gm.path)
    q = np.random.default_rng(3).uniform(-0.8, 0.8, gm.model.nq)
    for name in gm.joint_names:
        model.getCoordinateSet().get(name).setValue(state, float(q[gm.q_index(name)]), False)
    model.realizePosition(state)
    data = gm.model.createData()
    pin.framesForwardKinematics(gm.model, data, q)
    for frame in ("right_foot_contact_0", "right_foot_contact_4", "left_foot_contact_4"):
        ours = data.oMf[gm.frame_id(frame)].translation
        got = _vec(model.getMarkerSet().get(frame).getLocationInGround(state))
        np.testing.assert_allclose(got, [ours[0], ours[2], -ours[1]], atol=1e-12)  # x, z up -> y, left y -> -z


def test_axis_mapping_is_a_rotation_and_keeps_clinical_signs(tmp_path, gm):
    assert np.allclose(OURS_TO_OPENSIM @ OURS_TO_OPENSIM.T, np.eye(3)) and np.linalg.det(OURS_TO_OPENSIM) == 1.0
    np.testing.assert_array_equal(OURS_TO_OPENSIM @ [0, 0, 1], [0, 1, 0])  # our z up is OpenSim's y up
    model, state = _opensim_model(tmp_path, gm.path)
    coords = model.getCoordinateSet()
    shank, foot = model.getBodySet().get("right_shank"), model.getBodySet().get("right_foot")
    model.realizePosition(state)
    knee0, toe0 = _vec(shank.getPositionInGround(state)), _vec(model.getMarkerSet().get("right_foot_contact_4")
                                                              .getLocationInGround(state))
    coords.get("right_hip").setValue(state, 0.3)  # hip flexion moves the knee forward
    assert _vec(shank.getPositionInGround(state))[0] > knee0[0] + 0.1
    coords.get("right_hip").setValue(state, 0.0)
    coords.get("right_knee").setValue(state, 0.5)  # knee flexion moves the ankle backward
    assert _vec(foot.getPositionInGround(state))[0] < knee0[0] - 0.1
    coords.get("right_knee").setValue(state, 0.0)
    coords.get("right_ankle").setValue(state, 0.3)  # dorsiflexion lifts the toe
    assert _vec(model.getMarkerSet().get("right_foot_contact_4").getLocationInGround(state))[1] > toe0[1] + 0.03


def test_motion_file_opens_in_opensim_with_the_run_in_degrees(exported):
    run, files = exported
    table = osim.TimeSeriesTable(str(files["motion"]))
    assert table.getTableMetaDataAsString("inDegrees") == "yes"
    labels = list(table.getColumnLabels())
    assert sorted(labels) == sorted(run.model.joint_names)
    times = np.array(table.getIndependentColumn())
    np.testing.assert_allclose(times, run.result.t, rtol=0, atol=1e-12)
    for name in ("right_knee", "left_hip", "root_pitch"):
        column = table.getDependentColumn(name).to_numpy()
        np.testing.assert_allclose(column, np.degrees(run.result.q[:, run.result.column(name)]), atol=1e-9)
    root_z = table.getDependentColumn("root_z").to_numpy()
    np.testing.assert_allclose(root_z, run.result.q[:, run.result.column("root_z")], atol=1e-12)  # metres
    # The model it belongs to names the same coordinates.
    model = osim.Model(str(files["model"]))
    model.initSystem()
    coords = model.getCoordinateSet()
    assert sorted(coords.get(i).getName() for i in range(coords.getSize())) == sorted(labels)


def test_ground_reaction_file_has_opensims_external_load_columns(exported):
    run, files = exported
    table = osim.TimeSeriesTable(str(files["grf"]))
    labels = list(table.getColumnLabels())
    assert labels == grf_labels("right") + grf_labels("left")
    assert labels[:3] == ["right_ground_force_vx", "right_ground_force_vy", "right_ground_force_vz"]
    # y is up in OpenSim: the vertical force is the vy column.
    np.testing.assert_allclose(table.getDependentColumn("left_ground_force_vy").to_numpy(), run.result.grf[:, 1, 1],
                               atol=1e-9)
    np.testing.assert_allclose(table.getDependentColumn("left_ground_force_vz").to_numpy(), 0.0)


def test_ground_reactions_load_through_external_loads_onto_the_feet(exported):
    run, files = exported
    model = osim.Model(str(files["model"]))
    model.addModelComponent(osim.ExternalLoads(str(files["loads"]), True))
    model.initSystem()
    loads = foot_loads(run.model, run.result)
    k = int(np.argmax(run.result.grf[:, 0, 1]))  # right foot, peak load
    for side, s in (("right", 0), ("left", 1)):
        path = f"/componentset/externalloads/{side}_ground_reaction"
        force = osim.ExternalForce.safeDownCast(model.getComponent(path))
        assert force.getAppliedToBodyName() == f"{side}_foot"
        t = float(run.result.t[k])
        got_force = _vec(force.getForceAtTime(t))
        np.testing.assert_allclose(got_force, [run.result.grf[k, s, 0], run.result.grf[k, s, 1], 0.0], atol=1e-9)
        cop = loads[side].cop_m[k]
        np.testing.assert_allclose(_vec(force.getPointAtTime(t)), [cop[0], 0.0, -cop[1]], atol=1e-12)
    # Under a loaded foot, the CoP lies between its heel and toe.
    heel, toe = (contact_point_states(run.model, run.result)[0][k, 0, i, 0] for i in (0, -1))
    assert heel < loads["right"].cop_m[k, 0] < toe


def test_storage_reader_reads_what_opensim_writes(tmp_path):
    table = osim.TimeSeriesTable()
    table.setColumnLabels(["hip_flexion_r", "knee_angle_r"])
    for i in range(5):
        table.appendRow(0.01 * i, osim.RowVector([10.0 + i, -20.0 - i]))
    table.addTableMetaDataString("inDegrees", "yes")
    osim.STOFileAdapter.write(table, str(tmp_path / "walk.sto"))
    got = read_storage(tmp_path / "walk.sto")
    assert got.in_degrees and got.labels == ("hip_flexion_r", "knee_angle_r")
    np.testing.assert_allclose(got.time_s, 0.01 * np.arange(5))
    np.testing.assert_allclose(got.column("knee_angle_r"), -20.0 - np.arange(5))


def test_opensim_model_draws_each_segment_where_the_urdf_does(tmp_path, gm):
    model, state = _opensim_model(tmp_path, gm.path)
    bricks = {c.getAbsolutePathString(): osim.Brick.safeDownCast(c) for c in model.getComponentsList()
              if c.getConcreteClassName() == "Brick"}
    assert len(bricks) == 7  # one box per segment
    shank = bricks["/bodyset/right_shank/right_shank_visual_0/right_shank_box_0"]
    # The URDF box: 0.1 x 0.1 x 0.4428 m, centred 0.2214 m below the knee; in OpenSim its long axis is y.
    np.testing.assert_allclose(_vec(shank.get_half_lengths()), [0.05, 0.2214, 0.05], atol=1e-12)
    knee = _vec(model.getBodySet().get("right_shank").getPositionInGround(state))
    np.testing.assert_allclose(_vec(shank.getFrame().getPositionInGround(state)) - knee, [0.0, -0.2214, 0.0],
                               atol=1e-12)


def test_opensim_inverse_dynamics_with_the_exported_loads_equals_pinocchios(exported):
    # Inverse dynamics is linear in the accelerations, so any udot checks the external loads'
    # bodies, points, axes and signs: tau = M a + h - g - J^T f_ext, in both engines.
    run, files = exported
    model = osim.Model(str(files["model"]))
    model.addModelComponent(osim.ExternalLoads(str(files["loads"]), True))
    state = model.initSystem()
    order = _mobility_of(model, state)
    coords = model.getCoordinateSet()
    gm, names = run.model, run.model.joint_names
    data = gm.model.createData()
    loads = foot_loads(gm, run.result)
    rng = np.random.default_rng(11)
    for k in (int(np.argmax(run.result.grf[:, 0, 1])), int(np.argmax(run.result.grf[:, 1, 1]))):
        q = run.result.q[k, [run.result.column(n) for n in names]]
        v = run.result.v[k, [run.result.column(n) for n in names]]
        a = rng.normal(0.0, 2.0, len(names))
        state.setTime(float(run.result.t[k]))
        udot = osim.Vector(len(names), 0.0)
        for i, name in enumerate(names):
            coords.get(name).setValue(state, float(q[i]), False)
            coords.get(name).setSpeedValue(state, float(v[i]))
            udot.set(order[name], float(a[i]))
        model.realizeVelocity(state)
        solved = osim.InverseDynamicsSolver(model).solve(state, udot)
        tau_osim = np.array([solved.get(order[name]) for name in names])
        pin.forwardKinematics(gm.model, data, q, v)
        fext = pin.StdVec_Force()
        for _ in range(gm.model.njoints):
            fext.append(pin.Force.Zero())
        for side in ("right", "left"):
            foot = loads[side]
            force, point = foot.force_n[k], foot.cop_m[k]
            moment = np.cross(point, force) + [0.0, 0.0, foot.free_moment_nm[k]]  # about the world origin
            joint = gm.foot_joint_ids[side]
            fext[joint] = data.oMi[joint].actInv(pin.Force(force, moment))
        tau_pin = pin.rnea(gm.model, data, q, v, a, fext)
        np.testing.assert_allclose(tau_osim, tau_pin, rtol=0, atol=1e-8)
        assert np.abs(tau_pin).max() > 50.0  # loaded: the comparison is not of zeros
