"""The three steps of the interval simplification and the kw step (thesis §3.4, Fig. 3.3–3.4).

Units. Step 2 and step 3 act on the *units* of a component: each non-constant harmonic term
A·cos(k·q − φ)·Π q̇^e (one per (k, q̇ monomial)), and the constant part of each q̇ monomial
(k = 0). A unit counts as 1 term, the constant part as its number of parameter monomials (the
thesis' counting, conventions.md).

- Step 1 (eq. 3.33–3.34): the IR is already in harmonic form. With the robot's values,
  parameters whose value is exactly 0 are set to 0 and units whose coefficients then vanish are
  dropped; this is not credited to the simplification.
- Step 2 (eq. 3.31): a unit T_i is removed if |T_i| ≤ kt · g(|T_1|, …, |T_m|) within its
  component, g = max (default), sum or rms of the interval norms.
- Step 3 (eq. 3.32, our reading): in each remaining unit, for each base parameter P_s in its
  coefficients, in parameter order: if |T_j − T_j(P_s = 0)| ≤ kp · |T_j| (interval norms, T_j
  as it stands after the previous parameters), P_s is set to 0 in that unit.
- kw (eq. 3.39–3.40): in W_k = Σ_i M_ki q̈_i the products with |M_ki q̈_i| ≤ kw · max_i |M_ki q̈_i|
  are removed from the torque T (M itself keeps them).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np
from sympy.polys.rings import PolyElement

from fswgen.dynamics.base_parameters import drop_generators
from fswgen.dynamics.model import Component, SymbolicModel, Term
from fswgen.dynamics.numeric import coefficient_values, generator_values
from fswgen.simplify import intervals as iv
from fswgen.simplify.box import Box

NORMS = ("max", "sum", "rms")
FORMS = ("auto", "harmonic")


@dataclass(frozen=True)
class Settings:
    kt: float = 0.05
    kp: float = 0.01
    kw: float = 0.0
    norm: str = "max"
    form: str = "auto"  # "auto": step 4, the recursive form where it is cheaper; "harmonic": steps 1-3 only

    def to_json(self) -> dict:
        return {"kt": self.kt, "kp": self.kp, "kw": self.kw, "norm": self.norm, "form": self.form}

    def updated(self, **values) -> Settings:
        """These settings with every given value that is not None replaced."""
        return dataclasses.replace(self, **{k: v for k, v in values.items() if v is not None})


@dataclass
class Unit:
    component: str
    k: tuple[int, ...]
    qp: tuple[int, ...]
    qd: tuple[int, ...]
    cos: PolyElement
    sin: PolyElement

    def count(self) -> int:
        return 1 if any(self.k) else len(self.cos)


@dataclass
class ComponentSteps:
    """Counts and intervals of one component through the steps."""

    name: str
    symbolic: int
    compressed: int = 0
    pruned: int = 0
    simplified: int = 0
    intervals: dict[str, tuple[float, float]] = field(default_factory=dict)
    ratios: tuple[float, ...] = ()  # |T_i| / max |T_i| after step 1 (Fig. 3.5)


@dataclass(frozen=True)
class Simplification:
    """The result: the simplified model (same IR), what each step did, and the settings."""

    original: SymbolicModel
    simplified: SymbolicModel
    settings: Settings
    box: Box
    steps: dict[str, ComponentSteps]
    negligible: tuple[str, ...]  # non-zero base parameters absent from the simplified M and H
    zero_valued: tuple[str, ...]  # base parameters whose value is 0 (dropped in step 1)
    kw_removed: dict[int, tuple[int, ...]]  # row k (0-based) → columns i removed from W_k
    recursive: dict = field(default_factory=dict)  # "M"/"H"/"T" → PrunedGraph: emitted in the recursive form


# --------------------------------------------------------------------------------------------
# Intervals of units
# --------------------------------------------------------------------------------------------


class UnitIntervals:
    """Vectorised natural interval extensions of units over a box."""

    def __init__(self, box: Box) -> None:
        self.q = (box.q[:, 0], box.q[:, 1])
        self.qd = (box.qd[:, 0], box.qd[:, 1])

    def of(self, K: np.ndarray, QP: np.ndarray, QD: np.ndarray, a: np.ndarray, b: np.ndarray) -> iv.Interval:
        """Intervals of (a cos(k·q) + b sin(k·q)) Π q_p^e Π q̇^e written as A cos(k·q − φ)·…"""
        K = np.asarray(K, dtype=float).reshape(-1, self.q[0].size)
        amplitude = np.hypot(a, b)
        phase = np.arctan2(b, a)
        kpos, kneg = np.maximum(K, 0), np.minimum(K, 0)
        lo = kpos @ self.q[0] + kneg @ self.q[1] - phase
        hi = kpos @ self.q[1] + kneg @ self.q[0] - phase
        slack = 4e-16 * (np.abs(K) @ np.maximum(np.abs(self.q[0]), np.abs(self.q[1])) + np.abs(phase) + 1)
        harmonic = np.any(K != 0, axis=1)
        c = iv.cos((lo - slack, hi + slack))
        c = (np.where(harmonic, c[0], 1.0), np.where(harmonic, c[1], 1.0))
        value = iv.scale(c, np.where(harmonic, amplitude, a))
        for j in range(K.shape[1]):
            if np.any(QD[:, j]):
                value = iv.mul(value, iv.power((self.qd[0][j], self.qd[1][j]), QD[:, j]))
            if np.any(QP[:, j]):
                value = iv.mul(value, iv.power((self.q[0][j], self.q[1][j]), QP[:, j]))
        return value


def _coefficients(units: list[Unit], values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return coefficient_values([u.cos for u in units], values), coefficient_values([u.sin for u in units], values)


def _arrays(units: list[Unit]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return (
        np.array([u.k for u in units], dtype=float),
        np.array([u.qp for u in units], dtype=float),
        np.array([u.qd for u in units], dtype=float),
    )


def units_interval(
    units: list[Unit], box_iv: UnitIntervals, values: np.ndarray, n: int, coefficients: tuple | None = None
) -> iv.Interval:
    """Each unit's interval over the box; ``coefficients`` (a, b), when the caller has them."""
    if not units:
        return np.zeros(0), np.zeros(0)
    a, b = coefficients if coefficients is not None else _coefficients(units, values)
    K, QP, QD = _arrays(units)
    return box_iv.of(K.reshape(-1, n), QP.reshape(-1, n), QD.reshape(-1, n), a, b)


def sum_interval(x: iv.Interval) -> tuple[float, float]:
    if x[0].size == 0:
        return (0.0, 0.0)
    lo, hi = float(np.sum(x[0])), float(np.sum(x[1]))
    eps = 4e-16 * float(np.sum(np.abs(x[0])) + np.sum(np.abs(x[1])))
    return (lo - eps, hi + eps)


def expanded_interval(component: Component, model: SymbolicModel, box: Box, values: np.ndarray) -> tuple[float, float]:
    """Natural interval extension of the expanded sum-of-products form (the 'before' of step 1).

    Each monomial's interval is its coefficient times the exact ranges of its powers of cos q_j,
    sin q_j, q_j (prismatic) and q̇_j; vectorised over the monomials.
    """
    poly = component.expanded_form
    if poly is None or not poly:
        return (0.0, 0.0)
    table = model.table
    ranges: dict[int, tuple[float, float]] = {}
    for j in range(1, model.n + 1):
        lo, hi = (np.array(v) for v in box.q[j - 1])
        if j in table.revolute:
            c, s = iv.cos((lo, hi)), iv.sin((lo, hi))
            ranges[table.index(f"c{j}")] = (float(c[0]), float(c[1]))
            ranges[table.index(f"s{j}")] = (float(s[0]), float(s[1]))
        else:
            ranges[table.index(f"q{j}")] = (float(lo), float(hi))
        ranges[table.index(f"qd{j}")] = (float(box.qd[j - 1][0]), float(box.qd[j - 1][1]))
    items = sorted(poly.items())  # a fixed order: same bits whether derived or read from model.json
    monoms = np.array([m for m, _ in items], dtype=np.int64)
    coeffs = np.array([float(c) for _, c in items])
    state = sorted(ranges)
    constants = [i for i in range(monoms.shape[1]) if i not in ranges]
    scale = coeffs * np.prod(np.where(monoms[:, constants] > 0, values[constants] ** monoms[:, constants], 1.0), axis=1)
    value = (np.ones(len(coeffs)), np.ones(len(coeffs)))
    for i in state:
        e = monoms[:, i]
        if np.any(e):
            low, high = ranges[i]
            value = iv.mul(value, iv.power((np.full(len(e), low), np.full(len(e), high)), e))
    return sum_interval(iv.scale(value, scale))


# --------------------------------------------------------------------------------------------
# The steps
# --------------------------------------------------------------------------------------------


def _units_of(component: Component) -> list[Unit]:
    return [Unit(component.name, t.k, t.qp, t.qd, t.cos, t.sin) for t in component.terms]


def _aggregate(norms: np.ndarray, how: str) -> float:
    if norms.size == 0:
        return 0.0
    if how == "max":
        return float(norms.max())
    if how == "sum":
        return float(norms.sum())
    return float(np.sqrt(np.mean(norms**2)))


def _parameter_parts(poly: PolyElement, indices: list[int]) -> dict[int, PolyElement]:
    """{generator index: the monomials of ``poly`` that contain it}, for the given indices (the
    base parameters: the model is linear in them, so the parts are disjoint)."""
    groups: dict[int, dict] = {}
    for monom, coeff in poly.items():
        for index in indices:
            if monom[index]:
                groups.setdefault(index, {})[monom] = coeff
    return {index: poly.new(terms) for index, terms in groups.items()}


def drop_zero_valued(
    component: Component, zero_idx: list[int], values: np.ndarray
) -> tuple[list[Unit], np.ndarray, np.ndarray]:
    """Step 1 (§3.4.1): the component's exact harmonic units, without the zero-valued base
    parameters, and without the units that then vanish or whose coefficients evaluate to 0; with
    the kept units' coefficient values (a, b)."""
    units = []
    for u in _units_of(component):
        u.cos, u.sin = drop_generators(u.cos, zero_idx), drop_generators(u.sin, zero_idx)
        if u.cos or u.sin:
            units.append(u)
    a, b = _coefficients(units, values)
    nonzero = (a != 0) | (b != 0)
    return [u for u, keep in zip(units, nonzero, strict=True) if keep], a[nonzero], b[nonzero]


def prune_terms(units: list[Unit], unit_iv: iv.Interval, settings: Settings) -> tuple[list[Unit], np.ndarray, tuple]:
    """Step 2, eq. 3.31: remove the units whose interval norm is at most kt · g(norms) over the box.
    Returns (kept units, their norms, every unit's norm over the largest)."""
    norms = iv.norm(unit_iv) if units else np.zeros(0)
    ratios: tuple[float, ...] = ()
    if norms.size and norms.max() > 0:
        ratios = tuple(float(x) for x in norms / norms.max())
    threshold = settings.kt * _aggregate(norms, settings.norm)
    keep = norms > threshold
    return [u for u, k in zip(units, keep, strict=True) if k], norms[keep], ratios


def prune_parameters(
    units: list[Unit],
    norms: np.ndarray,
    base_index: dict[str, int],
    box_iv: UnitIntervals,
    values: np.ndarray,
    kp: float,
) -> list[Unit]:
    """Step 3, eq. 3.32: in each unit, zero the base parameters whose part of the unit has an
    interval norm at most kp of the unit's (the unit's norm updated after each removal)."""
    indices = list(base_index.values())
    for u, current in zip(units, norms, strict=True):
        cos_parts, sin_parts = _parameter_parts(u.cos, indices), _parameter_parts(u.sin, indices)
        present = [i for i in indices if i in cos_parts or i in sin_parts]
        if not present:
            continue
        zero = u.cos.ring.zero
        parts = [(cos_parts.get(i, zero), sin_parts.get(i, zero)) for i in present]
        K, QP, QD = _arrays([u])
        rows = len(parts)
        # The parts are disjoint, so each one's norm is independent of the removals before it.
        part_norms = iv.norm(
            box_iv.of(
                np.repeat(K, rows, axis=0),
                np.repeat(QP, rows, axis=0),
                np.repeat(QD, rows, axis=0),
                coefficient_values([c for c, _ in parts], values),
                coefficient_values([s for _, s in parts], values),
            )
        )
        for (part_c, part_s), part_norm in zip(parts, part_norms, strict=True):
            if float(part_norm) <= kp * current:
                u.cos, u.sin = u.cos - part_c, u.sin - part_s
                current = float(iv.norm(box_iv.of(K, QP, QD, *_coefficients([u], values)))[0])
    return [u for u in units if u.cos or u.sin]


def simplify(model: SymbolicModel, box: Box, settings: Settings) -> Simplification:
    """Steps 1–3 and kw on M, H (and so G, B, C) of ``model`` over ``box`` (Fig. 3.3–3.4):
    :func:`drop_zero_valued`, :func:`prune_terms` (eq. 3.31), :func:`prune_parameters`
    (eq. 3.32) per component, then :func:`prune_products_kw` (eq. 3.40) on the simplified M;
    with ``settings.form`` "auto", step 4 (:mod:`fswgen.simplify.recursive_form`) on the
    recursion."""
    if settings.norm not in NORMS:
        raise ValueError(f"norm must be one of {NORMS}")
    if settings.form not in FORMS:
        raise ValueError(f"form must be one of {FORMS}")
    values = generator_values(model)
    table = model.table
    n = model.n
    box_iv = UnitIntervals(box)
    base_index = {p.name: table.index(p.symbol) for p in model.base.parameters}
    zero_valued = tuple(p.name for p in model.base.parameters if p.value == 0.0)
    zero_idx = [base_index[name] for name in zero_valued]
    steps: dict[str, ComponentSteps] = {}
    simplified_units: dict[str, list[Unit]] = {}
    names = [c for c in model.components if not c.startswith("G")]
    for name in names:
        comp = model.components[name]
        record = ComponentSteps(name, comp.compressed)
        record.intervals["expanded"] = expanded_interval(comp, model, box, values)
        units, a, b = drop_zero_valued(comp, zero_idx, values)
        unit_iv = units_interval(units, box_iv, values, n, (a, b))
        record.compressed = sum(u.count() for u in units)
        record.intervals["compressed"] = sum_interval(unit_iv)
        units, norms, record.ratios = prune_terms(units, unit_iv, settings)
        record.pruned = sum(u.count() for u in units)
        record.intervals["pruned"] = sum_interval(units_interval(units, box_iv, values, n))
        units = prune_parameters(units, norms, base_index, box_iv, values, settings.kp)
        record.simplified = sum(u.count() for u in units)
        record.intervals["simplified"] = sum_interval(units_interval(units, box_iv, values, n))
        steps[name] = record
        simplified_units[name] = units
    simplified = _rebuild(model, simplified_units)
    present: set[int] = set()
    for units in simplified_units.values():
        for u in units:
            for poly in (u.cos, u.sin):
                for monom in poly:
                    present.update(i for i, e in enumerate(monom) if e)
    negligible = tuple(p for p, index in base_index.items() if p not in zero_valued and index not in present)
    kw_removed = prune_products_kw(simplified, box, settings, values)
    result = Simplification(model, simplified, settings, box, steps, negligible, zero_valued, kw_removed)
    if settings.form == "harmonic":
        return result
    from fswgen.simplify.recursive_form import recursive_forms  # it builds on this module

    forms = recursive_forms(result)
    return dataclasses.replace(result, recursive=forms)


def _rebuild(model: SymbolicModel, units: dict[str, list[Unit]]) -> SymbolicModel:
    components: dict[str, Component] = {}
    for name, comp in model.components.items():
        if name.startswith("G"):
            continue
        terms = tuple(Term(u.k, u.qp, u.qd, u.cos, u.sin) for u in units[name])
        components[name] = Component(name, terms, comp.expanded, sum(u.count() for u in units[name]))
    for i in range(1, model.n + 1):
        g_terms = tuple(t for t in components[f"H{i}"].terms if not any(t.qd))
        components[f"G{i}"] = Component(
            f"G{i}", g_terms, model.components[f"G{i}"].expanded, sum(1 if any(t.k) else len(t.cos) for t in g_terms)
        )
    ordered = {name: components[name] for name in model.components}
    return SymbolicModel(model.robot, model.table, model.base, ordered)


def prune_products_kw(
    model: SymbolicModel, box: Box, settings: Settings, values: np.ndarray
) -> dict[int, tuple[int, ...]]:
    """Eq. 3.39–3.40 on the simplified M: which products M_ki q̈_i leave W_k = Σ_i M_ki q̈_i
    (those whose interval norm is at most kw of the row's largest)."""
    if settings.kw <= 0:
        return {}
    n = model.n
    box_iv = UnitIntervals(box)
    entry_norm = np.zeros((n, n))
    for i in range(n):
        for j in range(i + 1):
            comp = model.components[f"M{i + 1}{j + 1}"]
            units = _units_of(comp)
            m_iv = sum_interval(units_interval(units, box_iv, values, n))
            mi = (np.array(m_iv[0]), np.array(m_iv[1]))
            for row, col in ((i, j), (j, i)):
                qdd = (np.array(box.qdd[col, 0]), np.array(box.qdd[col, 1]))
                entry_norm[row, col] = float(iv.norm(iv.mul(mi, qdd)))
    removed = {}
    for k in range(n):
        limit = settings.kw * entry_norm[k].max()
        cols = tuple(int(i) for i in np.nonzero(entry_norm[k] <= limit)[0])
        if cols:
            removed[k] = cols
    return removed


_DEFAULT: dict[tuple, Simplification] = {}


def default_simplification(model: SymbolicModel) -> Simplification:
    """The default simplification (kt 5 %, kp 1 %) over the joint limits, which the simulated
    cell's observer and the plunge-depth methods run on; computed once per process for a robot
    file (its sha256 and limits: the model is the file's), since it is the same every time."""
    from fswgen.simplify.box import box_from_limits

    robot = model.robot
    box = box_from_limits(robot)
    key = (robot.sha256, box.q.tobytes(), box.qd.tobytes(), box.qdd.tobytes(), robot.friction)
    if key not in _DEFAULT:
        _DEFAULT[key] = simplify(model, box, Settings())
    return _DEFAULT[key]
