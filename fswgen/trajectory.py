"""Joint trajectories: the CSV format ``t,q1..qn,qd1..qdn,qdd1..qddn`` (SI units, rad or m).

Reading validates the header, the numbers and the time column; every problem is one line naming
the file, the line and the column.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fswgen.errors import FswgenError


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
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FswgenError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise FswgenError(f"{path}: cannot read: {exc}") from None
    rows = list(csv.reader(io.StringIO(text)))
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    if not rows:
        raise FswgenError(f"{path}: empty trajectory file")
    expected = header(n)
    got = [c.strip() for c in rows[0]]
    if got != expected:
        missing = [c for c in expected if c not in got]
        what = f"missing column '{missing[0]}'" if missing else f"columns must be exactly {','.join(expected)}"
        raise FswgenError(f"{path}: line 1: bad header: {what}")
    data = np.empty((len(rows) - 1, len(expected)))
    for i, row in enumerate(rows[1:], start=2):
        if len(row) != len(expected):
            raise FswgenError(f"{path}: line {i}: expected {len(expected)} values, got {len(row)}")
        for c, cell in enumerate(row):
            try:
                value = float(cell)
            except ValueError:
                raise FswgenError(f"{path}: line {i}: column {expected[c]}: '{cell.strip()}' is not a number") from None
            if not math.isfinite(value):
                raise FswgenError(f"{path}: line {i}: column {expected[c]}: non-finite value")
            data[i - 2, c] = value
    if data.shape[0] < 2:
        raise FswgenError(f"{path}: a trajectory needs at least 2 samples")
    if np.any(np.diff(data[:, 0]) <= 0):
        bad = int(np.argmax(np.diff(data[:, 0]) <= 0)) + 3
        raise FswgenError(f"{path}: line {bad}: column t: time must increase")
    return Trajectory(str(path), data[:, 0], data[:, 1 : 1 + n], data[:, 1 + n : 1 + 2 * n], data[:, 1 + 2 * n :])


def trajectory_csv(traj: Trajectory) -> str:
    """CSV text with 17 significant digits (deterministic)."""
    n = traj.q.shape[1]
    lines = [",".join(header(n))]
    table = np.column_stack([traj.t, traj.q, traj.qd, traj.qdd])
    lines += [",".join(f"{v:.17g}" for v in row) for row in table]
    return "\n".join(lines) + "\n"
