"""The straight-line code builder's rescaling pass (constant factors and signs carried forward).

Checked against closed forms on small graphs written by hand, and on the KR500's and the PUMA's
emitted graphs against the same graph evaluated before the pass (an exact identity: the pass only
reassociates constant factors, so the values agree to rounding).
"""

from __future__ import annotations

import numpy as np
import pytest

from fswgen.dynamics.graph import Builder, cost, evaluate, leaner, rescaled
from fswgen.dynamics.recursive_graph import recursive_function


def _function(build):
    b = Builder()
    x, y = b.input("q", 0), b.input("q", 1)
    return b.function("f", [("out", 0, build(b, x, y))], "test")


def test_constant_factor_chains_cost_one_multiply():
    # 2 * (0.5 * (3 * x)) * y: one product x * y and one factor 3 at the output
    f = rescaled(_function(lambda b, x, y: b.mul(b.mul(2.0, b.mul(0.5, b.mul(3.0, x))), y)))
    counts = f.counts()
    assert (counts["multiplies"], counts["negations"], counts["adds"]) == (2, 0, 0)
    q = np.array([[1.5, -2.0], [0.25, 4.0]])
    np.testing.assert_allclose(evaluate(f, {"q": q})[:, 0], 3.0 * q[:, 0] * q[:, 1], rtol=1e-15)


def test_opposite_scalings_of_one_value_cancel_and_negations_fold():
    # c x - (-(-c x)) is 0; -(c x) + c y is c (y - x): one sub and one multiply
    zero = _function(lambda b, x, y: b.add(b.add(b.mul(2.5, x), y), b.sub(b.neg(b.mul(2.5, x)), y)))
    assert rescaled(zero).outputs[0][2] == 0.0
    f = rescaled(_function(lambda b, x, y: b.add(b.neg(b.mul(2.5, x)), b.mul(2.5, y))))
    counts = f.counts()
    assert (counts["adds"], counts["multiplies"], counts["negations"]) == (1, 1, 0)
    q = np.array([[1.0, 3.0], [-2.0, 0.5]])
    np.testing.assert_allclose(evaluate(f, {"q": q})[:, 0], 2.5 * (q[:, 1] - q[:, 0]), rtol=1e-15)


def test_a_factor_enters_a_trigonometric_call_and_a_sign_keeps_its_own():
    f = rescaled(_function(lambda b, x, y: b.add(b.cos(b.mul(-2.0, x)), b.sign(b.mul(-3.0, y)))))
    q = np.array([[0.3, 2.0], [1.1, -0.5]])
    np.testing.assert_allclose(evaluate(f, {"q": q})[:, 0], np.cos(-2.0 * q[:, 0]) + np.sign(-3.0 * q[:, 1]))


@pytest.mark.parametrize("name", ["kr500_2mt", "puma560"])
@pytest.mark.parametrize("key", ["M", "H", "T"])
def test_rescaled_graphs_give_the_same_values(models, name, key):
    built = recursive_function(models[name], key, lean=False)
    again = rescaled(built)
    rng = np.random.default_rng(3)
    n = models[name].n
    states = {a: rng.uniform(-np.pi, np.pi, (200, n)) for a in ("q", "qd", "qdd")}
    reference = evaluate(built, states)
    np.testing.assert_allclose(evaluate(again, states), reference, rtol=0, atol=1e-13 * np.max(np.abs(reference)))
    assert again.counts()["negations"] == 0
    # the emitted graph is the cheaper of the two, the one as built on a tie
    emitted = recursive_function(models[name], key)
    assert cost(emitted) == min(cost(built), cost(again))
    assert cost(leaner(built)) == cost(emitted)


def test_rescaling_lowers_the_kr500_inertia_matrix_cost(models):
    built = recursive_function(models["kr500_2mt"], "M", lean=False)
    counts, again = built.counts(), rescaled(built).counts()
    assert again["multiplies"] + again["negations"] < counts["multiplies"] + counts["negations"]
    assert again["adds"] <= counts["adds"]


@pytest.mark.parametrize("key", ["M", "H", "T"])
def test_harmonic_sum_bound_is_a_lower_bound_of_the_built_cost(models, key):
    """The emitter skips building the full IR's harmonic sums when :func:`sum_exceeds` proves
    they cost more than the recursion. Against the KR500's built sums: whenever the bound names a
    component, the built function costs more than the limit; and it does name one just below
    the largest component's own count of additions, so the bound is not vacuous."""
    from fswgen.dynamics.harmonic_graph import harmonic_functions, sum_exceeds, summed_components
    from fswgen.dynamics.numeric import coefficient_value, generator_values

    model = models["kr500_2mt"]
    built = cost(harmonic_functions(model, "", None, "exact", keys=(key,))[key])
    values = generator_values(model)
    leaves = max(
        sum(
            1
            for t in model.components[name].terms
            if (any(t.k) or any(t.qp) or any(t.qd))
            and (coefficient_value(t.cos, values) != 0.0 or coefficient_value(t.sin, values) != 0.0)
        )
        for name in summed_components(model, key)
    )
    assert leaves - 1 <= built
    for limit in (0, leaves // 2, leaves - 2, leaves - 1, built - 1, built, 10 * built):
        named = sum_exceeds(model, key, limit)
        assert (named is not None) == (leaves - 1 > limit), limit
        if named is not None:
            assert built > limit


def test_python_callable_runs_many_states_in_chunks_with_the_same_values(models):
    """More states than one chunk: the same values as the graph evaluated op by op over all of them
    at once (:func:`evaluate`), and a single state as a vector."""
    from fswgen.dynamics.graph import CALLABLE_CHUNK, python_callable

    function = recursive_function(models["kr500_2mt"], "H")
    rng = np.random.default_rng(4)
    points = 2 * CALLABLE_CHUNK + 17
    arrays = {"q": rng.uniform(-2, 2, (points, 6)), "qd": rng.uniform(-1, 1, (points, 6))}
    compiled = python_callable(function)
    out = compiled(arrays)
    assert out.shape == (points, 6)
    np.testing.assert_array_equal(out, evaluate(function, arrays))
    np.testing.assert_array_equal(compiled({k: v[5] for k, v in arrays.items()}), out[5])
