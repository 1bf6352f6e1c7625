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

from fswgen.dynamics.graph import Builder, Function, Var, replayed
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


class _OnKinematics:
    """A :class:`Builder` front for :func:`replayed` that reads q_j from K[j] and turns cos q_j,
    sin q_j into reads of K[n + 2j], K[n + 2j + 1]; every other operation is the builder's."""

    def __init__(self, n: int) -> None:
        self.b, self.n = Builder(), n
        self.joint: dict[int, int] = {}  # the K[j] read of q_j → j

    def input(self, array: str, element: int) -> Var:
        var = self.b.input("K" if array == "q" else array, element)
        if array == "q":
            self.joint[var.index] = element
        return var

    def _trig(self, kind: str, a) -> Any:
        if isinstance(a, Var) and a.index in self.joint:
            return self.b.input("K", self.n + 2 * self.joint[a.index] + (kind == "sin"))
        return getattr(self.b, kind)(a)

    def cos(self, a) -> Any:
        return self._trig("cos", a)

    def sin(self, a) -> Any:
        return self._trig("sin", a)

    def __getattr__(self, kind: str) -> Any:  # add, sub, mul, neg, sign
        return getattr(self.b, kind)


def on_kinematics(function: Function, n: int) -> Function:
    """``function`` reading K: q_j → K[j], cos q_j → K[n + 2j], sin q_j → K[n + 2j + 1]."""
    front = _OnKinematics(n)
    mapping = replayed(function, front)
    outputs = [
        (array, element, mapping[v.index] if isinstance(v, Var) else v) for array, element, v in function.outputs
    ]
    first, _, rest = function.doc.partition("\n")
    doc = f"{first}, from K of the shared kinematics step" + (f"\n{rest}" if rest else "")
    return front.b.function(f"{function.name}_k", outputs, doc)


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
