"""Vectorised numeric evaluation of the model IR: M, H, G, T and the drive models.

Parameter values are substituted once (:class:`NumericModel`); evaluating P states is then a
few dense numpy operations: phases Q·Kᵀ, cos/sin, the q̇ and prismatic-q monomials, and a sum per
component. T = M q̈ + H + Ffr + extra joint torques (eq. 3.24, 3.45); Me = M + NᵀIaN (eq. 5.62).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import sympy as sp

from fswgen.dynamics.model import SymbolicModel, Term
from fswgen.kinematics.jacobians import jacobian
from fswgen.kinematics.transforms import frame_transform
from fswgen.robot.description import Robot


@dataclass(frozen=True)
class TermArrays:
    """The numerically non-zero terms of a group of sums, stacked for vectorised evaluation.

    cos/sin are computed once per distinct harmonic k, q̇ and prismatic-q monomials once per
    distinct exponent vector; states are processed in chunks to bound memory.
    """

    K: np.ndarray  # (Kd, n) distinct harmonics
    QP: np.ndarray  # (Pd, n) distinct prismatic-q exponent vectors
    QD: np.ndarray  # (Dd, n) distinct q̇ exponent vectors
    kidx: np.ndarray  # (T,) term → row of K
    pidx: np.ndarray  # (T,) term → row of QP
    didx: np.ndarray  # (T,) term → row of QD
    A: np.ndarray  # (T,) cos coefficients
    B: np.ndarray  # (T,) sin coefficients
    count: int  # number of sums (output columns)
    assignment: np.ndarray  # (T, count): 1 where a term belongs to a sum
    prismatic: np.ndarray  # (n,) True for prismatic joints

    CHUNK_ELEMENTS = 8_000_000
    COMPILED_FROM = 512  # states; below this the numpy path is faster than a compiled call

    def evaluate(self, q: np.ndarray, qd: np.ndarray | None = None) -> np.ndarray:
        """Values (P, count) at states q (P, n) and q̇ (P, n)."""
        q = np.asarray(q, dtype=float)
        points = q.shape[0]
        out = np.zeros((points, self.count))
        terms = self.A.size
        if terms == 0:
            return out
        if points >= self.COMPILED_FROM:
            from fswgen.dynamics.compiled_sums import evaluate_arrays

            return evaluate_arrays(self, q, qd, self.prismatic)
        step = max(1, self.CHUNK_ELEMENTS // max(terms, self.K.shape[0]))
        for start in range(0, points, step):
            qc = q[start : start + step]
            phase = qc @ self.K.T
            value = np.cos(phase)[:, self.kidx] * self.A + np.sin(phase)[:, self.kidx] * self.B
            if self.QP.any():
                value *= np.prod(qc[:, None, :] ** self.QP[None, :, :], axis=2)[:, self.pidx]
            if qd is not None and self.QD.any():
                qdc = np.asarray(qd, dtype=float)[start : start + step]
                value *= np.prod(qdc[:, None, :] ** self.QD[None, :, :], axis=2)[:, self.didx]
            out[start : start + step] = value @ self.assignment
        return out


class _Cache(NamedTuple):
    """What one generator-value array has evaluated: each monomial's non-unit factors
    values[i] ** e (a 100-generator monomial is scanned once, not at every coefficient), and each
    polynomial's value (by id, checked by a weak reference: simplification evaluates most
    coefficients two or three times)."""

    factors: dict[tuple, tuple]
    polynomials: dict[int, tuple[weakref.ref, float]]


_CACHES: dict[int, tuple[weakref.ref, _Cache]] = {}
"""Per generator-value array (by id, checked by a weak reference)."""


def _cache_of(values: np.ndarray) -> _Cache:
    entry = _CACHES.get(id(values))
    if entry is not None and entry[0]() is values:
        return entry[1]
    for key in [key for key, (ref, _) in _CACHES.items() if ref() is None]:
        del _CACHES[key]
    cache = _Cache({}, {})
    _CACHES[id(values)] = (weakref.ref(values), cache)
    return cache


def coefficient_value(poly, values: np.ndarray) -> float:
    """Numeric value of a constant polynomial given the value of every ring generator.

    Summed in sorted monomial order, so the value does not depend on how the polynomial was
    built (derived or read back from model.json): same input, same bits. ``values`` is read once
    per monomial and cached with it, and so is the value of ``poly``: change neither in place
    after a call.
    """
    if not poly:
        return 0.0
    return _cached_value(poly, _cache_of(values), values)


def coefficient_values(polys, values: np.ndarray) -> np.ndarray:
    """:func:`coefficient_value` of each polynomial, as an array (the same bits, one cache lookup)."""
    cache = _cache_of(values)
    return np.array([_cached_value(poly, cache, values) if poly else 0.0 for poly in polys], dtype=float)


def _cached_value(poly, cache: _Cache, values: np.ndarray) -> float:
    hit = cache.polynomials.get(id(poly))
    if hit is not None and hit[0]() is poly:
        return hit[1]
    value = _value(poly, cache.factors, values)
    cache.polynomials[id(poly)] = (weakref.ref(poly), value)
    return value


def _value(poly, factors: dict[tuple, tuple], values: np.ndarray) -> float:
    total = 0.0
    for monom, coeff in sorted(poly.items()) if len(poly) > 1 else poly.items():
        powers = factors.get(monom)
        if powers is None:
            powers = factors[monom] = tuple(values[i] ** e for i, e in enumerate(monom) if e)
        term = float(coeff)
        for x in powers:
            term *= x
        total += term
    return total


def joint_friction(robot: Robot, qd: np.ndarray) -> np.ndarray:
    """Ffr = Fc sign(q̇) + Fv q̇ (eq. 3.45), for (n,) or (P, n) joint rates."""
    Fc = np.array([f.Fc for f in robot.friction])
    Fv = np.array([f.Fv for f in robot.friction])
    qd = np.asarray(qd, dtype=float)
    return Fc * np.sign(qd) + Fv * qd


def generator_values(model: SymbolicModel) -> np.ndarray:
    """Value of each ring generator (state generators 0); base symbols take base values."""
    table = model.table
    values = dict(table.values)
    for p in model.base.parameters:
        values[p.symbol] = p.value
    return np.array([values.get(str(s), 0.0) for s in table.ring.symbols])


def term_arrays(model: SymbolicModel, names: list[str], values: np.ndarray | None = None) -> TermArrays:
    """Stacked numeric terms of the named components."""
    return arrays_of_terms([model.components[name].terms for name in names], model.n, model, values)


def arrays_of_terms(
    groups: list[tuple[Term, ...] | list[Term]], n: int, model: SymbolicModel, values: np.ndarray | None = None
) -> TermArrays:
    """Stacked numeric terms of several sums (one output column per group); zero terms dropped."""
    vals = generator_values(model) if values is None else values
    rows = []
    for c, terms in enumerate(groups):
        for t in terms:
            a, b = coefficient_value(t.cos, vals), coefficient_value(t.sin, vals)
            if a != 0.0 or b != 0.0:
                rows.append((t, c, a, b))

    def distinct(vectors: list[tuple[int, ...]]) -> tuple[np.ndarray, np.ndarray]:
        table: dict[tuple[int, ...], int] = {}
        index = np.array([table.setdefault(v, len(table)) for v in vectors], dtype=int)
        return np.array(list(table) or [(0,) * n], dtype=float).reshape(-1, n), index

    K, kidx = distinct([t.k for t, *_ in rows])
    QP, pidx = distinct([t.qp for t, *_ in rows])
    QD, didx = distinct([t.qd for t, *_ in rows])
    A = np.array([a for *_, a, _ in rows])
    B = np.array([b for *_, b in rows])
    S = np.zeros((len(rows), len(groups)))
    S[np.arange(len(rows)), [c for _, c, *_ in rows]] = 1.0
    prismatic = np.array([j in model.table.prismatic for j in range(1, n + 1)])
    return TermArrays(K, QP, QD, kidx, pidx, didx, A, B, len(groups), S, prismatic)


class NumericModel:
    """M(q), H(q, q̇), G(q) and T(q, q̇, q̈) of a model with its robot's parameter values."""

    def __init__(self, model: SymbolicModel, values: np.ndarray | None = None) -> None:
        self.model = model
        self.robot: Robot = model.robot
        self._values = values
        self._BC: TermArrays | None = None
        n = model.n
        self.n = n
        self._m_names = [f"M{i}{j}" for i in range(1, n + 1) for j in range(1, i + 1)]
        self._M = term_arrays(model, self._m_names, values)
        self._H = term_arrays(model, [f"H{i}" for i in range(1, n + 1)], values)
        self._G = term_arrays(model, [f"G{i}" for i in range(1, n + 1)], values)
        self._lower = [(i, j) for i in range(n) for j in range(i + 1)]
        q_symbols = [sp.Symbol(q, real=True) for q in self.robot.joint_names]
        geometry = {sp.Symbol(k, real=True): v for k, v in self.robot.geometry.items()}
        self._extra = {
            j - 1: sp.lambdify([q_symbols], expr.subs(geometry), "numpy")
            for j, expr in self.robot.joint_torques.items()
        }

    @staticmethod
    def _batch(x: np.ndarray, n: int) -> tuple[np.ndarray, bool]:
        x = np.asarray(x, dtype=float)
        return (x.reshape(1, n), True) if x.ndim == 1 else (x, False)

    def inertia_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q): (n, n) or (P, n, n), symmetric."""
        Q, single = self._batch(q, self.n)
        lower = self._M.evaluate(Q)
        M = np.zeros((Q.shape[0], self.n, self.n))
        for c, (i, j) in enumerate(self._lower):
            M[:, i, j] = lower[:, c]
            M[:, j, i] = lower[:, c]
        return M[0] if single else M

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """H(q, q̇) = B(q)(q̇q̇) + C(q)(q̇²) + G(q) (eq. 3.26)."""
        Q, single = self._batch(q, self.n)
        QD, _ = self._batch(qd, self.n)
        H = self._H.evaluate(Q, QD)
        return H[0] if single else H

    def gravity(self, q: np.ndarray) -> np.ndarray:
        Q, single = self._batch(q, self.n)
        G = self._G.evaluate(Q)
        return G[0] if single else G

    def coriolis_centrifugal(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(B(q), C(q)) of eq. 3.26: B is n × n(n−1)/2 over (q̇q̇) = [q̇1q̇2, …, q̇(n−1)q̇n], C is n × n over q̇²."""
        if self._BC is None:
            from fswgen.dynamics.model import coriolis_centrifugal_terms, velocity_pairs

            groups = []
            for i in range(self.n):
                Bi, Ci = coriolis_centrifugal_terms(self.model, i)
                groups += [Bi[p] for p in velocity_pairs(self.n)] + [Ci[a] for a in range(self.n)]
            self._BC = arrays_of_terms(groups, self.n, self.model, self._values)
        Q, single = self._batch(q, self.n)
        pairs = self.n * (self.n - 1) // 2
        values = self._BC.evaluate(Q).reshape(Q.shape[0], self.n, pairs + self.n)
        B, C = values[:, :, :pairs], values[:, :, pairs:]
        return (B[0], C[0]) if single else (B, C)

    def friction(self, qd: np.ndarray) -> np.ndarray:
        """Ffr = Fc sign(q̇) + Fv q̇ (eq. 3.45)."""
        return joint_friction(self.robot, qd)

    def extra_torques(self, q: np.ndarray) -> np.ndarray:
        """The robot file's ``joint_torques`` (e.g. the axis-2 gravity compensator)."""
        Q, single = self._batch(q, self.n)
        out = np.zeros_like(Q)
        for j, function in self._extra.items():
            out[:, j] = function(Q.T)
        return out[0] if single else out

    def torque(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """The joint torques the motors deliver, M(q) q̈ + H(q, q̇) + Ffr(q̇) + Textra(q) (eq. 3.24):
        the model's T of eq. 3.45 (what the error analysis and the emitted ``T`` compute) plus the
        robot file's ``joint_torques`` (``Textra``)."""
        M = self.inertia_matrix(q)
        return (
            np.einsum("...ij,...j->...i", M, np.asarray(qdd, dtype=float))
            + self.bias(q, qd)
            + self.friction(qd)
            + self.extra_torques(q)
        )

    def equivalent_inertia(self, q: np.ndarray) -> np.ndarray:
        """Me(q) = M(q) + Nᵀ Ia N (eq. 5.62); M itself when the robot has no drives."""
        M = self.inertia_matrix(q)
        drives = self.robot.drives
        if drives is None:
            return M
        N = drives.ratio_matrix()
        return M + N.T @ np.diag(drives.rotor_inertia) @ N

    def equivalent_friction(self, qd: np.ndarray) -> np.ndarray:
        """Ffe(q̇) = Ffr(q̇) + Nᵀ Ffm(N q̇) (eq. 5.63)."""
        qd = np.asarray(qd, dtype=float)
        out = self.friction(qd)
        drives = self.robot.drives
        if drives is None:
            return out
        N = drives.ratio_matrix()
        motor_rate = np.einsum("ij,...j->...i", N, qd)
        Fc = np.array([f.Fc for f in drives.friction])
        Fv = np.array([f.Fv for f in drives.friction])
        motor = Fc * np.sign(motor_rate) + Fv * motor_rate
        return out + np.einsum("ji,...j->...i", N, motor)


def external_wrench_torque(robot: Robot, q: np.ndarray, wrench_tool: np.ndarray) -> np.ndarray:
    """Jᵀ(q) Fe for a wrench Fe = [f; m] on the tool, expressed in the tool frame (eq. 2.46, 3.24)."""
    T = frame_transform(robot, q)
    R = T[..., :3, :3]
    w = np.asarray(wrench_tool, dtype=float)
    base = np.concatenate(
        [np.einsum("...ij,...j->...i", R, w[..., :3]), np.einsum("...ij,...j->...i", R, w[..., 3:])], axis=-1
    )
    return np.einsum("...ji,...j->...i", jacobian(robot, q), base)


def christoffel_matrix(numeric: NumericModel, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """C̃(q, q̇) with C̃ q̇ = B(q)(q̇q̇) + C(q)(q̇²) (eq. 3.26), C̃_ij = Σ_k c_ijk q̇_k.

    c_ijk = B_i,(jk)/2 for j ≠ k and c_ijj = C_ij: the Christoffel symbols of M, for which
    Ṁ − 2C̃ is skew-symmetric. One configuration.
    """
    from fswgen.dynamics.model import coriolis_centrifugal_terms

    model = numeric.model
    n = model.n
    values = generator_values(model)
    q = np.asarray(q, dtype=float)
    qd = np.asarray(qd, dtype=float)

    def value(terms: list[Term]) -> float:
        total = 0.0
        for t in terms:
            phase = float(np.dot(t.k, q))
            prismatic = float(np.prod(q ** np.array(t.qp)))
            total += (
                coefficient_value(t.cos, values) * np.cos(phase) + coefficient_value(t.sin, values) * np.sin(phase)
            ) * prismatic
        return total

    out = np.zeros((n, n))
    for i in range(n):
        B, C = coriolis_centrifugal_terms(model, i)
        for (a, b), terms in B.items():
            c = value(terms) / 2.0
            out[i, a] += c * qd[b]
            out[i, b] += c * qd[a]
        for a, terms in C.items():
            out[i, a] += value(terms) * qd[a]
    return out
