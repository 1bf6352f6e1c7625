"""Print builder functions as C99 and as numba Python (the same statements, the same order).

What a reader audits against the book: each revolute joint's cos/sin is named ``c<j>``/``s<j>`` as
in model.json and Khalil's notation; negations are folded into the statements that use them
((−a)·b = −(a·b) and (−a)·(−b) = a·b are exact in IEEE arithmetic, so no temporary holds a bare
negation); literals are the shortest decimal that reads back to the same double (``repr``).
"""

from __future__ import annotations

from fswgen.dynamics.graph import Function, Var

PARAMETER_DOCS = {
    "q": "joint positions (rad; m for prismatic joints)",
    "qd": "joint velocities (rad/s; m/s)",
    "qdd": "joint accelerations (rad/s^2; m/s^2)",
    "F": "tool wrench [Fx, Fy, Fz, Cx, Cy, Cz] in the tool frame (N, N m)",
    "K": "shared kinematics (the kinematics function): q, then cos q_j, sin q_j of each joint",
}
OUTPUT_UNITS = "SI: kg m^2, kg m, kg for M; N m, N for torques and forces"


def literal(value: float) -> str:
    """The shortest double literal that reads back exactly (``repr``), negative ones in parentheses."""
    text = repr(float(value))
    return f"({text})" if value < 0 else text


class _Names:
    """The printed name of every value: inputs ``q[j]``, joint trig ``c<j>``/``s<j>``, temporaries
    ``v<k>``; a negation is its operand's name with a sign, never a temporary of its own."""

    def __init__(self, function: Function, output: str | None = None, rename: str | None = None, n: int = 0) -> None:
        self.name: dict[int, str] = {}
        self.negated: dict[int, int] = {}
        self.read: list[tuple[str, str]] = []  # (name, element read): the cos/sin read from K
        ops = function.ops
        count = 0
        for op in ops:
            i = op.target.index
            if op.kind == "input":
                array, element = op.args
                self.name[i] = f"{array}[{element}]"
                if array == "K" and n <= element < 3 * n:  # kinematics_code's layout
                    self.name[i] = f"{'cs'[(element - n) % 2]}{(element - n) // 2 + 1}"
                    self.read.append((self.name[i], f"K[{element}]"))
            elif op.kind == "neg":
                self.negated[i] = op.args[0].index
            elif op.kind in ("cos", "sin") and isinstance(op.args[0], Var) and ops[op.args[0].index].kind == "input":
                array, element = ops[op.args[0].index].args
                if array == "q":
                    self.name[i] = f"{op.kind[0]}{element + 1}"
                else:
                    self.name[i], count = f"v{count}", count + 1
            else:
                self.name[i], count = f"v{count}", count + 1
        self.output, self.rename = output, rename

    def signed(self, a) -> tuple[str, bool]:
        """(name, negative) of a value: a literal, or a variable possibly negated."""
        if not isinstance(a, Var):
            return literal(a), False
        if a.index in self.negated:
            return self.name[self.negated[a.index]], True
        return self.name[a.index], False

    def text(self, a) -> str:
        name, negative = self.signed(a)
        return f"-{name}" if negative else name

    def array(self, array: str) -> str:
        return self.rename if self.rename is not None and array == self.output else array


def _expr(op, names: _Names, lang: str) -> str:
    if op.kind == "add":
        x, y = op.args
        return f"{names.text(x)} + {_operand(y, names)}"
    if op.kind == "sub":
        x, y = op.args
        return f"{names.text(x)} - {_operand(y, names)}"
    if op.kind == "mul":
        (x, nx), (y, ny) = (names.signed(a) for a in op.args)
        a, b = op.args
        if not isinstance(a, Var) or not isinstance(b, Var):  # fold the sign into the literal
            constant, var = (a, b) if not isinstance(a, Var) else (b, a)
            name, negative = names.signed(var)
            return f"{literal(-constant if negative else constant)} * {name}"
        return f"{'-' if nx != ny else ''}{x} * {y}"
    if op.kind in ("cos", "sin", "sqrt"):
        arg = names.text(op.args[0])
        return f"{op.kind}({arg})" if lang == "c" else f"math.{op.kind}({arg})"
    if op.kind == "sign":
        arg = _operand(op.args[0], names)
        if lang == "c":
            return f"(double)(({arg} > 0.0) - ({arg} < 0.0))"
        return f"float(({arg} > 0.0) - ({arg} < 0.0))"
    raise ValueError(op.kind)


def _operand(a, names: _Names) -> str:
    """A value as the right operand of + or -, or inside a comparison: a negation in parentheses."""
    name, negative = names.signed(a)
    return f"(-{name})" if negative else name


def output_shape(name: str, n: int, size: int) -> tuple[int, int]:
    """(rows, columns) of an emitted function's output; columns 0 for a vector."""
    if name == "DGM":
        return 4, 4
    if name == "J":
        return 6, n
    if name in ("Y", "Ys"):
        return n, size // n
    return (n, n) if size == n * n and size > n else (size, 0)


def doc_lines(function: Function, params: list[str], n: int, out_size: int) -> list[str]:
    """The function's doc block: what it computes, each argument with its shape and units, op counts."""
    lines = function.doc.splitlines()
    for p in params[:-1]:
        size = {"F": 6, "K": 3 * n}.get(p, n)
        lines.append(f"  {p:<4} [{size}] {PARAMETER_DOCS.get(p, '')}".rstrip())
    rows, cols = output_shape(function.name, n, out_size)
    layout = f"{rows}x{cols} row-major" if cols else f"{out_size}"
    lines.append(f"  {params[-1]:<4} [{out_size}] output, {layout} ({OUTPUT_UNITS})")
    c = function.counts()
    lines.append(
        f"  ops: {c['adds']} adds, {c['multiplies']} multiplies, {c['negations']} negations (folded), "
        f"{c['trig']} trig, {c['other']} other"
    )
    return lines


def c_function(function: Function, prefix: str, params: list[str], n: int, out_size: int) -> str:
    head = ["/* " + "\n * ".join(doc_lines(function, params, n, out_size)) + " */"]
    if function.calls is not None and function.select:
        out, rows, kept = params[-1], n, len(function.select)
        columns = ", ".join(str(c) for c in function.select)
        lines = [
            *head,
            f"void {prefix}_{function.name}({_c_signature(params)})",
            "{",
            f"    const int kept[{kept}] = {{{columns}}};",
            f"    double full[{rows * function.width}];",
            f"    {prefix}_{function.calls}({', '.join(params[:-1])}, full);",
            f"    for (int i = 0; i < {rows}; ++i)",
            f"        for (int k = 0; k < {kept}; ++k)",
            f"            {out}[i * {kept} + k] = full[i * {function.width} + kept[k]];",
            "}",
        ]
        return "\n".join(lines)
    if function.calls is not None:
        out = params[-1]
        lines = [
            *head,
            f"void {prefix}_{function.name}({_c_signature(params)})",
            "{",
            f"    {prefix}_{function.calls}({', '.join(params[:-1])}, {out});",
        ]
        lines += [f"    {out}[{element}] += {literal(value)};" for element, value in function.constants]
        return "\n".join([*lines, "}"])
    names = _Names(function, n=n)
    used = {op.args[0] for op in function.ops if op.kind == "input"}
    lines = [*head, f"void {prefix}_{function.name}({_c_signature(params)})", "{"]
    for p in params[:-1]:
        if p not in used:
            lines.append(f"    (void){p};")
    lines.append("    /* intermediates */")
    lines += [f"    const double {name} = {element};" for name, element in names.read]
    for op in function.ops:
        if op.kind not in ("input", "neg"):
            lines.append(f"    const double {names.name[op.target.index]} = {_expr(op, names, 'c')};")
    lines.append("    /* outputs */")
    for array, element, value in function.outputs:
        lines.append(f"    {array}[{element}] = {names.text(value)};")
    lines.append("}")
    return "\n".join(lines)


def _c_signature(params: list[str]) -> str:
    return ", ".join(f"double {p}[]" if p == params[-1] else f"const double {p}[]" for p in params)


def c_prototype(function: Function, prefix: str, params: list[str]) -> str:
    doc = function.doc.splitlines()[0]
    return f"/* {doc} */\nvoid {prefix}_{function.name}({_c_signature(params)});"


def numba_function(function: Function, params: list[str], n: int, out_size: int, shape: str) -> str:
    """The function as numba Python returning its output as an array of ``shape``."""
    out = params[-1]
    doc = doc_lines(function, params, n, out_size)
    doc[0] = f"{doc[0]}; returns an array of shape {shape}."
    head = [
        "@njit(cache=True)",
        f"def {function.name}({', '.join(params[:-1])}):",
        '    """' + "\n    ".join(doc) + '\n    """',
    ]
    if function.calls is not None and function.select:
        columns = ", ".join(str(c) for c in function.select)
        call = f"{function.calls}({', '.join(params[:-1])})"
        return "\n".join([*head, f"    return np.ascontiguousarray({call}[:, np.array([{columns}])])"])
    if function.calls is not None:
        lines = [*head, f"    out = {function.calls}({', '.join(params[:-1])}).ravel().copy()"]
        lines += [f"    out[{element}] += {literal(value)}" for element, value in function.constants]
        return "\n".join([*lines, f"    return out.reshape({shape})"])
    names = _Names(function, out, "out", n)
    lines = [*head, f"    out = np.empty({out_size})"]
    lines += [f"    {name} = {element}" for name, element in names.read]
    for op in function.ops:
        if op.kind not in ("input", "neg"):
            lines.append(f"    {names.name[op.target.index]} = {_expr(op, names, 'py')}")
    for array, element, value in function.outputs:
        lines.append(f"    {names.array(array)}[{element}] = {names.text(value)}")
    lines.append(f"    return out.reshape({shape})")
    return "\n".join(lines)


def numba_batch(name: str, params: list[str], shape: str) -> str:
    """``<name>_batch``: ``name`` over states stacked in rows, (P, n) arrays -> (P, *shape)."""
    upper = [p.upper() if p != "q" else "Q" for p in params[:-1]]
    rows = ", ".join(f"{p}[p]" for p in upper)
    return (
        f"@njit(cache=True)\ndef {name}_batch({', '.join(upper)}):\n"
        f'    """{name} over states stacked in rows: (P, ...) arrays -> (P, {shape[1:-1]})."""\n'
        f"    out = np.empty(({upper[0]}.shape[0],) + {shape})\n"
        f"    for p in range({upper[0]}.shape[0]):\n"
        f"        out[p] = {name}({rows})\n"
        f"    return out"
    )
