"""The identification model T = Y(q, q̇, q̈) β + friction, as straight-line code.

Newton–Euler is linear in each link's ten standard parameters (thesis §2.4; Khalil & Dombre
ch. 12): link j's wrench is a sum of one wrench per parameter, F_j = M_j V̇_j + ω̇_j × MS_j +
ω_j × (ω_j × MS_j), N_j = J_j ω̇_j + ω_j × (J_j ω_j) + MS_j × V̇_j, each carried down the chain
like the full wrench; joint i ≤ j takes its z component. The column of a base parameter is the
column of the standard parameter that stands for it: a parameter the regrouping eliminates has a
column that is a combination of the kept ones with the regrouping's coefficients, so
Σ_std Y_p φ_p = Σ_base Y_b β_b. Friction adds sign(q̇_j) (Coulomb) and q̇_j (viscous) columns
per joint, and optionally a constant offset per joint.
"""

from __future__ import annotations

from dataclasses import dataclass

from fswgen.dynamics.graph import Builder, Function, leaner
from fswgen.dynamics.model import SymbolicModel
from fswgen.dynamics.recursive_graph import Chain, link_kinematics
from fswgen.dynamics.symbols import parameter_kind

_AXES = {"X": 0, "Y": 1, "Z": 2}
_TENSOR = {"XX": (0, 0), "XY": (0, 1), "XZ": (0, 2), "YY": (1, 1), "YZ": (1, 2), "ZZ": (2, 2)}


@dataclass(frozen=True)
class RegressorColumns:
    """The columns of Y in order: names (base parameters, then Fc<j>, Fv<j>, Off<j>), the values
    that make Y β the model's torque, and what each column is: (kind, joint) with kind the
    standard parameter that stands for a base parameter (XX … M, Ia) or Fc, Fv, Off."""

    names: tuple[str, ...]
    values: tuple[float, ...]
    sources: tuple[tuple[str, int], ...]

    def __len__(self) -> int:
        return len(self.names)


def regressor_columns(model: SymbolicModel, dropped: tuple[str, ...] = (), offsets: bool = False) -> RegressorColumns:
    """The base parameters of ``model`` (those in ``dropped``, e.g. a simplification's negligible
    ones, left out), then Coulomb and viscous friction of every joint, then offsets if asked."""
    names: list[str] = []
    values: list[float] = []
    sources: list[tuple[str, int]] = []
    for p in model.base.parameters:
        if p.name in dropped:
            continue
        names.append(p.name)
        values.append(p.value)
        sources.append(parameter_kind(p.symbol))
    for j, fr in enumerate(model.robot.friction, start=1):
        names += [f"Fc{j}", f"Fv{j}"]
        values += [fr.Fc, fr.Fv]
        sources += [("Fc", j), ("Fv", j)]
    if offsets:
        for j in range(1, model.n + 1):
            names.append(f"Off{j}")
            values.append(0.0)
            sources.append(("Off", j))
    return RegressorColumns(tuple(names), tuple(float(v) for v in values), tuple(sources))


def _unit_wrench(b: Builder, chain: Chain, name: str, w: list, dw: list, dv: list) -> tuple[list, list]:
    """(f, n) of link j's wrench per unit of its standard parameter ``name`` (without the index)."""
    zero = [0.0, 0.0, 0.0]
    if name == "M":
        return list(dv), zero
    if name in ("MX", "MY", "MZ"):
        e = [0.0, 0.0, 0.0]
        e[_AXES[name[1]]] = 1.0
        return chain.vadd(chain.cross(dw, e), chain.cross(w, chain.cross(w, e))), chain.cross(e, dv)
    a, c = _TENSOR[name]
    E = [[0.0] * 3 for _ in range(3)]
    E[a][c] = E[c][a] = 1.0
    return zero, chain.vadd(chain.matvec(E, dw), chain.cross(w, chain.matvec(E, w)))


def regressor_rows(b: Builder, model: SymbolicModel, columns: RegressorColumns) -> list[list]:
    """Y as builder values, n rows of len(columns) (inputs q, qd, qdd)."""
    robot = model.robot
    n = robot.n
    chain = Chain(b, model)
    qd = [b.input("qd", j) for j in range(n)]
    qdd = [b.input("qdd", j) for j in range(n)]
    w, dw, dv = link_kinematics(b, model, chain, qd, qdd, True)
    frames = {f.j: f for f in robot.joint_frames}
    Y: list[list] = [[0.0] * len(columns) for _ in range(n)]
    for col, (kind, j) in enumerate(columns.sources):
        if kind == "Fc":
            Y[j - 1][col] = b.sign(qd[j - 1])
        elif kind == "Fv":
            Y[j - 1][col] = qd[j - 1]
        elif kind == "Off":
            Y[j - 1][col] = 1.0
        elif kind == "Ia":
            Y[j - 1][col] = qdd[j - 1]
        if kind in ("Fc", "Fv", "Off", "Ia"):
            continue
        force, moment = _unit_wrench(b, chain, kind, w[j], dw[j], dv[j])
        for i in range(j, 0, -1):
            fi = frames[i]
            Y[i - 1][col] = b.mul(float(fi.slope), moment[2] if fi.sigma == 0 else force[2])
            if i > 1:
                Rf = chain.matvec(chain.R[i], force)
                moment = chain.vadd(chain.matvec(chain.R[i], moment), chain.cross(chain.P[i], Rf))
                force = Rf
    return Y


def regressor_function(model: SymbolicModel, columns: RegressorColumns, name: str, doc: str) -> Function:
    """``name``(q, qd, qdd) → Y, n × len(columns) row-major, as straight-line code."""
    b = Builder()
    Y = regressor_rows(b, model, columns)
    width = len(columns)
    outputs = [("Y", i * width + c, Y[i][c]) for i in range(model.n) for c in range(width)]
    listing = ", ".join(columns.names)
    return leaner(b.function(name, outputs, f"{doc}\ncolumns: {listing}"))


def column_tables(model: SymbolicModel, simplification_negligible: tuple[str, ...] | None) -> list:
    """[(label, columns)] of Y, and of Ys after a simplification."""
    out = [("Y", regressor_columns(model))]
    if simplification_negligible is not None:
        out.append(("Ys", regressor_columns(model, simplification_negligible)))
    return out


def column_tables_c(prefix: str, tables: list) -> tuple[str, str]:
    """(declarations, definitions): ``<P>_N<label>``, ``<p>_<label>_names`` and ``<p>_<label>_beta``."""
    from fswgen.emit.printers import literal

    decl, defs = [], []
    for label, columns in tables:
        size = len(columns)
        decl.append(
            f"/* {label}'s columns: their names and the values that make {label} beta the model's torque */\n"
            f"#define {prefix.upper()}_N{label.upper()} {size}\n"
            f"extern const char *const {prefix}_{label}_names[{size}];\n"
            f"extern const double {prefix}_{label}_beta[{size}];"
        )
        names = ", ".join(f'"{x}"' for x in columns.names)
        values = ", ".join(literal(v) for v in columns.values)
        defs.append(
            f"const char *const {prefix}_{label}_names[{size}] = {{{names}}};\n"
            f"const double {prefix}_{label}_beta[{size}] = {{{values}}};"
        )
    return "\n\n".join(decl), "\n\n".join(defs)


def column_tables_py(tables: list) -> str:
    """``<LABEL>_NAMES`` and ``<LABEL>_BETA`` of each table, for the numba module."""
    parts = []
    for label, columns in tables:
        names = ", ".join(f'"{x}"' for x in columns.names)
        values = ", ".join(repr(float(v)) for v in columns.values)
        parts.append(
            f"# {label}'s columns: their names and the values that make {label} @ beta the model's torque\n"
            f"{label.upper()}_NAMES = ({names},)\n{label.upper()}_BETA = np.array([{values}])"
        )
    return "\n\n".join(parts)
