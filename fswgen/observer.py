"""The discrete deflection / force observer (thesis §3.6, §4.4, Fig. 3.23, 4.8; eq. 3.48, 4.21–4.23).

The thesis uses the nonlinear high-gain observer of Qin, Léonard and Abba (an Euler discretisation
of a continuous high-gain observer at 1.2 ms) without publishing its equations; this is our
implementation of that scheme:

- link-position measurement from the motor side: y = θl − Kr⁻¹ Γ̂ with
  Γ̂ = Nᵀ (kt I − Ffm(N θ̇l)) (eq. 4.21–4.23; the rotor term Ia θ̈ is neglected: at FSW speeds
  θ̈l is ≈ 0, and a difference of 12 ms encoder samples would only add noise);
- per joint the states z1 = q, z2 = q̇, z3 = w (the acceleration caused by the unknown external
  torque, modelled as constant); with e = y − z1:
  ż1 = z2 + l1 e,  ż2 = Ms(z1)⁻¹ (Γ̂ − Hs(z1, z2) − Ffr(z2)) + z3 + l2 e,  ż3 = l3 e,
  l1 = 3ω0, l2 = 3ω0², l3 = ω0³ (all three error poles at −ω0);
- Euler at Ts = 1.2 ms; the 12 ms measurements are interpolated linearly to the observer rate;
- outputs q̂ = z1, q̂̇ = z2 and the wrench on the tool in the tool frame,
  F̂ = J_t(q̂)⁻ᵀ Ms(q̂) z3 (eq. 3.48 with Ms for M): z3 ≈ −M⁻¹ J_tᵀ Fe, Fe = −F the wrench the tool
  exerts on the environment, J_t the Jacobian that maps tool-frame wrenches (τ = J_tᵀ F).

``model`` is the simplified model (default of ``fswgen simulate --observer simplified``) or the
exact one (``--observer full``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fswgen.evaluate import NumericModel
from fswgen.flexible import motor_friction
from fswgen.kinematics import frame_transform, jacobian

DEFAULT_BANDWIDTH = 60.0  # rad/s: ω0 Ts = 0.07 at 1.2 ms, well inside Euler's stability region


@dataclass(frozen=True)
class ObserverResult:
    t: np.ndarray
    q: np.ndarray  # q̂
    qd: np.ndarray  # q̂̇
    wrench: np.ndarray  # wrench on the tool, tool frame (P, 6)
    tool: np.ndarray  # tool position from q̂ (P, 3)


def tool_jacobian(robot, q: np.ndarray) -> np.ndarray:
    """J_t with τ = J_tᵀ F for a wrench F = [f; m] in the tool frame."""
    R = frame_transform(robot, q)[:3, :3]
    J = jacobian(robot, q)
    return np.vstack([R.T @ J[:3], R.T @ J[3:]])


def observe(
    model: NumericModel,
    t: np.ndarray,
    theta_l: np.ndarray,
    current: np.ndarray,
    period: float = 0.0012,
    bandwidth: float = DEFAULT_BANDWIDTH,
) -> ObserverResult:
    """Run the observer over a 12 ms log (θl, I); outputs at the log's instants."""
    robot = model.robot
    drives = robot.drives
    n = robot.n
    N = drives.ratio_matrix()
    K = np.asarray(drives.stiffness)
    kt = np.asarray(drives.torque_constant)
    l1, l2, l3 = 3 * bandwidth, 3 * bandwidth**2, bandwidth**3
    theta_rate = np.gradient(theta_l, t, axis=0)
    times = np.arange(t[0], t[-1] + 1e-12, period)
    z1, z2, z3 = theta_l[0].copy(), np.zeros(n), np.zeros(n)
    out_q, out_qd, out_w = [], [], []
    log_index = 0
    for k, tk in enumerate(times):
        th = np.array([np.interp(tk, t, theta_l[:, j]) for j in range(n)])
        dth = np.array([np.interp(tk, t, theta_rate[:, j]) for j in range(n)])
        cur = np.array([np.interp(tk, t, current[:, j]) for j in range(n)])
        gamma = N.T @ (kt * cur - motor_friction(drives, N @ dth))
        y = th - gamma / K
        e = y - z1
        accel = np.linalg.solve(
            model.inertia_matrix(z1), gamma - model.bias(z1, z2) - model.friction(z2) - model.extra_torques(z1)
        )
        while log_index < len(t) and t[log_index] <= tk + 0.5 * period:
            out_q.append(z1.copy())
            out_qd.append(z2.copy())
            out_w.append(z3.copy())
            log_index += 1
        if k == len(times) - 1:
            break
        z1, z2, z3 = z1 + period * (z2 + l1 * e), z2 + period * (accel + z3 + l2 * e), z3 + period * (l3 * e)
    while len(out_q) < len(t):
        out_q.append(z1.copy())
        out_qd.append(z2.copy())
        out_w.append(z3.copy())
    q_hat = np.array(out_q)
    wrench = np.array(
        [
            np.linalg.solve(tool_jacobian(robot, q).T, model.inertia_matrix(q) @ w)
            for q, w in zip(q_hat, out_w, strict=True)
        ]
    )
    tool = frame_transform(robot, q_hat)[:, :3, 3]
    return ObserverResult(t, q_hat, np.array(out_qd), wrench, tool)
