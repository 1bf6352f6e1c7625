"""Symbolic dynamics against Pinocchio, exact identities, the thesis' eq. 3.34 and rank tests."""

from __future__ import annotations

import contextlib
import json
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import sympy as sp
from pinocchio_reference import pinocchio_model
from support import ROBOTS, random_rates, random_states

from fswgen.dynamics.base_parameters import regrouping_rules, zero_parameters
from fswgen.dynamics.flexible import joint_torque, link_acceleration, motor_acceleration, motor_torque
from fswgen.dynamics.harmonic import harmonic_form, harmonic_forms
from fswgen.dynamics.model_json import coefficient_symbols, format_polynomial, model_from_json, model_to_json
from fswgen.dynamics.newton_euler import newton_euler, split_inertia_and_bias
from fswgen.dynamics.numeric import (
    NumericModel,
    christoffel_matrix,
    coefficient_value,
    coefficient_values,
    external_wrench_torque,
    generator_values,
    term_arrays,
)
from fswgen.dynamics.symbols import inertial_parameter_names
from fswgen.robot import load_robot

STATES = 1000


@pytest.fixture(scope="module")
def numeric(models):
    return {name: NumericModel(m) for name, m in models.items()}


def _pinocchio_states(robot, count=STATES, seed=0):
    rng = np.random.default_rng(seed + 100)
    Q, QD = random_states(robot, count, seed), random_rates(robot, count, seed + 1)
    lo = np.array([a for a, _ in robot.limits.qdd])
    hi = np.array([b for _, b in robot.limits.qdd])
    return Q, QD, rng.uniform(lo, hi, size=(count, robot.n))


@pytest.mark.parametrize("name", ROBOTS)
def test_M_H_G_T_match_pinocchio(robots, numeric, name):
    robot, nm = robots[name], numeric[name]
    model, _ = pinocchio_model(robot)
    data = model.createData()
    Q, QD, QDD = _pinocchio_states(robot)
    M, H, G = nm.inertia_matrix(Q), nm.bias(Q, QD), nm.gravity(Q)
    T = nm.torque(Q, QD, QDD)
    for k in range(STATES):
        Mp = pin.crba(model, data, Q[k])
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        Hp = pin.rnea(model, data, Q[k], QD[k], np.zeros(robot.n))
        Gp = pin.computeGeneralizedGravity(model, data, Q[k])
        Tp = pin.rnea(model, data, Q[k], QD[k], QDD[k])
        Tp = (
            Tp
            + np.array([f.Fc for f in robot.friction]) * np.sign(QD[k])
            + np.array([f.Fv for f in robot.friction]) * QD[k]
        )
        np.testing.assert_allclose(M[k], Mp, rtol=0, atol=1e-9 * np.abs(Mp).max())
        np.testing.assert_allclose(H[k], Hp, rtol=0, atol=1e-9 * np.abs(Hp).max())
        np.testing.assert_allclose(G[k], Gp, rtol=0, atol=1e-9 * max(np.abs(Gp).max(), 1.0))
        extra = np.zeros(robot.n)
        for j, expr in robot.joint_torques.items():  # evaluated by sympy, not by our lambdify
            subs = {sp.Symbol(n, real=True): v for n, v in robot.geometry.items()}
            subs.update({sp.Symbol(f"q{i + 1}", real=True): Q[k, i] for i in range(robot.n)})
            extra[j - 1] = float(expr.subs(subs)) if k < 20 else nm.extra_torques(Q[k])[j - 1]
        np.testing.assert_allclose(T[k], Tp + extra, rtol=0, atol=1e-9 * np.abs(Tp + extra).max())


@pytest.mark.parametrize("name", ROBOTS)
def test_exact_recursion_evaluated_on_many_states_matches_pinocchio(robots, models, name):
    """The error analysis' exact model (the recursion, vectorised over states) against Pinocchio,
    and against the harmonic sums it replaces there, at 1,000 random states at once."""
    from fswgen.dynamics.recursive_numeric import RecursiveNumeric

    robot = robots[name]
    exact = RecursiveNumeric(models[name])
    model, _ = pinocchio_model(robot)
    data = model.createData()
    Q, QD, _ = _pinocchio_states(robot, seed=3)
    M, H = exact.inertia_matrix(Q), exact.bias(Q, QD)
    assert M.shape == (STATES, robot.n, robot.n) and H.shape == (STATES, robot.n)
    for k in range(STATES):
        Mp = pin.crba(model, data, Q[k])
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        Hp = pin.rnea(model, data, Q[k], QD[k], np.zeros(robot.n))
        np.testing.assert_allclose(M[k], Mp, rtol=0, atol=1e-9 * np.abs(Mp).max())
        np.testing.assert_allclose(H[k], Hp, rtol=0, atol=1e-9 * np.abs(Hp).max())
    np.testing.assert_allclose(exact.inertia_matrix(Q[0]), M[0], rtol=0, atol=0)  # one state: (n, n)
    harmonic = NumericModel(models[name])
    np.testing.assert_allclose(M, harmonic.inertia_matrix(Q), rtol=0, atol=1e-12 * np.abs(M).max())
    np.testing.assert_allclose(H, harmonic.bias(Q, QD), rtol=0, atol=1e-12 * np.abs(H).max())
    np.testing.assert_array_equal(exact.friction(QD), harmonic.friction(QD))


def test_published_gravity_torques(numeric, bare_kr500_model):
    """The source's gravity torques of the KR500 arm alone (its spindle: tests/test_payload.py)."""
    kr = NumericModel(bare_kr500_model)
    np.testing.assert_allclose(kr.gravity(np.zeros(6)), [0, -9030.3699, -1110.7078, -8.6132, -48.5203, 0], atol=5e-4)
    home = np.radians([0, -90, 90, 0, 0, 0])
    np.testing.assert_allclose(kr.gravity(home), [0, -1110.7078, -1110.7078, -8.6132, -48.5203, 0], atol=5e-4)
    puma = numeric["puma560"]
    qn = np.array([0, np.pi / 4, -np.pi, 1, np.pi / 4, 0])
    np.testing.assert_allclose(puma.gravity(qn), [0, 31.6334, 6.0286, -0.0119, 0.0218, 0], atol=5e-4)


@pytest.mark.parametrize("name", ROBOTS)
def test_standard_and_base_parameters_give_the_same_model(robots, numeric, name):
    robot = robots[name]
    dyn = newton_euler(robot)  # all standard parameters, nothing eliminated
    M_std, H_std = split_inertia_and_bias(dyn)
    table = dyn.table
    base_values = np.array([table.values.get(str(s), 0.0) for s in table.ring.symbols])
    for q, qd in zip(random_states(robot, 4, 7), random_rates(robot, 4, 8), strict=True):
        vals = base_values.copy()
        for j in range(1, robot.n + 1):
            if j in table.revolute:
                vals[table.index(f"c{j}")], vals[table.index(f"s{j}")] = np.cos(q[j - 1]), np.sin(q[j - 1])
            else:
                vals[table.index(f"q{j}")] = q[j - 1]
            vals[table.index(f"qd{j}")] = qd[j - 1]
        M = np.array([[coefficient_value(M_std[i][k], vals) for k in range(robot.n)] for i in range(robot.n)])
        H = np.array([coefficient_value(h, vals) for h in H_std])
        np.testing.assert_allclose(numeric[name].inertia_matrix(q), M, atol=1e-10 * np.abs(M).max())
        np.testing.assert_allclose(numeric[name].bias(q, qd), H, atol=1e-10 * np.abs(H).max())


@pytest.mark.parametrize("name", ROBOTS)
def test_inertia_matrix_symmetric_positive_definite(robots, models, numeric, name):
    robot = robots[name]
    rules = regrouping_rules(robot)
    dyn = newton_euler(robot, frozenset(rules[1]))
    M, _ = split_inertia_and_bias(dyn)
    for i in range(robot.n):
        for k in range(i):  # the derivation's upper triangle has the same harmonic form
            assert harmonic_form(M[i][k], dyn.table) == harmonic_form(M[k][i], dyn.table)
    for Mq in numeric[name].inertia_matrix(random_states(robot, 200, 3)):
        assert np.linalg.eigvalsh(Mq)[0] > 0


@pytest.mark.parametrize("name", ROBOTS)
def test_mdot_minus_2c_is_skew_symmetric(robots, numeric, name):
    robot, nm = robots[name], numeric[name]
    h = 1e-6
    for q, qd in zip(random_states(robot, 10, 9), random_rates(robot, 10, 10), strict=True):
        Mdot = (nm.inertia_matrix(q + h * qd) - nm.inertia_matrix(q - h * qd)) / (2 * h)
        C = christoffel_matrix(nm, q, qd)
        S = Mdot - 2 * C
        np.testing.assert_allclose(S, -S.T, atol=1e-6 * max(np.abs(Mdot).max(), 1e-3))
        np.testing.assert_allclose(C @ qd + nm.gravity(q), nm.bias(q, qd), atol=1e-9 * np.abs(nm.bias(q, qd)).max())


@pytest.mark.parametrize("name", ROBOTS)
def test_h_is_b_qdqd_plus_c_qd2_plus_g(robots, numeric, name):
    """eq. 3.26: H = B(q)(q̇q̇) + C(q)(q̇²) + G(q), B and C evaluated without q̇."""
    robot, nm = robots[name], numeric[name]
    n = robot.n
    Q, QD = random_states(robot, 50, 17), random_rates(robot, 50, 18)
    B, C = nm.coriolis_centrifugal(Q)
    pairs = np.stack([QD[:, a] * QD[:, b] for a in range(n) for b in range(a + 1, n)], axis=1)
    H = np.einsum("pik,pk->pi", B, pairs) + np.einsum("pij,pj->pi", C, QD**2) + nm.gravity(Q)
    np.testing.assert_allclose(H, nm.bias(Q, QD), atol=1e-9 * np.abs(H).max())
    assert B.shape == (50, n, n * (n - 1) // 2) and C.shape == (50, n, n)


def _harmonic_to_trig_polynomial(terms, table):
    """Σ a cos(k·q) + b sin(k·q) back to a polynomial in c_j, s_j: e^{ik·q} = Π (c_j + i s_j)^k_j."""
    ring = table.ring
    out = ring(0)
    for (k, qp, qd), (a, b) in terms.items():
        re, im = ring(1), ring(0)
        for j, kj in enumerate(k):
            if not kj:
                continue
            c, s = table.gen(f"c{j + 1}"), table.gen(f"s{j + 1}")
            s = s if kj > 0 else -s
            for _ in range(abs(kj)):
                re, im = re * c - im * s, re * s + im * c
        state = ring(1)
        for j, e in enumerate(qd):
            state *= table.gen(f"qd{j + 1}") ** e
        for j, e in enumerate(qp):
            if e:
                state *= table.gen(f"q{j + 1}") ** e
        out += (a * re + b * im) * state
    return out


def _reduce_pythagoras(poly, table):
    """Normal form modulo s_j² = 1 − c_j²."""
    ring = table.ring
    for j in table.revolute:
        c, s = table.gen(f"c{j}"), table.gen(f"s{j}")
        si = table.index(f"s{j}")
        result = ring(0)
        for monom, coeff in poly.items():
            e = monom[si]
            reduced = list(monom)
            reduced[si] = e % 2
            result += ring({tuple(reduced): coeff}) * (1 - c**2) ** (e // 2)
        poly = result
        del s
    return poly


@pytest.mark.parametrize(
    ("name", "components"),
    [
        ("kr500_2mt", ["M44", "M21", "M65", "H5", "H6"]),
        ("puma560", ["M33", "H4"]),
        ("scara_rrpr", ["M11", "H1", "H2", "M33"]),
    ],
)
def test_harmonic_form_equals_expanded_form_exactly(robots, name, components):
    robot = robots[name]
    rules = regrouping_rules(robot)
    dyn = newton_euler(robot, frozenset(rules[1]))
    M, H = split_inertia_and_bias(dyn)
    for comp in components:
        poly = M[int(comp[1]) - 1][int(comp[2]) - 1] if comp[0] == "M" else H[int(comp[1]) - 1]
        back = _harmonic_to_trig_polynomial(harmonic_form(poly, dyn.table), dyn.table)
        assert _reduce_pythagoras(poly - back, dyn.table) == 0, comp


def test_harmonic_form_of_high_sine_powers_in_closed_form(models):
    """harmonic_form rewrites sin² = 1 − cos² before expanding (fewer trigonometric monomials):
    sin⁴ q1 = 3/8 − ½ cos 2q1 + ⅛ cos 4q1 exactly, and products with odd and even sine powers of
    several joints come back to themselves modulo sin² + cos² = 1."""
    from sympy.polys.domains import QQ

    table = models["kr500_2mt"].table
    s1, c2, s2, s3, c3 = (table.gen(x) for x in ("s1", "c2", "s2", "s3", "c3"))
    form = harmonic_form(s1**4, table)
    zero = (0,) * table.n
    assert {k: (a, b) for (k, _, _), (a, b) in form.items()} == {
        zero: (table.ring(QQ(3, 8)), table.ring(0)),
        (2, 0, 0, 0, 0, 0): (table.ring(QQ(-1, 2)), table.ring(0)),
        (4, 0, 0, 0, 0, 0): (table.ring(QQ(1, 8)), table.ring(0)),
    }
    for poly in (s1**4 * c2**2 * s3**3, s2**5 * c3 - 3 * s1**2 * s2**2, s1**6 * s2 * s3**2 * c3**3 + c2**4):
        back = _harmonic_to_trig_polynomial(harmonic_form(poly, table), table)
        assert _reduce_pythagoras(poly - back, table) == 0, poly


@pytest.mark.parametrize("name", ["kr500_2mt", "puma560", "scara_rrpr"])
def test_h_by_lagrange_equals_the_harmonic_form_of_newton_euler_exactly(robots, models, name):
    """The model's H comes from M by the Lagrange equations (eq. 2.51, 2.54); the harmonic form
    is canonical, so it must equal, coefficient for coefficient, the harmonic form of H from a
    full Newton–Euler with q̇ (run here in parallel chunks), in the same base parameters. The
    model's expanded form of H must have that harmonic form too."""
    robot, model = robots[name], models[name]
    rules = regrouping_rules(robot)
    dyn = newton_euler(robot, frozenset(rules[1]))
    _, H = split_inertia_and_bias(dyn)
    polys = {f"H{i + 1}": h for i, h in enumerate(H)}
    chunks = []

    @contextlib.contextmanager
    def steps(count, text):
        chunks.append(count)
        yield type("Bar", (), {"update": lambda self, k: None})()

    newton = harmonic_forms(polys, dyn.table, workers=2, steps=steps, parallel_above=0)
    newton = zero_parameters(newton, dyn.table, [p for p in model.base.eliminated if p not in rules[1]])
    assert chunks and chunks[0] > 1  # the parallel path ran
    for i in range(1, robot.n + 1):
        component = model.components[f"H{i}"]
        got = {(t.k, t.qp, t.qd): (t.cos, t.sin) for t in component.terms}
        assert got == newton[f"H{i}"], f"H{i}"
        assert harmonic_form(component.expanded_form, model.table) == got, f"H{i} expanded"


def test_harmonic_form_equals_expanded_form_numerically(robots, numeric):
    robot = robots["kr500_2mt"]
    rules = regrouping_rules(robot)
    dyn = newton_euler(robot, frozenset(rules[1]))
    M, H = split_inertia_and_bias(dyn)
    table = dyn.table
    values = generator_values(numeric["kr500_2mt"].model)
    for q, qd in zip(random_states(robot, 3, 11), random_rates(robot, 3, 12), strict=True):
        vals = values.copy()
        for j in range(1, 7):
            vals[table.index(f"c{j}")], vals[table.index(f"s{j}")] = np.cos(q[j - 1]), np.sin(q[j - 1])
            vals[table.index(f"qd{j}")] = qd[j - 1]
        expanded_M = np.array([[coefficient_value(M[i][k], vals) for k in range(6)] for i in range(6)])
        expanded_H = np.array([coefficient_value(h, vals) for h in H])
        nm = numeric["kr500_2mt"]
        np.testing.assert_allclose(nm.inertia_matrix(q), expanded_M, atol=1e-10 * np.abs(expanded_M).max())
        np.testing.assert_allclose(nm.bias(q, qd), expanded_H, atol=1e-10 * np.abs(expanded_H).max())


def _printed(model, comp):
    names = coefficient_symbols(model)
    return {
        t.k: (sp.sympify(format_polynomial(t.cos, names)), sp.sympify(format_polynomial(t.sin, names)))
        for t in model.components[comp].terms
    }


def test_kr500_m44_reproduces_eq_3_34(models):
    """M44 of eq. 3.34, each term A cos(k·q − arctan(u, v)) = scale·(u cos k·q + v sin k·q)."""
    XX5R, XX6R, XY5, XY6, ZZ4R, ZZ6, L5, MX6, MY6, XZ6, YZ6 = sp.symbols(
        "XX5R XX6R XY5 XY6 ZZ4R ZZ6 L5 MX6 MY6 XZ6 YZ6"
    )
    t1, t2 = L5 * MX6 + XZ6, L5 * MY6 + YZ6
    t3, t4 = 2 * ZZ6 - 2 * XX5R - XX6R, 4 * XY5
    half = sp.Rational(1, 2)
    thesis = {  # k (q5, q6) → (scale, u, v) of scale·√(u²+v²)·cos(k·q − arctan(u, v))
        (0, 2): (sp.Rational(1, 4), -XX6R, 2 * XY6),
        (2, 2): (sp.Rational(1, 8), XX6R, -2 * XY6),
        (2, -2): (sp.Rational(1, 8), XX6R, 2 * XY6),
        (2, 1): (half, -t1, t2),
        (2, -1): (half, t1, t2),
        (2, 0): (sp.Rational(1, 4), t3, t4),
    }
    ours = _printed(models["kr500_2mt"], "M44")
    constant = ours.pop((0, 0, 0, 0, 0, 0))
    assert sp.expand(constant[0] - (ZZ4R + ZZ6 / 2 + XX5R / 2 + XX6R / 4)) == 0 and constant[1] == 0
    assert {k[4:] for k in ours} == set(thesis) and all(not any(k[:4]) for k in ours)
    for k, (a, b) in ours.items():
        scale, u, v = thesis[k[4:]]
        assert sp.expand(a - scale * u) == 0 and sp.expand(b - scale * v) == 0, k
    assert models["kr500_2mt"].components["M44"].compressed == 10


def test_kr500_compressed_counts_match_the_thesis(models):
    comps = models["kr500_2mt"].components
    assert (comps["M44"].compressed, comps["M21"].compressed, comps["M11"].compressed) == (10, 112, 238)


def test_regrouped_parameters_follow_the_rules(models):
    base = {p.name: p.expression for p in models["kr500_2mt"].base.parameters}
    S = sp.Symbol
    assert len(base) == 36
    assert sp.expand(base["ZZ4R"] - (S("ZZ4") + S("YY5"))) == 0
    assert sp.expand(base["MY4R"] - (S("MY4") - S("MZ5"))) == 0
    expected = S("XX5") - S("YY5") + S("YY6") - 2 * S("L5") * S("MZ6") + S("L5") ** 2 * S("M6")
    assert sp.expand(base["XX5R"] - expected) == 0
    assert sp.expand(base["XX6R"] - (S("XX6") - S("YY6"))) == 0
    assert "ZZ1R" in base and not any(n.startswith(("XX1", "MX1", "M1")) for n in base)
    puma = {p.name: p.expression for p in models["puma560"].base.parameters}
    assert len(puma) == 40  # Ia1 into ZZ1R, Ia2 into ZZ2R (axis 2 ⟂ axis 1), Ia3..Ia6 stay
    assert S("Ia2") in puma["ZZ2R"].free_symbols and S("Ia1") in puma["ZZ1R"].free_symbols


def _rank(matrix: np.ndarray) -> int:
    s = np.linalg.svd(matrix, compute_uv=False)
    return int(np.sum(s > s[0] * 1e-10))


@pytest.mark.parametrize("name", ROBOTS)
def test_base_parameter_count_is_the_regressor_rank(robots, models, name):
    """Independent of the rules: rank of Pinocchio's standard regressor (+ rotor inertias)."""
    robot, model = robots[name], models[name]
    pmodel, _ = pinocchio_model(robot)
    data = pmodel.createData()
    ia = [j for j in range(robot.n) if robot.inertia[j].Ia != 0]
    Q, QD, QDD = _pinocchio_states(robot, 60, 21)
    rows = []
    for q, qd, qdd in zip(Q, QD, QDD, strict=True):
        Y = pin.computeJointTorqueRegressor(pmodel, data, q, qd, qdd)
        extra = np.zeros((robot.n, len(ia)))
        for c, j in enumerate(ia):
            extra[j, c] = qdd[j]
        rows.append(np.hstack([Y, extra]))
    assert _rank(np.vstack(rows)) == len(model.base.parameters)
    # and our base parameters are independent: their own regressor has full column rank
    values = generator_values(model)
    columns = []
    for p in model.base.parameters:
        v = values.copy()
        for other in model.base.parameters:
            v[model.table.index(other.symbol)] = 1.0 if other is p else 0.0
        nm = NumericModel(model, v)
        col = np.einsum("pij,pj->pi", nm.inertia_matrix(Q), QDD) + nm.bias(Q, QD)
        columns.append(col.ravel())
    assert _rank(np.column_stack(columns)) == len(model.base.parameters)


def test_inertial_parameter_names_include_nonzero_rotor_inertias(robots):
    assert "Ia1" not in inertial_parameter_names(robots["kr500_2mt"])
    assert "Ia1" in inertial_parameter_names(robots["puma560"])


def test_parsed_coefficients_equal_sympys_reading_of_the_text_and_are_separate_objects(models):
    """model.json's reader (it caches what it parsed) against sympy parsing the same texts, on the
    KR500's M and H; terms whose texts are equal are parsed into separate polynomials."""
    model = models["kr500_2mt"]
    doc = model_to_json(model)
    again = model_from_json(doc, model.robot)
    names = [sp.Symbol(n) for n in coefficient_symbols(model)]
    seen: dict[str, object] = {}
    checked = 0
    for name in ("M11", "M32", "H2", "H5"):
        for entry, term in zip(doc["components"][name]["terms"], again.components[name].terms, strict=True):
            for text, poly in ((entry["cos"], term.cos), (entry["sin"], term.sin)):
                expr = sp.Add(*(c * sp.Mul(*(s**e for s, e in zip(names, m, strict=True))) for m, c in poly.items()))
                assert sp.expand(expr - sp.sympify(text)) == 0, text
                checked += 1
                if text in seen and poly:
                    twins = (seen[text], poly)
                    assert twins[0] is not poly and twins[0] == poly
                seen[text] = poly
    assert checked > 1000 and len(seen) < checked  # repeated texts were met
    before = twins[1].copy()
    twins[0][next(iter(twins[0]))] *= 2  # changing one parsed polynomial changes not its twin
    assert twins[1] == before and twins[0] != before


@pytest.mark.parametrize("name", ROBOTS)
def test_model_json_round_trip_is_exact_and_deterministic(models, numeric, name):
    doc = model_to_json(models[name])
    text = json.dumps(doc, sort_keys=True)
    again = model_from_json(json.loads(text), models[name].robot)
    assert json.dumps(model_to_json(again), sort_keys=True) == text
    q = random_states(models[name].robot, 5, 2)
    np.testing.assert_array_equal(NumericModel(again).inertia_matrix(q), numeric[name].inertia_matrix(q))
    assert doc["format"] == "fswgen-model/1"
    # every name in a coefficient is a base parameter, a geometry name or gravity (the strings are
    # sums of products of rationals and names; sympify of all of them took 8 s, the names' tokens
    # are the same set, and one component is parsed by sympy to check that they are)
    allowed = set(doc["parameters"]["base"]) | set(doc["parameters"]["geometry"]) | {"G1", "G2", "G3"}
    names = re.compile(r"[A-Za-z_][A-Za-z_0-9]*")
    for comp in doc["components"].values():
        for t in comp["terms"]:
            assert set(names.findall(t["cos"])) | set(names.findall(t["sin"])) <= allowed
    first = doc["components"]["M11"]["terms"]
    assert {str(s) for t in first for s in sp.sympify(t["cos"]).free_symbols | sp.sympify(t["sin"]).free_symbols} == {
        x for t in first for x in names.findall(t["cos"]) + names.findall(t["sin"])
    }


@pytest.mark.parametrize("component", ["M21", "H6"])
def test_evaluation_follows_the_term_definition(models, component):
    """A term's value is (cos·cos(k·q) + sin·sin(k·q))·Π qd^e (model.json), read from the strings."""
    model = models["kr500_2mt"]
    values = generator_values(model)
    names = coefficient_symbols(model)
    subs = {sp.Symbol(names[i]): values[i] for i in range(len(names))}
    arrays = term_arrays(model, [component])
    for q, qd in zip(random_states(model.robot, 2, 4), random_rates(model.robot, 2, 5), strict=True):
        total = 0.0
        for t in model_to_json(model)["components"][component]["terms"]:
            a = float(sp.sympify(t["cos"]).xreplace(subs))
            b = float(sp.sympify(t["sin"]).xreplace(subs))
            total += (a * np.cos(np.dot(t["k"], q)) + b * np.sin(np.dot(t["k"], q))) * np.prod(qd ** np.array(t["qd"]))
        assert arrays.evaluate(q[None], qd[None])[0, 0] == pytest.approx(total, rel=1e-12, abs=1e-12)


def test_external_wrench_torque_matches_pinocchio_local_jacobian(robots):
    robot = robots["kr500_2mt"]
    pmodel, ids = pinocchio_model(robot)
    data = pmodel.createData()
    rng = np.random.default_rng(3)
    for q in random_states(robot, 20, 13):
        wrench = rng.normal(size=6) * [9000, 9000, 9000, 100, 100, 100]
        J = pin.computeFrameJacobian(pmodel, data, q, ids[robot.tool_frame], pin.ReferenceFrame.LOCAL)
        np.testing.assert_allclose(external_wrench_torque(robot, q, wrench), J.T @ wrench, atol=1e-8)


def test_rigid_limit_of_the_flexible_model_is_the_equivalent_model(robots, numeric):
    """θl = q: Nᵀ Γm = Me q̈ + H + Ffe (eq. 5.62–5.64) with Γm from the motor equation (2.53)."""
    robot, nm = robots["kr500_2mt"], numeric["kr500_2mt"]
    N = robot.drives.ratio_matrix()
    rng = np.random.default_rng(5)
    for q, qd in zip(random_states(robot, 20, 14), random_rates(robot, 20, 15), strict=True):
        qdd = rng.uniform(-3, 3, 6)
        gamma = nm.torque(q, qd, qdd)  # link side with θl = q
        gm = motor_torque(robot.drives, qdd, qd, gamma)
        rigid = nm.equivalent_inertia(q) @ qdd + nm.bias(q, qd) + nm.equivalent_friction(qd) + nm.extra_torques(q)
        np.testing.assert_allclose(N.T @ gm, rigid, rtol=1e-12, atol=1e-6)
        # and the two forward models invert the two inverse ones
        np.testing.assert_allclose(link_acceleration(nm, q, qd, gamma), qdd, atol=1e-8)
        np.testing.assert_allclose(motor_acceleration(nm, qd, gamma, gm), qdd, atol=1e-8)


def test_joint_torque_is_stiffness_times_deflection(robots):
    drives = robots["kr500_2mt"].drives
    q = np.zeros(6)
    theta = np.full(6, 1e-4)
    np.testing.assert_allclose(joint_torque(drives, theta, q), np.array(drives.stiffness) * 1e-4)
    np.testing.assert_allclose(
        joint_torque(drives, theta, q, np.ones(6), np.zeros(6)),
        np.array(drives.stiffness) * 1e-4 + np.array(drives.damping),
    )


def test_fewer_collections_sets_and_restores_the_collectors_thresholds():
    import gc

    from fswgen.dynamics.allocation import THRESHOLDS, fewer_collections

    before = gc.get_threshold()
    with fewer_collections():
        assert gc.get_threshold() == THRESHOLDS
    assert gc.get_threshold() == before
    with pytest.raises(ValueError), fewer_collections():
        raise ValueError("a failing derivation")
    assert gc.get_threshold() == before


OBLIQUE = Path(__file__).parent / "data" / "oblique_arm.yaml"


def test_constant_angle_reduction_in_closed_form():
    """x² = 1 − y² on small polynomials: c² + s² is 1, s³ is s − c²s, and with cos(π/3) = 1/2
    exact, sin² is 3/4."""
    from fswgen.dynamics.constant_angles import reduced
    from fswgen.dynamics.symbols import build_symbol_table

    table, _ = build_symbol_table(load_robot(OBLIQUE))
    c, s = table.gen("cos_alpha2"), table.gen("sin_alpha2")
    assert reduced(c**2 + s**2, table) == table.ring.one
    assert reduced(s**3, table) == s - c**2 * s
    assert reduced(c**2 * s**4, table) == c**2 - 2 * c**4 + c**6
    s3 = table.gen("sin_alpha3")
    assert reduced(5 * s3**2 * c, table) == sp.Rational(15, 4) * c
    assert reduced(s * c, table) == s * c


def test_oblique_angles_are_reduced_and_the_model_matches_pinocchio():
    """A robot whose twists and offsets are not multiples of π/2: no coefficient keeps a power ≥ 2
    of a constant angle's named sine, no term is numerically zero (unreduced, 24 were), and M, H, G
    equal Pinocchio's at 300 random states."""
    from fswgen.dynamics.constant_angles import identities
    from fswgen.dynamics.model import derive_model

    robot = load_robot(OBLIQUE)
    model = derive_model(robot)
    rules = identities(model.table)
    # alpha 1 rad, pi/3 (sin named) and the pi/4 offset; the fixed frame's gamma of 0.3 rad makes
    # no generator (no mass hangs on a fixed frame), so no rule
    assert len(rules) == 3 and not any(name.endswith("gamma5") for name in model.table.geometry)
    values = generator_values(model)
    for comp in model.components.values():
        polys = [p for t in comp.terms for p in (t.cos, t.sin)] + [comp.expanded_form]
        assert all(monom[x] < 2 for p in polys for monom in p for x, _, _ in rules), comp.name
        for t in comp.terms:
            size = abs(coefficient_value(t.cos, values)) + abs(coefficient_value(t.sin, values))
            assert size > 1e-12, (comp.name, t.k)
    nm = NumericModel(model)
    pmodel, _ = pinocchio_model(robot)
    data = pmodel.createData()
    Q, QD, _ = _pinocchio_states(robot, 300, 7)
    M, H, G = nm.inertia_matrix(Q), nm.bias(Q, QD), nm.gravity(Q)
    for k in range(len(Q)):
        Mp = pin.crba(pmodel, data, Q[k])
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        np.testing.assert_allclose(M[k], Mp, rtol=0, atol=1e-9 * np.abs(Mp).max())
        Hp = pin.rnea(pmodel, data, Q[k], QD[k], np.zeros(robot.n))
        np.testing.assert_allclose(H[k], Hp, rtol=0, atol=1e-9 * np.abs(Hp).max())
        Gp = pin.computeGeneralizedGravity(pmodel, data, Q[k])
        np.testing.assert_allclose(G[k], Gp, rtol=0, atol=1e-9 * max(np.abs(Gp).max(), 1.0))


def test_coefficient_values_are_cached_per_polynomial_and_never_stale():
    """coefficient_value caches each polynomial's value with its generator-value array: a second
    call gives the same bits, and a polynomial made after another was freed (CPython reuses the
    id) gets its own value, the closed form a·x² + b·y, not the freed one's."""
    from sympy.polys.domains import QQ
    from sympy.polys.rings import ring

    R, x, y = ring("x,y", QQ)
    values = np.array([0.5, 3.0])
    for a, b in [(1, 2), (7, -3), (QQ(1, 3), 5), (-2, QQ(9, 4))] * 3:
        poly = a * x**2 + b * y
        expected = float(a) * 0.25 + float(b) * 3.0
        assert coefficient_value(poly, values) == expected
        assert coefficient_value(poly, values) == expected  # from the cache
        assert coefficient_values([poly, R.zero, poly], values).tolist() == [expected, 0.0, expected]
        del poly
    other = np.array([2.0, -1.0])  # another array: its own cache
    assert coefficient_value(x**2 + y, other) == 3.0
