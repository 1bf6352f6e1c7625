"""The emitted regressor Y(q, q̇, q̈): Y β against Pinocchio's torques, for the bundled robots and for
robots with other (random, physically consistent) inertias; its rank; C against numba.

The checks against Pinocchio call the C library (built in a second); numba, whose compile of the
large Y takes seconds per robot, is checked against the C on a 6R arm and the SCARA."""

from __future__ import annotations

import ctypes
import dataclasses
import subprocess

import numpy as np
import pinocchio as pin
import pytest
import sympy as sp
from pinocchio_reference import pinocchio_model
from support import ROBOTS, random_rates, random_states

from fswgen.emit.modules import import_generated
from fswgen.emit.program import c_files, emit_model, numba_file
from fswgen.emit.regressor_code import regressor_columns
from fswgen.robot.description import BodyInertia, Friction
from fswgen.simplify.box import box_from_limits
from fswgen.simplify.steps import Settings, simplify

FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2"]


@pytest.fixture(scope="module")
def regressors(models, tmp_path_factory):
    """For each robot: (simplification, loaded C library, numba module) of its emitted code."""
    out = {}
    for name in ROBOTS:
        model = models[name]
        result = simplify(model, box_from_limits(model.robot), Settings(0.05, 0.01, 0.0, "max", "harmonic"))
        code = emit_model(model, result)
        folder = tmp_path_factory.mktemp(f"y_{name}")
        for fname, text in {**c_files(model, result, code), **numba_file(model, result, code)}.items():
            (folder / fname).write_text(text)
        lib = folder / f"lib{name}.so"
        subprocess.run(
            ["gcc", *FLAGS, "-fPIC", "-shared", "-o", str(lib), str(folder / f"{name}_model.c"), "-lm"], check=True
        )
        out[name] = (result, ctypes.CDLL(str(lib)), import_generated(folder / f"{name}_model.py", f"y_{name}_model"))
    return out


def _pinocchio_torques(robot, Q, QD, QDD) -> np.ndarray:
    model, _ = pinocchio_model(robot)
    data = model.createData()
    fc = np.array([f.Fc for f in robot.friction])
    fv = np.array([f.Fv for f in robot.friction])
    return np.array(
        [pin.rnea(model, data, q, qd, qdd) + fc * np.sign(qd) + fv * qd for q, qd, qdd in zip(Q, QD, QDD, strict=True)]
    )


def _c_batch(lib, robot_name: str, function: str, width: int, Q, QD, QDD) -> np.ndarray:
    """The emitted C ``<robot>_<function>`` (Y or Ys) at each state: (P, n, width)."""
    fn = lib[f"{robot_name}_{function}"]
    fn.restype = None
    ptr = ctypes.POINTER(ctypes.c_double)
    n = Q.shape[1]
    out = np.zeros((Q.shape[0], n * width))
    for p, state in enumerate(zip(Q, QD, QDD, strict=True)):
        row = np.zeros(n * width)
        fn(*(np.ascontiguousarray(a).ctypes.data_as(ptr) for a in state), row.ctypes.data_as(ptr))
        out[p] = row
    return out.reshape(-1, n, width)


def _y_beta(lib, robot_name: str, width: int) -> np.ndarray:
    return np.ctypeslib.as_array((ctypes.c_double * width).in_dll(lib, f"{robot_name}_Y_beta")).copy()


def _states(robot, count: int, seed: int):
    Q, QD = random_states(robot, count, seed), random_rates(robot, count, seed + 1)
    return Q, QD, np.random.default_rng(seed + 2).uniform(-3, 3, (count, robot.n))


@pytest.mark.parametrize("name", ROBOTS)
def test_y_beta_is_pinocchios_torque(robots, regressors, name):
    """Y β with β the emitted base-parameter and friction values equals rnea + friction to 1e-9."""
    robot = robots[name]
    _, lib, module = regressors[name]
    width = len(module.Y_NAMES)
    Q, QD, QDD = _states(robot, 300, 40)
    Y = _c_batch(lib, name, "Y", width, Q, QD, QDD)
    T = _pinocchio_torques(robot, Q, QD, QDD)
    np.testing.assert_allclose(Y @ _y_beta(lib, name, width), T, rtol=0, atol=1e-9 * np.abs(T).max())


def _random_body(j: int, old: BodyInertia, rng: np.random.Generator) -> BodyInertia:
    """A physically consistent body: mass, centre of mass, principal moments obeying the triangle
    inequality and a random rotation, moved to O_j (parallel-axis theorem)."""
    m = rng.uniform(1.0, 60.0)
    c = rng.uniform(-0.3, 0.3, 3)
    a, b = rng.uniform(0.05, 2.0, 2)
    moments = np.array([a, b, rng.uniform(abs(a - b) + 0.01, a + b)])
    R, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    J = R @ np.diag(moments) @ R.T + m * (c @ c * np.eye(3) - np.outer(c, c))
    return BodyInertia(j, J[0, 0], J[0, 1], J[0, 2], J[1, 1], J[1, 2], J[2, 2], *(m * c), m, old.Ia)


@pytest.mark.parametrize("name", ROBOTS)
def test_y_columns_hold_for_other_inertias(robots, models, regressors, name):
    """The columns do not depend on the parameter values: for three robots with the same geometry
    and random consistent inertias and friction, Y (emitted for the bundled values) times their
    base parameters (the model's regrouping expressions evaluated at their standard parameters)
    and friction equals Pinocchio's torque of that robot."""
    robot, model = robots[name], models[name]
    _, lib, module = regressors[name]
    width = len(module.Y_NAMES)
    rng = np.random.default_rng(77)
    geometry = {sp.Symbol(k): v for k, v in robot.geometry.items()}
    for trial in range(3):
        bodies = tuple(_random_body(b.j, b, rng) for b in robot.inertia)
        friction = tuple(Friction(rng.uniform(0, 30), rng.uniform(0, 20)) for _ in robot.friction)
        other = dataclasses.replace(robot, inertia=bodies, friction=friction)
        values = dict(geometry)
        for b in bodies:
            for p in ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M", "Ia"):
                values[sp.Symbol(f"{p}{b.j}")] = getattr(b, p)
        beta = [float(p.expression.xreplace(values)) for p in model.base.parameters]
        beta += [x for f in friction for x in (f.Fc, f.Fv)]
        Q, QD, QDD = _states(robot, 100, 50 + trial)
        T = _pinocchio_torques(other, Q, QD, QDD)
        Y = _c_batch(lib, name, "Y", width, Q, QD, QDD)
        np.testing.assert_allclose(Y @ np.array(beta), T, rtol=0, atol=1e-9 * np.abs(T).max())


@pytest.mark.parametrize("name", ROBOTS)
def test_y_has_full_column_rank_and_ys_drops_the_negligible_columns(robots, models, regressors, name):
    """Stacked over random states Y has rank = its columns (base parameters + 2 friction columns per
    joint); Ys is Y without the columns of the simplification's negligible parameters."""
    robot, model = robots[name], models[name]
    result, lib, module = regressors[name]
    Q, QD, QDD = _states(robot, 200, 60)
    Y = _c_batch(lib, name, "Y", len(module.Y_NAMES), Q, QD, QDD)
    columns = regressor_columns(model)
    assert len(columns) == len(model.base.parameters) + 2 * robot.n == Y.shape[2]
    assert list(module.Y_NAMES) == [p.name for p in model.base.parameters] + [
        f"F{k}{j}" for j in range(1, robot.n + 1) for k in "cv"
    ]
    stacked = Y.reshape(-1, Y.shape[2])
    assert np.linalg.matrix_rank(stacked) == Y.shape[2]
    kept = [i for i, x in enumerate(module.Y_NAMES) if x not in result.negligible]
    assert list(module.YS_NAMES) == [module.Y_NAMES[i] for i in kept]
    np.testing.assert_array_equal(_c_batch(lib, name, "Ys", len(kept), Q, QD, QDD), Y[:, :, kept])


@pytest.mark.parametrize("name", ["kr500_2mt", "scara_rrpr"])
def test_c_regressor_equals_numba(robots, regressors, name):
    robot = robots[name]
    _, lib, module = regressors[name]
    Q, QD, QDD = _states(robot, 20, 70)
    width = len(module.Y_NAMES)
    beta = np.ctypeslib.as_array((ctypes.c_double * width).in_dll(lib, f"{name}_Y_beta"))
    np.testing.assert_array_equal(beta, module.Y_BETA)
    fn = lib[f"{name}_Y"]
    fn.restype = None
    for q, qd, qdd in zip(Q, QD, QDD, strict=True):
        out = np.zeros(robot.n * width)
        ptr = ctypes.POINTER(ctypes.c_double)
        fn(*(np.ascontiguousarray(a).ctypes.data_as(ptr) for a in (q, qd, qdd)), out.ctypes.data_as(ptr))
        expected = module.Y(q, qd, qdd).ravel()
        np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12 * max(np.abs(expected).max(), 1.0))
    kept = len(module.YS_NAMES)
    np.testing.assert_allclose(
        module.Ys_batch(Q, QD, QDD), _c_batch(lib, name, "Ys", kept, Q, QD, QDD), rtol=0, atol=1e-12 * np.abs(out).max()
    )
