"""Kinematics in modified Denavit–Hartenberg (thesis §2.3).

Symbolic transforms (sympy, geometry names kept) and vectorised numeric models: the direct
geometric model of any frame (eq. 2.15–2.21), the geometric Jacobian (eq. 2.43–2.46), J̇q̇
(eq. 2.47) and the inverse kinematic models (eq. 2.48–2.49). Numeric functions accept one
configuration ``q`` of shape (n,) or many of shape (P, n) and return arrays with the same
leading shape.

Conventions: the Jacobian is the geometric one, rows [v; ω] of the frame origin in the base
frame, so ``twist = J(q) q̇``; :func:`analytic_jacobian` converts to the derivative of
X = [P, γ, β, α] (eq. 2.45).
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp

from fswgen.errors import FswgenError
from fswgen.robot.description import Frame, Robot

SINGULAR_BETA = 1e-12
"""|cos β| at or below which the X-Y-Z fixed angles take the singular branch (eq. 2.20–2.21)."""

SINGULAR_RATIO = 1e-9
"""σ_min/σ_max of J below which a configuration is refused as singular (eq. 2.48–2.49)."""


# --------------------------------------------------------------------------------------------
# Symbolic
# --------------------------------------------------------------------------------------------


def symbolic_local_transform(frame: Frame) -> sp.Matrix:
    """``ant T j`` = Rot(z,γ) Trans(z,b) Rot(x,α) Trans(x,d) Rot(z,θ) Trans(z,r) (eq. 2.12)."""
    ca, sa = sp.cos(frame.alpha), sp.sin(frame.alpha)
    ct, st = sp.cos(frame.theta), sp.sin(frame.theta)
    core = sp.Matrix(
        [
            [ct, -st, 0, frame.d],
            [ca * st, ca * ct, -sa, -frame.r * sa],
            [sa * st, sa * ct, ca, frame.r * ca],
            [0, 0, 0, 1],
        ]
    )
    if frame.gamma == 0 and frame.b == 0:
        return core
    cg, sg = sp.cos(frame.gamma), sp.sin(frame.gamma)
    pre = sp.Matrix([[cg, -sg, 0, 0], [sg, cg, 0, 0], [0, 0, 1, frame.b], [0, 0, 0, 1]])
    return pre * core


def symbolic_transforms(robot: Robot) -> dict[int, sp.Matrix]:
    """``0 T j`` of every frame j (eq. 2.15–2.17), in joint symbols q_j and geometry names."""
    result: dict[int, sp.Matrix] = {0: sp.eye(4)}
    for frame in robot.frames:
        result[frame.j] = result[frame.ant] * symbolic_local_transform(frame)
    return result


# --------------------------------------------------------------------------------------------
# Numeric, vectorised
# --------------------------------------------------------------------------------------------


def as_batch(q: np.ndarray, n: int, name: str = "q") -> tuple[np.ndarray, bool]:
    array = np.asarray(q, dtype=float)
    single = array.ndim == 1
    batch = array.reshape(1, -1) if single else array
    if batch.ndim != 2 or batch.shape[1] != n:
        raise FswgenError(f"{name} must have {n} values per configuration, got shape {array.shape}")
    return batch, single


def _local_transforms(frame: Frame, qj: np.ndarray | None, points: int) -> np.ndarray:
    theta = np.full(points, frame.theta_value)
    r = np.full(points, frame.r_value)
    if frame.sigma == 0:
        theta = theta + frame.slope * qj
    elif frame.sigma == 1:
        r = r + frame.slope * qj
    ca, sa = math.cos(frame.alpha_value), math.sin(frame.alpha_value)
    ct, st = np.cos(theta), np.sin(theta)
    T = np.zeros((points, 4, 4))
    T[:, 0, 0], T[:, 0, 1], T[:, 0, 3] = ct, -st, frame.d_value
    T[:, 1, 0], T[:, 1, 1], T[:, 1, 2], T[:, 1, 3] = ca * st, ca * ct, -sa, -r * sa
    T[:, 2, 0], T[:, 2, 1], T[:, 2, 2], T[:, 2, 3] = sa * st, sa * ct, ca, r * ca
    T[:, 3, 3] = 1.0
    if frame.gamma_value != 0.0 or frame.b_value != 0.0:
        cg, sg = math.cos(frame.gamma_value), math.sin(frame.gamma_value)
        pre = np.array([[cg, -sg, 0, 0], [sg, cg, 0, 0], [0, 0, 1, frame.b_value], [0, 0, 0, 1]])
        T = pre @ T
    return T


def frame_transforms(robot: Robot, q: np.ndarray) -> np.ndarray:
    """``ʷT_j`` for j = 0 (the base transform ʷT₀, the identity without one) … last frame: shape
    (…, n_frames + 1, 4, 4). Without a ``base`` in the robot file the world is frame 0."""
    batch, single = as_batch(q, robot.n)
    points = batch.shape[0]
    out = np.empty((points, len(robot.frames) + 1, 4, 4))
    out[:, 0] = robot.base_transform
    for frame in robot.frames:
        qj = batch[:, frame.j - 1] if frame.is_joint else None
        out[:, frame.j] = out[:, frame.ant] @ _local_transforms(frame, qj, points)
    return out[0] if single else out


def frame_transform(robot: Robot, q: np.ndarray, frame: int | None = None) -> np.ndarray:
    """``ʷT frame`` (default: the tool frame; ``0 T frame`` without a base), shape (…, 4, 4)."""
    j = robot.tool_frame if frame is None else check_frame(robot, frame)
    return frame_transforms(robot, q)[..., j, :, :]


def check_frame(robot: Robot, frame: int) -> int:
    if not 0 <= frame <= len(robot.frames):
        raise FswgenError(f"frame {frame} does not exist (frames are 0..{len(robot.frames)})")
    return frame


def row_paths(robot: Robot, q: np.ndarray) -> dict[int, np.ndarray]:
    """{j: 4 × 3 points}: the path from O_ant to O_j that frame j's row takes, ``ant T j =
    Rot(z, γ) Trans(z, b) Rot(x, α) Trans(x, d) Rot(z, θ) Trans(z, r)`` (thesis Table 2.1):
    O_ant, then b along z_ant, d along the common normal x_j' = Rot(z, γ) x_ant (perpendicular to
    z_ant and z_j), r along z_j to O_j; in the world frame (for drawing a robot's frames)."""
    T = frame_transforms(robot, np.asarray(q, float))
    out = {}
    for f in robot.frames:
        start, end = T[f.ant], T[f.j]
        along_b = start[:3, 3] + f.b_value * start[:3, 2]
        z = end[:3, 2]
        corner = end[:3, 3] - float(np.dot(end[:3, 3] - along_b, z)) * z  # where Trans(x, d) ends
        out[f.j] = np.array([start[:3, 3], along_b, corner, end[:3, 3]])
    return out


def chain(robot: Robot, frame: int) -> list[Frame]:
    """The frames from the base to ``frame``, base side first."""
    frames: list[Frame] = []
    j = frame
    while j != 0:
        f = robot.frame(j)
        frames.append(f)
        j = f.ant
    return frames[::-1]


def xyz_fixed_angles(R: np.ndarray) -> np.ndarray:
    """X-Y-Z fixed angles (γ, β, α) of a rotation R = Rz(α) Ry(β) Rx(γ) (eq. 2.19–2.21).

    Regular case cos β ≠ 0: β = atan2(−r31, +√(r11² + r21²)) ∈ (−π/2, π/2), α = atan2(r21, r11),
    γ = atan2(r32, r33). Singular case r31 = ∓1: β = ±π/2, α = 0, γ = ±atan2(r12, r22).
    Shape (…, 3, 3) → (…, 3).
    """
    R = np.asarray(R, dtype=float)
    r11, r21, r31 = R[..., 0, 0], R[..., 1, 0], R[..., 2, 0]
    cb = np.hypot(r11, r21)
    regular = cb > SINGULAR_BETA
    beta = np.where(regular, np.arctan2(-r31, cb), np.where(r31 < 0, np.pi / 2, -np.pi / 2))
    alpha = np.where(regular, np.arctan2(r21, r11), 0.0)
    gamma_regular = np.arctan2(R[..., 2, 1], R[..., 2, 2])
    gamma_singular = np.where(r31 < 0, 1.0, -1.0) * np.arctan2(R[..., 0, 1], R[..., 1, 1])
    gamma = np.where(regular, gamma_regular, gamma_singular)
    return np.stack([gamma, beta, alpha], axis=-1)


def rotation_xyz_fixed(angles: np.ndarray) -> np.ndarray:
    """R_XYZ(γ, β, α) = Rz(α) Ry(β) Rx(γ) (eq. 2.23). Shape (…, 3) → (…, 3, 3)."""
    angles = np.asarray(angles, dtype=float)
    g, b, a = angles[..., 0], angles[..., 1], angles[..., 2]
    cg, sg, cb, sb, ca, sa = np.cos(g), np.sin(g), np.cos(b), np.sin(b), np.cos(a), np.sin(a)
    R = np.empty((*angles.shape[:-1], 3, 3))
    R[..., 0, 0], R[..., 0, 1], R[..., 0, 2] = ca * cb, ca * sb * sg - sa * cg, ca * sb * cg + sa * sg
    R[..., 1, 0], R[..., 1, 1], R[..., 1, 2] = sa * cb, sa * sb * sg + ca * cg, sa * sb * cg - ca * sg
    R[..., 2, 0], R[..., 2, 1], R[..., 2, 2] = -sb, cb * sg, cb * cg
    return R


def pose_vector(T: np.ndarray) -> np.ndarray:
    """X = [Ptx, Pty, Ptz, γ, β, α] of a homogeneous transform (eq. 2.17–2.21)."""
    T = np.asarray(T, dtype=float)
    return np.concatenate([T[..., :3, 3], xyz_fixed_angles(T[..., :3, :3])], axis=-1)


def pose_matrix(X: np.ndarray) -> np.ndarray:
    """The homogeneous transform of X = [P, γ, β, α] (eq. 2.23)."""
    X = np.asarray(X, dtype=float)
    T = np.zeros((*X.shape[:-1], 4, 4))
    T[..., :3, :3] = rotation_xyz_fixed(X[..., 3:6])
    T[..., :3, 3] = X[..., :3]
    T[..., 3, 3] = 1.0
    return T


def direct_geometric_model(robot: Robot, q: np.ndarray, frame: int | None = None) -> np.ndarray:
    """DGM: X = [Ptx, Pty, Ptz, γ, β, α] of ``frame`` (default the tool) in the base frame."""
    return pose_vector(frame_transform(robot, q, frame))
