"""The pipeline of ``fswgen simulate``: the compiled cell of a robot with its cabinet's cascade,
an optional observer, workpiece and force loop, run along a joint trajectory (thesis §5.6)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from fswgen.dynamics.cache import model_dir_for, model_for
from fswgen.dynamics.numeric import NumericModel
from fswgen.errors import FswgenError
from fswgen.fsw.environment import ProcessEnvironment
from fswgen.kinematics.trajectory import Trajectory
from fswgen.observer import EmittedObserver
from fswgen.robot.description import Robot
from fswgen.sim.cell import load_cell
from fswgen.sim.controller import CascadeController
from fswgen.sim.plant import Plant
from fswgen.sim.simulator import SimLog, SimSettings, simulate
from fswgen.simplify.steps import default_simplification

OBSERVERS = ("simplified", "full", "none")


def simulate_cell(
    robot: Robot,
    traj: Trajectory,
    settings: SimSettings,
    model_dir: Path | None = None,
    on_tool: Callable[[float], np.ndarray] | None = None,
    observer: str = "simplified",
    compensate: bool = False,
    process: ProcessEnvironment | None = None,
    correction: Callable[[float, np.ndarray, float], np.ndarray] | None = None,
    initial_force: float | None = None,
    progress: Callable[[str], None] | None = None,
) -> SimLog:
    """Simulate the flexible robot along ``traj`` under its cascaded joint controller.

    ``on_tool(t)``: the wrench applied to the tool (tool frame, N and N·m); ``observer``: the
    deflection/force observer on the simplified model (kt 5 %, kp 1 %), the exact one, or none;
    ``compensate``: the observer-based deflection compensation (Fig. 3.23); ``process``: contact
    with a workpiece; ``correction``: a force loop (:func:`fswgen.force.loop.seam_force_loop`) with
    the force ``initial_force`` it starts from. The model and the compiled cell module
    ``<robot>_cell[_simplified].py`` are cached in ``model_dir`` (default: the robot file's folder in the user's cache);
    ``progress(message)`` as each stage starts.
    """
    if robot.drives is None:  # before any work: nothing compiled, nothing written
        raise FswgenError(f"{robot.source}: drives: the simulator needs the flexible joints and motors")
    if observer not in OBSERVERS:
        raise FswgenError(f"observer: '{observer}' is not one of {', '.join(OBSERVERS)}")
    if compensate and observer == "none":
        raise FswgenError("--compensate needs an observer (--observer simplified or full)")
    say = progress or (lambda message: None)
    model = model_for(robot, model_dir, progress=progress)[0]
    simplification = None
    if observer == "simplified":
        say("simplifying the model for the observer (kt 5 %, kp 1 %)")
        simplification = default_simplification(model)
    # one compiled module: the emitted exact model for the plant, the emitted observer, the kernel
    name = f"{robot.name}_cell" + ("_simplified" if simplification is not None else "")
    cell = load_cell(model, simplification, model_dir_for(robot, model_dir), name, progress)
    say(f"simulating {traj.t[-1] - traj.t[0]:.3f} s ({traj.t.size} points of 12 ms)")
    numeric = NumericModel(model)
    fe = (lambda t: -on_tool(t)) if on_tool is not None else None
    estimator = EmittedObserver(cell, robot, traj.q[0]) if observer != "none" else None
    return simulate(
        Plant(numeric, cell),
        CascadeController(numeric),
        traj,
        fe,
        settings,
        estimator,
        compensate,
        process=process,
        correction=correction,
        initial_force=initial_force,
    )
