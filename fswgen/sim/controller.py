"""The KUKA-style cascaded joint controller of the simulator (thesis §5.6, eq. 5.58–5.81, Fig. 5.16–5.18).

Per joint, on the motor-side measurements θl, θ̇l:
    εv = Kp (qd − θl)                                 every 2 ms   (eq. 5.76)
    εa = Kv (εv + q̇d − θ̇l) + Ki ∫ (εv + q̇d − θ̇l) dt    every 0.5 ms (eq. 5.77)
    Γm = kt Ic,  Ic = Is + Iref,  Is = Ka εa,  Ka = kt⁻¹ N⁻ᵀ Me(qd)       (eq. 5.66–5.74)
    kt Iref = Γref = N⁻ᵀ [Me(qd) q̈d + H(qd, q̇d) + Ffe(q̇d)]               (eq. 5.64–5.65)
so that Γm = N⁻ᵀ [Me(qd)(q̈d + εa) + H(qd, q̇d) + Ffe(q̇d)] (eq. 5.84). With a rigid robot the
error obeys s³ + Kv s² + (Ki + Kv Kp) s + Ki Kp = 0 (eq. 5.80): :func:`gains_from_poles` places
its three roots.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fswgen.errors import FswgenError
from fswgen.evaluate import NumericModel
from fswgen.flexible import motor_current

DEFAULT_POLES = (-15.0, -50.0, -80.0)
"""rad/s: well below the KR500's lowest joint–motor mode (≈ 100 rad/s) and the 2 ms position loop."""


def gains_from_poles(poles: tuple[float, float, float]) -> tuple[float, float, float]:
    """(Kp, Kv, Ki) whose closed loop s³ + Kv s² + (Ki + Kv Kp) s + Ki Kp has these roots (eq. 5.80).

    With c(s) = s³ + c2 s² + c1 s + c0: Kv = c2 and Kp is a root of c2 Kp² − c1 Kp + c0 = 0
    (the larger, the stiffer position loop), Ki = c0 / Kp. Refuses poles that no real gains give.
    """
    coeffs = np.real(np.poly(np.array(poles, dtype=complex)))
    c2, c1, c0 = coeffs[1], coeffs[2], coeffs[3]
    if c2 <= 0 or c0 <= 0:
        raise FswgenError(f"controller poles {poles}: they must all be in the left half-plane")
    disc = c1 * c1 - 4 * c2 * c0
    if disc < 0:
        raise FswgenError(
            f"controller poles {poles}: no real gains place them (c1² < 4 c2 c0 in eq. 5.80); spread them further apart"
        )
    kp = (c1 + np.sqrt(disc)) / (2 * c2)
    return float(kp), float(c2), float(c0 / kp)


@dataclass
class CascadeController:
    """The discrete cascade of Fig. 5.18 for all joints, with its integrator state."""

    model: NumericModel
    poles: tuple[float, float, float] = DEFAULT_POLES
    position_period: float = 0.002
    velocity_period: float = 0.0005
    integral: np.ndarray = field(init=False)
    velocity_command: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        drives = self.model.robot.drives
        if drives is None:
            raise FswgenError(f"{self.model.robot.source}: drives: the controller needs the gear matrix and motors")
        self.kp, self.kv, self.ki = gains_from_poles(self.poles)
        self.N = drives.ratio_matrix()
        self.kt = np.asarray(drives.torque_constant)
        self.integral = np.zeros(self.model.n)
        self.velocity_command = np.zeros(self.model.n)

    def position_step(self, qd: np.ndarray, theta_l: np.ndarray) -> None:
        """εv = Kp (qd − θl), every 2 ms (eq. 5.76)."""
        self.velocity_command = self.kp * (np.asarray(qd) - np.asarray(theta_l))

    def velocity_step(self, q_d, qd_d, qdd_d, dtheta_l) -> tuple[np.ndarray, np.ndarray]:
        """(motor currents Ic, motor torques Γm) every 0.5 ms (eq. 5.77, 5.66–5.74)."""
        error = self.velocity_command + np.asarray(qd_d) - np.asarray(dtheta_l)
        self.integral = self.integral + error * self.velocity_period
        acceleration = self.kv * error + self.ki * self.integral
        current = self.current(q_d, qd_d, qdd_d, acceleration)
        return current, self.kt * current

    def current(self, q_d, qd_d, qdd_d, acceleration) -> np.ndarray:
        """Ic = Ka εa + Iref = kt⁻¹ N⁻ᵀ [Me(qd)(q̈d + εa) + H(qd, q̇d) + Ffe(q̇d)] (eq. 5.74, 5.84)."""
        Me = self.model.equivalent_inertia(q_d)
        torque = (
            Me @ (np.asarray(qdd_d) + acceleration) + self.model.bias(q_d, qd_d) + self.model.equivalent_friction(qd_d)
        )
        return motor_current(self.model.robot.drives, np.linalg.solve(self.N.T, torque))
