"""Exact symbolic inverse dynamics by Khalil's recursive Newton–Euler (thesis §2.4, §3.3).

The derivation runs in a sparse polynomial ring over QQ (``sympy.polys.rings``): generators are
cos q_j and sin q_j of each revolute joint, q_j of each prismatic joint, q̇_j, q̈_j, the
geometry names, the non-zero gravity components G1..G3 and the SYMORO standard inertial
parameters XXj … Mj (plus Iaj for a non-zero link-side rotor inertia). Nothing is evaluated
numerically and no expression tree is expanded: every product is an exact sparse-polynomial
product, which is what makes a 6-axis model take seconds instead of hours.

Result: Γ = M(q) q̈ + H(q, q̇) (eq. 3.24–3.26, friction and extra joint torques excluded), with
M_ij the coefficient of q̈_j in Γ_i and H = Γ(q̈ = 0), G = H(q̇ = 0).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp
from sympy.polys.domains import QQ
from sympy.polys.rings import PolyElement, PolyRing, ring

from fswgen.robot import Robot

INERTIAL_NAMES = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M")


@dataclass(frozen=True)
class SymbolTable:
    """The polynomial ring of a robot's derivation and what each generator stands for."""

    ring: PolyRing
    n: int
    revolute: tuple[int, ...]  # joints (1-based) with a (cos, sin) pair
    prismatic: tuple[int, ...]  # joints (1-based) whose q appears polynomially
    gens: dict[str, PolyElement] = field(repr=False)
    values: dict[str, float] = field(repr=False)  # numeric value of every constant generator
    inertial: tuple[str, ...] = ()  # standard inertial parameter names, body order
    geometry: tuple[str, ...] = ()  # geometry names and auxiliary constants
    gravity: tuple[str, ...] = ()  # G1..G3 names present

    def gen(self, name: str) -> PolyElement:
        return self.gens[name]

    def index(self, name: str) -> int:
        return self.ring.symbols.index(sp.Symbol(name))

    @property
    def joint_variable_names(self) -> list[str]:
        """Generators that depend on the state (trig, prismatic q, q̇, q̈)."""
        names = []
        for j in range(1, self.n + 1):
            names += [f"c{j}", f"s{j}"] if j in self.revolute else [f"q{j}"]
        return names + [f"qd{j}" for j in range(1, self.n + 1)] + [f"qdd{j}" for j in range(1, self.n + 1)]


def inertial_parameter_names(robot: Robot) -> list[str]:
    """XXj … Mj for every body, then Iaj for each joint with a non-zero link-side rotor inertia."""
    names = [f"{p}{body.j}" for body in robot.inertia for p in INERTIAL_NAMES]
    return names + [f"Ia{body.j}" for body in robot.inertia if body.Ia != 0.0]


def inertial_parameter_values(robot: Robot) -> dict[str, float]:
    values = {f"{p}{b.j}": float(getattr(b, p)) for b in robot.inertia for p in INERTIAL_NAMES}
    values.update({f"Ia{b.j}": b.Ia for b in robot.inertia})
    return values


class _Constants:
    """Turns frame expressions into ring constants; non-polynomial ones become named generators."""

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.aux: dict[str, tuple[sp.Expr, float]] = {}

    def trig(self, angle: sp.Expr, label: str) -> tuple[sp.Expr, sp.Expr]:
        """(cos, sin) of a constant angle: exact when rational, else auxiliary names."""
        c, s = sp.cos(angle), sp.sin(angle)
        if c.is_Rational and s.is_Rational:
            return c, s
        return self.constant(c, f"cos_{label}"), self.constant(s, f"sin_{label}")

    def constant(self, expr: sp.Expr, label: str) -> sp.Expr:
        expr = sp.sympify(expr)
        geometry = set(self.robot.geometry)
        if all(s.name in geometry for s in expr.free_symbols):
            try:
                poly = sp.Poly(expr, *sorted(expr.free_symbols, key=str)) if expr.free_symbols else None
                if poly is None and expr.is_Rational:
                    return expr
                if poly is not None and all(c.is_Rational for c in poly.coeffs()):
                    return expr
            except sp.PolynomialError:
                pass
        subs = {sp.Symbol(k, real=True): v for k, v in self.robot.geometry.items()}
        value = float(sp.N(expr.subs(subs), 17))
        self.aux[label] = (expr, value)
        return sp.Symbol(label, real=True)


@dataclass(frozen=True)
class FrameGeometry:
    """^{ant}R_j and ^{ant}P_j of one frame as ring elements."""

    R: list[list[PolyElement]]  # 3x3, ant R j
    P: list[PolyElement]  # ant P j


def _rot_z(c, s):
    return [[c, -s, 0], [s, c, 0], [0, 0, 1]]


def _rot_x(c, s):
    return [[1, 0, 0], [0, c, -s], [0, s, c]]


def _matmul(A, B):
    return [[sum((A[i][k] * B[k][j] for k in range(3)), start=0 * A[0][0]) for j in range(3)] for i in range(3)]


def build_symbol_table(robot: Robot) -> tuple[SymbolTable, dict[int, FrameGeometry]]:
    """Create the ring and every frame's rotation and position in it."""
    consts = _Constants(robot)
    sym_frames = []
    for f in robot.frames:
        ca, sa = consts.trig(f.alpha, f"alpha{f.j}")
        cg, sg = consts.trig(f.gamma, f"gamma{f.j}")
        q = sp.Symbol(f"q{f.j}", real=True)
        if f.sigma == 0:
            offset = sp.expand(f.theta - f.slope * q)
            c0, s0 = consts.trig(offset, f"theta{f.j}")
            r = consts.constant(f.r, f"r{f.j}")
            theta = ("joint", c0, s0)
        else:
            c0, s0 = consts.trig(f.theta, f"theta{f.j}")
            theta = ("const", c0, s0)
            if f.sigma == 1:
                r_offset = consts.constant(sp.expand(f.r - f.slope * q), f"r{f.j}")
                r = ("joint", r_offset)
            else:
                r = consts.constant(f.r, f"r{f.j}")
        d = consts.constant(f.d, f"d{f.j}")
        b = consts.constant(f.b, f"b{f.j}")
        sym_frames.append((f, ca, sa, cg, sg, theta, r, d, b))

    n = robot.n
    revolute = tuple(f.j for f in robot.joint_frames if f.sigma == 0)
    prismatic = tuple(f.j for f in robot.joint_frames if f.sigma == 1)
    geometry_names = sorted(robot.geometry) + sorted(consts.aux)
    gravity_names = [f"G{i + 1}" for i in range(3) if robot.gravity[i] != 0.0]
    inertial = inertial_parameter_names(robot)
    state = []
    for j in range(1, n + 1):
        state += [f"c{j}", f"s{j}"] if j in revolute else [f"q{j}"]
    state += [f"qd{j}" for j in range(1, n + 1)] + [f"qdd{j}" for j in range(1, n + 1)]
    all_names = state + geometry_names + gravity_names + inertial
    R, *generators = ring(",".join(all_names), QQ)
    gens = dict(zip(all_names, generators, strict=True))
    values = dict(robot.geometry)
    values.update({k: v for k, (_, v) in consts.aux.items()})
    values.update({f"G{i + 1}": robot.gravity[i] for i in range(3)})
    values.update(inertial_parameter_values(robot))

    def to_ring(expr) -> PolyElement:
        expr = sp.sympify(expr)
        subs = {sp.Symbol(k, real=True): sp.Symbol(k) for k in geometry_names}
        return R.from_expr(expr.xreplace(subs)) if expr.free_symbols else R(sp.Rational(expr))

    table = SymbolTable(
        ring=R,
        n=n,
        revolute=revolute,
        prismatic=prismatic,
        gens=gens,
        values=values,
        inertial=tuple(inertial),
        geometry=tuple(geometry_names),
        gravity=tuple(gravity_names),
    )
    geometry: dict[int, FrameGeometry] = {}
    for f, ca, sa, cg, sg, theta, r, d, b in sym_frames:
        ca, sa, cg, sg = (to_ring(x) for x in (ca, sa, cg, sg))
        if theta[0] == "joint":
            c0, s0 = to_ring(theta[1]), to_ring(theta[2])
            cq, sq = gens[f"c{f.j}"], gens[f"s{f.j}"]
            ct = c0 * cq - f.slope * s0 * sq  # cos(θ0 + εq) = cos θ0 cos q − ε sin θ0 sin q
            st = s0 * cq + f.slope * c0 * sq
        else:
            ct, st = to_ring(theta[1]), to_ring(theta[2])
        r_ring = to_ring(r[1]) + f.slope * gens[f"q{f.j}"] if isinstance(r, tuple) else to_ring(r)
        d_ring, b_ring = to_ring(d), to_ring(b)
        rot = _matmul(_matmul(_rot_z(cg, sg), _rot_x(ca, sa)), _rot_z(ct, st))
        rot = [[R(x) if not isinstance(x, PolyElement) else x for x in row] for row in rot]
        # P = Rz(γ) (d, −r sin α, b + r cos α)
        local = [d_ring, -r_ring * sa, b_ring + r_ring * ca]
        P = [cg * local[0] - sg * local[1], sg * local[0] + cg * local[1], local[2]]
        geometry[f.j] = FrameGeometry(R=rot, P=[R(x) for x in P])
    return table, geometry


# ---- 3-vector helpers on ring elements -------------------------------------------------------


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


def newton_euler(robot: Robot, eliminated: frozenset[str] = frozenset()) -> InverseDynamics:
    """Khalil's recursive Newton–Euler in modified DH (thesis §2.4; Khalil & Dombre ch. 9).

    Forward: ω_j = ʲR_{j−1} ω_{j−1} + σ̄_j q̇_j z, ω̇_j = ʲR_{j−1} ω̇_{j−1} + σ̄_j (q̈_j z +
    ʲR_{j−1}ω_{j−1} × q̇_j z), V̇_j = ʲR_{j−1}(V̇_{j−1} + U_{j−1} P_j) + σ_j (q̈_j z + 2 ʲR_{j−1}ω_{j−1}
    × q̇_j z) with V̇_0 = −g; F_j = M_j V̇_j + U_j MS_j, N_j = J_j ω̇_j + ω_j × J_j ω_j + MS_j × V̇_j.
    Backward: f_j = F_j + ʲR_{j+1} f_{j+1}, n_j = N_j + ʲR_{j+1} n_{j+1} + P_{j+1} × ʲR_{j+1} f_{j+1},
    Γ_j = (σ̄_j n_j + σ_j f_j)·z + Ia_j q̈_j. A joint written θ_j = θ0 − q_j (slope −1) moves its
    frame by −q̇_j, and its generalised force is −(n_j·z).

    Parameters in ``eliminated`` are 0 from the start: the same polynomial as substituting 0 at
    the end (evaluation commutes with ring arithmetic), with much smaller intermediates.
    """
    table, frames = build_symbol_table(robot)
    R = table.ring
    zero = R(0)
    g = {name: (zero if name in eliminated else gen) for name, gen in table.gens.items()}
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
            M[i][k] = R.from_dict(terms)
        H[i] = R.from_dict(bias) if bias else R(0)
    return M, H


def gravity_part(table: SymbolTable, H: list[PolyElement]) -> list[PolyElement]:
    """G_i = H_i(q̇ = 0)."""
    qd_index = [table.index(f"qd{j}") for j in range(1, table.n + 1)]
    out = []
    for h in H:
        terms = {m: c for m, c in h.items() if not any(m[idx] for idx in qd_index)}
        out.append(table.ring.from_dict(terms) if terms else table.ring(0))
    return out
