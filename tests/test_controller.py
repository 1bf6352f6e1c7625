"""The cascaded joint controller: pole placement (eq. 5.80) and regulation on the flexible plant."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from fswgen.errors import FswgenError
from fswgen.evaluate import NumericModel
from fswgen.robot import Drives, Friction
from fswgen.sim.controller import CascadeController, gains_from_poles
from fswgen.sim.plant import Plant


@pytest.mark.parametrize("poles", [(-15.0, -50.0, -80.0), (-10.0, -60.0, -60.0), (-5.0, -30.0, -200.0)])
def test_gains_place_the_poles(poles):
    kp, kv, ki = gains_from_poles(poles)
    roots = np.sort(np.roots([1.0, kv, ki + kv * kp, ki * kp]).real)
    np.testing.assert_allclose(roots, np.sort(poles), rtol=1e-9)
    assert kp > 0 and kv > 0 and ki > 0


def test_poles_without_real_gains_are_refused():
    with pytest.raises(FswgenError, match="no real gains"):
        gains_from_poles((-50.0, -50.0, -50.0))  # c1² < 4 c2 c0 for a triple pole
    with pytest.raises(FswgenError, match="left half-plane"):
        gains_from_poles((10.0, -50.0, -80.0))


def test_the_cascade_holds_a_pose_against_gravity(models, kr500_exact_numba):
    """From rest at the undeflected pose, the motors settle on qd and the link on the static deflection."""
    model = models["kr500_2mt"]
    module = kr500_exact_numba
    d = model.robot.drives  # without Coulomb friction, whose stiction band would blur the equilibrium
    drives = Drives(
        d.ratio, d.rotor_inertia, d.stiffness, d.damping, d.torque_constant, tuple(Friction() for _ in d.friction)
    )
    robot = dataclasses.replace(model.robot, friction=tuple(Friction() for _ in model.robot.friction), drives=drives)
    numeric = NumericModel(dataclasses.replace(model, robot=robot))
    plant = Plant(numeric, module.M, module.H)
    controller = CascadeController(numeric)
    n = model.n
    q0 = np.radians([0, -60, 100, 0, 50, 0])
    x = np.concatenate([q0, np.zeros(n), q0, np.zeros(n)])
    substeps = math.ceil(controller.velocity_period / plant.stable_step(q0))
    h = controller.velocity_period / substeps
    zero = np.zeros(n)
    for k in range(round(0.6 / controller.velocity_period)):
        if k % 4 == 0:
            controller.position_step(q0, x[2 * n : 3 * n])
        _, torque = controller.velocity_step(q0, zero, zero, x[3 * n :])
        for _ in range(substeps):
            x = plant.step(x, h, torque)
    theta, q = x[2 * n : 3 * n], x[:n]
    assert np.max(np.abs(theta - q0)) < 2e-5  # the integral action removes the static motor error
    stiffness = np.array(model.robot.drives.stiffness)
    expected = (numeric.gravity(q) + numeric.extra_torques(q)) / stiffness
    # joint 1 carries no gravity load; its lightly damped mode (zeta ~ 0.02) still rings at ~1e-6 rad
    np.testing.assert_allclose(theta - q, expected, rtol=1e-3, atol=2e-6)
    assert np.max(np.abs(x[n : 2 * n])) < 1e-3
