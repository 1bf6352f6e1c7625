"""Assemble the emitted functions and files (C99 header and source, numba module).

Code shape (chosen per function by a deterministic cost model, adds + multiplies + 20 × trig
calls, so that the same input always gives the same bytes):
- exact M: composite links with named intermediates; exact H, G, T: recursive Newton–Euler. The
  candidates counted are the recursive form and the straight-line harmonic form of the full IR.
- simplified Ms, Hs, Ts: the simplification's recursive form where step 4 chose it (the exact
  recursion with its negligible nodes fixed, :mod:`fswgen.simplify.recursive_form`), otherwise
  the pruned harmonic sums from shared complex products of each joint's cos/sin (2n trig calls),
  or one cos(k·q − φ) call per term (both built, the cheaper emitted).

:func:`candidate_functions` gives every candidate, for ``make bench`` to time them.
"""

from __future__ import annotations

from dataclasses import dataclass

from fswgen import __version__
from fswgen.dynamics.allocation import fewer_collections
from fswgen.dynamics.graph import TRIG_WEIGHT, Builder, Function, cost, leaner
from fswgen.dynamics.harmonic_graph import cheapest_costs, harmonic_functions, sum_exceeds
from fswgen.dynamics.model import SymbolicModel
from fswgen.dynamics.recursive_graph import (
    Chain,
    newton_euler_torques,
    recursive_function,
    tool_pose_and_jacobian,
    wrench_torques,
)
from fswgen.emit.joint_torques_code import joint_torques_c, joint_torques_numba
from fswgen.emit.kinematics_code import shared_kinematics
from fswgen.emit.printers import c_function, c_prototype, numba_batch, numba_function, output_shape
from fswgen.emit.regressor_code import (
    column_tables,
    column_tables_c,
    column_tables_py,
    regressor_columns,
    regressor_function,
)
from fswgen.emit.templates_text import template
from fswgen.simplify.recursive_form import pruned_function
from fswgen.simplify.steps import Simplification

PARAMS = {
    "M": ["q", "M"],
    "H": ["q", "qd", "H"],
    "G": ["q", "G"],
    "T": ["q", "qd", "qdd", "T"],
    "Me": ["q", "Me"],
    "JtF": ["q", "F", "JtF"],
    "DGM": ["q", "T"],
    "J": ["q", "J"],
    "Y": ["q", "qd", "qdd", "Y"],
}


@dataclass(frozen=True)
class Emitted:
    functions: tuple[tuple[Function, list[str], int], ...]  # (function, parameter names, output size)
    choices: tuple[str, ...]  # lines explaining the code shapes


def recursive_functions(model: SymbolicModel) -> dict[str, Function]:
    n = model.n
    out = {key: recursive_function(model, key) for key in ("M", "H")}
    b = Builder()
    G = newton_euler_torques(b, model, Chain(b, model), [0.0] * n, [0.0] * n, True)
    out["G"] = b.function("G", [("G", i, G[i]) for i in range(n)], "exact gravity torques G(q)")
    out["T"] = recursive_function(model, "T")
    b = Builder()
    tau = wrench_torques(b, model, Chain(b, model))
    out["JtF"] = b.function(
        "JtF",
        [("JtF", i, tau[i]) for i in range(n)],
        "J(q)^T F for a tool wrench F = [f; m] in the tool frame (eq. 2.46)",
    )
    b = Builder()
    R_t, P_t, Jg = tool_pose_and_jacobian(b, model, Chain(b, model))
    pose = [("T", 4 * i + k, (R_t[i][k] if k < 3 else P_t[i])) for i in range(3) for k in range(4)]
    pose += [("T", 12 + k, 1.0 if k == 3 else 0.0) for k in range(4)]
    out["DGM"] = b.function(
        "DGM", pose, "direct geometric model: the tool frame's 4x4 transform in frame 0 (eq. 2.15-2.17)"
    )
    out["J"] = b.function(
        "J",
        [("J", i * n + j, Jg[i][j]) for i in range(6) for j in range(n)],
        "geometric Jacobian of the tool origin, rows [v; w] in frame 0 (eq. 2.43-2.46)",
    )
    for key in ("G", "JtF", "DGM", "J"):  # M, H, T: recursive_function gives the leaner form
        out[key] = leaner(out[key])
    drives = model.robot.drives
    if drives is not None:
        import numpy as np

        N = drives.ratio_matrix()
        extra = N.T @ np.diag(drives.rotor_inertia) @ N
        constants = tuple((i * n + j, float(extra[i, j])) for i in range(n) for j in range(n) if extra[i, j] != 0.0)
        out["Me"] = Function(
            "Me",
            (("q", 0),),
            (),
            (),
            "equivalent inertia Me(q) = M(q) + N^T Ia N (eq. 5.62)",
            calls="M",
            constants=constants,
        )
    return out


@fewer_collections()
def emit_model(model: SymbolicModel, simplification: Simplification | None) -> Emitted:
    n = model.n
    recursive = recursive_functions(model)
    over = {key: sum_exceeds(model, key, cost(recursive[key])) for key in ("M", "H", "T")}
    harmonic_full = harmonic_functions(model, "", None, "exact", keys=tuple(k for k, v in over.items() if v is None))
    functions = []
    choices = []
    for key in ("M", "H", "G", "T", "Me", "JtF", "DGM", "J"):
        if key not in recursive:
            continue
        f = recursive[key]
        shape = {
            "M": "composite links",
            "Me": "a call of M plus the constant N^T Ia N",
            "DGM": "the product of the MDH transforms",
            "J": "the MDH transforms' axes and origins",
        }.get(key, "recursive Newton-Euler")
        note = ""
        alt = harmonic_full.get(key)
        if over.get(key) is not None:
            note = (
                f"; the straight-line harmonic form of the full IR would cost more: its {over[key]} alone "
                f"sums more than {cost(f) + 1} terms (not built)"
            )
        elif alt is not None:
            note = f"; the straight-line harmonic form of the full IR would cost {cost(alt)}"
            if cost(alt) < cost(f):
                f, shape, note = Function(key, alt.inputs, alt.ops, alt.outputs, f.doc), "harmonic sums", ""
        if key == "Me":
            choices.append(f"Me: {shape} ({len(f.constants)} adds)")
        else:
            choices.append(f"{f.name}: {shape} with named intermediates, cost {cost(f)}{note}")
        functions.append((f, PARAMS[key], {"M": n * n, "Me": n * n, "DGM": 16, "J": 6 * n}.get(key, n)))
    columns = regressor_columns(model)
    Y = regressor_function(
        model, columns, "Y", "regressor: T = Y(q, qd, qdd) beta, beta = the base parameters, then Fc, Fv per joint"
    )
    choices.append(f"Y: recursive Newton-Euler per parameter, {len(columns)} columns, cost {cost(Y)}")
    functions.append((Y, PARAMS["Y"], n * len(columns)))
    if simplification is not None:
        reduced = regressor_columns(model, simplification.negligible)
        kept = tuple(columns.names.index(x) for x in reduced.names)
        listing = ", ".join(reduced.names)
        Ys = Function(
            "Ys",
            Y.inputs,
            (),
            (),
            f"regressor without the simplification's negligible parameters (kp step): a call of Y, "
            f"its columns {', '.join(str(k) for k in kept)}\ncolumns: {listing}",
            calls="Y",
            select=kept,
            width=len(columns),
        )
        choices.append(f"Ys: a call of Y without the columns of {', '.join(simplification.negligible) or 'nothing'}")
        functions.append((Ys, PARAMS["Y"], n * len(reduced)))
    if simplification is not None:
        reduced_model = simplification.simplified
        for key in ("M", "H", "T"):
            graph = simplification.recursive.get(key)
            pruned = pruned_function(model, graph, recursive[key]) if graph is not None else None
            if graph is not None and pruned is not None:
                larger = sum_exceeds(reduced_model, key, cost(pruned))
                if larger is not None:  # the bound decides: the harmonic sums are not built
                    choices.append(
                        f"{pruned.name}: the exact recursion with {len(graph.fixed)} nodes fixed by step 4, cost "
                        f"{cost(pruned)}; the harmonic sums would cost more: their {larger} alone sums more than "
                        f"{cost(pruned) + 1} terms (not built)"
                    )
                    functions.append((pruned, PARAMS[key], n * n if key == "M" else n))
                    continue
            simplified = harmonic_functions(reduced_model, "s", simplification.kw_removed, "simplified", keys=(key,))
            direct = harmonic_functions(reduced_model, "s", None, "simplified", direct=True, keys=(key,))
            f = simplified[key]
            if graph is not None and pruned is not None:
                f = pruned
                choices.append(
                    f"{f.name}: the exact recursion with {len(graph.fixed)} nodes fixed by step 4, cost {cost(f)}; "
                    f"the harmonic sums would cost {cheapest_costs(simplified, direct)[key]}"
                )
            elif key in direct and cost(direct[key]) < cost(f):
                f = direct[key]
                choices.append(f"{f.name}: one cos(k.q - phi) call per term, cost {cost(f)}")
            else:
                other = f"; one cos(k.q - phi) call per term would cost {cost(direct[key])}" if key in direct else ""
                choices.append(f"{f.name}: shared complex products of each joint's cos/sin, cost {cost(f)}{other}")
            functions.append((f, PARAMS[key], n * n if key == "M" else n))
    shared = shared_kinematics(model, functions)
    choices.append(
        "kinematics: q and each joint's cos/sin once per control cycle, read by "
        + ", ".join(f.name for f, _, _ in shared[1:])
        + f" (cost {cost(shared[0][0])}; each _k function costs its own less its trig calls)"
    )
    functions += shared
    return Emitted(tuple(functions), tuple(choices))


def candidate_functions(model: SymbolicModel, simplification: Simplification) -> dict[str, Function]:
    """All code shapes of M and H under distinct names, for timing: exact recursive and harmonic,
    simplified with shared products, with direct trig calls and in the recursive form of step 4."""
    out = {}
    groups: tuple[tuple[str, dict[str, Function]], ...] = (
        ("rec", recursive_functions(model)),
        ("harm", harmonic_functions(model, "", None, "exact")),
        ("shared", harmonic_functions(simplification.simplified, "s", None, "simplified")),
        ("direct", harmonic_functions(simplification.simplified, "s", None, "simplified", direct=True)),
    )
    if {"M", "H"} <= set(simplification.recursive):
        step4 = {key: pruned_function(model, simplification.recursive[key]) for key in ("M", "H")}
        groups = (*groups, ("step4", step4))
    for label, group in groups:
        for key in ("M", "H"):
            f = group[key]
            out[f"{key}_{label}"] = Function(f"{key}_{label}", f.inputs, f.ops, f.outputs, f.doc)
    return out


def banner(model: SymbolicModel, simplification: Simplification | None, emitted: Emitted, style: str) -> str:
    robot = model.robot
    lines = [
        f"Generated by fswgen {__version__}; do not edit.",
        f"Robot {robot.name}, robot file sha256 {robot.sha256}.",
        "Numeric parameter values are folded in (shortest round-trip literals).",
    ]
    if simplification is not None:
        s = simplification.settings
        lines.append(
            f"Simplification: kt {s.kt:g}, kp {s.kp:g}, kw {s.kw:g}, norm {s.norm}; box: {simplification.box.source}."
        )
    lines.append("Operation counts (adds, multiplies, negations, trig calls, other):")
    for f, _, _ in emitted.functions:
        c = f.counts()
        lines.append(
            f"  {f.name}: {c['adds']} adds, {c['multiplies']} multiplies, {c['negations']} negations, "
            f"{c['trig']} trig, {c['other']} other"
        )
    lines.append(f"Code shapes (cost = adds + multiplies + negations + {TRIG_WEIGHT} x trig + other):")
    lines += [f"  {c}" for c in emitted.choices]
    prefix = " * " if style == "c" else ""
    return "\n".join(prefix + line for line in lines)


def c_files(model: SymbolicModel, simplification: Simplification | None, emitted: Emitted) -> dict[str, str]:
    prefix = model.robot.name
    header = f"{prefix}_model.h"
    text_banner = banner(model, simplification, emitted, "c")
    protos = "\n\n".join(c_prototype(f, prefix, params) for f, params, _ in emitted.functions)
    bodies = "\n\n".join(c_function(f, prefix, params, model.n, size) for f, params, size in emitted.functions)
    proto, body = joint_torques_c(model, prefix)
    protos += "\n\n" + proto
    bodies += "\n\n" + body
    negligible = simplification.negligible if simplification is not None else None
    decl, defs = column_tables_c(prefix, column_tables(model, negligible))
    protos += "\n\n" + decl
    bodies += "\n\n" + defs
    fields = {"prefix": prefix, "n": model.n, "nn": model.n * model.n}
    protos += "\n\n" + template("forward.h.tmpl").substitute(fields).rstrip("\n")
    bodies += "\n\n" + template("forward.c.tmpl").substitute(fields).rstrip("\n")
    if model.robot.drives is not None:
        from fswgen.emit.observer_code import observer_c

        decl, src = observer_c(model, prefix, simplification is not None)
        protos += "\n\n" + decl
        bodies += "\n\n" + src
    h = template("model.h.tmpl").substitute(
        banner=text_banner, GUARD=f"{prefix.upper()}_MODEL_H", PREFIX=prefix.upper(), n=model.n, prototypes=protos
    )
    c = template("model.c.tmpl").substitute(banner=text_banner, header=header, functions=bodies)
    return {header: h, f"{prefix}_model.c": c}


def numba_file(model: SymbolicModel, simplification: Simplification | None, emitted: Emitted) -> dict[str, str]:
    n = model.n
    parts = []
    for f, params, size in emitted.functions:
        height, width = output_shape(f.name, n, size)
        shape = f"({height}, {width})" if width else f"({height},)"
        parts.append(numba_function(f, params, n, size, shape))
        parts.append(numba_batch(f.name, params, shape))
    parts.append(column_tables_py(column_tables(model, simplification.negligible if simplification else None)))
    parts.append(joint_torques_numba(model))
    parts.append(template("forward.py.tmpl").substitute(n=n).rstrip("\n"))
    if model.robot.drives is not None:
        from fswgen.emit.observer_code import observer_numba

        parts.append(observer_numba(model, simplification is not None))
    text = template("model.py.tmpl").substitute(
        banner=banner(model, simplification, emitted, "py"), n=n, functions="\n\n\n".join(parts)
    )
    return {f"{model.robot.name}_model.py": text}


def emitted_files(model: SymbolicModel, simplification: Simplification | None, languages) -> dict[str, str]:
    """{file name: text} of the model's code in each of ``languages`` ("c", "numba")."""
    emitted = emit_model(model, simplification)
    files: dict[str, str] = {}
    if "c" in languages:
        files.update(c_files(model, simplification, emitted))
    if "numba" in languages:
        files.update(numba_file(model, simplification, emitted))
    return files


def cmake_file(prefix: str) -> str:
    """``CMakeLists.txt``: the emitted C of robot ``prefix`` as a static C99 library (``<prefix>_model``)."""
    return template("CMakeLists.txt.tmpl").substitute(version=__version__, robot=prefix)
