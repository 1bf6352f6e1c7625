"""``fswgen torque-analysis`` (eq. 3.46-3.47): the parts of the torque along a log against
Pinocchio on the same states, and the gearbox torque of the currents against the model's."""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest
from pinocchio_reference import pinocchio_model

from fswgen.cli import main
from fswgen.dynamics.numeric import NumericModel
from fswgen.fsw.robot_log import read_robot_log
from fswgen.fsw.torque_analysis import PARTS, torque_analysis
from fswgen.kinematics.reference_trajectories import identification_trajectory


@pytest.fixture(scope="module")
def rigid_log(models, tmp_path_factory):
    """A KR500 log whose currents deliver the exact rigid torques of the identification motion:
    kt I = (T + Textra) N^-1, so that Gamma = N^T kt I is the joint torque (eq. 3.46)."""
    model = models["kr500_2mt"]
    robot = model.robot
    numeric = NumericModel(model)
    traj = identification_trajectory(robot, 6.0)
    torque = numeric.torque(traj.q, traj.qd, traj.qdd)
    N, kt = robot.drives.ratio_matrix(), np.asarray(robot.drives.torque_constant)
    current = (torque @ np.linalg.inv(N)) / kt
    names = ["t", *[f"thetal{j}" for j in range(1, 7)], *[f"I{j}" for j in range(1, 7)], "Fzm"]
    rows = np.column_stack([traj.t, traj.q, current, np.zeros(traj.t.size)])
    path = tmp_path_factory.mktemp("torques") / "log.csv"
    path.write_text(",".join(names) + "\n" + "\n".join(",".join(repr(float(v)) for v in r) for r in rows) + "\n")
    return path, numeric, traj


def test_parts_equal_pinocchio_and_sum_to_the_measured_torque(rigid_log, robots):
    path, numeric, traj = rigid_log
    result = torque_analysis(numeric, read_robot_log(path, 6))
    robot = robots["kr500_2mt"]
    model, _ = pinocchio_model(robot)
    data = model.createData()
    qd = np.gradient(traj.q, 0.012, axis=0)  # the states the analysis sees: central differences
    qdd = np.gradient(qd, 0.012, axis=0)
    for k in range(0, traj.t.size, 25):
        g = pin.computeGeneralizedGravity(model, data, traj.q[k])
        np.testing.assert_allclose(result.series["G"][k], g, atol=1e-8 * max(1.0, np.abs(g).max()))
        hc = pin.rnea(model, data, traj.q[k], qd[k], 0 * qd[k]) - g
        np.testing.assert_allclose(result.series["Hc"][k], hc, atol=1e-8 * max(1.0, np.abs(g).max()))
        Mp = pin.crba(model, data, traj.q[k])
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        np.testing.assert_allclose(result.series["TRacc"][k], Mp @ qdd[k], atol=1e-8 * max(1.0, np.abs(g).max()))
    # the currents carry M qdd + H + Ffr + Textra at the exact derivatives: the parts at the
    # differentiated ones add up to Gamma - Textra but for the differentiation error
    parts = sum(result.series[p] for p in PARTS[:-1])
    target = result.series["Gamma"] - numeric.extra_torques(traj.q)
    inner = slice(2, -2)  # one-sided differences at the ends
    assert np.max(np.abs(parts[inner] - target[inner])) < 1e-2 * np.abs(target).max()
    norms = {p: np.abs(result.series[p]).max(axis=0) for p in PARTS}
    np.testing.assert_allclose(result.ratios["G"], 100 * norms["G"] / norms["Gamma"], rtol=1e-12)


def test_torque_analysis_command(rigid_log, tmp_path, capsys):
    path, _, _ = rigid_log
    with pytest.raises(SystemExit) as exc:
        main(["torque-analysis", str(path), "--json", str(tmp_path / "t.json"), "--plots", str(tmp_path), "--quiet"])
    out = capsys.readouterr().out
    assert exc.value.code == 0 and "pT G [%]" in out
    data = json.loads((tmp_path / "t.json").read_text())
    assert data["format"] == "fswgen-torque-analysis/1" and len(data["ratios_percent"]["Hc"]) == 6
    assert all((tmp_path / f).read_bytes().startswith(b"\x89PNG") for f in ("currents.png", "torques.png"))
