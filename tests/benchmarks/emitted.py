"""Benchmarks of the emitted code (make bench): ns per call and callgrind instruction counts.

Everything is measured in this run: the C exact M+H and simplified Ms+Hs (gcc -O2, a timing
loop over 1000 precomputed states), the numba versions inside a compiled loop, and Pinocchio's
crba + nonLinearEffects. Pinocchio is measured from C++ when its headers and Eigen's
(cmeel-eigen) are available, else through its Python API, which the output then says.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
from simulation import observer_ns

from fswgen.emit.modules import import_generated

DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "kr500_2mt_model.h"
#define STATES 1000
static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}
int main(int argc, char **argv) {
    int mode = argc > 1 ? atoi(argv[1]) : -1;   /* -1 timing; 0 baseline, 1 exact, 2 simplified (callgrind) */
    int reps = argc > 2 ? atoi(argv[2]) : 200;
    static double q[STATES][6], qd[STATES][6];
    double M[36], H[6], acc = 0.0;
    for (int k = 0; k < STATES; ++k)
        for (int j = 0; j < 6; ++j) { q[k][j] = 2.0 * sin(1.3 * k + 0.7 * j); qd[k][j] = cos(0.9 * k * (j + 1)); }
    if (mode >= 0) {
        for (int r = 0; r < reps; ++r)
            for (int k = 0; k < STATES; ++k) {
                if (mode == 1) { kr500_2mt_M(q[k], M); kr500_2mt_H(q[k], qd[k], H); acc += M[7] + H[2]; }
                else if (mode == 2) { kr500_2mt_Ms(q[k], M); kr500_2mt_Hs(q[k], qd[k], H); acc += M[7] + H[2]; }
                else { acc += q[k][1] + qd[k][2]; }
            }
        printf("%g\n", acc);
        return 0;
    }
    double best[8] = {1e30, 1e30, 1e30, 1e30, 1e30, 1e30, 1e30, 1e30}, T[6], K[18], J[6];
    const double F[6] = {10, -20, 9000, 1, 2, 3};
    for (int trial = 0; trial < 5; ++trial) {
        double t0 = now();
        for (int r = 0; r < reps; ++r)
            for (int k = 0; k < STATES; ++k) {
                kr500_2mt_M(q[k], M); kr500_2mt_H(q[k], qd[k], H); acc += M[7] + H[2];
            }
        double t1 = now();
        for (int r = 0; r < reps; ++r)
            for (int k = 0; k < STATES; ++k) {
                kr500_2mt_Ms(q[k], M); kr500_2mt_Hs(q[k], qd[k], H); acc += M[7] + H[2];
            }
        double t2 = now();
        for (int r = 0; r < reps; ++r)
            for (int k = 0; k < STATES; ++k) { kr500_2mt_T(q[k], qd[k], qd[STATES - 1 - k], T); acc += T[1]; }
        double t3 = now();
        for (int r = 0; r < reps; ++r)
            for (int k = 0; k < STATES; ++k) { kr500_2mt_Ts(q[k], qd[k], qd[STATES - 1 - k], T); acc += T[1]; }
        double t4 = now();
        for (int r = 0; r < reps; ++r)
            for (int k = 0; k < STATES; ++k) {
                kr500_2mt_kinematics(q[k], K); kr500_2mt_M_k(K, M); kr500_2mt_H_k(K, qd[k], H); acc += M[7] + H[2];
            }
        double t5 = now();
        for (int r = 0; r < reps; ++r)
            for (int k = 0; k < STATES; ++k) {
                kr500_2mt_kinematics(q[k], K); kr500_2mt_Ms_k(K, M); kr500_2mt_Hs_k(K, qd[k], H); acc += M[7] + H[2];
            }
        double t6 = now();
        for (int r = 0; r < reps; ++r)
            for (int k = 0; k < STATES; ++k) {
                kr500_2mt_M(q[k], M); kr500_2mt_H(q[k], qd[k], H); kr500_2mt_T(q[k], qd[k], qd[STATES - 1 - k], T);
                kr500_2mt_JtF(q[k], F, J); acc += M[7] + H[2] + T[1] + J[3];
            }
        double t7 = now();
        for (int r = 0; r < reps; ++r)
            for (int k = 0; k < STATES; ++k) {
                kr500_2mt_kinematics(q[k], K); kr500_2mt_M_k(K, M); kr500_2mt_H_k(K, qd[k], H);
                kr500_2mt_T_k(K, qd[k], qd[STATES - 1 - k], T); kr500_2mt_JtF_k(K, F, J);
                acc += M[7] + H[2] + T[1] + J[3];
            }
        double t8 = now();
        if (t5 - t4 < best[4]) best[4] = t5 - t4;
        if (t6 - t5 < best[5]) best[5] = t6 - t5;
        if (t7 - t6 < best[6]) best[6] = t7 - t6;
        if (t8 - t7 < best[7]) best[7] = t8 - t7;
        if (t1 - t0 < best[0]) best[0] = t1 - t0;
        if (t2 - t1 < best[1]) best[1] = t2 - t1;
        if (t3 - t2 < best[2]) best[2] = t3 - t2;
        if (t4 - t3 < best[3]) best[3] = t4 - t3;
    }
    const char *labels[8] = {"exact", "simplified", "T", "Ts", "exact_k", "simplified_k", "cycle", "cycle_k"};
    for (int i = 0; i < 8; ++i) printf("%s %.3f\n", labels[i], 1e9 * best[i] / (reps * STATES));
    printf("checksum %g\n", acc);
    return 0;
}
"""

PIN_DRIVER = r"""
#include <chrono>
#include <cmath>
#include <cstdio>
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
using namespace pinocchio;
int main() {
    Model model;
    model.gravity.linear() << %(gravity)s;
    JointIndex parent = 0;
%(joints)s
    Data data(model);
    const int states = 1000, reps = 200;
    std::vector<Eigen::VectorXd> q(states, Eigen::VectorXd(6)), v(states, Eigen::VectorXd(6));
    for (int k = 0; k < states; ++k)
        for (int j = 0; j < 6; ++j) {
            q[k][j] = 2.0 * std::sin(1.3 * k + 0.7 * j);
            v[k][j] = std::cos(0.9 * k * (j + 1));
        }
    double best = 1e30, acc = 0.0;
    for (int trial = 0; trial < 5; ++trial) {
        auto t0 = std::chrono::steady_clock::now();
        for (int r = 0; r < reps; ++r)
            for (int k = 0; k < states; ++k) {
                crba(model, data, q[k]);
                nonLinearEffects(model, data, q[k], v[k]);
                acc += data.M(1, 1) + data.nle[2];
            }
        double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (t < best) best = t;
    }
    std::printf("pinocchio %%.3f\nchecksum %%g\n", 1e9 * best / (reps * states), acc);
    return 0;
}
"""


def _pinocchio_cpp(robot) -> str:
    from pinocchio_reference import pinocchio_model

    model, _ = pinocchio_model(robot, with_armature=False)
    lines = []
    for jid in range(1, model.njoints):
        placement = model.jointPlacements[jid]
        R, p = placement.rotation, placement.translation
        joint = model.joints[jid]
        axis = joint.extract().axis if hasattr(joint.extract(), "axis") else np.array([0, 0, 1.0])
        inertia = model.inertias[jid]
        I = inertia.inertia
        fmt = lambda a: ", ".join(f"{x:.17g}" for x in np.asarray(a).ravel())  # noqa: E731
        lines.append(f"    {{ Eigen::Matrix3d R; R << {fmt(R)}; Eigen::Vector3d p; p << {fmt(p)};")
        lines.append(f"      Eigen::Vector3d axis; axis << {fmt(axis)};")
        lines.append(
            f'      JointIndex id = model.addJoint(parent, JointModelRevoluteUnaligned(axis), SE3(R, p), "j{jid}");'
        )
        lines.append(f"      Eigen::Matrix3d I; I << {fmt(I)}; Eigen::Vector3d c; c << {fmt(inertia.lever)};")
        lines.append(
            f"      model.appendBodyToJoint(id, Inertia({inertia.mass:.17g}, c, I), SE3::Identity()); parent = id; }}"
        )
    g = robot.gravity
    return PIN_DRIVER % {"gravity": f"{g[0]:.17g}, {g[1]:.17g}, {g[2]:.17g}", "joints": "\n".join(lines)}


TIMING_PROLOGUE = r"""
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <time.h>
%(prototypes)s
#define STATES 1000
static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}
"""
"""The start of the timing drivers: headers, the prototypes (%(prototypes)s) and a clock."""

TRIG_DRIVER = (
    TIMING_PROLOGUE
    + r"""int main(void) {
    static double q[STATES][6];
    double out[1], acc = 0.0;
    for (int k = 0; k < STATES; ++k)
        for (int j = 0; j < 6; ++j) q[k][j] = 2.0 * sin(1.3 * k + 0.7 * j);
    for (int c = 0; c < 2; ++c) {
        double best = 1e30;
        for (int trial = 0; trial < 5; ++trial) {
            double t0 = now();
            for (int r = 0; r < 100; ++r)
                for (int k = 0; k < STATES; ++k) {
                    if (c == 0) trig_exact(q[k], out); else trig_simplified(q[k], out);
                    acc += out[0];
                }
            double t = now() - t0;
            if (t < best) best = t;
        }
        printf("%%s %%.3f\n", c == 0 ? "exact" : "simplified", 1e9 * best / (100 * STATES));
    }
    printf("checksum %%g\n", acc);
    return 0;
}
"""
)


def _trig_ns(functions: dict, folder: Path) -> dict[str, float]:
    """ns per call of the trigonometric calls alone that the exact M + H and the simplified Ms + Hs
    make (each function computes its own cos/sin of the joints it reads): the part of their time
    that no pruning of the arithmetic removes."""
    source, protos = ["#include <math.h>"], []
    for label, names in (("exact", ("M", "H")), ("simplified", ("Ms", "Hs"))):
        lines = [f"void trig_{label}(const double q[], double out[]) {{", "    double acc = 0.0;"]
        for name in names:
            f = functions[name]
            inputs = {op.target.index: op.args for op in f.ops if op.kind == "input"}
            lines += [
                f"    acc += {op.kind}(q[{inputs[op.args[0].index][1]}]);" for op in f.ops if op.kind in ("cos", "sin")
            ]
        lines += ["    out[0] = acc;", "}"]
        source.append("\n".join(lines))
        protos.append(f"void trig_{label}(const double q[], double out[]);")
    (folder / "trig.c").write_text("\n\n".join(source) + "\n")
    (folder / "tdriver.c").write_text(TRIG_DRIVER % {"prototypes": "\n".join(protos)})
    exe = folder / "tdriver"
    subprocess.run(
        ["gcc", "-std=c99", "-O2", str(folder / "tdriver.c"), str(folder / "trig.c"), "-o", str(exe), "-lm"], check=True
    )
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split("\n")
    return {line.split()[0]: float(line.split()[1]) for line in out if line and not line.startswith("checksum")}


SHAPES_DRIVER = (
    TIMING_PROLOGUE
    + r"""typedef void (*mfun)(const double *, double *);
typedef void (*hfun)(const double *, const double *, double *);
typedef void (*tfun)(const double *, const double *, const double *, double *);
int main(void) {
    static double q[STATES][6], qd[STATES][6];
    double M[36], H[6], T[6], acc = 0.0;
    mfun ms[] = {%(ms)s};
    hfun hs[] = {%(hs)s};
    tfun ts[] = {%(ts)s};
    const char *names[] = {%(names)s};
    for (int k = 0; k < STATES; ++k)
        for (int j = 0; j < 6; ++j) { q[k][j] = 2.0 * sin(1.3 * k + 0.7 * j); qd[k][j] = cos(0.9 * k * (j + 1)); }
    for (int c = 0; c < %(count)d; ++c) {
        double best_mh = 1e30, best_t = 1e30;
        for (int trial = 0; trial < 5; ++trial) {
            double t0 = now();
            for (int r = 0; r < 100; ++r)
                for (int k = 0; k < STATES; ++k) { ms[c](q[k], M); hs[c](q[k], qd[k], H); acc += M[7] + H[2]; }
            double t1 = now();
            for (int r = 0; r < 100 && ts[c]; ++r)
                for (int k = 0; k < STATES; ++k) { ts[c](q[k], qd[k], qd[STATES - 1 - k], T); acc += T[1]; }
            double t2 = now();
            if (t1 - t0 < best_mh) best_mh = t1 - t0;
            if (t2 - t1 < best_t) best_t = t2 - t1;
        }
        printf("%%s %%.3f %%.3f\n", names[c], 1e9 * best_mh / (100 * STATES), 1e9 * best_t / (100 * STATES));
    }
    printf("checksum %%g\n", acc);
    return 0;
}
"""
)
"""A timing loop per code shape: M + H (and T where the shape has one; 0 in ``ts`` where not) over
1000 states, the best of 5 trials: one line "<label> <ns M+H> <ns T>" per shape."""


def _time_shapes(sets: dict[str, dict], n: int, folder: Path) -> dict[str, tuple[float, float | None]]:
    """C ns per call of each labelled set of functions ({"M": …, "H": …, optionally "T": …}),
    compiled together (gcc -O2) and timed in one run: {label: (M + H, T or None)}."""
    from fswgen.emit.printers import c_function, c_prototype
    from fswgen.emit.program import PARAMS

    defs, protos = [], []
    for label, functions in sets.items():
        for key, f in functions.items():
            defs.append(c_function(f, label, PARAMS[key], n, n * n if key == "M" else n))
            protos.append(c_prototype(f, label, PARAMS[key]))
    (folder / "shapes.c").write_text("#include <math.h>\n\n" + "\n\n".join(defs) + "\n")

    def pointers(key: str) -> str:
        return ", ".join(f"{label}_{fs[key].name}" if key in fs else "0" for label, fs in sets.items())

    (folder / "sdriver.c").write_text(
        SHAPES_DRIVER
        % {
            "prototypes": "\n".join(protos),
            "ms": pointers("M"),
            "hs": pointers("H"),
            "ts": pointers("T"),
            "names": ", ".join(f'"{x}"' for x in sets),
            "count": len(sets),
        }
    )
    exe = folder / "sdriver"
    subprocess.run(
        ["gcc", "-std=c99", "-O2", str(folder / "sdriver.c"), str(folder / "shapes.c"), "-o", str(exe), "-lm"],
        check=True,
    )
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.splitlines()
    times = {}
    for line in out:
        label, *values = line.split()
        if label in sets:
            times[label] = (float(values[0]), float(values[1]) if "T" in sets[label] else None)
    return times


def _time_candidates(model, result, folder: Path) -> dict[str, float]:
    """ns per M+H call of every code shape (exact recursive / harmonic, simplified shared / direct)."""
    from fswgen.emit.program import candidate_functions

    functions = candidate_functions(model, result)
    labels = ["rec", "harm", "shared", "direct", "step4"]
    sets = {label: {key: functions[f"{key}_{label}"] for key in ("M", "H")} for label in labels}
    return {label: mh for label, (mh, _) in _time_shapes(sets, model.n, folder).items()}


def _callgrind(exe: Path, mode: int, calls: int) -> int | None:
    if shutil.which("valgrind") is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run(
            ["valgrind", "--tool=callgrind", f"--callgrind-out-file={tmp}/cg.out", str(exe), str(mode), str(calls)],
            capture_output=True,
            text=True,
        )
        match = re.search(r"Collected\s*:\s*(\d+)", out.stderr)
        return int(match.group(1)) if match else None


SIMPLIFIED_GOAL = 0.5
"""The simplified code's cost against the exact code's at kt 5 %, kp 1 % (issue: at most 0.5x)."""


def bench_emitted() -> None:
    from fswgen.dynamics.model import derive_model
    from fswgen.emit.program import c_files, emit_model, numba_file
    from fswgen.robot.robot_file import bundled_robot_path, load_robot
    from fswgen.simplify.box import box_from_limits
    from fswgen.simplify.steps import Settings, simplify

    robot = load_robot(bundled_robot_path())
    model = derive_model(robot)
    result = simplify(model, box_from_limits(robot), Settings(0.05, 0.01, 0.0, "max"))
    code = emit_model(model, result)
    counts = {f.name: f.counts() for f, _, _ in code.functions}
    ops = {k: counts[k]["adds"] + counts[k]["multiplies"] for k in ("M", "H", "T", "Ms", "Hs", "Ts")}
    print(
        f"emitted operation counts (adds + multiplies): M {ops['M']}, H {ops['H']} (openSYMORO: 392, 516), "
        f"T {ops['T']}; Ms {ops['Ms']}, Hs {ops['Hs']}, Ts {ops['Ts']}"
    )
    print("emitted forms: " + "; ".join(line for line in code.choices if line[:3] in ("Ms:", "Hs:", "Ts:")))
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        for name, text in {**c_files(model, result, code), **numba_file(model, result, code)}.items():
            (folder / name).write_text(text)
        (folder / "driver.c").write_text(DRIVER)
        exe = folder / "driver"
        subprocess.run(
            [
                "gcc",
                "-std=c99",
                "-O2",
                "-I",
                tmp,
                str(folder / "driver.c"),
                str(folder / "kr500_2mt_model.c"),
                "-o",
                str(exe),
                "-lm",
            ],
            check=True,
        )
        timing = dict(
            line.split()
            for line in subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.splitlines()
        )
        exact, simplified = float(timing["exact"]), float(timing["simplified"])
        shared = {key: float(timing[key]) for key in ("exact_k", "simplified_k", "cycle", "cycle_k")}
        t_exact, t_simplified = float(timing["T"]), float(timing["Ts"])
        (folder / "observer_exact").mkdir()
        (folder / "observer_simplified").mkdir()
        obs_exact = observer_ns(model, None, folder / "observer_exact")[0]
        obs_simplified = observer_ns(model, result, folder / "observer_simplified")[0]
        trig = _trig_ns({f.name: f for f, _, _ in code.functions}, folder)
        calls = 2000
        base = _callgrind(exe, 0, 2)
        ir = {m: _callgrind(exe, m, 2) for m in (1, 2)}
        module = import_generated(folder / "kr500_2mt_model.py", "kr500_2mt_model_bench")
        rng = np.random.default_rng(0)
        Q, QD = rng.uniform(-2, 2, (20000, 6)), rng.uniform(-1, 1, (20000, 6))
        (
            module.M_batch(Q[:10]),
            module.H_batch(Q[:10], QD[:10]),
            module.Ms_batch(Q[:10]),
            module.Hs_batch(Q[:10], QD[:10]),
        )
        nb = {}
        for key, fm, fh in (
            ("exact", module.M_batch, module.H_batch),
            ("simplified", module.Ms_batch, module.Hs_batch),
        ):
            best = 1e30
            for _ in range(3):
                t0 = time.perf_counter()
                fm(Q)
                fh(Q, QD)
                best = min(best, time.perf_counter() - t0)
            nb[key] = 1e9 * best / len(Q)
        pin_ns, pin_how = _pinocchio_ns(robot, folder)
        shapes = _time_candidates(model, result, folder)
    print(
        f"C (gcc -O2), ns per call: exact M+H {exact:.1f}, simplified Ms+Hs {simplified:.1f}; "
        f"ratio simplified/exact {simplified / exact:.2f}"
    )
    if base is not None and all(ir.values()):
        per = {m: (ir[m] - base) / calls for m in ir}
        print(
            f"callgrind instructions per call: exact M+H {per[1]:.0f}, simplified Ms+Hs {per[2]:.0f}; "
            f"ratio {per[2] / per[1]:.2f}"
        )
    else:
        print("callgrind: valgrind not available, instruction counts skipped")
    print(
        "code shapes, C ns per M+H call: exact recursive (emitted) {rec:.1f}, exact harmonic sums {harm:.1f}; "
        "simplified: harmonic shared products {shared:.1f}, harmonic direct cos calls {direct:.1f}, step 4's "
        "recursive form {step4:.1f}".format(**shapes)
    )
    print(
        f"numba in a compiled loop, ns per state: exact M+H {nb['exact']:.1f}, simplified Ms+Hs {nb['simplified']:.1f}"
    )
    print(
        f"Pinocchio crba + nonLinearEffects ({pin_how}): {pin_ns:.1f} ns per call; ratio C exact / Pinocchio "
        f"{exact / pin_ns:.2f}"
    )
    mh = (ops["Ms"] + ops["Hs"]) / (ops["M"] + ops["H"])
    print(
        f"C (gcc -O2), ns per call: exact T {t_exact:.1f}, simplified Ts {t_simplified:.1f}, ratio "
        f"{t_simplified / t_exact:.2f}; observer step on M, H {obs_exact:.1f}, on Ms, Hs {obs_simplified:.1f}, "
        f"ratio {obs_simplified / obs_exact:.2f}"
    )
    rest = {"exact": exact - trig["exact"], "simplified": simplified - trig["simplified"]}
    print(
        f"of which the trigonometric calls alone, ns per call: exact M+H {trig['exact']:.1f}, simplified Ms+Hs "
        f"{trig['simplified']:.1f}; the rest (arithmetic): exact {rest['exact']:.1f}, simplified "
        f"{rest['simplified']:.1f}, ratio {rest['simplified'] / rest['exact']:.2f}"
    )
    print(
        f"with one shared kinematics step (kinematics + M_k + H_k), ns per cycle: exact {shared['exact_k']:.1f}, "
        f"simplified {shared['simplified_k']:.1f}, ratio {shared['simplified_k'] / shared['exact_k']:.2f}; "
        f"a control cycle's M, H, T, JtF: self-contained {shared['cycle']:.1f}, on one kinematics step "
        f"{shared['cycle_k']:.1f}, ratio {shared['cycle_k'] / shared['cycle']:.2f}"
    )
    goals = {
        "Ms+Hs ops": mh,
        "Ms+Hs ns": simplified / exact,
        "Ts ops": ops["Ts"] / ops["T"],
        "Ts ns": t_simplified / t_exact,
        "observer ns": obs_simplified / obs_exact,
    }
    print(
        f"simplified / exact (goal <= {SIMPLIFIED_GOAL:g}): "
        + ", ".join(f"{k} {v:.2f} ({'met' if v <= SIMPLIFIED_GOAL else 'NOT met'})" for k, v in goals.items())
    )


def _pinocchio_ns(robot, folder: Path) -> tuple[float, str]:
    import pinocchio as pin

    prefix = Path(pin.__file__).resolve().parents[4]  # .../cmeel.prefix/lib/python3.X/site-packages/pinocchio
    eigen = prefix / "include" / "eigen3"
    if (prefix / "include" / "pinocchio").exists() and eigen.exists() and shutil.which("g++"):
        source = folder / "pin.cpp"
        source.write_text(_pinocchio_cpp(robot))
        exe = folder / "pin"
        build = subprocess.run(
            [
                "g++",
                "-O2",
                "-DNDEBUG",
                "-std=c++17",
                "-I",
                str(prefix / "include"),
                "-I",
                str(eigen),
                str(source),
                "-o",
                str(exe),
                "-L",
                str(prefix / "lib"),
                "-lpinocchio_default",
                f"-Wl,-rpath,{prefix / 'lib'}",
            ],
            capture_output=True,
            text=True,
        )
        if build.returncode == 0:
            out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
            return float(out.split()[1]), "C++ harness against the pin wheel's headers"
        reason = "the C++ harness did not compile against the pin wheel's headers (boost.variant errors)"
    else:
        reason = "no Pinocchio/Eigen headers (cmeel-eigen) for a C++ harness"
    from pinocchio_reference import pinocchio_model

    model, _ = pinocchio_model(robot, with_armature=False)
    data = model.createData()
    rng = np.random.default_rng(1)
    Q, V = rng.uniform(-2, 2, (5000, 6)), rng.uniform(-1, 1, (5000, 6))
    best = 1e30
    for _ in range(3):
        t0 = time.perf_counter()
        for q, v in zip(Q, V, strict=True):
            pin.crba(model, data, q)
            pin.nonLinearEffects(model, data, q, v)
        best = min(best, time.perf_counter() - t0)
    return 1e9 * best / len(Q), f"Python API, including the Python call overhead: {reason}"


FRONTIER_KT = (0.03, 0.05, 0.07, 0.10)
"""The kt of the frontier: the emitted code's cost against its error (kp 1 %)."""
FRONTIER_STATES, FRONTIER_SEED = 20_000, 11


def bench_frontier() -> None:
    """Issue #17's goal against kt: the emitted Ms + Hs and Ts (step 4 where chosen) of the KR500 at
    kt 3–10 %, kp 1 %: adds + multiplies and C ns per call as ratios to the exact code, beside the
    global RMS errors of the emitted form and of the harmonic simplification on the same states.
    Where the ratio crosses 0.5 and what error it costs there is the measurement behind the README's
    statement that the goal is not reached at kt 5 %."""
    from fswgen.dynamics.model import derive_model
    from fswgen.emit.program import emit_model
    from fswgen.robot.robot_file import bundled_robot_path, load_robot
    from fswgen.simplify.accuracy import ModelPair
    from fswgen.simplify.box import box_from_limits
    from fswgen.simplify.steps import Settings, simplify

    robot = load_robot(bundled_robot_path())
    model = derive_model(robot)
    box = box_from_limits(robot)
    states = box.sample(FRONTIER_STATES, FRONTIER_SEED)
    sets: dict[str, dict] = {}
    rows = []
    for kt in FRONTIER_KT:
        result = simplify(model, box, Settings(kt, 0.01, 0.0, "max"))
        emitted = {f.name: f for f, _, _ in emit_model(model, result).functions}
        harmonic = simplify(model, box, Settings(kt, 0.01, 0.0, "max", "harmonic"))
        if not sets:
            sets["exact"] = {key: emitted[key] for key in ("M", "H", "T")}
        label = f"kt{round(kt * 100)}"
        sets[label] = {key: emitted[f"{key}s"] for key in ("M", "H", "T")}
        rows.append(
            (
                kt,
                label,
                ModelPair(result).errors(*states).global_rms,
                ModelPair(harmonic).errors(*states).global_rms,
                sorted(result.recursive),
            )
        )

    def ops(f) -> int:
        c = f.counts()
        return c["adds"] + c["multiplies"]

    with tempfile.TemporaryDirectory() as tmp:
        ns = _time_shapes(sets, model.n, Path(tmp))
    exact = sets["exact"]
    mh_exact, t_exact = ops(exact["M"]) + ops(exact["H"]), ops(exact["T"])
    print(
        f"frontier of the emitted simplified code (KR500, kp 1 %, errors on {FRONTIER_STATES} states; exact M+H "
        f"{mh_exact} adds+multiplies, {ns['exact'][0]:.1f} ns; exact T {t_exact}, {ns['exact'][1]:.1f} ns):"
    )
    for kt, label, err, harm, forms in rows:
        s = sets[label]
        mh = ops(s["M"]) + ops(s["H"])
        print(
            f"  kt {kt * 100:g} %: Ms+Hs {mh} ({mh / mh_exact:.2f}x ops, {ns[label][0] / ns['exact'][0]:.2f}x ns), "
            f"Ts {ops(s['T'])} ({ops(s['T']) / t_exact:.2f}x ops, {ns[label][1] / ns['exact'][1]:.2f}x ns); "
            f"global RMS M {100 * err['M']:.2f} %, H {100 * err['H']:.2f} %, T {100 * err['T']:.2f} % "
            f"(harmonic simplification {100 * harm['M']:.2f}, {100 * harm['H']:.2f}, {100 * harm['T']:.2f} %); "
            f"step 4 forms: {', '.join(forms) or 'none'}"
        )
