"""The exact M(q) and H(q, q̇) evaluated by their recursion on many states at once.

The model's harmonic sums (:class:`fswgen.dynamics.numeric.NumericModel`, eq. 3.26, 3.28) cost
one multiply-add per term and state: the Panda's H has 104,000 terms, and the error analysis'
10⁵ states took 31 s. The recursion the emitter writes for the exact model (composite links for
M, Newton–Euler with q̈ = 0 for H = C(q, q̇) + G(q), eq. 2.51–2.54;
:func:`fswgen.dynamics.recursive_graph.recursive_function`) gives the same values to rounding
in O(n) operations per state (the Panda: 0.9 s), as straight-line numpy over chunks of states
(:func:`fswgen.dynamics.graph.python_callable`).
"""

from __future__ import annotations

import numpy as np

from fswgen.dynamics.graph import python_callable
from fswgen.dynamics.model import SymbolicModel
from fswgen.dynamics.numeric import joint_friction
from fswgen.dynamics.recursive_graph import recursive_function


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
        out = self._M({"q": q})
        return out.reshape(*out.shape[:-1], self.n, self.n)

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """H(q, q̇) = B(q)(q̇q̇) + C(q)(q̇²) + G(q) (eq. 3.26)."""
        return self._H({"q": q, "qd": qd})

    def friction(self, qd: np.ndarray) -> np.ndarray:
        """Ffr = Fc sign(q̇) + Fv q̇ (eq. 3.45)."""
        return joint_friction(self.robot, qd)
