"""The robotic cell in closed loop (thesis §5.6, Fig. 5.16–5.21): interpolator, cascade, plant, sensors.

Time base: the plant integrates with RK4 inside each 0.5 ms velocity period (a whole number of
steps, each at most the plant's stable step); the position loop runs every 2 ms (both compiled, in
the cell kernel); the trajectory comes as 12 ms points, interpolated by cubic Hermite polynomials
on (q, q̇) (q̈ linearly), as a KUKA interpolator would; measurements are logged every 12 ms as the
robot gives them: θl (optionally quantised), θ̇l, motor currents (optionally with noise), the axial
force Fz of a wrist sensor, and the true q, q̇, wrench and tool position for evaluation. The
wrench is sampled at every 0.5 ms period and held over it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from fswgen.errors import FswgenError
from fswgen.fsw.environment import ProcessEnvironment
from fswgen.kinematics.jacobians import jacobian, joint_offset
from fswgen.kinematics.reference_trajectories import CYCLE
from fswgen.kinematics.trajectory import Trajectory
from fswgen.kinematics.transforms import frame_transform
from fswgen.observer import DeflectionObserver, EmittedObserver, ObserverResult
from fswgen.robot.description import CorrectionPath, pole_text
from fswgen.sim.cell import ContactData, no_contact
from fswgen.sim.controller import CascadeController
from fswgen.sim.correction_path import CartesianPathState, PathState
from fswgen.sim.plant import Plant

COMPENSATION_BANDWIDTH = 10.0
"""rad/s: the critically damped low-pass through which the deflection compensation passes θl − q̂
(0: the estimate as it is). The compensation is for the quasi-static deflection (gravity, the
process force); fed back at the observer's full bandwidth it closes a loop around the arm's lightly
damped modes, and with the FSW spindle the cell has one near 24 rad/s. Measured on the bundled
KR500 (linear seam, 9 kN from 0.1 s, 1.5 s, from 1 s on): 2.82 mm without compensation, 0.31 mm
unfiltered, 0.20 mm at 10 rad/s, 0.18 mm at 5 and 20; under force control (2 s seam, the spindle's
1250 N oscillation on, the last 0.6 s) 1.64 mm without, 0.26 mm unfiltered, 0.13 mm at 10 rad/s.
With the poles −20, −19 ± 51j the unfiltered compensation diverged. The bare arm is best unfiltered
(the observer test's 0.8 s seam: 5.5 → 1.0 mm at 10 rad/s)."""


@dataclass(frozen=True)
class SimSettings:
    cycle: float = CYCLE  # s, trajectory points and log
    encoder_resolution: float = 0.0  # rad (link side); 0 = exact
    current_noise: float = 0.0  # A, standard deviation
    force_noise: float = 0.0  # N, standard deviation of the measured Fz
    seed: int = 0
    compensation_bandwidth: float = COMPENSATION_BANDWIDTH  # rad/s; 0: the deflection estimate as it is

    @classmethod
    def realistic(cls, seed: int = 0) -> SimSettings:
        """Realistic sensors: a 20-bit encoder per motor turn seen through a ~150:1 gear, 20 mA
        current noise, 30 N force-sensor noise (``fswgen simulate --noise``)."""
        return cls(encoder_resolution=2 * np.pi / 2**20 / 150, current_noise=0.02, force_noise=30.0, seed=seed)


@dataclass(frozen=True)
class SimLog:
    t: np.ndarray
    q: np.ndarray  # true
    qd: np.ndarray  # true
    theta_l: np.ndarray  # measured (quantised)
    dtheta_l: np.ndarray  # measured motor-side rate θ̇l (the drive's own, unquantised)
    current: np.ndarray  # measured
    fz_measured: np.ndarray  # the wrist sensor's axial force on the tool (+z of the tool frame), N
    wrench: np.ndarray  # true, the tool's wrench on the environment, tool frame (P, 6)
    tool_desired: np.ndarray  # (P, 3)
    tool: np.ndarray  # (P, 3)
    estimate: ObserverResult | None = None  # the observer's, at the log instants
    plunge: np.ndarray | None = None  # true plunge depth dp = Z0(t) − Z with a process, m

    def table(self) -> tuple[list[str], np.ndarray]:
        """(column names, rows) of the robot-log CSV (README, "Robot log"): one row per 12 ms."""
        n = self.q.shape[1]
        joints = range(1, n + 1)
        names = (
            ["t"]
            + [f"q{j}" for j in joints]
            + [f"qd{j}" for j in joints]
            + [f"thetal{j}" for j in joints]
            + [f"dthetal{j}" for j in joints]
            + [f"I{j}" for j in joints]
            + ["Fzm"]
            + ["Fx", "Fy", "Fz", "Cx", "Cy", "Cz", "Pxd", "Pyd", "Pzd", "Px", "Py", "Pz"]
        )
        columns = [
            self.t,
            self.q,
            self.qd,
            self.theta_l,
            self.dtheta_l,
            self.current,
            self.fz_measured,
            -self.wrench,
            self.tool_desired,
            self.tool,
        ]
        if self.plunge is not None:
            names.append("dp")
            columns.append(self.plunge)
        if self.estimate is not None:
            names += (
                [f"qhat{j}" for j in joints]
                + [f"{c}_hat" for c in ("Fx", "Fy", "Fz", "Cx", "Cy", "Cz")]
                + ["Px_hat", "Py_hat", "Pz_hat"]
            )
            columns += [self.estimate.q, self.estimate.wrench, self.estimate.tool]
        return names, np.column_stack(columns)


def hermite(traj: Trajectory, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, q̇, q̈) at time(s) t from the 12 ms points: cubic Hermite on q, q̇; q̈ linear."""
    t = np.asarray(t, dtype=float)
    k = np.clip(np.searchsorted(traj.t, t, side="right") - 1, 0, len(traj.t) - 2)
    t0, t1 = traj.t[k], traj.t[k + 1]
    dt = (t1 - t0)[..., None]
    s = np.clip((t - t0)[..., None] / dt, 0.0, 1.0)
    h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
    d00, d10, d01, d11 = (6 * s**2 - 6 * s) / dt, 3 * s**2 - 4 * s + 1, (-6 * s**2 + 6 * s) / dt, 3 * s**2 - 2 * s
    q0, q1, v0, v1 = traj.q[k], traj.q[k + 1], traj.qd[k], traj.qd[k + 1]
    q = h00 * q0 + h10 * dt * v0 + h01 * q1 + h11 * dt * v1
    qd = d00 * q0 + d10 * v0 + d01 * q1 + d11 * v1
    qdd = (1 - s) * traj.qdd[k] + s * traj.qdd[k + 1]
    return q, qd, qdd


STATIC_PASSES = 200
"""Fixed-point passes of :func:`static_link_position` at most (a stiff robot needs fewer than 10)."""


def static_link_position(
    plant: Plant, theta_l: np.ndarray, wrench: np.ndarray | None = None, qd: np.ndarray | None = None
) -> np.ndarray:
    """q with Kr (θl − q) = H(q, q̇) + Ffr(q̇) + T_extra(q) + Jᵀ Fe, by fixed-point iteration (deflections
    are small): the link at rest (``qd`` None: H = G) or in steady motion at ``qd`` (no acceleration,
    the joint's spring then also carries the link friction; the damper, with θ̇l = q̇, nothing)."""
    from fswgen.dynamics.numeric import external_wrench_torque

    K = np.asarray(plant.drives.stiffness)
    q = np.array(theta_l, dtype=float)
    rate = np.zeros_like(q) if qd is None else np.asarray(qd, dtype=float)
    friction = plant.model.friction(rate)
    step = np.inf
    for _ in range(STATIC_PASSES):  # contracts by |K⁻¹ ∂load/∂q| ≪ 1 per pass: a few passes reach 1e-15
        load = (
            np.asarray(plant.bias(q, rate)).ravel() + friction + plant.data.extra_scale * plant.model.extra_torques(q)
        )
        if wrench is not None:
            load = load + external_wrench_torque(plant.model.robot, q, wrench)
        previous, q = q, theta_l - load / K
        step = float(np.max(np.abs(q - previous)))
        if step <= 1e-15 * (1.0 + np.max(np.abs(q))):
            return q
    raise FswgenError(
        f"{plant.model.robot.source}: drives.stiffness: the static deflection does not converge in "
        f"{STATIC_PASSES} passes (last change {step:.3g} rad): the joints are too soft for the load "
        "(Kr⁻¹ ∂load/∂q is not small), or the load has no equilibrium near the motors' position"
    )


def velocity_loop_diagnosis(controller: CascadeController, traj: Trajectory) -> str:
    """Where along ``traj`` the sampled velocity loop comes closest to its limit, as a phrase: the
    largest Kv T λ (:func:`fswgen.sim.controller.inertia_ratio`; near 2 and above the loop rings and
    diverges) and the scale of the poles that brings it to 1 (a gain margin of 2)."""
    gain = controller.velocity_loop_gain(traj.q)
    worst = int(np.argmax(gain))
    poles = ", ".join(pole_text(p) for p in controller.poles or ())
    return (
        f"its {1e3 * controller.velocity_period:g} ms velocity loop reaches Kv T λ = {gain[worst]:.2f} at "
        f"t = {traj.t[worst]:.3f} s (λ, the arm's inertia over its rotors', (NᵀIaN)⁻¹Me(q); near 2 and above "
        f"the loop diverges): the poles ({poles}) scaled by {1.0 / gain[worst]:.2f} give Kv T λ = 1"
    )


VELOCITY_LOOP_SUSPECT = 1.5
"""Kv T λ from which a divergence is put down to the sampled velocity loop (its limit is near 2)."""


def _diverged(
    plant: Plant, controller: CascadeController, traj: Trajectory, t: float, rows: dict, outer: tuple[str, ...]
) -> str:
    """The one-line error of a cell whose state stopped being finite, with the growth that led there,
    and the loop to suspect: the cascade's velocity loop when it comes near its limit, otherwise the
    ``outer`` loops that were closed around the cascade (compensation, force loop, correction)."""
    robot = plant.model.robot
    growing = ""
    if rows["current"]:  # the currents logged at the last cycle that was still finite
        peak = np.abs(rows["current"][-1])
        joints = ", ".join(f"A{j + 1}" for j in np.argsort(-peak)[:3])
        growing = f" (the largest motor currents just before, {joints}: up to {peak.max():.3g} A)"
    head = f"{robot.source}: drives: the simulated cell diverged at t = {t:.3f} s{growing}; "
    gain = float(np.max(controller.velocity_loop_gain(traj.q)))
    if gain >= VELOCITY_LOOP_SUSPECT or not outer:
        return (
            head + "its cascade (drives.cascade_poles, --poles) does not hold this robot and payload along "
            "this trajectory: " + velocity_loop_diagnosis(controller, traj)
        )
    return head + (
        f"its velocity loop stays at Kv T λ ≤ {gain:.2f} along the trajectory, within its limit of about 2, "
        f"so the loop closed around the cascade is the one to suspect ({', '.join(outer)}): run without it to confirm"
    )


def simulate(
    plant: Plant,
    controller: CascadeController,
    traj: Trajectory,
    wrench: Callable[[float], np.ndarray] | None = None,
    settings: SimSettings = SimSettings(),
    observer: DeflectionObserver | EmittedObserver | None = None,
    compensate: bool = False,
    initial_state: np.ndarray | None = None,
    process: ProcessEnvironment | None = None,
    correction: Callable[[float, np.ndarray, float], np.ndarray] | None = None,
    initial_force: float | None = None,
) -> SimLog:
    """Run the cell along ``traj`` (12 ms points); ``wrench(t)`` the tool's wrench on its environment.

    The 12 ms cycle is Python (sensors, log, observer); the 0.5 ms cascade and the RK4 substeps run
    compiled in the cell kernel. ``observer`` (normally the emitted one) is fed every 12 ms with
    the measurements; with ``compensate`` the observer-based deflection compensation of Fig. 3.23 /
    4.9 is on: the position command becomes q_d + F(θl − q̂), so that the link, not the motor, follows
    q_d, F the critically damped low-pass of ``settings.compensation_bandwidth`` (see
    :data:`COMPENSATION_BANDWIDTH`). The cell starts in steady motion at the trajectory's first rates
    (at rest if they are zero) on the deflection that carries the initial wrench, H and the link
    friction (:func:`static_link_position`), unless ``initial_state`` (q, q̇, θl, θ̇l) is given.
    ``process`` puts the tool in contact with a
    workpiece (:mod:`fswgen.fsw.environment`); its reaction adds to ``wrench`` inside every RK4
    stage, and the step shrinks to what the contact's stiffness and damping need.
    ``correction(t, θl, Fzm)``, called every 12 ms with the new measurements, returns a correction
    of the tool position (base frame, m) that holds over the next cycle, as an external computer
    sends it to the cabinet (KUKA RSI); it enters the position loop as the joint offset
    J(q_d)⁻¹ [Δp; 0] (first order: corrections are millimetres); with ``compensate`` too (hybrid
    control) the compensation acts across the tool's axis z7 and on the orientation only, the
    position along z7 being the correction's. The joint offset (correction and compensation) reaches the position
    loop through the controller's correction path (dead time and low-pass,
    :mod:`fswgen.sim.correction_path`; none unless the robot file's drives.correction_path).
    ``initial_force`` (with a
    process) starts the cell in static equilibrium pressing with that axial force: the surface is
    placed where the process model gives it at the deflected tool position.
    """
    if compensate and observer is None:
        raise FswgenError("deflection compensation needs an observer")
    n = plant.n
    rng = np.random.default_rng(settings.seed)
    vp = controller.velocity_period
    poses = traj.q[:: max(1, traj.q.shape[0] // 50)]  # the highest joint mode varies along the path
    step = min(plant.stable_step(q) for q in poses)
    if process is not None:
        step = min(step, plant.contact_step(traj.q[0], *process.contact_rates()))
    substeps = math.ceil(vp / step)
    per_log = round(settings.cycle / vp)
    cycles = round((traj.t[-1] - traj.t[0]) / settings.cycle)
    times = traj.t[0] + vp * np.arange(cycles * per_log)
    desired = np.ascontiguousarray(np.hstack(hermite(traj, times)))
    fe_all = np.zeros((times.size, 6))
    if wrench is not None:
        fe_all[:] = [wrench(float(t)) for t in times]
    theta0 = traj.q[0]
    if initial_state is not None:
        x = np.array(initial_state, dtype=float)
    else:
        w0, rate0 = (fe_all[0] if wrench is not None else None), traj.qd[0]
        q0 = static_link_position(plant, theta0, w0, rate0)
        # the link's rate along that steady path: the deflection changes as the pose does
        h = 1e-3  # s, central differences (error O(h²))
        ahead = static_link_position(plant, theta0 + h * rate0, w0, rate0)
        behind = static_link_position(plant, theta0 - h * rate0, w0, rate0)
        x = np.concatenate([q0, (ahead - behind) / (2 * h) if np.any(rate0) else rate0, theta0, rate0])
    contact = no_contact(plant.model.robot)
    if initial_force is not None:
        if process is None or initial_state is not None:
            raise FswgenError("an initial force needs a process and no initial state")
        R = frame_transform(plant.model.robot, theta0)[:3, :3]
        pressing = np.concatenate([-initial_force * R[2], np.zeros(3)]) + (fe_all[0] if wrench is not None else 0.0)
        x[:n] = static_link_position(plant, theta0, pressing, traj.qd[0])
    if process is not None:
        z0 = process.z0 if process.z0 is not None else float(frame_transform(plant.model.robot, x[:n])[2, 3])
        if initial_force is not None:
            z0 = float(frame_transform(plant.model.robot, x[:n])[2, 3]) + process.model.depth_for(initial_force)
        contact = ContactData(
            process.kind(),
            process.params(),
            np.array([z0, process.amplitude, process.omega]),
            np.array([process.spindle.amplitude, process.spindle.omega, process.spindle.phase]),
            contact.chain,
            contact.base,
            process.lateral_params(),
        )
    data, control = plant.data, controller.data()
    integral, velocity_command, offset = np.zeros(n), np.zeros(n), np.zeros(n)
    assert controller.path is not None  # set in CascadeController.__post_init__
    path = PathState(controller.path, n)  # no path: the offset as it is
    cartesian = CartesianPathState(controller.path) if controller.path.per_direction else None
    smoothing = PathState(CorrectionPath(0, settings.compensation_bandwidth, 1.0), n)  # ω = 0: none
    if initial_state is None:
        # a settled cabinet: the integrator holds what the rigid feed-forward at q_d (H, the friction,
        # T_extra) does not of the joint torque Kr (θl − q) at the start (the deflected pose, contact)
        q_d0, qd_d0 = desired[0, :n], desired[0, n : 2 * n]
        missing = plant.data.stiffness * (theta0 - x[:n]) - plant.bias(q_d0, qd_d0)
        missing -= plant.data.extra_scale * plant.cell.Textra(q_d0) + plant.model.friction(qd_d0)  # fed forward
        me = plant.inertia(q_d0) + plant.data.rotor_inertia
        integral = np.linalg.solve(me, missing) / controller.gains[2]
    # the currents of the first row: the feed-forward that holds the cell at the start
    current = plant.cell.reference_current(data, control.torque_constant, *np.split(desired[0], 3), np.zeros(n))
    keys = ("t", "q", "qd", "theta_l", "dtheta_l", "current", "fz", "wrench", "dp")
    rows: dict[str, list] = {k: [] for k in keys}
    q_hat, qd_hat, z3 = [], [], []
    for cycle in range(cycles + 1):
        k = cycle * per_log
        t = traj.t[0] + k * vp
        fe = fe_all[k] if k < times.size else (np.asarray(wrench(t), float) if wrench is not None else np.zeros(6))
        reaction, dp, _ = plant.cell.contact(contact, x[:n].copy(), x[n : 2 * n].copy(), t)
        fe = fe + reaction
        theta_l = x[2 * n : 3 * n].copy()
        if settings.encoder_resolution > 0:
            theta_l = np.round(theta_l / settings.encoder_resolution) * settings.encoder_resolution
        noisy = current + (rng.normal(0.0, settings.current_noise, n) if settings.current_noise > 0 else 0.0)
        fz = -fe[2] + (rng.normal(0.0, settings.force_noise) if settings.force_noise > 0 else 0.0)
        for key, value in zip(
            rows,
            (t, x[:n].copy(), x[n : 2 * n].copy(), theta_l, x[3 * n :].copy(), noisy, fz, fe.copy(), dp),
            strict=True,
        ):
            rows[key].append(value)
        if observer is not None:
            observer.update(t, theta_l, noisy)
            q_hat.append(observer.z1.copy())
            qd_hat.append(observer.z2.copy())
            z3.append(observer.z3.copy())
            if compensate:
                offset = smoothing.step(theta_l - observer.z1)
        if correction is not None and cycle < cycles:
            shift = np.asarray(correction(t, theta_l, fz), dtype=float)
            q_next = desired[min(k, times.size - 1), :n]
            J = jacobian(plant.model.robot, q_next)
            twist = np.concatenate([shift, np.zeros(3)])
            if compensate:
                # hybrid: the compensation keeps the orientation and the position across the tool's
                # axis z7; along it the position belongs to the force loop
                deflection = J @ offset
                axis = frame_transform(plant.model.robot, q_next)[:3, 2]
                deflection[:3] -= (deflection[:3] @ axis) * axis
                twist = twist + deflection
            offset = joint_offset(J, twist)
        if cycle == cycles:
            break
        span = slice(k, k + per_log)
        if cartesian is None:
            applied = path.step(offset)
        else:  # x, y and z low-passes of their own: on the twist at the pose the offset is for
            applied = cartesian.step(offset, jacobian(plant.model.robot, desired[min(k, times.size - 1), :n]))
        try:
            current = plant.cell.run_cycle(
                data,
                control,
                contact,
                x,
                integral,
                velocity_command,
                desired[span],
                fe_all[span],
                applied,
                k,
                t,
                substeps,
            )
        except np.linalg.LinAlgError:  # the kernel's solve met a state that is no longer finite
            current = np.full(n, np.nan)
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(current))):
            outer = tuple(
                name
                for name, on in (
                    ("the deflection compensation", compensate),
                    ("the RSI correction, e.g. the force loop", correction is not None),
                )
                if on
            )
            raise FswgenError(_diverged(plant, controller, traj, t, rows, outer))
    log = {key: np.array(value) for key, value in rows.items()}
    robot = plant.model.robot
    estimate = None
    if observer is not None:
        q_hat_a = np.array(q_hat)
        wrench_hat = np.array([observer.wrench_at(q, w) for q, w in zip(q_hat_a, z3, strict=True)])
        estimate = ObserverResult(
            log["t"], q_hat_a, np.array(qd_hat), wrench_hat, frame_transform(robot, q_hat_a)[:, :3, 3]
        )
    return SimLog(
        t=log["t"],
        q=log["q"],
        qd=log["qd"],
        theta_l=log["theta_l"],
        dtheta_l=log["dtheta_l"],
        current=log["current"],
        fz_measured=log["fz"],
        wrench=log["wrench"],
        tool_desired=frame_transform(robot, hermite(traj, log["t"])[0])[:, :3, 3],
        tool=frame_transform(robot, log["q"])[:, :3, 3],
        estimate=estimate,
        plunge=log["dp"] if process is not None else None,
    )
