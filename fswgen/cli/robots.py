"""``fswgen import urdf|dh`` and ``fswgen export urdf``: robots in and out of the robot-file format."""

from __future__ import annotations

from pathlib import Path

import click

from fswgen.cli.options import (
    FRAMES_FIGURE,
    POSITIVE,
    Finite,
    load_robot_with_warnings,
    plots_option,
    robot_option,
    write_frames_figure,
)
from fswgen.io.files import atomic_write_text


def robot_file_out(function):
    """``--out FILE``: the robot file an importer writes."""
    return click.option(
        "--out", "out_path", required=True, type=click.Path(dir_okay=False, path_type=Path), help="Robot file to write."
    )(function)


TABLE_UNITS = {
    "length": ("lengths", ("m", "mm")),
    "angle": ("angles", ("rad", "deg")),
    "mass": ("masses", ("kg", "g")),
    "inertia": ("inertia tensors", ("kg*m^2", "kg*mm^2", "g*mm^2")),
}
"""``--<quantity>-unit`` of ``import dh``: the units of fswgen.robot.dh_import.UNITS, SI first."""


def table_units_options(function):
    """``--length-unit``, ``--angle-unit``, ``--mass-unit``, ``--inertia-unit`` (a DH table's units)."""
    for kind, (what, units) in reversed(TABLE_UNITS.items()):
        function = click.option(
            f"--{kind}-unit",
            f"{kind}_unit",
            type=click.Choice(units),
            default=None,
            help=f"The table's {what} (default: its `units`, else {units[0]}).",
        )(function)
    return function


@click.group(name="import")
def import_group() -> None:
    """Bring robots and logs in: a robot file from a URDF or a DH table, a robot log from KUKA RSI."""


@import_group.command(name="urdf")
@click.argument("urdf_path", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--base", "base_link", default=None, help="Link the chain starts from (default: the root link).")
@click.option("--tip", "tip_link", default=None, help="Link the chain ends at (needed when the tree branches).")
@click.option("--tool-frame", "tool_link", default=None, help="Link whose frame is the tool frame (default: --tip).")
@click.option(
    "--qdd-limit",
    type=POSITIVE,
    default=10.0,
    show_default=True,
    help="Acceleration limit of every joint (rad/s^2, m/s^2): URDF has none.",
)
@click.option(
    "--q-limit",
    type=(Finite(), Finite()),
    default=None,
    metavar="LOWER UPPER",
    help="Position range (rad, m) of the joints whose <limit> gives none or an empty one (lower = upper).",
)
@click.option(
    "--qd-limit",
    type=POSITIVE,
    default=None,
    help="Velocity limit (rad/s, m/s) of the joints whose <limit velocity> is missing or 0.",
)
@click.option(
    "--snap-angles",
    type=POSITIVE,
    default=None,
    metavar="RAD",
    help="Read joint origins' angles within RAD (at most 1e-3) of a multiple of pi/12 as that multiple (URDFs "
    "print pi/2 as 1.5708; kept, such an angle multiplies the symbolic model's terms).",
)
@click.option("--name", default=None, help="Robot name (an identifier; default: the URDF's).")
@click.option(
    "--xacro-arg",
    "xacro_arg_texts",
    multiple=True,
    metavar="NAME:=VALUE",
    help="A xacro file's argument, as on xacro's command line (repeatable).",
)
@click.option(
    "--package-dir",
    "package_dirs",
    multiple=True,
    type=click.Path(file_okay=False, exists=True, path_type=Path),
    help="A folder holding the ROS packages a xacro file's $(find PKG) names (repeatable; the "
    "file's own package and those beside it are found without it).",
)
@robot_file_out
@plots_option(FRAMES_FIGURE)
def import_urdf_command(
    urdf_path,
    base_link,
    tip_link,
    tool_link,
    qdd_limit,
    q_limit,
    qd_limit,
    snap_angles,
    name,
    xacro_arg_texts,
    package_dirs,
    out_path,
    plots_dir,
) -> None:
    """A URDF's (or a xacro file's) serial chain as a robot file: MDH frames, SYMORO parameters,
    limits, friction."""
    from fswgen.robot import parse_robot
    from fswgen.robot.robot_writer import robot_yaml
    from fswgen.robot.urdf_import import import_urdf
    from fswgen.robot.xacro_files import xacro_arguments

    if q_limit is not None and not q_limit[0] < q_limit[1]:
        raise click.BadParameter(f"LOWER {q_limit[0]:g} is not below UPPER {q_limit[1]:g}", param_hint="--q-limit")
    arguments = xacro_arguments(xacro_arg_texts)
    imported = import_urdf(
        urdf_path,
        base_link,
        tip_link,
        tool_link,
        qdd_limit,
        name,
        q_limit,
        qd_limit,
        arguments,
        package_dirs,
        snap_angles,
    )
    imported.chain.command = (
        f"fswgen import urdf {urdf_path.name}"
        + "".join(f" --xacro-arg {key}:={value}" for key, value in arguments.items())
        + (f" --snap-angles {snap_angles:g}" if snap_angles is not None else "")
    )
    text = robot_yaml(imported.chain)
    robot = parse_robot(text, str(out_path))  # what is written must load
    atomic_write_text(out_path, text)
    for warning in imported.warnings:
        click.echo(f"warning: {warning}", err=True)
    write_frames_figure(robot, plots_dir)
    click.echo(f"{robot.name}: {robot.n} joints, tool frame {robot.tool_frame} -> {out_path}")
    named = sorted((j, link) for link, j in imported.frames.items() if j > robot.n)
    click.echo("fixed frames: " + ", ".join(f"{j} '{link}'" for j, link in named) + " (the last is the tool frame)")


@import_group.command(name="dh")
@click.argument("table_path", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--convention",
    type=click.Choice(["standard", "modified"]),
    default=None,
    help="standard (Spong, Corke: Rz(theta) Tz(d) Tx(a) Rx(alpha)) or modified (Craig, Khalil); "
    "default: the table's `convention`.",
)
@click.option("--name", default=None, help="Robot name (default: the table's `name`, else the file name).")
@table_units_options
@robot_file_out
@plots_option(FRAMES_FIGURE)
def import_dh_command(
    table_path, convention, name, length_unit, angle_unit, mass_unit, inertia_unit, out_path, plots_dir
) -> None:
    """A DH table (YAML or CSV, standard or modified, SI or datasheet units) as a robot file, link
    inertia carried over exactly."""
    from fswgen.robot import parse_robot
    from fswgen.robot.dh_import import import_dh
    from fswgen.robot.robot_writer import robot_yaml

    given = {"length": length_unit, "angle": angle_unit, "mass": mass_unit, "inertia": inertia_unit}
    units = {kind: unit for kind, unit in given.items() if unit is not None}
    chain, _ = import_dh(table_path, convention, name, units)
    options = (f" --convention {convention}" if convention else "") + "".join(
        f" --{kind}-unit {unit}" for kind, unit in units.items()
    )
    chain.command = f"fswgen import dh {table_path.name}{options}"
    text = robot_yaml(chain)
    robot = parse_robot(text, str(out_path))
    atomic_write_text(out_path, text)
    for warning in robot.warnings:  # what every command on the file will say (a rounded pi/2 in the table)
        click.echo(f"warning: {warning}", err=True)
    write_frames_figure(robot, plots_dir)
    click.echo(f"{robot.name}: {robot.n} joints, tool frame {robot.tool_frame} -> {out_path}")


@import_group.command(name="rsi")
@click.argument("log_path", type=click.Path(dir_okay=False, path_type=Path))
@robot_option
@click.option(
    "--currents",
    default="MACur",
    show_default=True,
    help="The element of the <Rob> telegrams that carries the motor currents (attributes A1..An).",
)
@click.option(
    "--current-scale",
    type=POSITIVE,
    default=1.0,
    show_default=True,
    help="Amperes per unit of that element (e.g. the rated current / 1000 for per-mill values).",
)
@click.option(
    "--force",
    default="FT",
    show_default=True,
    help="The element that carries the force sensor (attributes Fx Fy Fz Mx My Mz, N and N m).",
)
@click.option(
    "--out", "out_path", required=True, type=click.Path(dir_okay=False, path_type=Path), help="Robot log CSV to write."
)
def import_rsi_command(log_path, robot_path, currents, current_scale, force, out_path) -> None:
    """A recorded KUKA RSI exchange (XML telegrams, one per cycle) as fswgen's robot-log CSV."""
    from fswgen.fsw.rsi_log import rsi_log_table
    from fswgen.io.tables import table_text

    robot = load_robot_with_warnings(robot_path)
    names, table = rsi_log_table(log_path, robot.n, currents, current_scale, force)
    atomic_write_text(out_path, table_text(names, table))
    click.echo(f"{table.shape[0]} telegrams over {table[-1, 0]:.3f} s -> {out_path}")


@import_group.command(name="trace")
@click.argument("trace_paths", nargs=-1, required=True, type=click.Path(dir_okay=False, path_type=Path))
@robot_option
@click.option(
    "--channels",
    "channels_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="YAML map of fswgen's columns to the trace's channel names ({j} the axis number): thetal or theta "
    "(motor side), I, Fzm, optionally Fx Fy Fz Cx Cy Cz; keys not given keep the defaults (AxisActPos_A{j}, "
    "CurrentAct_A{j}, FTS_Fz, ...).",
)
@click.option(
    "--period",
    type=POSITIVE,
    default=0.012,
    show_default=True,
    help="The log's period (s): the mean over each period of a whole number of trace samples.",
)
@click.option(
    "--out", "out_path", required=True, type=click.Path(dir_okay=False, path_type=Path), help="Robot log CSV to write."
)
def import_trace_command(trace_paths, robot_path, channels_path, period, out_path) -> None:
    """KUKA.Trace recordings (DIAdem .dat + .r64, or text exports) as fswgen's robot-log CSV."""
    from fswgen.fsw.trace_log import read_channel_map, trace_log_table
    from fswgen.io.tables import table_text

    robot = load_robot_with_warnings(robot_path)
    gear = robot.drives.ratio_matrix() if robot.drives is not None else None
    channels = read_channel_map(channels_path) if channels_path is not None else None
    names, table = trace_log_table(list(trace_paths), robot.n, channels, period, gear)
    atomic_write_text(out_path, table_text(names, table))
    click.echo(f"{table.shape[0]} rows of {period:g} s ({', '.join(names[1:])}) -> {out_path}")


@click.group(name="export")
def export_group() -> None:
    """Write a robot file in another format."""


@export_group.command(name="urdf")
@click.argument("robot_file", required=False, type=click.Path(dir_okay=False, path_type=Path))
@robot_option
@click.option(
    "--out", "out_path", required=True, type=click.Path(dir_okay=False, path_type=Path), help="URDF file to write."
)
def export_urdf_command(robot_file, robot_path, out_path) -> None:
    """The robot file (ROBOT_FILE or -r; default the bundled KR500) as a URDF, one link per MDH
    frame, to view and check in ROS tools."""
    from fswgen.robot.urdf_export import urdf_text

    if robot_file is not None and robot_path is not None:
        raise click.UsageError(f"give the robot file once: {robot_file} or -r {robot_path}")
    robot = load_robot_with_warnings(robot_file if robot_file is not None else robot_path)
    text, warnings = urdf_text(robot)
    atomic_write_text(out_path, text)
    for warning in warnings:
        click.echo(f"warning: {warning}", err=True)
    click.echo(f"{robot.name}: {len(robot.frames) + 1} links -> {out_path}")
