"""identify-robot on a log simulated by fswgen's flexible cell (realistic sensor noise) for a KR500
whose inertias and friction are not the bundled ones, excited by trajectory excitation: the
parameters against the truth, the torques on another trajectory, the identified robot file
through derive and check, plain OLS for comparison, and bad input. The excitation is the one of
tests/data (trajectory excitation's, committed: see tests/data/README.md)."""

from __future__ import annotations

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from fswgen.cli import main
from fswgen.robot.robot_file import bundled_robot_path

DATA = Path(__file__).resolve().parent / "data"
SCALES = {1: 1.1, 2: 0.9, 3: 1.15, 4: 0.85, 5: 1.2, 6: 0.8}  # every parameter of body j scaled (stays consistent)
FRICTION = {1: (250.0, 420.0), 2: (400.0, 330.0), 3: (200.0, 360.0), 4: (75.0, 45.0), 5: (40.0, 65.0), 6: (35.0, 20.0)}


def _other_kr500(path: Path) -> Path:
    """The KR500 arm alone (kr500_2mt_bare: the excitation in tests/data was optimised for it) with
    each body's inertial parameters scaled and other link friction."""
    text = bundled_robot_path("kr500_2mt_bare").read_text(encoding="utf-8")

    def body(match: re.Match) -> str:
        j, fields = int(match.group(1)), match.group(2)
        scaled = re.sub(
            r"(XX|XY|XZ|YY|YZ|ZZ|MX|MY|MZ|M): (-?[0-9.eE+-]+)", lambda m: f"{m[1]}: {float(m[2]) * SCALES[j]!r}", fields
        )
        return f"  {j}: {{{scaled}}}"

    text = re.sub(r"^  (\d): \{(XX.*)\}", body, text, flags=re.M)
    for j, (fc, fv) in FRICTION.items():
        text = re.sub(
            rf"^  {j}: {{Fc: [0-9.]+, Fv: [0-9.]+}}", f"  {j}: {{Fc: {fc}, Fv: {fv}}}", text, count=1, flags=re.M
        )
    path.write_text(text.replace("name: kr500_2mt_bare", "name: kr500_other"), encoding="utf-8")
    return path


def _run(args: list[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main([*args, "--quiet"])
    assert exc.value.code == 0


@pytest.fixture(scope="module")
def identified(tmp_path_factory):
    """(folder, robot file): the excitation, the simulated log and identify-robot's outputs."""
    folder = tmp_path_factory.mktemp("identify")
    robot = _other_kr500(folder / "other.yaml")
    common = ["-r", str(robot), "--model-dir", str(folder / "model")]
    log, out = str(folder / "log.csv"), str(folder / "identified.yaml")
    shutil.copy(DATA / "kr500_excitation.csv", folder / "exc.csv")  # trajectory excitation's (tests/data)
    _run(["simulate", *common, "--trajectory", str(folder / "exc.csv"), "--noise", "--observer", "none", "--out", log])
    reports = ["--json", str(folder / "report.json"), "--markdown", str(folder / "report.md"), "--plots", str(folder)]
    _run(["identify-robot", log, *common, "--out", out, *reports])
    return folder, robot


def _truth(folder: Path, robot: Path):
    """The robot's model, its compiled regressor and the true column values (checked against
    Pinocchio in test_regressor)."""
    from fswgen.dynamics.cache import model_for
    from fswgen.identify.regressor import compiled_regressor
    from fswgen.robot import load_robot

    model, _, _ = model_for(load_robot(robot), folder / "model")
    module = compiled_regressor(model, folder / "model")
    return model, module, dict(zip(module.Y_NAMES, module.Y_BETA, strict=True))


def _torque_errors(folder: Path, robot: Path, values: dict[str, float]) -> np.ndarray:
    """Per joint, RMS(Y β − true torque) / RMS(true torque) on the 15 s identification trajectory
    (seed 5, not the excitation), β the columns' ``values``."""
    from fswgen.kinematics.reference_trajectories import identification_trajectory
    from fswgen.robot import load_robot

    _, module, _ = _truth(folder, robot)
    traj = identification_trajectory(load_robot(robot), 15.0, seed=5)
    Y = module.Y_batch(traj.q, traj.qd, traj.qdd)
    true = Y @ module.Y_BETA
    error = Y @ np.array([values[x] for x in module.Y_NAMES]) - true
    return np.sqrt(np.mean(error**2, axis=0)) / np.sqrt(np.mean(true**2, axis=0))


def test_well_excited_parameters_are_within_3_sigma_and_5_percent(identified):
    """Every kept estimate within 3 σ (σ widened for the correlated residuals); those with
    %σ ≤ 5 % (the well-excited ones, at least 15: the arm's inertias and gravity, the friction)
    also within 10 % of the truth (2 σ at most: a 5 % bound would fail one in three of the
    parameters at %σ 5 % by chance; measured: at most 5.6 %, Fv6 at 1.2 σ); the dropped ones are
    the poorly excited (%σ above 30 %)."""
    folder, robot = identified
    _, _, truth = _truth(folder, robot)
    report = json.loads((folder / "report.json").read_text())
    good = 0
    for p in report["parameters"]:
        if not p["kept"]:
            assert "%sigma" in p["dropped_because"]
            continue
        error = p["value"] - truth[p["name"]]
        assert abs(error) <= 3 * p["sigma"], p
        if p["relative_sigma_percent"] <= 5.0:
            good += 1
            assert abs(error) <= 0.10 * abs(truth[p["name"]]), p
    assert good >= 15


def test_identified_model_predicts_another_trajectory_within_3_percent(identified):
    """On the 15 s identification trajectory (not the excitation), Y β̂ is within 3 % RMS of the
    true torques on every joint; a plain OLS on the unfiltered log does worse on every wrist joint."""
    folder, robot = identified
    parameters = json.loads((folder / "report.json").read_text())["parameters"]
    idim = _torque_errors(folder, robot, {p["name"]: p["value"] for p in parameters})
    ols = _torque_errors(folder, robot, {p["name"]: p["ols_unfiltered"] for p in parameters})
    print("relative RMS torque error per joint: IDIM", idim.round(4), "plain OLS", ols.round(4))
    assert np.all(idim <= 0.03)
    assert np.all(idim[3:] < ols[3:])


def test_identified_robot_file_runs_through_the_pipeline(identified, tmp_path):
    """The written robot file loads, derives to the identified base parameters (one realisation:
    each on the standard parameter that stands for it), passes `check` with the budgets the
    true robot passes, and emits its code."""
    from fswgen.dynamics.model import derive_model
    from fswgen.robot import load_robot

    folder, robot = identified
    report = json.loads((folder / "report.json").read_text())
    model = derive_model(load_robot(folder / "identified.yaml"))
    estimated = {p["name"]: p["value"] for p in report["parameters"]}
    for p in model.base.parameters:
        assert p.value == pytest.approx(estimated[p.name], rel=1e-9, abs=1e-9)
    assert (folder / "torques.png").is_file() and "| parameter |" in (folder / "report.md").read_text()
    budget = tmp_path / "budget.yaml"
    budget.write_text("global: {M: 0.03, H: 0.05, T: 0.05}\n")
    for path in (robot, folder / "identified.yaml"):
        _run(["check", "-r", str(path), "--budget", str(budget), "--points", "2000"])
    _run(["emit", "-r", str(folder / "identified.yaml"), "--lang", "c", "--out", str(tmp_path / "code")])
    assert (tmp_path / "code" / "kr500_other_model.c").is_file()


def _fails(log: Path, folder: Path, robot: Path, out: Path, capsys) -> str:
    """identify-robot on ``log``: exit code 2, nothing written; its stderr."""
    with pytest.raises(SystemExit) as exc:
        main(["identify-robot", str(log), "-r", str(robot), "--model-dir", str(folder / "model"), "--out", str(out)])
    assert exc.value.code == 2 and not out.exists()
    return capsys.readouterr().err


def test_bad_logs_are_one_line_errors(identified, tmp_path, capsys):
    """A log without the needed columns, with NaNs, or from a trajectory that does not excite the
    parameters (rank-deficient: the error names them)."""
    folder, robot = identified
    lines = (folder / "log.csv").read_text().splitlines()
    header = lines[0].split(",")
    cases = {
        "missing": [",".join(c for c in header if c != "I3")]
        + [",".join(v for c, v in zip(header, row.split(","), strict=True) if c != "I3") for row in lines[1:]],
        "nan": [lines[0], lines[1].replace(lines[1].split(",")[header.index("I2")], "nan", 1), *lines[2:]],
    }
    expected = {"missing": "missing column I3", "nan": "column I2: non-finite value"}
    for name, content in cases.items():
        path = tmp_path / f"{name}.csv"
        path.write_text("\n".join(content) + "\n")
        err = _fails(path, folder, robot, tmp_path / "x.yaml", capsys).strip().splitlines()
        assert len(err) == 1 and err[0].startswith("fswgen: error: ") and expected[name] in err[0], err
    still = tmp_path / "still.csv"  # the robot at rest: only gravity is seen
    t = 0.012 * np.arange(100)
    still.write_text("\n".join([lines[0]] + [",".join([repr(float(x)), *lines[1].split(",")[1:]]) for x in t]) + "\n")
    err = _fails(still, folder, robot, tmp_path / "x.yaml", capsys)
    assert "does not excite" in err and "ZZ1R" in err


def test_offsets_recover_a_current_offset(identified, tmp_path, capsys):
    """--offsets: 0.5 A added to the logged current of motor 2 is a torque offset N22 kt2 0.5 on
    joint 2 (the gear matrix's column 2 holds only N22); identified within 5 %."""
    from fswgen.robot import load_robot

    folder, robot = identified
    drives = load_robot(robot).drives
    lines = (folder / "log.csv").read_text().splitlines()
    column = lines[0].split(",").index("I2")
    shifted = [lines[0]]
    for row in lines[1:]:
        values = row.split(",")
        values[column] = repr(float(values[column]) + 0.5)
        shifted.append(",".join(values))
    log = tmp_path / "offset.csv"
    log.write_text("\n".join(shifted) + "\n")
    report = tmp_path / "r.json"
    args = ["identify-robot", str(log), "-r", str(robot), "--model-dir", str(folder / "model"), "--offsets"]
    _run([*args, "--out", str(tmp_path / "o.yaml"), "--json", str(report)])
    capsys.readouterr()
    values = {p["name"]: p for p in json.loads(report.read_text())["parameters"]}
    expected = drives.ratio_matrix()[1, 1] * drives.torque_constant[1] * 0.5
    assert values["Off2"]["kept"] and values["Off2"]["value"] == pytest.approx(expected, rel=0.05)


def test_consistent_estimate_is_physical_and_close_to_the_unconstrained_one(identified, tmp_path, capsys):
    """--consistent: every body of the written robot file is physically realisable (the robot
    file's own checks find nothing: positive masses, inertia about the centre of mass positive
    definite, triangle inequalities), where the unconstrained realisation is not; its base
    parameters are the report's consistent values, within 3 σ of the unconstrained estimate
    for every kept one, and it predicts the other trajectory within 5 % per joint (measured:
    at most 2.1 %, joint 6; the constraints cost a little on the poorly excited wrist)."""
    from fswgen.dynamics.model import derive_model
    from fswgen.robot import load_robot

    folder, robot = identified
    out, report = tmp_path / "consistent.yaml", tmp_path / "r.json"
    args = ["identify-robot", str(folder / "log.csv"), "-r", str(robot), "--model-dir", str(folder / "model")]
    _run([*args, "--consistent", "--out", str(out), "--json", str(report)])
    capsys.readouterr()
    data = json.loads(report.read_text())["consistent"]
    physical = load_robot(out)
    assert physical.warnings == () and load_robot(folder / "identified.yaml").warnings != ()
    for name, distance in data["distance_sigma"].items():
        assert distance <= 3.0, name
    model = derive_model(physical)
    for p in model.base.parameters:
        assert p.value == pytest.approx(data["values"][p.name], rel=1e-8, abs=1e-8)
    assert np.all(_torque_errors(folder, robot, data["values"]) <= 0.05)


def test_the_commanded_trajectory_can_feed_the_regressor(identified, tmp_path, capsys):
    """--trajectory: the excitation's own q, q̇, q̈ in the regressor (the torques from the log)
    also predict the other trajectory within 4 % per joint (measured: at most 2.8 %, joint 1); a
    log longer than the trajectory is a one-line error."""

    folder, robot = identified
    report = tmp_path / "r.json"
    args = ["identify-robot", str(folder / "log.csv"), "-r", str(robot), "--model-dir", str(folder / "model")]
    _run([*args, "--trajectory", str(folder / "exc.csv"), "--out", str(tmp_path / "t.yaml"), "--json", str(report)])
    capsys.readouterr()
    values = {p["name"]: p["value"] for p in json.loads(report.read_text())["parameters"]}
    assert np.all(_torque_errors(folder, robot, values) <= 0.04)
    short = tmp_path / "short.csv"
    short.write_text("\n".join((folder / "exc.csv").read_text().splitlines()[:300]) + "\n")
    with pytest.raises(SystemExit) as exc:
        main([*args, "--trajectory", str(short), "--out", str(tmp_path / "x.yaml")])
    assert exc.value.code == 2 and "beyond the trajectory" in capsys.readouterr().err


def test_a_robot_without_drives_from_measured_torques(tmp_path, capsys):
    """The PUMA 560 (no drives): its optimised excitation under `simulate --rigid`, whose log holds
    the joint torques (tau<j>) and link positions (q<j>), identified with --positions q: the
    torques are reproduced on the log within 0.5 % RMS per joint and every estimate with %σ ≤ 1 %
    (at least ten of them) is within 5 % of the truth. The log has no noise: its residual, the
    12 ms sampling of torques held for 1 ms, is systematic, not white, so σ only ranks how well
    each parameter is excited; a small parameter at a few % σ can take 10-15 % of that systematic
    residual (seen: YZ2, 0.024 kg m², 13 % off at 3.9 % σ, on one machine's excitation)."""
    from fswgen.dynamics.cache import model_for
    from fswgen.identify.regressor import compiled_regressor
    from fswgen.robot import load_robot

    robot = Path(__file__).resolve().parents[1] / "robots" / "puma560.yaml"
    common = ["-r", str(robot), "--model-dir", str(tmp_path / "model")]
    _run(["trajectory", "excitation", *common, "--iterations", "30", "--out", str(tmp_path / "exc.csv")])
    _run(
        ["simulate", "--rigid", *common, "--trajectory", str(tmp_path / "exc.csv"), "--out", str(tmp_path / "log.csv")]
    )
    report = tmp_path / "r.json"
    outputs = ["--out", str(tmp_path / "p.yaml"), "--json", str(report)]
    _run(["identify-robot", str(tmp_path / "log.csv"), *common, "--positions", "q", *outputs])
    capsys.readouterr()
    data = json.loads(report.read_text())
    assert np.all(np.array(data["residual_rms"]) <= 0.005 * np.array(data["torque_rms"]))
    model, _, _ = model_for(load_robot(robot), tmp_path / "model")
    module = compiled_regressor(model, tmp_path / "model")
    truth = dict(zip(module.Y_NAMES, module.Y_BETA, strict=True))
    checked = 0
    for p in data["parameters"]:
        if p["kept"] and p["relative_sigma_percent"] <= 1.0:
            checked += 1
            error = p["value"] - truth[p["name"]]
            assert abs(error) <= 0.05 * abs(truth[p["name"]]), p
    assert checked >= 10


def test_link_positions_carry_the_deflection_of_the_springs_torque(identified):
    """θl − Kr⁻¹ Γs from the log's motor positions and currents equals the simulator's true link
    positions: Γs, the springs' torque, includes the A2 compensator's (it acts on the link beside
    the spring), which the model's torque M q̈ + H + Ffr does not: with that torque A2's deflection
    would be off by T_extra/K2, more than its whole deflection. Measured on the excitation: within
    0.9 % (A2), 2.3 % (A3) and 6.2 % (A5: Γs also holds the joint damper's torque while moving) of
    each loaded joint's RMS deflection."""
    from fswgen.dynamics.cache import model_for
    from fswgen.dynamics.numeric import NumericModel
    from fswgen.identify.idim import link_positions, read_identification_log
    from fswgen.robot import load_robot

    folder, robot = identified
    model = model_for(load_robot(robot), folder / "model")[0]
    numeric = NumericModel(model)
    log = read_identification_log(folder / "log.csv", 6)
    period = float(log.t[1] - log.t[0])
    rate = np.gradient(log.theta_l, period, axis=0)
    q = link_positions(numeric, log.theta_l, rate, np.gradient(rate, period, axis=0), log.current)
    truth = read_identification_log(folder / "log.csv", 6, positions="q").q
    deflection = np.sqrt(np.mean((log.theta_l - truth) ** 2, axis=0))
    error = np.sqrt(np.mean((q - truth) ** 2, axis=0))
    assert np.all(error[[1, 2, 4]] <= 0.10 * deflection[[1, 2, 4]]), (error, deflection)
