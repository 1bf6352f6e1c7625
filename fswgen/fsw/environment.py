"""The workpiece as an environment of the simulator: ``fswgen simulate --process MODEL.yaml``.

The tool is in contact with a horizontal workpiece whose top surface is at the base-frame height
Z0(t) = z0 + dΦ sin(ωΦ t) (eq. 5.97–5.100's zero-force-position disturbance; dΦ = 0 for a flat
surface). The plunge depth is dp = Z0(t) − Z (eq. 4.6) with Z the base-frame z of the true tool
position, ḋp its rate; while dp > 0 the workpiece pushes the tool up (+z0) with the axial force
Fz of the chosen model plus the spindle-frequency oscillation Az sin(2πΩ/60 t + φz) (§5.7); out
of contact there is no force, and the force is clipped at 0 (the material pushes, never pulls,
e.g. when the tool retracts faster than 1/β). The force acts inside every RK4 stage (the environment damping
of the nonlinear model, A dp^α β ≈ 4 MN·s/m at 9 kN, is far too stiff to be sampled at 0.5 ms).

File format (SI units)::

    model: nonlinear            # or linear
    A: 1.781e6                  # nonlinear: Fz = A dp^alpha (1 + beta dp_rate)   [N/m^alpha]
    alpha: 0.870
    beta: 423.1                 # [s/m]
    # linear: Ke [N/m], fe [N s/m], C [N]: Fz = Ke dp + fe dp_rate + C
    surface:
      z0: start                 # [m] base-frame height of the top surface, or 'start': the tool's
                                # height at rest at the trajectory's first point (contact begins)
      amplitude: 0.0            # dPhi [m]
      omega: 0.0                # omegaPhi [rad/s]
    spindle:
      rpm: 1100                 # Omega
      amplitude: 0.0            # Az [N] of the oscillation on Fz
      phase: 0.0                # phiz [rad]
    force_scale: 20000          # [N] the largest force expected: sets the integration step
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fswgen.errors import FswgenError
from fswgen.fsw.process import LinearAxialModel, NonlinearAxialModel, SpindleOscillation
from fswgen.io.yaml_file import as_number, read_yaml

NO_OSCILLATION = SpindleOscillation(0.0, 1100.0)


@dataclass(frozen=True)
class ProcessEnvironment:
    model: LinearAxialModel | NonlinearAxialModel
    z0: float | None  # None: the tool's height at rest at the start
    amplitude: float = 0.0
    omega: float = 0.0
    spindle: SpindleOscillation = NO_OSCILLATION
    force_scale: float = 20000.0
    source: str = ""

    def kind(self) -> float:
        return 1.0 if isinstance(self.model, LinearAxialModel) else 2.0

    def params(self) -> np.ndarray:
        m = self.model
        if isinstance(m, LinearAxialModel):
            return np.array([m.Ke, m.fe, m.C])
        return np.array([m.A, m.alpha, m.beta])

    def contact_rates(self) -> tuple[float, float]:
        """(stiffness ∂Fz/∂dp, damping ∂Fz/∂ḋp) at the force scale, for the integration step."""
        m = self.model
        if isinstance(m, LinearAxialModel):
            return m.Ke, abs(m.fe)
        dp = m.depth_for(self.force_scale)
        return m.stiffness(dp), abs(m.damping(dp))


class _Reader:
    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, field: str, what: str) -> FswgenError:
        return FswgenError(f"{self.path}: {field}: {what}")

    def number(self, data: dict, key: str, where: str, default: float | None = None, positive: bool = False) -> float:
        field = f"{where}{key}"
        if key not in data:
            if default is None:
                raise self.fail(field, "missing")
            return default
        value = as_number(data[key])
        if isinstance(value, str):
            raise self.fail(field, f"{value!r} is not a number")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.fail(field, f"{value!r} is not a finite number")
        if positive and value <= 0:
            raise self.fail(field, f"{value} must be > 0")
        return float(value)

    def section(self, data: dict, key: str) -> dict:
        value = data.get(key, {})
        if not isinstance(value, dict):
            raise self.fail(key, "must be a mapping")
        return value


KNOWN = {"model", "A", "alpha", "beta", "Ke", "fe", "C", "surface", "spindle", "force_scale"}


def load_process(path: Path) -> ProcessEnvironment:
    """Read and validate a process file; one-line errors naming the file and the field."""
    path = Path(path)
    data: Any = read_yaml(path, "process file")
    r = _Reader(path)
    if not isinstance(data, dict):
        raise FswgenError(f"{path}: the process file must be a mapping")
    unknown = sorted(set(data) - KNOWN)
    if unknown:
        raise r.fail(unknown[0], f"unknown field (known: {', '.join(sorted(KNOWN))})")
    kind = data.get("model")
    if kind == "nonlinear":
        model: LinearAxialModel | NonlinearAxialModel = NonlinearAxialModel(
            r.number(data, "A", "", positive=True),
            r.number(data, "alpha", "", positive=True),
            r.number(data, "beta", ""),
        )
    elif kind == "linear":
        model = LinearAxialModel(
            r.number(data, "Ke", "", positive=True), r.number(data, "fe", ""), r.number(data, "C", "", 0.0)
        )
    else:
        raise r.fail("model", f"{kind!r} is not 'linear' or 'nonlinear'")
    surface = r.section(data, "surface")
    z0_raw = surface.get("z0", "start")
    z0 = None if z0_raw == "start" else r.number(surface, "z0", "surface.")
    spindle = r.section(data, "spindle")
    return ProcessEnvironment(
        model,
        z0,
        r.number(surface, "amplitude", "surface.", 0.0),
        r.number(surface, "omega", "surface.", 0.0),
        SpindleOscillation(
            r.number(spindle, "amplitude", "spindle.", 0.0),
            r.number(spindle, "rpm", "spindle.", 1100.0, positive=True),
            r.number(spindle, "phase", "spindle.", 0.0),
        ),
        r.number(data, "force_scale", "", 20000.0, positive=True),
        str(path),
    )


def process_text(model: LinearAxialModel | NonlinearAxialModel, rpm: float, source: str) -> str:
    """A process file (the format above) for an identified axial-force model: a flat surface where
    the tool rests at the trajectory's start, the spindle at ``rpm`` without oscillation. Floats
    are written with repr (exact round trip); ``source`` goes into the header comment."""
    if isinstance(model, NonlinearAxialModel):
        body = [
            "model: nonlinear",
            f"A: {model.A!r}          # N/m^alpha",
            f"alpha: {model.alpha!r}",
            f"beta: {model.beta!r}       # s/m",
        ]
    else:
        body = [
            "model: linear",
            f"Ke: {model.Ke!r}         # N/m",
            f"fe: {model.fe!r}         # N s/m",
            f"C: {model.C!r}  # N",
        ]
    lines = [
        f"# fswgen process file: the axial-force model identified by {source}",
        *body,
        "surface:",
        "  z0: start",
        "  amplitude: 0.0",
        "  omega: 0.0",
        "spindle:",
        f"  rpm: {float(rpm)!r}",
        "  amplitude: 0.0",
        "  phase: 0.0",
    ]
    return "\n".join(lines) + "\n"
