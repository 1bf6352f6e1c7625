"""Robot file validation: each error is one line naming file, location and problem; exit 2."""

from __future__ import annotations

import copy
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from fswgen.cli import main
from fswgen.robot.robot_file import bundled_robot_path, load_robot, parse_robot

KR500_TEXT = bundled_robot_path("kr500_2mt").read_text()
KR500 = yaml.safe_load(KR500_TEXT)


def run_cli(args: list[str], capsys) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as exc:
        main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def write(tmp_path: Path, data, name: str = "robot.yaml") -> Path:
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data, sort_keys=False))
    return path


def variant(change) -> dict:
    data = copy.deepcopy(KR500)
    change(data)
    return data


def _set(path: list, value):
    def change(data):
        node = data
        for key in path[:-1]:
            node = node[key]
        if value is _DELETE:
            del node[path[-1]]
        else:
            node[path[-1]] = value

    return change


_DELETE = object()

# (id, change of the KR500 description, expected location, expected words of the problem)
CASES = [
    ("missing-key", _set(["limits"], _DELETE), None, "missing required key 'limits'"),
    ("unknown-key", lambda d: d.__setitem__("frame", d.pop("frames")), "frame", "did you mean 'frames'"),
    ("unknown-inertia-key", lambda d: d["inertia"][4].__setitem__("XXX", 1.0), "inertia.4.XXX", "unknown key"),
    ("missing-inertia-key", lambda d: d["inertia"][4].pop("XY"), "inertia.4", "missing required key 'XY'"),
    ("gravity-type", _set(["gravity"], "down"), "gravity", "expected a list of 3 numbers"),
    ("gravity-shape", _set(["gravity"], [0.0, -9.81]), "gravity", "expected 3 numbers, got 2"),
    ("frames-type", _set(["frames"], {"a": 1}), "frames", "expected a non-empty list"),
    ("non-finite", lambda d: d["inertia"][3].__setitem__("XY", float("nan")), "inertia.3.XY", "non-finite"),
    ("non-finite-limit", lambda d: d["limits"]["qd"][2].__setitem__(1, float("inf")), "limits.qd[2][1]", "non-finite"),
    ("bool-number", lambda d: d["inertia"][2].__setitem__("M", True), "inertia.2.M", "expected a number"),
    ("unknown-name", lambda d: d["frames"][3].__setitem__("r", "-L43"), "frames[3].r", "unknown name 'L43'"),
    (
        "unknown-function",
        lambda d: d["frames"][3].__setitem__("r", "tan(L34)"),
        "frames[3].r",
        "unknown function 'tan'",
    ),
    (
        "unsafe-expression",
        lambda d: d["frames"][3].__setitem__("r", "__import__('os')"),
        "frames[3].r",
        "unknown function",
    ),
    ("attribute", lambda d: d["frames"][3].__setitem__("r", "L34.real"), "frames[3].r", "not allowed"),
    ("q-wrong-frame", lambda d: d["frames"][1].__setitem__("theta", "q3"), "frames[1].theta", "q3 belongs to frame 3"),
    ("q-wrong-slot", lambda d: d["frames"][1].__setitem__("r", "q2"), "frames[1].r", "goes in 'theta'"),
    ("q-in-fixed", lambda d: d["frames"][6].__setitem__("r", "q6"), "frames[6].r", "fixed frame"),
    ("non-affine", lambda d: d["frames"][0].__setitem__("theta", "2*q1"), "frames[0].theta", "not affine"),
    ("non-affine-trig", lambda d: d["frames"][0].__setitem__("theta", "sin(q1)"), "frames[0].theta", "not affine"),
    ("q-missing", lambda d: d["frames"][0].__setitem__("theta", "0"), "frames[0].theta", "must appear"),
    ("ant-later", lambda d: d["frames"][6].__setitem__("ant", 9), "frames[6].ant", "earlier frame"),
    ("ant-tree", lambda d: d["frames"][3].__setitem__("ant", 1), "frames[3].ant", "serial chains"),
    ("duplicate-j", lambda d: d["frames"][2].__setitem__("j", 2), "frames[2].j", "duplicate j=2"),
    ("sigma", lambda d: d["frames"][2].__setitem__("sigma", 3), "frames[2].sigma", "must be 0"),
    ("limits-order", lambda d: d["limits"]["qd"].__setitem__(2, [1.0, -1.0]), "limits.qd[2]", "must be <"),
    ("limits-count", lambda d: d["limits"]["q"].pop(), "limits.q", "expected 6 [lo, hi] pairs"),
    ("gear-singular", lambda d: d["drives"]["ratio"].__setitem__(5, [0, 0, 0, 0, 0, 0]), "drives.ratio", "singular"),
    ("gear-shape", lambda d: d["drives"]["ratio"].pop(), "drives.ratio", "6x6"),
    ("gear-row", lambda d: d["drives"]["ratio"][2].pop(), "drives.ratio[2]", "expected 6 numbers"),
    ("negative-mass", lambda d: d["inertia"][5].__setitem__("M", -1.0), "inertia.5.M", "negative mass"),
    (
        "negative-stiffness",
        lambda d: d["drives"]["stiffness"].__setitem__(1, -5.0),
        "drives.stiffness[1]",
        "must be positive",
    ),
    ("missing-body", lambda d: d["inertia"].pop(6), "inertia", "missing body 6"),
    ("tool-inertia", lambda d: d["inertia"].__setitem__(7, dict(d["inertia"][6])), "inertia.7", "not a moving body"),
    ("negative-friction", lambda d: d["friction"][2].__setitem__("Fv", -1.0), "friction.2.Fv", "negative friction"),
    ("geometry-cycle", lambda d: d["geometry"].update(L2="L34 + 0", L34="L2 * 1"), "geometry.", "circular"),
    ("geometry-reserved", lambda d: d["geometry"].__setitem__("q3", 1.0), "geometry.q3", "reserved"),
    (
        "joint-torque-name",
        lambda d: d["joint_torques"].__setitem__(2, "K*cos(q2)"),
        "joint_torques.2",
        "unknown name 'K'",
    ),
    ("name", _set(["name"], "kr 500"), "name", "identifier"),
]


@pytest.mark.parametrize(("change", "location", "words"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_validation_error(tmp_path, capsys, change, location, words):
    path = write(tmp_path, variant(change))
    code, out, err = run_cli(["info", "--robot", str(path)], capsys)
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"fswgen: error: {path}: ")
    if location is not None:
        assert f": {location}" in lines[0]
    assert words in lines[0]
    assert "Traceback" not in err


def test_yaml_syntax_error_names_the_line(tmp_path, capsys):
    text = KR500_TEXT.replace("geometry:\n", "geometry:\n  L1z: [1.045\n", 1)
    path = write(tmp_path, text)
    code, _, err = run_cli(["info", "-r", str(path)], capsys)
    line = text.splitlines().index("  L1z: [1.045") + 1
    assert code == 2 and "YAML syntax error" in err
    # the unclosed flow sequence is detected where the next key starts
    assert f"{path}: line {line + 1}: " in err
    assert len(err.strip().splitlines()) == 1


def test_duplicate_yaml_key_is_an_error(tmp_path, capsys):
    text = KR500_TEXT.replace("  L2: 1.3 ", "  L2: 1.3\n  L2: 1.4 ", 1)
    assert text != KR500_TEXT
    code, _, err = run_cli(["info", "-r", str(write(tmp_path, text))], capsys)
    assert code == 2 and "duplicate key 'L2'" in err


def test_empty_and_missing_files(tmp_path, capsys):
    empty = write(tmp_path, "")
    code, _, err = run_cli(["info", "-r", str(empty)], capsys)
    assert code == 2 and err.strip() == f"fswgen: error: {empty}: empty robot file"
    missing = tmp_path / "nope.yaml"
    code, _, err = run_cli(["info", "-r", str(missing)], capsys)
    assert code == 2 and err.strip() == f"fswgen: error: {missing}: no such file"


def test_inconsistent_inertia_is_a_warning_not_an_error(tmp_path, capsys):
    def change(d):
        d["inertia"][6]["ZZ"] = 1.0  # ZZ > XX + YY about the CoM: triangle inequality broken

    path = write(tmp_path, variant(change))
    code, _, err = run_cli(["info", "-r", str(path)], capsys)
    assert code == 0
    assert "warning:" in err and "inertia.6" in err and "triangle inequality" in err

    def change_psd(d):
        d["inertia"][5]["XX"] = -3.0

    robot = load_robot(write(tmp_path, variant(change_psd), "b.yaml"))
    assert any("not positive semidefinite" in w for w in robot.warnings)


def test_puma_published_parameters_give_the_expected_warnings(robots):
    warned = sorted(w.split(": ")[1] for w in robots["puma560"].warnings)
    assert warned == ["inertia.1", "inertia.3"]
    assert robots["kr500_2mt"].warnings == ()


def test_bundled_kr500_contents(kr500):
    assert kr500.n == 6 and kr500.tool_frame == 7
    N = kr500.drives.ratio_matrix()
    nonzero = {(i + 1, k + 1) for i in range(6) for k in range(6) if N[i, k] != 0}
    assert nonzero == {(1, 1), (2, 2), (3, 3), (4, 4), (5, 4), (5, 5), (6, 4), (6, 5), (6, 6)}
    assert [b.M for b in kr500.inertia] == [558.0, 485.0, 311.0, 86.0, 48.0, 7.0 + 390.0]  # the spindle on body 6
    assert [(p.frame, p.mass) for p in kr500.payloads] == [(6, 390.0)]
    assert kr500.drives.cascade_poles == (-10.0, -24 + 24.5j, -24 - 24.5j)
    assert kr500.drives.stiffness == (2.3e6, 8.6e6, 2.8e6, 3.0e6, 0.2e6, 0.9e6)
    assert 2 in kr500.joint_torques


def test_the_bare_kr500_is_the_bundled_one_without_its_spindle(robots):
    """kr500_2mt_bare.yaml is kr500_2mt.yaml without the payload section and with the default
    cascade poles: the two files agree on every other value (so that one cannot drift from the other)."""
    bare = robots["kr500_2mt_bare"]
    assert not bare.payloads and [b.M for b in bare.inertia] == [558.0, 485.0, 311.0, 86.0, 48.0, 7.0]
    assert bare.drives.cascade_poles == (-15.0, -50.0, -80.0)
    texts = {name: yaml.safe_load(bundled_robot_path(name).read_text()) for name in ("kr500_2mt", "kr500_2mt_bare")}
    with_spindle, alone = texts["kr500_2mt"], texts["kr500_2mt_bare"]
    assert with_spindle.pop("payload")["mass"] == 390.0 and "payload" not in alone
    assert with_spindle["drives"].pop("cascade_poles") == [-10, "-24+24.5j", "-24-24.5j"]
    assert (with_spindle.pop("name"), alone.pop("name")) == ("kr500_2mt", "kr500_2mt_bare")
    assert with_spindle == alone


def test_expressions_are_exact_and_geometry_may_reference_geometry():
    data = copy.deepcopy(KR500)
    data["geometry"]["L5tz"] = "L5 + Ltz"
    data["frames"][6]["r"] = "-(L5tz - L5)"
    robot = parse_robot(yaml.safe_dump(data))
    assert robot.geometry["L5tz"] == pytest.approx(0.677)
    assert robot.frame(7).r_value == pytest.approx(-0.387)
    assert str(robot.frame(3).theta) == "q3 + pi/2"


def test_info_works_from_any_directory_without_robot(tmp_path):
    exe = Path(sys.executable).with_name("fswgen")
    result = subprocess.run(
        [str(exe), "info"], cwd=tmp_path, capture_output=True, text=True, env={**os.environ}, check=False
    )
    assert result.returncode == 0, result.stderr
    assert "robot kr500_2mt" in result.stdout and "frames (modified DH" in result.stdout


def test_fk_and_ik_commands(capsys):
    code, out, _ = run_cli(["fk", "--q", "0,0,0,0,0,0", "--frame", "6", "--json"], capsys)
    assert code == 0
    data = yaml.safe_load(out)
    assert data["position"] == pytest.approx([3.115, 0.0, 0.99], abs=1e-12)
    code, out, _ = run_cli(["fk", "--q", "10,-80,95,20,35,-40", "--deg", "--json"], capsys)
    pose = yaml.safe_load(out)
    values = ",".join(repr(v) for v in pose["position"] + pose["angles"])
    code, out, _ = run_cli(["ik", "--pose", values, "--deg", "--near", "0,-90,90,0,0,0", "--json"], capsys)
    assert code == 0
    assert yaml.safe_load(out)["q"] == pytest.approx([10, -80, 95, 20, 35, -40], abs=1e-7)


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["fk", "--q", "1,2"], "--q: expected 6 values, got 2"),
        (["fk", "--q", "1,2,x,4,5,6"], "--q: 'x' is not a number"),
        (["fk", "--q", "0,0,0,0,0,0", "--frame", "12"], "frame 12 does not exist"),
        (["ik", "--pose", "9,0,0,0,0,0"], "not reachable"),
        (["fk", "--bogus"], "No such option"),
    ],
)
def test_cli_input_errors_are_one_line(capsys, args, words):
    code, _, err = run_cli(args, capsys)
    assert code == 2 and words in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow  # derives the PUMA twice
def test_float_angles_that_are_multiples_of_pi_over_12_are_read_exactly():
    """alpha: 1.5707963267948966 (as URDF and DH tools write pi/2) is read as pi/2, with a note:
    the frames and the derived model equal those of the symbolic file; other decimals are kept."""
    import sympy as sp

    from fswgen.dynamics.model import derive_model

    text = bundled_robot_path("puma560").read_text()
    floats = text.replace("alpha: -pi/2", "alpha: -1.5707963267948966").replace(
        "alpha: pi/2", "alpha: 1.5707963267948966"
    )
    assert floats != text
    exact, snapped = parse_robot(text, "puma.yaml"), parse_robot(floats, "puma_floats.yaml")
    assert [f.alpha for f in snapped.frames] == [f.alpha for f in exact.frames]
    assert any(f.alpha == -sp.pi / 2 for f in snapped.frames)
    notes = [w for w in snapped.warnings if "note: read" in w]
    assert notes and all("1.5707963267948966 as" in w for w in notes)
    a, b = derive_model(exact), derive_model(snapped)
    assert {k: c.compressed for k, c in a.components.items()} == {k: c.compressed for k, c in b.components.items()}
    near = parse_robot(text.replace("alpha: pi/2", "alpha: 1.5708", 1), "puma_rounded.yaml")
    assert sp.Rational("1.5708") in [f.alpha for f in near.frames]  # not within 1e-12: taken literally
    rounded = [w for w in near.warnings if "from multiples of pi/12, kept as written" in w]
    j = next(k for k, f in enumerate(near.frames) if f.alpha == sp.Rational("1.5708"))
    assert len(rounded) == 1 and f"frames[{j}].alpha 1.5708: up to 3.7e-06 rad" in rounded[0], near.warnings
    assert not [w for w in exact.warnings + snapped.warnings if "kept as written" in w]


def test_info_prints_a_robot_files_numbers_as_the_decimals_it_holds():
    """The parser keeps 0.0823 exactly (823/10000); `info` prints it as 0.0823, names and multiples
    of pi as written, and an offset such as q2 - 1.5708751194981498 with its decimal."""
    import sympy as sp

    from fswgen.robot.summary import expression_text

    for text, shown in [
        ("823/10000", "0.0823"),
        ("-pi/2", "-pi/2"),
        ("2*pi/3", "2*pi/3"),
        ("-Ltz", "-Ltz"),
        ("q2 - 7854375597490749/5000000000000000", "q2 - 1.5708751194981498"),
        ("3", "3"),
    ]:
        assert expression_text(sp.sympify(text)) == shown
        if "q2" not in text and "L" not in text:
            assert float(sp.sympify(shown)) == float(sp.sympify(text))  # the decimal is the same number
