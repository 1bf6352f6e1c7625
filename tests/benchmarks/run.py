"""`make bench`: speed checks, printed as ratios against a reference measured in the same run.

Not a test: nothing here asserts a wall-clock time. Each line names the reference it is
measured against (Pinocchio, C++, called from Python, on the same machine in the same run).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from pinocchio_reference import pinocchio_model

from fswgen.kinematics.inverse_geometry import closed_form_solutions, numeric_solution
from fswgen.kinematics.jacobians import jacobian
from fswgen.kinematics.transforms import frame_transform
from fswgen.robot.robot_file import bundled_robot_path, load_robot


def best_of(function, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


DERIVE_BUDGET_S = 5.0


def bench_derive() -> None:
    """`fswgen derive --force` end to end on the KR500 (issue: <= 5 s on this 2-core machine)."""
    exe = Path(sys.executable).with_name("fswgen")
    robot_file = Path(__file__).resolve().parents[2] / "robots" / "kr500_2mt.yaml"
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        result = subprocess.run(
            [str(exe), "derive", "--robot", str(robot_file), "--force", "--model-dir", tmp],
            capture_output=True,
            text=True,
            check=True,
        )
        elapsed = time.perf_counter() - start
        start = time.perf_counter()
        subprocess.run([str(exe), "--version"], capture_output=True, check=True)
        startup = time.perf_counter() - start
    print(result.stdout.rstrip())
    print(
        f"fswgen derive --force (KR500, all inertial parameters symbolic): {elapsed:.2f} s wall, "
        f"of which {startup:.2f} s interpreter start-up; budget {DERIVE_BUDGET_S:.0f} s, "
        f"ratio {elapsed / DERIVE_BUDGET_S:.2f}"
    )


HELP_BUDGET_S = 0.3


def bench_startup() -> None:
    """`fswgen --help` against a bare interpreter start in the same run (issue: under 0.3 s)."""
    exe = Path(sys.executable).with_name("fswgen")

    def run(args):
        return lambda: subprocess.run(args, capture_output=True, check=True)

    bare = best_of(run([sys.executable, "-c", "pass"]), 5)
    helped = best_of(run([str(exe), "--help"]), 5)
    print(
        f"fswgen --help: {helped:.3f} s (a bare interpreter {bare:.3f} s, ratio {helped / bare:.1f}); "
        f"budget {HELP_BUDGET_S} s, ratio {helped / HELP_BUDGET_S:.2f}"
    )


SIMPLIFY_BUDGET_S = 20.0


def bench_simplify() -> None:
    """`fswgen simplify --kt 0.05 --kp 0.01` end to end, cached derivation, 1e5 states (budget 20 s)."""
    exe = Path(sys.executable).with_name("fswgen")
    robot_file = Path(__file__).resolve().parents[2] / "robots" / "kr500_2mt.yaml"
    with tempfile.TemporaryDirectory() as tmp:
        base = [str(exe), "--robot", str(robot_file), "--out", tmp]
        subprocess.run([base[0], "derive", *base[1:], "--quiet"], capture_output=True, check=True)
        start = time.perf_counter()
        subprocess.run(
            [base[0], "simplify", *base[1:], "--kt", "0.05", "--kp", "0.01", "--quiet"], capture_output=True, check=True
        )
        elapsed = time.perf_counter() - start
    print(
        f"fswgen simplify --kt 0.05 --kp 0.01 (KR500, cached derivation, 100000 states): {elapsed:.2f} s wall; "
        f"budget {SIMPLIFY_BUDGET_S:.0f} s, ratio {elapsed / SIMPLIFY_BUDGET_S:.2f}"
    )


def bench_evaluation() -> None:
    """Full and simplified M and H on 1e5 states vs Pinocchio crba + nonLinearEffects per state."""
    from fswgen.dynamics.model import derive_model
    from fswgen.dynamics.numeric import NumericModel
    from fswgen.dynamics.recursive_numeric import RecursiveNumeric
    from fswgen.simplify.box import box_from_limits
    from fswgen.simplify.steps import Settings, simplify

    robot = load_robot(bundled_robot_path())
    model = derive_model(robot)
    box = box_from_limits(robot)
    simplified = simplify(model, box, Settings()).simplified
    Q, QD, _ = box.sample(100_000, 0)
    full, simp = NumericModel(model), NumericModel(simplified)
    for m in (full, simp):  # compile once
        m.inertia_matrix(Q[:1000])
        m.bias(Q[:1000], QD[:1000])
    t_full = best_of(lambda: (full.inertia_matrix(Q), full.bias(Q, QD)))
    t_simp = best_of(lambda: (simp.inertia_matrix(Q), simp.bias(Q, QD)))
    exact = RecursiveNumeric(model)  # what the error analysis evaluates the exact model by
    t_recursion = best_of(lambda: (exact.inertia_matrix(Q), exact.bias(Q, QD)))
    pmodel, _ = pinocchio_model(robot)
    data = pmodel.createData()
    sample = 5000

    def pin_loop():
        for k in range(sample):
            pin.crba(pmodel, data, Q[k])
            pin.nonLinearEffects(pmodel, data, Q[k], QD[k])

    t_pin = best_of(pin_loop) / sample * len(Q)
    print(
        f"M and H on {len(Q)} states: full {t_full:.3f} s (by its recursion {t_recursion:.3f} s), simplified "
        f"{t_simp:.3f} s; Pinocchio crba + "
        f"nonLinearEffects from Python {t_pin:.3f} s; ratios full/pinocchio {t_full / t_pin:.2f}, "
        f"simplified/pinocchio {t_simp / t_pin:.2f}"
    )


def main() -> None:
    from emitted import bench_emitted, bench_frontier
    from many_axes import bench_many_axes
    from simulation import bench_simulation

    bench_startup()
    bench_emitted()
    bench_frontier()
    bench_simulation()
    bench_derive()
    bench_simplify()
    bench_evaluation()
    bench_many_axes()
    robot = load_robot(bundled_robot_path())
    model, ids = pinocchio_model(robot)
    data = model.createData()
    tool = ids[robot.tool_frame]
    rng = np.random.default_rng(0)
    points = 100_000
    Q = rng.uniform(-1.5, 1.5, size=(points, robot.n))
    sample = Q[:5000]

    def pin_fk():
        for q in sample:
            pin.framesForwardKinematics(model, data, q)
            _ = data.oMf[tool]

    def pin_jac():
        for q in sample:
            pin.computeFrameJacobian(model, data, q, tool, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)

    t_ours = best_of(lambda: frame_transform(robot, Q)) / points
    t_pin = best_of(pin_fk) / len(sample)
    print(
        f"tool pose, {points} configurations vectorised: {t_ours * 1e6:.3f} us/config; "
        f"Pinocchio from Python {t_pin * 1e6:.3f} us/config; ratio ours/pinocchio {t_ours / t_pin:.2f}"
    )
    t_ours = best_of(lambda: jacobian(robot, Q)) / points
    t_pin = best_of(pin_jac) / len(sample)
    print(
        f"tool Jacobian, {points} configurations vectorised: {t_ours * 1e6:.3f} us/config; "
        f"Pinocchio from Python {t_pin * 1e6:.3f} us/config; ratio ours/pinocchio {t_ours / t_pin:.2f}"
    )
    targets = [frame_transform(robot, q) for q in Q[:300]]
    t_closed = best_of(lambda: [closed_form_solutions(robot, T) for T in targets], 1) / len(targets)
    t_numeric = best_of(lambda: [numeric_solution(robot, T, np.zeros(6)) for T in targets[:30]], 1) / 30
    print(
        f"IGM: closed form (all solutions) {t_closed * 1e6:.0f} us/pose; damped least squares "
        f"(one solution) {t_numeric * 1e6:.0f} us/pose; ratio closed/numeric {t_closed / t_numeric:.3f}"
    )


if __name__ == "__main__":
    main()
