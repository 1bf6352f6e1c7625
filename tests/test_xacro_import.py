# ruff: noqa: E501  (the robot descriptions read best one element a line)
"""``import urdf`` of a xacro file: expanded by ROS's xacro with packages found without ROS, the
result against Pinocchio loading the same robot written out by hand as a plain URDF."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from pinocchio_reference import pinocchio_model
from test_urdf_import import _compare

from fswgen.cli import main
from fswgen.errors import FswgenError
from fswgen.kinematics.transforms import frame_transforms
from fswgen.robot import parse_robot
from fswgen.robot.robot_writer import robot_yaml
from fswgen.robot.urdf_import import import_urdf

# A vendor-style description: macros, a property, math in ${...}, an argument with a default, and
# a macro included from another package by $(find ...).
XACRO = """<?xml version="1.0"?>
<robot name="macro_arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- <xacro:macro name="commented_out"/> stays a comment -->
  <xacro:arg name="tool_length" default="0.1"/>
  <xacro:property name="link_mass" value="2.0"/>
  <xacro:include filename="$(find macro_tools)/urdf/tool.xacro"/>
  <xacro:macro name="segment" params="n parent length roll">
    <link name="link${n}">
      <inertial>
        <origin xyz="${length/2} 0.01 0" rpy="0 0 0"/>
        <mass value="${link_mass/n}"/>
        <inertia ixx="0.002" ixy="0" ixz="0" iyy="${link_mass/n*length**2/12}" iyz="0" izz="${link_mass/n*length**2/12}"/>
      </inertial>
    </link>
    <joint name="joint${n}" type="revolute">
      <parent link="${parent}"/><child link="link${n}"/>
      <origin xyz="${length} 0 0.05" rpy="${roll} 0 0"/>
      <axis xyz="0 0 1"/>
      <limit lower="${-pi/2}" upper="${pi/2}" velocity="2" effort="10"/>
    </joint>
  </xacro:macro>
  <link name="base"/>
  <link name="link0">
    <inertial><origin xyz="0 0 0.1"/><mass value="3"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>
  </link>
  <joint name="joint0" type="revolute"><parent link="base"/><child link="link0"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="2" effort="10"/></joint>
  <xacro:segment n="1" parent="link0" length="0.3" roll="${pi/2}"/>
  <xacro:segment n="2" parent="link1" length="0.25" roll="0"/>
  <xacro:tool parent="link2" length="$(arg tool_length)"/>
</robot>
"""

TOOL = """<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:macro name="tool" params="parent length">
    <link name="tool"><inertial><origin xyz="0 0 ${length/2}"/><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0005"/></inertial></link>
    <link name="tcp"/>
    <joint name="tool_mount" type="fixed"><parent link="${parent}"/><child link="tool"/>
      <origin xyz="0.25 0 0" rpy="0 ${pi/2} 0"/></joint>
    <joint name="tcp_joint" type="fixed"><parent link="tool"/><child link="tcp"/>
      <origin xyz="0 0 ${length}"/></joint>
  </xacro:macro>
</robot>
"""

# The same robot with every macro, property and expression worked out by hand.
PLAIN = """<?xml version="1.0"?>
<robot name="macro_arm">
  <link name="base"/>
  <link name="link0"><inertial><origin xyz="0 0 0.1"/><mass value="3"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <joint name="joint0" type="revolute"><parent link="base"/><child link="link0"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="2" effort="10"/></joint>
  <link name="link1"><inertial><origin xyz="0.15 0.01 0"/><mass value="2.0"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.015" iyz="0" izz="0.015"/></inertial></link>
  <joint name="joint1" type="revolute"><parent link="link0"/><child link="link1"/>
    <origin xyz="0.3 0 0.05" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" velocity="2" effort="10"/></joint>
  <link name="link2"><inertial><origin xyz="0.125 0.01 0"/><mass value="1.0"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.005208333333333333" iyz="0" izz="0.005208333333333333"/></inertial></link>
  <joint name="joint2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="0.25 0 0.05"/><axis xyz="0 0 1"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" velocity="2" effort="10"/></joint>
  <link name="tool"><inertial><origin xyz="0 0 {half}"/><mass value="0.5"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0005"/></inertial></link>
  <link name="tcp"/>
  <joint name="tool_mount" type="fixed"><parent link="link2"/><child link="tool"/>
    <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/></joint>
  <joint name="tcp_joint" type="fixed"><parent link="tool"/><child link="tcp"/>
    <origin xyz="0 0 {length}"/></joint>
</robot>
"""


def _workspace(root):
    """ws/src/macro_arm_description (the arm) and vendor/macro_tools (the tool, elsewhere)."""
    arm = root / "ws" / "src" / "macro_arm_description"
    tools = root / "vendor" / "macro_tools"
    for folder, name, text, file in (
        (arm, "macro_arm_description", XACRO, "arm.urdf.xacro"),
        (tools, "macro_tools", TOOL, "tool.xacro"),
    ):
        (folder / "urdf").mkdir(parents=True)
        (folder / "package.xml").write_text(f'<package format="3"><name>{name}</name></package>', encoding="utf-8")
        (folder / "urdf" / file).write_text(text, encoding="utf-8")
    return arm / "urdf" / "arm.urdf.xacro", root / "vendor"


@pytest.mark.parametrize("length", [None, 0.25])
def test_xacro_file_equals_pinocchio_on_the_same_robot_by_hand(tmp_path, length):
    """Poses of every link and the tcp, M, T, G at 1,000 states to 1e-9, with the argument's
    default and with --xacro-arg tool_length:=0.25."""
    source, vendor = _workspace(tmp_path)
    tool = 0.1 if length is None else length
    plain = tmp_path / "plain.urdf"
    plain.write_text(PLAIN.format(half=tool / 2, length=tool), encoding="utf-8")
    arguments = {} if length is None else {"tool_length": str(length)}
    imported = import_urdf(source, tool_frame="tcp", xacro_args=arguments, package_dirs=[vendor])
    robot, worst = _compare(plain, imported)
    assert robot.n == 3 and max(worst.values()) < 1e-9, worst
    reference = pin.buildModelFromUrdf(str(plain))
    data = reference.createData()
    q = np.array([0.3, -0.4, 0.7])
    pin.framesForwardKinematics(reference, data, q)
    tcp = data.oMf[reference.getFrameId("tcp")].homogeneous
    np.testing.assert_allclose(frame_transforms(robot, q)[robot.tool_frame], tcp, atol=1e-12)


def test_xacro_through_the_command_and_its_errors(tmp_path, capsys):
    """The command expands it (its arguments in the robot file's header); a package it cannot find
    and an argument xacro needs are one-line errors (exit 2) naming them; xacro options on a plain
    URDF are refused."""
    source, vendor = _workspace(tmp_path)
    out = tmp_path / "arm.yaml"
    args = ["import", "urdf", str(source), "--tool-frame", "tcp", "--package-dir", str(vendor)]
    with pytest.raises(SystemExit) as exc:
        main([*args, "--xacro-arg", "tool_length:=0.2", "--out", str(out)])
    assert exc.value.code == 0, capsys.readouterr().err
    text = out.read_text(encoding="utf-8")
    assert "--xacro-arg tool_length:=0.2" in text.splitlines()[0]
    robot = parse_robot(text, "arm.yaml")
    tip = frame_transforms(robot, np.zeros(3))[robot.tool_frame][:3, 3]
    # at q = 0: joint 1's roll of pi/2 turns joint 2's 0.05 m along z into -y; the tool's pitch of
    # pi/2 lays its 0.2 m along x
    np.testing.assert_allclose(tip, [0.3 + 0.25 + 0.25 + 0.2, -0.05, 0.2 + 0.05], atol=1e-12)
    capsys.readouterr()
    with pytest.raises(SystemExit) as exc:
        main([*args, "--xacro-arg", "tool_length", "--out", str(tmp_path / "x.yaml")])
    assert exc.value.code == 2 and "--xacro-arg: 'tool_length' is not NAME:=VALUE" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:  # the tool's package is outside the workspace
        main(["import", "urdf", str(source), "--out", str(tmp_path / "x.yaml")])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and err.count("\n") == 1
    assert "$(find macro_tools): no package 'macro_tools' found (give --package-dir DIR)" in err
    (tmp_path / "needs_arg.xacro").write_text(
        '<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="$(arg base_name)"/></robot>',
        encoding="utf-8",
    )
    with pytest.raises(FswgenError, match=r"xacro: undefined argument base_name \(give --xacro-arg base_name:=VALUE\)"):
        import_urdf(tmp_path / "needs_arg.xacro")
    plain = tmp_path / "plain.urdf"
    plain.write_text(PLAIN.format(half=0.05, length=0.1), encoding="utf-8")
    with pytest.raises(FswgenError, match="--xacro-arg: not a xacro file"):
        import_urdf(plain, xacro_args={"tool_length": "1"})
    assert not (tmp_path / "x.yaml").exists()


KUKA = Path(__file__).parent / "data" / "kuka_experimental" / "kuka_kr210_support" / "urdf"


def test_a_vendors_xacro_equals_its_committed_urdf():
    """ROS-Industrial's KUKA KR 210 L150 (kuka_experimental, Apache-2.0, tests/data/README.md): its
    xacro, with $(find kuka_kr210_support) found as the file's own package, against Pinocchio on
    the plain URDF the vendor's maintainers committed beside it: M, torques and G at 300 states,
    the links both files have at the same poses."""
    imported = import_urdf(KUKA / "kr210l150.xacro", tool_frame="tool0")
    robot = parse_robot(robot_yaml(imported.chain), "kr210.yaml")
    assert robot.n == 6 and sum(b.M for b in robot.inertia) == pytest.approx(3306.3654)
    reference = pin.buildModelFromUrdf(str(KUKA / "kr210l150.urdf"))
    ours, _ = pinocchio_model(robot, with_armature=False)
    rd, od = reference.createData(), ours.createData()
    lo, hi = np.array(robot.limits.q).T
    for q in np.random.default_rng(13).uniform(lo, hi, (300, 6)):
        qd = np.sin(3 * q)
        Mr = pin.crba(reference, rd, q)
        np.testing.assert_allclose(np.triu(pin.crba(ours, od, q)), np.triu(Mr), atol=1e-12 * np.abs(Mr).max())
        Tr = pin.rnea(reference, rd, q, qd, np.cos(q))
        np.testing.assert_allclose(pin.rnea(ours, od, q, qd, np.cos(q)), Tr, atol=1e-12 * np.abs(Tr).max())
        pin.framesForwardKinematics(reference, rd, q)
        T = frame_transforms(robot, q)
        for link in ("link_1", "link_3", "link_6"):  # the committed URDF has no flange link
            j, offset = imported.offsets[link]
            seen = rd.oMf[reference.getFrameId(link, pin.FrameType.BODY)].homogeneous
            np.testing.assert_allclose(T[j] @ offset, seen, atol=1e-12)


UR = Path(__file__).parent / "data" / "ur_description"

# Universal Robots' published table for the UR5e ("DH Parameters for calculations of kinematics
# and dynamics": standard DH, masses and centres of mass in the DH link frames), typed as a
# datasheet user would: mm, degrees, grams.
UR5E_SHEET = """sigma,a,alpha,d,theta,qmin,qmax,m,cx,cy,cz
0,0,90,162.5,0,-360,360,3761,0,-25.61,1.93
0,-425,0,0,0,-360,360,8058,212.5,0,113.36
0,-392.2,0,0,0,-360,360,2846,150,0,26.5
0,0,90,133.3,0,-360,360,1370,0,-1.8,16.34
0,0,-90,99.7,0,-360,360,1300,0,1.8,16.34
0,0,0,99.6,0,-360,360,365,0,0,-1.159
"""


def test_a_vendors_xacro_and_its_published_dh_table_agree(tmp_path):
    """Two sources from Universal Robots through the two importers: its ROS 2 description of the
    UR5e (xacro with YAML kinematics, tests/data/README.md) and its published DH table. The flange
    (`base` to `tool0`) has the same pose, and gravity, which needs only the masses and centres of
    mass both give, the same torques (Pinocchio on each robot file), at 200 random states."""
    from fswgen.robot.dh_import import import_dh

    imported = import_urdf(
        UR / "urdf" / "ur.urdf.xacro", tool_frame="tool0", xacro_args={"ur_type": "ur5e", "name": "ur5e"}
    )
    robot = parse_robot(robot_yaml(imported.chain), "ur5e.yaml")
    (tmp_path / "ur5e.csv").write_text(UR5E_SHEET, encoding="utf-8")
    chain, _ = import_dh(tmp_path / "ur5e.csv", "standard", units={"length": "mm", "angle": "deg", "mass": "g"})
    sheet = parse_robot(robot_yaml(chain), "ur5e_sheet.yaml")
    models = [pinocchio_model(r, with_armature=False)[0] for r in (robot, sheet)]
    datas = [m.createData() for m in models]
    j, offset = imported.offsets["base"]
    for q in np.random.default_rng(14).uniform(-np.pi, np.pi, (200, 6)):
        T = frame_transforms(robot, q)
        flange = np.linalg.inv(T[j] @ offset) @ T[robot.tool_frame]
        np.testing.assert_allclose(flange, frame_transforms(sheet, q)[sheet.tool_frame], atol=1e-12)
        G = [pin.computeGeneralizedGravity(m, d, q) for m, d in zip(models, datas, strict=True)]
        np.testing.assert_allclose(G[0], G[1], atol=1e-12 * max(1.0, np.abs(G[1]).max()))
