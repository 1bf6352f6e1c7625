"""The ``fswgen`` command line. The only module that reads arguments and prints.

Every error a user can cause is one line on stderr and exit code 2, no traceback.
"""

from __future__ import annotations

import dataclasses
import json
import math
import sys
from pathlib import Path
from typing import Any

import click
import numpy as np

from fswgen import __version__
from fswgen.errors import FswgenError
from fswgen.files import atomic_write_text, dump_json, model_for
from fswgen.inverse_geometry import inverse_geometric_model
from fswgen.kinematics import direct_geometric_model, frame_transform
from fswgen.model import SymbolicModel, model_to_json
from fswgen.robot import Robot, bundled_robot_path, load_robot


def _robot_option(function):
    return click.option(
        "--robot",
        "-r",
        "robot_path",
        type=click.Path(dir_okay=False, path_type=Path),
        default=None,
        help="Robot file (YAML). Default: the bundled KUKA KR500-2MT.",
    )(function)


def _load(robot_path: Path | None) -> Robot:
    robot = load_robot(robot_path if robot_path is not None else bundled_robot_path())
    for warning in robot.warnings:
        click.echo(f"warning: {warning}", err=True)
    return robot


def _vector(text: str, option: str, count: int, degrees_mask: list[bool] | None = None) -> np.ndarray:
    parts = [p for p in text.replace(",", " ").split() if p]
    if len(parts) != count:
        raise FswgenError(f"{option}: expected {count} values, got {len(parts)}")
    values = []
    for part in parts:
        try:
            value = float(part)
        except ValueError:
            raise FswgenError(f"{option}: '{part}' is not a number") from None
        if not math.isfinite(value):
            raise FswgenError(f"{option}: '{part}' is not finite")
        values.append(value)
    array = np.array(values)
    if degrees_mask is not None:
        array = np.where(degrees_mask, np.radians(array), array)
    return array


def _revolute_mask(robot: Robot) -> list[bool]:
    return [f.sigma == 0 for f in robot.joint_frames]


def _joint_out(robot: Robot, q, deg: bool) -> list[float]:
    return [math.degrees(v) if deg and rev else float(v) for v, rev in zip(q, _revolute_mask(robot), strict=True)]


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="fswgen")
def cli() -> None:
    """fswgen: a model compiler for model-based force control of industrial robots."""


@cli.command()
@_robot_option
@click.option("--json", "as_json", is_flag=True, help="Machine-readable output.")
@click.option(
    "--base",
    "with_base",
    is_flag=True,
    help="Also list the base parameters (derives the model, or reads generated/<robot>/model.json).",
)
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Folder of the model cache for --base (default generated/<robot>/).",
)
def info(robot_path: Path | None, as_json: bool, with_base: bool, out: Path | None) -> None:
    """Frames table, parameters, mass and CoM per body, limits, drives and warnings."""
    robot = _load(robot_path)
    data = _robot_summary(robot)
    model = model_for(robot, out)[0] if with_base else None
    if model is not None:
        data["base_parameters"] = [
            {"name": p.name, "expression": str(p.expression), "value": p.value} for p in model.base.parameters
        ]
    if as_json:
        click.echo(json.dumps(data, indent=2, sort_keys=True))
        return
    click.echo(_format_info(robot, data))
    if model is not None:
        click.echo("")
        click.echo(_format_base(model))


def _format_base(model: SymbolicModel) -> str:
    rows = [[p.name, f"{p.value:.10g}", str(p.expression)] for p in model.base.parameters]
    lines = [f"base parameters ({len(rows)}; R = regrouped, expressions in standard parameters):"]
    lines.append(_table(["name", "value", "expression"], rows))
    lines.append("eliminated: " + ", ".join(model.base.eliminated))
    return "\n".join(lines)


def _format_counts(model: SymbolicModel) -> str:
    rows = []
    totals = {"M": [0, 0], "H": [0, 0]}
    for name, comp in model.components.items():
        rows.append([name, str(comp.expanded), str(comp.compressed)])
        if name[0] in totals:
            totals[name[0]][0] += comp.expanded
            totals[name[0]][1] += comp.compressed
    lines = [_table(["component", "expanded", "compressed"], rows)]
    for key, (e, c) in totals.items():
        lines.append(f"total {key}: expanded {e}, compressed {c}")
    return "\n".join(lines)


@cli.command()
@_robot_option
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Output folder (default generated/<robot>/, relative to the working directory).",
)
@click.option(
    "--json",
    "json_copy",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Also write a copy of model.json here.",
)
@click.option("--force", is_flag=True, help="Recompute even when the cached model matches the robot file.")
@click.option("--quiet", is_flag=True, help="Print only where the model went.")
def derive(robot_path: Path | None, out: Path | None, json_copy: Path | None, force: bool, quiet: bool) -> None:
    """Symbolic M, H, G in harmonic form with base parameters -> generated/<robot>/model.json."""
    import time

    robot = _load(robot_path)
    start = time.perf_counter()
    model, cached, path = model_for(robot, out, force)
    elapsed = time.perf_counter() - start
    if json_copy is not None:
        atomic_write_text(json_copy, dump_json(model_to_json(model)))
    if not quiet:
        click.echo(_format_counts(model))
        click.echo(f"base parameters: {len(model.base.parameters)}")
    how = "read from cache" if cached else "derived"
    click.echo(f"model {how} in {elapsed:.2f} s: {path}")


def _robot_summary(robot: Robot) -> dict[str, Any]:
    bodies = []
    for body in robot.inertia:
        com = body.center_of_mass()
        bodies.append(
            {
                "j": body.j,
                "M": body.M,
                "com": None if com is None else [float(c) for c in com],
                "parameters": {
                    k: getattr(body, k) for k in ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M", "Ia")
                },
            }
        )
    summary: dict[str, Any] = {
        "name": robot.name,
        "source": robot.source,
        "sha256": robot.sha256,
        "joints": robot.n,
        "tool_frame": robot.tool_frame,
        "gravity": list(robot.gravity),
        "frames": [
            {
                "j": f.j,
                "ant": f.ant,
                "sigma": f.sigma,
                "mu": f.mu,
                **{k: str(getattr(f, k)) for k in ("gamma", "b", "alpha", "d", "theta", "r")},
            }
            for f in robot.frames
        ],
        "geometry": dict(sorted(robot.geometry.items())),
        "bodies": bodies,
        "total_mass": sum(b.M for b in robot.inertia),
        "friction": [{"Fc": f.Fc, "Fv": f.Fv} for f in robot.friction],
        "limits": {"q": robot.limits.q, "qd": robot.limits.qd, "qdd": robot.limits.qdd},
        "joint_torques": {str(j): str(e) for j, e in robot.joint_torques.items()},
        "warnings": list(robot.warnings),
    }
    if robot.drives is not None:
        d = robot.drives
        summary["drives"] = {
            "ratio": d.ratio,
            "rotor_inertia": d.rotor_inertia,
            "stiffness": d.stiffness,
            "damping": d.damping,
            "torque_constant": d.torque_constant,
            "friction": [{"Fc": f.Fc, "Fv": f.Fv} for f in d.friction],
        }
    return summary


def _table(headers: list[str], rows: list[list[str]]) -> str:
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(headers)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(headers, widths, strict=True))]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
    return "\n".join(lines)


def _format_info(robot: Robot, data: dict[str, Any]) -> str:
    out = [
        f"robot {robot.name}  ({robot.n} joints, tool frame {robot.tool_frame})",
        f"file  {robot.source}",
        f"sha256 {robot.sha256}",
        f"gravity {list(robot.gravity)} m/s^2 in frame 0",
        "",
        "frames (modified DH, Khalil-Kleinfinger):",
    ]
    rows = [
        [
            str(f["j"]),
            str(f["ant"]),
            str(f["sigma"]),
            str(f["mu"]),
            f["gamma"],
            f["b"],
            f["alpha"],
            f["d"],
            f["theta"],
            f["r"],
        ]
        for f in data["frames"]
    ]
    out.append(_table(["j", "ant", "sigma", "mu", "gamma", "b", "alpha", "d", "theta", "r"], rows))
    out += ["", "geometry:"] + [f"  {k} = {v:g}" for k, v in data["geometry"].items()]
    out += ["", "bodies (standard parameters about O_j in frame j):"]
    rows = []
    for body in data["bodies"]:
        p = body["parameters"]
        com = "-" if body["com"] is None else "[" + ", ".join(f"{c:.4f}" for c in body["com"]) + "]"
        rows.append(
            [str(body["j"]), f"{p['M']:g}", com] + [f"{p[k]:g}" for k in ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "Ia")]
        )
    out.append(_table(["j", "M kg", "CoM m (frame j)", "XX", "XY", "XZ", "YY", "YZ", "ZZ", "Ia"], rows))
    out.append(f"total mass {data['total_mass']:g} kg")
    out += ["", "limits:"]
    rows = []
    for i, f in enumerate(robot.joint_frames):
        unit = ("deg", "deg/s", "deg/s^2") if f.sigma == 0 else ("m", "m/s", "m/s^2")
        scale = math.degrees(1) if f.sigma == 0 else 1.0
        cells = [f"q{i + 1}", f.kind]
        for key, u in zip(("q", "qd", "qdd"), unit, strict=True):
            lo, hi = getattr(robot.limits, key)[i]
            cells.append(f"[{lo * scale:.6g}, {hi * scale:.6g}] {u}")
        fr = robot.friction[i]
        cells.append(f"Fc {fr.Fc:g}, Fv {fr.Fv:g}")
        rows.append(cells)
    out.append(_table(["joint", "type", "q", "qd", "qdd", "friction"], rows))
    if robot.drives is not None:
        d = robot.drives
        out += ["", "drives (theta_motor = N theta_l, Gamma = Kr (theta_l - q)):", "  N ="]
        out += ["    [" + ", ".join(f"{v:8g}" for v in row) + "]" for row in d.ratio]
        for name in ("rotor_inertia", "stiffness", "damping", "torque_constant"):
            out.append(f"  {name} = [" + ", ".join(f"{v:g}" for v in getattr(d, name)) + "]")
        out.append("  motor friction = [" + ", ".join(f"(Fc {f.Fc:g}, Fv {f.Fv:g})" for f in d.friction) + "]")
    if robot.joint_torques:
        out += ["", "joint torques (added to T):"]
        out += [f"  {j}: {e}" for j, e in robot.joint_torques.items()]
    out += ["", "warnings:" if robot.warnings else "warnings: none"]
    out += [f"  {w}" for w in robot.warnings]
    return "\n".join(out)


@cli.command()
@_robot_option
@click.option("--q", "q_text", required=True, help="Joint values, comma separated (rad, m).")
@click.option("--deg", is_flag=True, help="Revolute joints and output angles in degrees.")
@click.option("--frame", type=int, default=None, help="Frame number (default: the tool frame).")
@click.option("--json", "as_json", is_flag=True, help="Machine-readable output.")
def fk(robot_path: Path | None, q_text: str, deg: bool, frame: int | None, as_json: bool) -> None:
    """Direct geometric model: X = [Px, Py, Pz, gamma, beta, alpha] of a frame (eq. 2.17-2.21)."""
    robot = _load(robot_path)
    q = _vector(q_text, "--q", robot.n, _revolute_mask(robot) if deg else None)
    target = robot.tool_frame if frame is None else frame
    T = frame_transform(robot, q, target)
    X = direct_geometric_model(robot, q, target)
    angles = [math.degrees(a) for a in X[3:]] if deg else [float(a) for a in X[3:]]
    if as_json:
        click.echo(
            json.dumps(
                {
                    "frame": target,
                    "position": [float(v) for v in X[:3]],
                    "angles": angles,
                    "angle_unit": "deg" if deg else "rad",
                    "transform": T.tolist(),
                },
                indent=2,
            )
        )
        return
    unit = "deg" if deg else "rad"
    click.echo(f"frame {target}")
    click.echo("position m        " + "  ".join(f"{v: .9f}" for v in X[:3]))
    click.echo("gamma beta alpha  " + "  ".join(f"{v: .9f}" for v in angles) + f"  ({unit}, X-Y-Z fixed)")
    click.echo("transform 0T" + str(target) + ":")
    for row in T:
        click.echo("  " + "  ".join(f"{v: .12f}" for v in row))


@cli.command()
@_robot_option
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
    help="Closed form (KR500 structure) or damped least squares.",
)
@click.option("--all", "show_all", is_flag=True, help="List every solution found.")
@click.option("--json", "as_json", is_flag=True, help="Machine-readable output.")
def ik(
    robot_path: Path | None,
    pose_text: str,
    near_text: str | None,
    deg: bool,
    method: str,
    show_all: bool,
    as_json: bool,
) -> None:
    """Inverse geometric model: the solution inside the limits closest to --near (eq. 2.24-2.42)."""
    robot = _load(robot_path)
    pose = _vector(pose_text, "--pose", 6, [False, False, False, True, True, True] if deg else None)
    near = None if near_text is None else _vector(near_text, "--near", robot.n, _revolute_mask(robot) if deg else None)
    chosen, solutions = inverse_geometric_model(robot, pose, near, method)
    if as_json:
        click.echo(
            json.dumps(
                {
                    "q": _joint_out(robot, chosen.q, deg),
                    "unit": "deg" if deg else "rad",
                    "solutions": [
                        {"q": _joint_out(robot, s.q, deg), "within_limits": s.within_limits, "residual": s.residual}
                        for s in solutions
                    ],
                },
                indent=2,
            )
        )
        return
    click.echo("q = " + "  ".join(f"{v: .9f}" for v in _joint_out(robot, chosen.q, deg)))
    if show_all:
        click.echo(f"{len(solutions)} solutions:")
        for s in solutions:
            flag = "" if s.within_limits else "  (outside limits)"
            click.echo("  " + "  ".join(f"{v: .9f}" for v in _joint_out(robot, s.q, deg)) + flag)


def _settings_options(function):
    for option in reversed(
        [
            click.option("--kt", type=float, default=None, help="Step 2 factor (eq. 3.31). Default 0.05."),
            click.option("--kp", type=float, default=None, help="Step 3 factor (eq. 3.32). Default 0.01."),
            click.option(
                "--kw", type=float, default=None, help="Factor on the products M_ki qdd_i of T (eq. 3.40). Default 0."
            ),
            click.option(
                "--norm",
                type=click.Choice(["max", "sum", "rms"]),
                default=None,
                help="Mapping g of eq. 3.31. Default max.",
            ),
            click.option(
                "--trajectory",
                "trajectories",
                multiple=True,
                type=click.Path(dir_okay=False, path_type=Path),
                help="Trajectory CSV (repeatable): the box becomes the union of their ranges; errors along each.",
            ),
            click.option(
                "--margin",
                type=float,
                default=0.0,
                show_default=True,
                help="Widen the trajectories' box by this fraction of each interval's width on both sides.",
            ),
            click.option(
                "--points",
                type=click.IntRange(1),
                default=100_000,
                show_default=True,
                help="Random states for the error analysis.",
            ),
            click.option("--seed", type=int, default=0, show_default=True, help="Seed of the random states."),
            click.option(
                "--out",
                type=click.Path(file_okay=False, path_type=Path),
                default=None,
                help="Output folder (default generated/<robot>/).",
            ),
            click.option("--quiet", is_flag=True, help="No progress display."),
        ]
    ):
        function = option(function)
    return function


def _check_factor(name: str, value: float) -> float:
    if not math.isfinite(value) or value < 0:
        raise FswgenError(f"--{name}: must be a non-negative number, got {value}")
    return value


def _run_simplification(
    robot_path, kt, kp, kw, norm, trajectories, margin, points, seed, out, quiet, defaults: dict | None = None
):
    """Load or derive the model, simplify it over the box, analyse the errors."""
    from fswgen.accuracy import ModelPair
    from fswgen.simplify.box import box_from_limits, box_from_trajectories
    from fswgen.simplify.steps import Settings, simplify
    from fswgen.trajectory import read_trajectory

    defaults = defaults or {}
    settings = Settings(
        kt=_check_factor("kt", kt if kt is not None else defaults.get("kt", 0.05)),
        kp=_check_factor("kp", kp if kp is not None else defaults.get("kp", 0.01)),
        kw=_check_factor("kw", kw if kw is not None else defaults.get("kw", 0.0)),
        norm=norm if norm is not None else defaults.get("norm", "max"),
    )
    robot = _load(robot_path)
    trajs = [read_trajectory(p, robot.n) for p in trajectories]
    box = box_from_trajectories(robot, trajs, margin) if trajs else box_from_limits(robot)
    stages = ["model", "simplify", "errors"] + [f"trajectory {t.name}" for t in trajs]
    results: dict = {}
    with click.progressbar(
        stages, label="fswgen", file=sys.stderr, item_show_func=lambda s: s or "", hidden=quiet
    ) as bar:
        for stage in bar:
            if stage == "model":
                results["model"] = model_for(robot, out)[0]
            elif stage == "simplify":
                results["result"] = simplify(results["model"], box, settings)
                results["pair"] = ModelPair(results["result"])
            elif stage == "errors":
                results["errors"] = results["pair"].errors(*box.sample(points, seed))
            else:
                t = trajs[stages.index(stage) - 3]
                results.setdefault("trajectories", {})[t.name] = results["pair"].errors(t.q, t.qd, t.qdd)
    return robot, results["result"], results["errors"], results.get("trajectories", {})


@cli.command(name="simplify")
@_robot_option
@_settings_options
@click.option(
    "--json",
    "json_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Write the report (fswgen-report/1) here.",
)
@click.option(
    "--markdown",
    "markdown_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Write a Markdown report here.",
)
@click.option(
    "--plots",
    "plots_dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Write PNGs here: components along each trajectory, histogram of term-norm ratios.",
)
@click.option(
    "--histogram",
    "histogram_component",
    default=None,
    help="Component of the term-norm histogram (default M44, or M11 for robots with fewer joints).",
)
def simplify_command(
    robot_path,
    kt,
    kp,
    kw,
    norm,
    trajectories,
    margin,
    points,
    seed,
    out,
    quiet,
    json_path,
    markdown_path,
    plots_dir,
    histogram_component,
) -> None:
    """Interval simplification (steps 1-3, kw) with its error analysis -> generated/<robot>/simplified.json."""
    from fswgen.files import output_dir
    from fswgen.report import console_table, markdown_report, report_json, simplified_json

    robot, result, errors, trajs = _run_simplification(
        robot_path, kt, kp, kw, norm, trajectories, margin, points, seed, out, quiet
    )
    target = output_dir(robot, out) / "simplified.json"
    atomic_write_text(target, dump_json(simplified_json(result)))
    if json_path is not None:
        atomic_write_text(json_path, dump_json(report_json(result, errors, points, seed, trajs)))
    if markdown_path is not None:
        atomic_write_text(markdown_path, markdown_report(result, errors, trajs))
    if plots_dir is not None:
        _write_plots(robot, result, trajectories, plots_dir, histogram_component)
    click.echo(console_table(result, errors, trajs))
    click.echo(f"simplified model: {target}")
    if plots_dir is not None:
        click.echo(f"plots: {plots_dir}")
    for label, path in (("report", json_path), ("markdown report", markdown_path)):
        if path is not None:
            click.echo(f"{label}: {path}")


def _write_plots(robot, result, trajectory_paths, plots_dir: Path, component: str | None) -> None:
    from fswgen import plots
    from fswgen.accuracy import ModelPair
    from fswgen.files import atomic_write_bytes
    from fswgen.trajectory import read_trajectory

    name = component or ("M44" if robot.n >= 4 else "M11")
    if name not in result.steps:
        raise FswgenError(f"--histogram: no component '{name}' (e.g. M11, M21, H1)")
    atomic_write_bytes(
        plots_dir / f"histogram_{name}.png", plots.ratio_histogram(result.steps[name].ratios, name, result.settings.kt)
    )
    pair = ModelPair(result)
    m_names = [c for c in ("M11", "M21", "M22", "M41") if c in result.steps]
    for path in trajectory_paths:
        traj = read_trajectory(path, robot.n)
        stem = Path(path).stem
        atomic_write_bytes(plots_dir / f"{stem}_M.png", plots.components_along(pair, traj, m_names))
        atomic_write_bytes(
            plots_dir / f"{stem}_T.png", plots.components_along(pair, traj, [f"T{i}" for i in range(1, robot.n + 1)])
        )


def _float_list(text: str, option: str) -> list[float]:
    values = []
    for part in text.split(","):
        try:
            values.append(_check_factor(option, float(part)))
        except ValueError:
            raise FswgenError(f"--{option}: '{part}' is not a number") from None
    return values


@cli.command()
@_robot_option
@click.option(
    "--kt", "kt_text", default="0,0.01,0.03,0.05,0.1,0.15", show_default=True, help="kt values, comma separated."
)
@click.option("--kp", "kp_text", default="0.01", show_default=True, help="kp values, comma separated.")
@click.option("--kw", type=float, default=0.0, show_default=True)
@click.option("--norm", type=click.Choice(["max", "sum", "rms"]), default="max", show_default=True)
@click.option(
    "--trajectory",
    "trajectories",
    multiple=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="Trajectory CSV (repeatable): box from their ranges.",
)
@click.option("--margin", type=float, default=0.0, show_default=True)
@click.option("--points", type=click.IntRange(1), default=100_000, show_default=True)
@click.option("--seed", type=int, default=0, show_default=True)
@click.option(
    "--out",
    "out_dir",
    required=True,
    type=click.Path(file_okay=False, path_type=Path),
    help="Folder for pareto.csv and pareto.png.",
)
@click.option("--quiet", is_flag=True)
@click.option(
    "--model-dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Folder of the model cache (default generated/<robot>/).",
)
def pareto(
    robot_path, kt_text, kp_text, kw, norm, trajectories, margin, points, seed, out_dir, quiet, model_dir
) -> None:
    """Terms of M and H vs global RMS error over a grid of (kt, kp) (Fig. 3.12)."""
    from fswgen import plots
    from fswgen.accuracy import ModelPair
    from fswgen.files import atomic_write_bytes
    from fswgen.report import totals
    from fswgen.simplify.box import box_from_limits, box_from_trajectories
    from fswgen.simplify.steps import Settings, simplify
    from fswgen.trajectory import read_trajectory

    kts, kps = _float_list(kt_text, "kt"), _float_list(kp_text, "kp")
    robot = _load(robot_path)
    trajs = [read_trajectory(p, robot.n) for p in trajectories]
    box = box_from_trajectories(robot, trajs, margin) if trajs else box_from_limits(robot)
    model = model_for(robot, model_dir)[0]
    states = box.sample(points, seed)
    rows = []
    grid = [(kt, kp) for kp in kps for kt in kts]
    with click.progressbar(grid, label="pareto", file=sys.stderr, hidden=quiet) as bar:
        for kt, kp in bar:
            result = simplify(model, box, Settings(kt, kp, kw, norm))
            errors = ModelPair(result).errors(*states)
            t = totals(result)
            rows.append(
                {
                    "kt": kt,
                    "kp": kp,
                    "terms_M": t["M"]["simplified"],
                    "terms_H": t["H"]["simplified"],
                    "rms_M": errors.global_rms["M"],
                    "rms_H": errors.global_rms["H"],
                    "rms_T": errors.global_rms["T"],
                }
            )
    header = ["kt", "kp", "terms_M", "terms_H", "rms_M", "rms_H", "rms_T"]
    csv_text = ",".join(header) + "\n" + "".join(",".join(f"{r[h]:.10g}" for h in header) + "\n" for r in rows)
    atomic_write_text(out_dir / "pareto.csv", csv_text)
    atomic_write_bytes(out_dir / "pareto.png", plots.pareto_figure(rows))
    for r in rows:
        click.echo(
            f"kt {r['kt']:<6g} kp {r['kp']:<6g} terms M {r['terms_M']:4d} H {r['terms_H']:4d}  "
            f"RMS M {100 * r['rms_M']:.3g} % H {100 * r['rms_H']:.3g} % T {100 * r['rms_T']:.3g} %"
        )
    click.echo(f"pareto: {out_dir / 'pareto.csv'}, {out_dir / 'pareto.png'}")


@cli.command()
@_robot_option
@click.option(
    "--budget",
    "budget_path",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="Budget file (YAML): global / components / trajectories RMS limits, optional settings.",
)
@_settings_options
def check(robot_path, budget_path, kt, kp, kw, norm, trajectories, margin, points, seed, out, quiet) -> None:
    """CI gate: exit 0 when every RMS budget holds, 1 listing every violation, 2 on bad input."""
    from fswgen.budget import load_budget, violations
    from fswgen.model import component_names

    robot = _load(robot_path)
    names = component_names(robot.n) + [f"T{i}" for i in range(1, robot.n + 1)]
    budget = load_budget(budget_path, names)
    paths = list(trajectories) + [Path(p) for p in budget.trajectories if Path(p) not in set(trajectories)]
    _, result, errors, trajs = _run_simplification(
        robot_path, kt, kp, kw, norm, tuple(paths), margin, points, seed, out, quiet, budget.settings
    )
    trajs = {**trajs, **{p: trajs[str(Path(p))] for p in budget.trajectories if str(Path(p)) in trajs}}
    found = violations(budget, errors, trajs)
    s = result.settings
    click.echo(
        f"{robot.name}: kt {s.kt:g}, kp {s.kp:g}, kw {s.kw:g}, norm {s.norm}; global RMS error "
        + ", ".join(f"{k} {100 * v:.4g} %" for k, v in errors.global_rms.items())
    )
    if found:
        for line in found:
            click.echo(f"VIOLATION {line}")
        click.echo(f"{len(found)} budget(s) violated ({budget.path})")
        sys.exit(1)
    click.echo(f"all budgets hold ({budget.path})")


@cli.command()
@click.argument("kind", type=click.Choice(["identification", "linear", "circular", "plunge"]))
@_robot_option
@click.option(
    "--out",
    "out_path",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="CSV file to write (t,q1..qn,qd1..qdn,qdd1..qddn).",
)
@click.option(
    "--duration",
    type=click.FloatRange(min=0.012, min_open=False),
    default=None,
    help="Seconds (default: 15 identification, 20 linear, 40 circular).",
)
@click.option("--start", "start_text", default=None, help="Linear seam start x,y,z (m). Default 1.95,0,0.9.")
@click.option("--centre", "centre_text", default=None, help="Circle centre x,y,z (m). Default 2.0,0,0.9.")
@click.option(
    "--radius", type=click.FloatRange(min=0, min_open=True), default=0.15, show_default=True, help="Circle radius (m)."
)
@click.option(
    "--speed",
    type=click.FloatRange(min=0, min_open=True),
    default=400.0,
    show_default=True,
    help="Linear seam speed (mm/min).",
)
@click.option("--seed", type=int, default=0, show_default=True, help="Identification trajectory seed.")
@click.option(
    "--process",
    "process_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="plunge: the force model that plans the depths (a --process file of fswgen simulate).",
)
def trajectory(
    kind, robot_path, out_path, duration, start_text, centre_text, radius, speed, seed, process_path
) -> None:
    """The thesis' test trajectories at the 12 ms cycle: identification, linear or circular seam, and the
    plunge-depth excitation of §4.5 (4000 -> 9000 N, a 16.7 mm/s z pulse at 4.1 s) for force identification."""
    from fswgen.paths import SeamSettings, circular_seam, identification_trajectory, linear_seam
    from fswgen.trajectory import trajectory_csv

    robot = _load(robot_path)
    defaults = SeamSettings()
    settings = SeamSettings(
        start=tuple(_vector(start_text, "--start", 3)) if start_text else defaults.start,
        centre=tuple(_vector(centre_text, "--centre", 3)) if centre_text else defaults.centre,
        speed=speed / 60000.0,
        radius=radius,
        duration=duration,
        near=defaults.near if robot.n == 6 else tuple(0.5 * (lo + hi) for lo, hi in robot.limits.q),
    )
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
    click.echo(f"{kind} trajectory: {traj.t.size} samples over {traj.t[-1]:.3f} s -> {out_path}")


@cli.command()
@_robot_option
@click.option("--kt", type=float, default=None, help="Step 2 factor (default 0.05).")
@click.option("--kp", type=float, default=None, help="Step 3 factor (default 0.01).")
@click.option("--kw", type=float, default=None, help="kw factor on M_ki qdd_i of T (default 0).")
@click.option("--norm", type=click.Choice(["max", "sum", "rms"]), default=None, help="Mapping g of eq. 3.31.")
@click.option(
    "--from",
    "from_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Emit this simplified.json instead of simplifying again.",
)
@click.option("--lang", default="c,numba", show_default=True, help="Comma-separated: c, numba.")
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Output folder (default generated/<robot>/).",
)
def emit(robot_path, kt, kp, kw, norm, from_path, lang, out) -> None:
    """C99 and numba code of the exact and the simplified model (M, H, G, T, Me, Ms, Hs, Ts)."""
    from fswgen.emit.program import c_files, emit_model, numba_file
    from fswgen.files import output_dir
    from fswgen.simplify.box import box_from_limits
    from fswgen.simplify.steps import Settings, simplify

    languages = [x.strip() for x in lang.split(",") if x.strip()]
    for x in languages:
        if x not in ("c", "numba"):
            raise FswgenError(f"--lang: unknown language '{x}' (c, numba)")
    robot = _load(robot_path)
    model = model_for(robot, out)[0]
    if from_path is not None:
        if any(v is not None for v in (kt, kp, kw, norm)):
            raise FswgenError("--from: give either --from or --kt/--kp/--kw/--norm, not both")
        result = _simplification_from_file(from_path, model)
    else:
        settings = Settings(
            kt=_check_factor("kt", 0.05 if kt is None else kt),
            kp=_check_factor("kp", 0.01 if kp is None else kp),
            kw=_check_factor("kw", 0.0 if kw is None else kw),
            norm=norm or "max",
        )
        result = simplify(model, box_from_limits(robot), settings)
    emitted = emit_model(model, result)
    files = {}
    if "c" in languages:
        files.update(c_files(model, result, emitted))
    if "numba" in languages:
        files.update(numba_file(model, result, emitted))
    folder = output_dir(robot, out)
    for name in sorted(files):
        atomic_write_text(folder / name, files[name])
        click.echo(f"wrote {folder / name}")


def _simplification_from_file(path: Path, model: SymbolicModel):
    import numpy as np

    from fswgen.model import model_from_json
    from fswgen.simplify.box import Box
    from fswgen.simplify.steps import Settings, Simplification

    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise FswgenError(f"{path}: no such file") from None
    except (OSError, ValueError) as exc:
        raise FswgenError(f"{path}: not a readable JSON file ({exc})") from None
    if not isinstance(data, dict) or "settings" not in data or data.get("format") != "fswgen-model/1":
        raise FswgenError(f"{path}: not a simplified model (fswgen simplify writes simplified.json)")
    if data.get("robot", {}).get("sha256") != model.robot.sha256:
        raise FswgenError(f"{path}: robot.sha256: made from another robot file than {model.robot.source}")
    try:
        simplified = model_from_json(data, model.robot)
        st = data["settings"]
        settings = Settings(float(st["kt"]), float(st["kp"]), float(st["kw"]), str(st["norm"]))
        box = Box(*(np.array(st["box"][k], dtype=float) for k in ("q", "qd", "qdd")), st.get("box_source", "file"))
        kw_removed = {int(k[1:]) - 1: tuple(int(m[2:]) - 1 for m in v) for k, v in data.get("kw_removed", {}).items()}
    except (KeyError, ValueError, TypeError) as exc:
        raise FswgenError(f"{path}: malformed simplified model ({exc})") from None
    return Simplification(
        model, simplified, settings, box, {}, tuple(data.get("negligible_parameters", [])), (), kw_removed
    )


@cli.command()
@_robot_option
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
    "--encoder-resolution", type=float, default=None, help="Link-side encoder step [rad] (overrides --noise)."
)
@click.option("--current-noise", type=float, default=None, help="Current noise std [A] (overrides --noise).")
@click.option("--force-noise", type=float, default=None, help="Fz sensor noise std [N] (overrides --noise).")
@click.option("--seed", type=int, default=1, show_default=True, help="Seed of the sensor noise.")
@click.option(
    "--out",
    "log_path",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="Log CSV, one row per 12 ms.",
)
@click.option(
    "--model-dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Folder of the model cache and the compiled cell module <robot>_cell[_simplified].py "
    "(default generated/<robot>/).",
)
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
    help="Axial-force control in base z with this design (fswgen design-force --json); needs --process.",
)
@click.option("--fz", type=float, default=9000.0, show_default=True, help="Desired axial force (N).")
@click.option("--fz-initial", type=float, default=2000.0, show_default=True, help="Force at the start (N).")
@click.option("--fz-step", type=float, default=0.2, show_default=True, help="When the desired force steps (s).")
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
) -> None:
    """Closed-loop simulation of the flexible robot with the cabinet's cascaded controller (§5.6)."""
    from fswgen.evaluate import NumericModel
    from fswgen.files import output_dir
    from fswgen.observer import EmittedObserver
    from fswgen.sim.cell import load_cell
    from fswgen.sim.controller import CascadeController
    from fswgen.sim.plant import Plant
    from fswgen.sim.simulator import SimSettings
    from fswgen.sim.simulator import simulate as run
    from fswgen.sim.wrench import parse_wrench
    from fswgen.trajectory import read_trajectory

    robot = _load(robot_path)
    traj = read_trajectory(trajectory_path, robot.n)
    on_tool = parse_wrench(wrench_spec) if wrench_spec else None
    process = None
    if process_path is not None:
        from fswgen.fsw.environment import load_process

        process = load_process(process_path)
    if compensate and observer == "none":
        raise FswgenError("--compensate needs an observer (--observer simplified or full)")
    model = model_for(robot, model_dir)[0]
    simplification = None
    if observer == "simplified":
        from fswgen.simplify.box import box_from_limits
        from fswgen.simplify.steps import Settings, simplify

        simplification = simplify(model, box_from_limits(robot), Settings())
    # one compiled module: the emitted exact model for the plant, the emitted observer, the kernel
    name = f"{robot.name}_cell" + ("_simplified" if simplification is not None else "")
    cell = load_cell(model, simplification, output_dir(robot, model_dir), name)
    numeric = NumericModel(model)
    settings = SimSettings.realistic(seed) if noise else SimSettings(seed=seed)
    overrides = {"encoder_resolution": encoder_resolution, "current_noise": current_noise, "force_noise": force_noise}
    for field_name, value in overrides.items():
        if value is not None:
            if not (np.isfinite(value) and value >= 0):
                raise FswgenError(f"--{field_name.replace('_', '-')}: {value} must be finite and >= 0")
            settings = dataclasses.replace(settings, **{field_name: value})
    fe = (lambda t: -on_tool(t)) if on_tool is not None else None
    estimator = EmittedObserver(cell, robot, traj.q[0]) if observer != "none" else None
    plant = Plant(numeric, cell)
    force_loop, initial = None, None
    if force_path is not None:
        from fswgen.force.loop import load_controller, loop_from_file, pressing_direction

        if process is None:
            raise FswgenError("--force-control needs --process (the workpiece to press on)")
        reference = lambda t: fz if t >= fz_step else fz_initial  # noqa: E731
        force_loop = loop_from_file(load_controller(force_path), reference, pressing_direction(robot, traj))
        force_loop.start(fz_initial)
        initial = fz_initial
    log = run(
        plant,
        CascadeController(numeric),
        traj,
        fe,
        settings,
        estimator,
        compensate,
        process=process,
        correction=force_loop,
        initial_force=initial,
    )
    n = robot.n
    names = (
        ["t"]
        + [f"q{j}" for j in range(1, n + 1)]
        + [f"qd{j}" for j in range(1, n + 1)]
        + [f"thetal{j}" for j in range(1, n + 1)]
        + [f"dthetal{j}" for j in range(1, n + 1)]
        + [f"I{j}" for j in range(1, n + 1)]
        + ["Fzm"]
        + ["Fx", "Fy", "Fz", "Cx", "Cy", "Cz", "Pxd", "Pyd", "Pzd", "Px", "Py", "Pz"]
    )
    columns = [
        log.t,
        log.q,
        log.qd,
        log.theta_l,
        log.dtheta_l,
        log.current,
        log.fz_measured,
        -log.wrench,
        log.tool_desired,
        log.tool,
    ]
    if log.plunge is not None:
        names.append("dp")
        columns.append(log.plunge)
    estimate = log.estimate
    if estimate is not None:
        names += (
            [f"qhat{j}" for j in range(1, n + 1)]
            + [f"{c}_hat" for c in ("Fx", "Fy", "Fz", "Cx", "Cy", "Cz")]
            + ["Px_hat", "Py_hat", "Pz_hat"]
        )
        columns += [estimate.q, estimate.wrench, estimate.tool]
    table = np.column_stack(columns)
    lines = [",".join(names)] + [",".join(f"{v:.12g}" for v in row) for row in table]
    atomic_write_text(log_path, "\n".join(lines) + "\n")
    if plots_dir is not None:
        from fswgen import plots
        from fswgen.files import atomic_write_bytes

        for name, data in plots.simulation_figures(log, estimate).items():
            atomic_write_bytes(plots_dir / name, data)
    error = np.linalg.norm(log.tool - log.tool_desired, axis=1)
    click.echo(
        f"simulated {log.t[-1] - log.t[0]:.3f} s: {len(log.t)} log rows -> {log_path}; tool path error "
        f"RMS {1000 * np.sqrt(np.mean(error**2)):.3f} mm, max {1000 * error.max():.3f} mm"
    )


def _filter_options(function):
    for option in reversed(
        [
            click.option("--rpm", type=float, default=1100.0, show_default=True, help="Spindle speed Ω (band-stops)."),
            click.option("--median", type=int, default=5, show_default=True, help="Median window (samples, odd)."),
            click.option("--average", type=int, default=5, show_default=True, help="Moving average (samples, odd)."),
            click.option("--lowpass", type=float, default=8.3, show_default=True, help="Butterworth cut-off (Hz)."),
        ]
    ):
        function = option(function)
    return function


def _filters(rpm, median, average, lowpass):
    from fswgen.fsw.filters import FilterSettings

    settings = FilterSettings(median=median, average=average, spindle_rpm=rpm, lowpass=lowpass)
    settings.check()
    return settings


@cli.command(name="filter")
@click.argument("log_path", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--out", "out_path", required=True, type=click.Path(dir_okay=False, path_type=Path))
@click.option("--columns", default=None, help="Comma-separated columns to filter (default: all but t).")
@_filter_options
def filter_command(log_path, out_path, columns, rpm, median, average, lowpass) -> None:
    """Zero-phase filtering of a log (§4.5): band-stops at Ω/60 and 2Ω/60, median, average, low-pass."""
    from fswgen.fsw.filters import filter_signal
    from fswgen.table import read_table, sampling_period

    settings = _filters(rpm, median, average, lowpass)
    header, table = read_table(log_path)
    if "t" not in header:
        raise FswgenError(f"{log_path}: line 1: missing column t")
    t = table[:, header.index("t")]
    period = sampling_period(t, log_path)
    chosen = (
        [c for c in header if c != "t"] if columns is None else [c.strip() for c in columns.split(",") if c.strip()]
    )
    for c in chosen:
        if c not in header or c == "t":
            raise FswgenError(f"--columns: '{c}' is not a column of {log_path} (other than t)")
    index = [header.index(c) for c in chosen]
    out = table.copy()
    out[:, index] = filter_signal(table[:, index], period, settings)
    lines = [",".join(header)] + [",".join(f"{v:.12g}" for v in row) for row in out]
    atomic_write_text(out_path, "\n".join(lines) + "\n")
    click.echo(f"filtered {len(chosen)} columns of {t.size} rows -> {out_path}")


@cli.command()
@click.argument("log_path", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--model", "kind", type=click.Choice(["linear", "nonlinear", "static"]), required=True)
@click.option(
    "--plunge",
    "method",
    type=click.Choice(["observer", "flexibility", "currents"]),
    default="observer",
    show_default=True,
    help="Plunge-depth method (§4.5); dynamic models only.",
)
@_robot_option
@click.option(
    "--contact-row",
    type=int,
    default=None,
    help="Row where the pin touches the surface (default: the last row before Fzm rises above 0.5 % of its maximum).",
)
@click.option("--json", "json_path", type=click.Path(dir_okay=False, path_type=Path), default=None)
@click.option(
    "--process-out",
    "process_out",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Write the identified dynamic model as a process file (for simulate/design-force --process).",
)
@click.option("--plots", "plots_dir", type=click.Path(file_okay=False, path_type=Path), default=None)
@click.option("--model-dir", type=click.Path(file_okay=False, path_type=Path), default=None, help="Model cache folder.")
@click.option(
    "--rate-lowpass",
    type=click.FloatRange(min=0, min_open=True),
    default=None,
    help="Low-pass cut-off (Hz) for the plunge rate alone (default: --lowpass, as the thesis).",
)
@_filter_options
def identify(
    log_path,
    kind,
    method,
    robot_path,
    contact_row,
    json_path,
    process_out,
    plots_dir,
    model_dir,
    rate_lowpass,
    rpm,
    median,
    average,
    lowpass,
) -> None:
    """Identify an FSW force model (§4.6–4.7): a robot log for linear/nonlinear, a test table for static."""
    from fswgen.fsw.analysis import dynamic_report, identify_dynamic, identify_static_table, result_dict

    if kind == "static" and process_out is not None:
        raise FswgenError(
            "--process-out: a static model (eq. 4.1-4.5) has no dynamics to simulate; identify linear or nonlinear"
        )
    if kind == "static":
        results = identify_static_table(log_path)
        report = {
            "format": "fswgen-identification/1",
            "table": str(log_path),
            "models": {k: result_dict(v) for k, v in results.items()},
        }
        figures = {}
        for name, r in results.items():
            click.echo(_identified_line(f"{name} static", r))
    else:
        from fswgen.evaluate import NumericModel
        from fswgen.fsw.robot_log import read_robot_log
        from fswgen.simplify.box import box_from_limits
        from fswgen.simplify.steps import Settings, simplify

        robot = _load(robot_path)
        if robot.drives is None:
            raise FswgenError(f"{robot.source}: drives: identification from a robot log needs the drives section")
        log = read_robot_log(log_path, robot.n)
        model = model_for(robot, model_dir)[0]
        numeric = NumericModel(simplify(model, box_from_limits(robot), Settings()).simplified)
        filters = _filters(rpm, median, average, lowpass)
        run = identify_dynamic(log, kind, method, numeric, filters, contact_row, rate_lowpass)
        report = dynamic_report(run)
        click.echo(_identified_line(f"{kind} (plunge depth: {method})", run.result))
        from fswgen import plots
        from fswgen.fsw.identification import contact_mask

        keep = contact_mask(run.dp, run.fz)
        figures = plots.identification_figures(
            log.t[keep], run.fz[keep], run.result.fitted, f"{kind} model, plunge depth by the {method} method"
        )
    if json_path is not None:
        atomic_write_text(json_path, json.dumps(report, indent=2, sort_keys=True) + "\n")
    if process_out is not None:
        from fswgen.fsw.environment import process_text

        atomic_write_text(
            process_out, process_text(run.result.model, rpm, f"fswgen identify {log_path.name} ({method})")
        )
    if plots_dir is not None:
        from fswgen.files import atomic_write_bytes

        for name, data in figures.items():
            atomic_write_bytes(plots_dir / name, data)


def _identified_line(label: str, r) -> str:
    widen = float(np.sqrt(r.correlation_time))
    parts = ", ".join(
        f"{n} = {v:.6g} ± {s:.2g} ({100 * s / abs(v):.2f} %; ± {s * widen:.2g} for correlated residuals)"
        for n, v, s in zip(r.names, r.values, r.std, strict=True)
    )
    verdict = "normal" if r.normality.normal else "not normal"
    return (
        f"{label}: {parts}; RMS error {r.errors.rms_percent:.2f} %, max {r.errors.max:.1f}, mean {r.errors.mean:.2f}; "
        f"residuals {verdict} (Lilliefors p = {r.normality.pvalue:.3f})"
    )


@cli.command(name="design-force")
@_robot_option
@click.option("--performance", type=click.Choice(["slow", "medium", "fast"]), default="medium", show_default=True)
@click.option("--surface", type=click.Choice(["soft", "medium", "stiff"]), default="soft", show_default=True)
@click.option(
    "--process",
    "process_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="The identified process model giving Ke, fe (default: the bundled Al6082 nonlinear model).",
)
@click.option(
    "--fz", type=float, default=9000.0, show_default=True, help="Force at which a nonlinear model is linearised."
)
@click.option("--filter-time", type=click.FloatRange(min=0, min_open=True), default=0.01, show_default=True)
@click.option("--delay", type=click.FloatRange(min=0), default=0.006, show_default=True, help="Digital delay (s).")
@click.option("--json", "json_path", type=click.Path(dir_okay=False, path_type=Path), default=None)
@click.option("--plots", "plots_dir", type=click.Path(file_okay=False, path_type=Path), default=None)
@click.option(
    "--emit", "emit_dir", type=click.Path(file_okay=False, path_type=Path), default=None, help="Write C/numba here."
)
@click.option("--model-dir", type=click.Path(file_okay=False, path_type=Path), default=None, help="Model cache folder.")
@click.option(
    "--plant",
    "plant_kind",
    type=click.Choice(["cell", "lumped"]),
    default="cell",
    show_default=True,
    help="Design on the linearised whole cell in contact, or on the thesis' lumped G_R G_Pc (whose "
    "designs rise about 2x slower than designed: it lacks the joint servos' compliance in contact).",
)
def design_force(
    robot_path,
    performance,
    surface,
    process_path,
    fz,
    filter_time,
    delay,
    json_path,
    plots_dir,
    emit_dir,
    model_dir,
    plant_kind,
) -> None:
    """Design the axial-force controller by frequency response (§5.3–5.5) and check its margins."""
    from fswgen.evaluate import NumericModel
    from fswgen.files import output_dir
    from fswgen.force.design import (
        ROBUSTNESS_SCALES,
        DesignSettings,
        check_margins,
        closed_loop_overshoot,
        controller_json,
        design,
        loops,
        plant_system,
        robustness,
    )
    from fswgen.force.linearized import linear_cell
    from fswgen.force.plant import displacement_steps, fit_displacement, lumped_z
    from fswgen.fsw.environment import load_process
    from fswgen.fsw.process import rates_at
    from fswgen.paths import SeamSettings
    from fswgen.robot import bundled_robot_path as bundled
    from fswgen.sim.cell import load_cell
    from fswgen.sim.controller import CascadeController
    from fswgen.sim.plant import Plant

    robot = _load(robot_path)
    if robot.drives is None:
        raise FswgenError(f"{robot.source}: drives: the force-loop design needs the flexible joints")
    process_file = process_path or bundled("kr500_2mt").parent / "processes" / "al6082_nonlinear.yaml"
    process = load_process(process_file)
    Ke, fe = rates_at(process.model, fz)
    model = model_for(robot, model_dir)[0]
    numeric = NumericModel(model)
    seam = SeamSettings()
    from fswgen.paths import linear_seam

    q0 = linear_seam(robot, dataclasses.replace(seam, duration=0.012)).q[0]  # the seam's start pose
    plant_z = lumped_z(robot, numeric, q0, Ke, fe)
    cell = load_cell(model, None, output_dir(robot, model_dir), f"{robot.name}_cell")
    steps = displacement_steps(Plant(numeric, cell), CascadeController(numeric), seam.start, seam.near)
    # the linearised cell presses with the process model, which must be the one it is designed for
    displacement = {name: fit_displacement(name, *data) for name, data in steps.items()}
    settings = DesignSettings(performance=performance, surface=surface, filter_time=filter_time, delay=delay)
    z = displacement["z"]
    cell_plant = Plant(numeric, cell)

    def system_for(environment: float = 1.0, stiffness: float = 1.0):
        if plant_kind == "cell":
            cell_model = linear_cell(cell_plant, CascadeController(numeric), q0, fz, process, environment, stiffness)
            return cell_model.command_system()
        return plant_system(plant_z.scaled(environment, stiffness), z)

    system = system_for()
    ctrl = design(system, z.TR, settings)
    margins = check_margins(ctrl, system)
    cases = robustness(ctrl, {(e, r): system_for(e, r) for e in ROBUSTNESS_SCALES for r in ROBUSTNESS_SCALES})
    source = {"robot": robot.source, "process": str(process_file), "design_plant": plant_kind, "fz": fz}
    overshoot = closed_loop_overshoot(ctrl, system)
    data = controller_json(ctrl, plant_z, displacement, margins, source, cases, overshoot)
    for name, m in displacement.items():  # Tables 5.1-5.3
        click.echo(
            f"displacement model {name}: Kdis {m.Kdis:.4f}, TR {m.TR:.4f} s, xi {m.xi:.3f} (fit {m.fit_percent:.1f} %, "
            f"RMS {m.rms * 1e6:.1f} um); third order fit {m.third_fit_percent:.1f} %, RMS {m.third_rms * 1e6:.1f} um"
        )
    click.echo(
        f"lumped z: KRz {plant_z.KRz:.4g} N/m, fRz {plant_z.fRz:.4g} N s/m, MRz {plant_z.MRz:.4g} kg, "
        f"Ke {Ke:.4g} N/m, fe {fe:.4g} N s/m; design plant: {plant_kind}"
    )
    click.echo(
        f"{performance}/{surface}: rise time {ctrl.rise_time:.3f} s, overshoot {overshoot:.1f} %, crossover "
        f"{ctrl.crossover:.2f} rad/s, {ctrl.structure} controller; phase margin {margins[0].phase_margin:.2f} deg "
        f"(continuous, delay {delay * 1000:g} ms), {margins[1].phase_margin:.2f} deg (discrete, 12 ms); "
        f"required {ctrl.phase_margin:g} deg"
    )
    for case in cases:
        pm = f"{case.margins.phase_margin:.1f} deg" if case.margins else "no crossover"
        click.echo(
            f"robustness: Ke x{case.environment:g}, robot stiffness x{case.robot:g}: "
            f"{'stable' if case.stable else 'UNSTABLE'} (pole radius {case.pole_radius:.4f}), phase margin {pm}"
        )
    if json_path is not None:
        atomic_write_text(json_path, json.dumps(data, indent=2, sort_keys=True) + "\n")
    if plots_dir is not None:
        from fswgen import plots
        from fswgen.files import atomic_write_bytes

        loop = loops(ctrl, system)[0]
        for name, png in plots.force_design_figures(ctrl.continuous, loop, delay).items():
            atomic_write_bytes(plots_dir / name, png)
    if emit_dir is not None:
        from fswgen.emit.force_code import force_files

        for name, text in force_files(robot.name, data).items():
            atomic_write_text(Path(emit_dir) / name, text)


@cli.command()
@click.argument("log_path", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--column", default="Fzm", show_default=True, help="The column to analyse.")
@click.option("--from", "t_from", type=float, default=0.0, show_default=True, help="Skip the rows before (s).")
@click.option("--peaks", type=click.IntRange(min=1), default=5, show_default=True)
@click.option("--plots", "plots_dir", type=click.Path(file_okay=False, path_type=Path), default=None)
def spectrum(log_path, column, t_from, peaks, plots_dir) -> None:
    """Amplitude spectrum of a log column and its peaks (Fig. 5.28)."""
    from fswgen.fsw.spectrum import amplitude_spectrum
    from fswgen.table import read_table, sampling_period

    header, table = read_table(log_path)
    for name in ("t", column):
        if name not in header:
            raise FswgenError(f"{log_path}: line 1: missing column {name}")
    t, x = table[:, header.index("t")], table[:, header.index(column)]
    keep = t >= t_from
    result = amplitude_spectrum(x[keep], sampling_period(t[keep], log_path), peaks)
    for f, a in result.peaks:
        click.echo(f"peak {f:9.3f} Hz  amplitude {a:.6g}")
    if plots_dir is not None:
        import matplotlib.pyplot as plt

        from fswgen.files import atomic_write_bytes
        from fswgen.plots import _png

        fig, ax = plt.subplots(figsize=(7.0, 3.4))
        ax.plot(result.frequency, result.amplitude, color="#4477aa", linewidth=1.0)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(f"amplitude of {column}")
        ax.grid(alpha=0.3)
        fig.tight_layout()
        atomic_write_bytes(Path(plots_dir) / "spectrum.png", _png(fig))


def main(argv: list[str] | None = None) -> None:
    """Entry point: click's usage errors and fswgen errors become one line and exit code 2."""
    try:
        code = cli.main(args=argv, prog_name="fswgen", standalone_mode=False)
    except FswgenError as exc:
        click.echo(f"fswgen: error: {exc}", err=True)
        sys.exit(2)
    except click.ClickException as exc:
        click.echo(f"fswgen: error: {exc.format_message()}", err=True)
        sys.exit(2)
    except click.exceptions.Abort:
        click.echo("fswgen: aborted", err=True)
        sys.exit(1)
    sys.exit(code if isinstance(code, int) else 0)


if __name__ == "__main__":
    main()
