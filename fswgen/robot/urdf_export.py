"""``fswgen export urdf``: a robot file as a URDF, to view and check the robot in ROS tools.

One URDF link per MDH frame (``frame0`` … ``frame<k>``, a ``world`` link above frame 0 when the
robot file has a ``base``), one joint per frame: its origin is the frame's constant part
``Rot(z,γ) Trans(z,b) Rot(x,α) Trans(x,d) Rot(z,θ0) Trans(z,r0)`` at q = 0, its axis ±z (the
slope), revolute or prismatic with the limits and friction of the robot file, fixed for sigma 2.
Each body's inertial is at its centre of mass with the inertia about it (the SYMORO parameters
about O_j moved by the parallel-axis theorem). What URDF has no field for is left out, with a
warning and a comment in the file: rotor inertias Ia, drives, extra joint torques, acceleration
limits, and a gravity whose magnitude is not 9.81 m/s². URDF readers take gravity along −z of the
root link: a robot file whose gravity points elsewhere (a wall or ceiling mount, a tilted base)
gets a root link ``upright`` above, rotated by the least rotation that takes its gravity onto −z.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np

from fswgen.robot.description import Frame, Robot
from fswgen.robot.mdh_frames import MdhRow
from fswgen.robot.robot_writer import rpy_angles


def _fixed_part(frame: Frame) -> np.ndarray:
    return MdhRow(
        frame.gamma_value, frame.b_value, frame.alpha_value, frame.d_value, frame.theta_value, frame.r_value
    ).transform()


def _number(value: float) -> str:
    v = float(value)
    return "0" if abs(v) < 1e-15 else repr(v)


def _origin(parent: ET.Element, T: np.ndarray) -> None:
    rpy = rpy_angles(T[:3, :3])
    ET.SubElement(
        parent,
        "origin",
        xyz=" ".join(_number(v) for v in T[:3, 3]),
        rpy=" ".join(_number(v) for v in rpy),
    )


def _onto_minus_z(direction: np.ndarray) -> np.ndarray:
    """The least rotation R with R · direction = −z (Rodrigues' formula; a half turn about x for +z)."""
    target = np.array([0.0, 0.0, -1.0])
    v, c = np.cross(direction, target), float(direction @ target)
    if c < -1.0 + 1e-12:
        return np.diag([1.0, -1.0, -1.0])
    skew = np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
    return np.eye(3) + skew + skew @ skew / (1.0 + c)


def urdf_text(robot: Robot) -> tuple[str, list[str]]:
    """(URDF text, warnings about what URDF cannot hold)."""
    warnings = []
    if any(b.Ia for b in robot.inertia):
        warnings.append("rotor inertias Ia (armature) have no URDF field: left out")
    if robot.drives is not None:
        warnings.append("drives (gears, joint stiffness, motors) have no URDF field: left out")
    if robot.joint_torques:
        warnings.append("extra joint torques (joint_torques) have no URDF field: left out")
    gravity = np.asarray(robot.world_gravity, float)
    upright = None
    if not np.isclose(np.linalg.norm(gravity), 9.81, rtol=1e-12, atol=0.0):
        warnings.append(f"gravity {list(robot.world_gravity)} is not URDF's 9.81 m/s^2: not written")
    elif not np.allclose(gravity, [0.0, 0.0, -9.81], atol=1e-12):
        upright = np.eye(4)
        upright[:3, :3] = _onto_minus_z(gravity / 9.81)
    root = ET.Element("robot", name=robot.name)
    root.append(ET.Comment(f" exported by fswgen from {robot.source}; acceleration limits are not a URDF field "))
    for warning in warnings:
        root.append(ET.Comment(f" {warning} "))
    top = "world" if robot.has_base else "frame0"
    if upright is not None:
        root.append(ET.Comment(f" gravity {list(robot.world_gravity)} of the robot file is -z of link 'upright' "))
        ET.SubElement(root, "link", name="upright")
        joint = ET.SubElement(root, "joint", name="gravity", type="fixed")
        ET.SubElement(joint, "parent", link="upright")
        ET.SubElement(joint, "child", link=top)
        _origin(joint, upright)
    if robot.has_base:
        ET.SubElement(root, "link", name="world")
        joint = ET.SubElement(root, "joint", name="base", type="fixed")
        ET.SubElement(joint, "parent", link="world")
        ET.SubElement(joint, "child", link="frame0")
        _origin(joint, robot.base_transform)
    ET.SubElement(root, "link", name="frame0")
    bodies = {b.j: b for b in robot.inertia}
    friction = robot.friction
    for frame in robot.frames:
        link = ET.SubElement(root, "link", name=f"frame{frame.j}")
        body = bodies.get(frame.j) if frame.is_joint else None
        if body is not None and (body.M > 0 or np.any(body.tensor())):
            c = body.center_of_mass() if body.M > 0 else np.zeros(3)
            about_com = body.tensor() - body.M * (np.dot(c, c) * np.eye(3) - np.outer(c, c))
            inertial = ET.SubElement(link, "inertial")
            ET.SubElement(inertial, "origin", xyz=" ".join(_number(v) for v in c), rpy="0 0 0")
            ET.SubElement(inertial, "mass", value=_number(body.M))
            ET.SubElement(
                inertial,
                "inertia",
                ixx=_number(about_com[0, 0]),
                ixy=_number(about_com[0, 1]),
                ixz=_number(about_com[0, 2]),
                iyy=_number(about_com[1, 1]),
                iyz=_number(about_com[1, 2]),
                izz=_number(about_com[2, 2]),
            )
        kind = {0: "revolute", 1: "prismatic", 2: "fixed"}[frame.sigma]
        joint = ET.SubElement(root, "joint", name=f"joint{frame.j}" if frame.is_joint else f"fixed{frame.j}", type=kind)
        ET.SubElement(joint, "parent", link=f"frame{frame.ant}")
        ET.SubElement(joint, "child", link=f"frame{frame.j}")
        _origin(joint, _fixed_part(frame))
        if frame.is_joint:
            k = frame.j - 1
            ET.SubElement(joint, "axis", xyz=f"0 0 {int(frame.slope)}")
            lower, upper = robot.limits.q[k]
            velocity = max(abs(v) for v in robot.limits.qd[k])
            ET.SubElement(
                joint, "limit", lower=_number(lower), upper=_number(upper), velocity=_number(velocity), effort="0"
            )
            if k < len(friction) and (friction[k].Fc or friction[k].Fv):
                ET.SubElement(joint, "dynamics", damping=_number(friction[k].Fv), friction=_number(friction[k].Fc))
    ET.indent(root, "  ")
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n", warnings
