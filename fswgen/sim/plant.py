"""The flexible-joint robot as a plant to integrate (thesis §2.4, eq. 2.52–2.58; §5.6, Fig. 5.16).

State x = (q, q̇, θl, θ̇l): link positions and rates, and the motor positions seen through the
gears (θl = N⁻¹θ, eq. 2.57). With motor torques Γm and a wrench Fe that the tool exerts on its
environment (tool frame):

    Γ   = Kr (θl − q) + D (θ̇l − q̇)                                        (eq. 2.56)
    q̈   = M(q)⁻¹ (Γ − H(q, q̇) − Ffr(q̇) − T_extra(q) − Jᵀ(q) Fe)             (eq. 2.52)
    θ̈l  = N⁻¹ Ia⁻¹ (Γm − Ffm(N θ̇l) − N⁻ᵀ Γ)                                (eq. 2.53)

M and H come from the emitted numba module of the exact model (the plant is the truth, not the
simplified model). Integration: classical fixed-step RK4; :func:`stable_step` derives the step
from the highest natural frequency of the linearised joint–motor system.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.linalg import eigh

from fswgen.errors import FswgenError
from fswgen.evaluate import NumericModel, external_wrench_torque
from fswgen.flexible import joint_torque, motor_friction


@dataclass
class Plant:
    """Right-hand side of the flexible-joint robot; ``inertia`` and ``bias`` may be emitted code."""

    model: NumericModel
    inertia: Callable[[np.ndarray], np.ndarray]
    bias: Callable[[np.ndarray, np.ndarray], np.ndarray]
    wrench_torque: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None  # Jᵀ(q) Fe, e.g. emitted JtF

    def __post_init__(self) -> None:
        drives = self.model.robot.drives
        if drives is None:
            raise FswgenError(f"{self.model.robot.source}: drives: the simulator needs the flexible joints and motors")
        self.drives = drives
        self.N = drives.ratio_matrix()
        self.Ia = np.asarray(drives.rotor_inertia)
        self.n = self.model.n

    @classmethod
    def from_model(cls, model: NumericModel) -> Plant:
        return cls(model, model.inertia_matrix, model.bias)

    def derivative(
        self, x: np.ndarray, motor_torque: np.ndarray, wrench: np.ndarray | None = None, motors_held: bool = False
    ) -> np.ndarray:
        """ẋ; with ``motors_held`` the motor side is kinematically fixed (θ̇l = θ̈l = 0)."""
        n = self.n
        q, qd, th, thd = x[:n], x[n : 2 * n], x[2 * n : 3 * n], x[3 * n :]
        gamma = joint_torque(self.drives, th, q, thd, qd)
        rhs = gamma - np.asarray(self.bias(q, qd)).ravel() - self.model.friction(qd) - self.model.extra_torques(q)
        if wrench is not None:
            if self.wrench_torque is not None:
                rhs = rhs - np.asarray(self.wrench_torque(q, np.asarray(wrench, dtype=float))).ravel()
            else:
                rhs = rhs - external_wrench_torque(self.model.robot, q, wrench)
        qdd = np.linalg.solve(np.asarray(self.inertia(q)).reshape(n, n), rhs)
        if motors_held:
            return np.concatenate([qd, qdd, np.zeros(2 * n)])
        motor = motor_torque - motor_friction(self.drives, self.N @ thd) - np.linalg.solve(self.N.T, gamma)
        thdd = np.linalg.solve(self.N, motor / self.Ia)
        return np.concatenate([qd, qdd, thd, thdd])

    def step(
        self,
        x: np.ndarray,
        h: float,
        motor_torque: np.ndarray,
        wrench: np.ndarray | None = None,
        motors_held: bool = False,
    ) -> np.ndarray:
        """One classical Runge–Kutta 4 step with the inputs held over the step."""
        k1 = self.derivative(x, motor_torque, wrench, motors_held)
        k2 = self.derivative(x + 0.5 * h * k1, motor_torque, wrench, motors_held)
        k3 = self.derivative(x + 0.5 * h * k2, motor_torque, wrench, motors_held)
        k4 = self.derivative(x + h * k3, motor_torque, wrench, motors_held)
        return x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)

    def natural_frequencies(self, q: np.ndarray) -> np.ndarray:
        """Undamped frequencies (rad/s) of the joint–motor system linearised at q (gravity aside)."""
        n = self.n
        K = np.diag(self.drives.stiffness)
        stiffness = np.block([[K, -K], [-K, K]])
        inertia = np.block(
            [
                [self.inertia(q).reshape(n, n), np.zeros((n, n))],
                [np.zeros((n, n)), self.N.T @ np.diag(self.Ia) @ self.N],
            ]
        )
        values = eigh(stiffness, inertia, eigvals_only=True)
        return np.sqrt(np.clip(values, 0.0, None))

    def stable_step(self, q: np.ndarray, fraction: float = 0.05) -> float:
        """h = fraction × the shortest natural period: RK4 is then accurate to ≪ 1e-6 per period."""
        return fraction * 2 * np.pi / float(self.natural_frequencies(q).max())

    def energy(self, x: np.ndarray) -> float:
        """Kinetic (links and rotors) + elastic + gravitational energy, from the robot file's standard
        parameters (independent of the model IR): conserved without friction, damping and inputs."""
        from fswgen.kinematics import frame_transforms

        n = self.n
        q, qd, th, thd = x[:n], x[n : 2 * n], x[2 * n : 3 * n], x[3 * n :]
        kinetic = 0.5 * qd @ (self.inertia(q).reshape(n, n) @ qd)
        rotor = 0.5 * thd @ (self.N.T @ np.diag(self.Ia) @ self.N @ thd)
        elastic = 0.5 * (th - q) @ (np.asarray(self.drives.stiffness) * (th - q))
        T = frame_transforms(self.model.robot, q)
        g = np.array(self.model.robot.gravity)
        potential = 0.0
        for body in self.model.robot.inertia:
            R, p = T[body.j, :3, :3], T[body.j, :3, 3]
            potential -= g @ (body.M * p + R @ body.first_moment())
        return float(kinetic + rotor + elastic + potential)
