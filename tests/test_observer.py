"""The deflection/force observer on the simulated FSW seam (9 kN step, realistic sensor noise)."""

from __future__ import annotations

import numpy as np
import pytest

from fswgen.dynamics.numeric import NumericModel
from fswgen.kinematics.reference_trajectories import SeamSettings, linear_seam
from fswgen.kinematics.trajectory import Trajectory
from fswgen.kinematics.transforms import frame_transform
from fswgen.observer import DeflectionObserver, EmittedObserver, observe
from fswgen.sim.controller import CascadeController
from fswgen.sim.metrics import observer_figures, rms_norm, tool_path_error
from fswgen.sim.plant import Plant
from fswgen.sim.simulator import SimSettings, simulate
from fswgen.simplify.recursive_form import simplified_numeric

NOISE = SimSettings.realistic(seed=1)


def _seam(robot) -> Trajectory:
    return linear_seam(robot, SeamSettings(duration=0.9, ramp=0.0)).until(0.8)  # 0.8 s of the seam at full speed


def _pressing(t: float) -> np.ndarray:
    """The tool presses on the workpiece with 9 kN from t = 0.1 s (wrench on the environment)."""
    return np.array([0.0, 0.0, -9000.0 if t >= 0.1 else 0.0, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def seam_run(models, kr500_cell, kr500_simplified_cell):
    """The seam with the emitted simplified observer running online, and the emitted exact observer
    run over the same log (without compensation the observer does not act on the cell)."""
    model = models["kr500_2mt"]
    numeric = NumericModel(model)
    traj = _seam(model.robot)
    plant = Plant(numeric, kr500_cell)
    observer = EmittedObserver(kr500_simplified_cell, model.robot, traj.q[0])
    log = simulate(plant, CascadeController(numeric), traj, _pressing, NOISE, observer)
    exact = observe(EmittedObserver(kr500_cell, model.robot, traj.q[0]), log.t, log.theta_l, log.current)
    return model, log, log.estimate, exact


def test_observer_estimates_the_tool_deflection_and_the_force(seam_run):
    model, log, estimate, _ = seam_run
    figures = observer_figures(model.robot, log, estimate, after=0.4)  # 0.3 s after the step
    assert figures.deflection > 1e-3  # the 9 kN push deflects the tool by millimetres
    # by hand, for the record: the deflection is the tool's distance from where the motors put it
    rigid = frame_transform(model.robot, log.theta_l[-1])[:3, 3]
    assert np.linalg.norm(log.tool[-1] - rigid) == pytest.approx(figures.deflection, rel=0.2)
    assert figures.position_error <= 0.10 * figures.deflection, figures
    assert figures.fz == pytest.approx(9000.0)
    assert figures.fz_error <= 0.05 * 9000.0, figures


def test_the_emitted_observer_is_the_python_one(seam_run, models, kr500_simplification):
    """The emitted numba observer the simulator runs and fswgen.observer.DeflectionObserver (numpy on
    the simplified IR) give the same estimates over the whole noisy log."""
    _, log, estimate, _ = seam_run
    python = observe(
        DeflectionObserver(simplified_numeric(kr500_simplification), log.theta_l[0]),
        log.t,
        log.theta_l,
        log.current,
    )
    print(
        "max |q_hat gap|",
        np.abs(estimate.q - python.q).max(),
        "max |F_hat gap|",
        np.abs(estimate.wrench - python.wrench).max(),
    )
    # rounding differences (1e-12 relative in Ms) grow through the high-gain loop to ~1e-8 rad
    np.testing.assert_allclose(estimate.q, python.q, rtol=0, atol=1e-7)
    np.testing.assert_allclose(estimate.wrench, python.wrench, rtol=0, atol=0.1)  # N, N·m


def test_simplified_and_exact_observers_agree(seam_run):
    """Force and tool-position estimates within 1 % (of Fz, of the tool deflection)."""
    model, log, simplified, exact = seam_run
    settled = log.t >= 0.4
    fz_s, fz_e = simplified.wrench[settled, 2], exact.wrench[settled, 2]
    assert np.sqrt(np.mean((fz_s - fz_e) ** 2)) <= 0.01 * np.sqrt(np.mean(fz_e**2))
    deflection = observer_figures(model.robot, log, exact, after=0.4).deflection
    gap = rms_norm((simplified.tool - exact.tool)[settled])
    assert gap <= 0.01 * deflection, (gap, deflection)


def test_compensation_makes_the_tool_follow_the_seam(models, kr500_cell, kr500_simplified_cell):
    """Observer-based deflection compensation (Fig. 3.23): tool-path RMS error ≥ 5× smaller once the
    9 kN step's ringing has decayed (1.5 s of seam, from 1 s; the arm with its spindle rings at
    about 24 rad/s for most of a second after the step, which no deflection compensation removes)."""
    model = models["kr500_2mt"]
    numeric = NumericModel(model)
    plant = Plant(numeric, kr500_cell)
    traj = linear_seam(model.robot, SeamSettings(duration=1.6, ramp=0.0)).until(1.5)
    errors = []
    for compensate in (False, True):
        observer = EmittedObserver(kr500_simplified_cell, model.robot, traj.q[0])
        log = simulate(plant, CascadeController(numeric), traj, _pressing, NOISE, observer, compensate=compensate)
        errors.append(tool_path_error(log, after=1.0))
    plain, compensated = errors
    print(f"tool path RMS error: {1000 * plain:.3f} mm without, {1000 * compensated:.3f} mm with compensation")
    assert compensated * 5 <= plain, (compensated, plain)
