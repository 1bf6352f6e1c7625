"""Jacobians and the inverse kinematic models in modified DH (thesis §2.3).

The geometric Jacobian (eq. 2.43–2.46), rows [v; ω] of the frame origin in the base frame, so
``twist = J(q) q̇``; J̇q̇ (eq. 2.47); the analytic Jacobian of X = [P, γ, β, α] (eq. 2.45); the
inverse kinematic models (eq. 2.48–2.49). Numeric functions accept one configuration ``q`` of
shape (n,) or many of shape (P, n) and return arrays with the same leading shape.
"""

from __future__ import annotations

import numpy as np

from fswgen.errors import FswgenError, SingularConfigurationError
from fswgen.kinematics.transforms import (
    SINGULAR_RATIO,
    as_batch,
    chain,
    check_frame,
    direct_geometric_model,
    frame_transforms,
)
from fswgen.robot.description import Robot


def cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """u × v along the last axis (3-vectors, batched): numpy's ``np.cross`` costs ~20 µs a call in
    axis handling, which the trajectories' point-by-point kinematics paid thousands of times."""
    u, v = np.asarray(u), np.asarray(v)
    out = np.empty(np.broadcast_shapes(u.shape, v.shape))
    out[..., 0] = u[..., 1] * v[..., 2] - u[..., 2] * v[..., 1]
    out[..., 1] = u[..., 2] * v[..., 0] - u[..., 0] * v[..., 2]
    out[..., 2] = u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    return out


def jacobian(robot: Robot, q: np.ndarray, frame: int | None = None) -> np.ndarray:
    """Geometric Jacobian (6 × n) of ``frame``'s origin in the base frame (eq. 2.43–2.46).

    Column j: revolute ε[z_j × (P − O_j); z_j], prismatic ε[z_j; 0], ε the joint's slope (±1).
    """
    target = robot.tool_frame if frame is None else check_frame(robot, frame)
    batch, single = as_batch(q, robot.n)
    T = frame_transforms(robot, batch)
    P = T[:, target, :3, 3]
    J = np.zeros((batch.shape[0], 6, robot.n))
    for f in chain(robot, target):
        if not f.is_joint:
            continue
        z = T[:, f.j, :3, 2]
        col = f.j - 1
        if f.sigma == 0:
            J[:, :3, col] = f.slope * cross(z, P - T[:, f.j, :3, 3])
            J[:, 3:, col] = f.slope * z
        else:
            J[:, :3, col] = f.slope * z
    return J[0] if single else J


def jacobian_dot_qd(robot: Robot, q: np.ndarray, qd: np.ndarray, frame: int | None = None) -> np.ndarray:
    """J̇(q, q̇) q̇: the frame origin's acceleration [a; ω̇] with q̈ = 0 (eq. 2.47).

    Recursive velocity/acceleration propagation along the chain, in the base frame.
    """
    target = robot.tool_frame if frame is None else check_frame(robot, frame)
    batch, single = as_batch(q, robot.n)
    rates, _ = as_batch(qd, robot.n, "qd")
    if rates.shape != batch.shape:
        raise FswgenError(f"q and qd shapes differ: {batch.shape} and {rates.shape}")
    T = frame_transforms(robot, batch)
    points = batch.shape[0]
    w = np.zeros((points, 3))
    dw = np.zeros((points, 3))
    a = np.zeros((points, 3))
    origin = np.zeros((points, 3))
    for f in chain(robot, target):
        o = T[:, f.j, :3, 3]
        p = o - origin
        a = a + cross(dw, p) + cross(w, cross(w, p))
        if f.is_joint:
            axis_rate = f.slope * rates[:, f.j - 1, None] * T[:, f.j, :3, 2]
            if f.sigma == 0:
                dw = dw + cross(w, axis_rate)
                w = w + axis_rate
            else:
                a = a + 2.0 * cross(w, axis_rate)
        origin = o
    out = np.concatenate([a, dw], axis=-1)
    return out[0] if single else out


def angle_rate_matrix(angles: np.ndarray) -> np.ndarray:
    """E(γ, β, α) with ω = E [γ̇, β̇, α̇] for X-Y-Z fixed angles (singular at cos β = 0)."""
    angles = np.asarray(angles, dtype=float)
    b, a = angles[..., 1], angles[..., 2]
    E = np.zeros((*angles.shape[:-1], 3, 3))
    E[..., 0, 0], E[..., 1, 0], E[..., 2, 0] = np.cos(a) * np.cos(b), np.sin(a) * np.cos(b), -np.sin(b)
    E[..., 0, 1], E[..., 1, 1] = -np.sin(a), np.cos(a)
    E[..., 2, 2] = 1.0
    return E


def analytic_jacobian(robot: Robot, q: np.ndarray, frame: int | None = None) -> np.ndarray:
    """J_ij = ∂X_i/∂q_j for X = [P, γ, β, α] (eq. 2.45); refuses cos β = 0."""
    J = jacobian(robot, q, frame)
    X = direct_geometric_model(robot, q, frame)
    E = angle_rate_matrix(X[..., 3:])
    if np.any(np.abs(np.cos(X[..., 4])) < 1e-9):
        raise SingularConfigurationError("X-Y-Z fixed angles are singular at beta = +-pi/2")
    out = J.copy()
    out[..., 3:, :] = np.linalg.solve(E, J[..., 3:, :])
    return out


def singular(J: np.ndarray) -> np.ndarray:
    """Per configuration of a (batched) Jacobian (…, 6, n): J loses rank, σ_min/σ_max ≤
    SINGULAR_RATIO over its min(6, n) singular values, where the inverse kinematic model is
    undefined (n < 6: the joints' own directions; n > 6, a redundant arm: the task's six)."""
    sigma = np.linalg.svd(J, compute_uv=False)
    return sigma[..., -1] <= SINGULAR_RATIO * sigma[..., 0]


def joint_offset(J: np.ndarray, twist: np.ndarray) -> np.ndarray:
    """The joint offset of a small Cartesian one, J⁻¹ twist to first order (eq. 2.48): for a
    redundant arm (n > 6, e.g. on a linear track) the minimum-norm one J⁺ twist, for n < 6 the
    least-squares one. No singularity check (the caller's corrections are millimetres at poses
    it has checked)."""
    if J.shape[0] == J.shape[1]:
        return np.linalg.solve(J, twist)
    solution, *_ = np.linalg.lstsq(J, twist, rcond=None)
    return solution


def _solve_jacobian(J: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """J⁻¹ rhs: the solution for n = 6, the least-squares one for n < 6 (exact when rhs is
    feasible) and the minimum-norm one for a redundant arm, n > 6 (J⁺ rhs, no motion in J's null
    space)."""
    if singular(J):
        sigma = np.linalg.svd(J, compute_uv=False)
        ratio = sigma[-1] / sigma[0] if sigma[0] > 0 else 0.0
        raise SingularConfigurationError(
            f"singular configuration: sigma_min/sigma_max of J = {ratio:.3g} "
            f"<= {SINGULAR_RATIO:g}; the inverse kinematic model is undefined here"
        )
    return joint_offset(J, rhs)


def inverse_kinematic_velocity(robot: Robot, q: np.ndarray, twist: np.ndarray, frame: int | None = None) -> np.ndarray:
    """q̇ = J(q)⁻¹ Ẋ (eq. 2.48), Ẋ = [v; ω] of the frame in the base frame.

    Raises SingularConfigurationError at singular configurations. For n < 6 the least-squares
    solution is returned (exact when the twist is feasible), for n > 6 the minimum-norm one.
    """
    J = jacobian(robot, np.asarray(q, dtype=float), frame)
    if J.ndim != 2:
        raise FswgenError("inverse_kinematic_velocity takes one configuration")
    return _solve_jacobian(J, np.asarray(twist, dtype=float))


def inverse_kinematic_acceleration(
    robot: Robot, q: np.ndarray, qd: np.ndarray, accel: np.ndarray, frame: int | None = None
) -> np.ndarray:
    """q̈ = J(q)⁻¹ (Ẍ − J̇q̇) (eq. 2.49), Ẍ = [a; ω̇] of the frame in the base frame."""
    J = jacobian(robot, np.asarray(q, dtype=float), frame)
    if J.ndim != 2:
        raise FswgenError("inverse_kinematic_acceleration takes one configuration")
    rhs = np.asarray(accel, dtype=float) - jacobian_dot_qd(robot, q, qd, frame)
    return _solve_jacobian(J, rhs)
