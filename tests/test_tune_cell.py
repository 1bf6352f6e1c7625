"""``fswgen tune-cell``: the simulated cell's correction path matched to the thesis' measured
displacement model (Table 5.2), checked by closed forms and by the force design it enables."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from scipy import optimize

from fswgen.cli import main
from fswgen.robot.description import CorrectionPath

REPO = Path(__file__).resolve().parents[1]
MEASURED = REPO / "robots" / "displacements" / "kr500_2mt.yaml"
PROCESS = REPO / "robots" / "processes" / "al6082_nonlinear.yaml"
TABLE_5_2 = {"x": (0.9888, 0.0954, 0.6921), "y": (0.9890, 0.0916, 0.7109), "z": (0.9876, 0.0952, 0.6811)}
"""Kdis, TR, xi_R of the KR500's measured displacement models (thesis Table 5.2)."""


def second_order_step(t, K, T, xi):
    """The closed-form unit step of K / (1 + 2 xi T s + T^2 s^2), 0 < xi < 1 (t >= 0)."""
    wn = 1.0 / T
    wd = wn * np.sqrt(1.0 - xi * xi)
    envelope = np.exp(-xi * wn * t)
    return K * (1.0 - envelope * (np.cos(wd * t) + xi / np.sqrt(1.0 - xi * xi) * np.sin(wd * t)))


def test_the_path_is_the_zero_order_hold_of_its_low_pass_and_a_whole_cycle_dead_time():
    """A unit step through the path: at each cycle's end the held low-pass equals the continuous
    closed form exactly (the input is constant over the cycle); the dead time shifts it by d cycles."""
    from fswgen.sim.correction_path import CYCLE, PathState, transfer_function

    path = CorrectionPath(3, 14.0, 0.6)
    state = PathState(path, 2)
    out = np.array([state.step(np.array([1.0, -2.0])) for _ in range(60)])
    k = np.arange(60)
    expected = np.where(k >= 3, second_order_step((k - 3 + 1) * CYCLE, 1.0, 1 / 14.0, 0.6), 0.0)
    assert np.allclose(out[:, 0], expected, atol=1e-12) and np.allclose(out[:, 1], -2 * expected, atol=1e-12)
    tf = transfer_function(path)  # the design's form: the low-pass and a Padé dead time
    for w in (0.5, 3.0, 10.0):
        exact = 14.0**2 / ((1j * w) ** 2 + 2 * 0.6 * 14.0 * 1j * w + 14.0**2) * np.exp(-1j * w * 3 * CYCLE)
        assert complex(tf(1j * w)) == pytest.approx(exact, abs=1e-6)
    same = PathState(CorrectionPath(), 1)
    assert same.step(np.array([0.3]))[0] == 0.3


def test_the_cartesian_path_filters_each_direction_by_its_own_low_pass():
    """A path with x and y low-passes of its own acts on the twist J o: at a fixed pose, a joint
    offset step whose twist is (1, −2, 3, 0.1, 0, 0) comes out, mapped back by J, as each
    component's own zero-order-hold low-pass step (closed form, the rotation through z's) after
    the dead time; with the low-passes all equal it is the joint path's output."""
    from fswgen.sim.correction_path import CYCLE, CartesianPathState, PathState

    rng = np.random.default_rng(3)
    J = rng.normal(size=(6, 6)) + 4 * np.eye(6)
    twist = np.array([1.0, -2.0, 3.0, 0.1, 0.0, 0.0])
    offset = np.linalg.solve(J, twist)
    path = CorrectionPath(2, 14.0, 0.6, x=(30.0, 1.2), y=(9.0, 0.4))
    state = CartesianPathState(path)
    out = np.array([J @ state.step(offset, J) for _ in range(50)])
    k = np.arange(50)
    for c, (w, xi) in enumerate([(30.0, 1.2), (9.0, 0.4), (14.0, 0.6), (14.0, 0.6)]):
        if xi < 1:
            closed = second_order_step((k - 2 + 1) * CYCLE, 1.0, 1 / w, xi)
        else:  # overdamped: two real poles p1, p2
            p1, p2 = -w * (xi - np.sqrt(xi * xi - 1)), -w * (xi + np.sqrt(xi * xi - 1))
            tk = (k - 2 + 1) * CYCLE
            closed = 1 + (p2 * np.exp(p1 * tk) - p1 * np.exp(p2 * tk)) / (p1 - p2)
        expected = np.where(k >= 2, closed, 0.0) * twist[c]
        assert np.allclose(out[:, c], expected, atol=1e-12), c
    same = CorrectionPath(2, 14.0, 0.6, x=(14.0, 0.6), y=(14.0, 0.6))
    cartesian, joints = CartesianPathState(same), PathState(CorrectionPath(2, 14.0, 0.6), 6)
    for _ in range(20):
        assert np.allclose(cartesian.step(offset, J), joints.step(offset), atol=1e-12)


def test_tune_cell_reproduces_table_5_2_and_makes_the_fast_design_safe_on_the_real_loop(
    models, kr500_cell, cell_dir, tmp_path, capsys
):
    """tune-cell on the bundled KR500 and Table 5.2: the tuned cell's simulated 2 mm steps in x, y
    and z, fitted here by the closed-form step (scipy curve_fit), have the measured TR and xi_R
    within 10 % (x and y through low-passes of their own: with z's alone their xi_R were 23 % low); the
    robot file it writes loads with the path; and the fast/soft force controller designed on the
    tuned cell keeps a safe margin on the measured model (> 40 deg; measured 42 deg: at the 8.3 rad/s
    crossover the tuned cell lags the eq. 5.26 model by 13 deg, dynamics of the cascade and the
    spindle's wrist that a second-order model has not), where the untuned cell's design has about
    -27 deg (test_force_control)."""
    from fswgen.dynamics.numeric import NumericModel
    from fswgen.force.cell_design import design_force_controller
    from fswgen.force.design import DesignSettings
    from fswgen.force.plant import STEP, displacement_steps
    from fswgen.kinematics.reference_trajectories import SeamSettings
    from fswgen.robot.robot_file import load_robot
    from fswgen.sim.controller import CascadeController
    from fswgen.sim.plant import Plant

    out, report = tmp_path / "tuned.yaml", tmp_path / "tuning.json"
    with pytest.raises(SystemExit) as exc:
        main(
            [
                *f"tune-cell --displacement {MEASURED} --out {out} --json {report} --plots {tmp_path}".split(),
                *["--model-dir", str(cell_dir), "--quiet"],
            ]
        )
    printed = capsys.readouterr().out
    assert exc.value.code == 0 and "(goal within 10 %: met)" in printed
    assert (tmp_path / "tune_cell.png").stat().st_size > 10_000
    data = json.loads(report.read_text())
    assert data["format"] == "fswgen-cell-tuning/1" and data["met"] is True
    tuned = load_robot(out)
    path = tuned.drives.correction_path
    written = {k: tuple(v) if isinstance(v, list) else v for k, v in data["correction_path"].items()}
    assert path == CorrectionPath(**written) and path.omega > 0 and path.per_direction
    assert tuned.drives.cascade_poles == models["kr500_2mt"].robot.drives.cascade_poles  # kept by default

    model = models["kr500_2mt"]
    numeric = NumericModel(model)
    seam = SeamSettings()
    steps = displacement_steps(
        Plant(numeric, kr500_cell),
        CascadeController(numeric, path=path),
        seam.start,
        seam.near_for(model.robot, seam.start),
        1.5,
        0.1,
    )
    for direction, (t, _, y) in steps.items():
        after = t >= 0.1
        (_, TR, xi), _ = optimize.curve_fit(
            second_order_step,
            t[after] - 0.1,
            y[after] / STEP,
            p0=[1.0, 0.1, 0.7],
            bounds=([0.5, 1e-3, 0.05], [1.5, 1, 0.99]),
        )
        assert abs(TR / TABLE_5_2[direction][1] - 1.0) <= 0.10, direction
        assert abs(xi / TABLE_5_2[direction][2] - 1.0) <= 0.10, direction
        assert data["after"][direction]["TR"] == pytest.approx(TR, rel=0.02)  # the report's fit is this one

    # the design on the tuned cell (same model, so the robot keeps the bundled file's cache key)
    robot = dataclasses.replace(model.robot, drives=dataclasses.replace(model.robot.drives, correction_path=path))
    design = design_force_controller(
        robot,
        DesignSettings(performance="fast", surface="soft", crossover_rule="closed-loop"),
        PROCESS,
        9000.0,
        "cell",
        cell_dir,
        None,
        MEASURED,
    )
    assert design.margins[0].phase_margin == pytest.approx(55.0, abs=0.5)
    assert design.other_margins["measured"][0].phase_margin > 40.0
    assert design.other_margins["measured"][1].phase_margin > 40.0


@pytest.mark.parametrize(
    ("entry", "words"),
    [
        ("{delay_cycles: -1}", "drives.correction_path.delay_cycles: expected 0..50"),
        ("{delay_cycles: 1.5}", "drives.correction_path.delay_cycles: expected an integer"),
        ("{omega: -3}", "drives.correction_path.omega: the low-pass's natural frequency must not be negative"),
        ("{xi: 0.7}", "drives.correction_path.xi: a damping ratio needs the low-pass's omega"),
        ("{omega: 10, xi: 0}", "drives.correction_path.xi: the low-pass's damping ratio must be positive"),
        ("{omega: 10, zeta: 0.7}", "drives.correction_path.zeta: unknown key 'zeta'"),
        ("{omega: 10, x: {xi: 0.7}}", "drives.correction_path.x: missing required key 'omega'"),
        ("{omega: 10, y: {omega: -1}}", "drives.correction_path.y.omega: the low-pass's natural frequency"),
        ("{omega: 10, x: 3}", "drives.correction_path.x: expected a mapping"),
    ],
)
def test_bad_correction_paths_are_one_line_errors(entry, words):
    from fswgen.robot import parse_robot
    from fswgen.robot.robot_file import RobotFileError, bundled_robot_path

    text = bundled_robot_path("kr500_2mt").read_text(encoding="utf-8")
    with pytest.raises(RobotFileError) as exc:
        parse_robot(text.replace("\ndrives:\n", f"\ndrives:\n  correction_path: {entry}\n", 1), "bad.yaml")
    message = str(exc.value)
    assert words in message and message.startswith("bad.yaml") and "\n" not in message


def test_tune_cell_refuses_a_robot_without_drives(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(
            [
                *f"tune-cell --robot {REPO / 'robots' / 'puma560.yaml'} --displacement {MEASURED}".split(),
                *["--out", str(tmp_path / "t.yaml"), "--quiet"],
            ]
        )
    err = capsys.readouterr().err
    errors = [line for line in err.splitlines() if not line.startswith("warning: ")]  # the PUMA file's own warnings
    assert exc.value.code == 2 and len(errors) == 1 and "tune-cell needs the flexible joints" in errors[0]
    assert not (tmp_path / "t.yaml").exists()


def test_the_tuned_file_keeps_a_payload_given_with_payload(tmp_path):
    """tune-cell --payload writes the payload file's payloads into the tuned robot file (the tuning
    is for the robot with them): it loads with the same inertia, the tuned complex poles and path;
    a robot file with a payload section of its own is refused rather than given a second one."""
    from fswgen.errors import FswgenError
    from fswgen.force.plant import DisplacementModel
    from fswgen.force.tune_cell import CellTuning, write_tuned_robot
    from fswgen.robot.robot_file import bundled_robot_path, load_robot

    spindle = tmp_path / "spindle.yaml"
    spindle.write_text("payload: {frame: 6, mass: 390, com: [0, 0, -0.25], inertia: [12.025, 12.025, 7.8, 0, 0, 0]}\n")
    robot = load_robot(bundled_robot_path("kr500_2mt_bare"), payload=spindle)
    z = DisplacementModel("z", 0.99, 0.095, 0.68, 99.0, 1e-5, ([1.0], [1.0]), 99.0, 1e-5)
    poles = (-4.0, -27 + 20j, -27 - 20j)
    path = CorrectionPath(0, 17.6652, 0.471381)
    tuning = CellTuning({"z": z}, {"z": z}, {"z": z}, poles, path, 0.0, {})
    out = tmp_path / "tuned.yaml"
    write_tuned_robot(tuning, robot, out, "table.yaml")
    tuned = load_robot(out)
    assert [b.M for b in tuned.inertia] == [b.M for b in robot.inertia] and tuned.inertia == robot.inertia
    assert tuned.drives.cascade_poles == poles and tuned.drives.correction_path == path
    with pytest.raises(FswgenError, match="has a payload section of its own"):
        write_tuned_robot(tuning, load_robot(out, payload=spindle), tmp_path / "again.yaml", "table.yaml")
    assert not (tmp_path / "again.yaml").exists()


def test_tune_poles_keeps_the_velocity_loop_within_its_margin(models, bare_kr500_model):
    """--tune-poles on the KR500 with its spindle: the poles x1.4 would take Kv T λ past 1 (the
    velocity loop's gain margin of 2, docs/simulator.md), so they are not tried; the bare arm's
    are (its λ is a third). Kv T λ recomputed on other states of the box."""
    from fswgen.dynamics.numeric import NumericModel
    from fswgen.force.tune_cell import POLE_SCALES, scales_within_margin
    from fswgen.sim.controller import CascadeController
    from fswgen.simplify.box import box_from_limits

    numeric = NumericModel(models["kr500_2mt"])
    base = numeric.robot.drives.cascade_poles
    said: list[str] = []
    kept = scales_within_margin(numeric, base, POLE_SCALES, said.append)
    assert 1.4 not in kept and 1.0 in kept and any("not trying the poles x1.4" in line for line in said)
    box = box_from_limits(numeric.robot).sample(4000, 1)[0]
    for scale, expect_within in ((max(kept), True), (1.4, False)):
        poles = tuple(p * scale for p in base)
        gain = np.max(CascadeController(numeric, poles=poles).velocity_loop_gain(box))
        assert (gain <= 1.0) == expect_within, (scale, gain)
    assert 1.4 in scales_within_margin(NumericModel(bare_kr500_model), base, POLE_SCALES)
