"""Payloads: lumped into the body that carries them, against Pinocchio with the payload as an extra
body on that frame; from the robot file and from ``--payload FILE``."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from pinocchio_reference import pinocchio_model
from support import random_rates, random_states

from fswgen.cli import main
from fswgen.dynamics.model import derive_model
from fswgen.dynamics.numeric import NumericModel
from fswgen.errors import RobotFileError
from fswgen.robot import load_robot, parse_robot
from fswgen.robot.robot_file import bundled_robot_path

SPINDLE = {"frame": 5, "mass": 6.5, "com": [0.02, -0.01, 0.08], "inertia": [0.05, 0.04, 0.02, 0.003, -0.002, 0.001]}
"""A tool on the SCARA's tool frame 5 (fixed, 0.12 m below frame 4, z down); com and inertia in frame 5."""


def _with_payload(pinocchio: pin.Model, ids: dict, robot, payload: dict) -> pin.Model:
    """Pinocchio's model of the bare robot plus the payload as a body on its frame's joint."""
    frame = pinocchio.frames[ids[payload["frame"]]]
    Ixx, Iyy, Izz, Ixy, Iyz, Ixz = payload["inertia"]
    tensor = np.array([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]])
    body = pin.Inertia(payload["mass"], np.array(payload["com"], float), tensor)
    pinocchio.appendBodyToJoint(frame.parentJoint, body, frame.placement)
    return pinocchio


def _scara_text(payload: dict | None) -> str:
    text = bundled_robot_path("scara_rrpr").read_text(encoding="utf-8")
    if payload is None:
        return text
    fields = ", ".join(f"{key}: {value}" for key, value in payload.items())
    return text + f"payload: {{{fields}}}\n"


def test_payload_in_the_robot_file_equals_pinocchio_with_an_extra_body():
    """Through fswgen's own derivation: M, H, G of the SCARA with a tool on its fixed tool frame."""
    bare = parse_robot(_scara_text(None), "scara.yaml")
    loaded = parse_robot(_scara_text(SPINDLE), "scara_payload.yaml")
    added = loaded.inertia[3].M - bare.inertia[3].M
    assert added == pytest.approx(6.5)
    model, ids = pinocchio_model(bare)
    model = _with_payload(model, ids, bare, SPINDLE)
    data = model.createData()
    numeric = NumericModel(derive_model(loaded))
    Q, QD = random_states(loaded, 300, 1), random_rates(loaded, 300, 2)
    M, H, G = numeric.inertia_matrix(Q), numeric.bias(Q, QD), numeric.gravity(Q)
    for k in range(300):
        Mp = pin.crba(model, data, Q[k])
        np.testing.assert_allclose(M[k], np.triu(Mp) + np.triu(Mp, 1).T, atol=1e-12)
        np.testing.assert_allclose(G[k], pin.computeGeneralizedGravity(model, data, Q[k]), atol=1e-10)
        np.testing.assert_allclose(H[k], pin.rnea(model, data, Q[k], QD[k], 0 * QD[k]), atol=1e-10)


def test_payload_file_adds_to_the_robot_and_keys_the_cache(tmp_path, capsys):
    """--payload FILE on any robot command: a fixed-frame payload of the PUMA (frame 7) and one on
    a moving frame, lumped as Pinocchio's extra bodies; a different model cache from the bare robot."""
    puma = str(bundled_robot_path("puma560"))
    spindle = {"frame": 7, "mass": 3.0, "com": [0.0, 0.0, 0.1], "inertia": [0.01, 0.01, 0.004, 0, 0, 0]}
    arm = {"frame": 3, "mass": 1.0, "com": [0.1, 0.0, 0.0], "inertia": [0, 0, 0, 0, 0, 0]}
    path = tmp_path / "tools.yaml"
    path.write_text(f"payload:\n  - {spindle}\n  - {arm}\n".replace("'", ""), encoding="utf-8")
    bare, loaded = load_robot(puma), load_robot(puma, path)
    assert loaded.sha256 != bare.sha256 and len(loaded.payloads) == 2
    model, ids = pinocchio_model(bare)
    for payload in (spindle, arm):
        model = _with_payload(model, ids, bare, payload)
    data = model.createData()
    ours = pinocchio_model(loaded)[0]
    od = ours.createData()
    for q in random_states(bare, 100, 3):
        np.testing.assert_allclose(pin.crba(ours, od, q), pin.crba(model, data, q), atol=1e-12)
        np.testing.assert_allclose(
            pin.computeGeneralizedGravity(ours, od, q), pin.computeGeneralizedGravity(model, data, q), atol=1e-10
        )
    with pytest.raises(SystemExit) as exc:
        main(["info", "-r", puma, "--payload", str(path)])
    out = capsys.readouterr().out
    assert exc.value.code == 0 and "payload 3 kg on frame 7" in out and "(payloads included)" in out


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("payload: {frame: 9, mass: 1}", "payload.frame: no frame 9"),
        ("payload: {frame: 7, mass: -1}", "payload.mass: a mass must not be negative"),
        ("payload: {frame: 7, mass: 1, inertia: [1, 1, 1, 5, 0, 0]}", "not positive semidefinite"),
        ("payload: {frame: 7, mass: 1, colour: red}", "unknown key 'colour'"),
        ("tool: {frame: 7, mass: 1}", "unknown key 'tool'"),
    ],
)
def test_bad_payload_files_name_the_file_and_the_field(tmp_path, capsys, text, words):
    path = tmp_path / "bad_payload.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(RobotFileError, match=words.replace("[", r"\[")):
        load_robot(bundled_robot_path("puma560"), path)
    with pytest.raises(SystemExit) as exc:
        main(["info", "-r", str(bundled_robot_path("puma560")), "--payload", str(path)])
    err = capsys.readouterr().err.strip().splitlines()
    assert exc.value.code == 2 and len(err) == 1 and "bad_payload.yaml" in err[0]


def test_the_bundled_fsw_spindle_gives_m44_the_thesis_span_and_needs_slower_cascade_poles(robots, models):
    """The bundled KR500's spindle (its payload section): M, H and G equal Pinocchio's bare arm
    (kr500_2mt_bare) with the spindle as a body on frame 6; M44's span over the box is the thesis'
    119.3 kg m² (eq. 3.34: [76.0, 195.3]); the bare arm's default cascade would pass Kv T λ = 2
    along the identification trajectory, and the bundled poles keep Kv T λ ≤ 1 in the whole box
    (gain margin 2)."""
    import yaml

    from fswgen.kinematics.reference_trajectories import identification_trajectory
    from fswgen.sim.controller import CascadeController, inertia_ratio

    bare, robot = robots["kr500_2mt_bare"], robots["kr500_2mt"]
    numeric = NumericModel(models["kr500_2mt"])
    spindle = yaml.safe_load(bundled_robot_path("kr500_2mt").read_text())["payload"]
    pinocchio, ids = pinocchio_model(bare)
    pinocchio = _with_payload(pinocchio, ids, bare, spindle)
    data = pinocchio.createData()
    Q, QD = random_states(robot, 50, 3), random_rates(robot, 50, 4)
    for q, qd, M, H in zip(Q, QD, numeric.inertia_matrix(Q), numeric.bias(Q, QD), strict=True):
        Mp = pin.crba(pinocchio, data, q)
        np.testing.assert_allclose(M, np.triu(Mp) + np.triu(Mp, 1).T, rtol=0, atol=1e-9 * np.abs(Mp).max())
        Hp = pin.rnea(pinocchio, data, q, qd, np.zeros(6))
        np.testing.assert_allclose(H, Hp, rtol=0, atol=1e-9 * np.abs(Hp).max())
        np.testing.assert_allclose(numeric.gravity(q), pin.computeGeneralizedGravity(pinocchio, data, q), atol=1e-8)
    (lo5, hi5), (lo6, hi6) = robot.limits.q[4], robot.limits.q[5]
    q5, q6 = np.meshgrid(np.linspace(lo5, hi5, 241), np.linspace(lo6, hi6, 241))
    grid = np.zeros((q5.size, 6))
    grid[:, 4], grid[:, 5] = q5.ravel(), q6.ravel()
    m44 = np.asarray(numeric.inertia_matrix(grid))[:, 3, 3]  # M44 depends on q5 and q6 only (eq. 3.34)
    assert m44.max() - m44.min() == pytest.approx(195.3 - 76.0, rel=0.01)
    traj = identification_trajectory(robot, duration=15.0)
    default = CascadeController(numeric, poles=bare.drives.cascade_poles)
    assert np.max(default.velocity_loop_gain(traj.q)) > 2.0  # it diverges at 4.7 s
    slower = CascadeController(numeric, poles=robot.drives.cascade_poles)  # the bundled -10, -24±24.5j
    box = random_states(robot, 4000, 1)
    assert np.max(slower.velocity_loop_gain(box)) <= 1.0
    assert 30.0 < np.max(inertia_ratio(numeric, box)) < 35.0  # the file's 32.9 (the bare arm: 11.4)


def test_the_robot_file_is_known_apart_from_the_payload_file(tmp_path):
    """Robot.robot_file is the robot file itself, also with a --payload file and a path that holds
    " + " (what source writes between the two): tune-cell rewrites that file."""
    folder = tmp_path / "a + b"
    folder.mkdir()
    robot_path = folder / "scara.yaml"
    robot_path.write_text(_scara_text(None), encoding="utf-8")
    payload = folder / "tool.yaml"
    payload.write_text("payload: {frame: 5, mass: 2.0, com: [0, 0, 0.05], inertia: [0.01, 0.01, 0.005, 0, 0, 0]}\n")
    plain, loaded = load_robot(robot_path), load_robot(robot_path, payload)
    assert plain.robot_file == loaded.robot_file == str(robot_path)
    assert loaded.source == f"{robot_path} + {payload}"
