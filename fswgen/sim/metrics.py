"""Figures of merit of a simulated seam (thesis §3.6, Fig. 3.23, 4.8–4.9; §5.6): how far the tool
deflects, how well the observer estimates the tool position and the axial force, and how closely
the tool follows the seam."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fswgen.kinematics.transforms import frame_transform
from fswgen.observer import ObserverResult
from fswgen.robot.description import Robot
from fswgen.sim.simulator import SimLog


def rms_norm(vectors: np.ndarray) -> float:
    """√(mean ‖v‖²) over the rows."""
    return float(np.sqrt(np.mean(np.sum(np.asarray(vectors) ** 2, axis=1))))


@dataclass(frozen=True)
class ObserverFigures:
    deflection: float  # m, RMS of true tool − where the motor side puts it (DGM of θl)
    position_error: float  # m, RMS of estimated − true tool position
    fz_error: float  # N, RMS of F̂z − Fz (on the tool)
    fz: float  # N, RMS of the true Fz on the tool

    @property
    def position_ratio(self) -> float:
        return self.position_error / self.deflection

    @property
    def force_ratio(self) -> float:
        return self.fz_error / self.fz


def observer_figures(robot: Robot, log: SimLog, estimate: ObserverResult, after: float) -> ObserverFigures:
    """The observer's errors over the log rows with t ≥ ``after``."""
    keep = log.t >= after
    rigid = frame_transform(robot, log.theta_l[keep])[:, :3, 3]
    fz_true = -log.wrench[keep, 2]  # the log holds the tool's wrench on the environment
    return ObserverFigures(
        deflection=rms_norm(log.tool[keep] - rigid),
        position_error=rms_norm(estimate.tool[keep] - log.tool[keep]),
        fz_error=float(np.sqrt(np.mean((estimate.wrench[keep, 2] - fz_true) ** 2))),
        fz=float(np.sqrt(np.mean(fz_true**2))),
    )


def tool_path_error(log: SimLog, after: float = -np.inf) -> float:
    """m, RMS distance between the true and the desired tool position for t ≥ ``after``."""
    keep = log.t >= after
    return rms_norm(log.tool[keep] - log.tool_desired[keep])


def rms(values: np.ndarray) -> float:
    """√(mean v²)."""
    return float(np.sqrt(np.mean(np.square(values))))


def tool_path_errors(robot: Robot, log: SimLog) -> tuple[np.ndarray, np.ndarray]:
    """(across, along) per log row: the distance of the true tool position from the desired one
    across the tool's axis z7, and its signed component along z7 (m). Under force control the
    along-axis part is the plunge correction the loop commands, not a path error."""
    error = log.tool - log.tool_desired
    axis = frame_transform(robot, log.q)[:, :3, 2]
    along = np.sum(error * axis, axis=1)
    across = np.linalg.norm(error - along[:, None] * axis, axis=1)
    return across, along
