"""Kinematics against Pinocchio, finite differences, closed forms and hand-checked poses."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
import sympy as sp
from pinocchio_reference import pinocchio_model
from support import ROBOTS, panda_robot, random_rates, random_states

from fswgen.errors import SingularConfigurationError
from fswgen.kinematics.jacobians import (
    analytic_jacobian,
    inverse_kinematic_acceleration,
    inverse_kinematic_velocity,
    jacobian,
    jacobian_dot_qd,
)
from fswgen.kinematics.transforms import (
    direct_geometric_model,
    frame_transform,
    frame_transforms,
    pose_matrix,
    rotation_xyz_fixed,
    symbolic_transforms,
    xyz_fixed_angles,
)

WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@pytest.mark.parametrize("name", ROBOTS)
def test_every_frame_matches_pinocchio(robots, name):
    robot = robots[name]
    model, ids = pinocchio_model(robot)
    data = model.createData()
    Q = random_states(robot, 200)
    ours = frame_transforms(robot, Q)
    for k, q in enumerate(Q):
        pin.framesForwardKinematics(model, data, q)
        for f in robot.frames:
            ref = data.oMf[ids[f.j]].homogeneous
            np.testing.assert_allclose(ours[k, f.j], ref, atol=1e-12)


@pytest.mark.parametrize("name", ROBOTS)
def test_jacobian_and_jdot_qd_match_pinocchio(robots, name):
    robot = robots[name]
    model, ids = pinocchio_model(robot)
    data = model.createData()
    Q, QD = random_states(robot, 100), random_rates(robot, 100)
    J = jacobian(robot, Q)
    Jdqd = jacobian_dot_qd(robot, Q, QD)
    tool = ids[robot.tool_frame]
    for k in range(len(Q)):
        pin.forwardKinematics(model, data, Q[k], QD[k], np.zeros(robot.n))
        pin.updateFramePlacements(model, data)
        ref = pin.computeFrameJacobian(model, data, Q[k], tool, WORLD)
        np.testing.assert_allclose(J[k], ref, atol=1e-12)
        acc = pin.getFrameClassicalAcceleration(model, data, tool, WORLD)
        np.testing.assert_allclose(Jdqd[k], np.concatenate([acc.linear, acc.angular]), atol=1e-10)


@pytest.mark.parametrize("name", ROBOTS)
def test_jacobian_against_finite_differences(robots, name):
    robot = robots[name]
    h = 1e-6
    for q, qd in zip(random_states(robot, 20, seed=5), random_rates(robot, 20, seed=6), strict=True):
        T = frame_transform(robot, q)
        numeric = np.zeros((6, robot.n))
        for i in range(robot.n):
            dq = np.zeros(robot.n)
            dq[i] = h
            Tp, Tm = frame_transform(robot, q + dq), frame_transform(robot, q - dq)
            numeric[:3, i] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
            W = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ T[:3, :3].T
            numeric[3:, i] = [W[2, 1], W[0, 2], W[1, 0]]
        np.testing.assert_allclose(jacobian(robot, q), numeric, atol=1e-8)
        jdot = (jacobian(robot, q + h * qd) - jacobian(robot, q - h * qd)) / (2 * h)
        np.testing.assert_allclose(jacobian_dot_qd(robot, q, qd), jdot @ qd, atol=1e-7)


def test_analytic_jacobian_is_derivative_of_pose_vector(kr500):
    h = 1e-6
    for q in random_states(kr500, 20, seed=9):
        numeric = np.zeros((6, 6))
        for i in range(6):
            dq = np.zeros(6)
            dq[i] = h
            diff = direct_geometric_model(kr500, q + dq) - direct_geometric_model(kr500, q - dq)
            diff[3:] = (diff[3:] + np.pi) % (2 * np.pi) - np.pi
            numeric[:, i] = diff / (2 * h)
        np.testing.assert_allclose(analytic_jacobian(kr500, q), numeric, atol=1e-7)


def test_kr500_flange_and_tool_at_hand_checked_poses(kr500):
    g = kr500.geometry
    # q = 0: arm stretched horizontally forward; A4 axis D4 = -55 mm below A3.
    flange = frame_transform(kr500, np.zeros(6), 6)
    x0 = g["L1x"] + g["L2"] + g["L34"] + g["L5"]
    np.testing.assert_allclose(flange[:3, 3], [x0, 0.0, g["L1z"] + g["D4"]], atol=1e-12)
    np.testing.assert_allclose(flange[:3, 3], [3.115, 0.0, 0.99], atol=1e-12)
    tool = frame_transform(kr500, np.zeros(6))
    np.testing.assert_allclose(tool[:3, 3], [x0 + g["Ltz"], 0.0, 0.99], atol=1e-12)
    np.testing.assert_allclose(tool[:3, 2], [-1.0, 0.0, 0.0], atol=1e-12)  # z7 points back
    # KUKA home A2 = -90 deg, A3 = +90 deg: upper arm vertical, forearm horizontal forward.
    home = np.radians([0, -90, 90, 0, 0, 0])
    flange = frame_transform(kr500, home, 6)
    expected = [g["L1x"] + g["L34"] + g["L5"], 0.0, g["L1z"] + g["L2"] + g["D4"]]
    np.testing.assert_allclose(flange[:3, 3], expected, atol=1e-12)
    # A1 positive is clockwise seen from above: +90 deg moves the flange to -y.
    flange = frame_transform(kr500, np.radians([90, 0, 0, 0, 0, 0]), 6)
    np.testing.assert_allclose(flange[:3, 3], [0.0, -x0, 0.99], atol=1e-12)


def test_scara_tool_position_closed_form(robots):
    scara = robots["scara_rrpr"]
    g = scara.geometry
    for q1, q2, q3, q4 in random_states(scara, 50):
        T = frame_transform(scara, np.array([q1, q2, q3, q4]))
        x = g["A1"] * math.cos(q1) + g["A2"] * math.cos(q1 + q2)
        y = g["A1"] * math.sin(q1) + g["A2"] * math.sin(q1 + q2)
        np.testing.assert_allclose(T[:3, 3], [x, y, g["H1"] + q3 - g["Lt"]], atol=1e-12)
        # theta4 = -q4, tool alpha = pi: the tool x axis is at angle q1 + q2 - q4.
        ang = q1 + q2 - q4
        np.testing.assert_allclose(T[:3, 0], [math.cos(ang), math.sin(ang), 0.0], atol=1e-12)
        np.testing.assert_allclose(T[:3, 2], [0.0, 0.0, -1.0], atol=1e-12)


@pytest.mark.parametrize("name", ROBOTS)
def test_symbolic_transforms_equal_numeric(robots, name):
    robot = robots[name]
    symbolic = symbolic_transforms(robot)
    symbols = [sp.Symbol(q, real=True) for q in robot.joint_names]
    geometry = {sp.Symbol(k, real=True): v for k, v in robot.geometry.items()}
    for q in random_states(robot, 5, seed=3):
        subs = {**geometry, **dict(zip(symbols, q, strict=True))}
        numeric = frame_transforms(robot, q)
        for j, T in symbolic.items():
            value = np.array(T.subs(subs).evalf(), dtype=float)
            np.testing.assert_allclose(value, numeric[j], atol=1e-12)


def test_xyz_fixed_angles_round_trip_and_definition():
    rng = np.random.default_rng(0)
    angles = np.column_stack(
        [rng.uniform(-np.pi, np.pi, 500), rng.uniform(-np.pi / 2, np.pi / 2, 500), rng.uniform(-np.pi, np.pi, 500)]
    )
    R = rotation_xyz_fixed(angles)
    # eq. 2.23 is Rz(alpha) Ry(beta) Rx(gamma): check against an independent construction.
    from scipy.spatial.transform import Rotation

    ref = Rotation.from_euler("xyz", angles).as_matrix()  # extrinsic x, then y, then z
    np.testing.assert_allclose(R, ref, atol=1e-14)
    np.testing.assert_allclose(xyz_fixed_angles(R), angles, atol=1e-10)


@pytest.mark.parametrize("beta", [np.pi / 2, -np.pi / 2])
def test_xyz_fixed_angles_singular_cases(beta):
    for gamma, alpha in [(0.3, 0.0), (-1.2, 0.7), (2.9, -2.0)]:
        R = rotation_xyz_fixed(np.array([gamma, beta, alpha]))
        g, b, a = xyz_fixed_angles(R)
        assert b == beta and a == 0.0  # eq. 2.20 / 2.21
        sign = 1.0 if beta > 0 else -1.0
        assert g == pytest.approx(sign * math.atan2(R[0, 1], R[1, 1]), abs=1e-12)
        np.testing.assert_allclose(rotation_xyz_fixed(np.array([g, b, a])), R, atol=1e-14)


def test_pose_vector_round_trip(kr500):
    Q = random_states(kr500, 300, seed=11)
    X = direct_geometric_model(kr500, Q)
    np.testing.assert_allclose(pose_matrix(X), frame_transform(kr500, Q), atol=1e-12)


def test_inverse_kinematic_models_against_pinocchio(kr500):
    model, ids = pinocchio_model(kr500)
    data = model.createData()
    tool = ids[kr500.tool_frame]
    rng = np.random.default_rng(4)
    for q, qd in zip(random_states(kr500, 30, seed=12), random_rates(kr500, 30, seed=13), strict=True):
        if abs(math.sin(q[4])) < 0.05:
            continue
        qdd = rng.uniform(-3, 3, 6)
        pin.forwardKinematics(model, data, q, qd, qdd)
        pin.updateFramePlacements(model, data)
        v = pin.getFrameVelocity(model, data, tool, WORLD)
        a = pin.getFrameClassicalAcceleration(model, data, tool, WORLD)
        twist = np.concatenate([v.linear, v.angular])
        accel = np.concatenate([a.linear, a.angular])
        np.testing.assert_allclose(inverse_kinematic_velocity(kr500, q, twist), qd, atol=1e-8)
        np.testing.assert_allclose(inverse_kinematic_acceleration(kr500, q, qd, accel), qdd, atol=1e-7)


def test_inverse_kinematic_model_refuses_singular_wrist(kr500):
    q = np.array([0.2, -0.8, 0.6, 0.3, 0.0, 0.1])  # q5 = 0: axes 4 and 6 aligned
    with pytest.raises(SingularConfigurationError, match="singular configuration"):
        inverse_kinematic_velocity(kr500, q, np.ones(6))
    with pytest.raises(SingularConfigurationError):
        inverse_kinematic_acceleration(kr500, q, np.zeros(6), np.ones(6))


@pytest.fixture(scope="module")
def panda(tmp_path_factory):
    """The Panda (7 axes, a redundant arm), imported from example-robot-data's URDF."""
    return panda_robot(tmp_path_factory.mktemp("panda"))


def test_a_redundant_arm_gets_the_minimum_norm_joint_rates(panda):
    """7 axes: the inverse kinematic models give the joint rates that Pinocchio's frame velocity
    and classical acceleration turn back into the twist and the acceleration asked for, with no
    motion in J's null space (the minimum-norm solution: scipy's null space of Pinocchio's J).
    Before, every 7-axis configuration was called singular (fewer singular values than joints)."""
    from scipy.linalg import null_space

    from fswgen.kinematics.jacobians import joint_offset

    model, ids = pinocchio_model(panda)
    data = model.createData()
    tool = ids[panda.tool_frame]
    rng = np.random.default_rng(5)
    for q in random_states(panda, 20, seed=21):
        twist, accel = rng.uniform(-0.5, 0.5, 6), rng.uniform(-2, 2, 6)
        qd = inverse_kinematic_velocity(panda, q, twist)
        qdd = inverse_kinematic_acceleration(panda, q, qd, accel)
        pin.forwardKinematics(model, data, q, qd, qdd)
        pin.updateFramePlacements(model, data)
        v = pin.getFrameVelocity(model, data, tool, WORLD)
        a = pin.getFrameClassicalAcceleration(model, data, tool, WORLD)
        np.testing.assert_allclose(np.concatenate([v.linear, v.angular]), twist, atol=1e-9)
        np.testing.assert_allclose(np.concatenate([a.linear, a.angular]), accel, atol=1e-8)
        J = pin.computeFrameJacobian(model, data, q, tool, WORLD)
        N = null_space(np.vstack([J[:3], J[3:]]))
        assert N.shape[1] == 1 and abs(float(N[:, 0] @ qd)) <= 1e-9 * np.linalg.norm(qd)
        assert abs(float(N[:, 0] @ qdd)) <= 1e-9 * np.linalg.norm(qdd)
        np.testing.assert_allclose(joint_offset(np.vstack([J[:3], J[3:]]), twist), qd, atol=1e-9)


def test_a_redundant_arm_follows_a_straight_seam(panda):
    """The linear-seam generator on the Panda (it refused every point as singular): the joint
    rates turn back into the seam's velocity through Pinocchio's frame velocity, and they are the
    derivative of the joint positions the inverse geometric model gives (finite differences)."""
    from fswgen.kinematics.reference_trajectories import SeamSettings, linear_seam

    ready = (0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785)  # Franka's ready posture: the hand down at (0.31, 0, 0.59) m
    seam = SeamSettings(
        start=(0.31, -0.1, 0.55),
        direction=(0.0, 1.0, 0.0),
        duration=3.0,
        ramp=0.6,
        near=ready,
        orientation=(np.pi, 0, 0),
    )
    traj = linear_seam(panda, seam)
    model, ids = pinocchio_model(panda)
    data = model.createData()
    tool = ids[panda.tool_frame]
    for k in range(0, traj.t.size, 25):
        pin.forwardKinematics(model, data, traj.q[k], traj.qd[k])
        pin.updateFramePlacements(model, data)
        v = pin.getFrameVelocity(model, data, tool, WORLD)
        np.testing.assert_allclose(v.angular, 0.0, atol=1e-10)
        assert v.linear[0] == pytest.approx(0.0, abs=1e-10) and v.linear[2] == pytest.approx(0.0, abs=1e-10)
    speed = np.gradient(traj.q, traj.t, axis=0)
    assert np.max(np.abs(speed - traj.qd)[2:-2]) <= 0.01 * np.max(np.abs(traj.qd))
