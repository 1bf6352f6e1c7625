"""Exact symbolic inverse dynamics by Khalil's recursive Newton–Euler (thesis §2.4, §3.3).

Γ = M(q) q̈ + H(q, q̇) (eq. 3.24–3.26, friction and extra joint torques excluded), with M_ij the
coefficient of q̈_j in Γ_i and H = Γ(q̈ = 0), G = H(q̇ = 0). Every product is an exact
sparse-polynomial product in the ring of :mod:`fswgen.dynamics.symbols`.
"""

from __future__ import annotations

from dataclasses import dataclass

from sympy.polys.rings import PolyElement

from fswgen.dynamics.symbols import SymbolTable, build_symbol_table, polynomial
from fswgen.robot.description import Robot


def _cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _add(a, b):
    return [a[i] + b[i] for i in range(3)]


def _matvec(A, v):
    return [A[i][0] * v[0] + A[i][1] * v[1] + A[i][2] * v[2] for i in range(3)]


def _tmatvec(A, v):
    """Aᵀ v."""
    return [A[0][i] * v[0] + A[1][i] * v[1] + A[2][i] * v[2] for i in range(3)]


@dataclass(frozen=True)
class InverseDynamics:
    """Γ_i = Σ_j M_ij q̈_j + H_i as exact polynomials in the standard parameters."""

    table: SymbolTable
    torques: tuple[PolyElement, ...]


def newton_euler(robot: Robot, eliminated: frozenset[str] = frozenset(), velocities: bool = True) -> InverseDynamics:
    """Khalil's recursive Newton–Euler in modified DH (thesis §2.4; Khalil & Dombre ch. 9).

    Forward: ω_j = ʲR_{j−1} ω_{j−1} + σ̄_j q̇_j z, ω̇_j = ʲR_{j−1} ω̇_{j−1} + σ̄_j (q̈_j z +
    ʲR_{j−1}ω_{j−1} × q̇_j z), V̇_j = ʲR_{j−1}(V̇_{j−1} + U_{j−1} P_j) + σ_j (q̈_j z + 2 ʲR_{j−1}ω_{j−1}
    × q̇_j z) with V̇_0 = −g; F_j = M_j V̇_j + U_j MS_j, N_j = J_j ω̇_j + ω_j × J_j ω_j + MS_j × V̇_j.
    Backward: f_j = F_j + ʲR_{j+1} f_{j+1}, n_j = N_j + ʲR_{j+1} n_{j+1} + P_{j+1} × ʲR_{j+1} f_{j+1},
    Γ_j = (σ̄_j n_j + σ_j f_j)·z + Ia_j q̈_j. A joint written θ_j = θ0 − q_j (slope −1) moves its
    frame by −q̇_j, and its generalised force is −(n_j·z).

    Parameters in ``eliminated`` are 0 from the start: the same polynomial as substituting 0 at
    the end (evaluation commutes with ring arithmetic), with much smaller intermediates. With
    ``velocities=False`` every q̇_j is 0: Γ = M(q) q̈ + G(q), the part the derivation needs
    (:mod:`fswgen.dynamics.lagrange` gets the rest of H from M).
    """
    table, frames = build_symbol_table(robot)
    R = table.ring
    zero = R(0)
    g = {name: (zero if name in eliminated else gen) for name, gen in table.gens.items()}
    if not velocities:
        g.update({f"qd{j}": zero for j in range(1, robot.n + 1)})
    gravity = [g.get(f"G{i + 1}", zero) for i in range(3)]
    w = {0: [zero] * 3}
    dw = {0: [zero] * 3}
    dv = {0: [-x for x in gravity]}
    forces: dict[int, list] = {}
    moments: dict[int, list] = {}
    for f in robot.frames:
        if not f.is_joint:
            continue
        geo = frames[f.j]
        w_ant = _tmatvec(geo.R, w[f.ant])
        dw_ant = _tmatvec(geo.R, dw[f.ant])
        U_P = _add(_cross(dw[f.ant], geo.P), _cross(w[f.ant], _cross(w[f.ant], geo.P)))
        lin = _tmatvec(geo.R, _add(dv[f.ant], U_P))
        # the joint slot moves as ε q_j (ε = slope ±1): rates along z are ε q̇_j, ε q̈_j
        qd, qdd = f.slope * g[f"qd{f.j}"], f.slope * g[f"qdd{f.j}"]
        if f.sigma == 0:
            w[f.j] = [w_ant[0], w_ant[1], w_ant[2] + qd]
            rel = _cross(w_ant, [zero, zero, qd])
            dw[f.j] = [dw_ant[0] + rel[0], dw_ant[1] + rel[1], dw_ant[2] + qdd]
            dv[f.j] = lin
        else:
            w[f.j], dw[f.j] = w_ant, dw_ant
            cor = _cross(w_ant, [zero, zero, 2 * qd])
            dv[f.j] = [lin[0] + cor[0], lin[1] + cor[1], lin[2] + qdd + cor[2]]
        j = f.j
        J = [
            [g[f"XX{j}"], g[f"XY{j}"], g[f"XZ{j}"]],
            [g[f"XY{j}"], g[f"YY{j}"], g[f"YZ{j}"]],
            [g[f"XZ{j}"], g[f"YZ{j}"], g[f"ZZ{j}"]],
        ]
        MS = [g[f"MX{j}"], g[f"MY{j}"], g[f"MZ{j}"]]
        U_MS = _add(_cross(dw[j], MS), _cross(w[j], _cross(w[j], MS)))
        forces[j] = [g[f"M{j}"] * dv[j][i] + U_MS[i] for i in range(3)]
        Jw = _matvec(J, w[j])
        moments[j] = _add(_add(_matvec(J, dw[j]), _cross(w[j], Jw)), _cross(MS, dv[j]))
    torques = [zero] * robot.n
    f_next: list | None = None
    n_next: list | None = None
    for f in reversed(robot.joint_frames):
        j = f.j
        fj, nj = forces[j], moments[j]
        if f_next is not None:
            child = frames[j + 1]
            Rf = _matvec(child.R, f_next)
            fj = _add(fj, Rf)
            nj = _add(_add(nj, _matvec(child.R, n_next)), _cross(child.P, Rf))
        tau = f.slope * (nj[2] if f.sigma == 0 else fj[2])
        if f"Ia{j}" in g:
            tau = tau + g[f"Ia{j}"] * g[f"qdd{j}"]
        torques[j - 1] = tau
        f_next, n_next = fj, nj
    return InverseDynamics(table=table, torques=tuple(torques))


def split_inertia_and_bias(dynamics: InverseDynamics) -> tuple[list[list[PolyElement]], list[PolyElement]]:
    """(M, H): M_ij = ∂Γ_i/∂q̈_j (Γ is linear in q̈), H_i = Γ_i(q̈ = 0) (eq. 3.24–3.26)."""
    table = dynamics.table
    n = table.n
    qdd_index = [table.index(f"qdd{j}") for j in range(1, n + 1)]
    R = table.ring
    M = [[R(0) for _ in range(n)] for _ in range(n)]
    H = [R(0) for _ in range(n)]
    for i, tau in enumerate(dynamics.torques):
        parts: dict[int, dict] = {}
        bias: dict = {}
        for monom, coeff in tau.items():
            hit = [k for k, idx in enumerate(qdd_index) if monom[idx]]
            if not hit:
                bias[monom] = coeff
                continue
            (k,) = hit  # linear in q̈: exactly one q̈_k, with exponent 1
            reduced = list(monom)
            reduced[qdd_index[k]] = 0
            parts.setdefault(k, {})[tuple(reduced)] = coeff
        for k, terms in parts.items():
            M[i][k] = polynomial(R, terms)
        H[i] = polynomial(R, bias)
    return M, H


def gravity_part(table: SymbolTable, H: list[PolyElement]) -> list[PolyElement]:
    """G_i = H_i(q̇ = 0)."""
    qd_index = [table.index(f"qd{j}") for j in range(1, table.n + 1)]
    out = []
    for h in H:
        terms = {m: c for m, c in h.items() if not any(m[idx] for idx in qd_index)}
        out.append(polynomial(table.ring, terms))
    return out
