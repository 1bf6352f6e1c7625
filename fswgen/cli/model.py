"""``fswgen info`` and ``fswgen derive``: the robot description and its symbolic model."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import click

from fswgen.cli.options import (
    FRAMES_FIGURE,
    Progress,
    json_option,
    json_to_stdout,
    load_robot_with_warnings,
    model_dir_from,
    model_dir_option,
    old_out_option,
    plots_option,
    quiet_option,
    robot_option,
    table,
    text_output,
    write_frames_figure,
    write_json,
)
from fswgen.io.files import dump_json

if TYPE_CHECKING:
    from fswgen.dynamics.model import SymbolicModel
    from fswgen.robot import Robot


@click.command()
@robot_option
@json_option("the summary as JSON")
@click.option(
    "--base",
    "with_base",
    is_flag=True,
    help="Also list the base parameters (from the model cache; derived when needed).",
)
@model_dir_option
@old_out_option
@plots_option(FRAMES_FIGURE)
@quiet_option
def info(
    robot_path: Path | None,
    json_target: Path | None,
    with_base: bool,
    model_dir: Path | None,
    old_out: Path | None,
    plots_dir: Path | None,
    quiet: bool,
) -> None:
    """Frames table, parameters, mass and CoM per body, limits, drives and warnings; --plots: a
    figure of the frames."""
    from fswgen.dynamics.cache import model_for
    from fswgen.robot.summary import robot_summary

    robot = load_robot_with_warnings(robot_path, always=True)
    data = robot_summary(robot)
    model_dir = model_dir_from(model_dir, old_out)
    model = model_for(robot, model_dir, progress=Progress(quiet).stage)[0] if with_base else None
    if model is not None:
        data["base_parameters"] = [
            {"name": p.name, "expression": str(p.expression), "value": p.value} for p in model.base.parameters
        ]
    write_json(json_target, json.dumps(data, indent=2, sort_keys=True) + "\n", "summary")
    write_frames_figure(robot, plots_dir)
    if json_to_stdout(json_target):
        return
    click.echo(_format_info(robot, data))
    if model is not None:
        click.echo("")
        click.echo(_format_base(model))


def _format_base(model: SymbolicModel) -> str:
    rows = [[p.name, f"{p.value:.10g}", str(p.expression)] for p in model.base.parameters]
    lines = [f"base parameters ({len(rows)}; R = regrouped, expressions in standard parameters):"]
    lines.append(table(["name", "value", "expression"], rows))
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
    lines = [table(["component", "expanded", "compressed"], rows)]
    for key, (e, c) in totals.items():
        lines.append(f"total {key}: expanded {e}, compressed {c}")
    return "\n".join(lines)


@click.command()
@robot_option
@model_dir_option
@old_out_option
@json_option("a copy of model.json")
@click.option("--force", is_flag=True, help="Recompute even when the cached model matches the robot file.")
@click.option(
    "--max-terms",
    type=click.IntRange(min=1),
    default=None,
    help="Stop a derivation whose M and H expand to more terms, or whose M and G alone expand to more than a "
    "fifth of it, before the harmonic form (default 500,000; the Panda has 44,600 and 4,464).",
)
@click.option("--quiet", is_flag=True, help="Print only where the model went.")
def derive(
    robot_path: Path | None,
    model_dir: Path | None,
    old_out: Path | None,
    json_target: Path | None,
    force: bool,
    max_terms: int | None,
    quiet: bool,
) -> None:
    """Symbolic M, H, G in harmonic form with base parameters -> model.json in the model cache."""
    from fswgen.dynamics.cache import model_for
    from fswgen.dynamics.model_json import model_to_json

    robot = load_robot_with_warnings(robot_path)
    with text_output(json_target):
        start = time.perf_counter()
        model_dir = model_dir_from(model_dir, old_out)
        from fswgen.dynamics.model import MAX_TERMS

        limit = MAX_TERMS if max_terms is None else max_terms
        shown = Progress(quiet)
        model, cached, path = model_for(robot, model_dir, force, shown.stage, limit, shown.steps)
        elapsed = time.perf_counter() - start
        if json_target is not None and not json_to_stdout(json_target):
            write_json(json_target, dump_json(model_to_json(model)), "copy of the model")
        if not quiet:
            click.echo(_format_counts(model))
            click.echo(f"base parameters: {len(model.base.parameters)}")
        how = "read from cache" if cached else "derived"
        click.echo(f"model {how} in {elapsed:.2f} s: {path}")
    if json_to_stdout(json_target):
        write_json(json_target, dump_json(model_to_json(model)), "copy of the model")


def _format_info(robot: Robot, data: dict[str, Any]) -> str:
    out = [
        f"robot {robot.name}  ({robot.n} joints, tool frame {robot.tool_frame})",
        f"file  {robot.source}",
        f"sha256 {robot.sha256}",
        f"gravity {list(robot.gravity)} m/s^2 in frame 0"
        + (f" ({[float(g) for g in robot.world_gravity]} in the world)" if robot.has_base else ""),
        *(
            ["base wT0 " + "; ".join(" ".join(f"{x:g}" for x in row) for row in robot.base[:3])]
            if robot.has_base
            else []
        ),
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
    out.append(table(["j", "ant", "sigma", "mu", "gamma", "b", "alpha", "d", "theta", "r"], rows))
    out += ["", "geometry:"] + [f"  {k} = {v:g}" for k, v in data["geometry"].items()]
    out += ["", "bodies (standard parameters about O_j in frame j):"]
    rows = []
    for body in data["bodies"]:
        p = body["parameters"]
        com = "-" if body["com"] is None else "[" + ", ".join(f"{c:.4f}" for c in body["com"]) + "]"
        rows.append(
            [str(body["j"]), f"{p['M']:g}", com] + [f"{p[k]:g}" for k in ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "Ia")]
        )
    out.append(table(["j", "M kg", "CoM m (frame j)", "XX", "XY", "XZ", "YY", "YZ", "ZZ", "Ia"], rows))
    out.append(
        f"total mass {data['total_mass']:g} kg (payloads included)"
        if data["payloads"]
        else f"total mass {data['total_mass']:g} kg"
    )
    for p in data["payloads"]:
        out.append(
            f"payload {p['mass']:g} kg on frame {p['frame']} at {p['com']} m, lumped into its body ({p['source']})"
        )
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
    out.append(table(["joint", "type", "q", "qd", "qdd", "friction"], rows))
    if robot.drives is not None:
        d = robot.drives
        out += ["", "drives (theta_motor = N theta_l, Gamma = Kr (theta_l - q)):", "  N ="]
        out += ["    [" + ", ".join(f"{v:8g}" for v in row) + "]" for row in d.ratio]
        for name in ("rotor_inertia", "stiffness", "damping", "torque_constant"):
            out.append(f"  {name} = [" + ", ".join(f"{v:g}" for v in getattr(d, name)) + "]")
        out.append("  motor friction = [" + ", ".join(f"(Fc {f.Fc:g}, Fv {f.Fv:g})" for f in d.friction) + "]")
    if robot.joint_torques:
        out += [
            "",
            "joint torques Textra (added by the plant and the feed-forward; not in T = M qdd + H + Ffr, eq. 3.45):",
        ]
        out += [f"  {j}: {e}" for j, e in robot.joint_torques.items()]
    out += ["", "warnings:" if robot.warnings else "warnings: none"]
    out += [f"  {w}" for w in robot.warnings]
    return "\n".join(out)
