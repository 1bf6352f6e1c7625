"""cos² + sin² = 1 for the constant angles of a robot's frames (α, γ and joint offsets θ0 that are
not multiples of π/2).

Such an angle's cos and sin enter the ring as named constants (``cos_alpha3``, ``sin_alpha3``; a
rational one, such as cos(π/3) = 1/2, as its number), and Newton–Euler's products leave them in
forms like ``cos_alpha3**2 + sin_alpha3**2`` that are 1. Each pair has a normal form: every power
s^e of the named sine is written s^(e mod 2) (1 − c²)^(e div 2) (the cosine's, when only the
cosine is named). Polynomials in {c^a s^b : b ≤ 1} are a basis of Q[c, s]/(c² + s² − 1), so the
normal form is unique: equal models have equal coefficients, zero terms vanish, and the harmonic
form, the base parameters and the Lagrange H (none of which differentiates by a constant) keep it.
"""

from __future__ import annotations

from math import comb
from typing import Any

import sympy as sp
from sympy.polys.domains import QQ
from sympy.polys.rings import PolyElement

from fswgen.dynamics.symbols import SymbolTable, polynomial

Identity = tuple[int, int | None, Any]
"""(index of the named generator x reduced, index of its partner y or None, y's rational value
when it has no generator): x² = 1 − y²."""


def identities(table: SymbolTable) -> list[Identity]:
    """The ring's (x, y) pairs, from the table's constant angles."""
    out: list[Identity] = []
    for cos_value, sin_value in table.angle_pairs:
        if isinstance(sin_value, str):
            other = cos_value
            x = table.index(sin_value)
        elif isinstance(cos_value, str):
            other = sin_value
            x = table.index(cos_value)
        else:
            continue
        if isinstance(other, str):
            out.append((x, table.index(other), None))
        else:
            value = sp.Rational(other)  # type: ignore[arg-type]
            out.append((x, None, QQ(int(value.p), int(value.q))))
    return out


def reduced(poly: PolyElement, table: SymbolTable) -> PolyElement:
    """``poly`` in the normal form of the table's constant angles (itself when it is already)."""
    rules = identities(table)
    if not rules or not any(monom[x] >= 2 for monom in poly for x, _, _ in rules):
        return poly
    terms: list[tuple[tuple[int, ...], Any]] = list(poly.items())
    for x, y, value in rules:
        out: list[tuple[tuple[int, ...], Any]] = []
        for monom, coeff in terms:
            e = monom[x]
            if e < 2:
                out.append((monom, coeff))
                continue
            half = e // 2
            base = list(monom)
            base[x] = e % 2
            for t in range(half + 1):  # (1 − y²)^half = Σ C(half, t) (−y²)^t
                scale = QQ(comb(half, t) * (-1) ** t)
                if y is None:
                    out.append((tuple(base), coeff * scale * value ** (2 * t)))
                else:
                    new = list(base)
                    new[y] += 2 * t
                    out.append((tuple(new), coeff * scale))
        terms = out
    summed: dict[tuple[int, ...], Any] = {}
    for monom, coeff in terms:
        summed[monom] = summed.get(monom, QQ(0)) + coeff
    return polynomial(poly.ring, {m: c for m, c in summed.items() if c})
