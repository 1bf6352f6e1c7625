"""identify-robot: the robot's base parameters and friction from a log."""

from __future__ import annotations

import json
from pathlib import Path

import click

from fswgen.cli.options import (
    Finite,
    Progress,
    json_option,
    json_to_stdout,
    load_robot_with_warnings,
    model_dir_option,
    plots_option,
    quiet_option,
    robot_option,
    text_output,
    write_figures,
    write_json,
)
from fswgen.io.files import atomic_write_text


@click.command("identify-robot")
@click.argument("log_path", type=click.Path(dir_okay=False, path_type=Path))
@robot_option
@model_dir_option
@click.option(
    "--out", "out_path", required=True, type=click.Path(dir_okay=False, path_type=Path), help="Identified robot file."
)
@click.option(
    "--simplified",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Drop the negligible parameters of this simplified.json.",
)
@click.option(
    "--cutoff",
    type=Finite(min=0.01),
    default=5.0,
    show_default=True,
    help="Zero-phase low-pass on positions and currents (Hz).",
)
@click.option(
    "--decimation",
    type=click.IntRange(min=1),
    default=4,
    show_default=True,
    help="Parallel decimation of the regressor and the torques.",
)
@click.option(
    "--positions",
    type=click.Choice(["thetal", "q"]),
    default="thetal",
    show_default=True,
    help="Motor positions through the gears (deflection corrected), or link encoders q<j>.",
)
@click.option(
    "--max-sigma",
    type=Finite(min=0),
    default=30.0,
    show_default=True,
    help="Drop parameters whose %sigma (for independent errors, before the widening the report shows) "
    "exceeds this, one at a time (0: keep all).",
)
@click.option(
    "--trajectory",
    "trajectory_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="The trajectory the robot was commanded to follow: its q, qd, qdd feed the regressor.",
)
@click.option(
    "--consistent",
    is_flag=True,
    help="Write the physically consistent estimate (every body's pseudo-inertia positive definite) instead.",
)
@click.option(
    "--offsets", is_flag=True, help="Identify a constant torque offset per joint too (e.g. a current sensor's)."
)
@click.option(
    "--markdown",
    "markdown_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Write the report as Markdown too.",
)
@json_option("the report (estimates, sigma, %sigma, condition number, residuals)")
@plots_option("measured vs predicted torques (torques.png)")
@quiet_option
def identify_robot_command(
    log_path,
    robot_path,
    model_dir,
    out_path,
    simplified,
    cutoff,
    decimation,
    positions,
    max_sigma,
    trajectory_path,
    consistent,
    offsets,
    markdown_path,
    json_target,
    plots_dir,
    quiet,
) -> None:
    """The robot's base parameters and friction from a log (IDIM, weighted least squares); writes a
    robot file that every command takes."""
    from fswgen.identify.idim import IdentificationSettings
    from fswgen.identify.report import identification_json, identification_markdown, identify_robot

    robot = load_robot_with_warnings(robot_path)
    progress = Progress(quiet or json_to_stdout(json_target))
    settings = IdentificationSettings(
        cutoff=cutoff,
        decimation=decimation,
        positions=positions,
        max_relative_sigma=max_sigma or None,
        offsets=offsets,
    )
    run = identify_robot(robot, log_path, settings, model_dir, simplified, progress.stage, consistent, trajectory_path)
    atomic_write_text(out_path, run.robot_text)
    with text_output(json_target):
        r = run.result
        click.echo(
            f"identified {int(r.kept.sum())} of {len(r.names)} parameters from {r.rows} samples "
            f"(condition number {r.condition:.1f}) -> {out_path}"
        )
        click.echo(
            "torque residual RMS per joint: "
            + ", ".join(f"{100 * e / max(t, 1e-300):.2f} %" for e, t in zip(r.residual_rms, r.torque_rms, strict=True))
        )
        click.echo(
            "plain OLS on the unfiltered log:  "
            + ", ".join(
                f"{100 * e / max(t, 1e-300):.2f} %" for e, t in zip(run.ols.residual_rms, r.torque_rms, strict=True)
            )
        )
        if run.consistent is not None:
            c = run.consistent
            click.echo(
                f"physically consistent estimate: weighted residual RMS {c.residual_rms:.4g} "
                f"(unconstrained {c.unconstrained_residual_rms:.4g}); the unconstrained estimate is within "
                f"{c.distance_sigma.max():.2f} sigma of it"
            )
        if markdown_path is not None:
            atomic_write_text(markdown_path, identification_markdown(run))
            click.echo(f"report: {markdown_path}")
        if plots_dir is not None:
            from fswgen.plots import robot_identification_figures

            figures = robot_identification_figures(r.t, r.measured, r.predicted)
            write_figures(plots_dir, figures)
            click.echo(f"plots: {', '.join(str(Path(plots_dir) / name) for name in sorted(figures))}")
        write_json(json_target, json.dumps(identification_json(run), indent=2, sort_keys=True) + "\n", "report")
