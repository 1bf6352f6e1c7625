"""The interval box the simplification holds over (thesis §3.4, Table 3.2, 3.13).

By default the robot's limits; with trajectories, the union of their ranges, each interval
widened by ``margin`` × its width on both sides (a relative margin, so one number serves rad,
m, rad/s and rad/s² alike).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fswgen.errors import FswgenError
from fswgen.kinematics.trajectory import Trajectory
from fswgen.robot.description import Robot


@dataclass(frozen=True)
class Box:
    q: np.ndarray  # (n, 2)
    qd: np.ndarray
    qdd: np.ndarray
    source: str

    def to_json(self) -> dict:
        return {key: [[float(lo), float(hi)] for lo, hi in getattr(self, key)] for key in ("q", "qd", "qdd")}

    def sample(self, points: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """States uniform in the box (q, q̇, q̈), reproducible from the seed."""
        rng = np.random.default_rng(seed)
        n = self.q.shape[0]
        draw = [rng.uniform(b[:, 0], b[:, 1], size=(points, n)) for b in (self.q, self.qd, self.qdd)]
        return draw[0], draw[1], draw[2]


def box_from_limits(robot: Robot) -> Box:
    lim = robot.limits
    if lim is None:
        raise ValueError(f"{robot.source}: no limits")
    return Box(np.array(lim.q), np.array(lim.qd), np.array(lim.qdd), "limits")


def box_from_trajectories(robot: Robot, trajectories: list[Trajectory], margin: float = 0.0) -> Box:
    if margin < 0 or not np.isfinite(margin):
        raise FswgenError(f"--margin must be a non-negative number, got {margin}")
    if not trajectories:
        return box_from_limits(robot)
    parts = []
    for key in ("q", "qd", "qdd"):
        values = np.vstack([getattr(t, key) for t in trajectories])
        lo, hi = values.min(axis=0), values.max(axis=0)
        width = hi - lo
        parts.append(np.column_stack([lo - margin * width, hi + margin * width]))
    names = ", ".join(t.name for t in trajectories)
    return Box(parts[0], parts[1], parts[2], f"trajectories {names} (margin {margin:g})")
