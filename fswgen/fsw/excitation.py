"""The identification seam of thesis §4.5: welding along x at v = 400 mm/min while the axial force
goes from 4000 N to 9000 N, then, at 4.1 s, a z-velocity pulse of 16.7 mm/s for 72 ms that excites
the ḋp term of the force models.

The thesis ran this under force control (the force reference changing 4000 → 9000 N); force
control is designed later (chapter 5), so here the same excitation is produced by position
commands: the commanded tool depth below the contact height is δ(t) = dp(F(t)) + c_z F(t), the
static plunge depth of the planning model at the force reference F(t) plus the robot's static
z compliance c_z = Σ a_j² / Kr_j (a = the z row of the Jacobian) times that force, and the pulse
adds 16.7 mm/s × 72 ms = 1.2 mm. The tool first slides 0.3 s on the surface (dp = 0, no force:
the cell settles, and the plunge-depth methods get a clean contact height), then F(t) rises
smoothly 0 → 4000 N by 0.8 s, holds to 1.5 s, rises to 9000 N by 2.5 s and holds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fswgen.fsw.process import LinearAxialModel, NonlinearAxialModel
from fswgen.kinematics.jacobians import jacobian
from fswgen.kinematics.reference_trajectories import (
    FRONT_SEAMS,
    TOOL_DOWN,
    SeamSettings,
    cartesian_trajectory,
    sample_times,
)
from fswgen.kinematics.trajectory import Trajectory
from fswgen.robot.description import Robot


@dataclass(frozen=True)
class ExcitationSettings:
    low: float = 4000.0  # N
    high: float = 9000.0  # N
    rise: tuple[float, float] = (0.3, 0.8)  # s, 0 → low (before it the tool slides on the surface)
    step: tuple[float, float] = (1.5, 2.5)  # s, low → high
    pulse_start: float = 4.1  # s
    pulse_speed: float = 16.7e-3  # m/s, into the workpiece
    pulse_length: float = 0.072  # s
    duration: float = 7.0  # s


def _smoothstep(t, a: float, b: float):
    s = np.clip((np.asarray(t, dtype=float) - a) / (b - a), 0.0, 1.0)
    return s * s * (3.0 - 2.0 * s)


def force_reference(t, e: ExcitationSettings = ExcitationSettings()):
    """F(t) of the excitation (N)."""
    return e.low * _smoothstep(t, *e.rise) + (e.high - e.low) * _smoothstep(t, *e.step)


def z_compliance(robot: Robot, q: np.ndarray) -> float:
    """c_z = Σ a_j² / Kr_j (m/N): the tool's static base-frame z displacement per newton of vertical force."""
    a = jacobian(robot, q)[2]
    return float(np.sum(a * a / np.asarray(robot.drives.stiffness)))


def identification_seam(
    robot: Robot,
    model: LinearAxialModel | NonlinearAxialModel,
    seam: SeamSettings | None = None,
    excitation: ExcitationSettings = ExcitationSettings(),
) -> Trajectory:
    """The joint trajectory of the §4.5 excitation (12 ms points) from the seam's start point. The
    thesis does not give the pose of its test (IS1505I): by default it runs from the start of
    fswgen's front seam (:data:`FRONT_SEAMS`), 400 mm/min along +x."""
    seam = seam or FRONT_SEAMS
    start = np.array(seam.start)
    near = seam.near_for(robot, start)
    along = seam.unit_direction()
    T = np.eye(4)
    T[:3, :3] = TOOL_DOWN
    T[:3, 3] = start
    from fswgen.kinematics.inverse_geometry import inverse_geometric_model

    q0 = np.array(inverse_geometric_model(robot, T, near=near)[0].q)
    compliance = z_compliance(robot, q0)

    def depth(t: float) -> float:
        f = force_reference(t, excitation)
        pulse = excitation.pulse_speed * np.clip(t - excitation.pulse_start, 0.0, excitation.pulse_length)
        return float(model.depth_for(f) + compliance * f + pulse)

    def position(t: float) -> np.ndarray:
        return start + seam.speed * t * along - np.array([0.0, 0.0, depth(t)])

    h = 1e-5

    def velocity(t: float) -> np.ndarray:
        return (position(t + h) - position(t - h)) / (2 * h)

    def acceleration(t: float) -> np.ndarray:
        return (position(t + h) - 2 * position(t) + position(t - h)) / (h * h)

    return cartesian_trajectory(
        robot, "plunge", sample_times(excitation.duration), position, velocity, acceleration, TOOL_DOWN, near
    )
