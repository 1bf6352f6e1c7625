"""A serial chain given by poses at q = 0 (joint axes, link frames, inertials, the tool) as the
neutral description the robot writer takes: what the URDF and DH importers share.

Frames by :func:`fswgen.robot.mdh_frames.frame_poses` (Khalil's common normals), rows by
:func:`fswgen.robot.mdh_frames.decompose`, each body's parts lumped by the parallel-axis theorem
into SYMORO standard parameters about O_j in frame j.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fswgen.robot.mdh_frames import decompose, frame_poses
from fswgen.robot.robot_writer import Body, ChainDescription, JointRow


@dataclass(frozen=True)
class JointSpec:
    """A moving joint at q = 0: its axis (a point and a unit direction in the source's base frame),
    kind, limits and friction, and where it came from (for comments and errors)."""

    point: np.ndarray
    direction: np.ndarray
    kind: str  # "revolute" | "prismatic"
    limits: tuple[float, float]
    velocity: float
    acceleration: float
    friction: tuple[float, float]
    origin: str


@dataclass(frozen=True)
class Part:
    """A rigid mass carried by body j: mass, the pose of its principal (or any) frame at its centre
    of mass in the source's base frame at q = 0, and its inertia tensor about the centre of mass in
    that frame."""

    body: int
    mass: float
    pose: np.ndarray
    inertia: np.ndarray
    origin: str


def build_chain(
    name: str,
    source: str,
    joints: list[JointSpec],
    parts: list[Part],
    tool_pose: np.ndarray,
    tool_origin: str,
    fixed: Sequence[tuple[np.ndarray, str]] = (),
) -> tuple[ChainDescription, list[np.ndarray]]:
    """(description, F): the robot description and the MDH joint frames' poses F_1 … F_n at q = 0
    in the source's base frame (frame 0 = F_1 at q = 0 is the description's ``base``); ``fixed``:
    (pose at q = 0, origin) of other frames carried by the last body, written as fixed frames
    (sigma 2) before the tool frame."""
    F = frame_poses([j.point for j in joints], [j.direction for j in joints], tool_pose[:3, 3])
    chain = ChainDescription(name=name, source=source, base=F[0])
    for k, joint in enumerate(joints):
        relative = np.linalg.inv(F[k - 1]) @ F[k] if k else np.eye(4)
        chain.joints.append(
            JointRow(
                kind=joint.kind,
                row=decompose(relative),
                limits=joint.limits,
                velocity=joint.velocity,
                acceleration=joint.acceleration,
                friction=joint.friction,
                origin=joint.origin,
            )
        )
    chain.tool = decompose(np.linalg.inv(F[-1]) @ tool_pose)
    chain.tool_origin = tool_origin
    chain.fixed = [(decompose(np.linalg.inv(F[-1]) @ pose), origin) for pose, origin in fixed]
    for k in range(1, len(joints) + 1):
        body = Body(origin=", ".join(p.origin for p in parts if p.body == k))
        for part in (p for p in parts if p.body == k):
            T = np.linalg.inv(F[k - 1]) @ part.pose
            body.add(part.mass, T[:3, 3], T[:3, :3] @ np.asarray(part.inertia, float) @ T[:3, :3].T)
        chain.bodies.append(body)
    return chain, F
