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

from fswgen.robot.description import Robot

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
    angle_pairs: tuple[tuple[object, object], ...] = ()  # (cos, sin) of constant angles: a name or a rational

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


def parameter_kind(name: str) -> tuple[str, int]:
    """("XX", 3) of the standard parameter name "XX3" (kind XX … M or Ia, body j)."""
    kind = name.rstrip("0123456789")
    return kind, int(name[len(kind) :])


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
        self.pairs: list[tuple[object, object]] = []  # (cos, sin) with a name: cos² + sin² = 1 holds

    def trig(self, angle: sp.Expr, label: str) -> tuple[sp.Expr, sp.Expr]:
        """(cos, sin) of a constant angle: exact when rational, else auxiliary names."""
        c, s = sp.cos(angle), sp.sin(angle)
        if c.is_Rational and s.is_Rational:
            return c, s
        pair = self.constant(c, f"cos_{label}"), self.constant(s, f"sin_{label}")
        kinds = [x.name if isinstance(x, sp.Symbol) else x if x.is_Rational else None for x in pair]
        if None not in kinds and any(isinstance(x, str) for x in kinds):
            self.pairs.append((kinds[0], kinds[1]))
        return pair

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
    """Create the ring and every joint frame's rotation and position in it. The fixed frames
    (sigma 2: the tool and other frames on the last body) carry no mass, so no auxiliary constant
    of theirs (cos, sin of an angle that is not a multiple of π/2) becomes a generator; the
    kinematics takes them numerically."""
    consts = _Constants(robot)
    sym_frames = []
    for f in robot.joint_frames:  # fixed frames (the tool) take no part in the dynamics: no generators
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
        angle_pairs=tuple(consts.pairs),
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


def polynomial(ring, terms: dict) -> PolyElement:
    """The polynomial of ``ring`` with ``terms`` ({monomial: coefficient}), taken as they are: the
    coefficients must already be non-zero elements of the ring's domain (``ring.from_dict``
    converts each one, a third of the time of building a large model)."""
    return ring.zero.new(terms) if terms else ring.zero
