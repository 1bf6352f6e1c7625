"""The identification pipeline of ``fswgen identify`` (thesis §4.5–4.7, Fig. 4.9–4.24): plunge depth
from a robot log, zero-phase filtering of Fzm, dp and ḋp, least squares, and the report.

Dynamic models (``linear``, ``nonlinear``) come from a robot log (:mod:`fswgen.fsw.robot_log`).
Static models (``static``, eq. 4.1–4.5) come from a table of welding tests, one row per test,
columns ``dp, v, rpm`` (m, m/s, rpm) and any of ``Fz, Fx, Fy, Cz`` (N, N·m): Fz is fitted as
K dp^α v^β Ω^λ (eq. 4.1), Fx and Fy as K Fz^α v^β Ω^λ and Cz as K Fz^α Ω^λ (eq. 4.5).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fswgen.dynamics.numeric import NumericModel
from fswgen.errors import FswgenError
from fswgen.fsw.filters import DEFAULT_FILTERS, FilterSettings, filter_signal
from fswgen.fsw.identification import (
    Identified,
    identify_linear,
    identify_nonlinear,
    identify_second_order,
    identify_static,
)
from fswgen.fsw.plunge import PlungeDepth, plunge_depth
from fswgen.fsw.robot_log import RobotLog
from fswgen.io.tables import read_table
from fswgen.robot.description import Robot


@dataclass(frozen=True)
class DynamicIdentification:
    log: RobotLog
    plunge: PlungeDepth
    fz: np.ndarray  # filtered
    dp: np.ndarray  # filtered
    dp_rate: np.ndarray  # filtered
    result: Identified
    filters: FilterSettings
    rate_lowpass: float


def contact_row(fz: np.ndarray, period: float, filters: FilterSettings = DEFAULT_FILTERS) -> int:
    """The last row before the filtered axial force first exceeds 0.5 % of its maximum: the
    contact instant, where dp = 0."""
    smooth = filter_signal(np.asarray(fz, dtype=float), period, filters)
    above = np.nonzero(smooth > 0.005 * smooth.max())[0]
    if above.size == 0 or smooth.max() <= 0:
        raise FswgenError("identification: no contact in the log (Fzm never rises)")
    return max(int(above[0]) - 1, 0)


def identify_dynamic(
    log: RobotLog,
    kind: str,
    method: str,
    model: NumericModel,
    filters: FilterSettings = DEFAULT_FILTERS,
    contact: int | None = None,
    rate_lowpass: float | None = None,
) -> DynamicIdentification:
    """dp by ``method`` from the contact row (default :func:`contact_row`), then the filters on
    Fzm, dp and ḋp (as in §4.5), then the ``kind`` fit.

    ``rate_lowpass`` (Hz) gives ḋp its own low-pass cut-off; by default it shares the others'
    (8.3 Hz, the thesis'). The derivative of an estimated dp carries noise that grows with
    frequency, and noise in a regressor biases least squares towards zero: on the simulated §4.5
    run (observer method) β comes out 8 % low at 8.3 Hz and 4 % low at 4 Hz, while the exact dp
    gives the same parameters (to 0.05 %) at either cut-off, the excitation being slower than 4 Hz."""
    if contact is None:
        contact = contact_row(log.fz, log.period, filters)
    depth = plunge_depth(method, log, model, contact)
    fz, dp = (filter_signal(x, log.period, filters) for x in (log.fz, depth.dp))
    rate_filters = filters if rate_lowpass is None else dataclasses.replace(filters, lowpass=rate_lowpass)
    rate = filter_signal(depth.dp_rate, log.period, rate_filters)
    if kind == "linear":
        result = identify_linear(dp, rate, fz)
    elif kind == "nonlinear":
        result = identify_nonlinear(dp, rate, fz)
    elif kind == "second-order":
        result = identify_second_order(log.t, dp, fz)
    else:
        raise FswgenError(f"--model: '{kind}' is not linear, nonlinear, second-order or static")
    return DynamicIdentification(log, depth, fz, dp, rate, result, filters, rate_filters.lowpass)


STATIC_FORMS = {
    "Fz": ("dp", True),  # eq. 4.1: x = dp, with v
    "Fx": ("Fz", True),  # eq. 4.5: x = Fz
    "Fy": ("Fz", True),
    "Cz": ("Fz", False),  # eq. 4.5: Cz = K Fz^α Ω^λ
}


def identify_static_table(path: str | Path) -> dict[str, Identified]:
    """Every force column of a table of welding tests, by log-linear least squares (eq. 4.2)."""
    header, table = read_table(path)
    columns = {name: table[:, k] for k, name in enumerate(header)}
    for needed in ("dp", "v", "rpm"):
        if needed not in columns:
            raise FswgenError(f"{path}: line 1: missing column {needed} (a static table needs dp, v, rpm and Fz, ...)")
    out = {}
    for name, (x_name, with_v) in STATIC_FORMS.items():
        if name not in columns:
            continue
        if x_name not in columns:
            raise FswgenError(f"{path}: line 1: column {name} needs column {x_name} (eq. 4.5)")
        v = columns["v"] if with_v else None
        out[name] = identify_static(columns[x_name], v, columns["rpm"], columns[name], (x_name, name))
    if not out:
        raise FswgenError(f"{path}: no force column (Fz, Fx, Fy or Cz)")
    return out


def result_dict(result: Identified) -> dict[str, Any]:
    """The JSON form of an identified model: parameters, deviations (eq. 4.39 and widened for
    correlated residuals), relative uncertainties (eq. 4.40), errors, normality."""
    tau = result.correlation_time
    out: dict[str, Any] = {
        "kind": result.kind,
        "parameters": {
            name: {
                "value": float(v),
                "std": float(s),
                "relative_uncertainty": float(s / abs(v)) if v else None,
                "std_correlated": float(s * np.sqrt(tau)),
            }
            for name, v, s in zip(result.names, result.values, result.std, strict=True)
        },
        "residual_correlation_time": tau,
        "errors": {
            "rms_percent": result.errors.rms_percent,
            "max": result.errors.max,
            "mean": result.errors.mean,
            "std": result.errors.std,
        },
        "sigma2": result.sigma2,
        "bias": [float(b) for b in result.bias],
        "normality": {
            "test": "Lilliefors (KS with estimated mean and deviation, Monte Carlo p-value)",
            "statistic": result.normality.statistic,
            "pvalue": result.normality.pvalue,
            "normal_at_5_percent": result.normality.normal,
        },
    }
    if result.two_step is not None:
        out["two_step"] = dict(zip(result.names, map(float, result.two_step), strict=True))
    return out


def dynamic_report(run: DynamicIdentification) -> dict[str, Any]:
    f = run.filters
    return {
        "format": "fswgen-identification/1",
        "log": run.log.path,
        "samples": int(run.log.t.size),
        "period": run.log.period,
        "plunge_method": run.plunge.method,
        "filters": {
            "median": f.median,
            "average": f.average,
            "spindle_rpm": f.spindle_rpm,
            "harmonics": f.harmonics,
            "bandstop_width": f.bandstop_width,
            "lowpass": f.lowpass,
            "order": f.order,
            "rate_lowpass": run.rate_lowpass,
        },
        "model": result_dict(run.result),
    }


def identify_robot_log(
    robot: Robot,
    log_path: str | Path,
    kind: str,
    method: str,
    filters: FilterSettings,
    contact_row: int | None = None,
    rate_lowpass: float | None = None,
    model_dir: Path | None = None,
    progress: Callable[[str], None] | None = None,
) -> tuple[RobotLog, DynamicIdentification]:
    """``fswgen identify`` on a robot log: the plunge depth by ``method`` on the simplified model
    (kt 5 %, kp 1 %, the thesis' observer model; the model cached in ``model_dir``), then the
    linear (eq. 4.30) or nonlinear (eq. 4.45) dynamic force model."""
    from fswgen.dynamics.cache import model_for
    from fswgen.fsw.robot_log import read_robot_log
    from fswgen.simplify.recursive_form import simplified_numeric
    from fswgen.simplify.steps import default_simplification

    if robot.drives is None:
        raise FswgenError(f"{robot.source}: drives: identification from a robot log needs the drives section")
    say = progress or (lambda message: None)
    log = read_robot_log(log_path, robot.n)
    model = model_for(robot, model_dir, progress=progress)[0]
    say("simplifying the model for the plunge-depth methods (kt 5 %, kp 1 %)")
    numeric = simplified_numeric(default_simplification(model))
    say(f"plunge depth by the {method} method, then the {kind} model by least squares")
    return log, identify_dynamic(log, kind, method, numeric, filters, contact_row, rate_lowpass)
