"""The exact model as recursive algorithms on builder values (numeric parameters folded in).

- M(q): Khalil's composite-link algorithm: composite inertia of links j…n in frame j
  (J^c, MS^c, M^c), the wrench of a unit q̈_j on it, carried down to every joint i ≤ j.
- H(q, q̇), G(q), T(q, q̇, q̈): recursive Newton–Euler (thesis §2.4), q̈ = 0 for H, q̇ = q̈ = 0 for G.

Parameters are the base parameters' values on the standard symbols that stand for them, 0 for
the eliminated ones: the same function as the IR, with the regrouping's zeros folded away.
"""

from __future__ import annotations

import math

from fswgen.dynamics.graph import Builder, leaner
from fswgen.dynamics.model import SymbolicModel
from fswgen.dynamics.symbols import INERTIAL_NAMES


def _snap(x: float) -> float:
    for v in (0.0, 1.0, -1.0):
        if abs(x - v) < 1e-14:
            return v
    return float(x)


def parameter_values(model: SymbolicModel) -> dict[str, float]:
    """Standard parameter name → value of the base parameter it stands for (0 if eliminated)."""
    values = {f"{p}{b.j}": 0.0 for b in model.robot.inertia for p in INERTIAL_NAMES}
    values.update({f"Ia{b.j}": 0.0 for b in model.robot.inertia})
    for p in model.base.parameters:
        values[p.symbol] = p.value
    return values


class Chain:
    """^{j−1}R_j and ^{j−1}P_j of every joint frame, as builder values of q."""

    def __init__(self, b: Builder, model: SymbolicModel) -> None:
        self.b = b
        self.robot = model.robot
        self.R: dict[int, list[list]] = {}
        self.P: dict[int, list] = {}
        for f in self.robot.joint_frames:
            q = b.input("q", f.j - 1)
            ca, sa = _snap(math.cos(f.alpha_value)), _snap(math.sin(f.alpha_value))
            cg, sg = _snap(math.cos(f.gamma_value)), _snap(math.sin(f.gamma_value))
            r = f.r_value
            if f.sigma == 0:
                c0, s0 = _snap(math.cos(f.theta_value)), _snap(math.sin(f.theta_value))
                cq, sq = b.cos(q), b.sin(q)
                ct = b.sub(b.mul(c0, cq), b.mul(f.slope * s0, sq))
                st = b.add(b.mul(s0, cq), b.mul(f.slope * c0, sq))
            else:
                ct, st = _snap(math.cos(f.theta_value)), _snap(math.sin(f.theta_value))
                r = b.add(f.r_value, b.mul(float(f.slope), q))
            rz = [[ct, b.neg(st), 0.0], [st, ct, 0.0], [0.0, 0.0, 1.0]]
            rx = [[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]]
            gz = [[cg, -sg, 0.0], [sg, cg, 0.0], [0.0, 0.0, 1.0]]
            self.R[f.j] = self.matmul(self.matmul(gz, rx), rz)
            local = [f.d_value, b.mul(-sa, r), b.add(f.b_value, b.mul(ca, r))]
            self.P[f.j] = [
                b.sub(b.mul(cg, local[0]), b.mul(sg, local[1])),
                b.add(b.mul(sg, local[0]), b.mul(cg, local[1])),
                local[2],
            ]

    # -- small linear algebra on builder values ---------------------------------------------
    def matmul(self, A, B):
        b = self.b
        return [[b.sum(b.mul(A[i][k], B[k][j]) for k in range(3)) for j in range(3)] for i in range(3)]

    def matvec(self, A, v):
        b = self.b
        return [b.sum(b.mul(A[i][k], v[k]) for k in range(3)) for i in range(3)]

    def tmatvec(self, A, v):
        b = self.b
        return [b.sum(b.mul(A[k][i], v[k]) for k in range(3)) for i in range(3)]

    def cross(self, u, v):
        b = self.b
        return [
            b.sub(b.mul(u[1], v[2]), b.mul(u[2], v[1])),
            b.sub(b.mul(u[2], v[0]), b.mul(u[0], v[2])),
            b.sub(b.mul(u[0], v[1]), b.mul(u[1], v[0])),
        ]

    def vadd(self, u, v):
        return [self.b.add(u[i], v[i]) for i in range(3)]

    def dot(self, u, v):
        return self.b.sum(self.b.mul(u[i], v[i]) for i in range(3))


def _body(params: dict[str, float], j: int):
    p = {k: params[f"{k}{j}"] for k in INERTIAL_NAMES}
    J = [[p["XX"], p["XY"], p["XZ"]], [p["XY"], p["YY"], p["YZ"]], [p["XZ"], p["YZ"], p["ZZ"]]]
    return J, [p["MX"], p["MY"], p["MZ"]], p["M"]


def link_kinematics(b: Builder, model: SymbolicModel, chain: Chain, qd: list, qdd: list, gravity: bool) -> tuple:
    """The forward recursion of Newton–Euler (thesis §2.4): ω_j, ω̇_j and V̇_j − g of every link in
    its own frame, {j: [x, y, z]} each (gravity as an upward acceleration of the base)."""
    robot = model.robot
    g = [float(x) for x in robot.gravity] if gravity else [0.0, 0.0, 0.0]
    w, dw, dv = {0: [0.0] * 3}, {0: [0.0] * 3}, {0: [-x for x in g]}
    for f in robot.joint_frames:
        j, ant = f.j, f.ant
        R, P = chain.R[j], chain.P[j]
        w_ant = chain.tmatvec(R, w[ant])
        dw_ant = chain.tmatvec(R, dw[ant])
        lin = chain.tmatvec(
            R, chain.vadd(dv[ant], chain.vadd(chain.cross(dw[ant], P), chain.cross(w[ant], chain.cross(w[ant], P))))
        )
        rate, acc = b.mul(float(f.slope), qd[j - 1]), b.mul(float(f.slope), qdd[j - 1])
        if f.sigma == 0:
            w[j] = [w_ant[0], w_ant[1], b.add(w_ant[2], rate)]
            rel = chain.cross(w_ant, [0.0, 0.0, rate])
            dw[j] = [b.add(dw_ant[0], rel[0]), b.add(dw_ant[1], rel[1]), b.add(dw_ant[2], acc)]
            dv[j] = lin
        else:
            w[j], dw[j] = w_ant, dw_ant
            cor = chain.cross(w_ant, [0.0, 0.0, b.mul(2.0, rate)])
            dv[j] = [b.add(lin[0], cor[0]), b.add(lin[1], cor[1]), b.add(b.add(lin[2], acc), cor[2])]
    return w, dw, dv


def newton_euler_torques(b: Builder, model: SymbolicModel, chain: Chain, qd: list, qdd: list, gravity: bool) -> list:
    """Γ by recursive Newton–Euler (same recursion as fswgen.dynamics, on builder values)."""
    robot = model.robot
    params = parameter_values(model)
    w, dw, dv = link_kinematics(b, model, chain, qd, qdd, gravity)
    forces, moments = {}, {}
    for f in robot.joint_frames:
        j = f.j
        J, MS, mass = _body(params, j)
        U_MS = chain.vadd(chain.cross(dw[j], MS), chain.cross(w[j], chain.cross(w[j], MS)))
        forces[j] = [b.add(b.mul(mass, dv[j][i]), U_MS[i]) for i in range(3)]
        moments[j] = chain.vadd(
            chain.vadd(chain.matvec(J, dw[j]), chain.cross(w[j], chain.matvec(J, w[j]))), chain.cross(MS, dv[j])
        )
    torques = [0.0] * robot.n
    f_next = n_next = None
    for f in reversed(robot.joint_frames):
        j = f.j
        fj, nj = forces[j], moments[j]
        if f_next is not None:
            Rf = chain.matvec(chain.R[j + 1], f_next)
            fj = chain.vadd(fj, Rf)
            nj = chain.vadd(chain.vadd(nj, chain.matvec(chain.R[j + 1], n_next)), chain.cross(chain.P[j + 1], Rf))
        tau = b.mul(float(f.slope), nj[2] if f.sigma == 0 else fj[2])
        torques[j - 1] = b.add(tau, b.mul(params[f"Ia{j}"], qdd[j - 1]))
        f_next, n_next = fj, nj
    return torques


def composite_inertia_matrix(b: Builder, model: SymbolicModel, chain: Chain) -> list[list]:
    """M(q) by composite links: J^c_j = J_j + move(J^c_{j+1}), then unit-q̈ wrenches carried down."""
    robot = model.robot
    params = parameter_values(model)
    n = robot.n
    frames = robot.joint_frames
    comp: dict[int, tuple] = {}
    for f in reversed(frames):
        j = f.j
        J, MS, mass = _body(params, j)
        if j < n:
            Jc, MSc, Mc = comp[j + 1]
            R, P = chain.R[j + 1], chain.P[j + 1]
            m = chain.matvec(R, MSc)
            RJ = [[b.sum(b.mul(R[i][k], Jc[k][l]) for k in range(3)) for l in range(3)] for i in range(3)]
            RJRt = [[b.sum(b.mul(RJ[i][k], R[l][k]) for k in range(3)) for l in range(3)] for i in range(3)]
            pp = chain.dot(P, P)
            pm2 = b.mul(2.0, chain.dot(P, m))
            J = [
                [
                    b.add(
                        J[i][l],
                        b.add(
                            RJRt[i][l],
                            b.sub(
                                b.add(
                                    b.mul(Mc, b.sub(pp if i == l else 0.0, b.mul(P[i], P[l]))), pm2 if i == l else 0.0
                                ),
                                b.add(b.mul(P[i], m[l]), b.mul(m[i], P[l])),
                            ),
                        ),
                    )
                    for l in range(3)
                ]
                for i in range(3)
            ]
            MS = [b.add(MS[i], b.add(m[i], b.mul(Mc, P[i]))) for i in range(3)]
            mass = b.add(mass, Mc)
        comp[j] = (J, MS, mass)
    M = [[0.0] * n for _ in range(n)]
    z = [0.0, 0.0, 1.0]
    for f in frames:
        j = f.j
        Jc, MSc, Mc = comp[j]
        if f.sigma == 0:  # unit angular acceleration about z_j at O_j
            force, moment = chain.cross(z, MSc), chain.matvec(Jc, z)
        else:  # unit linear acceleration along z_j
            force, moment = [b.mul(Mc, x) for x in z], chain.cross(MSc, z)
        for i in range(j, 0, -1):
            fi = frames[i - 1]
            value = b.mul(float(fi.slope * f.slope), moment[2] if fi.sigma == 0 else force[2])
            if i == j:
                value = b.add(value, params[f"Ia{j}"])
            M[i - 1][j - 1] = M[j - 1][i - 1] = value
            if i > 1:
                Rf = chain.matvec(chain.R[i], force)
                moment = chain.vadd(chain.matvec(chain.R[i], moment), chain.cross(chain.P[i], Rf))
                force = Rf
    return M


def _fixed_transform(f) -> tuple:
    """(R, P) of a fixed frame relative to its antecedent (eq. 2.12 with constant theta, r)."""
    import numpy as np

    ca, sa = math.cos(f.alpha_value), math.sin(f.alpha_value)
    ct, st = math.cos(f.theta_value), math.sin(f.theta_value)
    cg, sg = math.cos(f.gamma_value), math.sin(f.gamma_value)
    Rz_g = np.array([[cg, -sg, 0], [sg, cg, 0], [0, 0, 1]])
    R = Rz_g @ np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]]) @ np.array([[ct, -st, 0], [st, ct, 0], [0, 0, 1]])
    P = Rz_g @ np.array([f.d_value, -f.r_value * sa, f.b_value + f.r_value * ca])
    return R, P


def tool_offset(robot) -> tuple[list[list[float]], list[float]]:
    """The constant (R, P) of the tool frame in the last moving frame of its chain."""
    import numpy as np

    from fswgen.kinematics.transforms import chain as frame_chain

    R_t, P_t = np.eye(3), np.zeros(3)
    for f in frame_chain(robot, robot.tool_frame):
        if f.is_joint:
            R_t, P_t = np.eye(3), np.zeros(3)
            continue
        R, P = _fixed_transform(f)
        P_t = P_t + R_t @ P
        R_t = R_t @ R
    return [[_snap(x) for x in row] for row in R_t], [_snap(x) for x in P_t]


def tool_pose_and_jacobian(b: Builder, model: SymbolicModel, chain: Chain) -> tuple[list[list], list, list[list]]:
    """(ʷR_t, ʷP_t, J): the tool frame's pose in the world frame (the DGM, eq. 2.15–2.17, after the
    robot file's base transform ʷT₀; frame 0 without one) and its geometric Jacobian, rows [v; ω]
    of the tool origin in the world frame (eq. 2.43–2.46): for a revolute joint j
    the column is s_j [z_j × (P_t − P_j); z_j], for a prismatic one s_j [z_j; 0], s_j the joint's slope."""
    from fswgen.kinematics.transforms import chain as frame_chain

    robot = model.robot
    base = robot.base_transform  # ʷT₀: the pose and the Jacobian come out in the world frame
    R = [[float(x) for x in row[:3]] for row in base[:3]]
    P = [float(x) for x in base[:3, 3]]
    axes: dict[int, tuple] = {}
    for f in frame_chain(robot, robot.tool_frame):
        if not f.is_joint:
            continue  # the tool's fixed frames come in as one constant offset below
        P = chain.vadd(P, chain.matvec(R, chain.P[f.j]))
        R = chain.matmul(R, chain.R[f.j])
        axes[f.j] = ([R[0][2], R[1][2], R[2][2]], P, f)
    R_t, P_t = tool_offset(robot)
    tool_p = chain.vadd(P, chain.matvec(R, P_t))
    tool_R = chain.matmul(R, R_t)
    columns = []
    for j in range(1, robot.n + 1):
        if j not in axes:
            columns.append([0.0] * 6)
            continue
        z, p, f = axes[j]
        slope = float(f.slope)
        if f.sigma == 0:
            v = chain.cross(z, [b.sub(tool_p[i], p[i]) for i in range(3)])
            columns.append([b.mul(slope, x) for x in (*v, *z)])
        else:
            columns.append([b.mul(slope, x) for x in z] + [0.0, 0.0, 0.0])
    J = [[columns[j][i] for j in range(robot.n)] for i in range(6)]
    return tool_R, tool_p, J


def wrench_torques(b: Builder, model: SymbolicModel, chain: Chain) -> list:
    """Jᵀ(q) F for a wrench F = [f; m] of the tool, in the tool frame, by the backward recursion
    (the term Jᵀ Fe of eq. 2.52 / 3.24): carried from the tool frame down to each joint."""
    robot = model.robot
    F = [b.input("F", i) for i in range(6)]
    R_snapped, P_snapped = tool_offset(robot)
    force = chain.matvec(R_snapped, F[:3])
    moment = chain.vadd(chain.matvec(R_snapped, F[3:]), chain.cross(P_snapped, force))
    torques = [0.0] * robot.n
    frames = robot.joint_frames
    for f in reversed(frames):
        j = f.j
        torques[j - 1] = b.mul(float(f.slope), moment[2] if f.sigma == 0 else force[2])
        if j > 1:
            R, P = chain.R[j], chain.P[j]
            rf = chain.matvec(R, force)
            moment = chain.vadd(chain.matvec(R, moment), chain.cross(P, rf))
            force = rf
    return torques


def friction_values(b: Builder, model: SymbolicModel, qd: list) -> list:
    """Ffr(q̇) = Fc sign(q̇) + Fv q̇ per joint (the link-side friction of the robot file)."""
    out = []
    for j, fr in enumerate(model.robot.friction):
        out.append(b.add(b.mul(fr.Fc, b.sign(qd[j])) if fr.Fc else 0.0, b.mul(fr.Fv, qd[j])))
    return out


def recursive_function(model: SymbolicModel, key: str, lean: bool = True):
    """The exact M (composite links), H or T (Newton–Euler, T with the friction) as one function;
    with ``lean``, its :func:`fswgen.dynamics.graph.leaner` form.

    The graph is the same for the same model, op for op: the simplification's recursive form
    (:mod:`fswgen.simplify.recursive_form`) names its nodes by their index in it."""
    finish = leaner if lean else (lambda f: f)
    n = model.n
    b = Builder()
    if key == "M":
        M = composite_inertia_matrix(b, model, Chain(b, model))
        outputs = [("M", i * n + j, M[i][j]) for i in range(n) for j in range(n)]
        return finish(b.function("M", outputs, "exact inertia matrix M(q), symmetric"))
    if key == "H":
        chain = Chain(b, model)
        qd = [b.input("qd", j) for j in range(n)]
        H = newton_euler_torques(b, model, chain, qd, [0.0] * n, True)
        return finish(
            b.function("H", [("H", i, H[i]) for i in range(n)], "exact H(q, qd) = Coriolis + centrifugal + gravity")
        )
    if key != "T":
        raise ValueError(f"no recursive function {key!r}")
    qd = [b.input("qd", j) for j in range(n)]
    chain = Chain(b, model)
    T = newton_euler_torques(b, model, chain, qd, [b.input("qdd", j) for j in range(n)], True)
    fr = friction_values(b, model, qd)
    return finish(
        b.function(
            "T", [("T", i, b.add(T[i], fr[i])) for i in range(n)], "exact torque T = M(q) qdd + H(q, qd) + Ffr(qd)"
        )
    )
