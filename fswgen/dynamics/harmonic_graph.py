"""The harmonic sums on builder values (thesis §3.4, eq. 3.37).

cos(k·q) and sin(k·q) are built from the sin/cos of each joint by complex products,
e^{ik·q} = Π_j (cos q_j + i sin q_j)^{k_j}, so that only 2n trigonometric calls remain and the
partial products are shared between terms and components (the builder's common subexpressions).
The coefficients a, b of each term are the constants computed offline.
"""

from __future__ import annotations

from fswgen.dynamics.graph import Builder, Function, cost
from fswgen.dynamics.model import SymbolicModel, Term, mij
from fswgen.dynamics.numeric import coefficient_value, generator_values
from fswgen.dynamics.recursive_graph import friction_values


class HarmonicBasis:
    """cos(k·q), sin(k·q) and q̇ monomials on demand, shared."""

    def __init__(self, b: Builder, model: SymbolicModel) -> None:
        self.b = b
        self.model = model
        self.n = model.n
        self._power: dict[tuple[int, int], tuple] = {}
        self._harmonic: dict[tuple[int, ...], tuple] = {(0,) * self.n: (1.0, 0.0)}
        self._mono: dict[tuple, object] = {}

    def _joint_power(self, j: int, m: int):
        """(cos m q_j, sin m q_j) for m ≥ 1 by repeated complex products."""
        key = (j, m)
        if key in self._power:
            return self._power[key]
        b = self.b
        if m == 1:
            q = b.input("q", j)
            value = (b.cos(q), b.sin(q))
        else:
            c1, s1 = self._joint_power(j, 1)
            cm, sm = self._joint_power(j, m - 1)
            value = (b.sub(b.mul(cm, c1), b.mul(sm, s1)), b.add(b.mul(sm, c1), b.mul(cm, s1)))
        self._power[key] = value
        return value

    def harmonic(self, k: tuple[int, ...]):
        """(cos k·q, sin k·q), built joint by joint from the last non-zero entry."""
        if k in self._harmonic:
            return self._harmonic[k]
        b = self.b
        last = max(j for j, x in enumerate(k) if x)
        prefix = tuple(x if j < last else 0 for j, x in enumerate(k))
        cp, sp = self.harmonic(prefix)
        c, s = self._joint_power(last, abs(k[last]))
        if k[last] < 0:
            s = b.neg(s)
        value = (b.sub(b.mul(cp, c), b.mul(sp, s)), b.add(b.mul(sp, c), b.mul(cp, s)))
        self._harmonic[k] = value
        return value

    def monomial(self, qp: tuple[int, ...], qd: tuple[int, ...]):
        key = (qp, qd)
        if key in self._mono:
            return self._mono[key]
        b = self.b
        value = 1.0
        for j, e in enumerate(qd):
            for _ in range(e):
                value = b.mul(value, b.input("qd", j))
        for j, e in enumerate(qp):
            for _ in range(e):
                value = b.mul(value, b.input("q", j))
        self._mono[key] = value
        return value

    def term(self, t: Term, values):
        a, s = coefficient_value(t.cos, values), coefficient_value(t.sin, values)
        if a == 0.0 and s == 0.0:
            return 0.0
        ck, sk = self.harmonic(t.k)
        b = self.b
        return b.mul(b.add(b.mul(a, ck), b.mul(s, sk)), self.monomial(t.qp, t.qd))


def component_values(b: Builder, model: SymbolicModel, names: list[str], basis: HarmonicBasis | None = None) -> dict:
    """Builder values of the named components of ``model`` (a simplified or the full IR)."""
    basis = basis or HarmonicBasis(b, model)
    values = generator_values(model)
    return {name: b.sum(basis.term(t, values) for t in model.components[name].terms) for name in names}


def direct_component_values(b: Builder, model: SymbolicModel, names: list[str]) -> dict:
    """The other code shape: A·cos(k·q − φ)·Π q̇^e with one cos call per term (A, φ offline)."""
    import math

    values = generator_values(model)
    basis = HarmonicBasis(b, model)  # only for the q̇ monomials
    out = {}
    for name in names:
        total = 0.0
        for t in model.components[name].terms:
            a, s = coefficient_value(t.cos, values), coefficient_value(t.sin, values)
            if a == 0.0 and s == 0.0:
                continue
            if any(t.k):
                phase = b.sum(b.mul(float(k), b.input("q", j)) for j, k in enumerate(t.k) if k)
                term = b.mul(math.hypot(a, s), b.cos(b.sub(phase, math.atan2(s, a))))
            else:
                term = a
            total = b.add(total, b.mul(term, basis.monomial(t.qp, t.qd)))
        out[name] = total
    return out


def inputs(b: Builder, n: int, name: str) -> list:
    return [b.input(name, j) for j in range(n)]


def matrix_outputs(array: str, M: list[list], n: int) -> list:
    return [(array, i * n + j, M[i][j]) for i in range(n) for j in range(n)]


def summed_components(model: SymbolicModel, key: str) -> list[str]:
    """The components whose harmonic sums the function ``key`` (M, H or T) adds up."""
    n = model.n
    M = [mij(i + 1, j + 1) for i in range(n) for j in range(i + 1)]
    H = [f"H{i + 1}" for i in range(n)]
    return {"M": M, "H": H, "T": M + H}[key]


def sum_exceeds(model: SymbolicModel, key: str, limit: int) -> str | None:
    """A component of the function ``key`` whose harmonic sum alone costs more than ``limit``, or None.

    A lower bound, found without building anything: a component whose N terms are not constant
    and not numerically zero has N distinct term nodes (each its own cos(k·q), sin(k·q) or q̇, q
    monomial), and adding N distinct values takes at least N − 1 additions, whatever is shared
    with other outputs. Components are tried largest first, each counted only until it is over."""
    values = generator_values(model)
    names = sorted(summed_components(model, key), key=lambda c: (-len(model.components[c].terms), c))
    for name in names:
        terms = model.components[name].terms
        if len(terms) - 1 <= limit:
            return None  # the rest are no larger
        count = 0
        for t in terms:
            if not (any(t.k) or any(t.qp) or any(t.qd)):
                continue
            if coefficient_value(t.cos, values) != 0.0 or coefficient_value(t.sin, values) != 0.0:
                count += 1
                if count - 1 > limit:
                    return name
    return None


def harmonic_functions(
    model: SymbolicModel,
    suffix: str,
    kw_removed: dict | None,
    doc: str,
    direct: bool = False,
    keys: tuple[str, ...] = ("M", "H", "T"),
) -> dict[str, Function]:
    """M, H, T (those in ``keys``) of a harmonic IR (the full or the simplified model) as
    shared-product sums, or with one cos call per term (``direct``, the other candidate shape: M
    and H only)."""
    n = model.n
    out = {}
    values_of = direct_component_values if direct else component_values
    if "M" in keys:
        b = Builder()
        values = values_of(b, model, summed_components(model, "M"))
        M = [[values[mij(i + 1, j + 1)] for j in range(n)] for i in range(n)]
        out["M"] = b.function(f"M{suffix}", matrix_outputs("M", M, n), f"{doc} inertia matrix M(q), symmetric")
    if "H" in keys:
        b = Builder()
        values = values_of(b, model, summed_components(model, "H"))
        out["H"] = b.function(f"H{suffix}", [("H", i, values[f"H{i + 1}"]) for i in range(n)], f"{doc} H(q, qd)")
    if direct or "T" not in keys:
        return out
    b = Builder()
    basis = HarmonicBasis(b, model)
    values = component_values(b, model, summed_components(model, "T"), basis)
    qd, qdd = inputs(b, n, "qd"), inputs(b, n, "qdd")
    fr = friction_values(b, model, qd)
    removed = kw_removed or {}
    T = []
    for i in range(n):
        row = [b.mul(values[mij(i + 1, j + 1)], qdd[j]) for j in range(n) if j not in removed.get(i, ())]
        T.append(b.add(b.add(b.sum(row), values[f"H{i + 1}"]), fr[i]))
    out["T"] = b.function(
        f"T{suffix}",
        [("T", i, T[i]) for i in range(n)],
        f"{doc} torque T = M qdd + H + Ffr" + (" (kw products removed)" if removed else ""),
    )
    return out


def cheapest_costs(shared: dict[str, Function], direct: dict[str, Function]) -> dict[str, int]:
    """Per function, the cost of the cheaper of its two harmonic shapes (``direct`` has M, H only)."""
    return {key: min(cost(f), cost(direct[key])) if key in direct else cost(f) for key, f in shared.items()}


def harmonic_costs(simplified: SymbolicModel, kw_removed: dict, key: str) -> int:
    """The cost of the cheaper harmonic shape of Ms, Hs or Ts (``key`` M, H or T: what step 4 must beat)."""
    shared = harmonic_functions(simplified, "s", kw_removed, "simplified", keys=(key,))
    direct = harmonic_functions(simplified, "s", None, "simplified", direct=True, keys=(key,))
    return cheapest_costs(shared, direct)[key]
