"""The velocity part of H from M by the Lagrange equations (thesis eq. 2.51, 2.54).

With the kinetic energy ½ q̇ᵀ M(q) q̇, the Lagrange equations give
H_i = Σ_j Σ_k Γ_ijk q̇_j q̇_k + G_i with the Christoffel symbols
Γ_ijk = ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i). Collected on eq. 2.54's monomials:

- B_i,(jk) (j < k, the coefficient of q̇_j q̇_k) = ∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i;
- C_ij (the coefficient of q̇_j²) = ∂M_ij/∂q_j − ½ ∂M_jj/∂q_i.

The same identity holds term by term in both forms the derivation keeps: the expanded
polynomial in cos q_j, sin q_j (∂/∂q_j = −sin q_j ∂/∂c_j + cos q_j ∂/∂s_j) and the harmonic form
(∂/∂q_m [a cos(k·q) + b sin(k·q)] = k_m (b cos(k·q) − a sin(k·q)), k unchanged, so the canonical
sign of k is kept). Newton–Euler then only has to run with q̇ = 0, for M and G: the velocity
products that make H the largest part of the expanded model are never formed.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import TypeVar

from sympy.polys.domains import QQ
from sympy.polys.rings import PolyElement

from fswgen.dynamics.symbols import SymbolTable

Harmonic = dict[tuple, tuple[PolyElement, PolyElement]]
_HALF = QQ(1, 2)
T = TypeVar("T")
_ZERO = QQ(0)
_ONE = QQ(1)


def _christoffel(i: int, n: int):
    """(j, k, ((a, b, m, scale), …)) for each of eq. 2.54's monomials q̇_j q̇_k (j ≤ k) of H_i: its
    coefficient is Σ scale · ∂M_ab/∂q_m (0-based; the module docstring's two formulas)."""
    for j in range(n):
        for k in range(j, n):
            if j == k:
                yield j, k, ((i, j, j, _ONE), (j, j, i, -_HALF))
            else:
                yield j, k, ((i, j, k, _ONE), (i, k, j, _ONE), (j, k, i, -_ONE))


def _scaled(poly: PolyElement, scale) -> PolyElement:
    """scale · poly for a rational scale, without the ring's per-coefficient conversion."""
    if scale == 1 or not poly:
        return poly
    return poly.new({m: c * scale for m, c in poly.items()})


def _lower(M: Mapping[tuple[int, int], T], a: int, b: int) -> T:
    return M[(max(a, b), min(a, b))]


def velocity_terms_expanded(M: dict[tuple[int, int], PolyElement], table: SymbolTable) -> list[PolyElement]:
    """H_i − G_i as expanded polynomials, from the expanded M_ab (0-based (a ≥ b) keys)."""
    n = table.n
    R = table.ring
    trig: dict[int, tuple] = {}
    for j in range(1, n + 1):
        if j in table.revolute:
            trig[j - 1] = ("r", table.index(f"c{j}"), table.index(f"s{j}"))
        else:
            trig[j - 1] = ("p", table.index(f"q{j}"))
    qd = [table.index(f"qd{j}") for j in range(1, n + 1)]
    cache: dict[tuple[int, int, int], dict] = {}

    def derivative(a: int, b: int, m: int) -> dict:
        key = (max(a, b), min(a, b), m)
        if key in cache:
            return cache[key]
        out: dict[tuple, object] = {}
        kind = trig[m]
        for monom, coeff in _lower(M, a, b).items():
            if kind[0] == "r":
                ci, si = kind[1], kind[2]
                ec, es = monom[ci], monom[si]
                if ec:  # ∂c/∂q = −s
                    new = list(monom)
                    new[ci] -= 1
                    new[si] += 1
                    t = tuple(new)
                    out[t] = out.get(t, QQ(0)) - ec * coeff
                if es:  # ∂s/∂q = c
                    new = list(monom)
                    new[si] -= 1
                    new[ci] += 1
                    t = tuple(new)
                    out[t] = out.get(t, QQ(0)) + es * coeff
            else:
                e = monom[kind[1]]
                if e:
                    new = list(monom)
                    new[kind[1]] -= 1
                    t = tuple(new)
                    out[t] = out.get(t, QQ(0)) + e * coeff
        cache[key] = {m2: c for m2, c in out.items() if c}
        return cache[key]

    def add(target: dict, terms: dict, scale, j: int, k: int) -> None:
        for monom, coeff in terms.items():
            new = list(monom)
            new[qd[j]] += 1
            new[qd[k]] += 1
            t = tuple(new)
            target[t] = target.get(t, QQ(0)) + scale * coeff

    out = []
    for i in range(n):
        acc: dict = {}
        for j, k, parts in _christoffel(i, n):
            for a, b, m, scale in parts:
                add(acc, derivative(a, b, m), scale, j, k)
        kept = {m: c for m, c in acc.items() if c}
        out.append(R.from_dict(kept) if kept else R(0))
    return out


def velocity_terms_harmonic(
    M: dict[tuple[int, int], Harmonic], table: SymbolTable, done: Callable[[], None] | None = None
) -> list[Harmonic]:
    """H_i − G_i in harmonic form, from the harmonic forms of M_ab (0-based (a ≥ b) keys);
    ``done()`` after each H_i (a progress bar).

    M has no q̇, so each of eq. 2.54's monomials q̇_j q̇_k collects just its own two or three
    derivatives of M, each computed once (keyed by (k, q_p exponents))."""
    n = table.n
    revolute = [j + 1 in table.revolute for j in range(n)]
    cache: dict[tuple[int, int, int], dict] = {}

    def derivative(a: int, b: int, m: int) -> dict:
        key = (max(a, b), min(a, b), m)
        if key in cache:
            return cache[key]
        out: dict[tuple, tuple] = {}
        for (k, qp, _), (ca, sb) in _lower(M, a, b).items():
            if revolute[m]:
                if k[m]:  # (a, b) → (k_m b, −k_m a)
                    out[(k, qp)] = (_scaled(sb, QQ(k[m])), _scaled(ca, QQ(-k[m])))
            elif qp[m]:
                out[(k, (*qp[:m], qp[m] - 1, *qp[m + 1 :]))] = (_scaled(ca, QQ(qp[m])), _scaled(sb, QQ(qp[m])))
        cache[key] = out
        return out

    def combination(parts: list[tuple[dict, object]]) -> dict:
        out: dict[tuple, tuple] = {}
        for terms, scale in parts:
            for key, (a, b) in terms.items():
                if scale != 1:
                    a, b = _scaled(a, scale), _scaled(b, scale)
                old = out.get(key)
                out[key] = (a, b) if old is None else (old[0] + a, old[1] + b)
        return out

    out = []
    for i in range(n):
        terms: Harmonic = {}
        for j, k, parts in _christoffel(i, n):
            qd = tuple((x == j) + (x == k) for x in range(n))
            combined = combination([(derivative(a, b, m), scale) for a, b, m, scale in parts])
            for (kv, qp), (ca, sb) in combined.items():
                if ca or sb:
                    terms[(kv, qp, qd)] = (ca, sb)
        out.append(terms)
        if done is not None:
            done()
    return out
