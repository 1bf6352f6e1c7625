"""Build a Pinocchio model from a robot description: the independent numeric reference.

Written from the MDH definition alone (not from fswgen.kinematics): the fixed part of
``ant T j`` becomes the joint placement, the joint moves about (or along) ±z of frame j.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from fswgen.robot.description import Frame, Robot


def _rot_x(a: float) -> np.ndarray:
    return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])


def _rot_z(a: float) -> np.ndarray:
    return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])


def mdh_placement(f: Frame) -> pin.SE3:
    """Rot(z,γ) Trans(z,b) Rot(x,α) Trans(x,d) Rot(z,θ0) Trans(z,r0), θ0/r0 at q = 0."""
    M = pin.SE3(_rot_z(f.gamma_value), np.array([0.0, 0.0, f.b_value]))
    M = M * pin.SE3(_rot_x(f.alpha_value), np.array([f.d_value, 0.0, 0.0]))
    return M * pin.SE3(_rot_z(f.theta_value), np.array([0.0, 0.0, f.r_value]))


def pinocchio_model(robot: Robot, with_armature: bool = True) -> tuple[pin.Model, dict[int, int]]:
    """(model, frame_ids): frame_ids maps each MDH frame j to a Pinocchio frame id."""
    model = pin.Model()
    base = pin.SE3(np.array(robot.base)[:3, :3], np.array(robot.base)[:3, 3])  # world T 0
    model.gravity = pin.Motion(base.rotation @ np.array(robot.gravity), np.zeros(3))  # in the world
    joint_of = {0: 0}
    offset_of = {0: base}  # placement of MDH frame j in its Pinocchio joint frame
    frame_ids = {0: model.addFrame(pin.Frame("frame0", 0, base, pin.FrameType.OP_FRAME))}
    for f in robot.frames:
        parent_joint = joint_of[f.ant]
        placement = offset_of[f.ant] * mdh_placement(f)
        if f.is_joint:
            axis = np.array([0.0, 0.0, float(f.slope)])
            joint = pin.JointModelRevoluteUnaligned(axis) if f.sigma == 0 else pin.JointModelPrismaticUnaligned(axis)
            jid = model.addJoint(parent_joint, joint, placement, f"joint{f.j}")
            body = robot.inertia[f.j - 1]
            if body.M > 0:
                params = [body.M, body.MX, body.MY, body.MZ, body.XX, body.XY, body.YY, body.XZ, body.YZ, body.ZZ]
                inertia = pin.Inertia.FromDynamicParameters(np.array(params))
            else:  # a massless body (PUMA link 1): a pure rotational inertia about O_j
                inertia = pin.Inertia(0.0, np.zeros(3), body.tensor())
            model.appendBodyToJoint(jid, inertia, pin.SE3.Identity())
            joint_of[f.j] = jid
            offset_of[f.j] = pin.SE3.Identity()
            frame_ids[f.j] = model.addFrame(pin.Frame(f"frame{f.j}", jid, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
        else:
            joint_of[f.j] = parent_joint
            offset_of[f.j] = placement
            frame_ids[f.j] = model.addFrame(pin.Frame(f"frame{f.j}", parent_joint, placement, pin.FrameType.OP_FRAME))
    if with_armature:
        model.armature = np.array([b.Ia for b in robot.inertia])
    return model, frame_ids
