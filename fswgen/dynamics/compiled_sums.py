"""Compiled evaluation of harmonic sums over many states (numba).

For each state: e^{i m q_j} for every joint and every |m| needed (repeated complex products),
then cos(k·q) + i sin(k·q) = Π_j e^{i k_j q_j} once per distinct k, the q̇ / prismatic-q monomials
once per distinct exponent vector, and one multiply-add per term. States run in parallel.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True, parallel=True, fastmath=False)
def evaluate_sums(Q, QD, K, kidx, M, midx, owner, A, B, count, use_prismatic, prismatic):  # pragma: no cover
    """Values (P, count) of Σ_t (A_t cos(k_t·q) + B_t sin(k_t·q)) · mono_t(q, q̇) by owner.

    K: (Kd, n) int harmonics; M: (Md, 2n) int exponents of [q (prismatic only), q̇]; prismatic:
    (n,) bool, True for joints whose q enters polynomially (their K column is 0).
    """
    points, n = Q.shape
    kd = K.shape[0]
    md = M.shape[0]
    terms = A.shape[0]
    kmax = 0
    for r in range(kd):
        for j in range(n):
            if abs(K[r, j]) > kmax:
                kmax = abs(K[r, j])
    out = np.zeros((points, count))
    for p in prange(points):
        er = np.ones((n, kmax + 1))
        ei = np.zeros((n, kmax + 1))
        for j in range(n):
            c1 = np.cos(Q[p, j])
            s1 = np.sin(Q[p, j])
            for m in range(1, kmax + 1):
                er[j, m] = er[j, m - 1] * c1 - ei[j, m - 1] * s1
                ei[j, m] = er[j, m - 1] * s1 + ei[j, m - 1] * c1
        cs = np.empty(kd)
        sn = np.empty(kd)
        for r in range(kd):
            re = 1.0
            im = 0.0
            for j in range(n):
                m = K[r, j]
                if m == 0:
                    continue
                a = er[j, abs(m)]
                b = ei[j, abs(m)] if m > 0 else -ei[j, abs(m)]
                re, im = re * a - im * b, re * b + im * a
            cs[r] = re
            sn[r] = im
        mono = np.ones(md)
        for r in range(md):
            v = 1.0
            for j in range(n):
                e = M[r, n + j]
                for _ in range(e):
                    v *= QD[p, j]
                if use_prismatic and prismatic[j]:
                    e = M[r, j]
                    for _ in range(e):
                        v *= Q[p, j]
            mono[r] = v
        for t in range(terms):
            out[p, owner[t]] += (A[t] * cs[kidx[t]] + B[t] * sn[kidx[t]]) * mono[midx[t]]
    return out


def evaluate_arrays(arrays, q: np.ndarray, qd: np.ndarray | None, prismatic: np.ndarray) -> np.ndarray:
    """Run :func:`evaluate_sums` on a :class:`~fswgen.evaluate.TermArrays`."""
    q = np.ascontiguousarray(q, dtype=float)
    n = q.shape[1]
    qd_arr = np.zeros_like(q) if qd is None else np.ascontiguousarray(qd, dtype=float)
    # distinct (prismatic-q, q̇) exponent vectors
    table: dict[tuple, int] = {}
    rows: list[np.ndarray] = []
    midx = np.empty(arrays.A.size, dtype=np.int64)
    for t in range(arrays.A.size):
        key = (arrays.pidx[t], arrays.didx[t])
        if key not in table:
            table[key] = len(rows)
            rows.append(
                np.concatenate(
                    [arrays.QP[arrays.pidx[t]], arrays.QD[arrays.didx[t]] if qd is not None else np.zeros(n)]
                )
            )
        midx[t] = table[key]
    M = np.array(rows, dtype=np.int64).reshape(-1, 2 * n) if rows else np.zeros((1, 2 * n), dtype=np.int64)
    owner = np.argmax(arrays.assignment, axis=1).astype(np.int64) if arrays.A.size else np.zeros(0, np.int64)
    return evaluate_sums(
        q,
        qd_arr,
        arrays.K.astype(np.int64),
        arrays.kidx.astype(np.int64),
        M,
        midx,
        owner,
        arrays.A,
        arrays.B,
        arrays.count,
        bool(prismatic.any()),
        prismatic,
    )
