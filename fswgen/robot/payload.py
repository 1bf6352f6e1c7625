"""Payloads (a tool such as an FSW spindle) lumped into the body that carries them.

A payload is a rigid mass on a frame of the robot file: its mass, centre of mass and inertia
about the centre of mass in that frame. It is added to the SYMORO standard parameters of the
moving body that carries the frame (the frame itself, or for a fixed frame its nearest moving
ancestor), through the constant transform between the two frames:

    J_O += R I_c Rᵀ + m (|c|² 1 − c cᵀ),  MS += m c,  M += m,   c = ʲT_f · com,  R = ʲR_f

so every stage (derive, simplify, emit, simulate, force design) sees the robot with its tool.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from fswgen.robot.description import BodyInertia, Frame
from fswgen.robot.mdh_frames import MdhRow


@dataclass(frozen=True)
class Payload:
    """``mass`` (kg) with its centre ``com`` (m) and ``inertia`` [Ixx, Iyy, Izz, Ixy, Iyz, Ixz]
    (kg m², tensor entries about the centre of mass) in frame ``frame``; ``source`` says where
    it was given (the robot file or a --payload file)."""

    frame: int
    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]
    source: str = ""

    def tensor(self) -> np.ndarray:
        Ixx, Iyy, Izz, Ixy, Iyz, Ixz = self.inertia
        return np.array([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]])


def carrier(frames: tuple[Frame, ...], frame: int) -> tuple[int, np.ndarray]:
    """(j, ʲT_frame): the moving body that carries ``frame`` and the constant transform to it."""
    by_number = {f.j: f for f in frames}
    T = np.eye(4)
    j = frame
    while j and not by_number[j].is_joint:
        f = by_number[j]
        T = MdhRow(f.gamma_value, f.b_value, f.alpha_value, f.d_value, f.theta_value, f.r_value).transform() @ T
        j = f.ant
    return j, T


def lump_payloads(
    inertia: tuple[BodyInertia, ...], frames: tuple[Frame, ...], payloads: tuple[Payload, ...]
) -> tuple[BodyInertia, ...]:
    """The bodies' standard parameters with each payload added to the body that carries it."""
    bodies = {b.j: b for b in inertia}
    for payload in payloads:
        j, T = carrier(frames, payload.frame)
        body = bodies[j]
        R, c = T[:3, :3], T[:3, :3] @ np.asarray(payload.com, float) + T[:3, 3]
        m = payload.mass
        J = body.tensor() + R @ payload.tensor() @ R.T + m * (float(c @ c) * np.eye(3) - np.outer(c, c))
        MS = body.first_moment() + m * c
        bodies[j] = replace(
            body,
            XX=float(J[0, 0]),
            XY=float(J[0, 1]),
            XZ=float(J[0, 2]),
            YY=float(J[1, 1]),
            YZ=float(J[1, 2]),
            ZZ=float(J[2, 2]),
            MX=float(MS[0]),
            MY=float(MS[1]),
            MZ=float(MS[2]),
            M=float(body.M + m),
        )
    return tuple(bodies[b.j] for b in inertia)
