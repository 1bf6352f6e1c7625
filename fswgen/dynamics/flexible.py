"""Flexible-joint robot with coupled gears and motors (thesis §2.4, eq. 2.52–2.58, 5.62–5.63).

Link side (eq. 2.52):  M(q) q̈ + H(q, q̇) + Ffr(q̇) + T_extra(q) + Jᵀ(q) Fe = Γ
Joint (eq. 2.56):      Γ = Kr (θl − q) + D (θ̇l − q̇)          (D: optional joint damping)
Motor side (eq. 2.53): Ia θ̈ + Ffm(θ̇) + N⁻ᵀ Γ = Γm = kt I,  θ = N θl  (eq. 2.57)
Deflection (eq. 2.58): q̃ = N⁻¹ θ − q

N⁻ᵀ follows from the power balance of the gearbox (θ̇ᵀ τ_in = θ̇lᵀ Γ). With a rigid joint (θl = q)
the two sides combine into Nᵀ Γm = Me q̈ + H + Ffe with Me = M + NᵀIaN (eq. 5.62) and
Ffe = Ffr + Nᵀ Ffm(N q̇) (eq. 5.63). Fe is the wrench the tool exerts on its environment,
in the tool frame, so that Jᵀ Fe is the torque the joints spend on it.
"""

from __future__ import annotations

import numpy as np

from fswgen.dynamics.numeric import NumericModel, external_wrench_torque
from fswgen.errors import FswgenError
from fswgen.robot.description import Drives


def _drives(model: NumericModel) -> Drives:
    if model.robot.drives is None:
        raise FswgenError(f"robot {model.robot.name} has no 'drives' section (flexible joints and motors)")
    return model.robot.drives


def joint_torque(drives: Drives, theta_l, q, dtheta_l=None, dq=None) -> np.ndarray:
    """Γ = Kr (θl − q) + D (θ̇l − q̇) (eq. 2.56)."""
    out = np.asarray(drives.stiffness) * (np.asarray(theta_l, dtype=float) - np.asarray(q, dtype=float))
    if dtheta_l is not None and dq is not None:
        out = out + np.asarray(drives.damping) * (np.asarray(dtheta_l, dtype=float) - np.asarray(dq, dtype=float))
    return out


def motor_friction(drives: Drives, dtheta) -> np.ndarray:
    """Ffm(θ̇) = Fcm sign(θ̇) + Fvm θ̇, motor side."""
    Fc = np.array([f.Fc for f in drives.friction])
    Fv = np.array([f.Fv for f in drives.friction])
    dtheta = np.asarray(dtheta, dtype=float)
    return Fc * np.sign(dtheta) + Fv * dtheta


def motor_torque(drives: Drives, ddtheta_l, dtheta_l, gamma) -> np.ndarray:
    """Γm = Ia N θ̈l + Ffm(N θ̇l) + N⁻ᵀ Γ (eq. 2.53 with θ = N θl)."""
    N = drives.ratio_matrix()
    Ia = np.asarray(drives.rotor_inertia)
    return (
        Ia * (N @ np.asarray(ddtheta_l, dtype=float))
        + motor_friction(drives, N @ np.asarray(dtheta_l))
        + np.linalg.solve(N.T, np.asarray(gamma, dtype=float))
    )


def deflection(drives: Drives, theta, q) -> np.ndarray:
    """q̃ = N⁻¹ θ − q (eq. 2.58), θ the motor angles."""
    return np.linalg.solve(drives.ratio_matrix(), np.asarray(theta, dtype=float)) - np.asarray(q, dtype=float)


def link_acceleration(model: NumericModel, q, qd, gamma, wrench_tool=None) -> np.ndarray:
    """Forward dynamics of the link side: q̈ = M⁻¹ (Γ − H − Ffr − T_extra − Jᵀ Fe) (eq. 2.52)."""
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)
    rhs = np.asarray(gamma, dtype=float) - model.bias(q, qd) - model.friction(qd) - model.extra_torques(q)
    if wrench_tool is not None:
        rhs = rhs - external_wrench_torque(model.robot, q, wrench_tool)
    return np.linalg.solve(model.inertia_matrix(q), rhs)


def motor_acceleration(model: NumericModel, dtheta_l, gamma, motor_torque_value) -> np.ndarray:
    """θ̈l from the motor equation: N⁻¹ Ia⁻¹ (Γm − Ffm(N θ̇l) − N⁻ᵀ Γ) (eq. 2.53)."""
    drives = _drives(model)
    N = drives.ratio_matrix()
    rhs = (
        np.asarray(motor_torque_value, dtype=float)
        - motor_friction(drives, N @ np.asarray(dtheta_l, dtype=float))
        - np.linalg.solve(N.T, np.asarray(gamma, dtype=float))
    )
    return np.linalg.solve(N, rhs / np.asarray(drives.rotor_inertia))
