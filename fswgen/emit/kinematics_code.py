"""One shared kinematics step per control cycle: ``<p>_kinematics(q, K)`` and the ``_k`` variants.

A controller that evaluates M, H, T and JᵀF in the same cycle at the same q computes each joint's
cos and sin once: ``K = [q_1 … q_n, cos q_1, sin q_1, …, cos q_n, sin q_n]`` (3n values; (1, 0) in
place of a prismatic joint's cos and sin, which no function reads). Each ``<f>_k(K, …)`` is ``<f>``
with its reads of q and its cos/sin calls of a joint replaced by reads of K: the same operations
in the same order, so its result equals ``<f>(q, …)``'s bit for bit. The self-contained functions
stay. The observer is not among them: it evaluates M and H at its own estimate of q.
"""

from __future__ import annotations

from typing import Any

from fswgen.dynamics.graph import Builder, Function, Var
from fswgen.dynamics.model import SymbolicModel

SHARED = ("M", "H", "G", "T", "JtF", "Ms", "Hs", "Ts")
"""The functions emitted a second time on K (those that read q and call cos/sin of it)."""


def kinematics_size(n: int) -> int:
    return 3 * n


def kinematics_function(model: SymbolicModel) -> Function:
    """``kinematics(q) → K``: the joint positions, then each joint's cos and sin."""
    n = model.n
    b = Builder()
    q = [b.input("q", j) for j in range(n)]
    outputs: list[tuple[str, int, Any]] = [("K", j, q[j]) for j in range(n)]
    for j, frame in enumerate(model.robot.joint_frames):
        revolute = frame.sigma == 0
        outputs.append(("K", n + 2 * j, b.cos(q[j]) if revolute else 1.0))
        outputs.append(("K", n + 2 * j + 1, b.sin(q[j]) if revolute else 0.0))
    doc = (
        "shared kinematics of one control cycle: K = [q, cos q1, sin q1, ..., cos qn, sin qn]\n"
        "(1, 0 for a prismatic joint), the input of the _k functions"
    )
    return b.function("kinematics", outputs, doc)


def on_kinematics(function: Function, n: int) -> Function:
    """``function`` reading K: q_j → K[j], cos q_j → K[n + 2j], sin q_j → K[n + 2j + 1]."""
    joint = {op.target.index: op.args[1] for op in function.ops if op.kind == "input" and op.args[0] == "q"}
    b = Builder()
    mapping: dict[int, Any] = {}
    for op in function.ops:
        i = op.target.index
        if op.kind == "input":
            array, element = op.args
            mapping[i] = b.input("K" if array == "q" else array, element)
        elif op.kind in ("cos", "sin") and isinstance(op.args[0], Var) and op.args[0].index in joint:
            mapping[i] = b.input("K", n + 2 * joint[op.args[0].index] + (op.kind == "sin"))
        else:
            args = [mapping[a.index] if isinstance(a, Var) else a for a in op.args]
            mapping[i] = getattr(b, op.kind)(*args)
    outputs = [
        (array, element, mapping[v.index] if isinstance(v, Var) else v) for array, element, v in function.outputs
    ]
    first, _, rest = function.doc.partition("\n")
    doc = f"{first}, from K of the shared kinematics step" + (f"\n{rest}" if rest else "")
    return b.function(f"{function.name}_k", outputs, doc)


def shared_kinematics(
    model: SymbolicModel, functions: list[tuple[Function, list[str], int]]
) -> list[tuple[Function, list[str], int]]:
    """The kinematics step and the ``_k`` variants of the emitted :data:`SHARED` functions, as
    (function, parameter names, output size) like the emitter's list."""
    n = model.n
    out = [(kinematics_function(model), ["q", "K"], kinematics_size(n))]
    for f, params, size in functions:
        if f.name in SHARED and f.calls is None:
            out.append((on_kinematics(f, n), ["K" if p == "q" else p for p in params], size))
    return out
