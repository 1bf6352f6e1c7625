"""The model IR: every component of M, H and G as a harmonic sum (thesis §3.3–3.4, eq. 3.33).

A component is Σ_terms (a·cos(k·q) + b·sin(k·q)) · Π q_p^e (prismatic joints) · Π q̇_j^e_j, with a and
b exact polynomials in the base parameters, geometry names and gravity G1..G3. The harmonic form
is canonical (k's first non-zero entry positive), so term counts and comparisons are well
defined. :func:`derive_model` builds it from a robot; :func:`model_to_json` /
:func:`model_from_json` write and read ``generated/<robot>/model.json``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from fractions import Fraction

import sympy as sp
from sympy.polys.domains import QQ
from sympy.polys.rings import PolyElement

from fswgen import __version__
from fswgen.baseparams import BaseParameter, BaseParameters, base_parameters, regrouping_rules, zero_parameters
from fswgen.dynamics import SymbolTable, build_symbol_table, newton_euler, split_inertia_and_bias
from fswgen.errors import FswgenError
from fswgen.harmonic import harmonic_forms
from fswgen.robot import Robot

FORMAT = "fswgen-model/1"


@dataclass(frozen=True)
class Term:
    """(a cos(k·q) + b sin(k·q)) · Π q_p^qp · Π q̇^qd."""

    k: tuple[int, ...]
    qp: tuple[int, ...]
    qd: tuple[int, ...]
    cos: PolyElement
    sin: PolyElement


@dataclass(frozen=True)
class Component:
    name: str
    terms: tuple[Term, ...]
    expanded: int  # monomials of the expanded sum-of-products form, in base parameters
    compressed: int  # terms after step 1 (conventions.md)
    expanded_form: PolyElement | None = None  # that form itself (c_j, s_j, q_j, qd_j and parameters)


@dataclass(frozen=True)
class SymbolicModel:
    """The exact model of a robot in base parameters."""

    robot: Robot
    table: SymbolTable
    base: BaseParameters
    components: dict[str, Component]

    @property
    def n(self) -> int:
        return self.robot.n

    def component(self, name: str) -> Component:
        return self.components[name]

    def names(self, prefix: str) -> list[str]:
        return [c for c in self.components if re.fullmatch(prefix + r"\d+", c)]


def component_names(n: int) -> list[str]:
    """M_ij (i ≥ j, row-major lower triangle), then H_i, then G_i."""
    names = [f"M{i}{j}" for i in range(1, n + 1) for j in range(1, i + 1)]
    return names + [f"H{i}" for i in range(1, n + 1)] + [f"G{i}" for i in range(1, n + 1)]


def mij(i: int, j: int) -> str:
    """Name of M_ij for 1-based i, j (the stored lower triangle)."""
    return f"M{max(i, j)}{min(i, j)}" if max(i, j) < 10 else f"M{max(i, j)}_{min(i, j)}"


def _sorted_terms(terms: dict) -> tuple[Term, ...]:
    def order(item):
        (k, qp, qd), _ = item
        return (qd, qp, tuple(abs(x) for x in k), k)

    return tuple(Term(k, qp, qd, a, b) for (k, qp, qd), (a, b) in sorted(terms.items(), key=order))


def _compressed(terms: tuple[Term, ...]) -> int:
    return sum(1 if any(t.k) else len(t.cos) for t in terms)


def derive_model(robot: Robot) -> SymbolicModel:
    """Newton–Euler → M, H → harmonic form → base parameters (thesis §3.3, eq. 3.24–3.34)."""
    if robot.n > 9:
        raise FswgenError(f"{robot.source}: frames: {robot.n} joints; the model IR supports at most 9")
    rules = regrouping_rules(robot)
    dynamics = newton_euler(robot, frozenset(rules[1]))
    table = dynamics.table
    M, H = split_inertia_and_bias(dynamics)
    n = robot.n
    polys = {f"M{i + 1}{j + 1}": M[i][j] for i in range(n) for j in range(i + 1)}
    polys.update({f"H{i + 1}": H[i] for i in range(n)})
    harmonic = harmonic_forms(polys, table)
    base, final = base_parameters(robot, table, harmonic, rules)
    removed = [p for p in base.eliminated if p not in rules[1]]
    removed_idx = [table.index(p) for p in removed]
    qd_idx = [table.index(f"qd{j}") for j in range(1, n + 1)]

    def expanded(poly: PolyElement, gravity_only: bool = False) -> PolyElement:
        kept = {}
        for m, c in poly.items():
            if any(m[i] for i in removed_idx):
                continue
            if gravity_only and any(m[i] for i in qd_idx):
                continue
            kept[m] = c
        return table.ring.from_dict(kept) if kept else table.ring(0)

    components: dict[str, Component] = {}
    for name in polys:
        terms = _sorted_terms(final[name])
        form = expanded(polys[name])
        components[name] = Component(name, terms, len(form), _compressed(terms), form)
    for i in range(1, n + 1):
        g_terms = tuple(t for t in components[f"H{i}"].terms if not any(t.qd))
        form = expanded(H[i - 1], True)
        components[f"G{i}"] = Component(f"G{i}", g_terms, len(form), _compressed(g_terms), form)
    ordered = {name: components[name] for name in component_names(n)}
    return SymbolicModel(robot, table, base, ordered)


# --------------------------------------------------------------------------------------------
# B, C views (eq. 3.26)
# --------------------------------------------------------------------------------------------


def velocity_pairs(n: int) -> list[tuple[int, int]]:
    """(q̇q̇) ordering of eq. 3.26: (1,2), (1,3), …, (n−1,n), 0-based."""
    return [(a, b) for a in range(n) for b in range(a + 1, n)]


def coriolis_centrifugal_terms(model: SymbolicModel, i: int) -> tuple[dict, dict]:
    """({(a, b): terms of B_i,(ab)}, {a: terms of C_ia}) from H_i (0-based i, a, b)."""
    n = model.n
    B: dict[tuple[int, int], list[Term]] = {p: [] for p in velocity_pairs(n)}
    C: dict[int, list[Term]] = {a: [] for a in range(n)}
    for t in model.components[f"H{i + 1}"].terms:
        nz = [j for j, e in enumerate(t.qd) if e]
        if not nz:
            continue
        if len(nz) == 1 and t.qd[nz[0]] == 2:
            C[nz[0]].append(t)
        elif len(nz) == 2 and t.qd[nz[0]] == 1 and t.qd[nz[1]] == 1:
            B[(nz[0], nz[1])].append(t)
        else:
            raise AssertionError(f"H{i + 1} has a q̇ monomial {t.qd} that is not quadratic")
    return B, C


# --------------------------------------------------------------------------------------------
# Coefficient strings
# --------------------------------------------------------------------------------------------


def coefficient_symbols(model: SymbolicModel) -> list[str]:
    """Printed name of every ring generator (base-parameter names for inertial symbols)."""
    rename = model.base.rename()
    return [rename.get(str(s), str(s)) for s in model.table.ring.symbols]


def format_polynomial(poly: PolyElement, names: list[str]) -> str:
    """A deterministic, sympy-parsable string: '-L5*MX6/2 - XZ6/2'."""
    if not poly:
        return "0"
    pieces = []
    for monom, coeff in poly.items():
        factors = [names[i] if e == 1 else f"{names[i]}**{e}" for i, e in enumerate(monom) if e]
        c = Fraction(int(coeff.numerator), int(coeff.denominator))
        body = "*".join(sorted(factors))
        pieces.append((body, c))
    pieces.sort(key=lambda p: (p[0] == "", p[0]))
    out = []
    for body, c in pieces:
        sign = "-" if c < 0 else "+"
        num, den = abs(c.numerator), c.denominator
        text = (body if num == 1 else f"{num}*{body}") if body else str(num)
        if den != 1:
            text += f"/{den}"
        out.append((sign, text))
    first_sign, first = out[0]
    result = ("-" if first_sign == "-" else "") + first
    for sign, text in out[1:]:
        result += f" {sign} {text}"
    return result


_TERM = re.compile(r"\s*([+-])\s*")


def parse_polynomial(text: str, ring, index: dict[str, int]) -> PolyElement:
    """Inverse of :func:`format_polynomial` (its output only; no general expressions)."""
    text = text.strip()
    if text == "0":
        return ring(0)
    if not text.startswith("-"):
        text = "+" + text
    parts = _TERM.split(text)[1:]
    terms: dict[tuple, object] = {}
    width = len(ring.symbols)
    for sign, body in zip(parts[0::2], parts[1::2], strict=True):
        den = 1
        if "/" in body:
            body, den_text = body.rsplit("/", 1)
            den = int(den_text)
        num = 1
        exps = [0] * width
        for factor in body.split("*") if "**" not in body else _split_factors(body):
            if not factor:
                continue
            name, _, power = factor.partition("^")
            if name.isdigit():
                num *= int(name)
            else:
                exps[index[name]] += int(power) if power else 1
        value = QQ(num, den) * (-1 if sign == "-" else 1)
        key = tuple(exps)
        terms[key] = terms.get(key, QQ(0)) + value
    return ring.from_dict({k: v for k, v in terms.items() if v})


def _split_factors(body: str) -> list[str]:
    return body.replace("**", "^").split("*")


# --------------------------------------------------------------------------------------------
# JSON
# --------------------------------------------------------------------------------------------


def model_to_json(model: SymbolicModel) -> dict:
    """The ``fswgen-model/1`` document (README, "model.json"); sorted and deterministic."""
    names = coefficient_symbols(model)
    robot = model.robot
    has_prismatic = bool(model.table.prismatic)
    components = {}
    for name, comp in model.components.items():
        terms = []
        for t in comp.terms:
            entry = {"k": list(t.k), "qd": list(t.qd)}
            if has_prismatic:
                entry["q"] = list(t.qp)
            entry["cos"] = format_polynomial(t.cos, names)
            entry["sin"] = format_polynomial(t.sin, names)
            terms.append(entry)
        components[name] = {"counts": {"expanded": comp.expanded, "compressed": comp.compressed}, "terms": terms}
        if comp.expanded_form is not None:
            components[name]["expanded"] = format_polynomial(comp.expanded_form, names)
    geometry = {k: model.table.values[k] for k in model.table.geometry}
    return {
        "format": FORMAT,
        "generator": f"fswgen {__version__}",
        "robot": {"name": robot.name, "sha256": robot.sha256},
        "joints": list(robot.joint_names),
        "joint_types": [f.kind for f in robot.joint_frames],
        "parameters": {
            "base": {p.name: {"expression": str(p.expression), "value": p.value} for p in model.base.parameters},
            "eliminated": list(model.base.eliminated),
            "geometry": geometry,
            "gravity": {f"G{i + 1}": robot.gravity[i] for i in range(3)},
        },
        "components": components,
    }


def model_from_json(data: dict, robot: Robot) -> SymbolicModel:
    """Rebuild the IR from ``model_to_json`` output for the same robot (the derivation cache)."""
    table, _ = build_symbol_table(robot)
    rename_back = {}
    params = []
    for name, entry in data["parameters"]["base"].items():
        symbol = name[:-1] if name.endswith("R") and name[:-1] in table.inertial else name
        rename_back[name] = symbol
        params.append(BaseParameter(name, symbol, sp.sympify(entry["expression"]), float(entry["value"])))
    order = {name: i for i, name in enumerate(table.inertial)}
    params.sort(key=lambda p: order[p.symbol])
    base = BaseParameters(tuple(params), tuple(data["parameters"]["eliminated"]))
    index = {str(s): i for i, s in enumerate(table.ring.symbols)}
    for printed, symbol in rename_back.items():
        index[printed] = index[symbol]
    n = robot.n
    components = {}
    for name, entry in data["components"].items():
        terms = []
        for t in entry["terms"]:
            qp = tuple(t.get("q", [0] * n))
            terms.append(
                Term(
                    tuple(t["k"]),
                    qp,
                    tuple(t["qd"]),
                    parse_polynomial(t["cos"], table.ring, index),
                    parse_polynomial(t["sin"], table.ring, index),
                )
            )
        counts = entry["counts"]
        form = parse_polynomial(entry["expanded"], table.ring, index) if "expanded" in entry else None
        components[name] = Component(
            name, tuple(terms), counts.get("expanded", 0), counts.get("compressed", len(terms)), form
        )
    ordered = {name: components[name] for name in component_names(n) if name in components}
    return SymbolicModel(robot, table, base, ordered)


__all__ = [
    "Component",
    "SymbolicModel",
    "Term",
    "component_names",
    "derive_model",
    "model_from_json",
    "model_to_json",
    "zero_parameters",
]
