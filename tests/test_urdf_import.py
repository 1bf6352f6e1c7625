"""``fswgen import urdf`` against Pinocchio loading the same URDF (``pin.buildModelFromUrdf``):
every link's pose and M, H, G, T at random states, for example-robot-data's arms and for a
hand-made URDF with the awkward cases."""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from pinocchio_reference import pinocchio_model

from fswgen.cli import main
from fswgen.errors import FswgenError
from fswgen.kinematics.transforms import frame_transforms
from fswgen.robot import load_robot, parse_robot
from fswgen.robot.robot_writer import robot_yaml
from fswgen.robot.urdf_import import UrdfImportError, import_urdf

ROBOTS = Path(str(importlib.metadata.distribution("example-robot-data").locate_file("cmeel.prefix"))) / (
    "share/example-robot-data/robots"
)
ARMS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", {}),
    "panda": ("panda_description/urdf/panda.urdf", {"tip": "panda_hand", "tool_frame": "panda_hand_tcp"}),
    "xarm7": ("xarm_description/urdf/xarm7.urdf", {}),
    "z1": ("z1_description/urdf/z1.urdf", {}),
    "kinova": ("kinova_description/robots/kinova.urdf", {}),
    "ur10": ("ur_description/urdf/ur10_robot.urdf", {}),
    "so101": ("so_arm_description/urdf/so101.urdf", {}),  # a hobby arm exported from CAD
    "talos_left_arm": ("talos_data/robots/talos_left_arm.urdf", {}),  # xacro output: macros left in comments
    "tiago": ("tiago_description/robots/tiago_no_hand.urdf", {}),  # a prismatic torso, then 7 axes
    # example-robot-data has no iiwa: the KUKA LBR iiwa 14 that pybullet ships (its data folder only)
    "iiwa": (str(importlib.metadata.distribution("pybullet").locate_file("pybullet_data/kuka_iiwa/model.urdf")), {}),
}

AWKWARD = """<?xml version="1.0"?>
<robot name="awkward">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.01 0.02 0.1" rpy="0.1 0.2 0.3"/><mass value="5"/>
    <inertia ixx="0.3" ixy="0.01" ixz="0.02" iyy="0.25" iyz="-0.01" izz="0.2"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.2 0 0.05"/><mass value="4"/>
    <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.2"/></inertial></link>
  <link name="l3"><inertial><origin xyz="0.15 0.01 0"/><mass value="3"/>
    <inertia ixx="0.02" ixy="0" ixz="0.001" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
  <link name="l4"><inertial><origin xyz="0 0 -0.05"/><mass value="1.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.004"/></inertial></link>
  <link name="l5"><inertial><origin xyz="0 0.01 0.02"/><mass value="0.8"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/></inertial></link>
  <link name="sensor"><inertial><origin xyz="0.03 0 0"/><mass value="0.4"/>
    <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0004"/></inertial></link>
  <link name="flange"/>
  <link name="tcp"/>
  <!-- axis 1 vertical, offset origin -->
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0.1 -0.05 0.4" rpy="0 0 0.4"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" velocity="2" effort="100"/><dynamics damping="1.5" friction="2.0"/></joint>
  <!-- a joint origin with roll: axis 2 skew to axis 1 -->
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.05 0.1 0.2" rpy="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="2" effort="100"/></joint>
  <!-- axis 3 parallel to axis 2 -->
  <joint name="j3" type="continuous"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.4 0.03 0"/><axis xyz="0 1 0"/><limit velocity="3" effort="50"/></joint>
  <!-- a prismatic joint along a tilted axis -->
  <joint name="j4" type="prismatic"><parent link="l3"/><child link="l4"/>
    <origin xyz="0.3 0 0" rpy="0 0.2 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.2" velocity="0.5" effort="200"/></joint>
  <!-- axis 5 intersects axis 4, the axis written negative -->
  <joint name="j5" type="revolute"><parent link="l4"/><child link="l5"/>
    <origin xyz="0.1 0 0"/><axis xyz="0 0 -1"/><limit lower="-3" upper="3" velocity="4" effort="20"/></joint>
  <!-- a sensor on a fixed joint (lumped into body 5), the tool on two fixed joints -->
  <joint name="sensor_mount" type="fixed"><parent link="l5"/><child link="sensor"/>
    <origin xyz="0 0 0.05" rpy="0.5 -0.3 1.0"/></joint>
  <joint name="flange_joint" type="fixed"><parent link="sensor"/><child link="flange"/>
    <origin xyz="0 0 0.04" rpy="0 0 0.7"/></joint>
  <joint name="tcp_joint" type="fixed"><parent link="flange"/><child link="tcp"/>
    <origin xyz="0.02 0.01 0.15" rpy="0.1 0.2 0.3"/></joint>
</robot>
"""


def _pinocchio_q(model: pin.Model, q: np.ndarray) -> np.ndarray:
    """Pinocchio's configuration of joint values q (continuous joints as cos, sin)."""
    out = []
    for joint, value in zip(model.joints[1:], q, strict=True):
        out.extend([np.cos(value), np.sin(value)] if joint.nq == 2 else [value])
    return np.array(out)


def _compare(urdf_path: Path, imported, states: int = 1000):
    robot = parse_robot(robot_yaml(imported.chain), "imported.yaml")
    reference = pin.buildModelFromUrdf(str(urdf_path))
    chain_joints = [row.origin.split("'")[1] for row in imported.chain.joints]
    locked = [reference.getJointId(n) for n in reference.names[1:] if n not in chain_joints]
    if locked:
        reference = pin.buildReducedModel(reference, locked, pin.neutral(reference))
    assert list(reference.names[1:]) == chain_joints
    ours, _ = pinocchio_model(robot, with_armature=False)
    rd, od = reference.createData(), ours.createData()
    rng = np.random.default_rng(7)
    lo, hi = np.array(robot.limits.q).T
    worst = {"pose": 0.0, "M": 0.0, "T": 0.0, "G": 0.0}
    for _ in range(states):
        q, qd, qdd = rng.uniform(lo, hi), rng.uniform(-2, 2, robot.n), rng.uniform(-5, 5, robot.n)
        qp = _pinocchio_q(reference, q)
        Mr, Mo = pin.crba(reference, rd, qp), pin.crba(ours, od, q)
        worst["M"] = max(worst["M"], np.abs(np.triu(Mr) - np.triu(Mo)).max() / max(1.0, np.abs(Mr).max()))
        Tr, To = pin.rnea(reference, rd, qp, qd, qdd), pin.rnea(ours, od, q, qd, qdd)
        worst["T"] = max(worst["T"], np.abs(Tr - To).max() / max(1.0, np.abs(Tr).max()))
        Gr, Go = pin.computeGeneralizedGravity(reference, rd, qp), pin.computeGeneralizedGravity(ours, od, q)
        worst["G"] = max(worst["G"], np.abs(Gr - Go).max() / max(1.0, np.abs(Gr).max()))
        pin.framesForwardKinematics(reference, rd, qp)
        T = frame_transforms(robot, q)
        for link, (j, offset) in imported.offsets.items():
            frame = reference.getFrameId(link, pin.FrameType.BODY)
            worst["pose"] = max(worst["pose"], np.abs(T[j] @ offset - rd.oMf[frame].homogeneous).max())
        for link, j in imported.frames.items():  # the robot file's fixed frames themselves
            frame = reference.getFrameId(link, pin.FrameType.BODY)
            worst["pose"] = max(worst["pose"], np.abs(T[j] - rd.oMf[frame].homogeneous).max())
    fixed = [f for f in robot.frames if f.sigma == 2]
    assert [f.j for f in fixed] == sorted(j for j in imported.frames.values() if j > robot.n)
    assert max(imported.frames.values()) == robot.tool_frame  # the tool link's pose, checked above, is the tool frame's
    return robot, worst


@pytest.mark.parametrize("name", sorted(ARMS))
def test_published_arm_urdfs_equal_pinocchio(name):
    """example-robot-data's arms and pybullet's iiwa: every link's pose, M, T, G at 1,000 states."""
    relative, options = ARMS[name]
    path = ROBOTS / relative
    imported = import_urdf(path, **options)
    robot, worst = _compare(path, imported)
    axes = {"ur5": 6, "panda": 7, "xarm7": 7, "z1": 7, "kinova": 6, "ur10": 6, "so101": 6, "talos_left_arm": 7}
    assert robot.n == {**axes, "tiago": 8, "iiwa": 7}[name]  # z1: six axes and the gripper
    assert max(worst.values()) < 1e-9, worst


def test_awkward_urdf_equals_pinocchio(tmp_path):
    """Skew, parallel and intersecting axes, a roll in a joint origin, a tilted prismatic joint,
    a negative axis, a continuous joint, a sensor on a fixed joint and a tool two fixed joints out."""
    path = tmp_path / "awkward.urdf"
    path.write_text(AWKWARD, encoding="utf-8")
    imported = import_urdf(path, tool_frame="tcp")
    robot, worst = _compare(path, imported)
    assert max(worst.values()) < 1e-9, worst
    kinds = [f.sigma for f in robot.joint_frames]
    assert kinds == [0, 0, 0, 1, 0] and robot.frames[-1].sigma == 2
    assert robot.friction[0].Fc == 2.0 and robot.friction[0].Fv == 1.5
    assert robot.limits.q[2] == pytest.approx((-np.pi, np.pi))  # continuous: a full turn
    assert pytest.approx(1.2) == robot.inertia[4].M  # l5 and the sensor
    assert not any(f.gamma_value or f.b_value for f in robot.joint_frames)  # Khalil's chain: x along the normals
    assert robot.frames[-1].gamma_value or robot.frames[-1].b_value  # the tilted tool needs gamma, b


def _exact_multiples(text: str, tolerance: float) -> str:
    """The URDF text with every rpy angle within ``tolerance`` of a multiple of pi/12 written as
    that multiple to full precision (what --snap-angles means, made by hand for Pinocchio)."""
    import math
    import re

    def number(match: re.Match) -> str:
        value = float(match.group(0))
        multiple = round(value / (math.pi / 12)) * math.pi / 12
        return repr(multiple) if abs(value - multiple) <= tolerance else match.group(0)

    def rpy(match: re.Match) -> str:
        return 'rpy="' + re.sub(r"[-+0-9.eE]+", number, match.group(1)) + '"'

    return re.sub(r'rpy="([^"]*)"', rpy, text)


@pytest.mark.parametrize("name", ["xarm7", "so101"])
def test_rounded_right_angles_are_named_and_snapped_on_request(tmp_path, capsys, name):
    """example-robot-data's xArm7 and SO-101 write pi/2 as 1.5708 (3.7e-6 rad off) in their joint
    origins: kept exactly, with a warning naming the chain's joints and --snap-angles; with
    --snap-angles 1e-5 the frames get exact right angles and lengths without the um offsets the
    rounding left, and the robot equals Pinocchio on the URDF with those angles written exactly."""
    relative, options = ARMS[name]
    urdf = ROBOTS / relative
    kept, snapped = tmp_path / "kept.yaml", tmp_path / "snapped.yaml"
    tip = [f"--tip={options['tip']}"] if "tip" in options else []
    for extra, out in (([], kept), (["--snap-angles", "1e-5"], snapped)):
        with pytest.raises(SystemExit) as exc:
            main(["import", "urdf", str(urdf), *tip, *extra, "--out", str(out)])
        assert exc.value.code == 0
        err = capsys.readouterr().err
        if extra:
            assert "--snap-angles 1e-05: the origin angles of joint(s)" in err and "kept as written" not in err
            assert "--snap-angles 1e-05" in out.read_text(encoding="utf-8").splitlines()[0]
        else:
            assert "origin angles up to 3.7e-06 rad from multiples of pi/12, kept as written" in err
            assert "--snap-angles 1e-05 reads them" in err
    robot_kept, robot_snapped = load_robot(kept), load_robot(snapped)
    quarter = {0.0, np.pi / 2, -np.pi / 2, np.pi, -np.pi}
    assert any(float(f.alpha) not in quarter for f in robot_kept.joint_frames)
    assert all(float(f.alpha) in quarter for f in robot_snapped.joint_frames)
    lengths = [abs(v) for v in robot_snapped.geometry.values()]
    assert lengths and min(lengths) > 1e-4  # no um offsets left
    exact = tmp_path / urdf.name
    exact.write_text(_exact_multiples(urdf.read_text(encoding="utf-8"), 1e-5), encoding="utf-8")
    _, worst = _compare(exact, import_urdf(urdf, snap_angles=1e-5, **options), states=200)
    assert max(worst.values()) < 1e-9, worst


def test_cad_exported_urdf_without_limits_needs_and_takes_the_stand_ins(tmp_path, capsys):
    """example-robot-data's double pendulum was exported from CAD with lower = upper = 0 and
    velocity 0 on both revolute joints: refused, naming the joint and the option; with --q-limit
    and --qd-limit it imports, equals Pinocchio and says in the robot file what stood in."""
    path = ROBOTS / "double_pendulum_description/urdf/double_pendulum.urdf"
    out = tmp_path / "pendulum.yaml"
    for extra, words in (
        ([], "joint 'joint1': an empty range (lower = upper = 0): give --q-limit LOWER UPPER"),
        (["--q-limit", "-2", "2"], "joint 'joint1': no <limit velocity> (or 0): give --qd-limit"),
        (["--q-limit", "2", "-2", "--qd-limit", "5"], "--q-limit: LOWER 2 is not below UPPER -2"),
    ):
        with pytest.raises(SystemExit) as exc:
            main(["import", "urdf", str(path), *extra, "--out", str(out)])
        err = capsys.readouterr().err
        assert exc.value.code == 2 and err.count("\n") == 1 and words in err, err
        assert not out.exists()
    with pytest.raises(SystemExit) as exc:
        main(["import", "urdf", str(path), "--q-limit", "-2", "2", "--qd-limit", "5", "--out", str(out)])
    assert exc.value.code == 0
    assert capsys.readouterr().err.count("--q-limit [-2, 2] used") == 2
    robot = load_robot(out)
    assert list(robot.limits.q) == [(-2.0, 2.0), (-2.0, 2.0)] and list(robot.limits.qd) == [(-5.0, 5.0)] * 2
    text = out.read_text(encoding="utf-8")
    assert "joint 'joint2' has no velocity limit: --qd-limit 5 used" in text
    imported = import_urdf(path, q_limit=(-2.0, 2.0), qd_limit=5.0)
    _, worst = _compare(path, imported)
    assert max(worst.values()) < 1e-9, worst
    continuous = import_urdf(path.with_name("double_pendulum_continuous.urdf"), qd_limit=5.0)
    assert [row.limits for row in continuous.chain.joints] == [(-np.pi, np.pi)] * 2  # full turns


def test_imported_model_through_the_symbolic_pipeline_equals_pinocchio(tmp_path, capsys, monkeypatch):
    """End to end on the UR5: fswgen import urdf, then the derived model (fswgen's own
    Newton-Euler, base parameters, harmonic form) against Pinocchio on the URDF, 1000 states."""
    from fswgen.dynamics.model import derive_model
    from fswgen.dynamics.numeric import NumericModel

    monkeypatch.chdir(tmp_path)
    urdf = ROBOTS / ARMS["ur5"][0]
    with pytest.raises(SystemExit) as exc:
        main(["import", "urdf", str(urdf), "--tool-frame", "tool0", "--out", "ur5.yaml"])
    assert exc.value.code == 0
    # frames 7, 8: the links fixed to wrist 3 (wrist_3_link itself, ee_link), tool0 last
    out = capsys.readouterr().out
    assert "ur5: 6 joints, tool frame 9 -> ur5.yaml" in out
    assert "fixed frames: 7 'wrist_3_link', 8 'ee_link', 9 'tool0' (the last is the tool frame)" in out
    written = (tmp_path / "ur5.yaml").read_text(encoding="utf-8")
    assert "# fixed frame: link 'wrist_3_link'" in written and "# fixed frame: link 'ee_link'" in written
    robot = load_robot(tmp_path / "ur5.yaml")
    numeric = NumericModel(derive_model(robot))
    reference = pin.buildModelFromUrdf(str(urdf))
    data = reference.createData()
    rng = np.random.default_rng(8)
    lo, hi = np.array(robot.limits.q).T
    Q = rng.uniform(lo, hi, (1000, 6))
    QD, QDD = rng.uniform(-3, 3, (1000, 6)), rng.uniform(-10, 10, (1000, 6))
    M, H, G, T = numeric.inertia_matrix(Q), numeric.bias(Q, QD), numeric.gravity(Q), numeric.torque(Q, QD, QDD)
    for k in range(1000):
        Mp = pin.crba(reference, data, Q[k])
        np.testing.assert_allclose(M[k], np.triu(Mp) + np.triu(Mp, 1).T, atol=1e-9)
        np.testing.assert_allclose(H[k], pin.rnea(reference, data, Q[k], QD[k], 0 * QD[k]), atol=1e-9 * 100)
        np.testing.assert_allclose(G[k], pin.computeGeneralizedGravity(reference, data, Q[k]), atol=1e-9 * 100)
        np.testing.assert_allclose(T[k], pin.rnea(reference, data, Q[k], QD[k], QDD[k]), atol=1e-9 * 100)
    pin.framesForwardKinematics(reference, data, Q[0])
    tool = reference.getFrameId("tool0", pin.FrameType.BODY)
    np.testing.assert_allclose(frame_transforms(robot, Q[0])[robot.tool_frame], data.oMf[tool].homogeneous, atol=1e-9)


def _bad(tmp_path, text: str) -> Path:
    path = tmp_path / "bad.urdf"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("edit", "options", "words"),
    [
        (("", ""), {"tip": "nope"}, "--tip: no link 'nope'"),
        (('type="prismatic"><parent link="l3"/>', 'type="floating"><parent link="l3"/>'), {}, "joint 'j4': floating"),
        (('<mass value="4"/>', '<mass value="-4"/>'), {}, "link 'l2': inertial mass must not be negative"),
        (
            ('<link name="l3"><inertial><origin xyz="0.15 0.01 0"/><mass value="3"/>', '<link name="l3"><!--'),
            {},
            None,
        ),
        (
            ('<joint name="j5" type="revolute">', '<joint name="j5" type="revolute"><mimic joint="j4"/>'),
            {},
            "joint 'j5': mimic joints (of 'j4')",
        ),
        (("", ""), {"base": "l2", "tip": "l1"}, "link 'l1' does not descend from the base link 'l2'"),
        (("", ""), {"snap_angles": 0.01}, "--snap-angles: 0.01 rad is not in (0, 0.001]"),
    ],
)
def test_bad_urdfs_are_one_error_naming_the_joint_or_link(tmp_path, edit, options, words):
    text = AWKWARD.replace(*edit)
    if words is None:  # l3 without its inertial: close the comment after the inertia
        text = text.replace('<inertia ixx="0.02" ixy="0" ixz="0.001" iyy="0.1" iyz="0" izz="0.1"/></inertial>', "-->")
        words = "link 'l3': a moving link needs an <inertial>"
    with pytest.raises(UrdfImportError, match=words.replace("(", r"\(").replace(")", r"\)")):
        import_urdf(_bad(tmp_path, text), **options)


def test_ambiguous_tree_and_broken_files(tmp_path, capsys):
    with pytest.raises(UrdfImportError, match="the chain is ambiguous: give --tip"):
        import_urdf(ROBOTS / "panda_description/urdf/panda.urdf")
    with pytest.raises(UrdfImportError, match="not a readable URDF"):
        import_urdf(_bad(tmp_path, "this is not XML <<<"))
    xacro = AWKWARD.replace('<mass value="4"/>', '<mass value="${m2}"/>').replace(
        '<link name="base"/>', '<xacro:property name="m2" value="4"/><link name="base"/>'
    )
    with pytest.raises(FswgenError, match=r"bad.urdf: xacro: unbound prefix"):  # no xmlns:xacro
        import_urdf(_bad(tmp_path, xacro))
    declared = xacro.replace(
        '<robot name="awkward">', '<robot name="awkward" xmlns:xacro="http://www.ros.org/wiki/xacro">'
    )
    expanded = import_urdf(_bad(tmp_path, declared), tool_frame="tcp")  # expanded by xacro, then as the URDF
    assert robot_yaml(expanded.chain) == robot_yaml(import_urdf(_bad(tmp_path, AWKWARD), tool_frame="tcp").chain)
    for args in (["import", "urdf", "missing.urdf", "--out", "x.yaml"], ["import", "urdf", str(tmp_path)]):
        with pytest.raises(SystemExit) as exc:
            main(args)
        assert exc.value.code == 2 and capsys.readouterr().err.count("\n") == 1
    assert not (tmp_path / "x.yaml").exists()


@pytest.mark.parametrize("name", ["kr500_2mt", "puma560", "scara_rrpr"])
def test_export_then_import_gives_the_same_model(robots, tmp_path, capsys, name):
    """YAML -> URDF -> YAML: M, H, G and the tool pose equal to 1e-12 (without the rotor inertias,
    drives, compensator, which URDF cannot hold: the export says so); Pinocchio reads the exported
    URDF as the same robot."""
    robot = robots[name]
    urdf = tmp_path / f"{name}.urdf"
    with pytest.raises(SystemExit) as exc:
        main(["export", "urdf", str(robot.source), "--out", str(urdf)])  # the issue's form; -r works too
    assert exc.value.code == 0
    assert "have no URDF field: left out" in capsys.readouterr().err  # Ia (PUMA, SCARA), drives (KR500)
    with pytest.raises(SystemExit) as exc:
        main(["export", "urdf", "-r", str(robot.source), "--out", str(tmp_path / "r.urdf")])
    assert exc.value.code == 0 and (tmp_path / "r.urdf").read_bytes() == urdf.read_bytes()
    capsys.readouterr()
    with pytest.raises(SystemExit) as exc:
        main(["export", "urdf", str(robot.source), "-r", str(robot.source), "--out", str(tmp_path / "twice.urdf")])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and "give the robot file once" in err and err.count("\n") == 1
    assert not (tmp_path / "twice.urdf").exists()
    back = parse_robot(robot_yaml(import_urdf(urdf, tool_frame=f"frame{robot.tool_frame}").chain), "back.yaml")
    models = [pinocchio_model(r, with_armature=False)[0] for r in (robot, back)]
    models.append(pin.buildModelFromUrdf(str(urdf)))
    datas = [m.createData() for m in models]
    rng = np.random.default_rng(9)
    lo, hi = np.array(robot.limits.q).T
    for _ in range(300):
        q, qd = rng.uniform(lo, hi), rng.uniform(-2, 2, robot.n)
        M = [np.triu(pin.crba(m, d, q)) for m, d in zip(models, datas, strict=True)]
        H = [pin.rnea(m, d, q, qd, 0 * qd) for m, d in zip(models, datas, strict=True)]
        scale = max(1.0, np.abs(H[0]).max())
        for k in (1, 2):
            np.testing.assert_allclose(M[k], M[0], atol=1e-12 * max(1.0, np.abs(M[0]).max()))
            np.testing.assert_allclose(H[k], H[0], atol=1e-12 * scale)
        np.testing.assert_allclose(
            frame_transforms(back, q)[back.tool_frame], frame_transforms(robot, q)[robot.tool_frame], atol=1e-12
        )


def test_base_option_takes_the_chain_from_an_inner_link():
    """--base shoulder_link: the five joints after it, poses relative to that link (Pinocchio's
    oMf of each link seen from the shoulder link), the shoulder's own mass left out."""
    path = ROBOTS / ARMS["ur5"][0]
    imported = import_urdf(path, base="shoulder_link", tool_frame="tool0")
    robot = parse_robot(robot_yaml(imported.chain), "ur5_from_shoulder.yaml")
    assert robot.n == 5
    reference = pin.buildModelFromUrdf(str(path))
    data = reference.createData()
    for q in np.random.default_rng(10).uniform(-2, 2, (20, 5)):
        full = np.concatenate([[0.7], q])  # the shoulder pan angle does not matter in the shoulder's frame
        pin.framesForwardKinematics(reference, data, full)
        shoulder = data.oMf[reference.getFrameId("shoulder_link", pin.FrameType.BODY)]
        T = frame_transforms(robot, q)
        for link in ("upper_arm_link", "forearm_link", "wrist_3_link", "tool0"):
            j, offset = imported.offsets[link]
            seen = (shoulder.inverse() * data.oMf[reference.getFrameId(link, pin.FrameType.BODY)]).homogeneous
            np.testing.assert_allclose(T[j] @ offset, seen, atol=1e-10)
    assert sum(b.M for b in robot.inertia) == pytest.approx(8.393 + 2.275 + 1.219 + 1.219 + 0.1879)


def test_inner_base_takes_gravity_from_the_urdfs_root(tmp_path):
    """--base l2 in the awkward URDF: l2 hangs rolled by 0.3 rad below j2 (taken at 0), so gravity,
    -z in the root link as Pinocchio takes it, is tilted in l2's frame. Pinocchio's model with j1
    and j2 locked at 0: poses seen from l2, M, T and G at random states equal to 1e-9."""
    path = tmp_path / "awkward.urdf"
    path.write_text(AWKWARD, encoding="utf-8")
    imported = import_urdf(path, base="l2", tool_frame="tcp")
    assert "awkward.urdf: gravity's direction in 'l2' is taken with joint(s) 'j2' above it at 0" in imported.warnings
    robot = parse_robot(robot_yaml(imported.chain), "from_l2.yaml")
    assert robot.n == 3
    full = pin.buildModelFromUrdf(str(path))
    reference = pin.buildReducedModel(full, [full.getJointId("j1"), full.getJointId("j2")], pin.neutral(full))
    ours, _ = pinocchio_model(robot, with_armature=False)
    rd, od = reference.createData(), ours.createData()
    rng = np.random.default_rng(11)
    lo, hi = np.array(robot.limits.q).T
    for _ in range(200):
        q, qd, qdd = rng.uniform(lo, hi), rng.uniform(-2, 2, 3), rng.uniform(-5, 5, 3)
        qp = _pinocchio_q(reference, q)
        np.testing.assert_allclose(
            pin.crba(ours, od, q),
            np.triu(pin.crba(reference, rd, qp)) + np.triu(pin.crba(reference, rd, qp), 1).T,
            atol=1e-9,
        )
        np.testing.assert_allclose(pin.rnea(ours, od, q, qd, qdd), pin.rnea(reference, rd, qp, qd, qdd), atol=1e-9)
        np.testing.assert_allclose(
            pin.computeGeneralizedGravity(ours, od, q), pin.computeGeneralizedGravity(reference, rd, qp), atol=1e-9
        )
        pin.framesForwardKinematics(reference, rd, qp)
        l2 = rd.oMf[reference.getFrameId("l2", pin.FrameType.BODY)]
        T = frame_transforms(robot, q)
        for link in ("l3", "l5", "tcp"):
            j, offset = imported.offsets[link]
            seen = (l2.inverse() * rd.oMf[reference.getFrameId(link, pin.FrameType.BODY)]).homogeneous
            np.testing.assert_allclose(T[j] @ offset, seen, atol=1e-10)


@pytest.mark.parametrize("mount", ["tilted", "ceiling"])
def test_export_writes_a_tilted_gravity_as_an_upright_root_link(tmp_path, capsys, mount):
    """A robot file whose gravity is not -z (imported from the awkward URDF's l2, or hung from the
    ceiling: +z) exported to URDF: Pinocchio, which takes gravity along -z of the root link, reads
    the same G, M and T, and so does fswgen's import of the exported file."""
    path = tmp_path / "awkward.urdf"
    path.write_text(AWKWARD, encoding="utf-8")
    chain = import_urdf(path, base="l2", tool_frame="tcp").chain
    if mount == "ceiling":
        chain.gravity = (0.0, 0.0, 9.81)
    source = tmp_path / "robot.yaml"
    source.write_text(robot_yaml(chain), encoding="utf-8")
    robot = load_robot(source)
    urdf = tmp_path / "exported.urdf"
    with pytest.raises(SystemExit) as exc:
        main(["export", "urdf", "-r", str(source), "--out", str(urdf)])
    assert exc.value.code == 0 and "gravity" not in capsys.readouterr().err
    back = parse_robot(robot_yaml(import_urdf(urdf, tool_frame=f"frame{robot.tool_frame}").chain), "back.yaml")
    models = [pinocchio_model(robot, with_armature=False)[0], pin.buildModelFromUrdf(str(urdf))]
    models.append(pinocchio_model(back, with_armature=False)[0])
    datas = [m.createData() for m in models]
    rng = np.random.default_rng(12)
    lo, hi = np.array(robot.limits.q).T
    for _ in range(100):
        q, qd, qdd = rng.uniform(lo, hi), rng.uniform(-2, 2, robot.n), rng.uniform(-5, 5, robot.n)
        G = [pin.computeGeneralizedGravity(m, d, q) for m, d in zip(models, datas, strict=True)]
        T = [pin.rnea(m, d, q, qd, qdd) for m, d in zip(models, datas, strict=True)]
        for k in (1, 2):
            np.testing.assert_allclose(G[k], G[0], atol=1e-12 * max(1.0, np.abs(G[0]).max()))
            np.testing.assert_allclose(T[k], T[0], atol=1e-12 * max(1.0, np.abs(T[0]).max()))


def test_an_imported_arm_exported_and_read_back_keeps_its_fixed_frames(tmp_path, capsys):
    """The UR5 with its fixed frames (wrist_3_link, ee_link, then tool0 as the tool): exported,
    then imported again, it has the same frames, and each fixed frame the same pose at random
    states; the exported link of frame 6 coincides with frame 6 and adds no frame."""
    text = robot_yaml(import_urdf(ROBOTS / ARMS["ur5"][0], tool_frame="tool0").chain)
    original = parse_robot(text, "ur5.yaml")
    (tmp_path / "ur5.yaml").write_text(text, encoding="utf-8")
    with pytest.raises(SystemExit) as exc:
        main(["export", "urdf", "-r", str(tmp_path / "ur5.yaml"), "--out", str(tmp_path / "ur5.urdf")])
    assert exc.value.code == 0
    back_import = import_urdf(tmp_path / "ur5.urdf", tool_frame=f"frame{original.tool_frame}")
    back = parse_robot(robot_yaml(back_import.chain), "back.yaml")
    assert back_import.frames["frame6"] == 6
    assert [(f.j, f.sigma) for f in back.frames] == [(f.j, f.sigma) for f in original.frames]
    for q in np.random.default_rng(12).uniform(-3, 3, (50, 6)):
        ours, theirs = frame_transforms(original, q), frame_transforms(back, q)
        for f in original.frames[6:]:
            np.testing.assert_allclose(theirs[f.j], ours[f.j], atol=1e-12)
