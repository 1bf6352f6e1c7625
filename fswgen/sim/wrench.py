"""External wrench on the tool (tool frame): the ``--wrench`` specification of ``fswgen simulate``.

``Fz=9000`` (constant; several components comma-separated, e.g. ``Fz=9000,Fx=-300``), ``Fz=9000@1.0``
(a step at t = 1.0 s), or a CSV file with columns ``t,Fx,Fy,Fz,Cx,Cy,Cz`` (linear interpolation,
held outside its time range). This is the wrench the environment applies to the tool; the plant's
Fe (the wrench the tool exerts on the environment, eq. 2.52) is its opposite.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from fswgen.errors import FswgenError
from fswgen.io.tables import read_table

COMPONENTS = ("Fx", "Fy", "Fz", "Cx", "Cy", "Cz")


def parse_wrench(spec: str) -> Callable[[float], np.ndarray]:
    """The wrench on the tool as a function of time."""
    path = Path(spec)
    if path.suffix.lower() == ".csv" or path.exists():
        return _from_csv(path)
    constant = np.zeros(6)
    steps: list[tuple[int, float, float]] = []
    for part in spec.split(","):
        name, sep, value = part.strip().partition("=")
        if not sep or name not in COMPONENTS:
            raise FswgenError(
                f"--wrench: '{part.strip()}' is not COMPONENT=VALUE[@TIME] (components {', '.join(COMPONENTS)})"
            )
        amount, at, when = value.partition("@")
        try:
            amount_f = float(amount)
            when_f = float(when) if at else None
        except ValueError:
            raise FswgenError(f"--wrench: '{part.strip()}': not a number") from None
        if not math.isfinite(amount_f) or (when_f is not None and not math.isfinite(when_f)):
            raise FswgenError(f"--wrench: '{part.strip()}': not finite")
        if when_f is None:
            constant[COMPONENTS.index(name)] = amount_f
        else:
            steps.append((COMPONENTS.index(name), amount_f, when_f))

    def wrench(t: float) -> np.ndarray:
        out = constant.copy()
        for index, amount, when in steps:
            if t >= when:
                out[index] += amount
        return out

    return wrench


def _from_csv(path: Path) -> Callable[[float], np.ndarray]:
    """The wrench table t,Fx,Fy,Fz,Cx,Cy,Cz (read by the shared table reader: one-line errors)."""
    header, data = read_table(path)
    if header != ["t", *COMPONENTS]:
        raise FswgenError(f"{path}: line 1: the header must be t,{','.join(COMPONENTS)}")
    if data.shape[0] < 1:
        raise FswgenError(f"{path}: needs at least one row")
    if np.any(np.diff(data[:, 0]) <= 0):
        raise FswgenError(f"{path}: column t: time must increase")

    def wrench(t: float) -> np.ndarray:
        return np.array([np.interp(t, data[:, 0], data[:, 1 + i]) for i in range(6)])

    return wrench
