"""``fswgen simulate``: the closed-loop simulation of the flexible robot in its FSW cell."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import click

from fswgen.cli.options import (
    NON_NEGATIVE,
    POSITIVE,
    Progress,
    load_robot_with_warnings,
    model_dir_option,
    quiet_option,
    robot_option,
    write_figures,
)
from fswgen.errors import FswgenError
from fswgen.io.files import atomic_write_text


@click.command()
@robot_option
@click.option(
    "--trajectory",
    "trajectory_path",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="Joint trajectory CSV at the 12 ms cycle (fswgen trajectory writes one).",
)
@click.option(
    "--wrench",
    "wrench_spec",
    default=None,
    help="Wrench on the tool, tool frame: Fz=9000, Fz=9000@1.0 (step), or a CSV t,Fx,Fy,Fz,Cx,Cy,Cz.",
)
@click.option(
    "--noise",
    is_flag=True,
    help="Realistic sensors: 20-bit motor encoder through a ~150:1 gear, 20 mA current and 30 N force noise.",
)
@click.option(
    "--encoder-resolution", type=NON_NEGATIVE, default=None, help="Link-side encoder step [rad] (overrides --noise)."
)
@click.option("--current-noise", type=NON_NEGATIVE, default=None, help="Current noise std [A] (overrides --noise).")
@click.option("--force-noise", type=NON_NEGATIVE, default=None, help="Fz sensor noise std [N] (overrides --noise).")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the sensor noise.")
@click.option(
    "--out",
    "log_path",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="Log CSV, one row per 12 ms.",
)
@model_dir_option
@click.option(
    "--observer",
    type=click.Choice(["simplified", "full", "none"]),
    default="simplified",
    show_default=True,
    help="Deflection/force observer on the logged measurements, with the simplified (kt 5 %, kp 1 %) "
    "or the exact model.",
)
@click.option(
    "--process",
    "process_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Workpiece contact with an FSW force model (YAML, see README); adds column dp to the log.",
)
@click.option(
    "--force-control",
    "force_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Axial-force control along the tool axis with this design (fswgen design-force --json); needs --process.",
)
@click.option("--fz", type=POSITIVE, default=9000.0, show_default=True, help="Desired axial force (N).")
@click.option("--fz-initial", type=NON_NEGATIVE, default=2000.0, show_default=True, help="Force at the start (N).")
@click.option("--fz-step", type=NON_NEGATIVE, default=0.2, show_default=True, help="When the desired force steps (s).")
@click.option(
    "--compensate",
    is_flag=True,
    help="Observer-based deflection compensation (Fig. 3.23): the tool, not the motor side, follows.",
)
@click.option(
    "--plots",
    "plots_dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Write force.png and tool_path.png (desired, true, estimated) here.",
)
@quiet_option
def simulate(
    robot_path,
    trajectory_path,
    wrench_spec,
    noise,
    encoder_resolution,
    current_noise,
    force_noise,
    seed,
    log_path,
    model_dir,
    observer,
    process_path,
    force_path,
    fz,
    fz_initial,
    fz_step,
    compensate,
    plots_dir,
    quiet,
) -> None:
    """Closed-loop simulation of the flexible robot with the cabinet's cascaded controller (§5.6)."""
    import numpy as np

    from fswgen.io.tables import table_text
    from fswgen.kinematics.trajectory import read_trajectory
    from fswgen.sim.closed_loop import simulate_cell
    from fswgen.sim.metrics import rms, tool_path_errors
    from fswgen.sim.simulator import SimSettings
    from fswgen.sim.wrench import parse_wrench

    robot = load_robot_with_warnings(robot_path)
    traj = read_trajectory(trajectory_path, robot.n)
    on_tool = parse_wrench(wrench_spec) if wrench_spec else None
    process = None
    if process_path is not None:
        from fswgen.fsw.environment import load_process

        process = load_process(process_path)
    settings = SimSettings.realistic(seed) if noise else SimSettings(seed=seed)
    overrides = {"encoder_resolution": encoder_resolution, "current_noise": current_noise, "force_noise": force_noise}
    settings = dataclasses.replace(settings, **{k: v for k, v in overrides.items() if v is not None})
    force_loop, initial = None, None
    if force_path is not None:
        from fswgen.force.loop import seam_force_loop

        if process is None:
            raise FswgenError("--force-control needs --process (the workpiece to press on)")
        force_loop = seam_force_loop(force_path, robot, traj, fz, fz_initial, fz_step)
        initial = fz_initial
    progress = Progress(quiet).stage
    log = simulate_cell(
        robot, traj, settings, model_dir, on_tool, observer, compensate, process, force_loop, initial, progress
    )
    names, table = log.table()
    atomic_write_text(log_path, table_text(names, table))
    if plots_dir is not None:
        from fswgen import plots

        reference = None if force_loop is None else np.array([force_loop.reference(t) for t in log.t])
        write_figures(plots_dir, plots.simulation_figures(log, log.estimate, reference))
    across, along = tool_path_errors(robot, log)
    click.echo(
        f"simulated {log.t[-1] - log.t[0]:.3f} s: {len(log.t)} log rows -> {log_path}; tool path error "
        f"across the tool axis RMS {1000 * rms(across):.3f} mm, max {1000 * across.max():.3f} mm; "
        f"along it RMS {1000 * rms(along):.3f} mm, max {1000 * np.abs(along).max():.3f} mm"
        + (" (the force loop's plunge correction)" if force_path is not None else "")
    )
