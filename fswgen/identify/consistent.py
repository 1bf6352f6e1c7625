"""A physically consistent estimate (Wensing, Kim, Slotine 2017; Sousa & Cortesão 2014).

Each body's standard parameters are written through its pseudo-inertia
J4 = [[½ tr(I) 1 − I, h], [hᵀ, m]] (I the inertia tensor about O_j, h = MS_j, m = M_j): the body is
physically realisable — positive mass, inertia about the centre of mass positive definite, the
triangle inequalities — exactly when J4 is positive definite. With J4 = L Lᵀ + ε 1 (L lower
triangular, 10 numbers per body) every point is consistent, and the base parameters are the
linear map β = B φ of the standard ones (the model's regrouping expressions). scipy's
``least_squares`` then minimises the same weighted torque residual as the unconstrained
estimate, over L and the friction (Coulomb and viscous ≥ 0), from the robot file's parameters.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from fswgen.dynamics.model import SymbolicModel
from fswgen.dynamics.symbols import INERTIAL_NAMES
from fswgen.identify.idim import IdentifiedParameters

_EPS = 1e-9


@dataclass(frozen=True)
class ConsistentEstimate:
    standard: dict[int, dict[str, float]]  # body j → XX … M (Ia from the robot file)
    values: np.ndarray  # the regressor's columns (base parameters, friction, offsets)
    residual_rms: float  # weighted residual RMS, consistent
    unconstrained_residual_rms: float  # the same for the unconstrained estimate
    distance_sigma: np.ndarray  # |consistent − unconstrained| / σ per kept column (0 for the others)


def _base_map(model: SymbolicModel) -> tuple[np.ndarray, list[str]]:
    """(B, standard names): β = B φ over the bodies' ten standard parameters (Ia left out: fixed)."""
    names = [f"{p}{b.j}" for b in model.robot.inertia for p in INERTIAL_NAMES]
    geometry = {sp.Symbol(k): v for k, v in model.robot.geometry.items()}
    symbols = [sp.Symbol(x) for x in names]
    B = np.zeros((len(model.base.parameters), len(names)))
    for row, p in enumerate(model.base.parameters):
        expr = sp.expand(p.expression.xreplace(geometry))
        for col, s in enumerate(symbols):
            B[row, col] = float(expr.coeff(s))
    return B, names


def _pseudo_inertia(body) -> np.ndarray:
    I = body.tensor()
    J = np.zeros((4, 4))
    J[:3, :3] = 0.5 * np.trace(I) * np.eye(3) - I
    J[:3, 3] = J[3, :3] = body.first_moment()
    J[3, 3] = body.M
    return J


def _standard(J: np.ndarray) -> np.ndarray:
    """XX … M of a pseudo-inertia."""
    S = J[:3, :3]
    I = np.trace(S) * np.eye(3) - S
    return np.array([I[0, 0], I[0, 1], I[0, 2], I[1, 1], I[1, 2], I[2, 2], *J[:3, 3], J[3, 3]])


def consistent_estimate(model: SymbolicModel, identified: IdentifiedParameters) -> ConsistentEstimate:
    """The physically consistent estimate closest, in the weighted torque residual, to the log."""
    from scipy.optimize import least_squares

    W, tau, weights = identified.system
    names = list(identified.names)
    B, _ = _base_map(model)
    nb, bodies = B.shape[0], list(model.robot.inertia)
    extra = [k for k, x in enumerate(names) if k >= nb]  # friction (and offsets) after the base parameters
    tril = np.tril_indices(4)
    x0 = []
    for body in bodies:
        J = _pseudo_inertia(body)
        w, V = np.linalg.eigh(J)
        J = V @ np.diag(np.maximum(w, 1e-6 * max(w.max(), 1e-6))) @ V.T  # a consistent start
        x0.extend(np.linalg.cholesky(J)[tril])
    x0.extend(identified.values[extra])
    x0 = np.array(x0)
    lower = np.full(x0.size, -np.inf)
    for i, k in enumerate(extra):
        if names[k].startswith(("Fc", "Fv")):
            lower[10 * len(bodies) + i] = 0.0
            x0[10 * len(bodies) + i] = max(x0[10 * len(bodies) + i], 0.0)
    Ww, tw = W * weights[:, None], tau * weights

    def columns(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        phi = []
        for b in range(len(bodies)):
            L = np.zeros((4, 4))
            L[tril] = x[10 * b : 10 * b + 10]
            phi.extend(_standard(L @ L.T + _EPS * np.eye(4)))
        phi = np.array(phi)
        return np.concatenate([B @ phi, x[10 * len(bodies) :]]), phi

    def residual(x: np.ndarray) -> np.ndarray:
        return Ww @ columns(x)[0] - tw

    result = least_squares(residual, x0, bounds=(lower, np.full(x0.size, np.inf)), x_scale="jac", max_nfev=400)
    values, phi = columns(result.x)
    standard = {
        body.j: dict(zip(INERTIAL_NAMES, (float(v) for v in phi[10 * b : 10 * b + 10]), strict=True))
        for b, body in enumerate(bodies)
    }
    kept = identified.kept
    sigma = np.where(kept, identified.sigma_correlated, np.inf)
    rows = max(tw.size, 1)
    return ConsistentEstimate(
        standard,
        values,
        float(np.sqrt(np.sum(residual(result.x) ** 2) / rows)),
        float(np.sqrt(np.sum((Ww @ identified.values - tw) ** 2) / rows)),
        np.where(kept, np.abs(values - identified.values) / sigma, 0.0),
    )
