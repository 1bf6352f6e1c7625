"""C99 and numba code of the robot file's ``joint_torques`` (e.g. the KR500's axis-2 compensator).

``<p>_Textra(q, out)`` / ``Textra(q)``: the torques the motors spend in addition to
M q̈ + H + Ffr (eq. 3.45 leaves them out of T; the plant, the controller's feed-forward and the
observer add them). Zeros when the robot file has no ``joint_torques``. The expressions are the
robot file's, with the geometry folded in (17 significant digits, sympy's printer).
"""

from __future__ import annotations

import sympy as sp

from fswgen.dynamics.model import SymbolicModel

DOC = "robot file joint_torques(q) (e.g. gravity compensator), added to M qdd + H + Ffr; zeros if none"


def _folded(model: SymbolicModel) -> list[tuple[int, sp.Expr, list[int]]]:
    """(joint index, expression with the geometry folded, joints it uses)."""
    robot = model.robot
    geometry = {sp.Symbol(k, real=True): sp.Float(v, 17) for k, v in robot.geometry.items()}
    out = []
    for j, expr in sorted(robot.joint_torques.items()):
        folded = expr.xreplace(geometry)
        used = sorted(int(str(s)[1:]) for s in folded.free_symbols if str(s)[0] == "q" and str(s)[1:].isdigit())
        out.append((j - 1, folded, used))
    return out


def joint_torques_c(model: SymbolicModel, prefix: str) -> tuple[str, str]:
    """(prototype, definition) of ``<p>_Textra``."""
    n = model.n
    proto = f"/* {DOC} */\nvoid {prefix}_Textra(const double q[], double Textra[]);"
    lines = [f"void {prefix}_Textra(const double q[], double Textra[])", "{", "    int j;"]
    terms = _folded(model)
    used = sorted({k for _, _, u in terms for k in u})
    lines += [f"    const double q{k} = q[{k - 1}];" for k in used]
    if not used:
        lines.append("    (void)q;")
    lines.append(f"    for (j = 0; j < {n}; ++j) Textra[j] = 0.0;")
    lines += [f"    Textra[{j}] = {sp.ccode(expr)};" for j, expr, _ in terms]
    lines.append("}")
    return proto, "\n".join(lines)


def joint_torques_numba(model: SymbolicModel) -> str:
    n = model.n
    terms = _folded(model)
    used = sorted({k for _, _, u in terms for k in u})
    body = [f"    q{k} = q[{k - 1}]" for k in used]
    body += [f"    out[{j}] = {sp.pycode(expr, fully_qualified_modules=True)}" for j, expr, _ in terms]
    return (
        "@njit(cache=True)\ndef Textra(q):\n"
        f'    """{DOC}"""\n'
        f"    out = np.zeros({n})\n" + "".join(line + "\n" for line in body) + "    return out"
    )
