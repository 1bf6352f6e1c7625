"""Base (regrouped) inertial parameters (thesis §3.3; Khalil & Dombre ch. 12; conventions.md).

Two stages, both exact:

1. The regrouping rules, from the tip to the base. Revolute joint j: the part of link j that is
   invariant under rotation about z_j — inertia YY_j·diag(1, 1, 0), first moment (0, 0, MZ_j) and
   mass M_j — is welded onto link j−1 (moved with the fixed part of ^{j−1}T_j), leaving
   XXR_j = XX_j − YY_j. Prismatic joint j: link j does not rotate relative to link j−1, so its
   inertia tensor is welded onto link j−1 (rotated by ^{j−1}R_j). Link 1 welds onto the fixed
   base, i.e. those parameters vanish. This reproduces the rules of conventions.md.
2. The special cases, found instead of listed: the model's regressor columns in harmonic form
   (exact rationals, one row per component × harmonic × state monomial × geometry/gravity
   monomial) are reduced by exact Gaussian elimination in parameter order. A zero column is a
   parameter without effect (e.g. XX1R … M1 when axis 1 is parallel to gravity); a column that is
   a rational combination of earlier ones is absorbed into them (e.g. Ia2 into ZZ2R when axis 2 is
   perpendicular to axis 1).

A parameter whose final expression differs from itself gets the suffix R (ZZ4R = ZZ4 + YY5).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy as sp
from sympy.polys.domains import QQ
from sympy.polys.rings import PolyElement

from fswgen.dynamics.symbols import INERTIAL_NAMES, SymbolTable, inertial_parameter_names, polynomial
from fswgen.robot.description import Robot

Harmonic = dict[tuple, tuple[PolyElement, PolyElement]]


@dataclass(frozen=True)
class BaseParameter:
    """One base parameter: its name (R suffix when regrouped), the standard-parameter symbol that
    stands for it in the model polynomials, its expression and its numeric value."""

    name: str
    symbol: str
    expression: sp.Expr
    value: float


@dataclass(frozen=True)
class BaseParameters:
    parameters: tuple[BaseParameter, ...]
    eliminated: tuple[str, ...]  # standard parameters that no longer appear

    def names(self) -> list[str]:
        return [p.name for p in self.parameters]

    def rename(self) -> dict[str, str]:
        """Standard-parameter symbol → base-parameter name."""
        return {p.symbol: p.name for p in self.parameters}


def _rot_x(a):
    return sp.Matrix([[1, 0, 0], [0, sp.cos(a), -sp.sin(a)], [0, sp.sin(a), sp.cos(a)]])


def _rot_z(a):
    return sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])


def _tensor(params: dict[str, sp.Expr], j: int) -> sp.Matrix:
    p = {k: params[f"{k}{j}"] for k in ("XX", "XY", "XZ", "YY", "YZ", "ZZ")}
    return sp.Matrix([[p["XX"], p["XY"], p["XZ"]], [p["XY"], p["YY"], p["YZ"]], [p["XZ"], p["YZ"], p["ZZ"]]])


def _add_body(params: dict[str, sp.Expr], j: int, J: sp.Matrix, MS: sp.Matrix, mass: sp.Expr) -> None:
    for (a, b), key in {(0, 0): "XX", (0, 1): "XY", (0, 2): "XZ", (1, 1): "YY", (1, 2): "YZ", (2, 2): "ZZ"}.items():
        params[f"{key}{j}"] = sp.expand(params[f"{key}{j}"] + J[a, b])
    for i, key in enumerate(("MX", "MY", "MZ")):
        params[f"{key}{j}"] = sp.expand(params[f"{key}{j}"] + MS[i])
    params[f"M{j}"] = sp.expand(params[f"M{j}"] + mass)


def move_body(J: sp.Matrix, MS: sp.Matrix, mass: sp.Expr, R: sp.Matrix, P: sp.Matrix) -> tuple:
    """Inertia about O', first moment and mass of a body given about O in a frame (R, P) from O'.

    J' = R J Rᵀ + M(|P|² 1 − P Pᵀ) + 2(P·m) 1 − P mᵀ − m Pᵀ, MS' = m + M P, m = R MS.
    """
    m = R * MS
    eye = sp.eye(3)
    Jp = R * J * R.T + mass * ((P.T * P)[0] * eye - P * P.T) + 2 * (P.T * m)[0] * eye - P * m.T - m * P.T
    return Jp, m + mass * P


def regrouping_rules(robot: Robot) -> tuple[dict[str, sp.Expr], set[str]]:
    """Stage 1: {standard parameter: regrouped expression} and the eliminated set."""
    names = inertial_parameter_names(robot)
    params = {name: sp.Symbol(name) for name in names}
    eliminated: set[str] = set()
    geometry = {sp.Symbol(k, real=True): sp.Symbol(k) for k in robot.geometry}
    for f in reversed(robot.joint_frames):
        j = f.j
        alpha, gamma = f.alpha.xreplace(geometry), f.gamma.xreplace(geometry)
        d, b = f.d.xreplace(geometry), f.b.xreplace(geometry)
        q = sp.Symbol(f"q{j}", real=True)
        if f.sigma == 0:
            YY, MZ, M = params[f"YY{j}"], params[f"MZ{j}"], params[f"M{j}"]
            params[f"XX{j}"] = sp.expand(params[f"XX{j}"] - YY)
            for key in ("YY", "MZ", "M"):
                params[f"{key}{j}"] = sp.Integer(0)
                eliminated.add(f"{key}{j}")
            r = f.r.xreplace(geometry)
            R = _rot_z(gamma) * _rot_x(alpha)
            P = _rot_z(gamma) * sp.Matrix([d, -r * sp.sin(alpha), b + r * sp.cos(alpha)])
            J = sp.diag(YY, YY, 0)
            Jp, MSp = move_body(J, sp.Matrix([0, 0, MZ]), M, R, P)
            if f.ant > 0:
                _add_body(params, f.ant, Jp, MSp, M)
        else:
            theta = f.theta.xreplace(geometry)
            R = _rot_z(gamma) * _rot_x(alpha) * _rot_z(theta)
            J = _tensor(params, j)
            for key in ("XX", "XY", "XZ", "YY", "YZ", "ZZ"):
                params[f"{key}{j}"] = sp.Integer(0)
                eliminated.add(f"{key}{j}")
            if f.ant > 0:
                _add_body(params, f.ant, R * J * R.T, sp.zeros(3, 1), sp.Integer(0))
        del q
    return params, eliminated


@dataclass
class Regressor:
    """The model's exact regressor in harmonic form, rows numbered once (so that the elimination
    hashes integers, not monomials): row r is the coefficient of the geometry/gravity monomial
    ``heads[r]`` in the polynomial number ``polynomial_of[r]``, which is the coefficient at each of
    the places ``polynomials[polynomial_of[r]]`` = [(component, harmonic key, "c" or "s"), …];
    ``columns[p]`` = {row: rational} of the inertial parameter p. Equal polynomials are one
    polynomial with several places: their rows are equal, so they add nothing to the elimination
    (the Panda's M and G hold 22,600 coefficients, 2,300 distinct)."""

    columns: dict[str, dict[int, Any]]
    polynomial_of: list[int]
    heads: list[tuple]
    polynomials: list[list[tuple]]


def _columns(harmonic: dict[str, Harmonic], table: SymbolTable, kept: list[str]) -> Regressor:
    """The regressor's columns of the parameters ``kept``, linear in the inertial parameters.

    The inertial parameters are the last generators of the ring: a monomial's tail holds one 1
    (its parameter), its head (the rest) names its row within its polynomial."""
    index = {name: table.index(name) for name in kept}
    first = min(table.index(name) for name in table.inertial)
    if sorted(table.index(name) for name in table.inertial) != list(range(first, len(table.ring.symbols))):
        raise AssertionError("inertial parameters must be the last generators of the ring")
    columns: dict[str, dict] = {name: {} for name in kept}
    by_index = {v - first: columns[k] for k, v in index.items()}
    polynomial_of: list[int] = []
    heads: list[tuple] = []
    polynomials: list[list[tuple]] = []
    numbers: dict[frozenset, int] = {}  # a polynomial's terms → its number
    for comp, terms in harmonic.items():
        for key, (a, b) in terms.items():
            for part, poly in (("c", a), ("s", b)):
                if not poly:
                    continue
                value = frozenset(poly.items())
                number = numbers.get(value)
                if number is not None:
                    polynomials[number].append((comp, key, part))
                    continue
                number = numbers[value] = len(polynomials)
                polynomials.append([(comp, key, part)])
                local: dict[tuple, int] = {}
                for monom, coeff in poly.items():
                    tail = monom[first:]
                    if sum(tail) != 1:
                        raise AssertionError("the model must be linear in the inertial parameters")
                    column = by_index.get(tail.index(1))
                    if column is None:
                        continue
                    head = monom[:first]
                    row = local.get(head)
                    if row is None:
                        row = local[head] = len(heads)
                        heads.append(head)
                        polynomial_of.append(number)
                    column[row] = coeff
    return Regressor(columns, polynomial_of, heads, polynomials)


def eliminate_dependencies(
    columns: dict[str, dict], order: list[str]
) -> tuple[list[str], dict[str, dict[str, object]], list[str]]:
    """Stage 2: exact Gaussian elimination of the columns, in ``order``.

    Returns (independent, dependencies, zero): dependencies[p] = {independent q: β} with
    column(p) = Σ β column(q); zero lists the parameters without effect.
    """
    basis: list[tuple[object, dict, dict[str, object]]] = []  # (pivot row, reduced vector, combination)
    independent, zero = [], []
    dependencies: dict[str, dict[str, Any]] = {}
    for name in order:
        vec = dict(columns[name])
        combo: dict[str, Any] = {name: QQ(1)}
        for pivot, bvec, bcombo in basis:
            factor = vec.get(pivot)
            if not factor:
                continue
            for row, value in bvec.items():
                new = vec.get(row, QQ(0)) - factor * value
                if new:
                    vec[row] = new
                else:
                    vec.pop(row, None)
            for p, value in bcombo.items():
                new = combo.get(p, QQ(0)) - factor * value
                if new:
                    combo[p] = new
                else:
                    combo.pop(p, None)
        if not vec:
            if not columns[name]:
                zero.append(name)
            else:
                # 0 = column(name) − Σ …  ⇒ column(name) = −Σ_{q≠name} combo[q] column(q)
                scale = combo.pop(name)
                dependencies[name] = {p: -v / scale for p, v in combo.items()}
            continue
        pivot = next(iter(vec))  # any nonzero entry: the span, hence the result, does not depend on it
        pv = vec[pivot]
        vec = {row: v / pv for row, v in vec.items()}
        combo = {p: v / pv for p, v in combo.items()}
        basis.append((pivot, vec, combo))
        independent.append(name)
    return independent, dependencies, zero


def drop_generators(poly: PolyElement, indices: list[int]) -> PolyElement:
    """``poly`` with the generators at ``indices`` set to 0 (monomials containing them dropped)."""
    if not poly or not indices:
        return poly
    kept = {m: c for m, c in poly.items() if not any(m[i] for i in indices)}
    if len(kept) == len(poly):
        return poly
    return poly.new(kept) if kept else poly.ring.zero  # the coefficients are the ring's already


def zero_parameters(
    harmonic: dict[str, Harmonic], table: SymbolTable, names, touched: set[tuple] | None = None
) -> dict[str, Harmonic]:
    """The components with the given inertial parameters set to 0 (their monomials dropped).

    The model is linear in the inertial parameters, the last generators of the ring: each
    monomial's tail holds exactly one 1, whose position names its parameter. ``touched``, when
    the caller knows it, holds the (component, harmonic key) pairs whose polynomials contain one
    of them: the others are kept as they are, unread.
    """
    first = min(table.index(name) for name in table.inertial)
    removed = {table.index(n) - first for n in names}
    if not removed:
        return harmonic

    def drop(poly: PolyElement) -> PolyElement:
        if not poly:
            return poly
        kept = {m: c for m, c in poly.items() if m[first:].index(1) not in removed}
        return poly if len(kept) == len(poly) else polynomial(poly.ring, kept)

    out: dict[str, Harmonic] = {}
    for comp, terms in harmonic.items():
        new = {}
        for key, (a, b) in terms.items():
            if touched is not None and (comp, key) not in touched:
                new[key] = (a, b)
                continue
            a2, b2 = drop(a), drop(b)
            if a2 or b2:
                new[key] = (a2, b2)
        out[comp] = new
    return out


def geometric_dependencies(
    regressor: Regressor, order: list[str], table: SymbolTable
) -> tuple[list[str], dict[str, dict[str, sp.Expr]]]:
    """Stage 2b: dependencies whose coefficients depend on the geometry (β ∈ QQ(lengths, g)).

    E.g. the SCARA's MX3 = MX2 column + 2·A2·(ZZ2 column). Found numerically (columns evaluated at
    random lengths, incremental least squares in ``order``), then solved and verified exactly
    with sympy on the participating columns. Returns (independent, dependencies).
    """
    columns, heads = regressor.columns, regressor.heads
    polynomial_of = np.asarray(regressor.polynomial_of, dtype=np.int64)
    size = len(regressor.polynomials)
    symbols = [sp.Symbol(str(s)) for s in table.ring.symbols]
    constant_idx = [table.index(n) for n in (*table.geometry, *table.gravity)]
    rng = np.random.default_rng(20260101)
    point = {i: rng.uniform(0.5, 2.0) for i in constant_idx}

    monomial_values: dict[tuple, float] = {}

    def value(head: tuple) -> float:
        scale = monomial_values.get(head)
        if scale is None:
            scale = 1.0
            for i, e in enumerate(head):
                if e:
                    scale *= point[i] ** e
            monomial_values[head] = scale
        return scale

    row_values = np.fromiter((value(h) for h in heads), dtype=np.float64, count=len(heads))
    vectors: dict[str, np.ndarray] = {}

    def numeric(name: str) -> np.ndarray:
        """The column at ``point``: one entry per polynomial, the sum of its rows' values."""
        if name not in vectors:
            column = columns[name]
            rows = np.fromiter(column, dtype=np.int64, count=len(column))
            coeffs = np.fromiter(map(float, column.values()), dtype=np.float64, count=len(column))
            vectors[name] = np.bincount(polynomial_of[rows], weights=coeffs * row_values[rows], minlength=size)
        return vectors[name]

    def exact(name: str) -> dict[int, sp.Expr]:
        """The column as {polynomial number: its coefficient, a polynomial in the geometry}."""
        out: dict[int, sp.Expr] = {}
        for r, coeff in columns[name].items():
            mono = sp.Rational(int(coeff.numerator), int(coeff.denominator))
            for i, e in enumerate(heads[r]):
                if e:
                    mono *= symbols[i] ** e
            at = regressor.polynomial_of[r]
            out[at] = out.get(at, 0) + mono
        return out

    independent: list[str] = []
    orthonormal = np.zeros((0, size))  # rows: the independent columns made orthonormal (Gram-Schmidt, twice)
    dependencies: dict[str, dict[str, sp.Expr]] = {}
    for name in order:
        v = numeric(name)
        r = v.copy()
        for _ in range(2):
            r -= orthonormal.T @ (orthonormal @ r)
        residual = float(np.linalg.norm(r))
        if residual > 1e-9 * max(float(np.linalg.norm(v)), 1e-300):
            independent.append(name)
            orthonormal = np.vstack([orthonormal, r / residual])
            continue
        basis = np.column_stack([numeric(p) for p in independent])
        beta, *_ = np.linalg.lstsq(basis, v, rcond=None)
        used = [independent[i] for i in range(len(independent)) if abs(beta[i]) > 1e-9 * np.abs(beta).max()]
        target = exact(name)
        cols = {p: exact(p) for p in used}
        # square subsystem on well-conditioned rows, solved exactly
        sub = np.column_stack([numeric(p) for p in used])
        chosen: list[int] = []
        for i in np.argsort(-np.abs(sub).max(axis=1)):
            trial = [*chosen, int(i)]
            if np.linalg.matrix_rank(sub[trial]) == len(trial):
                chosen = trial
            if len(chosen) == len(used):
                break
        A = sp.Matrix([[cols[p].get(int(i), 0) for p in used] for i in chosen])
        b = sp.Matrix([target.get(int(i), 0) for i in chosen])
        solution = [sp.factor(sp.cancel(x)) for x in A.LUsolve(b)]
        for row in set(target) | {r for p in used for r in cols[p]}:
            check = target.get(row, 0) - sum(
                beta_p * cols[p].get(row, 0) for beta_p, p in zip(solution, used, strict=False)
            )
            if sp.cancel(check) != 0:
                raise AssertionError(f"dependency of {name} on {used} does not hold exactly")
        dependencies[name] = dict(zip(used, solution, strict=True))
    return independent, dependencies


def base_parameters(
    robot: Robot,
    table: SymbolTable,
    harmonic: dict[str, Harmonic],
    rules: tuple[dict, set] | None = None,
    eliminated_are_zero: bool = False,
) -> tuple[BaseParameters, dict[str, Harmonic]]:
    """Base parameters and the model components rewritten in them.

    ``harmonic`` may be in standard parameters, or already have the parameters eliminated by
    the rules at 0 (``eliminated_are_zero``: Newton–Euler ran with them at 0); ``rules`` avoids
    computing the rules twice.
    """
    expressions, eliminated = rules if rules is not None else regrouping_rules(robot)
    expressions = dict(expressions)
    stage1 = harmonic if eliminated_are_zero else zero_parameters(harmonic, table, sorted(eliminated))
    kept = [name for name in table.inertial if name not in eliminated]
    regressor = _columns(stage1, table, kept)
    columns = regressor.columns
    order = [n for n in kept if not n.startswith("Ia")] + [n for n in kept if n.startswith("Ia")]
    independent, dependencies, zero = eliminate_dependencies(columns, order)
    independent, geometric = geometric_dependencies(regressor, independent, table)
    combos = {d: {p: sp.Rational(str(b)) for p, b in c.items()} for d, c in dependencies.items()}
    combos.update(geometric)
    for dep, combo in combos.items():
        for target, beta in combo.items():
            expressions[target] = sp.expand(expressions[target] + beta * expressions[dep])
    removed = sorted(set(combos) | set(zero))
    places = regressor.polynomials
    touched = {place[:2] for name in removed for r in columns[name] for place in places[regressor.polynomial_of[r]]}
    final = zero_parameters(stage1, table, removed, touched)
    values = {sp.Symbol(k): v for k, v in table.values.items()}
    params = []
    for name in [n for n in table.inertial if n in independent]:
        expr = expressions[name]
        label = name if expr == sp.Symbol(name) else _regrouped_name(name)
        params.append(BaseParameter(label, name, expr, float(expr.xreplace(values))))
    return BaseParameters(tuple(params), tuple(sorted(set(eliminated) | set(removed)))), final


def _regrouped_name(name: str) -> str:
    return name + "R"


__all__ = ["INERTIAL_NAMES", "BaseParameter", "BaseParameters", "base_parameters", "regrouping_rules"]
