"""``fswgen tune-cell``: the simulated cell's position loop matched to a measured displacement model.

The thesis designs the force controller on the real robot's measured Zd → Zc model G_R (eq.
5.26, Table 5.2). The simulated cell's P–PI cascade (eq. 5.80) answers a 2 mm step four times
faster and overdamped, so a force loop that the cell says is stable may not be on the robot. Here
the cell gets a correction path (dead time d cycles and a low-pass ω, ξ:
:mod:`fswgen.sim.correction_path`), and optionally slower cascade poles, chosen so that its
simulated steps match the measured model's (z first, then x and y):

1. per cascade speed tried (the robot file's poles, or with ``tune_poles`` those poles scaled by
   0.25–1.4, the faster ones only while the velocity loop keeps Kv T λ ≤ 1:
   :func:`scales_within_margin`), the cell's 2 mm z step is simulated once without a path (2 mm
   steps, 12 ms, the thesis' procedure of §5.4, at the linear seam's start pose);
2. the cell is nearly linear for millimetre corrections, so its response through any path is
   about the sum of its step response shifted to each cycle and scaled by the path's output
   increments; for each dead time ``delay_cycles`` (or 0–4 when not given) ω and ξ minimise the
   squared difference between that response and the measured model's step at the cell's own
   static gain (a path cannot change Kdis; scipy least squares);
3. from the best (speed, d, ω, ξ), ω and ξ are refined on the simulated z step until eq. 5.26
   fitted to it gives the measured TR and ξR (:func:`_matched_in_the_cell`: the joints' Coulomb
   friction makes step 2's superposition inexact);
4. x and y get low-passes of their own, fitted and refined as in steps 2–3 at z's dead time and
   cascade (:func:`_lateral_low_pass`: the cell's x and y steps are not z's, and z's low-pass alone
   leaves their ξR 23 % low); the path then acts on the Cartesian correction
   (:class:`fswgen.sim.correction_path.CartesianPathState`);
5. the result is simulated in full in x, y and z, and eq. 5.26 is fitted to the responses as for
   a real robot: TR and ξR of z must come within 10 % of the measured ones (the goal; x's and y's
   are reported).

What step 2 fits is the step response, not the two numbers: a path that only makes a 2nd-order
fit report ξR = 0.68 without the overshoot would not load the force loop as the robot does; step
3 starts from it and keeps its shape.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import optimize

from fswgen.dynamics.cache import model_dir_for, model_for
from fswgen.dynamics.numeric import NumericModel
from fswgen.errors import FswgenError
from fswgen.force.displacement_file import load_displacement
from fswgen.force.plant import STEP, DisplacementModel, displacement_steps, fit_displacement, forced_response
from fswgen.kinematics.reference_trajectories import SeamSettings, design_seam
from fswgen.robot.description import CorrectionPath, Pole, Robot, cascade_poles, pole_list, pole_text
from fswgen.sim.cell import load_cell
from fswgen.sim.controller import CascadeController, gains_from_poles
from fswgen.sim.correction_path import PathState
from fswgen.sim.plant import Plant
from fswgen.simplify.box import box_from_limits

TOLERANCE = 0.10
"""TR and ξR of the tuned cell's z step within 10 % of the measured model's (the issue's goal)."""
POLE_SCALES = (0.25, 0.35, 0.5, 0.7, 1.0, 1.4)
VELOCITY_LOOP_MARGIN = 1.0
"""--tune-poles tries faster poles only while Kv T λ stays within this over the box (a gain margin of
2 on the sampled velocity loop's limit, :func:`fswgen.sim.controller.inertia_ratio`)."""
DELAYS = (0, 1, 2, 3, 4)
T_STEP = 0.1  # s: when the 2 mm correction steps
DURATION = 1.5  # s: a TR of 0.1-0.2 s settles well within it


@dataclass(frozen=True)
class CellTuning:
    """What ``tune-cell`` chose and how the tuned cell compares with the measured model."""

    measured: dict[str, DisplacementModel]
    before: dict[str, DisplacementModel]  # the cell as the robot file has it
    after: dict[str, DisplacementModel]  # the tuned cell
    poles: tuple[Pole, Pole, Pole]
    path: CorrectionPath
    residual: float  # m, RMS difference of step 2's superposed z step from the measured one
    responses: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]
    """Per direction (t, the measured model's step, the cell's before, the tuned cell's), m."""

    def errors(self, direction: str = "z") -> dict[str, float]:
        """Relative errors of the tuned fit in ``direction`` against the measured model (TR, xi)."""
        m, a = self.measured[direction], self.after[direction]
        return {"TR": a.TR / m.TR - 1.0, "xi": a.xi / m.xi - 1.0}

    @property
    def met(self) -> bool:
        return all(abs(e) <= TOLERANCE for e in self.errors().values())


def _model_step(model: DisplacementModel, t: np.ndarray, u: np.ndarray, gain: float | None = None) -> np.ndarray:
    """The response of eq. 5.26 to u(t), at the model's Kdis or at ``gain``."""
    K = model.Kdis if gain is None else gain
    return forced_response([K], [model.TR**2, 2 * model.xi * model.TR, 1.0], t, u)


@dataclass(frozen=True)
class StepCell:
    """The cell whose 2 mm correction steps are simulated (§5.4): its plant and model, the cascade
    poles tried, and the seam's start pose where the steps are made."""

    plant: Plant
    numeric: NumericModel
    poles: tuple[Pole, Pole, Pole]
    seam: SeamSettings
    near: np.ndarray

    def step(self, path: CorrectionPath, direction: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, u, y) of the 2 mm step in ``direction`` through ``path`` (:func:`displacement_steps`)."""
        controller = CascadeController(self.numeric, poles=self.poles, path=path)
        start = self.seam.start
        return displacement_steps(self.plant, controller, start, self.near, DURATION, T_STEP, direction)[direction]


def _step_response(cell: StepCell, direction: str = "z") -> tuple[np.ndarray, np.ndarray]:
    """(t, s): the cell's response in ``direction`` to a unit correction applied from t = 0,
    without a path."""
    t, _, y = cell.step(CorrectionPath(), direction)
    k0 = round(T_STEP / (t[1] - t[0]))
    s = y[k0:] / STEP
    return t, np.concatenate([s, np.full(k0, s[-1])])


def path_output(path: CorrectionPath, u: np.ndarray) -> np.ndarray:
    """The offset the position loop holds over each cycle for the corrections ``u`` (one per cycle)."""
    state = PathState(path, 1)
    return np.array([state.step(np.array([value]))[0] for value in u])


def with_low_pass(path: CorrectionPath, direction: str, omega: float, xi: float) -> CorrectionPath:
    """``path`` with the low-pass of ``direction`` (x, y, or z: the path's own) set to (ω, ξ)."""
    if direction == "z":
        return dataclasses.replace(path, omega=omega, xi=xi)
    return dataclasses.replace(path, **{direction: (omega, xi)})


def _shape_fit(step: np.ndarray, target: np.ndarray, u: np.ndarray, d: int, start: list[float]):
    """Step 2 for one dead time: the (ω, ξ) whose path makes the superposed step closest to
    ``target`` (scipy least squares on log ω, ξ); (RMS residual, ω, ξ)."""

    def residual(p):
        return superposed(step, path_output(CorrectionPath(d, float(np.exp(p[0])), float(p[1])), u)) - target

    fit = optimize.least_squares(residual, start, bounds=([np.log(1.0), 0.05], [np.log(500.0), 3.0]))
    return float(np.sqrt(np.mean(fit.fun**2))), float(np.exp(fit.x[0])), float(fit.x[1])


def superposed(step: np.ndarray, applied: np.ndarray) -> np.ndarray:
    """The linear cell's response to the held offsets ``applied``: Σ_k Δv_k s(t − t_k)."""
    increments = np.diff(np.concatenate([[0.0], applied]))
    y = np.zeros(step.size)
    for k in np.nonzero(increments)[0]:
        y[k:] += increments[k] * step[: step.size - k]
    return y


REFINEMENTS = 6
"""Simulated z steps at most that move the path from the step-shape fit onto the measured TR, ξR."""


def _matched_in_the_cell(
    cell: StepCell,
    path: CorrectionPath,
    measured: DisplacementModel,
    say: Callable[[str], None],
    direction: str = "z",
    refinements: int = REFINEMENTS,
) -> CorrectionPath:
    """Step 3: the ω and ξ of ``direction``'s low-pass moved from the step-shape fit until eq. 5.26
    fitted to the cell's simulated step in that direction gives the measured TR and ξR (within a
    third of the tolerance), by a fixed point
    on the simulation: ω ← ω TR/TR_m, ξ ← ξ (ξ_m/ξR)^(3/2) (TR scales as 1/ω; ξR grows with the
    path's ξ). The superposition of step 2 is exact only for a linear cell, and the joints' Coulomb
    friction is not: a correction's joint motion starts against it, which a 2 mm step and the
    path's smooth output meet differently (with the spindle's slow cascade the step-shape fit alone
    leaves ξR 13–20 % high). Starting from the shape fit keeps its overshoot; the best of the
    simulated paths is kept."""
    best = None
    for _ in range(refinements):
        fitted = fit_displacement(direction, *cell.step(path, direction))
        errors = (fitted.TR / measured.TR - 1.0, fitted.xi / measured.xi - 1.0)
        worst = max(abs(e) for e in errors)
        if best is None or worst < best[0]:
            best = (worst, path)
        if worst <= TOLERANCE / 3:
            break
        say(f"refining the path's {direction} on the cell: TR {100 * errors[0]:+.1f} %, xi {100 * errors[1]:+.1f} %")
        omega, xi = path.low_pass(direction)
        path = with_low_pass(
            path,
            direction,
            omega * fitted.TR / measured.TR,
            float(np.clip(xi * (measured.xi / fitted.xi) ** 1.5, 0.05, 3.0)),
        )
    assert best is not None
    return best[1]


LATERAL = ("x", "y")
"""The directions whose low-passes are fitted after z's, at z's dead time and cascade."""
LATERAL_REFINEMENTS = 10
"""Simulated steps at most of the lateral refinement (its fixed point converges more slowly than z's)."""


def _lateral_low_pass(
    cell: StepCell,
    path: CorrectionPath,
    measured: DisplacementModel,
    direction: str,
    say: Callable[[str], None],
) -> CorrectionPath:
    """Steps 2–3 for x or y: the cell's step in that direction is not z's (the arm's stiffness and
    its cascade differ across the tool), so one low-pass leaves its ξR 23 % low. Its own low-pass
    is fitted to the measured step's shape at z's dead time, then refined on the simulated cell."""
    say(f"simulating the cell's 2 mm {direction} step with the poles {pole_list(cell.poles)} rad/s")
    t, step = _step_response(cell, direction)
    u = (t >= 0).astype(float)
    target = _model_step(measured, t, u, gain=step[-1])
    _, omega, xi = _shape_fit(step, target, u, path.delay_cycles, [np.log(1.0 / measured.TR), measured.xi])
    path = with_low_pass(path, direction, omega, xi)
    return _matched_in_the_cell(cell, path, measured, say, direction, LATERAL_REFINEMENTS)


def rounded(path: CorrectionPath) -> CorrectionPath:
    """The path with its numbers as the robot file writes them (6 significant digits)."""

    def pair(low_pass: tuple[float, float] | None) -> tuple[float, float] | None:
        return None if low_pass is None else (float(_number(low_pass[0])), float(_number(low_pass[1])))

    return CorrectionPath(
        path.delay_cycles, float(_number(path.omega)), float(_number(path.xi)), pair(path.x), pair(path.y)
    )


def scales_within_margin(
    numeric: NumericModel,
    base: tuple[Pole, Pole, Pole],
    scales: tuple[float, ...],
    say: Callable[[str], None] = lambda message: None,
) -> list[float]:
    """The pole scales to try: every one up to 1 (the robot file's poles and slower), and a faster
    one only while the velocity loop keeps Kv T λ within :data:`VELOCITY_LOOP_MARGIN` over the
    limits box (2000 states); each scale's poles must have real gains (eq. 5.80)."""
    box = box_from_limits(numeric.robot).sample(2000, 0)[0]
    kept = []
    for scale in scales:
        poles = (base[0] * scale, base[1] * scale, base[2] * scale)
        gains_from_poles(poles)  # real gains for every scale: the ratios of the poles are kept
        limit = float(np.max(CascadeController(numeric, poles=poles).velocity_loop_gain(box)))
        if scale > 1.0 and limit > VELOCITY_LOOP_MARGIN:
            say(f"not trying the poles x{scale:g}: the velocity loop would reach Kv T lambda = {limit:.2f}")
            continue
        kept.append(scale)
    return kept


def tune_cell(
    robot: Robot,
    displacement_path: Path,
    delay_cycles: int | None = None,
    tune_poles: bool = False,
    model_dir: Path | None = None,
    progress: Callable[[str], None] | None = None,
    start: tuple[float, float, float] | None = None,
) -> CellTuning:
    """Choose the cell's correction path (and with ``tune_poles`` its cascade speed) so that its
    steps (z, then x and y) match the measured displacement model of ``displacement_path`` (see the
    module), the steps made at the tool position ``start`` (default: the thesis' seam start)."""
    say = progress or (lambda message: None)
    if robot.drives is None:
        raise FswgenError(f"{robot.source}: drives: tune-cell needs the flexible joints and the cascade")
    if delay_cycles is not None and not 0 <= delay_cycles <= 50:
        raise FswgenError(f"--delay-cycles: expected 0..50 whole 12 ms cycles, got {delay_cycles}")
    measured = load_displacement(displacement_path)
    seam, _ = design_seam(robot, start)  # before the cell is built: a start out of reach is an input error
    target_model = measured["z"]
    model = model_for(robot, model_dir, progress=progress)[0]
    numeric = NumericModel(model)
    plant = Plant(numeric, load_cell(model, None, model_dir_for(robot, model_dir), f"{robot.name}_cell", progress))
    near = seam.near_for(robot, seam.start)
    base = tuple(robot.drives.cascade_poles)
    scales = POLE_SCALES if tune_poles else (1.0,)
    delays = DELAYS if delay_cycles is None else (delay_cycles,)
    best = None
    for scale in scales_within_margin(numeric, base, scales, say):
        poles = (base[0] * scale, base[1] * scale, base[2] * scale)
        say(f"simulating the cell's 2 mm z step with the poles {pole_list(poles)} rad/s")
        t, step = _step_response(StepCell(plant, numeric, poles, seam, near))
        u = (t >= 0).astype(float)
        # the shape of the measured step at the cell's own static gain (a path cannot change it)
        target = _model_step(target_model, t, u, gain=step[-1])
        for d in delays:
            start = [np.log(1.0 / target_model.TR), target_model.xi]
            cost, omega, xi = _shape_fit(step, target, u, d, start)
            if best is None or cost < best[0] - 1e-12:
                best = (cost, poles, CorrectionPath(d, omega, xi))
    assert best is not None
    cost, poles, path = best
    cell = StepCell(plant, numeric, poles, seam, near)
    path = _matched_in_the_cell(cell, path, target_model, say)
    for direction in LATERAL:
        if direction in measured:
            path = _lateral_low_pass(cell, path, measured[direction], direction, say)
    # the values as the robot file writes them: what is verified below is what a user gets
    path = rounded(path)
    poles = cascade_poles(pole_text(p) for p in poles)
    say(f"the tuned cell's 2 mm steps in x, y, z (dead time {path.delay_cycles} cycles, omega {path.omega:.3g} rad/s)")
    before_steps = displacement_steps(
        plant, CascadeController(numeric, poles=base, path=CorrectionPath()), seam.start, near, DURATION, T_STEP
    )
    after_steps = displacement_steps(
        plant, CascadeController(numeric, poles=poles, path=path), seam.start, near, DURATION, T_STEP
    )
    before = {name: fit_displacement(name, *data) for name, data in before_steps.items()}
    after = {name: fit_displacement(name, *data) for name, data in after_steps.items()}
    responses = {
        name: (t, STEP * _model_step(measured[name], t, u / STEP), y, after_steps[name][2])
        for name, (t, u, y) in before_steps.items()
        if name in measured
    }
    return CellTuning(measured, before, after, poles, path, cost * STEP, responses)


def _number(value: float) -> str:
    return f"{value:.6g}"


def tuned_robot_text(text: str, tuning: CellTuning, displacement_source: str) -> str:
    """The robot file's text with its drives' cascade_poles and correction_path set to the
    tuning (replacing any there), every other line kept."""
    lines = text.splitlines()
    try:
        start = next(i for i, line in enumerate(lines) if line.rstrip() == "drives:")
    except StopIteration:
        raise FswgenError("tune-cell: the robot file has no top-level drives: section") from None
    end = start + 1
    while end < len(lines) and (not lines[end].strip() or lines[end][0] in " #"):
        end += 1
    body = lines[start + 1 : end]
    kept: list[str] = []
    skipping = False
    for line in body:
        stripped = line.lstrip()
        indent = len(line) - len(stripped)
        if indent == 2 and (stripped.startswith("cascade_poles:") or stripped.startswith("correction_path:")):
            skipping = True
            continue
        if skipping and stripped and indent > 2:
            continue
        skipping = False
        kept.append(line)
    last = max((i for i, line in enumerate(kept) if line.strip() and not line.lstrip().startswith("#")), default=-1)
    p = tuning.path
    fits = [
        f"  # {d}: measured TR {tuning.measured[d].TR:.4g} s, xi {tuning.measured[d].xi:.4g}; this cell's 2 mm {d} step"
        f" fits TR {tuning.after[d].TR:.4g} s, xi {tuning.after[d].xi:.4g}"
        for d in ("x", "y", "z")
        if d in tuning.measured and d in tuning.after
    ]
    added = [
        f"  # fswgen tune-cell --displacement {displacement_source} (eq. 5.26 fitted to the steps):",
        *fits,
        "  cascade_poles: " + pole_list(tuning.poles),
        f"  correction_path: {{delay_cycles: {p.delay_cycles}, omega: {_number(p.omega)}, xi: {_number(p.xi)}"
        + "".join(
            f", {name}: {{omega: {_number(lp[0])}, xi: {_number(lp[1])}}}"
            for name, lp in (("x", p.x), ("y", p.y))
            if lp is not None
        )
        + "}",
    ]
    kept[last + 1 : last + 1] = added
    out = lines[: start + 1] + kept + lines[end:]
    return "\n".join(out) + "\n"


def tuning_report(tuning: CellTuning, robot: Robot, displacement_source: str) -> dict:
    """The JSON report (``fswgen-cell-tuning/1``)."""

    def model(m: DisplacementModel) -> dict[str, float]:
        return {"Kdis": m.Kdis, "TR": m.TR, "xi": m.xi, "fit_percent": m.fit_percent}

    return {
        "format": "fswgen-cell-tuning/1",
        "robot": robot.source,
        "displacement": displacement_source,
        "tolerance": TOLERANCE,
        "met": tuning.met,
        "relative_errors_z": tuning.errors(),
        "relative_errors": {k: tuning.errors(k) for k in sorted(tuning.measured) if k in tuning.after},
        "cascade_poles": [p if isinstance(p, float) else pole_text(p) for p in tuning.poles],
        "correction_path": dataclasses.asdict(tuning.path),
        "superposition_rms_m": tuning.residual,
        "measured": {k: model(v) for k, v in tuning.measured.items()},
        "before": {k: model(v) for k, v in tuning.before.items()},
        "after": {k: model(v) for k, v in tuning.after.items()},
    }


def payload_text(payloads, source: str) -> str:
    """A top-level ``payload:`` list of the robot file format, for the payloads of a --payload file."""

    def numbers(values) -> str:
        return "[" + ", ".join(repr(float(v)) for v in values) + "]"

    lines = [f"payload:   # from {source} (fswgen tune-cell --payload)"]
    for p in payloads:
        lines.append(
            f"  - {{frame: {p.frame}, mass: {float(p.mass)!r}, com: {numbers(p.com)}, inertia: {numbers(p.inertia)}}}"
        )
    return "\n".join(lines) + "\n"


def write_tuned_robot(tuning: CellTuning, robot: Robot, out: Path, displacement_source: str) -> None:
    """The tuned robot file at ``out`` (atomically), checked to load with the tuned values."""
    from fswgen.io.files import atomic_write_text, read_text
    from fswgen.robot.robot_file import parse_robot

    text = tuned_robot_text(read_text(robot.robot_file, "robot file"), tuning, displacement_source)
    added = [p for p in robot.payloads if p.source != robot.robot_file]  # from --payload
    if added:
        if any(line.startswith("payload:") for line in text.splitlines()):
            raise FswgenError(
                f"tune-cell --payload: {robot.robot_file} has a payload section of its own: add the payload "
                "file's to it and tune that file"
            )
        text += payload_text(added, robot.source)
    tuned = parse_robot(text, str(out))
    assert tuned.drives is not None and tuned.drives.correction_path.delay_cycles == tuning.path.delay_cycles
    atomic_write_text(Path(out), text)
