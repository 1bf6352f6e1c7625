# ruff: noqa: E501  (the DH tables read best one joint a line)
"""``fswgen import dh``: the PUMA 560 in both conventions, the Stanford arm (a prismatic joint) and
a modified table with offsets on every row against Pinocchio models built here from the DH
formulas themselves, against the Robotics Toolbox's published gravity torques, and against
the bundled PUMA (converted from the same toolbox data by another route)."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
import sympy as sp
from pinocchio_reference import pinocchio_model

from fswgen.cli import main
from fswgen.dynamics.numeric import NumericModel
from fswgen.kinematics.transforms import frame_transforms
from fswgen.robot import load_robot, parse_robot
from fswgen.robot.dh_import import DhImportError, import_dh, link_transform
from fswgen.robot.robot_writer import robot_yaml

# rtb.models.DH.Puma560 (Robotics Toolbox for Python 1.5): standard DH, link frames' CoM r and
# inertia I = [Ixx, Iyy, Izz, Ixy, Iyz, Ixz] about the CoM, 26.45 in pedestal in d1.
STANDARD = """name: puma560_dh
convention: standard
joints:
  - {a: 0, alpha: pi/2, d: 0.6718, q: [-2.7925, 2.7925], m: 0, inertia: [0, 0.35, 0, 0, 0, 0]}
  - {a: 0.4318, alpha: 0, d: 0, q: [-0.7854, 3.9270], m: 17.4, com: [-0.3638, 0.006, 0.2275],
     inertia: [0.13, 0.524, 0.539, 0, 0, 0]}
  - {a: 0.0203, alpha: -pi/2, d: 0.15005, q: [-3.9270, 0.7854], m: 4.8, com: [-0.0203, -0.0141, 0.070],
     inertia: [0.066, 0.086, 0.0125, 0, 0, 0]}
  - {a: 0, alpha: pi/2, d: 0.4318, q: [-1.9199, 2.9671], m: 0.82, com: [0, 0.019, 0], inertia: [1.8e-3, 1.3e-3, 1.8e-3, 0, 0, 0]}
  - {a: 0, alpha: -pi/2, d: 0, q: [-1.7453, 1.7453], m: 0.34, inertia: [0.3e-3, 0.4e-3, 0.3e-3, 0, 0, 0]}
  - {a: 0, alpha: 0, d: 0, q: [-4.6426, 4.6426], m: 0.09, com: [0, 0, 0.032], inertia: [0.15e-3, 0.15e-3, 0.04e-3, 0, 0, 0]}
"""

# Craig's PUMA 560 table (Introduction to Robotics, Fig. 3.21): alpha_{i-1}, a_{i-1}, d_i, theta_i;
# the masses here are chosen (Craig gives none), in Craig's link frames, with products of inertia.
MODIFIED = """name: puma560_craig
convention: modified
joints:
  - {a: 0, alpha: 0, d: 0, q: [-2.8, 2.8], m: 6, com: [0, 0.05, -0.1], inertia: [0.3, 0.2, 0.35, 0.01, 0, 0]}
  - {a: 0, alpha: -pi/2, d: 0, q: [-0.8, 3.9], m: 17.4, com: [0.2, 0, 0.1], inertia: [0.13, 0.52, 0.54, 0.02, 0.01, -0.03]}
  - {a: 0.4318, alpha: 0, d: 0.15005, q: [-3.9, 0.8], m: 4.8, com: [0.02, 0.1, 0.01], inertia: [0.066, 0.012, 0.086, 0, 0.004, 0]}
  - {a: 0.0203, alpha: -pi/2, d: 0.4318, q: [-1.9, 3.0], m: 0.82, com: [0, 0, -0.02], inertia: [1.8e-3, 1.8e-3, 1.3e-3, 0, 0, 0]}
  - {a: 0, alpha: pi/2, d: 0, q: [-1.7, 1.7], m: 0.34, inertia: [0.3e-3, 0.3e-3, 0.4e-3, 0, 0, 0]}
  - {a: 0, alpha: -pi/2, d: 0, q: [-4.6, 4.6], m: 0.09, com: [0, 0, 0.03], inertia: [0.15e-3, 0.15e-3, 0.04e-3, 0, 0, 0]}
tool: {d: 0.056}
"""

# rtb.models.DH.Stanford (Robotics Toolbox for Python; Paul 1981, Tables 6.5, 6.6): standard DH,
# joint 3 prismatic (d = q, theta fixed at -pi/2), r and I in the link frames as the toolbox gives
# them (I4's Izz = 0 included: the comparison needs no physical consistency).
STANFORD = """name: stanford_dh
convention: standard
joints:
  - {a: 0, alpha: -pi/2, d: 0.412, q: [-2.9671, 2.9671], m: 9.29, com: [0, 0.0175, -0.1105], inertia: [0.276, 0.255, 0.071, 0, 0, 0]}
  - {a: 0, alpha: pi/2, d: 0.154, q: [-2.9671, 2.9671], m: 5.01, com: [0, -1.054, 0], inertia: [0.108, 0.018, 0.100, 0, 0, 0]}
  - {type: prismatic, a: 0.0203, alpha: 0, theta: -pi/2, q: [0.3048, 1.27], m: 4.25, com: [0, 0, -6.447], inertia: [2.51, 2.51, 0.006, 0, 0, 0]}
  - {a: 0, alpha: -pi/2, d: 0, q: [-2.9671, 2.9671], m: 1.08, com: [0, 0.092, -0.054], inertia: [0.002, 0.001, 0.001, 0, 0, 0]}
  - {a: 0, alpha: pi/2, d: 0, q: [-1.5708, 1.5708], m: 0.63, com: [0, 0.566, 0.003], inertia: [0.003, 0.0004, 0, 0, 0, 0]}
  - {a: 0, alpha: 0, d: 0, q: [-2.9671, 2.9671], m: 0.51, com: [0, 0, 1.554], inertia: [0.013, 0.013, 0.0003, 0, 0, 0]}
"""

# A modified table with offsets on every kind of row (chosen values): a prismatic joint with a d
# offset and a theta, revolute joints with theta offsets, products of inertia.
MODIFIED_OFFSETS = """name: offsets_mdh
convention: modified
joints:
  - {a: 0, alpha: 0, d: 0.3, theta: pi/6, q: [-2.5, 2.5], m: 8, com: [0.02, 0.05, -0.1], inertia: [0.3, 0.2, 0.35, 0.01, 0.02, 0]}
  - {type: prismatic, a: 0.1, alpha: -pi/2, d: 0.2, theta: pi/2, q: [0, 0.6], m: 6, com: [0, 0.03, -0.2], inertia: [0.2, 0.2, 0.02, 0, 0.01, 0]}
  - {a: 0.05, alpha: pi/2, d: 0.1, theta: -pi/4, q: [-2, 2], m: 3, com: [0.1, 0, 0.02], inertia: [0.01, 0.05, 0.05, 0.002, 0, 0.001]}
  - {a: 0.3, alpha: 0, d: 0, q: [-2, 2], m: 1.5, com: [0.1, 0.01, 0], inertia: [0.004, 0.02, 0.02, 0, 0, 0]}
"""


def _reference(table: list[dict], convention: str) -> pin.Model:
    """A Pinocchio model built straight from the DH formulas (not through fswgen's frames): joint
    i about z_{i-1} (standard) or z_i (modified), link i's inertia in link frame i."""
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0.0, 0.0, -9.81]), np.zeros(3))
    parent, previous_link = 0, pin.SE3.Identity()  # previous link frame in its joint's frame
    for i, row in enumerate(table):
        # q adds to theta (revolute) or d (prismatic): Rz(q) and Tz(q) commute with Rz(theta) Tz(d)
        fixed = link_transform(convention, row["a"], row["alpha"], row["d"], row["theta"])
        if convention == "standard":
            placement = previous_link  # joint i sits at frame i-1
            to_link = pin.SE3(fixed)
        else:
            placement = previous_link * pin.SE3(fixed)
            to_link = pin.SE3.Identity()
        axis = np.array([0.0, 0.0, row.get("sign", 1)])  # sign -1: about -z, q subtracted from the offset
        kind = (
            pin.JointModelPrismaticUnaligned(axis)
            if row["type"] == "prismatic"
            else pin.JointModelRevoluteUnaligned(axis)
        )
        joint = model.addJoint(parent, kind, placement, f"j{i + 1}")
        Ixx, Iyy, Izz, Ixy, Iyz, Ixz = row["inertia"]
        inertia = pin.Inertia(
            row["m"], np.asarray(row["com"], float), np.array([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]])
        )
        model.appendBodyToJoint(joint, to_link.act(inertia), pin.SE3.Identity())
        model.addFrame(pin.Frame(f"link{i + 1}", joint, to_link, pin.FrameType.OP_FRAME))
        parent, previous_link = joint, to_link
    return model


def _rows(text: str) -> list[dict]:
    import yaml

    rows = yaml.safe_load(text)["joints"]
    angles = {"pi/2": math.pi / 2, "-pi/2": -math.pi / 2, "pi/6": math.pi / 6, "-pi/4": -math.pi / 4, 0: 0.0}
    for row in rows:
        row["alpha"] = angles[row["alpha"]]
        row["theta"] = angles[row.get("theta", 0)]
        row.setdefault("d", 0.0)
        row.setdefault("type", "revolute")
        row.setdefault("com", [0, 0, 0])
    return rows


def _datasheet(text: str, signs: dict[int, int]) -> str:
    """The table in datasheet units (mm, deg, g, kg*mm^2), with ``signs`` {row index: -1}: what a
    vendor's sheet looks like, converted here by hand (x1000, x180/pi) from the SI table."""
    import yaml

    data = yaml.safe_load(text)
    rows = _rows(text)
    for i, (raw, row) in enumerate(zip(data["joints"], rows, strict=True)):
        motion = 180 / math.pi if row["type"] == "revolute" else 1000.0
        raw.update(
            {
                "a": 1000 * row["a"],
                "d": 1000 * row["d"],
                "alpha": math.degrees(row["alpha"]),
                "theta": math.degrees(row["theta"]),
                "q": [motion * v for v in raw["q"]],
                "m": 1000 * raw.get("m", 0),
                "com": [1000 * v for v in row["com"]],
                "inertia": [1e6 * v for v in raw.get("inertia", [0] * 6)],
            }
        )
        if i in signs:
            raw["sign"] = signs[i]
    data["units"] = {"length": "mm", "angle": "deg", "mass": "g", "inertia": "kg*mm^2"}
    if "tool" in data:
        data["tool"] = {k: 1000 * v for k, v in data["tool"].items()}  # lengths only in these tables
    return yaml.safe_dump(data)


@pytest.mark.parametrize(
    ("text", "convention", "signs"),
    [
        (STANDARD, "standard", {}),
        (MODIFIED, "modified", {}),
        (STANFORD, "standard", {}),
        (MODIFIED_OFFSETS, "modified", {}),
        (STANDARD, "standard", {1: -1, 3: -1}),
        (STANFORD, "standard", {0: -1, 2: -1}),
        (MODIFIED_OFFSETS, "modified", {1: -1, 2: -1}),
        (MODIFIED, "modified", {0: -1, 4: -1}),
    ],
    ids=[
        "puma-standard",
        "puma-craig",
        "stanford-standard",
        "offsets-modified",
        "puma-standard-datasheet-signs",
        "stanford-datasheet-signs",
        "offsets-modified-datasheet-signs",
        "puma-craig-datasheet-signs",
    ],
)
def test_dh_tables_equal_pinocchio_built_from_the_formulas(tmp_path, text, convention, signs):
    """In SI as the textbooks print them, and in a datasheet's units with joints whose positive
    direction is about -z (Pinocchio's joint axis -z: theta = offset - q, the toolbox's flip)."""
    path = tmp_path / "table.yaml"
    rows = _rows(text)
    if signs:
        text = _datasheet(text, signs)
        for i, sign in signs.items():
            rows[i]["sign"] = sign
    path.write_text(text, encoding="utf-8")
    chain, links = import_dh(path)
    robot = parse_robot(robot_yaml(chain), "table.yaml")
    n = robot.n
    reference = _reference(rows, convention)
    ours, _ = pinocchio_model(robot, with_armature=False)
    rd, od = reference.createData(), ours.createData()
    rng = np.random.default_rng(3)
    lo, hi = np.array(robot.limits.q).T
    for _ in range(1000):
        q, qd, qdd = rng.uniform(lo, hi), rng.uniform(-3, 3, n), rng.uniform(-10, 10, n)
        np.testing.assert_allclose(np.triu(pin.crba(ours, od, q)), np.triu(pin.crba(reference, rd, q)), atol=1e-12)
        np.testing.assert_allclose(pin.rnea(ours, od, q, qd, qdd), pin.rnea(reference, rd, q, qd, qdd), atol=1e-10)
    q = rng.uniform(lo, hi)
    pin.framesForwardKinematics(reference, rd, q)
    T = frame_transforms(robot, q)
    for i in range(n):  # the link frames: MDH frame i times the constant offset at q = 0
        offset = np.linalg.inv(frame_transforms(robot, np.zeros(n))[i + 1]) @ links[i]
        np.testing.assert_allclose(
            T[i + 1] @ offset, rd.oMf[reference.getFrameId(f"link{i + 1}")].homogeneous, atol=1e-12
        )


def test_standard_puma_gives_the_toolboxs_published_gravity_and_the_bundled_model(tmp_path, capsys, robots):
    """At qn = (0, pi/4, -pi, 1, pi/4, 0) the Robotics Toolbox prints G = [0, 31.6334, 6.0286,
    -0.0119, 0.0218, 0]; the bundled PUMA (converted from the same data by another route) has the
    same M without its rotor inertias."""
    (tmp_path / "puma.yaml").write_text(STANDARD, encoding="utf-8")
    with pytest.raises(SystemExit) as exc:
        main(["import", "dh", str(tmp_path / "puma.yaml"), "--out", str(tmp_path / "robot.yaml")])
    assert exc.value.code == 0 and "puma560_dh: 6 joints" in capsys.readouterr().out
    robot = load_robot(tmp_path / "robot.yaml")
    imported = pinocchio_model(robot, with_armature=False)[0]
    data = imported.createData()
    qn = np.array([0, np.pi / 4, -np.pi, 1, np.pi / 4, 0])
    np.testing.assert_allclose(
        pin.computeGeneralizedGravity(imported, data, qn), [0, 31.6334, 6.0286, -0.0119, 0.0218, 0], atol=6e-5
    )
    bundled = pinocchio_model(robots["puma560"], with_armature=False)[0]
    bd = bundled.createData()
    for q in np.random.default_rng(4).uniform(-1.5, 1.5, (200, 6)):
        np.testing.assert_allclose(np.triu(pin.crba(imported, data, q)), np.triu(pin.crba(bundled, bd, q)), atol=1e-9)


def test_a_rounded_right_angle_in_a_table_is_named_and_kept(tmp_path, capsys):
    """The standard PUMA with alpha written 1.5708 (pi/2 to four decimals, 3.7e-6 rad off) in
    rows 1 and 4: kept as written (the model is the table's), with the robot file's one warning
    naming both angles, as every command on the file will; the exact table gives none."""
    rounded = STANDARD.replace("{a: 0, alpha: pi/2, d: 0.6718", "{a: 0, alpha: 1.5708, d: 0.6718").replace(
        "{a: 0, alpha: pi/2, d: 0.4318", "{a: 0, alpha: 1.5708, d: 0.4318"
    )
    assert rounded.count("1.5708") == 2
    for text, warned in ((STANDARD, False), (rounded, True)):
        (tmp_path / "puma.yaml").write_text(text, encoding="utf-8")
        with pytest.raises(SystemExit) as exc:
            main(["import", "dh", str(tmp_path / "puma.yaml"), "--out", str(tmp_path / "robot.yaml")])
        err = capsys.readouterr().err
        assert exc.value.code == 0
        assert ("kept as written" in err) is warned
    robot = load_robot(tmp_path / "robot.yaml")
    assert [w for w in robot.warnings if "kept as written" in w] == [
        line.removeprefix("warning: ") for line in err.splitlines() if "kept as written" in line
    ]
    places = [f"frames[{i}].alpha 1.5708" for i, f in enumerate(robot.frames) if f.alpha == sp.Rational("1.5708")]
    assert len(places) == 2 and all(place in err for place in places), err


def test_csv_table_and_bad_tables(tmp_path):
    csv = tmp_path / "planar.csv"
    csv.write_text(
        "sigma,a,alpha,d,theta,qmin,qmax,m,cx\n0,0.5,0,0,0,-3,3,2,-0.25\n1,0,0,0.1,0,0,0.3,1,0\n", encoding="utf-8"
    )
    chain, _ = import_dh(csv, "standard")
    robot = parse_robot(robot_yaml(chain), "planar.yaml")
    assert [f.sigma for f in robot.joint_frames] == [0, 1]
    numeric = NumericModel(__import__("fswgen.dynamics.model", fromlist=["derive_model"]).derive_model(robot))
    # joint 1 carries a 2 kg mass 0.25 m out and the 1 kg quill at 0.5 m: M11 = 2*0.25^2 + 1*0.5^2
    assert numeric.inertia_matrix(np.array([0.3, 0.1]))[0, 0] == pytest.approx(2 * 0.25**2 + 0.5**2, rel=1e-12)
    # the same arm as a datasheet gives it (mm, deg, g), the units on the command line; joint 1
    # turning about -z, joint 2's limits in mm: M11 is unchanged, the limits and the FK follow
    sheet = tmp_path / "sheet.csv"
    sheet.write_text(
        "sigma,sign,a,alpha,d,theta,qmin,qmax,qd,m,cx\n0,-1,500,0,0,0,-90,120,180,2000,-250\n1,1,0,0,100,0,0,300,,1000,0\n",
        encoding="utf-8",
    )
    out = tmp_path / "sheet.yaml"
    units = ["--length-unit", "mm", "--angle-unit", "deg", "--mass-unit", "g"]
    with pytest.raises(SystemExit) as exc:
        main(["import", "dh", str(sheet), "--convention", "standard", *units, "--out", str(out)])
    assert exc.value.code == 0
    assert "--length-unit mm --angle-unit deg --mass-unit g" in out.read_text(encoding="utf-8")
    sheet_robot = load_robot(out)
    np.testing.assert_allclose(sheet_robot.limits.q, [[-math.pi / 2, 2 * math.pi / 3], [0.0, 0.3]], rtol=1e-12)
    np.testing.assert_allclose(sheet_robot.limits.qd, [[-math.pi, math.pi], [-3.0, 3.0]], rtol=1e-12)  # default 3 m/s
    sheet_model = NumericModel(__import__("fswgen.dynamics.model", fromlist=["derive_model"]).derive_model(sheet_robot))
    assert sheet_model.inertia_matrix(np.array([0.3, 0.1]))[0, 0] == pytest.approx(2 * 0.25**2 + 0.5**2, rel=1e-12)
    q = np.array([0.3, 0.1])
    tip = frame_transforms(sheet_robot, q)[sheet_robot.tool_frame][:3, 3]  # joint 1 about -z: at -0.3 rad
    np.testing.assert_allclose(tip, [0.5 * math.cos(-0.3), 0.5 * math.sin(-0.3), 0.2], atol=1e-12)
    (tmp_path / "typo.csv").write_text("sigma,a,alpha,d,theta,qmin,qmax,mass\n0,1,0,0,0,-1,1,2\n", encoding="utf-8")
    with pytest.raises(DhImportError, match="line 1: unknown column mass"):
        import_dh(tmp_path / "typo.csv", "standard")
    (tmp_path / "massless.csv").write_text(
        "sigma,a,alpha,d,theta,qmin,qmax,m\n0,1,0,0,0,-1,1,2\n0,1,0,0,0,-1,1,0\n", encoding="utf-8"
    )
    with pytest.raises(DhImportError, match=r"massless.csv: line 3.m: every moving link needs a mass or an inertia"):
        import_dh(tmp_path / "massless.csv", "standard")
    for text, words in [
        ("joints: []", "non-empty list 'joints'"),
        ("convention: standard\njoints: [{a: 1, q: [0, 1], m: -1}]", "joints[0].m: a mass must not be negative"),
        ("convention: standard\njoints: [{a: 1, q: [1, 0], m: 1}]", "joints[0].q: lower 1 is not below upper 0"),
        ("joints: [{a: 1, q: [0, 1], m: 1}]", "give --convention standard or modified"),
        ("convention: standard\njoints: [{a: x, q: [0, 1], m: 1}]", "joints[0].a"),
        ("convention: standard\njoints: [{a: 1, q: [0, 1], mass: 1}]", "unknown key 'mass'"),
        ("convention: standard\nunit: {length: mm}\njoints: [{a: 1, q: [0, 1], m: 1}]", "unit: unknown key"),
        (
            "convention: standard\nunits: {length: in}\njoints: [{a: 1, q: [0, 1], m: 1}]",
            "units.length: unknown unit 'in'",
        ),
        (
            "convention: standard\nunits: {speed: mm}\njoints: [{a: 1, q: [0, 1], m: 1}]",
            "units.speed: unknown quantity",
        ),
        (
            "convention: standard\nunits: {angle: deg}\njoints: [{a: 1, alpha: pi/2, q: [0, 1], m: 1}]",
            "joints[0].alpha: 'pi/2': angles are in deg",
        ),
        ("convention: standard\njoints: [{a: 1, q: [0, 1], m: 1, sign: 2}]", "joints[0].sign: 1 or -1"),
        ("convention: standard\nunits: {angle: deg}\njoints: [{a: 1, q: [-pi, 90], m: 1}]", "joints[0].q[0]: '-pi'"),
        ("convention: standard\njoints: [{a: 1, q: [0, 1], m: 1, qd: 0}]", "joints[0].qd: a limit must be positive"),
        ("convention: standard\njoints: [{a: 1, q: [0, 1], m: 1}]\ntool: {r: 1}", "tool: expected a mapping"),
    ]:
        bad = tmp_path / "bad.yaml"
        bad.write_text(text, encoding="utf-8")
        with pytest.raises(DhImportError, match=words.replace("[", r"\[").replace("]", r"\]")):
            import_dh(bad)


# Universal Robots' CB3 manual, Table B.4 "UR5 serie 3" (standard DH; the vendor's page
# "DH Parameters for calculations of kinematics and dynamics" gives the masses and centres of
# mass), typed as a datasheet user would: mm, degrees, grams.
UR5_SHEET = """sigma,a,alpha,d,theta,qmin,qmax,qd,m,cx,cy,cz
0,0,90,89.159,0,-360,360,180,3700,0,-25.61,1.93
0,-425,0,0,0,-360,360,180,8393,212.5,0,113.36
0,-392.25,0,0,0,-360,360,180,2330,150,0,26.5
0,0,90,109.15,0,-360,360,180,1219,0,-1.8,16.34
0,0,-90,94.65,0,-360,360,180,1219,0,1.8,16.34
0,0,0,82.3,0,-360,360,180,187.9,0,0,-1.159
"""


def test_a_vendors_datasheet_table_equals_its_urdf(tmp_path, capsys):
    """The UR5's published DH table, in mm and degrees, gives the flange pose of the vendor's URDF
    (example-robot-data's ur5_robot.urdf, its `base` to `tool0`, the controller's frames), read by
    Pinocchio, at 500 random states; the limits come out in rad."""
    from importlib import metadata
    from pathlib import Path

    (tmp_path / "ur5.csv").write_text(UR5_SHEET, encoding="utf-8")
    out = tmp_path / "ur5.yaml"
    with pytest.raises(SystemExit) as exc:
        main(["import", "dh", str(tmp_path / "ur5.csv"), "--convention", "standard", "--length-unit", "mm",
              "--angle-unit", "deg", "--mass-unit", "g", "--out", str(out)])  # fmt: skip
    assert exc.value.code == 0, capsys.readouterr().err
    robot = load_robot(out)
    np.testing.assert_allclose(robot.limits.q, [[-2 * math.pi, 2 * math.pi]] * 6, rtol=1e-12)
    np.testing.assert_allclose(robot.limits.qd, [[-math.pi, math.pi]] * 6, rtol=1e-12)
    root = Path(str(metadata.distribution("example-robot-data").locate_file("cmeel.prefix")))
    urdf = pin.buildModelFromUrdf(str(root / "share/example-robot-data/robots/ur_description/urdf/ur5_robot.urdf"))
    data = urdf.createData()
    base, flange = urdf.getFrameId("base"), urdf.getFrameId("tool0")
    for q in np.random.default_rng(5).uniform(-2 * math.pi, 2 * math.pi, (500, 6)):
        pin.framesForwardKinematics(urdf, data, q)
        expected = (data.oMf[base].inverse() * data.oMf[flange]).homogeneous
        np.testing.assert_allclose(frame_transforms(robot, q)[robot.tool_frame], expected, atol=1e-12)


def test_the_command_offers_the_units_the_importer_reads():
    """`import dh --<quantity>-unit` lists exactly dh_import.UNITS, SI first (the default)."""
    from fswgen.cli.robots import TABLE_UNITS
    from fswgen.robot.dh_import import UNITS

    assert {kind: units for kind, (_, units) in TABLE_UNITS.items()} == {k: tuple(v) for k, v in UNITS.items()}
    assert all(UNITS[kind][units[0]] == 1.0 for kind, (_, units) in TABLE_UNITS.items())
