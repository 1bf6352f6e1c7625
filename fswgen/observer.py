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

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from fswgen.dynamics.flexible import motor_friction
from fswgen.dynamics.numeric import NumericModel
from fswgen.kinematics.jacobians import jacobian
from fswgen.kinematics.transforms import frame_transform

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


class _InterpolatingObserver(ABC):
    """Fed every 12 ms, stepping at ``period`` in between (Fig. 4.8): between two measurements the
    inputs are interpolated linearly, so the estimate at a measurement instant uses that measurement
    and the previous one; θ̇l is their difference quotient (a real 12 ms log has no θ̇l)."""

    period: float
    _last: tuple[float, np.ndarray, np.ndarray] | None = None

    @abstractmethod
    def _step(self, theta_l: np.ndarray, dtheta_l: np.ndarray, current: np.ndarray, h: float) -> None:
        """One Euler step of length h with the (interpolated) measurements at its start."""

    @abstractmethod
    def inertia(self, q: np.ndarray) -> np.ndarray:
        """The observer's inertia matrix (Ms, or M with ``--observer full``)."""

    def wrench(self) -> np.ndarray:
        """F̂ on the tool, tool frame, now."""
        return self.wrench_at(self.z1, self.z3)

    def wrench_at(self, q_hat: np.ndarray, z3: np.ndarray) -> np.ndarray:
        """F̂ on the tool, tool frame: J_t(q̂)⁻ᵀ Ms(q̂) z3 (eq. 3.48)."""
        return np.linalg.solve(tool_jacobian(self.robot, q_hat).T, self.inertia(q_hat) @ z3)

    def update(self, t: float, theta_l: np.ndarray, current: np.ndarray) -> None:
        """Feed one measurement; steps the observer from the previous measurement up to ``t``."""
        theta_l, current = np.asarray(theta_l, dtype=float), np.asarray(current, dtype=float)
        if self._last is None:
            self._last = (t, theta_l, current)
            return
        t0, th0, cur0 = self._last
        rate = (theta_l - th0) / (t - t0)
        steps = max(1, round((t - t0) / self.period))
        h = (t - t0) / steps
        for k in range(steps):
            s = k / steps
            self._step(th0 + s * (theta_l - th0), rate, cur0 + s * (current - cur0), h)
        self._last = (t, theta_l, current)


class DeflectionObserver(_InterpolatingObserver):
    """The observer in numpy on a :class:`NumericModel`: the readable reference of the emitted one."""

    def __init__(
        self, model: NumericModel, theta_l: np.ndarray, period: float = 0.0012, bandwidth: float = DEFAULT_BANDWIDTH
    ) -> None:
        self.model = model
        self.robot = model.robot
        drives = model.robot.drives
        self.drives = drives
        self.N = drives.ratio_matrix()
        self.K = np.asarray(drives.stiffness)
        self.kt = np.asarray(drives.torque_constant)
        self.period = period
        self.gains = (3 * bandwidth, 3 * bandwidth**2, bandwidth**3)
        self.z1 = np.array(theta_l, dtype=float)
        self.z2 = np.zeros_like(self.z1)
        self.z3 = np.zeros_like(self.z1)

    def measurement(self, theta_l: np.ndarray, dtheta_l: np.ndarray, current: np.ndarray) -> np.ndarray:
        """y = θl − Kr⁻¹ Γ̂, Γ̂ = Nᵀ (kt I − Ffm(N θ̇l)) (eq. 4.21–4.23)."""
        gamma = self.N.T @ (self.kt * current - motor_friction(self.drives, self.N @ dtheta_l))
        return theta_l - gamma / self.K, gamma

    def _step(self, theta_l: np.ndarray, dtheta_l: np.ndarray, current: np.ndarray, h: float) -> None:
        l1, l2, l3 = self.gains
        m = self.model
        y, gamma = self.measurement(theta_l, dtheta_l, current)
        e = y - self.z1
        accel = np.linalg.solve(
            m.inertia_matrix(self.z1),
            gamma - m.bias(self.z1, self.z2) - m.friction(self.z2) - m.extra_torques(self.z1),
        )
        self.z1, self.z2, self.z3 = (
            self.z1 + h * (self.z2 + l1 * e),
            self.z2 + h * (accel + self.z3 + l2 * e),
            self.z3 + h * (l3 * e),
        )

    def inertia(self, q: np.ndarray) -> np.ndarray:
        return self.model.inertia_matrix(q)


class EmittedObserver(_InterpolatingObserver):
    """The emitted numba observer (``observer_init`` / ``observer_step`` of a generated module),
    as the simulator runs it; on Ms, Hs when the module was emitted with a simplification."""

    def __init__(
        self, module, robot, theta_l: np.ndarray, period: float = 0.0012, bandwidth: float = DEFAULT_BANDWIDTH
    ) -> None:
        self.module = module
        self.robot = robot
        self.n = robot.n
        self.period = period
        self.simplified = hasattr(module, "Ms")
        self.state = module.observer_init(np.asarray(theta_l, dtype=float), float(bandwidth), float(period))

    @property
    def z1(self) -> np.ndarray:
        return self.state[: self.n]

    @property
    def z2(self) -> np.ndarray:
        return self.state[self.n : 2 * self.n]

    @property
    def z3(self) -> np.ndarray:
        return self.state[2 * self.n : 3 * self.n]

    def _step(self, theta_l: np.ndarray, dtheta_l: np.ndarray, current: np.ndarray, h: float) -> None:
        self.state[3 * self.n + 3] = h
        self.module.observer_step(self.state, theta_l, dtheta_l, current)

    def inertia(self, q: np.ndarray) -> np.ndarray:
        return (self.module.Ms if self.simplified else self.module.M)(np.asarray(q, dtype=float))


def observe(
    observer: DeflectionObserver | EmittedObserver,
    t: np.ndarray,
    theta_l: np.ndarray,
    current: np.ndarray,
) -> ObserverResult:
    """Run an observer over a 12 ms log (θl, I); estimates at the log's instants."""
    q, qd, wrench = [], [], []
    for k in range(len(t)):
        observer.update(float(t[k]), theta_l[k], current[k])
        q.append(observer.z1.copy())
        qd.append(observer.z2.copy())
        wrench.append(observer.wrench())
    q_hat = np.array(q)
    return ObserverResult(t, q_hat, np.array(qd), np.array(wrench), frame_transform(observer.robot, q_hat)[:, :3, 3])
