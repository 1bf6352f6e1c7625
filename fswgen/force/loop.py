"""The discrete force loop as it runs every 12 ms (thesis §5.5–5.6, Fig. 5.12, 5.19).

Per cycle: the measured axial force through the discrete filter, F_f = F(z) Fzm; the error
e = Fd − F_f; the depth command u = C(z) e (C has the integral action, so u is the whole plunge
correction), sent as a tool-position correction of u along the pressing direction −z7 (the
tool's own axis at the desired pose: force control in z of the tool frame; −z0 for the bundled
seams, whose tool points straight down). Both
filters run as direct-form-II-transposed difference equations; the emitted C and numba code
(:mod:`fswgen.emit.force_code`) are the same equations.

The controller file (``fswgen design-force --json``, format ``fswgen-force-controller/1``) holds
the design and the difference equations; :func:`load_controller` reads it back.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fswgen.errors import FswgenError


@dataclass
class DifferenceEquation:
    """y[k] = Σ b_i u[k−i] − Σ_{i≥1} a_i y[k−i] (a_0 = 1), direct form II transposed."""

    b: np.ndarray
    a: np.ndarray
    state: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.b = np.asarray(self.b, dtype=float)
        self.a = np.asarray(self.a, dtype=float)
        if self.a.size != self.b.size or self.a[0] != 1.0:
            raise FswgenError("difference equation: b and a must have the same length and a[0] = 1")
        self.state = np.zeros(self.a.size - 1)

    def reset(self, output: float, input_value: float = 0.0) -> None:
        """Start in steady state with this input and output (the integrator holds ``output``)."""
        n = self.state.size
        for i in range(n - 1, -1, -1):
            after = self.state[i + 1] if i + 1 < n else 0.0
            self.state[i] = self.b[i + 1] * input_value - self.a[i + 1] * output + after

    def step(self, u: float) -> float:
        y = self.b[0] * u + (self.state[0] if self.state.size else 0.0)
        for i in range(self.state.size):
            after = self.state[i + 1] if i + 1 < self.state.size else 0.0
            self.state[i] = self.b[i + 1] * u - self.a[i + 1] * y + after
        return float(y)


@dataclass
class ForceLoop:
    """The 12 ms force loop: filter, controller, reference; ``depth`` the correction so far."""

    controller: DifferenceEquation
    filter: DifferenceEquation
    reference: Any  # callable t -> Fd (N)
    direction: Any = None  # callable t -> the pressing direction −z7 (base frame, unit); None: −z0
    depth: float = 0.0

    def start(self, fz: float) -> None:
        """Steady state at the current force with no correction."""
        self.filter.reset(fz, fz)
        self.controller.reset(0.0, 0.0)

    def __call__(self, t: float, theta_l: np.ndarray, fz: float) -> np.ndarray:
        """The simulator's correction callback: base-frame tool shift (m)."""
        filtered = self.filter.step(fz)
        self.depth = self.controller.step(float(self.reference(t)) - filtered)
        down = np.array([0.0, 0.0, -1.0]) if self.direction is None else np.asarray(self.direction(t), dtype=float)
        return self.depth * down


def load_controller(path: str | Path) -> dict[str, Any]:
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise FswgenError(f"{path}: no such file") from None
    except json.JSONDecodeError as exc:
        raise FswgenError(f"{path}: not valid JSON ({exc.msg}, line {exc.lineno})") from None
    if not isinstance(data, dict) or data.get("format") != "fswgen-force-controller/1":
        raise FswgenError(f"{path}: format: not a fswgen-force-controller/1 file (fswgen design-force --json)")
    for key in ("controller", "filter"):
        part = data.get("discrete", {}).get(key)
        if not isinstance(part, dict) or not {"b", "a"} <= set(part):
            raise FswgenError(f"{path}: discrete.{key}: missing b, a")
    return data


def pressing_direction(robot, traj):
    """t ↦ −z7 of the tool at the desired pose q_d(t) (base frame): the force loop's direction."""
    from fswgen.kinematics.transforms import frame_transform
    from fswgen.sim.simulator import hermite

    def direction(t: float) -> np.ndarray:
        return -frame_transform(robot, hermite(traj, t)[0])[:3, 2]

    return direction


def loop_from_file(data: dict[str, Any], reference, direction=None) -> ForceLoop:
    d = data["discrete"]
    return ForceLoop(
        DifferenceEquation(d["controller"]["b"], d["controller"]["a"]),
        DifferenceEquation(d["filter"]["b"], d["filter"]["a"]),
        reference,
        direction,
    )


def seam_force_loop(path: str | Path, robot, traj, fz: float, fz_initial: float, fz_step: float) -> ForceLoop:
    """The force loop of a controller file along a seam: the desired force steps from
    ``fz_initial`` to ``fz`` at ``fz_step`` (s), pressing along −z7; started at ``fz_initial``."""

    def reference(t: float) -> float:
        return fz if t >= fz_step else fz_initial

    loop = loop_from_file(load_controller(path), reference, pressing_direction(robot, traj))
    loop.start(fz_initial)
    return loop
