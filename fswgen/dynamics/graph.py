"""A straight-line code builder: named intermediates, constant folding, common subexpressions.

Algorithms (Newton–Euler, composite links, harmonic sums) run on :class:`Builder` values instead
of numbers: a value is a Python float (a folded constant) or a :class:`Var` (an intermediate).
Folding removes the work on the zeros and ones of the geometry and the parameters, as
openSYMORO does; identical operations are shared. :meth:`Builder.function` keeps what the outputs
need and counts the operations.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

Value = "float | Var"


@dataclass(frozen=True)
class Var:
    index: int


@dataclass(frozen=True)
class Op:
    target: Var
    kind: str  # "input", "add", "sub", "mul", "neg", "cos", "sin", "sign", "sqrt"
    args: tuple  # Vars, floats, or (for input) (array name, element)


@dataclass(frozen=True)
class Function:
    """Straight-line code: ops in order, outputs (array name, element) ← value."""

    name: str
    inputs: tuple[tuple[str, int], ...]
    ops: tuple[Op, ...]
    outputs: tuple[tuple[str, int, Var | float], ...]
    doc: str
    calls: str | None = None  # another emitted function whose outputs this one adds constants to
    constants: tuple[tuple[int, float], ...] = ()  # (output element, constant) added after the call
    select: tuple[int, ...] = ()  # with ``calls``: the columns of its (rows x width) output kept
    width: int = 0  # the called function's number of columns (with ``select``)

    def counts(self) -> dict[str, int]:
        out = {"adds": len(self.constants), "multiplies": 0, "negations": 0, "trig": 0, "other": 0}
        for op in self.ops:
            if op.kind in ("add", "sub"):
                out["adds"] += 1
            elif op.kind == "mul":
                out["multiplies"] += 1
            elif op.kind == "neg":
                out["negations"] += 1
            elif op.kind in ("cos", "sin"):
                out["trig"] += 1
            elif op.kind != "input":
                out["other"] += 1
        return out


class Builder:
    """Records operations on constants and intermediates with folding and CSE."""

    def __init__(self) -> None:
        self.ops: list[Op] = []
        self._cache: dict[tuple, Var] = {}
        self._inputs: dict[tuple[str, int], Var] = {}

    def _new(self, kind: str, args: tuple) -> Var:
        key = (kind, *args)
        found = self._cache.get(key)
        if found is not None:
            return found
        var = Var(len(self.ops))
        self.ops.append(Op(var, kind, args))
        self._cache[key] = var
        return var

    def input(self, array: str, element: int) -> Var:
        key = (array, element)
        if key not in self._inputs:
            self._inputs[key] = self._new("input", key)
        return self._inputs[key]

    @staticmethod
    def _order(a, b):
        ka = (0, a) if isinstance(a, float) else (1, a.index)
        kb = (0, b) if isinstance(b, float) else (1, b.index)
        return (a, b) if ka <= kb else (b, a)

    def add(self, a, b):
        if isinstance(a, float) and isinstance(b, float):
            return a + b
        if isinstance(a, float) and a == 0.0:
            return b
        if isinstance(b, float) and b == 0.0:
            return a
        if self._is_neg(b):
            return self.sub(a, self.ops[b.index].args[0])
        if self._is_neg(a):
            return self.sub(b, self.ops[a.index].args[0])
        return self._new("add", self._order(a, b))

    def sub(self, a, b):
        if isinstance(a, float) and isinstance(b, float):
            return a - b
        if isinstance(b, float) and b == 0.0:
            return a
        if isinstance(a, float) and a == 0.0:
            return self.neg(b)
        if a == b:
            return 0.0
        if self._is_neg(b):
            return self.add(a, self.ops[b.index].args[0])
        return self._new("sub", (a, b))

    def mul(self, a, b):
        if isinstance(a, float) and isinstance(b, float):
            return a * b
        for x, y in ((a, b), (b, a)):
            if isinstance(x, float):
                if x == 0.0:
                    return 0.0
                if x == 1.0:
                    return y
                if x == -1.0:
                    return self.neg(y)
        return self._new("mul", self._order(a, b))

    def neg(self, a):
        if isinstance(a, float):
            return -a
        if self._is_neg(a):
            return self.ops[a.index].args[0]
        return self._new("neg", (a,))

    def cos(self, a):
        return float(__import__("math").cos(a)) if isinstance(a, float) else self._new("cos", (a,))

    def sin(self, a):
        return float(__import__("math").sin(a)) if isinstance(a, float) else self._new("sin", (a,))

    def sign(self, a):
        if isinstance(a, float):
            return float((a > 0) - (a < 0))
        return self._new("sign", (a,))

    def _is_neg(self, a) -> bool:
        return isinstance(a, Var) and self.ops[a.index].kind == "neg"

    def sum(self, values):
        total = 0.0
        for v in values:
            total = self.add(total, v)
        return total

    def function(self, name: str, outputs: list[tuple[str, int, Any]], doc: str) -> Function:
        """Keep the ops the outputs need (in order) and renumber them."""
        needed: set[int] = set()
        stack = [v.index for _, _, v in outputs if isinstance(v, Var)]
        while stack:
            i = stack.pop()
            if i in needed:
                continue
            needed.add(i)
            op = self.ops[i]
            if op.kind != "input":
                stack += [a.index for a in op.args if isinstance(a, Var)]
        mapping: dict[int, Var] = {}
        ops: list[Op] = []
        for op in self.ops:
            if op.target.index not in needed:
                continue
            new = Var(len(ops))
            mapping[op.target.index] = new
            args = (
                op.args if op.kind == "input" else tuple(mapping[a.index] if isinstance(a, Var) else a for a in op.args)
            )
            ops.append(Op(new, op.kind, args))
        outs = tuple((arr, el, mapping[v.index] if isinstance(v, Var) else float(v)) for arr, el, v in outputs)
        inputs = tuple(op.args for op in ops if op.kind == "input")
        return Function(name, inputs, tuple(ops), outs, doc)


NUMPY_OPS = {
    "add": lambda a: a[0] + a[1],
    "sub": lambda a: a[0] - a[1],
    "mul": lambda a: a[0] * a[1],
    "neg": lambda a: -a[0],
    "cos": lambda a: np.cos(a[0]),
    "sin": lambda a: np.sin(a[0]),
    "sign": lambda a: np.sign(a[0]),
    "sqrt": lambda a: np.sqrt(a[0]),
}


def node_values(function: Function, arrays: dict[str, np.ndarray]) -> list[np.ndarray]:
    """The value of every op of ``function`` at P states at once: ``arrays`` maps an input array's
    name (``q``, ``qd``, …) to its (P, n) values; op i's values are element i, shape (P,)."""
    points = next(iter(arrays.values())).shape[0]
    values: list[np.ndarray] = []
    for op in function.ops:
        if op.kind == "input":
            array, element = op.args
            values.append(np.asarray(arrays[array][:, element], dtype=float))
            continue
        args = [values[a.index] if isinstance(a, Var) else a for a in op.args]
        value = NUMPY_OPS[op.kind](args)
        values.append(value if np.shape(value) == (points,) else np.broadcast_to(value, (points,)))
    return values


def output_values(function: Function, values: list[np.ndarray]) -> np.ndarray:
    """(P, outputs) from :func:`node_values`, in the order of ``function.outputs``."""
    points = values[0].shape[0] if values else 1
    return np.stack(
        [
            np.broadcast_to(values[v.index] if isinstance(v, Var) else float(v), (points,))
            for _, _, v in function.outputs
        ],
        axis=1,
    )


def evaluate(function: Function, arrays: dict[str, np.ndarray]) -> np.ndarray:
    """The outputs of ``function`` at P states (see :func:`node_values`): (P, outputs)."""
    return output_values(function, node_values(function, arrays))


def with_constants(function: Function, fixed: dict[int, float], name: str, doc: str) -> Function:
    """``function`` with the ops of ``fixed`` (index → constant) replaced by those constants, built
    again so that the constants fold into their users, identical operations are shared and what no
    output needs any more is dropped."""
    b = Builder()
    mapping = replayed(function, b, fixed)
    outputs = [
        (array, element, mapping[v.index] if isinstance(v, Var) else v) for array, element, v in function.outputs
    ]
    return leaner(b.function(name, outputs, doc))


def replayed(function: Function, builder, fixed: dict[int, float] | None = None) -> dict[int, Any]:
    """The value of each op of ``function`` (by index) built again on ``builder`` (a
    :class:`Builder` or a front with its methods), the ops of ``fixed`` as those constants."""
    fixed = fixed or {}
    mapping: dict[int, Any] = {}
    for op in function.ops:
        i = op.target.index
        if i in fixed:
            mapping[i] = float(fixed[i])
        elif op.kind == "input":
            mapping[i] = builder.input(*op.args)
        else:
            args = [mapping[a.index] if isinstance(a, Var) else a for a in op.args]
            mapping[i] = getattr(builder, op.kind)(*args)
    return mapping


_PYTHON_OPS = {
    "add": "{0} + {1}",
    "sub": "{0} - {1}",
    "mul": "{0} * {1}",
    "neg": "-{0}",
    "cos": "np.cos({0})",
    "sin": "np.sin({0})",
    "sign": "np.sign({0})",
    "sqrt": "np.sqrt({0})",
}


CALLABLE_CHUNK = 8192
"""States per run of a :func:`python_callable`: each intermediate is an array over the states and
lives until the run returns, so one run over 10⁵ states held 0.8 MB per operation (the Panda's
exact H: 1.1 GB at its peak)."""


def python_callable(function: Function):
    """``function`` as straight-line Python over numpy: ``f(arrays)`` with ``arrays`` as for
    :func:`node_values` ((P, n) or (n,) each) gives the outputs, (P, outputs) or (outputs,). One
    call costs its ops on numpy scalars or arrays, without :func:`node_values`' per-op dispatch;
    more than :data:`CALLABLE_CHUNK` states run in chunks of that many (the same values)."""
    compiled = _straight_line(function)

    def chunked(arrays: dict[str, np.ndarray]) -> np.ndarray:
        arrays = {key: np.asarray(value, dtype=float) for key, value in arrays.items()}
        points = next(iter(arrays.values()), None)
        if points is None or points.ndim == 1 or points.shape[0] <= CALLABLE_CHUNK:
            return compiled(arrays)
        return np.concatenate(
            [
                compiled({key: value[start : start + CALLABLE_CHUNK] for key, value in arrays.items()})
                for start in range(0, points.shape[0], CALLABLE_CHUNK)
            ],
            axis=0,
        )

    return chunked


def _straight_line(function: Function):
    """The generated straight-line function of :func:`python_callable`, unchunked."""

    def name(a) -> str:
        return f"v{a.index}" if isinstance(a, Var) else repr(float(a))

    lines = ["def compiled(arrays):"]
    for op in function.ops:
        if op.kind == "input":
            array, element = op.args
            lines.append(f"    v{op.target.index} = arrays[{array!r}][..., {element}]")
        else:
            lines.append(f"    v{op.target.index} = " + _PYTHON_OPS[op.kind].format(*(name(a) for a in op.args)))
    first = next((f"v{op.target.index}" for op in function.ops if op.kind == "input"), "0.0")
    outs = ", ".join(name(v) for _, _, v in function.outputs)
    lines.append(f"    return np.stack(np.broadcast_arrays({outs}, {first})[:-1], axis=-1)")
    namespace: dict[str, Any] = {"np": np}
    exec("\n".join(lines), namespace)
    return namespace["compiled"]


@dataclass(frozen=True)
class _Scaled:
    """k · v: an intermediate v with a constant factor k ≠ 0 not yet multiplied in."""

    k: float
    v: Var


class _ScalingBuilder:
    """A :class:`Builder` front that carries constant factors and signs on the values, so that
    ``c1 * (c2 * x)``, ``-(c * x)`` and ``c * x`` beside ``-c * x`` cost one multiply between them;
    a factor is multiplied in only where a value meets another with a different one, a
    trigonometric call, or an output."""

    def __init__(self) -> None:
        self.b = Builder()

    def _exists(self, kind: str, *args) -> bool:
        return (kind, *args) in self.b._cache

    def _plain(self, a):
        if isinstance(a, float):
            return a
        if a.k == 1.0:
            return a.v
        if a.k == -1.0:
            return self.b.neg(a.v)
        return self.b.mul(a.k, a.v)

    def _new_cost(self, a) -> int:
        """Ops :meth:`_plain` would add (0 when it is a factor 1 or already built)."""
        if isinstance(a, float) or a.k == 1.0:
            return 0
        if a.k == -1.0:
            return 0 if self._exists("neg", a.v) else 1
        return 0 if self._exists("mul", *Builder._order(a.k, a.v)) else 1

    @staticmethod
    def _scaled(k: float, v) -> Any:
        if isinstance(v, float):
            return k * v
        return _Scaled(k, v)

    def input(self, array: str, element: int):
        return _Scaled(1.0, self.b.input(array, element))

    def mul(self, a, b):
        if isinstance(a, float) and isinstance(b, float):
            return a * b
        if isinstance(a, float) or isinstance(b, float):
            c, s = (a, b) if isinstance(a, float) else (b, a)
            return 0.0 if c == 0.0 else _Scaled(c * s.k, s.v)
        return self._scaled(a.k * b.k, self.b.mul(a.v, b.v))

    def neg(self, a):
        return -a if isinstance(a, float) else _Scaled(-a.k, a.v)

    def add(self, a, b):
        if isinstance(a, float) and isinstance(b, float):
            return a + b
        if isinstance(a, float) or isinstance(b, float):
            c, s = (a, b) if isinstance(a, float) else (b, a)
            return s if c == 0.0 else self._scaled(s.k, self.b.add(c / s.k, s.v))
        if a.v == b.v:
            k = a.k + b.k
            return 0.0 if k == 0.0 else _Scaled(k, a.v)
        if (abs(b.k), -b.v.index) > (abs(a.k), -a.v.index):
            a, b = b, a
        r = b.k / a.k
        if r in (1.0, -1.0):
            return self._scaled(a.k, self.b.add(a.v, b.v) if r == 1.0 else self.b.sub(a.v, b.v))
        # k_a (v_a + r v_b) or k_a v_a + k_b v_b: whichever adds fewer new ops (the first on a tie)
        factored = 0 if self._exists("mul", *Builder._order(r, b.v)) else 1
        if self._new_cost(a) + self._new_cost(b) < factored:
            return self._scaled(1.0, self.b.add(self._plain(a), self._plain(b)))
        return self._scaled(a.k, self.b.add(a.v, self.b.mul(r, b.v)))

    def sub(self, a, b):
        return self.add(a, self.neg(b))

    def _call(self, kind: str, a):
        if isinstance(a, float):
            return float(NUMPY_OPS[kind]([a]))
        return _Scaled(1.0, self.b._new(kind, (self._plain(a),)))

    def cos(self, a):
        return self._call("cos", a)

    def sin(self, a):
        return self._call("sin", a)

    def sqrt(self, a):
        return self._call("sqrt", a)

    def sign(self, a):
        if isinstance(a, float):
            return float((a > 0) - (a < 0))
        return _Scaled(1.0 if a.k > 0 else -1.0, self.b._new("sign", (a.v,)))


TRIG_WEIGHT = 20
"""A trigonometric call counts as 20 adds or multiplies in the cost model."""


def cost(function: Function) -> int:
    """The deterministic cost model of the emitter: adds + multiplies + negations + 20 × trig calls."""
    c = function.counts()
    return c["adds"] + c["multiplies"] + c["negations"] + TRIG_WEIGHT * c["trig"] + c["other"]


def leaner(function: Function) -> Function:
    """``function`` or its :func:`rescaled` form, whichever costs less (``function`` on a tie)."""
    other = rescaled(function)
    return other if cost(other) < cost(function) else function


def rescaled(function: Function) -> Function:
    """``function`` rebuilt with its constant factors and signs carried forward
    (:class:`_ScalingBuilder`): the same values up to rounding, fewer multiplies and no negations
    left but those an output or a call needs."""
    if function.calls is not None:
        return function
    sb = _ScalingBuilder()
    mapping = replayed(function, sb)
    outputs = [
        (array, element, sb._plain(mapping[v.index]) if isinstance(v, Var) else v)
        for array, element, v in function.outputs
    ]
    out = sb.b.function(function.name, outputs, function.doc)
    return dataclasses.replace(function, inputs=out.inputs, ops=out.ops, outputs=out.outputs)
