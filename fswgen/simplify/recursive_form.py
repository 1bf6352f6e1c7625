"""Step 4 (beyond the thesis): the simplification applied to the recursive computation graph.

The harmonic sums of steps 1–3 (eq. 3.31–3.34) lose the structure Newton–Euler shares between
terms, so the simplified Ms + Hs cost more than the exact recursive M + H they simplify. The
thesis' purpose for the simplification is computation time (§3.4), so this step applies its
criteria to the exact recursion itself, the graph the emitter builds (composite links for M,
Newton–Euler for H and T; :func:`fswgen.dynamics.recursive_graph.recursive_function`):

- every node of the graph is evaluated at ``PRUNE_POINTS`` states drawn in the box (seed
  ``PRUNE_SEED``, not the error analysis' states);
- in order of their standard deviation over the states times their number of users, smallest
  first, each node is tried as the constant 0, then as its mean over the states; the
  replacement is kept when, with every replacement kept so far, (a) each output's largest
  change stays within kt of its interval norm (the component's after step 1, as eq. 3.31
  measures terms; T_i: its largest value on the states), (b) the global RMS error of M, H
  or T (eq. 3.43–3.44) stays within 98 % of that of the harmonic simplification at the same
  settings on the same states, and (c) each output's RMS error (eq. 3.41–3.42) stays within
  98 % of the larger of the harmonic simplification's for that output and its global one: (b)
  alone let a small output (a 7-axis wrist's H5–H7, whose interval norms are far
  above the values they take) take 46–66 % where the harmonic form has 0–19 %;
- the constants are then folded into their users, constant factors and signs carried forward
  and what no output needs is dropped (:func:`fswgen.dynamics.graph.with_constants`,
  :func:`fswgen.dynamics.graph.rescaled`); the parameters of step 3 are in the graph's
  constants, so the kp step acts through (b).

Each of Ms, Hs, Ts is then emitted in the cheaper of the two forms by the emitter's cost model;
the error analysis and every report evaluate the form that is emitted
(:func:`simplified_numeric`). With kw > 0, Ts keeps the harmonic form, whose kw products the
recursion does not have.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fswgen.dynamics.graph import (
    NUMPY_OPS,
    Function,
    Var,
    cost,
    evaluate,
    node_values,
    output_values,
    python_callable,
    with_constants,
)
from fswgen.dynamics.harmonic_graph import harmonic_costs, sum_exceeds
from fswgen.dynamics.model import SymbolicModel
from fswgen.dynamics.numeric import NumericModel
from fswgen.dynamics.recursive_graph import recursive_function
from fswgen.simplify.error_measures import global_rms, rms
from fswgen.simplify.steps import Simplification

PRUNE_POINTS = 2000
PRUNE_SEED = 7
KEYS = ("M", "H", "T")
BUDGET_MARGIN = 0.98
"""Criteria (b), (c) hold the recursive form to 98 % of the harmonic form's RMS errors on the
pruning states, so that on the error analysis' other states it stays no worse."""


@dataclass(frozen=True)
class PrunedGraph:
    """The recursive form of M, H or T: nodes of the exact graph (by index) fixed to constants."""

    key: str
    ops: int  # the exact graph's number of ops, a check that it is the same graph
    fixed: tuple[tuple[int, float], ...]

    def to_json(self) -> dict:
        return {"ops": self.ops, "fixed": [[i, c] for i, c in self.fixed]}


def _interval_norms(result: Simplification, key: str, n: int) -> np.ndarray | None:
    """Each output's interval norm after step 1, or None when the steps are not at hand."""
    if key == "M":
        names = [f"M{max(i, j) + 1}{min(i, j) + 1}" for i in range(n) for j in range(n)]
    else:
        names = [f"H{i + 1}" for i in range(n)]
    if any(name not in result.steps for name in names):
        return None
    return np.array([max(abs(v) for v in result.steps[name].intervals["compressed"]) for name in names])


def _harmonic_outputs(result: Simplification, states: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The harmonic simplification's M, H and T at the states, as the graphs' (P, outputs)."""
    harmonic = NumericModel(result.simplified)
    q, qd, qdd = states["q"], states["qd"], states["qdd"]
    M, H = harmonic.inertia_matrix(q), harmonic.bias(q, qd)
    n = result.original.n
    mask = np.ones((n, n))
    for k, cols in result.kw_removed.items():
        mask[k, list(cols)] = 0.0
    T = np.einsum("pij,pj->pi", M * mask, qdd) + H + harmonic.friction(qd)
    return {"M": M.reshape(q.shape[0], -1), "H": H, "T": T}


def prune_graph(
    function: Function, states: dict[str, np.ndarray], norms: np.ndarray, kt: float, harmonic: np.ndarray
) -> dict[int, float]:
    """The nodes of ``function`` fixed to constants under the criteria (a)–(c) of the module;
    ``harmonic`` the harmonic simplification's outputs at the states, the reference of (b), (c)."""
    values = node_values(function, states)
    exact = output_values(function, values)
    points = exact.shape[0]
    harmonic_error = global_rms(exact, harmonic)
    budget = BUDGET_MARGIN * harmonic_error
    allowed = BUDGET_MARGIN * np.maximum(rms(harmonic - exact), harmonic_error * rms(exact))
    users: list[list[int]] = [[] for _ in function.ops]
    for op in function.ops:
        if op.kind != "input":
            for a in op.args:
                if isinstance(a, Var):
                    users[a.index].append(op.target.index)
    columns: dict[int, list[int]] = {}
    for col, (_, _, v) in enumerate(function.outputs):
        if isinstance(v, Var):
            columns.setdefault(v.index, []).append(col)
    cones: list[list[int]] = []
    for i in range(len(function.ops)):
        seen, stack = {i}, [i]
        while stack:
            for u in users[stack.pop()]:
                if u not in seen:
                    seen.add(u)
                    stack.append(u)
        cones.append(sorted(seen - {i}))
    limit = kt * norms
    current = list(values)
    outputs = exact.copy()
    fixed: dict[int, float] = {}
    order = sorted(
        (float(np.std(values[op.target.index])) * len(users[op.target.index]), op.target.index)
        for op in function.ops
        if op.kind != "input"
    )
    for _, i in order:
        for constant in (0.0, float(np.mean(current[i]))):
            trial = {i: np.full(points, constant)}
            for j in cones[i]:
                if j in fixed:
                    continue
                op = function.ops[j]
                args = [trial.get(a.index, current[a.index]) if isinstance(a, Var) else a for a in op.args]
                trial[j] = NUMPY_OPS[op.kind](args)  # an array: the builder folds ops on constants alone
            hit = [(cols, trial[j]) for j, cols in columns.items() if j in trial]
            # (a), (c) on the outputs the trial changes (the others met them already), then (b) on all
            if not all(np.all(np.max(np.abs(x[:, None] - exact[:, cols]), axis=0) <= limit[cols]) for cols, x in hit):
                continue
            if not all(np.all(rms(x[:, None] - exact[:, cols]) <= allowed[cols]) for cols, x in hit):
                continue
            changed = outputs.copy()
            for cols, x in hit:
                changed[:, cols] = x[:, None]
            if global_rms(exact, changed) <= budget:
                fixed[i] = constant
                for j, value in trial.items():
                    current[j] = value
                outputs = changed
                break
    return fixed


def pruning_states(result: Simplification) -> dict[str, np.ndarray]:
    """The ``PRUNE_POINTS`` states of the box that step 4 decides on (seed ``PRUNE_SEED``)."""
    q, qd, qdd = result.box.sample(PRUNE_POINTS, PRUNE_SEED)
    return {"q": q, "qd": qd, "qdd": qdd}


def recursive_forms(result: Simplification) -> dict[str, PrunedGraph]:
    """Step 4 on M, H and T (T only with kw = 0): the pruned graphs that cost less than the
    cheaper harmonic shape of the simplified model by the emitter's cost model. That shape is
    built only when a lower bound of its cost (:func:`fswgen.dynamics.harmonic_graph.sum_exceeds`)
    does not already exceed the pruned graph's: the Panda's 10⁴-term sums are never built."""
    model = result.original
    states = pruning_states(result)
    harmonic = _harmonic_outputs(result, states)
    out: dict[str, PrunedGraph] = {}
    for key in KEYS:
        if key == "T" and result.settings.kw > 0:
            continue
        exact_function = recursive_function(model, key)
        exact = evaluate(exact_function, states)
        norms = _interval_norms(result, key, model.n) if key != "T" else None
        if norms is None:
            norms = np.max(np.abs(exact), axis=0)
        fixed = prune_graph(exact_function, states, norms, result.settings.kt, harmonic[key])
        graph = PrunedGraph(key, len(exact_function.ops), tuple(sorted(fixed.items())))
        pruned = cost(pruned_function(model, graph, exact_function))
        over = sum_exceeds(result.simplified, key, pruned) is not None  # the bound decides, nothing built
        if over or pruned < harmonic_costs(result.simplified, result.kw_removed, key):
            out[key] = graph
    return out


def pruned_function(model: SymbolicModel, graph: PrunedGraph, exact: Function | None = None) -> Function:
    """The emitted Ms, Hs or Ts of a recursive form; ``exact`` the exact graph when already built."""
    exact = exact if exact is not None else recursive_function(model, graph.key)
    if len(exact.ops) != graph.ops:
        raise ValueError(
            f"the recursive form of {graph.key} was made on another graph ({graph.ops} ops, not {len(exact.ops)})"
        )
    what = exact.doc.removeprefix("exact ")
    doc = f"simplified {what} (the exact recursion with {len(graph.fixed)} nodes fixed by step 4)"
    return with_constants(exact, dict(graph.fixed), f"{graph.key}s", doc)


class SimplifiedNumeric(NumericModel):
    """The simplified model as it is emitted: M and H of the recursive forms where the simplification
    chose them, the harmonic sums otherwise (all of them without step 4); ``torque_form`` Ts
    likewise."""

    def __init__(self, result: Simplification) -> None:
        super().__init__(result.simplified)
        self._graphs = {
            key: python_callable(pruned_function(result.original, g)) for key, g in result.recursive.items()
        }

    def _at(self, key: str, **arrays) -> np.ndarray:
        out = self._graphs[key]({k: np.asarray(v, dtype=float) for k, v in arrays.items()})
        return out.reshape(*out.shape[:-1], self.n, self.n) if key == "M" else out

    def inertia_matrix(self, q: np.ndarray) -> np.ndarray:
        return self._at("M", q=q) if "M" in self._graphs else super().inertia_matrix(q)

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        return self._at("H", q=q, qd=qd) if "H" in self._graphs else super().bias(q, qd)

    def torque_form(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray | None:
        """Ts of the recursive form (with the friction), or None when Ts is the harmonic one."""
        return self._at("T", q=q, qd=qd, qdd=qdd) if "T" in self._graphs else None


def simplified_numeric(result: Simplification) -> SimplifiedNumeric:
    """The simplified model to evaluate: the form each of Ms, Hs, Ts is emitted in."""
    return SimplifiedNumeric(result)
