"""The deflection/force observer on the simulated FSW seam (9 kN step, realistic sensor noise)."""

from __future__ import annotations

import numpy as np
import pytest

from fswgen.evaluate import NumericModel
from fswgen.kinematics import frame_transform
from fswgen.observer import observe
from fswgen.paths import linear_seam
from fswgen.sim.controller import CascadeController
from fswgen.sim.plant import Plant
from fswgen.sim.simulator import SimSettings, simulate
from fswgen.simplify.box import box_from_limits
from fswgen.simplify.steps import Settings, simplify
from fswgen.trajectory import Trajectory

# realistic sensors: a 20-bit encoder per motor turn seen through the gear, 20 mA current noise,
# 30 N force-sensor noise
NOISE = SimSettings(encoder_resolution=2 * np.pi / 2**20 / 150, current_noise=0.02, force_noise=30.0, seed=1)


def _seam(robot) -> Trajectory:
    return linear_seam(robot).until(0.8)


def _pressing(t: float) -> np.ndarray:
    """The tool presses on the workpiece with 9 kN from t = 0.1 s (wrench on the environment)."""
    return np.array([0.0, 0.0, -9000.0 if t >= 0.1 else 0.0, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def seam_run(models, kr500_exact_numba):
    model = models["kr500_2mt"]
    module = kr500_exact_numba
    numeric = NumericModel(model)
    plant = Plant(numeric, module.M, module.H, module.JtF)
    log = simulate(plant, CascadeController(numeric), _seam(model.robot), _pressing, NOISE)
    simplified = NumericModel(simplify(model, box_from_limits(model.robot), Settings()).simplified)
    return (
        model,
        log,
        observe(simplified, log.t, log.theta_l, log.current),
        observe(numeric, log.t, log.theta_l, log.current),
    )


def test_observer_estimates_the_tool_deflection_and_the_force(seam_run):
    model, log, estimate, _ = seam_run
    settled = log.t >= 0.4  # 0.3 s after the step
    rigid = frame_transform(model.robot, log.theta_l)[:, :3, 3]  # where the motor side puts the tool
    deflection = np.sqrt(np.mean(np.sum((log.tool - rigid)[settled] ** 2, axis=1)))
    position_error = np.sqrt(np.mean(np.sum((estimate.tool - log.tool)[settled] ** 2, axis=1)))
    assert deflection > 1e-3  # the 9 kN push deflects the tool by millimetres
    assert position_error <= 0.10 * deflection, (position_error, deflection)
    fz_true = -log.wrench[settled, 2]  # on the tool
    fz_error = np.sqrt(np.mean((estimate.wrench[settled, 2] - fz_true) ** 2))
    assert fz_error <= 0.05 * 9000.0, fz_error


def test_simplified_and_exact_observers_agree(seam_run):
    """Force and tool-position estimates within 1 % (of Fz, of the tool deflection)."""
    model, log, simplified, exact = seam_run
    settled = log.t >= 0.4
    fz_s, fz_e = simplified.wrench[settled, 2], exact.wrench[settled, 2]
    assert np.sqrt(np.mean((fz_s - fz_e) ** 2)) <= 0.01 * np.sqrt(np.mean(fz_e**2))
    rigid = frame_transform(model.robot, log.theta_l)[:, :3, 3]
    deflection = np.sqrt(np.mean(np.sum((log.tool - rigid)[settled] ** 2, axis=1)))
    gap = np.sqrt(np.mean(np.sum((simplified.tool - exact.tool)[settled] ** 2, axis=1)))
    assert gap <= 0.01 * deflection, (gap, deflection)


def test_compensation_makes_the_tool_follow_the_seam(models, seam_run, kr500_exact_numba):
    """Observer-based deflection compensation (Fig. 3.23): tool-path RMS error ≥ 5× smaller."""
    from fswgen.observer import DeflectionObserver

    model, log_plain, _, _ = seam_run
    module = kr500_exact_numba
    numeric = NumericModel(model)
    plant = Plant(numeric, module.M, module.H, module.JtF)
    traj = _seam(model.robot)
    simplified = NumericModel(simplify(model, box_from_limits(model.robot), Settings()).simplified)
    observer = DeflectionObserver(simplified, traj.q[0])
    log = simulate(plant, CascadeController(numeric), traj, _pressing, NOISE, compensation=observer)
    settled = log.t >= 0.4
    plain = np.sqrt(np.mean(np.sum((log_plain.tool - log_plain.tool_desired)[settled] ** 2, axis=1)))
    compensated = np.sqrt(np.mean(np.sum((log.tool - log.tool_desired)[settled] ** 2, axis=1)))
    print(f"tool path RMS error: {1000 * plain:.3f} mm without, {1000 * compensated:.3f} mm with compensation")
    assert compensated * 5 <= plain, (compensated, plain)
