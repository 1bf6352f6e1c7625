"""The exact M(q) and H(q, q̇) evaluated by their recursion on many states at once.

The model's harmonic sums (:class:`fswgen.dynamics.numeric.NumericModel`, eq. 3.26, 3.28) cost
one multiply-add per term and state: the Panda's H has 104,000 terms, and the error analysis'
10⁵ states took 31 s. The recursion the emitter writes for the exact model (composite links for
M, Newton–Euler with q̈ = 0 for H = C(q, q̇) + G(q), eq. 2.51–2.54;
:func:`fswgen.dynamics.recursive_graph.recursive_function`) gives the same values to rounding
in O(n) operations per state (the Panda: 0.9 s), as straight-line numpy over all states.
"""

from __future__ import annotations

import numpy as np

from fswgen.dynamics.graph import python_callable
from fswgen.dynamics.model import SymbolicModel
from fswgen.dynamics.numeric import joint_friction
from fswgen.dynamics.recursive_graph import recursive_function

CHUNK = 8192
"""States per call of a recursion: every intermediate is an array over the states and lives until
the call returns, so a whole 10⁵-state call held one 0.8 MB array per operation (the Panda's H:
1.1 GB at its peak)."""


def _in_chunks(function, arrays: dict[str, np.ndarray]) -> np.ndarray:
    """``function(arrays)`` over at most :data:`CHUNK` states at a time."""
    arrays = {key: np.asarray(value, dtype=float) for key, value in arrays.items()}
    points = next(iter(arrays.values()))
    if points.ndim == 1 or points.shape[0] <= CHUNK:
        return function(arrays)
    parts = [
        function({key: value[start : start + CHUNK] for key, value in arrays.items()})
        for start in range(0, points.shape[0], CHUNK)
    ]
    return np.concatenate(parts, axis=0)


class RecursiveNumeric:
    """M(q), H(q, q̇) and the friction Ffr(q̇) of a model's exact recursion, for (n,) or (P, n)
    states (the interface :class:`fswgen.simplify.accuracy.ModelPair` needs of the exact model)."""

    def __init__(self, model: SymbolicModel) -> None:
        self.model = model
        self.robot = model.robot
        self.n = model.n
        self._M = python_callable(recursive_function(model, "M"))
        self._H = python_callable(recursive_function(model, "H"))

    def inertia_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q): (n, n) or (P, n, n)."""
        out = _in_chunks(self._M, {"q": q})
        return out.reshape(*out.shape[:-1], self.n, self.n)

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """H(q, q̇) = B(q)(q̇q̇) + C(q)(q̇²) + G(q) (eq. 3.26)."""
        return _in_chunks(self._H, {"q": q, "qd": qd})

    def friction(self, qd: np.ndarray) -> np.ndarray:
        """Ffr = Fc sign(q̇) + Fv q̇ (eq. 3.45)."""
        return joint_friction(self.robot, qd)
