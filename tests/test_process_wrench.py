"""The other process forces in the simulated cell (eq. 4.5): the travel force Fx, the lateral force
Fy and the spindle torque Cz, checked against eq. 4.5 evaluated on the log, then what they are for:
the observer's F-hat x, y, Cz and the eq. 4.20 variant of the flexibility method."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fswgen.dynamics.numeric import NumericModel
from fswgen.fsw.environment import load_process
from fswgen.kinematics.reference_trajectories import SeamSettings, linear_seam
from fswgen.kinematics.transforms import frame_transform
from fswgen.observer import EmittedObserver
from fswgen.sim.controller import CascadeController
from fswgen.sim.plant import Plant
from fswgen.sim.simulator import SimSettings, simulate
from fswgen.simplify.recursive_form import simplified_numeric

PROCESSES = Path(__file__).resolve().parents[1] / "robots" / "processes"
WRENCH = PROCESSES / "al6082_nonlinear_wrench.yaml"
K_X, K_Y, K_Z = 22.5, 7.5, 0.008  # the bundled file's eq. 4.5 (alpha 1; beta 1 for Fx, Fy)


@pytest.fixture(scope="module")
def welds(models, kr500_cell, tmp_path_factory):
    """The IS1709J seam (0.6 s ramps, 400 mm/min) pressing 9 kN, with and without eq. 4.5's forces,
    the exact model's observer online (the simplified one adds its model error, a few hundred N
    of F-hat x, y here); both logs also written as CSV (what identify reads)."""
    from fswgen.fsw.robot_log import read_robot_log

    model = models["kr500_2mt"]
    numeric = NumericModel(model)
    traj = linear_seam(model.robot, SeamSettings(duration=3.0))
    out = {}
    folder = tmp_path_factory.mktemp("welds")
    for name, process in (("wrench", WRENCH), ("axial", PROCESSES / "al6082_nonlinear.yaml")):
        observer = EmittedObserver(kr500_cell, model.robot, traj.q[0])
        log = simulate(
            Plant(numeric, kr500_cell),
            CascadeController(numeric),
            traj,
            settings=SimSettings.realistic(seed=3),
            observer=observer,
            process=load_process(process),
            initial_force=9000.0,
        )
        names, table = log.table()
        path = folder / f"{name}.csv"
        path.write_text(",".join(names) + "\n" + "\n".join(",".join(f"{v:.12g}" for v in r) for r in table) + "\n")
        out[name] = (log, read_robot_log(path, 6))
    return model, out


def test_the_cell_applies_eq_4_5_against_the_travel(welds):
    """In contact, the force on the tool (world frame) is −Kx Fz v d + Ky Fz v (z0 × d) and the
    torque about the tool's axis −Kz Fz, with Fz the logged axial force and v d the tool's
    horizontal velocity J(q) q̇ at the logged state (fswgen's Jacobian, tested against Pinocchio):
    to 1e-6 of Fx's size."""
    model, out = welds
    log, _ = out["wrench"]
    on_tool = -log.wrench  # the log's wrench is the tool's on the workpiece (tool frame)
    R = frame_transform(model.robot, log.q)[:, :3, :3]
    force = np.einsum("pij,pj->pi", R, on_tool[:, :3])
    from fswgen.kinematics.jacobians import jacobian

    assert np.allclose(model.robot.base_transform, np.eye(4))  # base frame = world
    velocity = np.array([jacobian(model.robot, q)[:3] @ qd for q, qd in zip(log.q, log.qd, strict=True)])
    fz = force[:, 2]  # the axial force along +z0 (eq. 4.5's Fz; the other two are horizontal)
    rows = slice(10, -10)
    v_xy = velocity[rows, :2]
    expected = -K_X * fz[rows, None] * v_xy + K_Y * fz[rows, None] * np.column_stack([-v_xy[:, 1], v_xy[:, 0]])
    scale = np.max(np.abs(expected))
    assert scale > 1000.0  # 1350 N at 9 kN and 400 mm/min
    assert np.max(np.abs(force[rows, :2] - expected)) <= 1e-6 * scale
    np.testing.assert_allclose(on_tool[rows, 5], -K_Z * fz[rows], rtol=1e-9)
    # the seam runs along -x: the travel force on the tool points along +x, the lateral one along -y
    middle = (log.t > 1.0) & (log.t < 2.0)
    assert force[middle, 0].mean() > 1000.0 and force[middle, 1].mean() < -250.0


def test_the_observer_sees_the_travel_and_lateral_forces_and_the_spindle_torque(welds):
    """Over the seam's constant-speed part, what eq. 4.5's forces add to the online observer's
    estimates (the run with them less the run without) is what they add to the true wrench:
    F-hat x within 5 %, F-hat y and C-hat z within 35 % (measured: 2.5 %, 26 %, 27 %). The
    observer's F-hat y and C-hat x carry a bias along this seam with or without them (about
    -340 N and 270 N m at the IS1709J pose, where the true values are 0), which is why the
    differences are compared; docs/fsw-process.md."""
    _, out = welds
    middle = {}
    for name, (log, _) in out.items():
        rows = (log.t > 1.0) & (log.t < 2.2)
        middle[name] = (-log.wrench[rows].mean(axis=0), log.estimate.wrench[rows].mean(axis=0))
    added_true = middle["wrench"][0] - middle["axial"][0]
    added_estimate = middle["wrench"][1] - middle["axial"][1]
    print("added by eq. 4.5, true:", added_true.round(1), "estimated:", added_estimate.round(1))
    for k, bound in ((0, 0.05), (1, 0.35), (5, 0.35)):
        assert abs(added_estimate[k] - added_true[k]) <= bound * abs(added_true[k]), k
    assert abs(added_true[0]) > 1000.0 and abs(added_true[1]) > 250.0 and abs(added_true[5]) > 50.0


def test_eq_4_20_corrects_the_plunge_depth_for_the_other_forces(welds, kr500_simplification):
    """The flexibility method's plunge depth with the axial force alone (eq. 4.19) is off by the
    deflection the travel and lateral forces cause: its mean error on the weld with them moves by
    about 0.1 mm from the weld without them (measured: 107 µm; the same on the bare arm). With the
    observer's other components (eq. 4.20) that shift is at least halved (measured: 25 µm, 23 %; the
    bare arm 19 %); every RMS error stays below 0.08 mm. The shift of the mean, not the RMS error,
    is what the other forces cause: both methods share a bias of about −50 µm and the noise of θ̈
    from quantised encoders (RMS 40–60 µm), larger with the spindle's inertia."""
    from fswgen.fsw.plunge import plunge_depth

    _, out = welds
    simplified = simplified_numeric(kr500_simplification)
    errors, biases = {}, {}
    for name, (log, robot_log) in out.items():
        true = log.plunge - log.plunge[0]
        rows = log.t > 1.0
        for method in ("flexibility", "flexibility-wrench"):
            depth = plunge_depth(method, robot_log, simplified, 0)
            errors[name, method] = float(np.sqrt(np.mean((depth.dp - true)[rows] ** 2)))
            biases[name, method] = float(np.mean((depth.dp - true)[rows]))
    shift = {m: biases["wrench", m] - biases["axial", m] for m in ("flexibility", "flexibility-wrench")}
    print("plunge-depth errors, m:", errors, "mean errors", biases, "shifts", shift)
    assert abs(shift["flexibility"]) >= 0.05e-3  # the other forces matter
    assert abs(shift["flexibility-wrench"]) <= 0.5 * abs(shift["flexibility"])
    assert max(errors.values()) <= 0.08e-3


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("lateral: {Fz: {K: 1}}", r"lateral\.Fz: unknown \(known: Fx, Fy, Cz\)"),
        ("lateral: {Fx: {K: 1, gamma: 2}}", "lateral.Fx.gamma: unknown"),
        ("lateral: {Cz: {K: 1, beta: 1}}", "lateral.Cz.beta: unknown"),
        ("lateral: {Fy: {K: 1, beta: -1}}", "lateral.Fy.beta: must be >= 0"),
        ("lateral: {Fx: 3}", "lateral.Fx: must be a mapping"),
    ],
)
def test_bad_lateral_sections(tmp_path, text, words):
    from fswgen.errors import FswgenError

    path = tmp_path / "p.yaml"
    path.write_text("model: linear\nKe: 1e6\nfe: 1e3\n" + text + "\n")
    with pytest.raises(FswgenError, match=words):
        load_process(path)
