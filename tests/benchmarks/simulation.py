"""Benchmarks and validation figures of the simulator and the observer (make bench).

- the C observer step in ns, exact (M, H) vs simplified (Ms, Hs) model, against one exact M+H call
  measured in the same program;
- 20 s of the linear FSW seam (9 kN step at 1 s, realistic sensor noise): wall time against the
  simulated time (the goal: less wall time than simulated time), the compile time aside;
- the validation figures on that seam: observer tool-position and F̂z errors, simplified vs
  exact observer, tool-path error with and without the deflection compensation; the plots
  (force, tool path) are written to generated/kr500_2mt/simulation/ by ``make regen`` only.
"""

from __future__ import annotations

import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

OBSERVER_DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <time.h>
#include "kr500_2mt_model.h"
#define STATES 1000
static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}
int main(void) {
    static double th[STATES][6], rate[STATES][6], cur[STATES][6];
    double q0[6] = {0.0, -1.0, 1.7, 0.0, 0.9, 0.0}, M[36], H[6], acc = 0.0;
    kr500_2mt_observer obs;
    for (int k = 0; k < STATES; ++k)
        for (int j = 0; j < 6; ++j) {
            th[k][j] = q0[j] + 1e-3 * sin(0.01 * k + j);
            rate[k][j] = 1e-3 * cos(0.01 * k + j);
            cur[k][j] = 5.0 * sin(0.3 * k * (j + 1));
        }
    double best_obs = 1e30, best_mh = 1e30;
    for (int trial = 0; trial < 5; ++trial) {
        kr500_2mt_observer_init(&obs, q0, 60.0, 0.0012);
        double t0 = now();
        for (int r = 0; r < 100; ++r)
            for (int k = 0; k < STATES; ++k) kr500_2mt_observer_step(&obs, th[k], rate[k], cur[k]);
        double t1 = now();
        for (int r = 0; r < 100; ++r)
            for (int k = 0; k < STATES; ++k) {
                kr500_2mt_M(th[k], M); kr500_2mt_H(th[k], rate[k], H); acc += M[7] + H[2];
            }
        double t2 = now();
        if (t1 - t0 < best_obs) best_obs = t1 - t0;
        if (t2 - t1 < best_mh) best_mh = t2 - t1;
        acc += obs.z1[1];
    }
    printf("observer %.3f\nmh %.3f\nchecksum %g\n", 1e9 * best_obs / (100 * STATES), 1e9 * best_mh / (100 * STATES),
           acc);
    return 0;
}
"""


def observer_ns(model, simplification, folder: Path) -> tuple[float, float]:
    """(ns per observer_step, ns per exact M+H) of the C code emitted with/without simplification."""
    from fswgen.emit.program import c_files, emit_model

    for name, text in c_files(model, simplification, emit_model(model, simplification)).items():
        (folder / name).write_text(text)
    (folder / "driver.c").write_text(OBSERVER_DRIVER)
    exe = folder / "driver"
    sources = [str(folder / "driver.c"), str(folder / "kr500_2mt_model.c")]
    subprocess.run(["gcc", "-std=c99", "-O2", "-I", str(folder), *sources, "-o", str(exe), "-lm"], check=True)
    out = dict(line.split() for line in subprocess.run([str(exe)], capture_output=True, text=True).stdout.splitlines())
    return float(out["observer"]), float(out["mh"])


def bench_simulation(plots_folder: str | None = None) -> None:
    """The seam runs; ``plots_folder`` (``make regen``: generated/<robot>/simulation) gets the figures."""
    from fswgen import plots
    from fswgen.dynamics.model import derive_model
    from fswgen.dynamics.numeric import NumericModel
    from fswgen.io.files import atomic_write_bytes
    from fswgen.kinematics.reference_trajectories import linear_seam
    from fswgen.observer import EmittedObserver, observe
    from fswgen.robot.robot_file import bundled_robot_path, load_robot
    from fswgen.sim.cell import load_cell
    from fswgen.sim.controller import CascadeController
    from fswgen.sim.metrics import observer_figures, rms_norm, tool_path_error
    from fswgen.sim.plant import Plant
    from fswgen.sim.simulator import SimSettings, simulate
    from fswgen.simplify.box import box_from_limits
    from fswgen.simplify.steps import Settings, simplify

    robot = load_robot(bundled_robot_path())
    model = derive_model(robot)
    simplification = simplify(model, box_from_limits(robot), Settings())
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "exact").mkdir()
        (Path(tmp) / "simplified").mkdir()
        exact_ns, mh_ns = observer_ns(model, None, Path(tmp) / "exact")
        simplified_ns, mh2_ns = observer_ns(model, simplification, Path(tmp) / "simplified")
    print(
        f"C observer_step (gcc -O2), ns per 1.2 ms step: exact M, H {exact_ns:.0f}, simplified Ms, Hs "
        f"{simplified_ns:.0f}; ratio simplified/exact {simplified_ns / exact_ns:.2f}; one exact M+H call "
        f"{min(mh_ns, mh2_ns):.0f} ns in the same program, so the step costs {exact_ns / min(mh_ns, mh2_ns):.1f} M+H"
    )

    folder = Path("generated") / robot.name
    start = time.perf_counter()
    exact_cell = load_cell(model, None, folder, f"{robot.name}_cell")
    cell = load_cell(model, simplification, folder, f"{robot.name}_cell_simplified")
    numeric = NumericModel(model)
    plant, controller = Plant(numeric, cell), CascadeController(numeric)
    seam = linear_seam(robot)
    noise = SimSettings.realistic(seed=1)

    def pressing(t: float) -> np.ndarray:
        return np.array([0.0, 0.0, -9000.0 if t >= 1.0 else 0.0, 0.0, 0.0, 0.0])

    simulate(plant, controller, seam.until(0.024), pressing, noise, EmittedObserver(cell, robot, seam.q[0]))
    warm = time.perf_counter() - start
    start = time.perf_counter()
    log = simulate(plant, controller, seam, pressing, noise, EmittedObserver(cell, robot, seam.q[0]))
    wall = time.perf_counter() - start
    duration = seam.t[-1] - seam.t[0]
    print(
        f"simulate: {duration:.0f} s of the linear seam (RK4, 0.5 ms cascade, simplified observer online) in "
        f"{wall:.2f} s wall; ratio wall/simulated {wall / duration:.2f} (goal < 1); first import and compile "
        f"of the cell modules {warm:.1f} s (cached by numba afterwards)"
    )
    exact = observe(EmittedObserver(exact_cell, robot, seam.q[0]), log.t, log.theta_l, log.current)
    start = time.perf_counter()
    compensated = simulate(
        plant, controller, seam, pressing, noise, EmittedObserver(cell, robot, seam.q[0]), compensate=True
    )
    wall_compensated = time.perf_counter() - start
    after = 1.3  # 0.3 s after the step
    fig = observer_figures(robot, log, log.estimate, after)
    fig_exact = observer_figures(robot, log, exact, after)
    keep = log.t >= after
    gap_f = np.sqrt(np.mean((log.estimate.wrench[keep, 2] - exact.wrench[keep, 2]) ** 2))
    gap_p = rms_norm(log.estimate.tool[keep] - exact.tool[keep])
    plain, comp = tool_path_error(log, after), tool_path_error(compensated, after)
    print(
        f"observer on the seam, t >= {after} s (9 kN step at 1 s; 20-bit encoder / 150, 20 mA, 30 N noise): "
        f"tool deflection {1000 * fig.deflection:.2f} mm RMS; simplified observer tool-position error "
        f"{1000 * fig.position_error:.3f} mm = {100 * fig.position_ratio:.1f} % of it (bound 10 %), "
        f"F̂z error {fig.fz_error:.1f} N = {100 * fig.force_ratio:.2f} % of Fz (bound 5 %); exact observer "
        f"{100 * fig_exact.position_ratio:.1f} % and {100 * fig_exact.force_ratio:.2f} %; simplified vs exact "
        f"{100 * gap_f / fig.fz:.2f} % of Fz and {100 * gap_p / fig.deflection:.2f} % of the deflection (bound 1 %)"
    )
    print(
        f"deflection compensation (Fig. 3.23) on the seam, t >= {after} s: tool-path RMS error "
        f"{1000 * plain:.3f} mm without, {1000 * comp:.3f} mm with; ratio {plain / comp:.1f} (bound >= 5); "
        f"that run took {wall_compensated:.2f} s wall"
    )
    if plots_folder is None:  # make bench measures; only make regen writes the committed figures
        return
    out = Path(plots_folder)
    for label, run in (("", log), ("compensated_", compensated)):
        for name, data in plots.simulation_figures(run, run.estimate).items():
            atomic_write_bytes(out / f"{label}{name}", data)
    print(f"plots: {out}/force.png, tool_path.png, compensated_force.png, compensated_tool_path.png")
