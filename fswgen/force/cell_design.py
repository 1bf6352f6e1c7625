"""The pipeline of ``fswgen design-force``: the axial-force controller of a robot pressing on a
process model, designed by frequency response (thesis §5.3–5.5) on the linearised cell or on the
lumped robot–environment model, with its margins and its robustness cases."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import control

from fswgen.dynamics.cache import model_dir_for, model_for
from fswgen.dynamics.numeric import NumericModel
from fswgen.errors import FswgenError
from fswgen.force.design import (
    ROBUSTNESS_SCALES,
    DesignSettings,
    ForceController,
    Margins,
    RobustnessCase,
    check_margins,
    closed_loop_overshoot,
    closed_loop_rise_time,
    controller_json,
    design,
    loops,
    plant_system,
    robustness,
)
from fswgen.force.linearized import linear_cell
from fswgen.force.plant import DisplacementModel, LumpedZ, displacement_steps, fit_displacement, lumped_z
from fswgen.fsw.environment import load_process
from fswgen.fsw.process import rates_at
from fswgen.kinematics.reference_trajectories import design_seam
from fswgen.robot.description import Robot
from fswgen.robot.robot_file import bundled_robot_path
from fswgen.sim.cell import load_cell
from fswgen.sim.controller import CascadeController
from fswgen.sim.correction_path import transfer_function as path_transfer_function
from fswgen.sim.plant import Plant

PLANTS = ("cell", "lumped", "measured")
RISE_TOLERANCE = 0.2
"""Relative miss of the rise-time target beyond which a thesis-rule design is warned about."""


def default_process_path() -> Path:
    """The bundled Al6082 nonlinear process model (eq. 4.52)."""
    return bundled_robot_path("kr500_2mt").parent / "processes" / "al6082_nonlinear.yaml"


@dataclass(frozen=True)
class ForceDesign:
    """A designed controller with everything ``design-force`` reports and writes."""

    controller: ForceController
    margins: tuple[Margins, Margins]  # continuous (with the delay), discrete (12 ms)
    robustness: list[RobustnessCase]
    overshoot: float  # %, of the 12 ms linear closed loop
    displacement: dict[str, DisplacementModel]  # Tables 5.1-5.3
    lumped: LumpedZ
    Ke: float
    fe: float
    plant_kind: str
    loop: Any  # the open loop on the design plant, for the Bode and Nichols figures
    data: dict[str, Any]  # the controller file (fswgen-force-controller/1)
    other_margins: dict[str, tuple[Margins, Margins]] = dataclasses.field(default_factory=dict)
    """The same controller's margins on the other plants (with a measured displacement model: the
    simulated cell and the measured model), by plant name."""
    warnings: tuple[str, ...] = ()
    along: dict[str, Any] | None = None
    """With ``along_path``: the trajectory's times and the lumped parameters at each sample."""
    achieved_rise_time: float = float("nan")
    """s, 10-90 % of the designed 12 ms linear closed loop (the target's with the closed-loop rule)."""


def design_force_controller(
    robot: Robot,
    settings: DesignSettings,
    process_path: Path | None = None,
    fz: float = 9000.0,
    plant_kind: str = "cell",
    model_dir: Path | None = None,
    progress: Callable[[str], None] | None = None,
    displacement_path: Path | None = None,
    along_path: Path | None = None,
    start: tuple[float, float, float] | None = None,
) -> ForceDesign:
    """Design the force controller at the linear seam's start pose (§5.5; ``start``: another
    tool position, :func:`fswgen.kinematics.reference_trajectories.design_seam`).

    The environment (Ke, fe) is the process model's tangent at ``fz`` (eq. 5.1); the displacement
    models are fitted to simulated 2 mm steps of the tool position (eq. 5.26, Tables 5.1–5.3). On
    ``plant_kind`` ``"cell"`` the plant is the whole cell linearised in contact; on ``"lumped"``
    it is G_R G_Pc (eq. 5.7); on ``"measured"`` G_R is the z model of the displacement-model file
    ``displacement_path`` (a real robot's position loop, Table 5.2), and the design targets its TR.
    ``along_path``: a trajectory along which the lumped parameters are also computed (Fig. 5.3).
    With such a file the controller's margins are also reported on the other plant (the cell, or
    the measured model), with a warning when the design plant is the simulated cell. Robustness:
    Ke and the joints' stiffness and damping scaled by 0.5 and 2. ``progress(message)`` as each
    stage starts.
    """
    say = progress or (lambda message: None)
    if robot.drives is None:
        raise FswgenError(f"{robot.source}: drives: the force-loop design needs the flexible joints")
    if plant_kind not in PLANTS:
        raise FswgenError(f"plant: '{plant_kind}' is not one of {', '.join(PLANTS)}")
    measured = None
    if displacement_path is not None:
        from fswgen.force.displacement_file import load_displacement

        measured = load_displacement(displacement_path)
    elif plant_kind == "measured":
        raise FswgenError("--plant measured needs --displacement FILE (the measured Zd -> Zc models)")
    along_traj = None
    if along_path is not None:
        from fswgen.kinematics.trajectory import read_trajectory

        along_traj = read_trajectory(along_path, robot.n)
    seam, q0 = design_seam(robot, start)  # before the model and the cell: a start out of reach is an input error
    process_file = process_path or default_process_path()
    process = load_process(process_file)
    Ke, fe = rates_at(process.model, fz)
    model = model_for(robot, model_dir, progress=progress)[0]
    numeric = NumericModel(model)
    plant_z = lumped_z(robot, numeric, q0, Ke, fe)
    cell = load_cell(model, None, model_dir_for(robot, model_dir), f"{robot.name}_cell", progress)
    cell_plant = Plant(numeric, cell)
    say("simulating 2 mm steps of the tool position in x, y, z (the displacement models, Tables 5.1-5.3)")
    steps = displacement_steps(cell_plant, CascadeController(numeric), seam.start, seam.near_for(robot, seam.start))
    displacement = {name: fit_displacement(name, *data) for name, data in steps.items()}
    z = displacement["z"]

    def system_for(kind: str, environment: float = 1.0, stiffness: float = 1.0):
        if kind == "cell":
            # the linearised cell presses with the process model, which must be the one it is designed for
            cascade = CascadeController(numeric)
            cell_model = linear_cell(cell_plant, cascade, q0, fz, process, environment, stiffness)
            assert cascade.path is not None  # set in CascadeController.__post_init__
            return cell_model.command_system() * control.ss(path_transfer_function(cascade.path))
        return plant_system(plant_z.scaled(environment, stiffness), measured["z"] if kind == "measured" else z)

    names = {"cell": "linearised cell in contact", "lumped": "lumped plant", "measured": "measured G_R and G_Pc"}
    say(f"designing on the {names[plant_kind]}")
    system = system_for(plant_kind)
    TR = measured["z"].TR if plant_kind == "measured" else z.TR
    ctrl = design(system, TR, settings)
    margins = check_margins(ctrl, system)
    say("robustness: Ke and the joints' stiffness scaled by 0.5 and 2")
    cases = robustness(
        ctrl, {(e, r): system_for(plant_kind, e, r) for e in ROBUSTNESS_SCALES for r in ROBUSTNESS_SCALES}
    )
    other: dict[str, tuple[Margins, Margins]] = {}
    warnings: list[str] = []
    if measured is not None:
        for kind in ("cell", "measured"):
            if kind != plant_kind:
                other[kind] = check_margins(ctrl, system_for(kind))
        if plant_kind != "measured":
            warnings.append(
                f"designed on the {names[plant_kind]} while a measured displacement model is given "
                f"({displacement_path}): the margins on the measured model are what a real robot gets"
            )
    source = {"robot": robot.source, "process": str(process_file), "design_plant": plant_kind, "fz": fz}
    if displacement_path is not None:
        source["displacement"] = str(displacement_path)
    overshoot = closed_loop_overshoot(ctrl, system)
    achieved = closed_loop_rise_time(ctrl, system)
    if settings.crossover_rule == "thesis" and abs(achieved / ctrl.rise_time - 1.0) > RISE_TOLERANCE:
        warnings.append(
            f"the thesis' rules give a loop that rises in {achieved:.3f} s on the {names[plant_kind]}, "
            f"{100 * (achieved / ctrl.rise_time - 1):+.0f} % off the target {ctrl.rise_time:.3f} s; "
            "--crossover-rule closed-loop meets the target"
        )
    models = {**displacement, **({f"measured_{k}": m for k, m in measured.items()} if measured else {})}
    data = controller_json(ctrl, plant_z, models, margins, source, cases, overshoot)
    data["design"]["achieved_rise_time"] = achieved
    if other:
        data["margins_on_other_plants"] = {
            kind: {"continuous_phase_margin": m[0].phase_margin, "discrete_phase_margin": m[1].phase_margin}
            for kind, m in other.items()
        }
    loop = loops(ctrl, system)[0]
    along = None
    if along_traj is not None:
        from fswgen.force.plant import lumped_along

        say(f"the lumped parameters along {along_path} ({along_traj.t.size} samples)")
        values = lumped_along(robot, numeric, along_traj.q, Ke, fe)
        along = {"t": along_traj.t, **values}
        data["along"] = {
            "trajectory": str(along_path),
            "intervals": {name: [float(v.min()), float(v.max())] for name, v in values.items()},
        }
    return ForceDesign(
        ctrl,
        margins,
        cases,
        overshoot,
        displacement,
        plant_z,
        Ke,
        fe,
        plant_kind,
        loop,
        data,
        other,
        tuple(warnings),
        along,
        achieved,
    )
