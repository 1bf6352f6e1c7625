"""Joint trajectories: the CSV format ``t,q1..qn,qd1..qdn,qdd1..qddn`` (SI units, rad or m).

Reading validates the header, the numbers and the time column; every problem is one line naming
the file, the line and the column.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fswgen.errors import FswgenError
from fswgen.io.tables import read_table, table_text


@dataclass(frozen=True)
class Trajectory:
    name: str
    t: np.ndarray  # (P,)
    q: np.ndarray  # (P, n)
    qd: np.ndarray
    qdd: np.ndarray

    def until(self, t_end: float) -> Trajectory:
        """The samples with t ≤ t_end."""
        keep = self.t <= t_end
        return Trajectory(self.name, self.t[keep], self.q[keep], self.qd[keep], self.qdd[keep])


def header(n: int) -> list[str]:
    return ["t"] + [f"{p}{j}" for p in ("q", "qd", "qdd") for j in range(1, n + 1)]


def read_trajectory(path: str | Path, n: int) -> Trajectory:
    path = Path(path)
    got, data = read_table(path)
    expected = header(n)
    if got != expected:
        missing = [c for c in expected if c not in got]
        what = f"missing column '{missing[0]}'" if missing else f"columns must be exactly {','.join(expected)}"
        raise FswgenError(f"{path}: line 1: bad header: {what}")
    if data.shape[0] < 2:
        raise FswgenError(f"{path}: a trajectory needs at least 2 samples")
    if np.any(np.diff(data[:, 0]) <= 0):
        bad = int(np.argmax(np.diff(data[:, 0]) <= 0)) + 3
        raise FswgenError(f"{path}: line {bad}: column t: time must increase")
    return Trajectory(str(path), data[:, 0], data[:, 1 : 1 + n], data[:, 1 + n : 1 + 2 * n], data[:, 1 + 2 * n :])


def trajectory_csv(traj: Trajectory) -> str:
    """CSV text with 17 significant digits (deterministic)."""
    return table_text(header(traj.q.shape[1]), np.column_stack([traj.t, traj.q, traj.qd, traj.qdd]), 17)
