"""The cascaded joint controller: pole placement (eq. 5.80) and regulation on the flexible plant."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fswgen.dynamics.numeric import NumericModel
from fswgen.errors import FswgenError
from fswgen.kinematics.trajectory import Trajectory
from fswgen.robot.description import Friction
from fswgen.sim.controller import CascadeController, gains_from_poles
from fswgen.sim.plant import Plant
from fswgen.sim.simulator import simulate


@pytest.mark.parametrize("poles", [(-15.0, -50.0, -80.0), (-10.0, -60.0, -60.0), (-5.0, -30.0, -200.0)])
def test_gains_place_the_poles(poles):
    kp, kv, ki = gains_from_poles(poles)
    roots = np.sort(np.roots([1.0, kv, ki + kv * kp, ki * kp]).real)
    np.testing.assert_allclose(roots, np.sort(poles), rtol=1e-9)
    assert kp > 0 and kv > 0 and ki > 0


@pytest.mark.parametrize("poles", [(-4.0, -27 + 20j, -27 - 20j), (-27 - 35j, -5.0, -27 + 35j)])
def test_gains_place_a_complex_pair(poles):
    """An underdamped position loop: a complex-conjugate pair with a real pole (eq. 5.80 with real gains)."""
    kp, kv, ki = gains_from_poles(poles)
    roots = np.roots([1.0, kv, ki + kv * kp, ki * kp])
    np.testing.assert_allclose(np.sort_complex(roots), np.sort_complex(np.array(poles)), rtol=1e-9)
    assert kp > 0 and kv > 0 and ki > 0


@pytest.mark.parametrize(
    "values, words",
    [
        ([-4, "-27+20j", "-27-20j"], None),
        (["-4", "-27 + 20j", -27 - 20j], None),
        ([-4, "-27+20j", "-27+20j"], "needs its conjugate"),
        ([-4, "-27+20j", -5], "needs its conjugate"),
        ([-4, "27+20j", "27-20j"], "must be negative"),
        ([-4, "fast", -5], "is not a pole"),
        ([-4, -5], "expected 3 poles"),
    ],
)
def test_cascade_poles_are_read_from_numbers_and_texts(values, words):
    from fswgen.robot.description import cascade_poles, pole_list

    if words is None:
        poles = cascade_poles(values)
        assert poles == (-4.0, -27 + 20j, -27 - 20j) and isinstance(poles[0], float)
        assert (
            pole_list(poles) == "[-4, -27+20j, -27-20j]" and cascade_poles(pole_list(poles)[1:-1].split(", ")) == poles
        )
    else:
        with pytest.raises(ValueError, match=words):
            cascade_poles(values)


def test_poles_without_real_gains_are_refused():
    with pytest.raises(FswgenError, match="no real gains"):
        gains_from_poles((-50.0, -50.0, -50.0))  # c1² < 4 c2 c0 for a triple pole
    with pytest.raises(FswgenError, match="left half-plane"):
        gains_from_poles((10.0, -50.0, -80.0))


def test_the_cascade_holds_a_pose_against_gravity(models, kr500_cell):
    """From rest at the undeflected pose, the motors settle on qd and the link on the static deflection
    (1.5 s: the spindle on the soft A5, 0.2 MN m/rad, with the bundled poles -10, -24±24.5j)."""
    model = models["kr500_2mt"]
    d = model.robot.drives  # without Coulomb friction, whose stiction band would blur the equilibrium
    drives = dataclasses.replace(d, friction=tuple(Friction() for _ in d.friction))  # its poles kept
    robot = dataclasses.replace(model.robot, friction=tuple(Friction() for _ in model.robot.friction), drives=drives)
    numeric = NumericModel(dataclasses.replace(model, robot=robot))
    plant = Plant(numeric, kr500_cell)
    n = model.n
    q0 = np.radians([0, -60, 100, 0, 50, 0])
    t = np.arange(0.0, 1.5 + 1e-9, 0.012)
    hold = Trajectory("hold", t, np.tile(q0, (t.size, 1)), np.zeros((t.size, n)), np.zeros((t.size, n)))
    x0 = np.concatenate([q0, np.zeros(n), q0, np.zeros(n)])  # undeflected: the links start off equilibrium
    log = simulate(plant, CascadeController(numeric), hold, initial_state=x0)
    theta, q = log.theta_l[-1], log.q[-1]
    assert np.max(np.abs(theta - q0)) < 2e-5  # the integral action removes the static motor error
    stiffness = np.array(model.robot.drives.stiffness)
    expected = (numeric.gravity(q) + numeric.extra_torques(q)) / stiffness
    # joint 1 carries no gravity load; its lightly damped mode (zeta ~ 0.02) still rings at ~1e-6 rad
    np.testing.assert_allclose(theta - q, expected, rtol=1e-3, atol=2e-6)
    assert np.max(np.abs(log.qd[-1])) < 1e-3


def test_controller_periods_must_nest(models):
    with pytest.raises(FswgenError, match="whole multiple"):
        CascadeController(NumericModel(models["kr500_2mt"]), position_period=0.0021)
