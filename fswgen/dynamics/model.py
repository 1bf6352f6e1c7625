"""The model IR: every component of M, H and G as a harmonic sum (thesis §3.3–3.4, eq. 3.33).

A component is Σ_terms (a·cos(k·q) + b·sin(k·q)) · Π q_p^e (prismatic joints) · Π q̇_j^e_j, with a and
b exact polynomials in the base parameters, geometry names and gravity G1..G3. The harmonic form
is canonical (k's first non-zero entry positive), so term counts and comparisons are well
defined. :func:`derive_model` builds it from a robot; :func:`model_to_json` /
:func:`model_from_json` write and read ``model.json``.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass

from sympy.polys.rings import PolyElement

from fswgen.dynamics.base_parameters import (
    BaseParameters,
    base_parameters,
    regrouping_rules,
)
from fswgen.dynamics.harmonic import harmonic_forms
from fswgen.dynamics.newton_euler import newton_euler, split_inertia_and_bias
from fswgen.dynamics.symbols import SymbolTable
from fswgen.errors import FswgenError
from fswgen.robot.description import Robot

MODEL_REVISION = 1
"""Revision of the derivation and of the IR it produces. Bump it with any change that alters a
derived model (Newton–Euler, base parameters, harmonic form, coefficient format): cached
``model.json`` files of another revision are derived again."""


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


MAX_TERMS = 250_000
"""Expanded terms of the joint torques above which a derivation stops with a message instead of
exhausting the memory. Measured peaks: the Panda's 124,000 terms 1.3 GB; a 9-axis chain's 337,000
terms over 15 GB in the harmonic stage (memory grows faster than the terms)."""


def derive_model(
    robot: Robot, progress: Callable[[str], None] | None = None, max_terms: int = MAX_TERMS, steps=None
) -> SymbolicModel:
    """Newton–Euler → M, H → harmonic form → base parameters (thesis §3.3, eq. 3.24–3.34);
    ``progress(message)`` as each stage starts, ``steps(count, text)`` a progress bar for the
    harmonic stage (see :func:`fswgen.dynamics.harmonic.harmonic_forms`). More than ``max_terms``
    expanded terms in the joint torques stops it with a one-line error."""
    if robot.n > 9:
        raise FswgenError(f"{robot.source}: frames: {robot.n} joints; the model IR supports at most 9")
    say = progress or (lambda message: None)
    rules = regrouping_rules(robot)
    say(f"Newton-Euler in the exact polynomial ring ({robot.n} joints)")
    dynamics = newton_euler(robot, frozenset(rules[1]))
    total = sum(len(t) for t in dynamics.torques)
    if total > max_terms:
        raise FswgenError(
            f"{robot.source}: the joint torques expand to {total} terms, over the limit of {max_terms} "
            "(the Panda's 124,000 peak at 1.3 GB, a 9-axis chain's 337,000 at over 15 GB); "
            "raise it with derive --max-terms if the memory is there"
        )
    table = dynamics.table
    M, H = split_inertia_and_bias(dynamics)
    n = robot.n
    polys = {f"M{i + 1}{j + 1}": M[i][j] for i in range(n) for j in range(i + 1)}
    polys.update({f"H{i + 1}": H[i] for i in range(n)})
    say(f"harmonic form of {len(polys)} components ({total} expanded terms)")
    harmonic = harmonic_forms(polys, table, steps=steps)
    say("base parameters (exact elimination of the regressor's columns)")
    base, final = base_parameters(robot, table, harmonic, rules, eliminated_are_zero=True)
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
