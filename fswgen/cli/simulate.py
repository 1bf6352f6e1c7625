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
    plots_option,
    poles_option,
    quiet_option,
    robot_option,
    robot_with_poles,
    write_figures,
)
from fswgen.cli.options import table as table_rows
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
    "--compensation-bandwidth",
    type=NON_NEGATIVE,
    default=None,
    help="With --compensate: a critically damped low-pass on the deflection estimate (rad/s; default "
    "10, below the KR500-with-spindle's 24 rad/s mode; 0 for none, best on the bare arm).",
)
@plots_option("force.png and tool_path.png (desired, true, estimated); with --rigid rigid_tracking.png")
@poles_option
@click.option(
    "--rigid",
    is_flag=True,
    help="The rigid arm under computed-torque control (any robot file, drives or not) instead of the FSW cell.",
)
@click.option(
    "--controller",
    type=click.Choice(["exact", "simplified"]),
    default="exact",
    show_default=True,
    help="--rigid: the controller's model, the exact T or the simplified Ts (kt 5 %, kp 1 %).",
)
@click.option(
    "--bandwidth",
    type=POSITIVE,
    default=30.0,
    show_default=True,
    help="--rigid: the error dynamics' natural frequency (rad/s), critically damped.",
)
@click.option(
    "--period",
    type=POSITIVE,
    default=0.001,
    show_default=True,
    help="--rigid: the control period (s), a divisor of 12 ms.",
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
    compensation_bandwidth,
    plots_dir,
    poles_text,
    rigid,
    controller,
    bandwidth,
    period,
    quiet,
) -> None:
    """Closed-loop simulation of the flexible robot with the cabinet's cascaded controller (§5.6), or
    with --rigid of the rigid arm under computed torque."""
    import numpy as np

    from fswgen.io.tables import table_text
    from fswgen.kinematics.trajectory import read_trajectory
    from fswgen.sim.closed_loop import simulate_cell
    from fswgen.sim.metrics import rms, tool_path_errors
    from fswgen.sim.simulator import SimSettings
    from fswgen.sim.wrench import parse_wrench

    given = _given_options()
    cell_only = sorted(given & CELL_ONLY)
    rigid_only = sorted(given & RIGID_ONLY)
    if rigid and cell_only:
        verb = "applies" if len(cell_only) == 1 else "apply"
        raise FswgenError(f"simulate --rigid: {_names(cell_only)} {verb} to the FSW cell, not to the rigid arm")
    if not rigid and rigid_only:
        verb = "applies" if len(rigid_only) == 1 else "apply"
        raise FswgenError(f"simulate: {_names(rigid_only)} {verb} only with --rigid")
    if compensation_bandwidth is not None and not compensate:
        raise FswgenError("--compensation-bandwidth applies only with --compensate")
    robot = load_robot_with_warnings(robot_path)
    if not rigid and robot.drives is None:
        raise FswgenError(
            f"{robot.source}: drives: the FSW cell needs the flexible joints and motors; "
            "simulate --rigid runs the rigid arm under computed torque without them"
        )
    robot = robot_with_poles(robot, poles_text)
    traj = read_trajectory(trajectory_path, robot.n)
    on_tool = parse_wrench(wrench_spec) if wrench_spec else None
    if rigid:
        _simulate_rigid(robot, traj, on_tool, controller, bandwidth, period, model_dir, log_path, plots_dir, quiet)
        return
    process = None
    if process_path is not None:
        from fswgen.fsw.environment import load_process

        process = load_process(process_path)
    settings = SimSettings.realistic(seed) if noise else SimSettings(seed=seed)
    overrides = {
        "encoder_resolution": encoder_resolution,
        "current_noise": current_noise,
        "force_noise": force_noise,
        "compensation_bandwidth": compensation_bandwidth,
    }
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


CELL_ONLY = {
    "noise",
    "encoder_resolution",
    "current_noise",
    "force_noise",
    "seed",
    "observer",
    "process_path",
    "force_path",
    "fz",
    "fz_initial",
    "fz_step",
    "compensate",
    "compensation_bandwidth",
    "poles_text",
}
RIGID_ONLY = {"controller", "bandwidth", "period"}


def _given_options() -> set[str]:
    context = click.get_current_context()
    return {
        name for name in context.params if context.get_parameter_source(name) == click.core.ParameterSource.COMMANDLINE
    }


def _names(params: list[str]) -> str:
    return ", ".join("--" + p.removesuffix("_path").removesuffix("_text").replace("_", "-") for p in params)


def _simulate_rigid(robot, traj, on_tool, controller, bandwidth, period, model_dir, log_path, plots_dir, quiet):
    """``simulate --rigid``: the run, the log, the figures and the summary."""
    import numpy as np

    from fswgen.io.tables import table_text
    from fswgen.sim.metrics import rms
    from fswgen.sim.rigid import RigidSettings, simulate_rigid

    settings = RigidSettings(bandwidth=bandwidth, period=period, controller=controller)
    log = simulate_rigid(robot, traj, settings, model_dir, on_tool, Progress(quiet).stage)
    names, table = log.table()
    atomic_write_text(log_path, table_text(names, table))
    if plots_dir is not None:
        from fswgen import plots

        write_figures(plots_dir, plots.rigid_figures(log))
    error = np.abs(log.joint_errors())
    tool = log.tool_errors()
    click.echo(
        f"simulated the rigid arm {log.t[-1] - log.t[0]:.3f} s under computed torque ({controller} model, "
        f"{bandwidth:g} rad/s, {period * 1000:g} ms): {table.shape[0]} log rows -> {log_path}"
    )
    click.echo(
        table_rows(
            ["joint", "max |q_d - q| [rad or m]", "RMS [rad or m]", "max |tau| [N m or N]"],
            [
                [
                    f"q{j + 1}",
                    f"{error[:, j].max():.3e}",
                    f"{rms(error[:, j]):.3e}",
                    f"{np.abs(log.tau[:, j]).max():.4g}",
                ]
                for j in range(robot.n)
            ],
        )
    )
    click.echo(f"tool position error RMS {1000 * rms(tool):.4f} mm, max {1000 * tool.max():.4f} mm")
    if plots_dir is not None:
        click.echo(f"plots: {Path(plots_dir) / 'rigid_tracking.png'}")
