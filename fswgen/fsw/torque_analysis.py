"""The torque analysis of a robot log (thesis §3.5.4, Tables 3.23–3.24, Fig. 3.22).

Along the log, per joint, the parts of the joint torque and the gearbox output torque measured
through the motor currents:

    TRacc = M(q) q̈,  Hc = H(q, q̇) − G(q) (Coriolis and centrifugal),  G(q),  Ffr(q̇),
    Γ ≈ Nᵀ (kt I)                                                         (eq. 3.46)

with q the log's link-side positions θl (the joints' deflection is small against the motion),
q̇, q̈ their central differences after the zero-phase filters of §4.5. Each torque's interval over
the log (Table 3.23) and its norm |T| = max(|lo|, |hi|) against Γ's,

    pT(T) = |T| / |Γ| × 100 %                                            (eq. 3.47, Table 3.24)

tell which parts matter along this motion (the thesis: the Coriolis and centrifugal torques
stay below 1 % of Γ along the seams, so the rigid part of the model is dominated by G and Ffr).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fswgen.dynamics.numeric import NumericModel
from fswgen.errors import FswgenError
from fswgen.fsw.filters import FilterSettings, central_difference, filter_signal
from fswgen.fsw.robot_log import RobotLog

PARTS = ("TRacc", "Hc", "G", "Ffr", "Gamma")
"""The torques of Table 3.23, in its order; Gamma is the measured one."""


@dataclass(frozen=True)
class TorqueAnalysis:
    """``series[part]`` (P, n) along the log; ``intervals[part]`` (n, 2) [min, max] per joint;
    ``ratios[part]`` (n,) pT in % (eq. 3.47)."""

    t: np.ndarray
    series: dict[str, np.ndarray]
    intervals: dict[str, np.ndarray]
    ratios: dict[str, np.ndarray]


def torque_analysis(numeric: NumericModel, log: RobotLog, filters: FilterSettings | None = None) -> TorqueAnalysis:
    """Eq. 3.46–3.47 along ``log`` with the robot's model (its drives give N and kt)."""
    drives = numeric.robot.drives
    if drives is None:
        raise FswgenError(
            f"{numeric.robot.source}: drives: the torque analysis needs the gear ratios and torque constants (eq. 3.46)"
        )
    q = log.theta_l
    if filters is not None:
        q = filter_signal(q, log.period, filters)
    qd = central_difference(q, log.period)
    qdd = central_difference(qd, log.period)
    M = numeric.inertia_matrix(q)
    G = numeric.gravity(q)
    series = {
        "TRacc": np.einsum("pij,pj->pi", M, qdd),
        "Hc": numeric.bias(q, qd) - G,
        "G": G,
        "Ffr": numeric.friction(qd),
        "Gamma": log.current * np.asarray(drives.torque_constant, dtype=float) @ drives.ratio_matrix(),
    }
    intervals = {part: np.column_stack([s.min(axis=0), s.max(axis=0)]) for part, s in series.items()}
    norm = {part: np.abs(iv).max(axis=1) for part, iv in intervals.items()}
    gamma = np.where(norm["Gamma"] > 0, norm["Gamma"], np.nan)
    ratios = {part: 100.0 * norm[part] / gamma for part in PARTS}
    return TorqueAnalysis(log.t, series, intervals, ratios)
