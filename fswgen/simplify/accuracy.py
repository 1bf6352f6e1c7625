"""Error analysis of a simplified model (thesis §3.5, eq. 3.41–3.45).

Per component: e_RMS(Ms_ij) = RMS(Ms_ij − M_ij) / RMS(M_ij) (eq. 3.41; 3.42 for H, likewise
for T) and the maximum absolute error. Global (eq. 3.43–3.44):
e_RMS(Ms) = sqrt(mean_ij RMS(Ms_ij − M_ij)²) / sqrt(mean_ij RMS(M_ij)²) over all n² entries of
M (n entries of H, of T). T = M q̈ + H + Ffr (eq. 3.45), and Ts the same with Ms, Hs, and the
products removed by kw. Errors are fractions (0.01 = 1 %).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fswgen.dynamics.recursive_numeric import RecursiveNumeric
from fswgen.simplify.error_measures import global_ratio, ratio, rms
from fswgen.simplify.recursive_form import simplified_numeric
from fswgen.simplify.steps import Simplification


@dataclass(frozen=True)
class ErrorReport:
    """Errors on one set of states (random in the box, or a trajectory)."""

    points: int
    component_rms: dict[str, float]  # M11.., H1.., T1..
    component_max: dict[str, float]
    global_rms: dict[str, float]  # "M", "H", "T"
    component_scale: dict[str, float] = field(default_factory=dict)  # RMS of each exact component


class ModelPair:
    """The exact model (evaluated by its recursion: the harmonic sums' values to rounding, at a
    fraction of their cost on a 7-axis arm) and the simplified model as it is emitted."""

    def __init__(self, result: Simplification) -> None:
        self.result = result
        self.full = RecursiveNumeric(result.original)
        self.simplified = simplified_numeric(result)  # the form that is emitted (step 4)
        n = result.original.n
        self.kw_mask = np.ones((n, n))
        for k, cols in result.kw_removed.items():
            self.kw_mask[k, list(cols)] = 0.0

    def errors(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> ErrorReport:
        n = self.full.n
        M, Ms = self.full.inertia_matrix(q), self.simplified.inertia_matrix(q)
        H, Hs = self.full.bias(q, qd), self.simplified.bias(q, qd)
        friction = self.full.friction(qd)
        T = np.einsum("pij,pj->pi", M, qdd) + H + friction
        Ts = self.simplified.torque_form(q, qd, qdd)
        if Ts is None:
            Ts = np.einsum("pij,pj->pi", Ms * self.kw_mask, qdd) + Hs + friction
        comp_rms: dict[str, float] = {}
        comp_max: dict[str, float] = {}
        scale: dict[str, float] = {}
        glob: dict[str, float] = {}
        rm_full, rm_diff = rms(M), rms(Ms - M)
        for i in range(n):
            for j in range(i + 1):
                name = f"M{i + 1}{j + 1}"
                comp_rms[name] = ratio(float(rm_diff[i, j]), float(rm_full[i, j]))
                scale[name] = float(rm_full[i, j])
                comp_max[name] = float(np.max(np.abs(Ms[:, i, j] - M[:, i, j])))
        glob["M"] = global_ratio(rm_diff, rm_full)
        for key, full, simp in (("H", H, Hs), ("T", T, Ts)):
            r_full, r_diff = rms(full), rms(simp - full)
            for i in range(n):
                comp_rms[f"{key}{i + 1}"] = ratio(float(r_diff[i]), float(r_full[i]))
                scale[f"{key}{i + 1}"] = float(r_full[i])
                comp_max[f"{key}{i + 1}"] = float(np.max(np.abs(simp[:, i] - full[:, i])))
            glob[key] = global_ratio(r_diff, r_full)
        return ErrorReport(q.shape[0], comp_rms, comp_max, glob, scale)
