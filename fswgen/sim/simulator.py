"""The robotic cell in closed loop (thesis §5.6, Fig. 5.16–5.21): interpolator, cascade, plant, sensors.

Time base: the plant integrates with RK4 inside each 0.5 ms velocity period (a whole number of
steps, each at most the plant's stable step); the position loop runs every 2 ms; the trajectory
comes as 12 ms points, interpolated by cubic Hermite polynomials on (q, q̇) (q̈ linearly), as a
KUKA interpolator would; measurements are logged every 12 ms as the robot gives them: θl
(optionally quantised), θ̇l, motor currents (optionally with noise), the axial force Fz of a wrist
sensor, and the true q, q̇, wrench and tool position for evaluation.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from fswgen.kinematics import frame_transform
from fswgen.sim.controller import DEFAULT_POLES, CascadeController
from fswgen.sim.plant import Plant
from fswgen.trajectory import Trajectory


@dataclass(frozen=True)
class SimSettings:
    cycle: float = 0.012  # s, trajectory points and log
    encoder_resolution: float = 0.0  # rad (link side); 0 = exact
    current_noise: float = 0.0  # A, standard deviation
    force_noise: float = 0.0  # N, standard deviation of the measured Fz
    poles: tuple[float, float, float] = DEFAULT_POLES
    seed: int = 0


@dataclass(frozen=True)
class SimLog:
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    theta_l: np.ndarray  # measured
    current: np.ndarray  # measured
    fz_measured: np.ndarray
    wrench: np.ndarray  # true, tool frame (P, 6)
    tool_desired: np.ndarray  # (P, 3)
    tool: np.ndarray  # (P, 3)


def hermite(traj: Trajectory, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, q̇, q̈) at time t from the 12 ms points: cubic Hermite on q, q̇; q̈ linear."""
    k = int(np.clip(np.searchsorted(traj.t, t, side="right") - 1, 0, len(traj.t) - 2))
    t0, t1 = traj.t[k], traj.t[k + 1]
    dt = t1 - t0
    s = float(np.clip((t - t0) / dt, 0.0, 1.0))
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    d00, d10, d01, d11 = (6 * s**2 - 6 * s) / dt, 3 * s**2 - 4 * s + 1, (-6 * s**2 + 6 * s) / dt, 3 * s**2 - 2 * s
    q = h00 * traj.q[k] + h10 * dt * traj.qd[k] + h01 * traj.q[k + 1] + h11 * dt * traj.qd[k + 1]
    qd = d00 * traj.q[k] + d10 * traj.qd[k] + d01 * traj.q[k + 1] + d11 * traj.qd[k + 1]
    qdd = (1 - s) * traj.qdd[k] + s * traj.qdd[k + 1]
    return q, qd, qdd


def static_link_position(plant: Plant, theta_l: np.ndarray, wrench: np.ndarray | None = None) -> np.ndarray:
    """q with Kr (θl − q) = G(q) + T_extra(q) + Jᵀ Fe, by fixed-point iteration (deflections are small)."""
    from fswgen.evaluate import external_wrench_torque

    K = np.asarray(plant.drives.stiffness)
    q = np.array(theta_l, dtype=float)
    zero = np.zeros_like(q)
    for _ in range(20):
        load = np.asarray(plant.bias(q, zero)).ravel() + plant.model.extra_torques(q)
        if wrench is not None:
            load = load + external_wrench_torque(plant.model.robot, q, wrench)
        q = theta_l - load / K
    return q


def simulate(
    plant: Plant,
    controller: CascadeController,
    traj: Trajectory,
    wrench: Callable[[float], np.ndarray] | None = None,
    settings: SimSettings = SimSettings(),
    compensation=None,
) -> SimLog:
    """Run the cell along ``traj`` (12 ms points); ``wrench(t)`` the tool's wrench on its environment.

    ``compensation``, a :class:`~fswgen.observer.DeflectionObserver`, turns on the observer-based
    deflection compensation of Fig. 3.23 / 4.9: every 12 ms the observer takes the new measurements
    and the position command becomes q_d + (θl − q̂), so that the link, not the motor, follows q_d.
    """
    n = plant.n
    rng = np.random.default_rng(settings.seed)
    vp = controller.velocity_period
    substeps = math.ceil(vp / plant.stable_step(traj.q[0]))
    h = vp / substeps
    per_position = round(controller.position_period / vp)
    per_log = round(settings.cycle / vp)
    w0 = wrench(0.0) if wrench is not None else None
    theta0 = traj.q[0]
    x = np.concatenate([static_link_position(plant, theta0, w0), traj.qd[0], theta0, traj.qd[0]])
    steps = round((traj.t[-1] - traj.t[0]) / vp)
    rows: dict[str, list] = {k: [] for k in SimLog.__dataclass_fields__}
    current = np.zeros(n)
    offset = np.zeros(n)
    for k in range(steps + 1):
        t = traj.t[0] + k * vp
        q_d, qd_d, qdd_d = hermite(traj, t)
        fe = wrench(t) if wrench is not None else None
        if k % per_log == 0:
            theta_l = x[2 * n : 3 * n]
            if settings.encoder_resolution > 0:
                theta_l = np.round(theta_l / settings.encoder_resolution) * settings.encoder_resolution
            noisy = current + (rng.normal(0.0, settings.current_noise, n) if settings.current_noise > 0 else 0.0)
            fz = (fe[2] if fe is not None else 0.0) + (
                rng.normal(0.0, settings.force_noise) if settings.force_noise > 0 else 0.0
            )
            rows["t"].append(t)
            rows["q"].append(x[:n].copy())
            rows["qd"].append(x[n : 2 * n].copy())
            rows["theta_l"].append(theta_l)
            rows["current"].append(noisy)
            rows["fz_measured"].append(fz)
            rows["wrench"].append(np.zeros(6) if fe is None else np.asarray(fe, dtype=float))
            rows["tool_desired"].append(frame_transform(plant.model.robot, q_d)[:3, 3])
            rows["tool"].append(frame_transform(plant.model.robot, x[:n])[:3, 3])
            if compensation is not None:
                compensation.update(t, theta_l, noisy)
                offset = theta_l - compensation.z1
        if k == steps:
            break
        if k % per_position == 0:
            controller.position_step(q_d + offset, x[2 * n : 3 * n])
        current, torque = controller.velocity_step(q_d, qd_d, qdd_d, x[3 * n :])
        for _ in range(substeps):
            x = plant.step(x, h, torque, fe)
    return SimLog(**{k: np.array(v) for k, v in rows.items()})
