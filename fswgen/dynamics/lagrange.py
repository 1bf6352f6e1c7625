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
from typing import Any, TypeVar

from sympy.polys.domains import QQ
from sympy.polys.rings import PolyElement

from fswgen.dynamics.symbols import SymbolTable, polynomial

Harmonic = dict[tuple, tuple[PolyElement, PolyElement]]
_HALF = QQ(1, 2)
T = TypeVar("T")
_ZERO = QQ(0)
_ONE = QQ(1)
_INTEGERS = {i: QQ(i) for i in range(-32, 33)}
"""Small integers in QQ, made once: a derivative's factors are harmonic orders."""


def _rational(i: int) -> Any:
    """i in QQ (an element of the domain: gmpy2's mpq or sympy's PythonMPQ)."""
    return _INTEGERS.get(i) or QQ(i)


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
    """scale · poly for a non-zero rational scale, without the ring's per-coefficient conversion."""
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
                    out[t] = out.get(t, _ZERO) - ec * coeff
                if es:  # ∂s/∂q = c
                    new = list(monom)
                    new[si] -= 1
                    new[ci] += 1
                    t = tuple(new)
                    out[t] = out.get(t, _ZERO) + es * coeff
            else:
                e = monom[kind[1]]
                if e:
                    new = list(monom)
                    new[kind[1]] -= 1
                    t = tuple(new)
                    out[t] = out.get(t, _ZERO) + e * coeff
        cache[key] = {m2: c for m2, c in out.items() if c}
        return cache[key]

    out = []
    for i in range(n):
        acc: dict = {}
        for j, k, parts in _christoffel(i, n):
            # the Christoffel sum first, then its monomials times q̇_j q̇_k: M has no q̇, so the
            # monomials of distinct (j, k) never meet and go in without a lookup
            combined: dict = {}
            get = combined.get
            for a, b, m, scale in parts:
                for monom, coeff in derivative(a, b, m).items():
                    combined[monom] = get(monom, _ZERO) + (coeff if scale == 1 else scale * coeff)
            qj, qk = qd[j], qd[k]
            for monom, coeff in combined.items():
                if coeff:
                    new = list(monom)
                    new[qj] += 1
                    new[qk] += 1
                    acc[tuple(new)] = coeff
        out.append(polynomial(R, acc))
    return out


def velocity_terms_harmonic(
    M: dict[tuple[int, int], Harmonic], table: SymbolTable, done: Callable[[], None] | None = None
) -> list[Harmonic]:
    """H_i − G_i in harmonic form, from the harmonic forms of M_ab (0-based (a ≥ b) keys), each
    H_i's terms in the IR's order (q̇ monomial, q_p monomial, |k|, k: :func:`fswgen.dynamics.model.
    derive_model` puts G's first and sorts nothing); ``done()`` after each H_i (a progress bar).

    M has no q̇, so each of eq. 2.54's monomials q̇_j q̇_k collects just its own two or three
    derivatives of M, each computed once (keyed by (k, q_p exponents))."""
    n = table.n
    revolute = [j + 1 in table.revolute for j in range(n)]
    cache: dict[tuple[int, int, int], dict] = {}
    # M with equal polynomials made one (the first of them): the Panda's 21,000 coefficients are
    # 2,300 distinct ones, so the scaled copies and sums below are made once per distinct value
    equal: dict[frozenset, PolyElement] = {}

    def first_equal(poly: PolyElement) -> PolyElement:
        return equal.setdefault(frozenset(poly.items()), poly) if poly else poly

    M = {ab: {key: (first_equal(ca), first_equal(sb)) for key, (ca, sb) in terms.items()} for ab, terms in M.items()}

    def derivative(a: int, b: int, m: int) -> dict:
        """∂M_ab/∂q_m as (k, q_p exponents) → (cos poly, its factor, sin poly, its factor): the
        polynomials of M itself, not copied; the factors are applied in ``scaled_derivative``."""
        key = (max(a, b), min(a, b), m)
        if key in cache:
            return cache[key]
        out: dict[tuple, tuple] = {}
        for (k, qp, _), (ca, sb) in _lower(M, a, b).items():
            if not (ca or sb):  # none in a harmonic form; below, every pair is non-zero
                continue
            if revolute[m]:
                if k[m]:  # (a, b) → (k_m b, −k_m a)
                    out[(k, qp)] = (sb, _rational(k[m]), ca, _rational(-k[m]))
            elif qp[m]:
                e = _rational(qp[m])
                out[(k, (*qp[:m], qp[m] - 1, *qp[m + 1 :]))] = (ca, e, sb, e)
        cache[key] = out
        return out

    scaled: dict[tuple[int, object], PolyElement] = {}  # (id of a polynomial of M, factor) → copy

    def scaled_copy(poly: PolyElement, factor) -> PolyElement:
        """factor · poly, each (polynomial, factor) made once: a derivative of M_ab serves up to
        three Christoffel symbols, often with the same factor. M's polynomials outlive the cache,
        so their ids are stable keys."""
        if factor == 1:
            return poly
        key = (id(poly), factor)
        got = scaled.get(key)
        if got is None:
            got = scaled[key] = _scaled(poly, factor)
        return got

    pairs: dict[tuple, dict] = {}

    def scaled_derivative(a: int, b: int, m: int, scale) -> dict:
        """scale · ∂M_ab/∂q_m as (k, q_p exponents) → (cos poly, sin poly), made once for each
        scale (a derivative serves three Christoffel symbols, two with scale 1)."""
        key = (max(a, b), min(a, b), m, scale)
        got = pairs.get(key)
        if got is None:
            got = pairs[key] = {
                k: (scaled_copy(ca, fa * scale), scaled_copy(sb, fb * scale))
                for k, (ca, fa, sb, fb) in derivative(a, b, m).items()
            }
        return got

    sums: dict[tuple[int, ...], PolyElement] = {}

    def summed(parts: list[PolyElement]) -> PolyElement:
        """Σ parts, the first copied by a dict copy, the others' monomials added one by one; each
        distinct sum made once (its parts are shared, so their ids are stable keys)."""
        if len(parts) == 1:
            return parts[0]
        key = tuple(sorted(map(id, parts)))
        got = sums.get(key)
        if got is not None:
            return got
        acc = sums[key] = parts[0].new(parts[0])
        get = acc.get
        for poly in parts[1:]:
            for monom, c in poly.items():
                acc[monom] = get(monom, _ZERO) + c
        for monom in [m for m, c in acc.items() if not c]:
            del acc[monom]
        return acc

    # every key of a derivative: M's (k, q_p exponents), and those with a prismatic joint's
    # exponent lowered by one; ranked once in the IR's order within one q̇ monomial (q_p, |k|, k)
    keys = {(k, qp) for terms in M.values() for k, qp, _ in terms}
    for m in range(n):
        if not revolute[m]:
            keys |= {(k, (*qp[:m], qp[m] - 1, *qp[m + 1 :])) for k, qp in keys if qp[m]}
    ordered = sorted(keys, key=lambda key: (key[1], tuple(map(abs, key[0])), key[0]))
    rank = {key: r for r, key in enumerate(ordered)}

    def combination(parts: list[dict], qd: tuple[int, ...], out: Harmonic) -> None:
        """Adds the sum of two or three scaled derivatives of M to ``out`` as the coefficient of
        the q̇ monomial ``qd``, in the IR's order. Most keys occur in one derivative: their
        polynomials are taken as they are; only the shared keys are summed."""
        shared: set = set()
        for x in range(len(parts)):
            for y in range(x + 1, len(parts)):
                shared |= parts[x].keys() & parts[y].keys()
        merged: dict = {}
        for terms in parts:
            merged.update(terms)
        for key in sorted(merged, key=rank.__getitem__):
            if key not in shared:
                out[(*key, qd)] = merged[key]
                continue
            cos_parts = [terms[key][0] for terms in parts if key in terms and terms[key][0]]
            sin_parts = [terms[key][1] for terms in parts if key in terms and terms[key][1]]
            if not cos_parts and not sin_parts:
                continue
            ring = (cos_parts or sin_parts)[0].ring
            ca = summed(cos_parts) if cos_parts else ring.zero
            sb = summed(sin_parts) if sin_parts else ring.zero
            if ca or sb:
                out[(*key, qd)] = (ca, sb)

    monomials = sorted((tuple((x == j) + (x == k) for x in range(n)), j, k) for j in range(n) for k in range(j, n))
    out = []
    for i in range(n):
        terms: Harmonic = {}
        symbols = {(j, k): parts for j, k, parts in _christoffel(i, n)}
        for qd, j, k in monomials:  # the IR's order: by q̇ monomial first
            parts = symbols[(j, k)]
            combination([scaled_derivative(a, b, m, scale) for a, b, m, scale in parts], qd, terms)
        out.append(terms)
        if done is not None:
            done()
    return out
