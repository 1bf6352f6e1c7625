"""The thesis' three test trajectories, sampled at the 12 ms robot cycle (thesis §3.5, Fig. 3.6,
3.11, 3.17).

- ``linear``: the thesis' test IS1709J (Fig. 3.11, 5.23–5.27): an FSW seam along −x at
  400 mm/min for 20 s with 0.6 s velocity ramps, at Y = −2.007 m, Z = 0.942 m from X = −0.14 m
  (the figure's X axis runs −140 to −240 mm, its Y −2005 to −2009 mm, its Z 938–944 mm), with
  constant orientation (tool axis vertical, pointing down onto a horizontal workpiece); the start,
  direction, speed, ramps and orientation can be chosen.
- ``circular``: the thesis' test IS1006P (Fig. 3.17): a 40 s circle of radius 30 mm about
  (2.010, 0.350, 0.942) m in a horizontal plane (the figure's X spans 1980–2040 mm, its Y
  320–380 mm, its Z about 942 mm), at constant orientation (the same choice).
- ``FRONT_SEAMS``: fswgen's earlier seams in front of the robot (A1 = 0: the linear one keeps
  q1, q4, q6 constant), kept as ``trajectory --seams front``.
- ``identification``: 15 s of exciting multi-joint motion (a finite Fourier series per joint,
  the classical excitation for identification), over a large part of each joint range and within
  the velocity and acceleration limits.

The Cartesian seams go through the inverse models: q from the IGM (the closed form where it
applies, nearest to the previous sample), q̇ = J⁻¹Ẋ (eq. 2.48) and q̈ = J⁻¹(Ẍ − J̇q̇) (eq. 2.49).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fswgen.errors import FswgenError
from fswgen.kinematics.cycle import CYCLE
from fswgen.kinematics.inverse_geometry import inverse_geometric_model
from fswgen.kinematics.jacobians import (
    inverse_kinematic_acceleration,
    inverse_kinematic_velocity,
    jacobian,
    jacobian_dot_qd,
    singular,
)
from fswgen.kinematics.trajectory import Trajectory
from fswgen.kinematics.transforms import rotation_xyz_fixed
from fswgen.robot.description import Robot

TOOL_DOWN = np.column_stack([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]])
"""Tool frame orientation with z7 up (the tool points down) and x7 = −x0."""


NOMINAL_POSTURE = tuple(np.radians([0.0, -60.0, 100.0, 0.0, 50.0, 0.0]))
"""A 6-axis arm's reference posture for the IGM (elbow up, wrist bent down); A1 is turned to face
the seam (:meth:`SeamSettings.near_for`)."""


@dataclass(frozen=True)
class SeamSettings:
    """The thesis' seams by default: IS1709J (linear) and IS1006P (circular)."""

    start: tuple[float, float, float] = (-0.14, -2.007, 0.942)  # m, tool tip at t = 0 (linear)
    centre: tuple[float, float, float] = (2.01, 0.35, 0.942)  # m (circular)
    speed: float = 0.4 / 60.0  # m/s (400 mm/min)
    radius: float = 0.03  # m
    duration: float | None = None  # s; default 20 (linear), 40 (circular), 15 (identification)
    near: tuple[float, ...] | None = None  # IGM reference posture; None: near_for()
    orientation: tuple[float, float, float] | None = None  # X-Y-Z fixed angles (rad); None: TOOL_DOWN
    direction: tuple[float, float, float] = (-1.0, 0.0, 0.0)  # linear seam direction (normalised)
    ramp: float = 0.6  # s: the linear seam starts and ends at rest through cosine velocity ramps (0: none)

    def near_for(self, robot: Robot, point) -> np.ndarray:
        """The IGM's reference posture for a path that starts at ``point`` (world, m): ``near`` when
        given; for a 6-axis arm :data:`NOMINAL_POSTURE` with q1 turned so that the arm's plane
        (x1, z1 at q = 0 rotated about axis 1) contains the point; otherwise mid-limits."""
        if self.near is not None:
            return np.array(self.near, dtype=float)
        if robot.n != 6:
            return np.array([0.5 * (lo + hi) for lo, hi in robot.limits.q])
        near = np.array(NOMINAL_POSTURE)
        from fswgen.kinematics.transforms import frame_transform

        T1 = frame_transform(robot, np.zeros(6), 1)
        x1, z1 = T1[:3, 0], T1[:3, 2]
        rel = np.asarray(point, dtype=float) - T1[:3, 3]
        near[0] = np.arctan2(rel @ np.cross(z1, x1), rel @ x1)
        return near

    def rotation(self) -> np.ndarray:
        """The tool's constant orientation ⁰R_tool (eq. 2.21's X-Y-Z fixed angles, or TOOL_DOWN)."""
        if self.orientation is None:
            return TOOL_DOWN
        return rotation_xyz_fixed(np.asarray(self.orientation, dtype=float))

    def unit_direction(self) -> np.ndarray:
        d = np.asarray(self.direction, dtype=float)
        norm = float(np.linalg.norm(d))
        if not np.isfinite(norm) or norm < 1e-12:
            raise FswgenError(f"the seam direction {list(self.direction)} is not a direction")
        return d / norm


def sample_times(duration: float) -> np.ndarray:
    """0, CYCLE, 2 CYCLE, … up to the whole number of cycles nearest the duration (4 s: 333
    cycles, 3.996 s; ``fswgen trajectory`` says so when the duration is not a multiple of 12 ms)."""
    count = round(duration / CYCLE)
    return np.arange(count + 1) * CYCLE


def cartesian_trajectory(
    robot: Robot, name: str, t: np.ndarray, position, velocity, acceleration, rotation: np.ndarray, near: np.ndarray
) -> Trajectory:
    """Joint trajectory of a tool path with constant orientation, through the IGM and eq. 2.48–2.49.

    The IGM runs point by point (each solution the nearest to the previous one); q̇ and q̈ are
    then solved for every point at once (one batched Jacobian, J̇q̇ and solve)."""
    q_prev = np.asarray(near, dtype=float)
    Q = []

    def where(k: int) -> str:
        p = position(t[k])
        return f"{name}: at t = {t[k]:.3f} s, tool at [{', '.join(f'{x:.4f}' for x in p)}] m"

    for k, tk in enumerate(t):
        T = np.eye(4)
        T[:3, :3] = rotation
        T[:3, 3] = position(tk)
        try:
            chosen, _ = inverse_geometric_model(robot, T, near=q_prev)
            q = np.array(chosen.q)
            if k and np.max(np.abs(q - q_prev)) > 0.2:
                raise FswgenError("the inverse geometric model jumps (branch change)")
        except FswgenError as exc:  # say where on the path: the time and the tool position
            raise FswgenError(f"{where(k)}: {exc}") from None
        Q.append(q)
        q_prev = q
    Qa = np.array(Q)
    twists = np.array([np.concatenate([velocity(tk), np.zeros(3)]) for tk in t])
    accels = np.array([np.concatenate([acceleration(tk), np.zeros(3)]) for tk in t])
    J = jacobian(robot, Qa)
    if robot.n != 6 or np.any(singular(J)):
        # the point-by-point solution: its least squares (n < 6) or its message at the first singular point
        QD, QDD = [], []
        for k in range(t.size):
            try:
                qd = inverse_kinematic_velocity(robot, Qa[k], twists[k])
                QDD.append(inverse_kinematic_acceleration(robot, Qa[k], qd, accels[k]))
            except FswgenError as exc:
                raise FswgenError(f"{where(k)}: {exc}") from None
            QD.append(qd)
        return Trajectory(name, t, Qa, np.array(QD), np.array(QDD))
    QD = np.linalg.solve(J, twists[..., None])[..., 0]
    QDD = np.linalg.solve(J, (accels - jacobian_dot_qd(robot, Qa, QD))[..., None])[..., 0]
    return Trajectory(name, t, Qa, QD, QDD)


def linear_seam(robot: Robot, settings: SeamSettings = SeamSettings()) -> Trajectory:
    """400 mm/min along −x for 20 s (IS1709J, Fig. 3.11), or along ``settings.direction``; with
    ``settings.ramp`` the speed rises from rest as V (1 − cos(π t / Tr)) / 2 over Tr and falls the
    same way before the end, as the thesis' seams do (0.6 s ramps, Fig. 5.23–5.26)."""
    times = sample_times(settings.duration or 20.0)
    duration = float(times[-1])  # the whole number of cycles the samples span
    p0 = np.array(settings.start)
    u = settings.unit_direction()
    V, Tr = settings.speed, settings.ramp
    if Tr < 0 or 2 * Tr > duration:
        raise FswgenError(f"--ramp: {Tr:g} s must be between 0 and half the duration ({duration / 2:g} s)")

    def along(t: float) -> tuple[float, float, float]:
        """(s, ṡ, s̈): the distance travelled, the speed and the acceleration at t."""
        if Tr == 0:
            return V * t, V, 0.0
        w = np.pi / Tr

        def rise(x: float) -> tuple[float, float, float]:
            x = min(max(x, 0.0), Tr)
            return V * (x / 2 - np.sin(w * x) / (2 * w)), V * (1 - np.cos(w * x)) / 2, V * w * np.sin(w * x) / 2

        s1, v1, a1 = rise(t)
        if t <= Tr:
            return s1, v1, a1
        cruise = V * (min(t, duration - Tr) - Tr)
        if t <= duration - Tr:
            return rise(Tr)[0] + cruise, V, 0.0
        s2, v2, a2 = rise(duration - t)  # the mirror image of the start
        return 2 * rise(Tr)[0] + V * (duration - 2 * Tr) - s2, v2, -a2

    return cartesian_trajectory(
        robot,
        "linear",
        times,
        lambda t: p0 + u * along(t)[0],
        lambda t: u * along(t)[1],
        lambda t: u * along(t)[2],
        settings.rotation(),
        settings.near_for(robot, p0),
    )


def circular_seam(robot: Robot, settings: SeamSettings = SeamSettings()) -> Trajectory:
    """One circle in a horizontal plane in 40 s (IS1006P, Fig. 3.17)."""
    duration = settings.duration or 40.0
    c, r = np.array(settings.centre), settings.radius
    w = 2 * np.pi / duration

    def position(t):
        return c + r * np.array([np.cos(w * t), np.sin(w * t), 0.0])

    def velocity(t):
        return r * w * np.array([-np.sin(w * t), np.cos(w * t), 0.0])

    def acceleration(t):
        return -r * w * w * np.array([np.cos(w * t), np.sin(w * t), 0.0])

    return cartesian_trajectory(
        robot,
        "circular",
        sample_times(duration),
        position,
        velocity,
        acceleration,
        settings.rotation(),
        settings.near_for(robot, position(0.0)),
    )


def design_seam(robot: Robot, start: tuple[float, float, float] | None = None) -> tuple[SeamSettings, np.ndarray]:
    """The seam whose start is the cell's design pose (the thesis' IS1709J start unless ``start``)
    and q there; a start the robot cannot reach within its limits is a one-line error naming it."""
    seam = SeamSettings() if start is None else SeamSettings(start=start)
    try:
        return seam, seam_start_posture(robot, seam)
    except FswgenError as exc:
        point = ", ".join(f"{v:g}" for v in seam.start)
        raise FswgenError(
            f"{robot.source}: the design pose, the tool down at the seam start ({point}) m: {exc}; choose "
            "another with --start x,y,z"
        ) from None


def seam_start_posture(robot: Robot, settings: SeamSettings = SeamSettings()) -> np.ndarray:
    """q at the linear seam's start point (the IGM solution nearest ``near_for``)."""
    T = np.eye(4)
    T[:3, :3] = settings.rotation()
    T[:3, 3] = settings.start
    chosen, _ = inverse_geometric_model(robot, T, near=settings.near_for(robot, settings.start))
    return np.array(chosen.q)


FRONT_SEAMS = SeamSettings(
    start=(1.95, 0.0, 0.9), centre=(2.0, 0.0, 0.9), radius=0.15, direction=(1.0, 0.0, 0.0), ramp=0.0
)
"""fswgen's earlier seams, in front of the robot: 400 mm/min along +x from (1.95, 0, 0.9) m without
ramps, and a 150 mm circle about (2.0, 0, 0.9) m."""


def identification_trajectory(
    robot: Robot, duration: float = 15.0, harmonics: int = 4, seed: int = 0, coverage: float = 0.7
) -> Trajectory:
    """Finite Fourier series per joint (period = duration), scaled into the limits (Fig. 3.6).

    q_j(t) = c_j + Σ_l (a_jl sin(l ω t) + b_jl cos(l ω t)), ω = 2π/duration; each joint spans at most
    ``coverage`` of its range (capped at ±π around the centre), then the amplitude is reduced until
    |q̇| and |q̈| stay inside limits.qd and limits.qdd. Deterministic from the seed.
    """
    rng = np.random.default_rng(seed)
    t = sample_times(duration)
    w = 2 * np.pi / duration
    n = robot.n
    q, qd, qdd = (np.zeros((t.size, n)) for _ in range(3))
    for j in range(n):
        lo, hi = robot.limits.q[j]
        centre = 0.5 * (lo + hi)
        half = min(0.5 * coverage * (hi - lo), np.pi)
        a = rng.normal(size=harmonics) / np.arange(1, harmonics + 1)
        b = rng.normal(size=harmonics) / np.arange(1, harmonics + 1)
        ls = np.arange(1, harmonics + 1)
        s, c = np.sin(np.outer(t, ls * w)), np.cos(np.outer(t, ls * w))
        shape = s @ a + c @ b
        dshape = (c * (ls * w)) @ a - (s * (ls * w)) @ b
        ddshape = -(s * (ls * w) ** 2) @ a - (c * (ls * w) ** 2) @ b
        offset = shape.mean()
        scale = half / max(np.max(np.abs(shape - offset)), 1e-12)
        vmax = min(abs(v) for v in robot.limits.qd[j])
        amax = min(abs(v) for v in robot.limits.qdd[j])
        scale = min(scale, 0.95 * vmax / np.max(np.abs(dshape)), 0.95 * amax / np.max(np.abs(ddshape)))
        q[:, j] = centre + scale * (shape - offset)
        qd[:, j] = scale * dshape
        qdd[:, j] = scale * ddshape
    return Trajectory("identification", t, q, qd, qdd)


KINDS = ("identification", "linear", "circular")
