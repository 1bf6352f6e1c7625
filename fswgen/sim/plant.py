"""The flexible-joint robot as a plant to integrate (thesis §2.4, eq. 2.52–2.58; §5.6, Fig. 5.16).

State x = (q, q̇, θl, θ̇l): link positions and rates, and the motor positions seen through the
gears (θl = N⁻¹θ, eq. 2.57). With motor torques Γm and a wrench Fe that the tool exerts on its
environment (tool frame):

    Γ   = Kr (θl − q) + D (θ̇l − q̇)                                        (eq. 2.56)
    q̈   = M(q)⁻¹ (Γ − H(q, q̇) − Ffr(q̇) − T_extra(q) − Jᵀ(q) Fe)             (eq. 2.52)
    θ̈l  = N⁻¹ Ia⁻¹ (Γm − Ffm(N θ̇l) − N⁻ᵀ Γ)                                (eq. 2.53)

The right-hand side and the RK4 step are the compiled kernel of the robot's cell module
(:mod:`fswgen.sim.cell`), on the emitted numba code of the exact model (the plant is the truth, not
the simplified model). Integration: classical fixed-step RK4; :func:`Plant.stable_step` derives
the step from the highest natural frequency of the linearised joint–motor system.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from types import ModuleType

import numpy as np
from scipy.linalg import eigh

from fswgen.dynamics.numeric import NumericModel
from fswgen.errors import FswgenError
from fswgen.sim.cell import ContactData, PlantData, no_contact, plant_data


@dataclass
class Plant:
    """The flexible-joint robot of ``model`` (its robot file's drives and frictions) integrated by
    the kernel of ``cell``, the robot's compiled cell module (:func:`fswgen.sim.cell.load_cell`)."""

    model: NumericModel
    cell: ModuleType
    data: PlantData = field(init=False)
    contact: ContactData = field(init=False)

    def __post_init__(self) -> None:
        drives = self.model.robot.drives
        if drives is None:
            raise FswgenError(f"{self.model.robot.source}: drives: the simulator needs the flexible joints and motors")
        self.drives = drives
        self.data = plant_data(self.model.robot)
        self.contact = no_contact(self.model.robot)
        self.N = self.data.gear
        self.n = self.model.n

    def with_stiffness(self, scale: float) -> Plant:
        """The same robot and kernel with every joint's stiffness Kr and damping D scaled (the
        robustness checks of the force loop); the kernel reads them from the plant data."""
        d = self.drives
        drives = dataclasses.replace(
            d, stiffness=tuple(scale * k for k in d.stiffness), damping=tuple(scale * c for c in d.damping)
        )
        symbolic = self.model.model
        robot = dataclasses.replace(symbolic.robot, drives=drives)
        return Plant(NumericModel(dataclasses.replace(symbolic, robot=robot)), self.cell)

    def inertia(self, q: np.ndarray) -> np.ndarray:
        return self.cell.M(np.asarray(q, dtype=float))

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return self.cell.H(np.asarray(q, dtype=float), np.asarray(qd, dtype=float))

    def step(
        self,
        x: np.ndarray,
        h: float,
        motor_torque: np.ndarray,
        wrench: np.ndarray | None = None,
        motors_held: bool = False,
    ) -> np.ndarray:
        """One classical Runge–Kutta 4 step with the inputs held over the step."""
        fe = np.zeros(6) if wrench is None else np.asarray(wrench, dtype=float)
        x = np.asarray(x, dtype=float)
        torque = np.asarray(motor_torque, float)
        return self.cell.rk4_step(self.data, self.contact, x, 0.0, float(h), torque, fe, motors_held)

    def natural_frequencies(self, q: np.ndarray) -> np.ndarray:
        """Undamped frequencies (rad/s) of the joint–motor system linearised at q (gravity aside)."""
        n = self.n
        K = np.diag(self.drives.stiffness)
        stiffness = np.block([[K, -K], [-K, K]])
        inertia = np.block(
            [
                [self.inertia(q), np.zeros((n, n))],
                [np.zeros((n, n)), self.data.rotor_inertia],
            ]
        )
        values = eigh(stiffness, inertia, eigvals_only=True)
        return np.sqrt(np.clip(values, 0.0, None))

    def stable_step(self, q: np.ndarray, fraction: float = 0.05) -> float:
        """h = fraction × the shortest natural period: RK4 is then accurate to ≪ 1e-6 per period."""
        return fraction * 2 * np.pi / float(self.natural_frequencies(q).max())

    def contact_step(self, q: np.ndarray, stiffness: float, damping: float, fraction: float = 0.05) -> float:
        """The RK4 step a vertical contact of this stiffness and damping needs at the tool: with
        m the link-side mass the tool's z sees (1 / (aᵀ M⁻¹ a), a = J_tᵀ Rᵀ z0), the smaller of
        ``fraction`` of the period of √(k/m) and 1/λ for the damping pole λ = c/m."""
        from fswgen.kinematics.transforms import frame_transform
        from fswgen.observer import tool_jacobian

        robot = self.model.robot
        R = frame_transform(robot, q)[:3, :3]
        a = np.concatenate([R[2], np.zeros(3)]) @ tool_jacobian(robot, q)
        mass = 1.0 / float(a @ np.linalg.solve(self.inertia(q), a))
        steps = [np.inf]
        if stiffness > 0:
            steps.append(fraction * 2 * np.pi / np.sqrt(stiffness / mass))
        if damping > 0:
            steps.append(mass / damping)
        return float(min(steps))

    def energy(self, x: np.ndarray) -> float:
        """Kinetic (links and rotors) + elastic + gravitational energy, from the robot file's standard
        parameters (independent of the model IR): conserved without friction, damping and inputs."""
        from fswgen.kinematics.transforms import frame_transforms

        n = self.n
        q, qd, th, thd = x[:n], x[n : 2 * n], x[2 * n : 3 * n], x[3 * n :]
        kinetic = 0.5 * qd @ (self.inertia(q) @ qd)
        rotor = 0.5 * thd @ (self.data.rotor_inertia @ thd)
        elastic = 0.5 * (th - q) @ (np.asarray(self.drives.stiffness) * (th - q))
        T = frame_transforms(self.model.robot, q)
        g = self.model.robot.world_gravity  # the transforms are world poses
        potential = 0.0
        for body in self.model.robot.inertia:
            R, p = T[body.j, :3, :3], T[body.j, :3, 3]
            potential -= g @ (body.M * p + R @ body.first_moment())
        return float(kinetic + rotor + elastic + potential)
