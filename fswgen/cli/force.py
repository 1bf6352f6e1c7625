"""``fswgen design-force``: the axial-force controller by frequency response (thesis §5.3–5.5)."""

from __future__ import annotations

import json
from pathlib import Path

import click

from fswgen.cli.options import (
    NON_NEGATIVE,
    POSITIVE,
    Progress,
    design_start,
    design_start_option,
    json_option,
    json_to_stdout,
    load_robot_with_warnings,
    model_dir_option,
    plots_option,
    poles_option,
    quiet_option,
    robot_option,
    robot_with_poles,
    table,
    text_output,
    write_figures,
    write_json,
)
from fswgen.io.files import atomic_write_text


@click.command(name="design-force")
@robot_option
@click.option(
    "--performance",
    type=click.Choice(["slow", "medium", "fast"]),
    default="medium",
    show_default=True,
    help="Rise time 7, 5 or 3 times the robot's TR (Table 5.4).",
)
@click.option(
    "--surface",
    type=click.Choice(["soft", "medium", "stiff"]),
    default="soft",
    show_default=True,
    help="Phase margin 55, 60 or 65 deg (Table 5.4).",
)
@click.option(
    "--process",
    "process_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="The identified process model giving Ke, fe (default: the bundled Al6082 nonlinear model).",
)
@click.option(
    "--fz", type=POSITIVE, default=9000.0, show_default=True, help="Force at which a nonlinear model is linearised (N)."
)
@click.option("--filter-time", type=POSITIVE, default=0.01, show_default=True, help="Force filter time constant (s).")
@click.option("--delay", type=NON_NEGATIVE, default=0.006, show_default=True, help="Digital delay (s).")
@click.option(
    "--crossover-rule",
    type=click.Choice(["thesis", "closed-loop"]),
    default="thesis",
    show_default=True,
    help="thesis: wg = 1.8/tr and K_FC = 1.9/(TR KP Kdis), the rules of eq. 5.56; closed-loop: the crossover "
    "corrected until the designed 12 ms loop rises in tr.",
)
@click.option(
    "--gain",
    "kfc",
    type=POSITIVE,
    default=None,
    help="K_FC (m/(N s)) given instead of the rule's: 1.9/(TR KP Kdis) (reconstructed from eq. 5.56), or "
    "wg/(KP Kdis) with --crossover-rule closed-loop.",
)
@json_option("the controller file (fswgen-force-controller/1, the input of simulate --force-control)")
@plots_option("bode.png and nichols.png (and lumped_along.png with --along)")
@click.option(
    "--out",
    "emit_dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Write the force loop's C and numba code (<robot>_force.h/.c/.py) into this folder.",
)
@click.option("--emit", "old_emit", type=click.Path(file_okay=False, path_type=Path), default=None, hidden=True)
@model_dir_option
@click.option(
    "--plant",
    "plant_kind",
    type=click.Choice(["cell", "lumped", "measured"]),
    default=None,
    help="Design on the linearised whole cell in contact (the default without --displacement), on the "
    "thesis' lumped G_R G_Pc with the simulated G_R (whose designs rise about 2x slower than designed), "
    "or on G_R measured on the real robot (--displacement; the default with it).",
)
@poles_option
@design_start_option
@click.option(
    "--along",
    "along_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="A trajectory CSV: also report the lumped KRz, fRz, MRz and GPc's standard form along it (Fig. 5.3).",
)
@click.option(
    "--displacement",
    "displacement_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="A measured displacement model (fswgen-displacement/1; the KR500's: robots/displacements/kr500_2mt.yaml). "
    "The margins on the simulated cell are reported too.",
)
@quiet_option
def design_force(
    robot_path,
    performance,
    surface,
    process_path,
    fz,
    filter_time,
    delay,
    crossover_rule,
    kfc,
    json_target,
    plots_dir,
    emit_dir,
    model_dir,
    plant_kind,
    poles_text,
    start_text,
    along_path,
    displacement_path,
    quiet,
    old_emit,
) -> None:
    """Design the axial-force controller by frequency response (§5.3–5.5) and check its margins."""
    from fswgen.force.cell_design import design_force_controller
    from fswgen.force.design import DesignSettings

    if old_emit is not None:
        click.echo(
            "warning: design-force --emit is deprecated: use --out (the folder of the code, as in emit)", err=True
        )
        emit_dir = emit_dir if emit_dir is not None else old_emit
    with text_output(json_target):
        robot = robot_with_poles(load_robot_with_warnings(robot_path), poles_text)
        settings = DesignSettings(
            performance=performance,
            surface=surface,
            filter_time=filter_time,
            delay=delay,
            crossover_rule=crossover_rule,
            gain=kfc,
        )
        if plant_kind is None:
            plant_kind = "measured" if displacement_path is not None else "cell"
        result = design_force_controller(
            robot,
            settings,
            process_path,
            fz,
            plant_kind,
            model_dir,
            Progress(quiet).stage,
            displacement_path,
            along_path,
            design_start(start_text),
        )
        for warning in result.warnings:
            click.echo(f"warning: {warning}", err=True)
        ctrl, margins, plant_z = result.controller, result.margins, result.lumped
        for name, m in result.displacement.items():  # Tables 5.1-5.3
            click.echo(
                f"displacement model {name}: Kdis {m.Kdis:.4f}, TR {m.TR:.4f} s, xi {m.xi:.3f} "
                f"(fit {m.fit_percent:.1f} %, RMS {m.rms * 1e6:.1f} um); "
                f"third order fit {m.third_fit_percent:.1f} %, RMS {m.third_rms * 1e6:.1f} um"
            )
        for name, m in result.data["plant"]["displacement"].items():
            if name.startswith("measured_"):
                click.echo(
                    f"measured displacement model {name[9:]}: Kdis {m['Kdis']:.4f}, TR {m['TR']:.4f} s, "
                    f"xi {m['xi_R']:.3f} ({displacement_path})"
                )
        click.echo(
            f"lumped z: KRz {plant_z.KRz:.4g} N/m, fRz {plant_z.fRz:.4g} N s/m, MRz {plant_z.MRz:.4g} kg, "
            f"Ke {result.Ke:.4g} N/m, fe {result.fe:.4g} N s/m; design plant: {plant_kind}"
        )
        click.echo(
            f"{performance}/{surface}: rise time {ctrl.rise_time:.3f} s (the designed loop's: "
            f"{result.achieved_rise_time:.3f} s), overshoot {result.overshoot:.1f} %, crossover "
            f"{ctrl.crossover:.2f} rad/s, {ctrl.structure} controller; phase margin {margins[0].phase_margin:.2f} deg "
            f"(continuous, delay {delay * 1000:g} ms), {margins[1].phase_margin:.2f} deg (discrete, 12 ms); "
            f"required {ctrl.phase_margin:g} deg"
        )
        if result.along is not None:
            units = {"KRz": "N/m", "fRz": "N s/m", "MRz": "kg", "KP": "N/m", "TP": "s", "tau_e": "s", "tau_Rz": "s"}
            rows = [
                [name, f"{v.min():.4g}", f"{v.max():.4g}", units.get(name, "1" if name.startswith("xi") else "rad/s")]
                for name, v in result.along.items()
                if name != "t"
            ]
            click.echo(f"lumped model along {along_path} (Fig. 5.3):")
            click.echo(table(["parameter", "min", "max", "unit"], rows))
        for kind, (cont, disc) in result.other_margins.items():
            click.echo(
                f"the same controller on the {kind} plant: phase margin {cont.phase_margin:.2f} deg (continuous), "
                f"{disc.phase_margin:.2f} deg (discrete)" + ("  UNSTABLE" if disc.phase_margin <= 0 else "")
            )
        for case in result.robustness:
            pm = f"{case.margins.phase_margin:.1f} deg" if case.margins else "no crossover"
            click.echo(
                f"robustness: Ke x{case.environment:g}, robot stiffness x{case.robot:g}: "
                f"{'stable' if case.stable else 'UNSTABLE'} (pole radius {case.pole_radius:.4f}), phase margin {pm}"
            )
        if json_target is not None and not json_to_stdout(json_target):
            write_json(json_target, json.dumps(result.data, indent=2, sort_keys=True) + "\n", "controller")
        if plots_dir is not None:
            from fswgen import plots

            figures = plots.force_design_figures(ctrl.continuous, result.loop, delay, margins[0])
            if result.along is not None:
                figures["lumped_along.png"] = plots.lumped_along_figure(result.along)
            write_figures(plots_dir, figures)
            click.echo("plots: " + ", ".join(str(Path(plots_dir) / name) for name in figures))
        if emit_dir is not None:
            from fswgen.emit.force_code import force_files

            for name, text in force_files(robot.name, result.data).items():
                atomic_write_text(Path(emit_dir) / name, text)
                click.echo(f"wrote {Path(emit_dir) / name}")
    if json_to_stdout(json_target):
        write_json(json_target, json.dumps(result.data, indent=2, sort_keys=True) + "\n", "controller")


@click.command(name="identify-displacement")
@click.argument("log_path", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--out",
    "out_path",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="The displacement-model file to write (fswgen-displacement/1, the input of design-force --displacement).",
)
def identify_displacement_command(log_path, out_path) -> None:
    """Displacement models Zd -> Zc from measured step responses (§5.4, Tables 5.1-5.3)."""
    from fswgen.force.displacement_file import displacement_text, identify_displacement

    identified = identify_displacement(log_path)
    rows = [
        [
            d,
            f"{m.Kdis:.4f} ± {s['Kdis']:.2g}",
            f"{m.TR:.4f} ± {s['TR']:.2g}",
            f"{m.xi:.3f} ± {s['xi']:.2g}",
            f"{m.fit_percent:.1f}",
            f"{m.rms * 1e6:.1f}",
            f"{m.third_fit_percent:.1f}",
        ]
        for d, (m, s) in identified.items()
    ]
    click.echo(table(["direction", "Kdis", "TR [s]", "xi_R", "fit [%]", "RMS [um]", "3rd-order fit [%]"], rows))
    atomic_write_text(out_path, displacement_text(identified, str(log_path)))
    click.echo(f"displacement models: {out_path}")


@click.command(name="tune-cell")
@robot_option
@click.option(
    "--displacement",
    "displacement_path",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="The measured displacement models (fswgen-displacement/1; robots/displacements/kr500_2mt.yaml "
    "holds the thesis' Table 5.2).",
)
@click.option(
    "--out",
    "out_path",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="The tuned robot file to write (the robot file with drives.cascade_poles and drives.correction_path set).",
)
@click.option(
    "--delay-cycles",
    type=click.IntRange(0, 50),
    default=None,
    help="The correction path's dead time in 12 ms cycles (default: the best of 0-4).",
)
@click.option(
    "--tune-poles",
    is_flag=True,
    help="Also scale the cascade poles (0.25-1.4 x the robot file's); by default they are kept.",
)
@json_option("the tuning report (fswgen-cell-tuning/1)")
@plots_option("tune_cell.png (the x, y, z steps: measured model, cell before and after)")
@model_dir_option
@poles_option
@design_start_option
@quiet_option
def tune_cell_command(
    robot_path,
    displacement_path,
    out_path,
    delay_cycles,
    tune_poles,
    json_target,
    plots_dir,
    model_dir,
    poles_text,
    start_text,
    quiet,
) -> None:
    """Match the simulated cell's position loop to a measured displacement model (§5.4, eq. 5.26)."""
    from fswgen.force.tune_cell import TOLERANCE, tune_cell, tuning_report, write_tuned_robot
    from fswgen.robot.description import pole_text

    with text_output(json_target):
        robot = robot_with_poles(load_robot_with_warnings(robot_path), poles_text)
        tuning = tune_cell(
            robot,
            displacement_path,
            delay_cycles,
            tune_poles,
            model_dir,
            Progress(quiet).stage,
            design_start(start_text),
        )
        rows = []
        for name in ("x", "y", "z"):
            if name not in tuning.measured:
                continue
            m, b, a = tuning.measured[name], tuning.before[name], tuning.after[name]
            rows.append(
                [
                    name,
                    f"{m.TR:.4f} / {m.xi:.3f}",
                    f"{b.TR:.4f} / {b.xi:.3f}",
                    f"{a.TR:.4f} / {a.xi:.3f}",
                    f"{a.fit_percent:.1f}",
                ]
            )
        click.echo(table(["direction", "measured TR [s] / xi", "cell before", "tuned cell", "tuned fit [%]"], rows))
        p, errors = tuning.path, tuning.errors()
        lateral = "".join(
            f"; {name}: omega {lp[0]:.4g} rad/s, xi {lp[1]:.4g}" for name, lp in (("x", p.x), ("y", p.y)) if lp
        )
        click.echo(
            f"correction path: dead time {p.delay_cycles} x 12 ms, low-pass omega {p.omega:.4g} rad/s, xi {p.xi:.4g}"
            f"{lateral}; cascade poles {', '.join(pole_text(v) for v in tuning.poles)} rad/s"
        )
        for name in ("x", "y"):
            if name in tuning.measured:
                e = tuning.errors(name)
                click.echo(f"{name}: TR {e['TR'] * 100:+.1f} %, xi {e['xi'] * 100:+.1f} % of the measured model")
        verdict = "met" if tuning.met else "NOT met"
        click.echo(
            f"z: TR {errors['TR'] * 100:+.1f} %, xi {errors['xi'] * 100:+.1f} % of the measured model "
            f"(goal within {TOLERANCE * 100:.0f} %: {verdict})"
        )
        write_tuned_robot(tuning, robot, out_path, str(displacement_path))
        click.echo(f"tuned robot file: {out_path}")
        if plots_dir is not None:
            from fswgen import plots

            write_figures(plots_dir, {"tune_cell.png": plots.cell_tuning_figure(tuning.responses)})
            click.echo(f"plots: {Path(plots_dir) / 'tune_cell.png'}")
    report = json.dumps(tuning_report(tuning, robot, str(displacement_path)), indent=2, sort_keys=True) + "\n"
    write_json(json_target, report, "tuning report")
