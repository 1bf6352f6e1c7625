"""``fswgen fk``, ``ik`` and ``trajectory``: the geometric models and the thesis' test trajectories."""

from __future__ import annotations

import json
import math
from pathlib import Path

import click

from fswgen.cli.options import (
    POSITIVE,
    Finite,
    Progress,
    Speed,
    joint_out,
    json_option,
    json_to_stdout,
    load_robot_with_warnings,
    model_dir_option,
    parse_vector,
    quiet_option,
    revolute_mask,
    robot_option,
    text_output,
    write_json,
)
from fswgen.errors import FswgenError
from fswgen.io.files import atomic_write_text
from fswgen.kinematics.cycle import CYCLE


@click.command()
@robot_option
@click.option("--q", "q_text", required=True, help="Joint values, comma separated (rad, m).")
@click.option("--deg", is_flag=True, help="Revolute joints and output angles in degrees.")
@click.option("--frame", type=int, default=None, help="Frame number (default: the tool frame).")
@json_option("the pose as JSON")
def fk(robot_path: Path | None, q_text: str, deg: bool, frame: int | None, json_target: Path | None) -> None:
    """Direct geometric model: X = [Px, Py, Pz, gamma, beta, alpha] of a frame (eq. 2.17-2.21)."""
    from fswgen.kinematics.transforms import direct_geometric_model, frame_transform

    robot = load_robot_with_warnings(robot_path)
    q = parse_vector(q_text, "--q", robot.n, revolute_mask(robot) if deg else None)
    target = robot.tool_frame if frame is None else frame
    T = frame_transform(robot, q, target)
    X = direct_geometric_model(robot, q, target)
    angles = [math.degrees(a) for a in X[3:]] if deg else [float(a) for a in X[3:]]
    data = {
        "frame": target,
        "position": [float(v) for v in X[:3]],
        "angles": angles,
        "angle_unit": "deg" if deg else "rad",
        "transform": T.tolist(),
    }
    write_json(json_target, json.dumps(data, indent=2) + "\n", "pose")
    if json_to_stdout(json_target):
        return
    unit = "deg" if deg else "rad"
    click.echo(f"frame {target}")
    click.echo("position m        " + "  ".join(_fixed(v, 9) for v in X[:3]))
    click.echo("gamma beta alpha  " + "  ".join(_fixed(v, 9) for v in angles) + f"  ({unit}, X-Y-Z fixed)")
    click.echo("transform 0T" + str(target) + ":")
    for row in T:
        click.echo("  " + "  ".join(_fixed(v, 12) for v in row))


@click.command()
@robot_option
@click.option(
    "--pose",
    "pose_text",
    required=True,
    help="Tool pose x,y,z,gamma,beta,alpha (m; rad, or deg with --deg; X-Y-Z fixed angles).",
)
@click.option("--near", "near_text", default=None, help="Reference joint values (default: middle of the limits).")
@click.option("--deg", is_flag=True, help="Angles in and out in degrees.")
@click.option(
    "--method",
    type=click.Choice(["auto", "closed", "numeric"]),
    default="auto",
    show_default=True,
    help="Closed form (6R, axes 2-3 parallel, spherical wrist: KR500, PUMA 560) or damped least squares.",
)
@click.option("--all", "show_all", is_flag=True, help="List every solution found.")
@json_option("every solution as JSON")
def ik(
    robot_path: Path | None,
    pose_text: str,
    near_text: str | None,
    deg: bool,
    method: str,
    show_all: bool,
    json_target: Path | None,
) -> None:
    """Inverse geometric model: the solution inside the limits closest to --near (eq. 2.24-2.42)."""
    from fswgen.kinematics.inverse_geometry import inverse_geometric_model

    robot = load_robot_with_warnings(robot_path)
    pose = parse_vector(pose_text, "--pose", 6, [False, False, False, True, True, True] if deg else None)
    near = (
        None if near_text is None else parse_vector(near_text, "--near", robot.n, revolute_mask(robot) if deg else None)
    )
    chosen, solutions = inverse_geometric_model(
        robot, pose, near, method, every_start=show_all or json_target is not None
    )
    data = {
        "q": joint_out(robot, chosen.q, deg),
        "unit": "deg" if deg else "rad",
        "solutions": [
            {"q": joint_out(robot, s.q, deg), "within_limits": s.within_limits, "residual": s.residual}
            for s in solutions
        ],
    }
    write_json(json_target, json.dumps(data, indent=2) + "\n", "solutions")
    if json_to_stdout(json_target):
        return
    click.echo("q = " + "  ".join(_fixed(v, 9) for v in joint_out(robot, chosen.q, deg)))
    if show_all:
        click.echo(f"{len(solutions)} solution{'' if len(solutions) == 1 else 's'}:")
        for s in solutions:
            flag = "" if s.within_limits else "  (outside limits)"
            click.echo("  " + "  ".join(_fixed(v, 9) for v in joint_out(robot, s.q, deg)) + flag)


def _fixed(value: float, digits: int) -> str:
    """A signed fixed-point number, without the minus of a value that rounds to zero."""
    text = f"{value: .{digits}f}"
    return f"{0.0: .{digits}f}" if float(text) == 0.0 else text


TRAJECTORY_OPTIONS = {
    "identification": {"duration", "seed"},
    "linear": {"duration", "seams", "start_text", "speed", "orientation_text", "direction_text", "deg", "ramp"},
    "circular": {"duration", "seams", "centre_text", "radius", "orientation_text", "deg"},
    "plunge": {"duration", "start_text", "speed", "process_path"},
    "excitation": {
        "seed",
        "harmonics",
        "period",
        "optimize",
        "drop_negligible",
        "iterations",
        "model_dir",
        "json_target",
    },
}


@click.command()
@click.argument("kind", type=click.Choice(["identification", "linear", "circular", "plunge", "excitation"]))
@robot_option
@click.option(
    "--out",
    "out_path",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="CSV file to write (t,q1..qn,qd1..qdn,qdd1..qddn).",
)
@click.option(
    "--duration",
    type=Finite(min=CYCLE),
    default=None,
    help="Seconds (default: 15 identification, 20 linear, 40 circular).",
)
@click.option(
    "--seams",
    type=click.Choice(["thesis", "front"]),
    default="thesis",
    show_default=True,
    help="Defaults of the seams: the thesis' tests IS1709J (linear: from -0.14,-2.007,0.942 along -x, 0.6 s "
    "ramps) and IS1006P (circle: r 0.03 about 2.01,0.35,0.942), or fswgen's earlier ones in front of the robot "
    "(from 1.95,0,0.9 along +x, no ramps; r 0.15 about 2.0,0,0.9).",
)
@click.option(
    "--start", "start_text", default=None, help="Linear seam start x,y,z (m). Default: --seams (plunge: the front one)."
)
@click.option("--centre", "centre_text", default=None, help="Circle centre x,y,z (m). Default: --seams.")
@click.option("--radius", type=POSITIVE, default=None, help="Circle radius (m). Default: --seams.")
@click.option(
    "--speed",
    type=Speed(),
    default="400mm/min",
    show_default=True,
    help="Linear seam speed with its unit: m/s, mm/s or mm/min.",
)
@click.option(
    "--orientation",
    "orientation_text",
    default=None,
    help="Constant tool orientation gamma,beta,alpha (X-Y-Z fixed angles, rad or --deg). "
    "Default: tool axis vertical, pointing down, x7 = -x0.",
)
@click.option("--direction", "direction_text", default=None, help="Linear seam direction x,y,z. Default: --seams.")
@click.option(
    "--ramp",
    type=Finite(min=0),
    default=None,
    help="Linear seam: start and end at rest through cosine velocity ramps this long (s). Default: --seams "
    "(0.6 for the thesis' tests, at most half the duration; 0 for the front seams).",
)
@click.option("--deg", is_flag=True, help="--orientation in degrees.")
@click.option("--seed", type=int, default=0, show_default=True, help="Identification and excitation seed.")
@click.option(
    "--harmonics", type=click.IntRange(min=1), default=5, show_default=True, help="excitation: harmonics per joint."
)
@click.option("--period", type=Finite(min=CYCLE), default=10.0, show_default=True, help="excitation: period (s).")
@click.option(
    "--optimize",
    type=click.Choice(["cond", "logdet"]),
    default="cond",
    show_default=True,
    help="excitation: minimise the stacked regressor's condition number, or maximise log det(W^T W).",
)
@click.option(
    "--drop-negligible",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="excitation: excite only the parameters a simplification kept (its simplified.json).",
)
@click.option(
    "--iterations", type=click.IntRange(min=1), default=150, show_default=True, help="excitation: optimiser iterations."
)
@model_dir_option
@json_option("the excitation report (condition number, per-parameter excitation)")
@click.option(
    "--process",
    "process_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="plunge: the force model that plans the depths (a --process file of fswgen simulate).",
)
@quiet_option
def trajectory(
    kind,
    robot_path,
    out_path,
    duration,
    seams,
    start_text,
    centre_text,
    radius,
    speed,
    orientation_text,
    direction_text,
    deg,
    ramp,
    seed,
    harmonics,
    period,
    optimize,
    drop_negligible,
    iterations,
    model_dir,
    json_target,
    process_path,
    quiet,
) -> None:
    """The thesis' test trajectories at the 12 ms cycle: identification, linear or circular seam, and the
    plunge-depth excitation of §4.5 (4000 -> 9000 N, a 16.7 mm/s z pulse at 4.1 s) for force identification."""
    from fswgen.kinematics.reference_trajectories import (
        FRONT_SEAMS,
        SeamSettings,
        circular_seam,
        identification_trajectory,
        linear_seam,
    )
    from fswgen.kinematics.trajectory import trajectory_csv

    given = {
        name
        for name in sorted(set().union(*TRAJECTORY_OPTIONS.values()))
        if click.get_current_context().get_parameter_source(name) == click.core.ParameterSource.COMMANDLINE
    }
    stray = sorted(given - TRAJECTORY_OPTIONS[kind])
    if stray:
        names = ", ".join("--" + n.removesuffix("_text").removesuffix("_path") for n in stray)
        verb = "does" if len(stray) == 1 else "do"
        raise FswgenError(f"trajectory {kind}: {names} {verb} not apply to this trajectory")
    robot = load_robot_with_warnings(robot_path)
    if kind == "excitation":
        _excitation(
            robot,
            out_path,
            harmonics,
            period,
            optimize,
            drop_negligible,
            iterations,
            seed,
            model_dir,
            json_target,
            quiet,
        )
        return
    defaults = FRONT_SEAMS if seams == "front" or kind == "plunge" else SeamSettings()
    if ramp is None:  # the default ramps, shortened to fit a seam shorter than two of them
        ramp = min(defaults.ramp, 0.5 * (duration or 20.0)) if kind == "linear" else 0.0
    settings = SeamSettings(
        start=tuple(parse_vector(start_text, "--start", 3)) if start_text else defaults.start,
        centre=tuple(parse_vector(centre_text, "--centre", 3)) if centre_text else defaults.centre,
        speed=speed,
        radius=defaults.radius if radius is None else radius,
        duration=duration,
        orientation=tuple(parse_vector(orientation_text, "--orientation", 3, [deg] * 3)) if orientation_text else None,
        direction=tuple(parse_vector(direction_text, "--direction", 3)) if direction_text else defaults.direction,
        ramp=ramp,
    )
    if kind != "identification":
        seconds = duration or {"linear": 20.0, "circular": 40.0, "plunge": 7.0}[kind]
        if 2 * ramp > seconds:  # checked before the work starts (linear_seam checks it too)
            raise FswgenError(f"--ramp: {ramp:g} s must be between 0 and half the duration ({seconds / 2:g} s)")
        Progress(quiet).stage(f"{kind} trajectory: {seconds:g} s of 12 ms points through the inverse geometric model")
    if kind == "plunge":
        from fswgen.fsw.environment import load_process
        from fswgen.fsw.excitation import ExcitationSettings, identification_seam

        if process_path is None:
            raise FswgenError("trajectory plunge: --process FILE is needed (the model that plans the depths)")
        excitation = ExcitationSettings(duration=duration or 7.0)
        traj = identification_seam(robot, load_process(process_path).model, settings, excitation)
    elif kind == "identification":
        traj = identification_trajectory(robot, duration or 15.0, seed=seed)
    elif kind == "linear":
        traj = linear_seam(robot, settings)
    else:
        traj = circular_seam(robot, settings)
    atomic_write_text(out_path, trajectory_csv(traj))
    rounded = ""
    if duration is not None and abs(traj.t[-1] - duration) > 1e-9:
        rounded = f" (--duration {duration:g} s rounded to the nearest whole number of 12 ms cycles)"
    click.echo(f"{kind} trajectory: {traj.t.size} samples over {traj.t[-1]:.3f} s{rounded} -> {out_path}")


def _excitation(
    robot, out_path, harmonics, period, optimize, drop_negligible, iterations, seed, model_dir, json_target, quiet
):
    """``trajectory excitation``: the optimised Fourier excitation, its CSV and report."""
    from fswgen.identify.excitation import ExcitationSettings, design_excitation, excitation_json
    from fswgen.kinematics.trajectory import trajectory_csv

    progress = Progress(quiet or json_to_stdout(json_target))
    settings = ExcitationSettings(harmonics, period, optimize, iterations=iterations, seed=seed)
    result = design_excitation(robot, settings, model_dir, drop_negligible, progress.stage, progress.steps)
    atomic_write_text(out_path, trajectory_csv(result.trajectory))
    with text_output(json_target):
        t = result.trajectory
        click.echo(
            f"excitation trajectory: {t.t.size} samples over {t.t[-1]:.3f} s, {harmonics} harmonics per joint, "
            f"{len(result.names)} regressor columns -> {out_path}"
        )
        click.echo(
            f"condition number of the stacked regressor: {result.condition:.1f} "
            f"(start {result.start_condition:.1f}, {result.iterations} iterations)"
        )
        worst = sorted(zip(result.sigma_per_unit_noise, result.names, strict=True), reverse=True)[:5]
        click.echo("least excited (sigma per 1 N m of torque noise): " + ", ".join(f"{n} {s:.3g}" for s, n in worst))
        write_json(json_target, json.dumps(excitation_json(result), indent=2, sort_keys=True) + "\n", "report")
