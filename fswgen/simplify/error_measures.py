"""The RMS error measures of the thesis' §3.5 on arrays of states (eq. 3.41–3.44).

Shared by the error analysis (:mod:`fswgen.simplify.accuracy`) and step 4, which holds its
pruning to the harmonic simplification's global error (:mod:`fswgen.simplify.recursive_form`).
"""

from __future__ import annotations

import numpy as np


def rms(x: np.ndarray, axis: int = 0) -> np.ndarray:
    """RMS over the states (axis 0): one value per component."""
    return np.sqrt(np.mean(np.square(x), axis=axis))


def ratio(num: float, den: float) -> float:
    """num / den, with 0 / 0 = 0 and x / 0 = inf (a component that is zero and stays zero)."""
    if den == 0.0:
        return 0.0 if num == 0.0 else float("inf")
    return num / den


def global_ratio(diff_rms: np.ndarray, full_rms: np.ndarray) -> float:
    """Eq. 3.43–3.44 from the components' RMS: sqrt(mean RMS(diff)²) / sqrt(mean RMS(full)²)."""
    return ratio(float(np.sqrt(np.mean(diff_rms**2))), float(np.sqrt(np.mean(full_rms**2))))


def global_rms(exact: np.ndarray, approx: np.ndarray) -> float:
    """Eq. 3.43–3.44 of ``approx`` against ``exact``, (P, …) arrays of P states."""
    return global_ratio(rms(approx - exact), rms(exact))
