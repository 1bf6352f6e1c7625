"""Emitted C99 and numba code: compiled, called, and checked against Pinocchio and the IR."""

from __future__ import annotations

import ctypes
import dataclasses
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from pinocchio_reference import pinocchio_model
from support import ROBOTS, panda_robot, random_rates, random_states

from fswgen.dynamics.numeric import NumericModel
from fswgen.emit.modules import import_generated
from fswgen.emit.program import c_files, emit_model, numba_file
from fswgen.simplify.box import box_from_limits
from fswgen.simplify.recursive_form import simplified_numeric
from fswgen.simplify.steps import Settings, simplify

FLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2"]


@pytest.mark.parametrize("name", ROBOTS)
def test_shared_kinematics_functions_equal_the_self_contained_ones(robots, emitted, name):
    """``<p>_kinematics(q, K)`` holds q, then each revolute joint's cos and sin as numpy computes
    them ((1, 0) for a prismatic joint); every ``<f>_k(K, …)`` gives ``<f>(q, …)`` bit for bit (the
    same operations in the same order, with the joints' cos/sin read from K)."""
    robot = robots[name]
    _, _, lib, _ = emitted[name]
    n = robot.n
    Q, QD = random_states(robot, 20, 21), random_rates(robot, 20, 22)
    QDD = np.random.default_rng(23).uniform(-3, 3, (20, n))
    F = np.random.default_rng(24).normal(size=(20, 6)) * 1000
    revolute = np.array([f.sigma == 0 for f in robot.joint_frames])
    for p in range(20):
        K = _call(lib, name, "kinematics", Q[p], size=3 * n)
        np.testing.assert_array_equal(K[:n], Q[p])
        np.testing.assert_allclose(K[n::2], np.where(revolute, np.cos(Q[p]), 1.0), rtol=0, atol=4e-16)
        np.testing.assert_allclose(K[n + 1 :: 2], np.where(revolute, np.sin(Q[p]), 0.0), rtol=0, atol=4e-16)
        for fn, args, size in (
            ("M", (), n * n),
            ("H", (QD[p],), n),
            ("G", (), n),
            ("T", (QD[p], QDD[p]), n),
            ("JtF", (F[p],), n),
            ("Ms", (), n * n),
            ("Hs", (QD[p],), n),
            ("Ts", (QD[p], QDD[p]), n),
        ):
            np.testing.assert_array_equal(
                _call(lib, name, f"{fn}_k", K, *args, size=size), _call(lib, name, fn, Q[p], *args, size=size), fn
            )


REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def emitted(models, tmp_path_factory):
    """For each robot: (folder with the files, simplification, loaded C library, numba module)."""
    out = {}
    for name in ROBOTS:
        model = models[name]
        result = simplify(model, box_from_limits(model.robot), Settings(0.05, 0.01, 0.0, "max"))
        code = emit_model(model, result)
        folder = tmp_path_factory.mktemp(name)
        for fname, text in {**c_files(model, result, code), **numba_file(model, result, code)}.items():
            (folder / fname).write_text(text)
        lib = folder / f"lib{name}.so"
        subprocess.run(
            ["gcc", *FLAGS, "-fPIC", "-shared", "-o", str(lib), str(folder / f"{name}_model.c"), "-lm"],
            check=True,
            capture_output=True,
            text=True,
        )
        module = import_generated(folder / f"{name}_model.py", f"{name}_model")
        out[name] = (folder, result, ctypes.CDLL(str(lib)), module)
    return out


def _call(lib, robot, function: str, *arrays, size: int):
    fn = getattr(lib, f"{robot}_{function}")
    fn.restype = None
    out = np.zeros(size)
    args = [np.ascontiguousarray(a, dtype=float).ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for a in arrays]
    fn(*args, out.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
    return out


@pytest.mark.parametrize("name", ROBOTS)
def test_c_exact_model_matches_pinocchio(robots, emitted, name):
    robot = robots[name]
    _, _, lib, _ = emitted[name]
    n = robot.n
    pmodel, ids = pinocchio_model(robot)
    data = pmodel.createData()
    rng = np.random.default_rng(3)
    Fc = np.array([f.Fc for f in robot.friction])
    Fv = np.array([f.Fv for f in robot.friction])
    for q, qd in zip(random_states(robot, 300, 1), random_rates(robot, 300, 2), strict=True):
        qdd = rng.uniform(-3, 3, n)
        Mp = pin.crba(pmodel, data, q)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        M = _call(lib, name, "M", q, size=n * n).reshape(n, n)
        np.testing.assert_allclose(M, Mp, atol=1e-9 * np.abs(Mp).max(), rtol=0)
        Hp = pin.rnea(pmodel, data, q, qd, np.zeros(n))
        np.testing.assert_allclose(_call(lib, name, "H", q, qd, size=n), Hp, atol=1e-9 * np.abs(Hp).max(), rtol=0)
        Gp = pin.computeGeneralizedGravity(pmodel, data, q)
        np.testing.assert_allclose(_call(lib, name, "G", q, size=n), Gp, atol=1e-9 * max(np.abs(Gp).max(), 1), rtol=0)
        Tp = pin.rnea(pmodel, data, q, qd, qdd) + Fc * np.sign(qd) + Fv * qd
        np.testing.assert_allclose(_call(lib, name, "T", q, qd, qdd, size=n), Tp, atol=1e-9 * np.abs(Tp).max(), rtol=0)
        wrench = rng.normal(size=6) * [900, 900, 9000, 50, 50, 50]
        J = pin.computeFrameJacobian(pmodel, data, q, ids[robot.tool_frame], pin.ReferenceFrame.LOCAL)
        np.testing.assert_allclose(
            _call(lib, name, "JtF", q, wrench, size=n), J.T @ wrench, rtol=0, atol=1e-9 * np.abs(J.T @ wrench).max()
        )
        if robot.drives is not None:
            N = robot.drives.ratio_matrix()
            Me = _call(lib, name, "Me", q, size=n * n).reshape(n, n)
            np.testing.assert_allclose(
                Me, Mp + N.T @ np.diag(robot.drives.rotor_inertia) @ N, atol=1e-9 * np.abs(Mp).max()
            )


@pytest.mark.parametrize("name", ROBOTS)
def test_c_simplified_model_matches_the_simplified_model(robots, emitted, name):
    """Ms, Hs, Ts of the C code equal the simplified model in the form chosen for each (the
    recursive form's graph evaluated by numpy, or the harmonic IR) to 1e-12."""
    robot = robots[name]
    _, result, lib, _ = emitted[name]
    n = robot.n
    simplified = simplified_numeric(result)
    rng = np.random.default_rng(4)
    for q, qd in zip(random_states(robot, 200, 5), random_rates(robot, 200, 6), strict=True):
        qdd = rng.uniform(-3, 3, n)
        M, H = simplified.inertia_matrix(q), simplified.bias(q, qd)
        T = simplified.torque_form(q, qd, qdd) if "T" in result.recursive else None
        if T is None:
            T = M @ qdd + H + simplified.friction(qd)
        np.testing.assert_allclose(
            _call(lib, name, "Ms", q, size=n * n).reshape(n, n), M, rtol=0, atol=1e-12 * max(np.abs(M).max(), 1)
        )
        np.testing.assert_allclose(
            _call(lib, name, "Hs", q, qd, size=n), H, rtol=0, atol=1e-12 * max(np.abs(H).max(), 1)
        )
        np.testing.assert_allclose(
            _call(lib, name, "Ts", q, qd, qdd, size=n), T, rtol=0, atol=1e-12 * max(np.abs(T).max(), 1)
        )


@pytest.mark.parametrize("name", ROBOTS)
def test_reported_errors_equal_an_independent_evaluation(robots, emitted, name):
    """The error analysis' RMS errors (eq. 3.41-3.44: per component and global, M, H, T) equal the
    ones recomputed here from the emitted C Ms, Hs, Ts against Pinocchio's crba and rnea (plus the
    friction) at the same states; with the KR500's step 4 forms, no worse than the harmonic form."""
    from fswgen.simplify.accuracy import ModelPair

    robot = robots[name]
    _, result, lib, _ = emitted[name]
    n = robot.n
    pmodel, _ = pinocchio_model(robot)
    data = pmodel.createData()
    Fc = np.array([f.Fc for f in robot.friction])
    Fv = np.array([f.Fv for f in robot.friction])
    q, qd, qdd = result.box.sample(400, 9)
    exact = {"M": [], "H": [], "T": []}
    approx = {"M": [], "H": [], "T": []}
    for x, v, a in zip(q, qd, qdd, strict=True):
        Mp = pin.crba(pmodel, data, x)
        exact["M"].append((np.triu(Mp) + np.triu(Mp, 1).T).ravel())
        exact["H"].append(pin.rnea(pmodel, data, x, v, np.zeros(n)))
        exact["T"].append(pin.rnea(pmodel, data, x, v, a) + Fc * np.sign(v) + Fv * v)
        approx["M"].append(_call(lib, name, "Ms", x, size=n * n))
        approx["H"].append(_call(lib, name, "Hs", x, v, size=n))
        approx["T"].append(_call(lib, name, "Ts", x, v, a, size=n))
    report = ModelPair(result).errors(q, qd, qdd)
    for key in ("M", "H", "T"):
        e, s = np.array(exact[key]), np.array(approx[key])
        rms_error, rms_exact = np.sqrt(np.mean((s - e) ** 2, axis=0)), np.sqrt(np.mean(e**2, axis=0))
        glob = np.sqrt(np.mean(rms_error**2)) / np.sqrt(np.mean(rms_exact**2))
        assert report.global_rms[key] == pytest.approx(glob, rel=1e-6, abs=1e-12), key
        for c in range(n * n if key == "M" else n):
            i, j = divmod(c, n) if key == "M" else (c, c)
            if (key == "M" and j > i) or rms_exact[c] <= 1e-9 * rms_exact.max():  # zero but for round-off
                continue
            label = f"M{i + 1}{j + 1}" if key == "M" else f"{key}{i + 1}"
            assert report.component_rms[label] == pytest.approx(rms_error[c] / rms_exact[c], rel=1e-6, abs=1e-12), (
                label,
                rms_exact[c],
                report.component_scale[label],
            )
    if name == "kr500_2mt":
        assert set(result.recursive) == {"M", "H", "T"}
        _assert_no_worse_than_the_harmonic_form(result, report, q, qd, qdd)


def _assert_no_worse_than_the_harmonic_form(result, report, q, qd, qdd) -> None:
    """Step 4's criteria (b), (c): the emitted forms' global errors and each component's are no
    worse than the harmonic simplification's at the same states (a component's: than the larger
    of its own and the global one; 5 % for states other than the pruning states)."""
    from fswgen.simplify.accuracy import ModelPair

    harmonic = ModelPair(dataclasses.replace(result, recursive={})).errors(q, qd, qdd)
    for key in ("M", "H", "T"):
        assert report.global_rms[key] <= harmonic.global_rms[key] * 1.05, key
    largest = max(report.component_scale.values())
    for label, error in report.component_rms.items():
        if report.component_scale[label] > 1e-9 * largest:  # zero but for round-off
            bound = max(harmonic.component_rms[label], harmonic.global_rms[label[0]])
            assert error <= bound * 1.05, (label, error, harmonic.component_rms[label])


@pytest.mark.slow  # compiles the numba module or derives in a fresh process
@pytest.mark.parametrize("name", ["kr500_2mt", "scara_rrpr"])  # a 6R arm and a prismatic joint
def test_numba_module_equals_c(robots, emitted, name):
    robot = robots[name]
    _, _, lib, module = emitted[name]
    n = robot.n
    Q, QD = random_states(robot, 50, 7), random_rates(robot, 50, 8)
    QDD = np.random.default_rng(9).uniform(-3, 3, (50, n))
    checks = [("M", (Q,), n * n), ("H", (Q, QD), n), ("T", (Q, QD, QDD), n), ("Ms", (Q,), n * n)]
    if name != "kr500_2mt":  # the same printer as H, T and Ms; numba takes 3 s to compile each of the KR500's
        checks += [("G", (Q,), n), ("Hs", (Q, QD), n), ("Ts", (Q, QD, QDD), n)]
    checks.append(("JtF", (Q, np.random.default_rng(10).normal(size=(50, 6)) * 1000), n))
    checks += [("DGM", (Q,), 16), ("J", (Q,), 6 * n)]
    if name == "kr500_2mt":  # the _k functions print through the same path: one robot is enough
        K = module.kinematics_batch(Q)
        checks += [("kinematics", (Q,), 3 * n), ("M_k", (K,), n * n), ("Hs_k", (K, QD), n)]
    if robot.drives is not None:
        checks.append(("Me", (Q,), n * n))
    for fn, args, size in checks:
        batch = getattr(module, f"{fn}_batch")(*args)
        for p in range(0, 50, 7):
            c = _call(lib, name, fn, *(a[p] for a in args), size=size)
            single = getattr(module, fn)(*(a[p] for a in args)).ravel()
            scale = max(np.abs(c).max(), 1.0)
            np.testing.assert_allclose(single, c, rtol=0, atol=1e-12 * scale)
            np.testing.assert_allclose(batch[p].ravel(), c, rtol=0, atol=1e-12 * scale)


@pytest.mark.parametrize("name", ROBOTS)
def test_emitted_joint_torques(robots, emitted, name):
    """C and numba Textra equal the robot file's joint_torques (sympy, lambdified) and vanish without."""
    robot = robots[name]
    _, result, lib, module = emitted[name]
    numeric = NumericModel(result.simplified)
    Q = random_states(robot, 50, seed=7)
    for q in Q:
        expected = numeric.extra_torques(q)
        np.testing.assert_allclose(_call(lib, name, "Textra", q, size=robot.n), expected, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(module.Textra(q), expected, rtol=1e-12, atol=1e-9)
    if not robot.joint_torques:
        assert not np.any([module.Textra(q) for q in Q])
    else:
        assert np.abs(numeric.extra_torques(Q)).max() > 1e3  # the KR500's compensator: kN·m


def test_generated_c_is_self_contained(emitted):
    folder, _, _, _ = emitted["kr500_2mt"]
    source = (folder / "kr500_2mt_model.c").read_text()
    header = (folder / "kr500_2mt_model.h").read_text()
    includes = [line for line in source.splitlines() if line.startswith("#include")]
    assert includes == ["#include <math.h>", '#include "kr500_2mt_model.h"']
    assert "malloc" not in source and "static" not in source  # no allocation, no mutable globals
    assert "#define KR500_2MT_NDOF 6" in header
    for fn in ("M", "H", "G", "T", "Me", "Ms", "Hs", "Ts"):
        assert f"void kr500_2mt_{fn}(" in header
    assert "robot file sha256" in header and "kt 0.05, kp 0.01" in header and "adds" in header


@pytest.mark.skipif(shutil.which("clang") is None, reason="clang is not installed")
def test_clang_compiles_the_generated_c(emitted, tmp_path):
    folder, _, _, _ = emitted["kr500_2mt"]
    subprocess.run(["clang", *FLAGS, "-c", str(folder / "kr500_2mt_model.c"), "-o", str(tmp_path / "m.o")], check=True)


@pytest.mark.parametrize("name", ROBOTS)
def test_sanitizers_are_clean(emitted, tmp_path, name):
    """ASan and UBSan on a few thousand calls of every function."""
    folder, _, _, _ = emitted[name]
    driver = tmp_path / "driver.c"
    ndof = f"{name.upper()}_NDOF"
    driver.write_text(f"""
#include <math.h>
#include <stdio.h>
#include "{name}_model.h"
int main(void) {{
    double q[{ndof}], qd[{ndof}], qdd[{ndof}], M[{ndof} * {ndof}], v[{ndof}], acc = 0.0;
    for (int k = 0; k < 3000; ++k) {{
        for (int j = 0; j < {ndof}; ++j) {{
            q[j] = sin(0.37 * k + j); qd[j] = cos(0.11 * k * j); qdd[j] = sin(0.05 * k - j);
        }}
        {name}_M(q, M); acc += M[0]; {name}_Ms(q, M); acc += M[{ndof} + 1];
        {name}_H(q, qd, v); acc += v[1]; {name}_Hs(q, qd, v); acc += v[2];
        {name}_G(q, v); acc += v[3]; {name}_T(q, qd, qdd, v); acc += v[0]; {name}_Ts(q, qd, qdd, v); acc += v[1];
    }}
    printf("%.6f\\n", acc);
    return 0;
}}
""")
    exe = tmp_path / "driver"
    result = subprocess.run(
        [
            "gcc",
            "-std=c99",
            "-g",
            "-fsanitize=address,undefined",
            "-fno-sanitize-recover=all",
            "-I",
            str(folder),
            str(driver),
            str(folder / f"{name}_model.c"),
            "-o",
            str(exe),
            "-lm",
        ],
        capture_output=True,
        text=True,
    )
    if result.returncode != 0 and "asan" in result.stderr.lower():
        pytest.skip("the sanitizer runtime is not installed")
    assert result.returncode == 0, result.stderr
    run = subprocess.run([str(exe)], capture_output=True, text=True)
    assert run.returncode == 0 and run.stderr == "", run.stderr
    assert np.isfinite(float(run.stdout))


@pytest.mark.slow  # compiles the numba module or derives in a fresh process
def test_committed_kr500_code_regenerates_byte_for_byte(tmp_path):
    committed = REPO / "generated" / "kr500_2mt"
    names = ["kr500_2mt_model.c", "kr500_2mt_model.h", "kr500_2mt_model.py"]
    exe = Path(sys.executable).with_name("fswgen")
    subprocess.run([str(exe), "emit", "--out", str(tmp_path)], check=True, capture_output=True, cwd=tmp_path)
    for fname in names:
        assert (tmp_path / fname).read_bytes() == (committed / fname).read_bytes(), fname


@pytest.mark.slow  # compiles the numba module or derives in a fresh process
def test_emit_from_the_committed_simplified_model_gives_the_same_code(tmp_path):
    committed = REPO / "generated" / "kr500_2mt"
    exe = Path(sys.executable).with_name("fswgen")
    subprocess.run(
        [str(exe), "emit", "--from", str(committed / "simplified.json"), "--out", str(tmp_path), "--lang", "c"],
        check=True,
        capture_output=True,
        cwd=tmp_path,
    )
    assert (tmp_path / "kr500_2mt_model.c").read_bytes() == (committed / "kr500_2mt_model.c").read_bytes()
    assert not (tmp_path / "kr500_2mt_model.py").exists()


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--lang", "fortran"], "--lang: unknown language 'fortran'"),
        (["--from", "nope.json"], "nope.json: no such file"),
        (["--from", "SIMPLIFIED", "--kt", "0.1"], "either --from or"),
        (["-r", "PUMA", "--from", "SIMPLIFIED"], "made from another robot file"),
    ],
)
def test_emit_bad_input(tmp_path, capsys, monkeypatch, args, words):
    from fswgen.cli import main
    from fswgen.robot.robot_file import bundled_robot_path

    monkeypatch.chdir(tmp_path)
    args = [
        str(REPO / "generated/kr500_2mt/simplified.json")
        if a == "SIMPLIFIED"
        else str(bundled_robot_path("puma560"))
        if a == "PUMA"
        else a
        for a in args
    ]
    with pytest.raises(SystemExit) as exc:
        main(["emit", "--out", str(tmp_path / "o"), *args])
    err = [line for line in capsys.readouterr().err.splitlines() if not line.startswith("warning: ")]
    assert exc.value.code == 2 and len(err) == 1 and err[0].startswith("fswgen: error: ") and words in err[0], err
    assert not (tmp_path / "o").exists()  # checked before any work: nothing derived, nothing written


class _ObserverState(ctypes.Structure):
    _fields_ = [
        ("z1", ctypes.c_double * 6),
        ("z2", ctypes.c_double * 6),
        ("z3", ctypes.c_double * 6),
        ("l1", ctypes.c_double),
        ("l2", ctypes.c_double),
        ("l3", ctypes.c_double),
        ("period", ctypes.c_double),
    ]


@pytest.mark.slow  # compiles the numba module or derives in a fresh process
def test_emitted_observer_matches_the_python_observer(robots, emitted):
    """C observer_step and numba observer_step equal one step of fswgen.observer.DeflectionObserver."""
    from fswgen.observer import DeflectionObserver

    robots["kr500_2mt"]
    _, result, lib, module = emitted["kr500_2mt"]
    simplified = simplified_numeric(result)
    rng = np.random.default_rng(11)
    theta0 = np.radians([0, -60, 100, 0, 50, 0])
    python = DeflectionObserver(simplified, theta0, period=0.0012, bandwidth=60.0)
    state = _ObserverState()
    ptr = ctypes.POINTER(ctypes.c_double)
    lib.kr500_2mt_observer_init(
        ctypes.byref(state), theta0.ctypes.data_as(ptr), ctypes.c_double(60.0), ctypes.c_double(0.0012)
    )
    nb = module.observer_init(theta0, 60.0, 0.0012)
    t, theta, current = 0.0, theta0.copy(), rng.normal(size=6)
    python.update(t, theta, current)
    for _ in range(40):
        new_theta = theta + rng.normal(size=6) * 1e-4
        new_current = current + rng.normal(size=6)
        rate = (new_theta - theta) / 0.0012
        lib.kr500_2mt_observer_step(
            ctypes.byref(state), theta.ctypes.data_as(ptr), rate.ctypes.data_as(ptr), current.ctypes.data_as(ptr)
        )
        module.observer_step(nb, theta, rate, current)
        t += 0.0012
        python.update(t, new_theta, new_current)  # one Euler step with (theta, rate, current)
        theta, current = new_theta, new_current
        for c_part, nb_part, py in (
            (state.z1, nb[:6], python.z1),
            (state.z2, nb[6:12], python.z2),
            (state.z3, nb[12:18], python.z3),
        ):
            scale = max(np.abs(py).max(), 1e-3)
            np.testing.assert_allclose(np.array(c_part), py, rtol=0, atol=1e-9 * scale)
            np.testing.assert_allclose(nb_part, py, rtol=0, atol=1e-9 * scale)


def test_emit_exact_only_runs_no_simplification(tmp_path, capsys, monkeypatch):
    """--exact-only: the exact functions alone (the observer on M, H), compiling cleanly; with a
    simplification setting it is refused before any work."""
    from fswgen.cli import main
    from fswgen.robot.robot_file import bundled_robot_path

    monkeypatch.chdir(tmp_path)
    kr500 = str(bundled_robot_path("kr500_2mt"))
    with pytest.raises(SystemExit) as exc:
        main(["emit", "-r", kr500, "--exact-only", "--kt", "0.1", "--out", "o"])
    assert exc.value.code == 2 and "--exact-only" in capsys.readouterr().err and not (tmp_path / "o").exists()
    (tmp_path / "o").mkdir()
    shutil.copy(REPO / "generated" / "kr500_2mt" / "model.json", tmp_path / "o")  # the committed model: no derivation
    with pytest.raises(SystemExit) as exc:
        main(["emit", "-r", kr500, "--exact-only", "--lang", "c", "--out", "o"])
    assert exc.value.code == 0
    header = (tmp_path / "o" / "kr500_2mt_model.h").read_text()
    source = (tmp_path / "o" / "kr500_2mt_model.c").read_text()
    assert "kr500_2mt_M(" in header and "_Ms(" not in header and "_Hs(" not in source
    assert "kr500_2mt_M(obs->z1, M);" in source  # the observer runs on the exact model
    assert "Simplification:" not in header
    subprocess.run(
        ["gcc", *FLAGS, "-c", "-o", str(tmp_path / "m.o"), str(tmp_path / "o" / "kr500_2mt_model.c")], check=True
    )


@pytest.mark.slow  # configures and builds with CMake
@pytest.mark.skipif(shutil.which("cmake") is None or shutil.which("g++") is None, reason="needs cmake and g++")
def test_emitted_cmake_library_links_into_a_cpp_program(tmp_path, capsys, monkeypatch):
    """emit --cmake: the CMakeLists.txt builds the C as a static library, and a C++ program that
    includes the header (extern "C") links against it and gets the same M as the numba module."""
    from fswgen.cli import main
    from fswgen.robot.robot_file import bundled_robot_path

    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as exc:
        main(["emit", "-r", str(bundled_robot_path("scara_rrpr")), "--cmake", "--out", "gen", "--quiet"])
    assert exc.value.code == 0
    (tmp_path / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.10)\nproject(user LANGUAGES C CXX)\nadd_subdirectory(gen)\n"
        "add_executable(user main.cpp)\ntarget_link_libraries(user PRIVATE scara_rrpr_model)\n"
    )
    (tmp_path / "main.cpp").write_text(
        '#include <cstdio>\n#include "scara_rrpr_model.h"\nint main() {\n'
        "    const double q[4] = {0.3, -0.7, 0.1, 0.2};\n    double M[16];\n"
        '    scara_rrpr_M(q, M);\n    for (double m : M) std::printf("%.17g\\n", m);\n}\n'
    )
    build = tmp_path / "build"
    subprocess.run(["cmake", "-S", str(tmp_path), "-B", str(build)], check=True, capture_output=True)
    subprocess.run(["cmake", "--build", str(build)], check=True, capture_output=True)
    printed = subprocess.run([str(build / "user")], check=True, capture_output=True, text=True).stdout.split()
    module = import_generated(tmp_path / "gen" / "scara_rrpr_model.py", "scara_rrpr_model_cmake")
    expected = module.M(np.array([0.3, -0.7, 0.1, 0.2])).ravel()
    np.testing.assert_allclose([float(v) for v in printed], expected, rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("name", ROBOTS)
def test_c_tool_pose_and_jacobian_match_pinocchio(robots, emitted, name):
    """<p>_DGM(q, T) and <p>_J(q, J): the tool's 4x4 transform and its geometric Jacobian (rows
    [v; w] of the tool origin in frame 0) equal Pinocchio's oMf and LOCAL_WORLD_ALIGNED Jacobian."""
    robot = robots[name]
    _, _, lib, _ = emitted[name]
    model, ids = pinocchio_model(robot)
    data = model.createData()
    tool = ids[robot.tool_frame]
    for q in random_states(robot, 100, 11):
        pin.framesForwardKinematics(model, data, q)
        T = _call(lib, name, "DGM", q, size=16).reshape(4, 4)
        np.testing.assert_allclose(T, data.oMf[tool].homogeneous, atol=1e-12)
        J = _call(lib, name, "J", q, size=6 * robot.n).reshape(6, robot.n)
        ref = pin.computeFrameJacobian(model, data, q, tool, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(J, ref, atol=1e-11)


def _call_fd(lib, name, q, qd, tau):
    fn = getattr(lib, f"{name}_FD")
    fn.restype = None
    out = np.zeros(q.size)
    pointer = ctypes.POINTER(ctypes.c_double)
    fn(
        *(np.ascontiguousarray(a, dtype=float).ctypes.data_as(pointer) for a in (q, qd, tau)),
        out.ctypes.data_as(pointer),
    )
    return out


@pytest.mark.slow  # compiles the numba FD
@pytest.mark.parametrize("name", ROBOTS)
def test_c_forward_dynamics_matches_pinocchio_aba(robots, models, emitted, name):
    """<p>_FD(q, qd, tau, qdd) = M^-1 (tau - H - Ffr - Textra): Pinocchio's articulated-body
    algorithm on tau - Ffr(qd) - Textra(q) gives the same qdd; FD then T returns tau (identity);
    the numba FD equals the C one."""
    robot = robots[name]
    _, _, lib, module = emitted[name]
    model, _ = pinocchio_model(robot)
    data = model.createData()
    numeric = NumericModel(models[name])
    rng = np.random.default_rng(12)
    for q, qd in zip(random_states(robot, 60, 13), random_rates(robot, 60, 14), strict=True):
        tau = rng.normal(size=robot.n) * 100.0
        qdd = _call_fd(lib, name, q, qd, tau)
        ref = pin.aba(model, data, q, qd, tau - numeric.friction(qd) - numeric.extra_torques(q))
        np.testing.assert_allclose(qdd, ref, rtol=1e-8, atol=1e-8 * max(1.0, np.abs(ref).max()))
        back = _call(lib, name, "T", q, qd, qdd, size=robot.n) + numeric.extra_torques(q)
        np.testing.assert_allclose(back, tau, rtol=1e-9, atol=1e-9 * np.abs(tau).max())
        np.testing.assert_allclose(module.FD(q, qd, tau), qdd, rtol=1e-10, atol=1e-10 * max(1.0, np.abs(qdd).max()))


@pytest.fixture(scope="module")
def panda(tmp_path_factory):
    """The Panda (7 axes, from example-robot-data's URDF): its model, simplified at kt 5 %, kp 1 %."""
    from fswgen.dynamics.model import derive_model

    robot = panda_robot(tmp_path_factory.mktemp("panda"))
    model = derive_model(robot)
    return model, simplify(model, box_from_limits(robot), Settings())


@pytest.mark.slow
def test_a_7_axis_wrist_is_no_worse_in_the_recursive_form(panda):
    """Step 4 on the Panda, whose wrist components' interval norms are far above the values they
    take: every component of the emitted Ms, Hs, Ts is no worse than the harmonic simplification's
    (criterion (c); with (b) alone, H7 had 100 % against the harmonic form's 50 %). The exact
    values are Pinocchio's crba and rnea."""
    from fswgen.simplify.accuracy import ModelPair

    model, result = panda
    assert set(result.recursive) == {"M", "H", "T"}
    q, qd, qdd = result.box.sample(1000, 11)
    pair = ModelPair(result)
    report = pair.errors(q, qd, qdd)
    pmodel, _ = pinocchio_model(model.robot)
    data = pmodel.createData()
    H = pair.full.bias(q[:50], qd[:50])  # the error analysis' exact model is Pinocchio's
    for x, v, h in zip(q[:50], qd[:50], H, strict=True):
        np.testing.assert_allclose(h, pin.rnea(pmodel, data, x, v, 0 * v), rtol=0, atol=1e-9 * np.abs(h).max())
    _assert_no_worse_than_the_harmonic_form(result, report, q, qd, qdd)


@pytest.mark.slow
def test_a_7_axis_emission_skips_only_harmonic_sums_that_cost_more(panda):
    """The Panda (7 axes, from example-robot-data's URDF): where the emitted header says the
    simplified model's harmonic sums were not built (the lower bound of their cost exceeds step 4's
    pruned recursion), building them anyway confirms the recursion is the cheaper form (the bound
    is a lower bound: tests/test_graph.py); at least one such function exists. At kt 2 %: Hs and Ts
    then have longer sums than at 5 %, whose sums are all built."""
    from fswgen.dynamics.graph import cost
    from fswgen.dynamics.harmonic_graph import cheapest_costs, harmonic_functions

    model, _ = panda
    result = simplify(model, box_from_limits(model.robot), Settings(kt=0.02))
    emitted = emit_model(model, result)
    skipped = [c for c in emitted.choices if c.endswith("(not built)") and "step 4" in c]
    assert skipped
    functions = {f.name: f for f, _, _ in emitted.functions}
    for choice in skipped:
        name = choice.split(":")[0]
        key = name.removesuffix("s")
        shared = harmonic_functions(result.simplified, "s", result.kw_removed, "simplified", keys=(key,))
        direct = harmonic_functions(result.simplified, "s", None, "simplified", direct=True, keys=(key,))
        assert cheapest_costs(shared, direct)[key] > cost(functions[name]), choice
