"""The flexible-joint plant: energy conservation and the static deflection under a wrench."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
from pinocchio_reference import pinocchio_model
from scipy.optimize import fsolve

from fswgen.dynamics.numeric import NumericModel
from fswgen.robot.description import Drives, Friction
from fswgen.sim.plant import Plant


def _conservative(robot):
    """The KR500 without friction, joint damping, motor friction and the compensator."""
    d = robot.drives
    drives = Drives(
        d.ratio,
        d.rotor_inertia,
        d.stiffness,
        tuple(0.0 for _ in d.damping),
        d.torque_constant,
        tuple(Friction() for _ in d.friction),
    )
    return dataclasses.replace(
        robot, drives=drives, friction=tuple(Friction() for _ in robot.friction), joint_torques={}
    )


def test_energy_is_conserved_without_losses(models, kr500_cell):
    model = models["kr500_2mt"]
    robot = _conservative(model.robot)
    numeric = NumericModel(dataclasses.replace(model, robot=robot))
    plant = Plant(numeric, kr500_cell)
    n = robot.n
    q0 = np.radians([10, -80, 95, 20, 35, -40])
    x = np.concatenate([q0, 0.3 * np.ones(n), q0 + 1e-4, -0.2 * np.ones(n)])
    h = plant.stable_step(q0)
    assert 1e-5 < h < 1e-3
    e0 = plant.energy(x)
    scale = abs(e0) + 0.5 * 0.3**2 * np.trace(numeric.inertia_matrix(q0))

    def drift(step: float) -> float:
        state, energies = x.copy(), []
        for _ in range(round(0.5 / step)):
            state = plant.step(state, step, np.zeros(n))
            energies.append(plant.energy(state))
        return float(np.max(np.abs(np.array(energies) - e0))) / scale

    coarse, fine = drift(h), drift(h / 2)
    assert coarse <= 2e-6, coarse  # the simulator's step keeps the energy to a few parts per million
    assert fine <= coarse / 10, (coarse, fine)  # and the error is RK4's: 2⁴ = 16× less at h/2


def test_static_deflection_under_a_wrench(models, kr500_cell):
    """Motors held, joint damping on: the link settles where Kr (θl − q) = G(q) + Jᵀ(q) Fe."""
    model = models["kr500_2mt"]
    d = model.robot.drives
    theta = np.radians([0, -60, 100, 0, 50, 0])
    M0 = NumericModel(model).inertia_matrix(theta)
    # joint damping at 0.7 of critical for each joint's own inertia: settles fast, stays RK4-stable
    damping = tuple(2 * 0.7 * np.sqrt(k * M0[j, j]) for j, k in enumerate(d.stiffness))
    drives = Drives(d.ratio, d.rotor_inertia, d.stiffness, damping, d.torque_constant, d.friction)
    robot = dataclasses.replace(
        model.robot, friction=tuple(Friction() for _ in model.robot.friction), joint_torques={}, drives=drives
    )
    plant = Plant(NumericModel(dataclasses.replace(model, robot=robot)), kr500_cell)
    n = robot.n
    wrench = np.array([0.0, 0.0, -9000.0, 0.0, 0.0, 0.0])  # the tool presses with 9 kN along −z7
    pmodel, ids = pinocchio_model(robot)  # the independent solution: Pinocchio's gravity and Jacobian
    data = pmodel.createData()
    K = np.array(robot.drives.stiffness)

    def load(q):
        J = pin.computeFrameJacobian(pmodel, data, q, ids[robot.tool_frame], pin.ReferenceFrame.LOCAL)
        return pin.computeGeneralizedGravity(pmodel, data, q) + J.T @ wrench

    q_static = fsolve(lambda q: K * (theta - q) - load(q), theta, xtol=1e-14)
    x = np.concatenate([theta, np.zeros(n), theta, np.zeros(n)])
    h = plant.stable_step(theta)
    for _ in range(round(1.2 / h)):
        x = plant.step(x, h, np.zeros(n), wrench, motors_held=True)
    np.testing.assert_allclose(theta - x[:n], theta - q_static, rtol=1e-6, atol=1e-11)
    np.testing.assert_allclose(theta - q_static, load(q_static) / K, rtol=1e-9, atol=1e-14)
