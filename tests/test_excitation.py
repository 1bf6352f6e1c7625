"""trajectory excitation: an optimised finite Fourier series (Swevers) within the limits, at rest
at both ends, with the report's condition number recomputed from the emitted regressor."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from fswgen.cli import main
from fswgen.kinematics.trajectory import read_trajectory
from fswgen.robot import load_robot
from fswgen.robot.robot_file import bundled_robot_path

SMALL = ["--harmonics", "3", "--period", "4", "--iterations", "20"]


def _run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


@pytest.fixture(scope="module")
def excitation(tmp_path_factory, cell_dir):
    folder = tmp_path_factory.mktemp("excitation")
    args = ["trajectory", "excitation", *SMALL, "--out", str(folder / "e.csv"), "--json", str(folder / "e.json")]
    with pytest.raises(SystemExit) as exc:
        main([*args, "--model-dir", str(cell_dir), "--quiet"])
    assert exc.value.code == 0
    return folder


def test_excitation_stays_in_the_limits_and_starts_and_ends_at_rest(excitation):
    robot = load_robot(bundled_robot_path())
    traj = read_trajectory(excitation / "e.csv", robot.n)
    for key in ("q", "qd", "qdd"):
        limits = np.array(getattr(robot.limits, key))
        values = getattr(traj, key)
        assert np.all(values >= limits[:, 0]) and np.all(values <= limits[:, 1]), key
    assert traj.t[-1] == pytest.approx(4.0, abs=0.012)
    for end in (0, -1):  # at rest, and periodic: the end is the start
        assert np.abs(traj.qd[end]).max() < 1e-9 and np.abs(traj.qdd[end]).max() < 1e-9
    np.testing.assert_allclose(traj.q[-1], traj.q[0], atol=1e-9)
    fd = (traj.q[2:] - traj.q[:-2]) / (2 * 0.012)
    assert np.max(np.abs(fd - traj.qd[1:-1])) < 1e-3 * np.abs(traj.qd).max()
    assert np.all(np.ptp(traj.q, axis=0) > 0.05)  # every joint moves


def test_report_condition_number_is_the_stacked_regressors(excitation, cell_dir):
    """cond of Y (the emitted regressor, checked against Pinocchio in test_regressor) stacked over
    the CSV's samples is the reported one, lower than the start's; the columns are Y's."""
    from fswgen.dynamics.cache import model_for
    from fswgen.identify.regressor import compiled_regressor

    robot = load_robot(bundled_robot_path())
    traj = read_trajectory(excitation / "e.csv", robot.n)
    report = json.loads((excitation / "e.json").read_text())
    model, _, _ = model_for(robot, cell_dir)
    module = compiled_regressor(model, cell_dir)
    W = module.Y_batch(traj.q, traj.qd, traj.qdd).reshape(-1, len(module.Y_NAMES))
    assert report["condition_number"] == pytest.approx(np.linalg.cond(W), rel=1e-6)
    assert report["condition_number"] < report["start_condition_number"]
    assert [c["name"] for c in report["columns"]] == list(module.Y_NAMES)
    sigma = np.sqrt(np.diag(np.linalg.inv(W.T @ W)))
    np.testing.assert_allclose([c["sigma_per_unit_noise"] for c in report["columns"]], sigma, rtol=1e-6)


def test_drop_negligible_excites_only_the_kept_parameters(tmp_path, cell_dir, kr500_simplification, capsys):
    """With a simplified.json, the negligible parameters' columns are not in the cost or report."""
    from fswgen.simplify.simplified_json import simplified_json

    simplified = tmp_path / "simplified.json"
    simplified.write_text(json.dumps(simplified_json(kr500_simplification)))
    negligible = set(kr500_simplification.negligible)
    assert negligible
    files = ["--out", str(tmp_path / "e.csv"), "--json", str(tmp_path / "e.json"), "--model-dir", str(cell_dir)]
    code, _, err = _run(
        ["trajectory", "excitation", *SMALL, "--iterations", "3", "--drop-negligible", str(simplified), *files], capsys
    )
    assert code == 0, err
    names = [c["name"] for c in json.loads((tmp_path / "e.json").read_text())["columns"]]
    assert negligible.isdisjoint(names) and len(names) > 40


def test_excitation_options_belong_to_it(tmp_path, capsys):
    code, _, err = _run(["trajectory", "linear", "--harmonics", "3", "--out", str(tmp_path / "x.csv")], capsys)
    assert code == 2 and "--harmonics does not apply" in err and not Path(tmp_path / "x.csv").exists()
