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
from typing import NamedTuple

from sympy.polys.rings import PolyElement

from fswgen.dynamics.allocation import fewer_collections
from fswgen.dynamics.base_parameters import (
    BaseParameters,
    base_parameters,
    drop_generators,
    regrouping_rules,
)
from fswgen.dynamics.constant_angles import reduced
from fswgen.dynamics.harmonic import harmonic_forms
from fswgen.dynamics.lagrange import velocity_terms_expanded, velocity_terms_harmonic
from fswgen.dynamics.newton_euler import newton_euler, split_inertia_and_bias
from fswgen.dynamics.symbols import SymbolTable
from fswgen.errors import FswgenError
from fswgen.robot.description import Robot

MODEL_REVISION = 3
"""Revision of the derivation and of the IR it produces. Bump it with any change that alters a
derived model (Newton–Euler, base parameters, harmonic form, coefficient format): cached
``model.json`` files of another revision are derived again."""


class Term(NamedTuple):
    """(a cos(k·q) + b sin(k·q)) · Π q_p^qp · Π q̇^qd (a named tuple: a 7-axis H has 10⁵)."""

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
    """The terms in the IR's order: by q̇ monomial, prismatic monomial, |k|, k."""
    magnitudes: dict[tuple[int, ...], tuple[int, ...]] = {}  # |k| of each distinct k (H: 10⁵ terms, 10³ k)

    def order(key: tuple) -> tuple:
        k, qp, qd = key
        size = magnitudes.get(k)
        if size is None:
            size = magnitudes[k] = tuple(map(abs, k))
        return (qd, qp, size, k)

    return tuple(Term(*key, *terms[key]) for key in sorted(terms, key=order))


def _compressed(terms: tuple[Term, ...]) -> int:
    return sum(1 if any(t.k) else len(t.cos) for t in terms)


MAX_TERMS = 500_000
"""Expanded terms of the model (M and H) above which a derivation stops with a message instead of
exhausting the memory. Measured peaks of derive, simplify and emit (make bench): the Panda's 44,600 terms
0.37 GB, a 9-axis chain's 107,000 terms 0.62 GB (the harmonic form of H, made after this check, is
what takes the memory)."""


INERTIA_SHARE = 5
"""The expanded M and G alone are refused above ``max_terms`` / INERTIA_SHARE terms, before the
harmonic stage, whose memory grows with them: with H, a model expands to 1.9–12× its M and G
(measured: the SCARA 1.9, the oblique arm 5.3, the KR500 7.3, the Panda 10, example-robot-data's
xArm7 with its 1.5708 angles kept 12: 372,000 terms of M and G after 39 s and 1.8 GB of
Newton–Euler, 4.5 million in all, 10 GB at the harmonic stage)."""


def _too_large_before_harmonics(robot: Robot, table: SymbolTable, total: int, max_terms: int) -> str:
    """The one-line refusal of a model whose M and G already expand past ``max_terms`` / INERTIA_SHARE,
    naming the constant angles that multiply its terms when it has some."""
    named = sorted({name.split("_", 1)[1] for pair in table.angle_pairs for name in pair if isinstance(name, str)})
    cause = (
        f"; its constant angles that are not multiples of pi/12 ({', '.join(named)}) multiply the terms (a rounded "
        "pi/2 such as 1.5708: write pi/2, or import urdf --snap-angles)"
        if named
        else ""
    )
    return (
        f"{robot.source}: M and G alone expand to {total} terms, over 1/{INERTIA_SHARE} of the limit of {max_terms} "
        f"(with H a model expands to 1.9-12x its M and G: the Panda's M and G 4464 terms, M and H 44647){cause}; "
        "raise the limit with "
        "derive --max-terms if the memory is there"
    )


@fewer_collections()
def derive_model(
    robot: Robot, progress: Callable[[str], None] | None = None, max_terms: int = MAX_TERMS, steps=None
) -> SymbolicModel:
    """Newton–Euler → M, G → harmonic form → base parameters → H (thesis §3.3, eq. 3.24–3.34).

    Newton–Euler runs with q̇ = 0, which gives M and G; the velocity part of H follows from M by
    the Lagrange equations (eq. 2.51, 2.54; :mod:`fswgen.dynamics.lagrange`), in the harmonic form
    and in the expanded form. The base parameters come from M and G, which determine H.
    ``progress(message)`` as each stage starts, ``steps(count, text)`` a progress bar for the
    harmonic stage (see :func:`fswgen.dynamics.harmonic.harmonic_forms`). More than ``max_terms``
    expanded terms of M and H stops it with a one-line error, and so do more than ``max_terms`` /
    ``INERTIA_SHARE`` of M and G alone, before the harmonic stage."""
    if robot.n > 9:
        raise FswgenError(f"{robot.source}: frames: {robot.n} joints; the model IR supports at most 9")
    say = progress or (lambda message: None)
    rules = regrouping_rules(robot)
    say(f"Newton-Euler at zero joint rates in the exact polynomial ring ({robot.n} joints): M and G")
    dynamics = newton_euler(robot, frozenset(rules[1]), velocities=False)
    table = dynamics.table
    M, G = split_inertia_and_bias(dynamics)
    M = [[reduced(p, table) for p in row] for row in M]  # cos² + sin² = 1 of constant angles
    G = [reduced(g, table) for g in G]
    n = robot.n
    polys = {f"M{i + 1}{j + 1}": M[i][j] for i in range(n) for j in range(i + 1)}
    polys.update({f"G{i + 1}": G[i] for i in range(n)})
    total = sum(len(p) for p in polys.values())
    if total > max_terms // INERTIA_SHARE:
        raise FswgenError(_too_large_before_harmonics(robot, table, total, max_terms))
    say(f"harmonic form of M and G: {len(polys)} components ({total} expanded terms)")
    harmonic = harmonic_forms(polys, table, steps=steps)
    say("base parameters (exact elimination of the regressor's columns)")
    base, final = base_parameters(robot, table, harmonic, rules, eliminated_are_zero=True)
    removed_idx = [table.index(p) for p in base.eliminated if p not in rules[1]]
    M_final = {(i, j): final[f"M{i + 1}{j + 1}"] for i in range(n) for j in range(i + 1)}
    M_expanded = {(i, j): drop_generators(M[i][j], removed_idx) for i in range(n) for j in range(i + 1)}
    gravity = [drop_generators(G[i], removed_idx) for i in range(n)]
    H_expanded = [v + g for v, g in zip(velocity_terms_expanded(M_expanded, table), gravity, strict=True)]
    size = sum(len(p) for p in M_expanded.values()) + sum(len(p) for p in H_expanded)
    if size > max_terms:
        raise FswgenError(
            f"{robot.source}: the model expands to {size} terms, over the limit of {max_terms} "
            "(a 9-axis chain's 107,000 peak at 0.6 GB); raise it with derive --max-terms if the memory is there"
        )
    text = "H = C(q, qd) qd + G by the Lagrange equations (Christoffel symbols of M)"
    if steps is None:
        say(text)
        velocity = velocity_terms_harmonic(M_final, table)
    else:
        with steps(n, text) as bar:
            velocity = velocity_terms_harmonic(M_final, table, lambda: bar.update(1))
    components: dict[str, Component] = {}
    for i in range(n):
        for j in range(i + 1):
            name = f"M{i + 1}{j + 1}"
            terms = _sorted_terms(final[name])
            components[name] = Component(name, terms, len(M_expanded[(i, j)]), _compressed(terms), M_expanded[(i, j)])
    for i in range(n):
        # G's terms (q̇ = 0) come first in the IR's order, then the velocity terms, already in order
        velocity_terms = tuple(Term(k, qp, qd, a, b) for (k, qp, qd), (a, b) in velocity[i].items())
        terms = _sorted_terms(final[f"G{i + 1}"]) + velocity_terms
        components[f"H{i + 1}"] = Component(f"H{i + 1}", terms, len(H_expanded[i]), _compressed(terms), H_expanded[i])
    for i in range(n):
        g_terms = tuple(t for t in components[f"H{i + 1}"].terms if not any(t.qd))
        components[f"G{i + 1}"] = Component(f"G{i + 1}", g_terms, len(gravity[i]), _compressed(g_terms), gravity[i])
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
