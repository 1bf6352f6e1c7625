"""Exact harmonic (Fourier) form of trigonometric polynomials: step 1 of the simplification.

Thesis §3.4, eq. 3.33–3.34: substituting cos q = (z + z⁻¹)/2 and sin q = (z − z⁻¹)/(2i) in every
monomial of cos q_j / sin q_j and collecting powers of z gives the unique form
Σ_k [a_k cos(k·q) + b_k sin(k·q)], k an integer vector whose first non-zero entry is positive
(the canonical sign). Coefficients stay exact polynomials in the parameters; the state part
(q̇ monomial, powers of prismatic q) is carried alongside k.
"""

from __future__ import annotations

from contextlib import nullcontext
from functools import cache
from math import comb
from typing import Any

from sympy.polys.domains import QQ
from sympy.polys.rings import PolyElement

from fswgen.dynamics.symbols import SymbolTable, polynomial

Key = tuple[tuple[int, ...], tuple[int, ...], tuple[int, ...]]
"""(k harmonic vector, prismatic-q exponents, q̇ exponents), each of length n."""

_ZERO = QQ(0)
_HALF = QQ(1, 2)


def _gauss_mul(a: tuple, b: tuple) -> tuple:
    return (a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0])


@cache
def power_series(a: int, b: int) -> tuple[tuple[int, tuple], ...]:
    """cos^a x · sin^b x = Σ_m C_m e^{imx}: ((m, (Re C_m, Im C_m)), …), exact rationals."""
    series = {0: (QQ(1), _ZERO)}
    factors = [{1: (_HALF, _ZERO), -1: (_HALF, _ZERO)}] * a  # cos = (z + 1/z)/2
    factors += [{1: (_ZERO, -_HALF), -1: (_ZERO, _HALF)}] * b  # sin = −i(z − 1/z)/2
    for factor in factors:
        out: dict[int, tuple] = {}
        for m, c in series.items():
            for m2, c2 in factor.items():
                prod = _gauss_mul(c, c2)
                old = out.get(m + m2, (_ZERO, _ZERO))
                out[m + m2] = (old[0] + prod[0], old[1] + prod[1])
        series = {m: c for m, c in out.items() if c[0] != 0 or c[1] != 0}
    return tuple(sorted(series.items()))


_CONSTANT_SERIES = ((0, (QQ(1), _ZERO)),)


_EMPTY_PRODUCT = (((), (QQ(1), _ZERO), False),)


@cache
def _partial_products(trig: tuple, revolute_mask: tuple) -> tuple[tuple[tuple[int, ...], tuple, bool], ...]:
    """(k prefix, Π C, whether a non-zero entry has been seen) of the product of the 1-D series of
    the joints in ``trig``, k canonical so far (the first non-zero entry positive). Cached: the
    monomials of a model share their first joints' exponents, so each prefix is made once."""
    if not trig:
        return _EMPTY_PRODUCT
    out = []
    terms = power_series(*trig[-1]) if revolute_mask[-1] else _CONSTANT_SERIES
    for k, (cr, ci), decided in _partial_products(trig[:-1], revolute_mask[:-1]):
        for m, (mr, mi) in terms:
            if decided or m >= 0:
                out.append(((*k, m), (cr * mr - ci * mi, cr * mi + ci * mr), decided or m > 0))
    return tuple(out)


@cache
def _trig_expansion(trig: tuple, revolute_mask: tuple) -> tuple[tuple[tuple[int, ...], Any, Any], ...]:
    """(k, cos scale, sin scale) of Π_j cos^a_j q_j sin^b_j q_j over canonical k (cached): the last
    joint's series times the cached product of the others'."""
    out = []
    terms = power_series(*trig[-1]) if revolute_mask[-1] else _CONSTANT_SERIES
    for k, (cr, ci), decided in _partial_products(trig[:-1], revolute_mask[:-1]):
        for m, (mr, mi) in terms:
            if not (decided or m >= 0):
                continue
            key = (*k, m)
            re, im = cr * mr - ci * mi, cr * mi + ci * mr
            if any(key):
                out.append((key, 2 * re, -2 * im))  # a = 2 Re C_k, b = −2 Im C_k
            else:
                out.append((key, re, _ZERO))
    return tuple(out)


@cache
def _without_sine_squares(trig: tuple[tuple[int, int], ...]) -> tuple[tuple[tuple, Any], ...]:
    """Π cos^a_j sin^b_j as Σ factor · Π cos^a'_j sin^b'_j with every b'_j ≤ 1: sin² = 1 − cos²,
    so sin^b = sin^(b mod 2) Σ_t C(b//2, t) (−cos²)^t. An exact identity: the harmonic form, which
    is unique, is unchanged; its input has fewer distinct trigonometric monomials, which cancel
    less (a 9-axis chain's harmonic stage: half the time)."""
    out: list[tuple[list[tuple[int, int]], Any]] = [([], QQ(1))]
    for a, b in trig:
        half = b // 2
        grown = []
        for prefix, factor in out:
            for t in range(half + 1):
                weight = factor * (comb(half, t) * (-1) ** t) if half else factor
                grown.append(([*prefix, (a + 2 * t, b - 2 * half)], weight))
        out = grown
    merged: dict[tuple, Any] = {}
    for prefix, factor in out:
        key = tuple(prefix)
        merged[key] = merged.get(key, _ZERO) + factor
    return tuple((key, factor) for key, factor in merged.items() if factor)


def canonical(k: tuple[int, ...]) -> bool:
    """True for k = 0 or k whose first non-zero entry is positive."""
    for x in k:
        if x:
            return x > 0
    return True


def harmonic_form(poly: PolyElement, table: SymbolTable) -> dict[Key, tuple[PolyElement, PolyElement]]:
    """{(k, qp, qd): (cos coefficient, sin coefficient)} of a component, zero terms dropped.

    The value is Σ (a cos(k·q) + b sin(k·q)) · Π q_p^{qp} · Π q̇^{qd}; a, b are polynomials in the
    constant generators (parameters, geometry, gravity) of ``table.ring``.
    """
    n = table.n
    R = table.ring
    state_pos: list[tuple[int, ...]] = []  # per joint: (cos index, sin index) or (q index,)
    for j in range(1, n + 1):
        if j in table.revolute:
            state_pos.append((table.index(f"c{j}"), table.index(f"s{j}")))
        else:
            state_pos.append((table.index(f"q{j}"),))
    qd_pos = [table.index(f"qd{j}") for j in range(1, n + 1)]
    qdd_pos = [table.index(f"qdd{j}") for j in range(1, n + 1)]
    state_set = {i for pos in state_pos for i in pos} | set(qd_pos) | set(qdd_pos)
    revolute_mask = tuple(j + 1 in table.revolute for j in range(n))
    width = max(state_set) + 1
    if sorted(state_set) != list(range(width)):
        raise AssertionError("state generators must come first in the ring")
    prefix = (0,) * width
    # Intern the state part (qp, qd) and the parameter monomial as small integers so that the
    # inner accumulation hashes ints, not 100-long tuples.
    state_ids: dict[tuple, int] = {}
    rest_ids: dict[tuple, int] = {}
    groups: dict[tuple, dict[int, object]] = {}
    for monom, coeff in poly.items():
        state = monom[:width]
        if any(state[i] for i in qdd_pos):
            raise ValueError("harmonic_form expects a component without joint accelerations")
        trig = tuple((state[p[0]], state[p[1]]) if len(p) == 2 else (0, 0) for p in state_pos)
        qp = tuple(0 if len(p) == 2 else state[p[0]] for p in state_pos)
        qd = tuple(state[i] for i in qd_pos)
        sid = state_ids.setdefault((qp, qd), len(state_ids))
        rid = rest_ids.setdefault(monom[width:], len(rest_ids))
        sub = (sid << 32) | rid
        for reduced, factor in _without_sine_squares(trig):
            bucket = groups.get(reduced)
            if bucket is None:
                bucket = groups[reduced] = {}
            bucket[sub] = bucket.get(sub, _ZERO) + (coeff if factor == 1 else coeff * factor)
    n_states = max(len(state_ids), 1)
    k_ids: dict[tuple, int] = {}
    acc: tuple[dict, dict] = ({}, {})  # flat keys: (kid * n_states + sid) << 32 | rid
    for trig, bucket in groups.items():
        entries = {sub: value for sub, value in bucket.items() if value}  # the reduction cancels some
        if not entries:
            continue
        for k, scale_cos, scale_sin in _trig_expansion(trig, revolute_mask):
            kid = k_ids.setdefault(k, len(k_ids))
            base = kid * n_states
            for part, scale in ((0, scale_cos), (1, scale_sin)):
                if not scale:
                    continue
                target = acc[part]
                for sub, value in entries.items():
                    key = ((base + (sub >> 32)) << 32) | (sub & 0xFFFFFFFF)
                    target[key] = target.get(key, _ZERO) + scale * value
    k_list = list(k_ids)
    state_list = list(state_ids)
    rest_list = [prefix + r for r in rest_ids]
    collected: dict[Key, tuple[dict, dict]] = {}
    for part in (0, 1):
        for key, value in acc[part].items():
            if not value:
                continue
            rid = key & 0xFFFFFFFF
            kid, sid = divmod(key >> 32, n_states)
            qp, qd = state_list[sid]
            slot = collected.setdefault((k_list[kid], qp, qd), ({}, {}))
            slot[part][rest_list[rid]] = value
    result: dict[Key, tuple[PolyElement, PolyElement]] = {}
    for k_qp_qd, (cos_terms, sin_terms) in collected.items():
        result[k_qp_qd] = (polynomial(R, cos_terms), polynomial(R, sin_terms))
    return result


_PENDING: list[tuple] = []  # (sorted monomial items of a component, start, stop) per job
_PENDING_TABLE: list[SymbolTable] = []


def _harmonic_plain(index: int) -> tuple[int, dict]:
    """Worker: the harmonic form of the index-th pending chunk, as plain dicts (picklable). The
    chunk is cut here from the inherited item list, so the parent holds no copy of it."""
    items, start, stop = _PENDING[index]
    table = _PENDING_TABLE[0]
    terms = harmonic_form(table.ring.from_dict(dict(items[start:stop])), table)
    return index, {key: (dict(a), dict(b)) for key, (a, b) in terms.items()}


def _merge(target: dict, plain: dict) -> None:
    """Add a chunk's harmonic form (plain dicts) into ``target``."""
    for key, (a, b) in plain.items():
        slot = target.setdefault(key, ({}, {}))
        for part, terms in ((0, a), (1, b)):
            acc = slot[part]
            for monom, value in terms.items():
                acc[monom] = acc.get(monom, _ZERO) + value


def harmonic_forms(
    polys: dict[str, PolyElement],
    table: SymbolTable,
    workers: int | None = None,
    steps=None,
    parallel_above: int = 20_000,
) -> dict:
    """:func:`harmonic_form` of many components, on up to ``workers`` processes (default: CPUs)
    when they hold more than ``parallel_above`` monomials in all (below, forking costs more CPU
    than it saves: a 9-axis arm's M and G have 10,000).

    The harmonic form is linear, so big components are cut into chunks of monomials whose forms
    are added back together; exact arithmetic makes the result independent of the split. Uses
    fork, so the polynomials are inherited rather than pickled; small jobs stay in this process.
    ``steps(count, text)``, when given, is a context manager whose ``update(1)`` is called as each
    chunk (or, in this process, each component) is done (a progress bar with an estimate of the
    time left).
    """
    import multiprocessing
    import os

    names = list(polys)
    size = sum(len(p) for p in polys.values())
    count = workers if workers is not None else (os.cpu_count() or 1)
    if count < 2 or size <= parallel_above or "fork" not in multiprocessing.get_all_start_methods():
        if steps is None:
            return {name: harmonic_form(polys[name], table) for name in names}
        forms = {}
        with steps(len(names), f"harmonic form: {len(names)} components of {size} terms") as shown:
            for name in names:
                forms[name] = harmonic_form(polys[name], table)
                shown.update(1)
        return forms
    ring = table.ring
    limit = max(500, size // (4 * count))
    jobs: list[str] = []
    for name in names:
        items = sorted(polys[name].items())
        for start in range(0, max(len(items), 1), limit):
            jobs.append(name)
            _PENDING.append((items, start, start + limit))
    _PENDING_TABLE[:] = [table]
    order = sorted(range(len(jobs)), key=lambda i: -(min(_PENDING[i][2], len(_PENDING[i][0])) - _PENDING[i][1]))
    merged: dict[str, dict] = {name: {} for name in names}
    done: dict[int, dict] = {}
    following = 0  # results are added in job order (a deterministic key order), each freed once added
    bar: Any = steps(len(jobs), f"harmonic form: {len(jobs)} chunks of {size} terms") if steps else nullcontext()
    try:
        with bar as shown, multiprocessing.get_context("fork").Pool(min(count, 4)) as pool:
            for index, plain in pool.imap_unordered(_harmonic_plain, order, chunksize=1):
                done[index] = plain
                while following in done:
                    _merge(merged[jobs[following]], done.pop(following))
                    following += 1
                if steps:
                    shown.update(1)
    finally:
        _PENDING.clear()
        _PENDING_TABLE.clear()
    result: dict[str, dict] = {}
    for name in names:
        out = {}
        for key, (a, b) in merged.pop(name).items():  # freed as it is turned into polynomials
            a = {m: v for m, v in a.items() if v}
            b = {m: v for m, v in b.items() if v}
            if a or b:
                out[key] = (polynomial(ring, a), polynomial(ring, b))
        result[name] = out
    return result
