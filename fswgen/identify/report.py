"""``identify-robot``: the pipeline from a log to an identified robot file, and its report."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from fswgen.dynamics.model import SymbolicModel
from fswgen.identify.idim import (
    IdentificationSettings,
    IdentifiedParameters,
    identify_parameters,
    read_identification_log,
)
from fswgen.identify.robot_output import identified_robot_text
from fswgen.robot.description import Robot


@dataclass(frozen=True)
class RobotIdentification:
    model: SymbolicModel
    result: IdentifiedParameters
    ols: IdentifiedParameters  # plain OLS on the unfiltered log, for comparison
    robot_text: str
    log: str
    consistent: object | None = None  # fswgen.identify.consistent.ConsistentEstimate


def identify_robot(
    robot: Robot,
    log_path: Path,
    settings: IdentificationSettings | None = None,
    model_dir: Path | None = None,
    simplified: Path | None = None,
    progress: Callable[[str], None] | None = None,
    consistent: bool = False,
    trajectory: Path | None = None,
) -> RobotIdentification:
    """The model and compiled regressor of ``robot``, the log, IDIM-WLS (with the negligible
    parameters of ``simplified`` dropped), a plain OLS for comparison, the identified robot file."""
    import dataclasses

    from fswgen.dynamics.cache import model_dir_for, model_for
    from fswgen.identify.regressor import compiled_regressor
    from fswgen.simplify.simplified_json import read_simplified

    settings = settings or IdentificationSettings()
    log = read_identification_log(log_path, robot.n, settings.positions)
    if simplified is not None:
        negligible = tuple(read_simplified(simplified, robot).get("negligible_parameters", []))
        settings = dataclasses.replace(settings, dropped=tuple(settings.dropped) + negligible)
    model, _, _ = model_for(robot, model_dir, progress=progress)
    module = compiled_regressor(model, model_dir_for(robot, model_dir), offsets=settings.offsets, progress=progress)
    names = tuple(module.Y_NAMES)
    if progress is not None:
        progress(f"identifying {len(names)} parameters from {log_path} (IDIM, weighted least squares)")
    reference = None
    if trajectory is not None:
        from fswgen.kinematics.trajectory import read_trajectory

        reference = read_trajectory(trajectory, robot.n)
    result = identify_parameters(model, log, module.Y_batch, names, settings, reference)
    plain = dataclasses.replace(settings, filtered=False, weighted=False, max_relative_sigma=None, slow=0.0)
    ols = identify_parameters(model, log, module.Y_batch, names, plain)
    estimate = None
    if consistent:
        from fswgen.identify.consistent import consistent_estimate

        if progress is not None:
            progress("the physically consistent estimate (pseudo-inertias through their Cholesky factors)")
        estimate = consistent_estimate(model, result)
    text = identified_robot_text(robot.source, model, result, str(log_path), estimate)
    return RobotIdentification(model, result, ols, text, str(log_path), estimate)


def identification_json(run: RobotIdentification) -> dict:
    """The report (format fswgen-robot-identification/1)."""
    r, s = run.result, run.result.settings
    columns = []
    file_values = {p.name: p.value for p in run.model.base.parameters}
    for k, name in enumerate(r.names):
        columns.append(
            {
                "name": name,
                "value": float(r.values[k]),
                "sigma": float(r.sigma_correlated[k]),
                "relative_sigma_percent": None if not r.kept[k] else float(r.relative_sigma[k]),
                "kept": bool(r.kept[k]),
                "dropped_because": r.dropped_reason.get(name),
                "ols_unfiltered": float(run.ols.values[k]),
                "file_value": file_values.get(name),
            }
        )
    return {
        "format": "fswgen-robot-identification/1",
        "log": run.log,
        "robot": {"name": run.model.robot.name, "sha256": run.model.robot.sha256},
        "settings": {
            "cutoff_hz": s.cutoff,
            "order": s.order,
            "decimation": s.decimation,
            "positions": s.positions,
            "max_relative_sigma_percent": s.max_relative_sigma,
            "slow": s.slow,
        },
        "rows": r.rows,
        "condition_number": r.condition,
        "correlation_time": r.correlation,
        "joint_sigma": [float(x) for x in r.joint_sigma],
        "residual_rms": [float(x) for x in r.residual_rms],
        "torque_rms": [float(x) for x in r.torque_rms],
        "ols_unfiltered_residual_rms": [float(x) for x in run.ols.residual_rms],
        "parameters": columns,
        "consistent": None
        if run.consistent is None
        else {
            "values": dict(zip(r.names, (float(v) for v in run.consistent.values), strict=True)),
            "distance_sigma": dict(zip(r.names, (float(v) for v in run.consistent.distance_sigma), strict=True)),
            "weighted_residual_rms": run.consistent.residual_rms,
            "unconstrained_weighted_residual_rms": run.consistent.unconstrained_residual_rms,
            "bodies": {str(j): values for j, values in run.consistent.standard.items()},
        },
    }


def identification_markdown(run: RobotIdentification) -> str:
    r = run.result
    lines = [
        f"# Identification of {run.model.robot.name} from {run.log}",
        "",
        f"IDIM, weighted least squares: {r.rows} decimated samples, condition number {r.condition:.1f}, "
        f"residual correlation time {r.correlation:.1f} samples (sigma widened by its square root).",
        "",
        "| joint | torque RMS | residual RMS | residual % | plain OLS residual RMS |",
        "|---|---|---|---|---|",
    ]
    for j in range(run.model.n):
        lines.append(
            f"| {j + 1} | {r.torque_rms[j]:.4g} | {r.residual_rms[j]:.4g} | "
            f"{100 * r.residual_rms[j] / max(r.torque_rms[j], 1e-300):.2f} | {run.ols.residual_rms[j]:.4g} |"
        )
    lines += ["", "| parameter | estimate | sigma | %sigma | plain OLS | note |", "|---|---|---|---|---|---|"]
    for k, name in enumerate(r.names):
        note = "" if r.kept[k] else f"dropped: {r.dropped_reason.get(name, '')}"
        rel = f"{r.relative_sigma[k]:.2f}" if r.kept[k] else ""
        lines.append(
            f"| {name} | {r.values[k]:.6g} | {r.sigma_correlated[k]:.3g} | {rel} | {run.ols.values[k]:.6g} | {note} |"
        )
    return "\n".join(lines) + "\n"
