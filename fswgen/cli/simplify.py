"""``fswgen simplify``, ``check`` and ``pareto``: the interval simplification and its errors."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from fswgen.cli.options import (
    NON_NEGATIVE,
    Progress,
    check_factor,
    float_list,
    json_option,
    json_to_stdout,
    load_robot_with_warnings,
    model_dir_from,
    model_dir_option,
    old_out_option,
    plots_option,
    quiet_option,
    robot_option,
    simplification_options,
    text_output,
    write_figures,
    write_json,
)
from fswgen.errors import FswgenError
from fswgen.io.files import atomic_write_text, dump_json


def run_analysis(
    robot, kt, kp, kw, norm, trajectories, margin, points, seed, model_dir, quiet, defaults=None, extra=(), form=None
):
    """(analysis, trajectories read): the robot's model (cached in ``model_dir``), the simplification
    over the box (of the joint limits, or of ``trajectories``) and its errors on random states, along
    ``trajectories`` and along the ``extra`` trajectories, which do not change the box."""
    from fswgen.dynamics.cache import model_for
    from fswgen.kinematics.trajectory import read_trajectory
    from fswgen.simplify.analysis import analyse, analysis_stages, component_warnings
    from fswgen.simplify.box import box_from_limits, box_from_trajectories
    from fswgen.simplify.steps import Settings

    settings = Settings().updated(**(defaults or {})).updated(kt=kt, kp=kp, kw=kw, norm=norm, form=form)
    for name in ("kt", "kp", "kw"):
        check_factor(name, getattr(settings, name))
    trajs = [read_trajectory(p, robot.n) for p in trajectories]
    box = box_from_trajectories(robot, trajs, margin) if trajs else box_from_limits(robot)
    trajs += [read_trajectory(p, robot.n) for p in extra]
    progress = Progress(quiet)
    model = model_for(robot, model_dir, progress=progress.stage)[0]
    stages = analysis_stages(trajs)
    with progress.steps(len(stages), f"simplifying (steps 1-3), then the errors on {points} random states") as bar:
        analysis = analyse(model, box, settings, points, seed, trajs, progress=lambda stage: bar.update(1))
    for warning in component_warnings(analysis):
        click.echo(f"warning: {warning}", err=True)
    return analysis, trajs


@click.command(name="simplify")
@robot_option
@simplification_options
@json_option("the report (fswgen-report/1)")
@click.option(
    "--markdown",
    "markdown_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Write a Markdown report here.",
)
@plots_option("PNGs (the components along each trajectory, the histogram of term-norm ratios)")
@click.option(
    "--histogram",
    "histogram_component",
    default=None,
    help="Component of the term-norm histogram (default M44, or M11 for robots with fewer joints).",
)
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Write simplified.json (the input of emit --from) into this folder.",
)
@model_dir_option
def simplify_command(
    robot_path,
    kt,
    kp,
    kw,
    norm,
    form,
    trajectories,
    margin,
    points,
    seed,
    quiet,
    json_target,
    markdown_path,
    plots_dir,
    histogram_component,
    out,
    model_dir,
) -> None:
    """Interval simplification (steps 1-3, kw) with its error analysis; --out DIR keeps simplified.json."""
    from fswgen.dynamics.model import component_names
    from fswgen.simplify.report import console_table, markdown_report, report_json
    from fswgen.simplify.simplified_json import simplified_json

    robot = load_robot_with_warnings(robot_path)
    if histogram_component is not None:  # checked before any work
        names = [c for c in component_names(robot.n) if not c.startswith("G")]
        if histogram_component not in names:
            raise FswgenError(f"--histogram: no component '{histogram_component}' (e.g. M11, M21, H1)")
    with text_output(json_target):
        analysis, read = run_analysis(
            robot, kt, kp, kw, norm, trajectories, margin, points, seed, model_dir, quiet, form=form
        )
        result, errors, trajs = analysis.simplification, analysis.errors, analysis.trajectories
        target = None if out is None else Path(out) / "simplified.json"
        outputs = {} if target is None else {target: dump_json(simplified_json(result))}
        report = dump_json(report_json(result, errors, points, seed, trajs))
        if json_target is not None and not json_to_stdout(json_target):
            outputs[json_target] = report
        if markdown_path is not None:
            outputs[markdown_path] = markdown_report(result, errors, trajs)
        figures = {}
        if plots_dir is not None:
            from fswgen import plots

            along = {Path(p).stem: t for p, t in zip(trajectories, read, strict=False)}
            figures = plots.simplification_figures(result, along, histogram_component)
        for path, text in outputs.items():  # everything computed: now write
            atomic_write_text(path, text)
        if plots_dir is not None:
            write_figures(plots_dir, figures)
        click.echo(console_table(result, errors, trajs))
        if target is not None:
            click.echo(f"simplified model: {target}")
        if plots_dir is not None:
            click.echo(f"plots: {plots_dir}")
        for label, path in (("report", json_target), ("markdown report", markdown_path)):
            if path is not None and not json_to_stdout(path):
                click.echo(f"{label}: {path}")
    if json_to_stdout(json_target):
        write_json(json_target, report, "report")


@click.command()
@robot_option
@click.option(
    "--kt", "kt_text", default="0,0.01,0.03,0.05,0.1,0.15", show_default=True, help="kt values, comma separated."
)
@click.option("--kp", "kp_text", default="0.01", show_default=True, help="kp values, comma separated.")
@click.option("--kw", type=NON_NEGATIVE, default=0.0, show_default=True, help="Factor on M_ki qdd_i (eq. 3.40).")
@click.option(
    "--norm", type=click.Choice(["max", "sum", "rms"]), default="max", show_default=True, help="Mapping g of eq. 3.31."
)
@click.option(
    "--trajectory",
    "trajectories",
    multiple=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="Trajectory CSV (repeatable): box from their ranges.",
)
@click.option("--margin", type=NON_NEGATIVE, default=0.0, show_default=True, help="Widen the trajectories' box.")
@click.option(
    "--points", type=click.IntRange(1), default=100_000, show_default=True, help="Random states for the errors."
)
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the random states.")
@click.option(
    "--out",
    "out_dir",
    required=True,
    type=click.Path(file_okay=False, path_type=Path),
    help="Folder for pareto.csv and pareto.png.",
)
@quiet_option
@model_dir_option
def pareto(
    robot_path, kt_text, kp_text, kw, norm, trajectories, margin, points, seed, out_dir, quiet, model_dir
) -> None:
    """Terms of M and H vs global RMS error over a grid of (kt, kp) (Fig. 3.12)."""
    from fswgen import plots
    from fswgen.dynamics.cache import model_for
    from fswgen.io.files import atomic_write_bytes
    from fswgen.kinematics.trajectory import read_trajectory
    from fswgen.simplify.analysis import pareto_csv, pareto_sweep
    from fswgen.simplify.box import box_from_limits, box_from_trajectories

    kts, kps = float_list(kt_text, "kt"), float_list(kp_text, "kp")
    robot = load_robot_with_warnings(robot_path)
    trajs = [read_trajectory(p, robot.n) for p in trajectories]
    box = box_from_trajectories(robot, trajs, margin) if trajs else box_from_limits(robot)
    progress = Progress(quiet)
    model = model_for(robot, model_dir, progress=progress.stage)[0]
    states = box.sample(points, seed)
    grid = [(kt, kp) for kp in kps for kt in kts]
    with progress.steps(len(grid), "one simplification per (kt, kp)") as bar:
        rows = pareto_sweep(model, box, grid, kw, norm, states, progress=lambda _: bar.update(1))
    atomic_write_text(out_dir / "pareto.csv", pareto_csv(rows))
    atomic_write_bytes(out_dir / "pareto.png", plots.pareto_figure(rows))
    for r in rows:
        click.echo(
            f"kt {r['kt']:<6g} kp {r['kp']:<6g} terms M {r['terms_M']:4d} H {r['terms_H']:4d}  "
            f"RMS M {100 * r['rms_M']:.3g} % H {100 * r['rms_H']:.3g} % T {100 * r['rms_T']:.3g} %"
        )
    click.echo(f"pareto: {out_dir / 'pareto.csv'}, {out_dir / 'pareto.png'}")


@click.command()
@robot_option
@click.option(
    "--budget",
    "budget_path",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="Budget file (YAML): global / components / trajectories RMS limits, optional settings.",
)
@simplification_options
@model_dir_option
@old_out_option
def check(
    robot_path, budget_path, kt, kp, kw, norm, form, trajectories, margin, points, seed, quiet, model_dir, old_out
) -> None:
    """CI gate: exit 0 when every RMS budget holds, 1 listing every violation, 2 on bad input."""
    from fswgen.dynamics.model import component_names
    from fswgen.simplify.budget import check_budget, load_budget

    robot = load_robot_with_warnings(robot_path)
    names = component_names(robot.n) + [f"T{i}" for i in range(1, robot.n + 1)]
    budget = load_budget(budget_path, names)
    extra = [p for p in budget.trajectory_paths.values() if p not in set(map(Path, trajectories))]
    model_dir = model_dir_from(model_dir, old_out)
    analysis, _ = run_analysis(
        robot, kt, kp, kw, norm, trajectories, margin, points, seed, model_dir, quiet, budget.settings, extra, form
    )
    along = {name: analysis.trajectories[str(path)] for name, path in budget.trajectory_paths.items()}
    results = check_budget(budget, analysis.errors, along)
    s = analysis.simplification.settings
    click.echo(
        f"{robot.name}: kt {s.kt:g}, kp {s.kp:g}, kw {s.kw:g}, norm {s.norm}, form {s.form}; global RMS error "
        + ", ".join(f"{k} {100 * v:.4g} %" for k, v in analysis.errors.global_rms.items())
    )
    for result in results:
        click.echo(f"{'ok       ' if result.holds else 'VIOLATION'} {result.line()}")
    found = [r for r in results if not r.holds]
    if found:
        click.echo(f"{len(found)} budget(s) violated ({budget.path})")
        sys.exit(1)
    click.echo(f"all budgets hold ({budget.path})")
