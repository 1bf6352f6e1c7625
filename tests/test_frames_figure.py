"""The frames figure (`info`, `import urdf|dh` with --plots): each frame's row drawn as the path of
Khalil's modified DH (thesis Table 2.1), checked against that definition and Pinocchio's poses."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from pinocchio_reference import pinocchio_model

from fswgen.cli import main
from fswgen.kinematics.transforms import row_paths
from fswgen.robot import load_robot


@pytest.mark.parametrize("name", ["kr500_2mt", "puma560", "scara_rrpr", "awkward"])
def test_row_paths_follow_the_mdh_rows_between_pinocchios_frames(robots, tmp_path, name):
    """From O_ant (where Pinocchio, built from the MDH definition, puts frame ant): b along z_ant,
    then d along a common normal (perpendicular to z_ant and z_j), then r along z_j to O_j. The
    awkward URDF's import has a tool frame that needs gamma and b."""
    if name == "awkward":
        from test_urdf_import import AWKWARD

        from fswgen.robot import parse_robot
        from fswgen.robot.robot_writer import robot_yaml
        from fswgen.robot.urdf_import import import_urdf

        (tmp_path / "awkward.urdf").write_text(AWKWARD, encoding="utf-8")
        robot = parse_robot(robot_yaml(import_urdf(tmp_path / "awkward.urdf", tool_frame="tcp").chain), "a.yaml")
        assert robot.frames[-1].b_value != 0
    else:
        robot = robots[name]
    model, frame_ids = pinocchio_model(robot, with_armature=False)
    data = model.createData()
    for q in np.random.default_rng(2).uniform(-1.0, 1.0, (20, robot.n)):
        paths = row_paths(robot, q)
        pin.framesForwardKinematics(model, data, q)
        pose = {j: data.oMf[i] for j, i in frame_ids.items()}
        for f in robot.frames:
            start, b_end, d_end, end = paths[f.j]
            z_ant, z_j = pose[f.ant].rotation[:, 2], pose[f.j].rotation[:, 2]
            r = f.r_value if f.sigma != 1 else f.r_value + f.slope * q[f.j - 1]
            np.testing.assert_allclose(start, pose[f.ant].translation, atol=1e-12)
            np.testing.assert_allclose(end, pose[f.j].translation, atol=1e-12)
            np.testing.assert_allclose(b_end - start, f.b_value * z_ant, atol=1e-12)
            np.testing.assert_allclose(end - d_end, r * z_j, atol=1e-12)
            normal = d_end - b_end
            assert np.linalg.norm(normal) == pytest.approx(abs(f.d_value), abs=1e-12)
            assert abs(np.dot(normal, z_ant)) < 1e-12 and abs(np.dot(normal, z_j)) < 1e-12


def test_info_and_import_write_the_same_frames_figure(tmp_path, monkeypatch, robots):
    """`info --plots` draws one link path per frame, ending at each frame's origin, and writes the
    same bytes twice; `import dh --plots` writes the figure of the robot it imported."""
    from fswgen import plots

    drawn = []
    real = plots.png_bytes
    monkeypatch.setattr(plots, "png_bytes", lambda fig: drawn.append(fig) or real(fig))
    for folder in ("a", "b"):
        with pytest.raises(SystemExit) as exc:
            main(["info", "-r", str(robots["puma560"].source), "--plots", str(tmp_path / folder)])
        assert exc.value.code == 0
    first, second = ((tmp_path / f / "frames.png").read_bytes() for f in ("a", "b"))
    assert first.startswith(b"\x89PNG") and first == second
    robot = robots["puma560"]
    paths = row_paths(robot, np.zeros(robot.n))
    ends = {tuple(np.round(line.get_data_3d()[i][-1], 9) for i in range(3)) for line in drawn[0].axes[0].lines}
    for f in robot.frames:
        assert tuple(np.round(paths[f.j][-1], 9)) in ends
    table = tmp_path / "arm.yaml"
    table.write_text(
        "convention: standard\njoints:\n  - {a: 0.5, q: [-3, 3], m: 2}\n  - {a: 0.4, q: [-3, 3], m: 1}\n",
        encoding="utf-8",
    )
    with pytest.raises(SystemExit) as exc:
        main(["import", "dh", str(table), "--out", str(tmp_path / "arm_robot.yaml"), "--plots", str(tmp_path / "c")])
    assert exc.value.code == 0
    assert (tmp_path / "c" / "frames.png").read_bytes().startswith(b"\x89PNG")
    assert load_robot(tmp_path / "arm_robot.yaml").n == 2
