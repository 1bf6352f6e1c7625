"""Print builder functions as C99 and as numba Python (the same statements, the same order)."""

from __future__ import annotations

from fswgen.emit.builder import Function, Var


def literal(value: float) -> str:
    """A double literal with 17 significant digits (exact round trip), always with . or e."""
    text = f"{value:.17g}"
    if "e" not in text and "." not in text and "n" not in text:
        text += ".0"
    return f"({text})" if value < 0 else text


def _arg(a, names: dict[int, str]) -> str:
    return names[a.index] if isinstance(a, Var) else literal(a)


def _expr(op, names: dict[int, str], lang: str) -> str:
    a = [_arg(x, names) for x in op.args]
    if op.kind == "add":
        return f"{a[0]} + {a[1]}"
    if op.kind == "sub":
        return f"{a[0]} - {a[1]}"
    if op.kind == "mul":
        return f"{a[0]} * {a[1]}"
    if op.kind == "neg":
        return f"-{a[0]}"
    if op.kind in ("cos", "sin", "sqrt"):
        return f"{op.kind}({a[0]})" if lang == "c" else f"math.{op.kind}({a[0]})"
    if op.kind == "sign":
        if lang == "c":
            return f"(double)(({a[0]} > 0.0) - ({a[0]} < 0.0))"
        return f"float(({a[0]} > 0.0) - ({a[0]} < 0.0))"
    raise ValueError(op.kind)


def _names(function: Function) -> dict[int, str]:
    names = {}
    count = 0
    for op in function.ops:
        if op.kind == "input":
            array, element = op.args
            names[op.target.index] = f"{array}[{element}]"
        else:
            names[op.target.index] = f"v{count}"
            count += 1
    return names


def c_function(function: Function, prefix: str, params: list[str]) -> str:
    if function.calls is not None:
        out = params[-1]
        lines = [f"/* {line} */" for line in function.doc.splitlines()]
        lines += [
            f"void {prefix}_{function.name}({_c_signature(params)})",
            "{",
            f"    {prefix}_{function.calls}({', '.join(params[:-1])}, {out});",
        ]
        lines += [f"    {out}[{element}] += {literal(value)};" for element, value in function.constants]
        return "\n".join([*lines, "}"])
    names = _names(function)
    used = {op.args[0] for op in function.ops if op.kind == "input"}
    lines = [f"/* {line} */" for line in function.doc.splitlines()]
    lines.append(f"void {prefix}_{function.name}({_c_signature(params)})")
    lines.append("{")
    for p in params[:-1]:
        if p not in used:
            lines.append(f"    (void){p};")
    for op in function.ops:
        if op.kind != "input":
            lines.append(f"    const double {names[op.target.index]} = {_expr(op, names, 'c')};")
    for array, element, value in function.outputs:
        lines.append(f"    {array}[{element}] = {_arg(value, names)};")
    lines.append("}")
    return "\n".join(lines)


def _c_signature(params: list[str]) -> str:
    return ", ".join(f"double {p}[]" if p == params[-1] else f"const double {p}[]" for p in params)


def c_prototype(function: Function, prefix: str, params: list[str]) -> str:
    doc = function.doc.splitlines()[0]
    return f"/* {doc} */\nvoid {prefix}_{function.name}({_c_signature(params)});"


def numba_function(function: Function, params: list[str], out_size: int) -> str:
    out = params[-1]
    if function.calls is not None:
        lines = [
            "@njit(cache=True)",
            f"def {function.name}({', '.join(params[:-1])}):",
            f'    """{function.doc.splitlines()[0]}"""',
            f"    {out} = {function.calls}({', '.join(params[:-1])}).ravel().copy()",
        ]
        lines += [f"    {out}[{element}] += {literal(value)}" for element, value in function.constants]
        return "\n".join([*lines, f"    return {out}"])
    names = _names(function)
    lines = [
        "@njit(cache=True)",
        f"def {function.name}({', '.join(params[:-1])}):",
        f'    """{function.doc.splitlines()[0]}"""',
        f"    {out} = np.empty({out_size})",
    ]
    for op in function.ops:
        if op.kind != "input":
            lines.append(f"    {names[op.target.index]} = {_expr(op, names, 'py')}")
    for array, element, value in function.outputs:
        lines.append(f"    {array}[{element}] = {_arg(value, names)}")
    lines.append(f"    return {out}")
    return "\n".join(lines)
