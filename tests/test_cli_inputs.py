"""Bad input on the command line: one-line errors, exit code 2, no traceback and nothing written
(the cases a new user met, issue 18); and inputs that must be accepted."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from support import files_below

from fswgen.cli import main
from fswgen.robot.robot_file import bundled_robot_path

PUMA = str(bundled_robot_path("puma560"))
PROCESS = str(bundled_robot_path("kr500_2mt").parent / "processes" / "al6082_nonlinear.yaml")


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in args])
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def one_line_error(code: int, err: str, words: str) -> bool:
    lines = [line for line in err.splitlines() if not line.startswith("warning: ")]
    return code == 2 and len(lines) == 1 and lines[0].startswith("fswgen: error: ") and words in lines[0]


@pytest.fixture
def work(tmp_path, monkeypatch):
    """An empty working folder (outputs default to generated/<robot>/ below it)."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_simulate_a_robot_without_drives_fails_before_any_work(work, capsys):
    code, _, _ = run(["trajectory", "identification", "-r", PUMA, "--duration", "0.5", "--out", "p.csv"], capsys)
    assert code == 0
    before = files_below(work)
    for observer in ("simplified", "full", "none"):
        args = ["simulate", "-r", PUMA, "--trajectory", "p.csv", "--out", "log.csv", "--observer", observer]
        code, _, err = run(args, capsys)
        assert one_line_error(code, err, "drives: the FSW cell needs"), err
        assert "simulate --rigid" in err
        assert files_below(work) == before  # no cell module, no model.json, no log


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["design-force", "--fz", "-9000"], "'--fz': -9000.0 is not in the range x>0"),
        (["design-force", "--fz", "0"], "is not in the range x>0"),
        (["design-force", "--fz", "nan"], "'nan' is not a finite number"),
        (["design-force", "--delay", "inf"], "'inf' is not a finite number"),
        (["simulate", "--trajectory", "t.csv", "--out", "l.csv", "--fz", "nan"], "'nan' is not a finite number"),
        (["simulate", "--trajectory", "t.csv", "--out", "l.csv", "--fz", "-9000"], "is not in the range x>0"),
        (["simulate", "--trajectory", "t.csv", "--out", "l.csv", "--fz-initial", "-100"], "is not in the range x>=0"),
        (["simulate", "--trajectory", "t.csv", "--out", "l.csv", "--current-noise", "nan"], "not a finite number"),
        (["filter", "log.csv", "--out", "f.csv", "--rpm", "0"], "'--rpm': 0.0 is not in the range x>0"),
        (["filter", "log.csv", "--out", "f.csv", "--median", "0"], "'--median'"),
        (["simplify", "--margin", "nan"], "not a finite number"),
        (["trajectory", "linear", "--out", "x.csv", "--speed", "infmm/s"], "not a positive finite speed"),
        (["trajectory", "identification", "--out", "x.csv", "--speed", "100", "--radius", "3"], "--radius, --speed do"),
        (["trajectory", "circular", "--out", "x.csv", "--start", "1,2,3"], "--start does not apply"),
        (["simplify", "--histogram", "M99", "--json", "r.json"], "--histogram: no component 'M99'"),
    ],
)
def test_options_are_checked_before_any_work(work, capsys, args, words):
    code, _, err = run(args, capsys)
    assert one_line_error(code, err, words), err
    assert files_below(work) == set()


def _wrench_table(folder: Path, rows: str) -> Path:
    path = folder / "w.csv"
    path.write_bytes(("t,Fx,Fy,Fz,Cx,Cy,Cz\n" + rows).encode("latin-1"))
    return path


@pytest.mark.parametrize(
    ("rows", "words"),
    [
        ("0,0,0,9000,0,0\n", "line 2: expected 7 values, got 6"),
        ("0,0,0,nan,0,0,0\n", "line 2: column Fz: non-finite value"),
        ("0,0,0,9000,0,0,0\n0,0,0,9000,0,0,0\n", "column t: time must increase"),
        ("0,0,0,90\xe900,0,0,0\n", "not UTF-8 text"),
    ],
)
def test_wrench_tables_are_read_by_the_shared_reader(work, capsys, rows, words):
    from fswgen.sim.wrench import parse_wrench

    with pytest.raises(Exception) as exc:
        parse_wrench(str(_wrench_table(work, rows)))
    assert words in str(exc.value) and "w.csv" in str(exc.value)


def test_a_wrench_table_that_is_a_folder(work):
    from fswgen.errors import FswgenError
    from fswgen.sim.wrench import parse_wrench

    (work / "w.csv").mkdir()
    with pytest.raises(FswgenError, match="is a directory"):
        parse_wrench("w.csv")


def test_filter_refuses_to_overwrite_its_input(work, capsys):
    log = work / "log.csv"
    log.write_text("t,Fzm\n" + "".join(f"{0.012 * k},{k % 7}\n" for k in range(40)))
    before = log.read_bytes()
    code, _, err = run(["filter", "log.csv", "--out", "./log.csv"], capsys)
    assert one_line_error(code, err, "--out: log.csv is the input log"), err
    assert log.read_bytes() == before


def test_tables_with_a_bom_and_nan_in_ignored_columns_are_read(work):
    """Excel writes a UTF-8 BOM; a robot log may carry NaN in columns identification does not read."""
    from fswgen.fsw.robot_log import read_robot_log
    from fswgen.io.tables import read_table

    (work / "bom.csv").write_bytes(b"\xef\xbb\xbft,x\n0,1\n")
    header, table = read_table(work / "bom.csv")
    assert header == ["t", "x"] and table.tolist() == [[0.0, 1.0]]
    columns = ["t"] + [f"thetal{j}" for j in range(1, 7)] + [f"I{j}" for j in range(1, 7)] + ["Fzm", "note"]
    rows = [[0.012 * k] + [0.0] * 13 + [float("nan")] for k in range(30)]
    (work / "log.csv").write_text(",".join(columns) + "\n" + "".join(",".join(map(str, r)) + "\n" for r in rows))
    log = read_robot_log(work / "log.csv", 6)
    assert log.t.size == 30 and np.isnan(log.columns["note"]).all()
    rows[3][5] = float("nan")  # a column it reads: still refused
    (work / "log.csv").write_text(",".join(columns) + "\n" + "".join(",".join(map(str, r)) + "\n" for r in rows))
    with pytest.raises(Exception, match="line 5: column thetal5: non-finite value"):
        read_robot_log(work / "log.csv", 6)


def test_fk_prints_no_negative_zero_and_ik_counts_in_the_singular(capsys):
    code, out, _ = run(["fk", "--q", "0,0,0,0,0,0", "--frame", "3"], capsys)  # printed -0.000 before
    assert code == 0 and "-0.000" not in out
    code, _, err = run(["ik", "--pose", "2.0,0,0.9,180,0,0", "--deg", "--method", "numeric"], capsys)
    assert one_line_error(code, err, "reachable only outside the joint limits (1 solution, none inside)"), err


def test_static_identification_plots_are_written(work, capsys):
    """identify --model static --plots writes a measured-against-fitted figure per force column."""
    rows = []
    for dp in (2.0, 3.0, 4.0):
        for v in (5.0, 6.67, 8.0):
            for rpm in (900.0, 1100.0, 1300.0):
                fz = 131.0 * dp**2.207 * v**0.097 * rpm**-0.23 * (1 + 0.01 * np.sin(dp + v + rpm))
                rows.append(f"{dp},{v},{rpm},{fz},{0.3 * fz}")
    (work / "tests.csv").write_text("dp,v,rpm,Fz,Fx\n" + "\n".join(rows) + "\n")
    code, out, _ = run(["identify", "tests.csv", "--model", "static", "--plots", "p"], capsys)
    assert code == 0 and "plots: p/static_Fx.png, p/static_Fz.png" in out
    assert all((work / "p" / f).read_bytes().startswith(b"\x89PNG") for f in ("static_Fz.png", "static_Fx.png"))


def test_an_unreachable_seam_says_when_and_where(work, capsys):
    code, _, err = run(
        ["trajectory", "linear", "--start", "3.5,0,0.9", "--duration", "0.5", "--out", "x.csv", "--quiet"], capsys
    )
    assert one_line_error(
        code, err, "linear: at t = 0.000 s, tool at [3.5000, 0.0000, 0.9000] m: the pose is not reachable"
    )
    assert files_below(work) == set()


def test_a_robot_files_warnings_are_shown_once_per_cache(work, capsys, monkeypatch):
    """The PUMA's inconsistent-inertia warnings: on the first command with a fresh user cache, not
    on the next ones; info shows them every time."""
    monkeypatch.setenv("FSWGEN_CACHE", str(work / "cache"))
    args = ["fk", "-r", PUMA, "--q", "0,0,0,0,0,0"]
    _, _, first = run(args, capsys)
    _, _, second = run(args, capsys)
    assert "warning:" in first and "triangle inequality" in first and second == ""
    _, _, again = run(["info", "-r", PUMA], capsys)
    assert "triangle inequality" in again


def test_old_option_spellings_still_work_with_a_warning(work, capsys):
    """design-force --emit is now --out (as in emit): the old spelling warns and is used."""
    code, _, err = run(["design-force", "-r", PUMA, "--emit", "code"], capsys)
    lines = [line for line in err.splitlines() if "triangle inequality" not in line and "first moment" not in line]
    assert lines[0] == "warning: design-force --emit is deprecated: use --out (the folder of the code, as in emit)"
    assert one_line_error(code, "\n".join(lines[1:]), "drives: the force-loop design needs the flexible joints")


def test_trajectory_orientation_direction_and_speed_units(tmp_path, capsys, monkeypatch):
    """A tilted tool along a diagonal seam on the PUMA: every sample's tool pose (the DGM, checked
    against Pinocchio elsewhere) has the asked orientation, and the tip moves along the asked
    direction at the asked speed, whatever unit it was written in."""
    from fswgen.kinematics.trajectory import read_trajectory
    from fswgen.kinematics.transforms import frame_transform, rotation_xyz_fixed
    from fswgen.robot import load_robot

    monkeypatch.chdir(tmp_path)
    puma = load_robot(PUMA)
    common = ["trajectory", "linear", "-r", PUMA, "--start", "0.45,0.15,0.1", "--duration", "1.2", "--ramp", "0"]
    common.append("--quiet")
    tilt = ["--orientation", "180,20,0", "--deg", "--direction", "1,1,0"]
    for name, speed in (("a.csv", "6mm/s"), ("b.csv", "360mm/min"), ("c.csv", "0.006m/s")):
        code, _, err = run([*common, *tilt, "--speed", speed, "--out", name], capsys)
        assert code == 0, err
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes() == (tmp_path / "c.csv").read_bytes()
    traj = read_trajectory(tmp_path / "a.csv", puma.n)
    T = frame_transform(puma, traj.q)
    R = rotation_xyz_fixed(np.radians([180.0, 20.0, 0.0]))
    np.testing.assert_allclose(T[:, :3, :3], np.broadcast_to(R, T[:, :3, :3].shape), atol=1e-9)
    expected = np.array([0.45, 0.15, 0.1]) + np.outer(traj.t, 0.006 * np.array([1.0, 1.0, 0.0]) / np.sqrt(2))
    np.testing.assert_allclose(T[:, :3, 3], expected, atol=1e-9)
    code, _, err = run([*common, *tilt, "--speed", "360", "--out", "d.csv"], capsys)  # old spelling
    assert code == 0 and "deprecated mm/min spelling" in err
    code, _, err = run([*common, "--speed", "fast", "--out", "e.csv"], capsys)
    assert code == 2 and "not a speed" in err and not (tmp_path / "e.csv").exists()
    code, _, err = run(
        [*common, "--orientation", "180,20,0", "--deg", "--direction", "0,0,0", "--out", "e.csv"], capsys
    )
    assert code == 2 and "is not a direction" in err and not (tmp_path / "e.csv").exists()


def test_cascade_poles_from_the_robot_file_and_the_command_line(work, capsys):
    """drives.cascade_poles sets the simulated cabinet's poles; --poles overrides them; poles without
    real gains (a triple pole, eq. 5.80) or positive ones are one-line errors before any work."""
    from fswgen.dynamics.model import derive_model
    from fswgen.dynamics.numeric import NumericModel
    from fswgen.errors import FswgenError
    from fswgen.robot import parse_robot
    from fswgen.robot.robot_file import bundled_robot_path
    from fswgen.sim.controller import CascadeController, gains_from_poles

    text = bundled_robot_path("kr500_2mt_bare").read_text(encoding="utf-8")
    assert "\ndrives:\n" in text
    tuned = parse_robot(text.replace("\ndrives:\n", "\ndrives:\n  cascade_poles: [-6, -20, -32]\n", 1), "tuned.yaml")
    assert tuned.drives.cascade_poles == (-6.0, -20.0, -32.0)
    controller = CascadeController(NumericModel(derive_model(tuned)))
    assert controller.gains == gains_from_poles((-6.0, -20.0, -32.0))
    pair = parse_robot(
        text.replace("\ndrives:\n", "\ndrives:\n  cascade_poles: [-4, -27+20j, -27-20j]\n", 1), "pair.yaml"
    )
    assert pair.drives.cascade_poles == (-4.0, -27 + 20j, -27 - 20j)
    with pytest.raises(FswgenError, match=r"drives.cascade_poles: a complex pole needs its conjugate"):
        parse_robot(text.replace("\ndrives:\n", "\ndrives:\n  cascade_poles: [-4, -27+20j, -5]\n", 1), "bad.yaml")
    with pytest.raises(FswgenError, match=r"drives.cascade_poles: the poles must be negative"):
        parse_robot(text.replace("\ndrives:\n", "\ndrives:\n  cascade_poles: [6, -20, -32]\n", 1), "bad.yaml")
    (work / "p.csv").write_text("t," + ",".join(f"q{j},qd{j},qdd{j}" for j in range(1, 7)) + "\n")
    for poles, words in (
        ("-10,-10,-10", "no real gains place them"),
        ("1,-2,-3", "three negative poles"),
        ("-4,-27+20j,-27+20j", "a complex pole needs its conjugate"),
    ):
        code, _, err = run(["simulate", "--trajectory", "p.csv", "--out", "log.csv", "--poles", poles], capsys)
        assert one_line_error(code, err, words), err
    code, _, err = run(
        ["simulate", "--rigid", "--trajectory", "p.csv", "--out", "x.csv", "--poles", "-5,-17,-27"], capsys
    )
    assert one_line_error(code, err, "--poles applies to the FSW cell"), err
    assert not (work / "log.csv").exists() and not (work / "x.csv").exists()


def test_compensation_bandwidth_needs_compensate(work, capsys):
    """--compensation-bandwidth filters the compensation: without --compensate it is a one-line error
    before any work, as is a negative bandwidth."""
    header = ["t"] + [f"{name}{j}" for name in ("q", "qd", "qdd") for j in range(1, 7)]
    (work / "p.csv").write_text(",".join(header) + "\n")  # never read: the options fail first
    code, _, err = run(
        ["simulate", "--trajectory", "p.csv", "--out", "log.csv", "--compensation-bandwidth", "10"], capsys
    )
    assert one_line_error(code, err, "--compensation-bandwidth applies only with --compensate"), err
    args = ["simulate", "--trajectory", "p.csv", "--out", "log.csv", "--compensate", "--compensation-bandwidth", "-1"]
    code, _, err = run(args, capsys)
    assert one_line_error(code, err, "--compensation-bandwidth"), err
    assert not (work / "log.csv").exists()


def test_linear_seam_with_velocity_ramps(tmp_path, capsys, monkeypatch):
    """--ramp 0.6: the tool starts and ends at rest, travels V (D - Tr) in all (the cosine ramps'
    closed form), and the joint rates are the derivatives of the joint positions."""
    from fswgen.kinematics.trajectory import read_trajectory
    from fswgen.kinematics.transforms import frame_transform
    from fswgen.robot import load_robot
    from fswgen.robot.robot_file import bundled_robot_path

    monkeypatch.chdir(tmp_path)
    code, _, err = run(
        ["trajectory", "linear", "--duration", "2.4", "--ramp", "0.6", "--out", "r.csv", "--quiet"], capsys
    )
    assert code == 0, err
    kr500 = load_robot(bundled_robot_path())
    traj = read_trajectory(tmp_path / "r.csv", 6)
    P = frame_transform(kr500, traj.q)[:, :3, 3]
    speed = 0.4 / 60
    assert P[0, 0] - P[-1, 0] == pytest.approx(speed * (2.4 - 0.6), abs=1e-9)  # along -x (IS1709J)
    np.testing.assert_allclose(P[:, 1:], np.broadcast_to(P[0, 1:], P[:, 1:].shape), atol=1e-9)
    assert np.abs(traj.qd[0]).max() < 1e-12 and np.abs(traj.qd[-1]).max() < 1e-12
    fd = (traj.q[2:] - traj.q[:-2]) / (2 * 0.012)
    assert np.max(np.abs(fd - traj.qd[1:-1])) < 2e-3 * np.abs(traj.qd).max()
    code, _, err = run(["trajectory", "linear", "--duration", "1.2", "--ramp", "0.7", "--out", "x.csv"], capsys)
    assert one_line_error(code, err, "--ramp: 0.7 s must be between 0 and half the duration")


def test_seams_default_to_the_thesis_tests_and_keep_the_front_ones(tmp_path, capsys, monkeypatch):
    """By default the linear seam is IS1709J (from (-0.14, -2.007, 0.942) m along -x, A1 moving);
    --seams front gives the earlier one (from (1.95, 0, 0.9) m along +x, q1 constant); a seam
    shorter than two default ramps gets ramps of half its duration."""
    from fswgen.kinematics.trajectory import read_trajectory
    from fswgen.kinematics.transforms import frame_transform
    from fswgen.robot import load_robot
    from fswgen.robot.robot_file import bundled_robot_path

    monkeypatch.chdir(tmp_path)
    kr500 = load_robot(bundled_robot_path())
    for name, extra in (("thesis.csv", []), ("front.csv", ["--seams", "front"])):
        code, _, err = run(["trajectory", "linear", "--duration", "0.6", *extra, "--out", name, "--quiet"], capsys)
        assert code == 0, err
    thesis = read_trajectory(tmp_path / "thesis.csv", 6)
    front = read_trajectory(tmp_path / "front.csv", 6)
    P, F = (frame_transform(kr500, t.q)[:, :3, 3] for t in (thesis, front))
    np.testing.assert_allclose(P[0], [-0.14, -2.007, 0.942], atol=1e-9)
    np.testing.assert_allclose(F[0], [1.95, 0.0, 0.9], atol=1e-9)
    assert P[-1, 0] < P[0, 0] and F[-1, 0] > F[0, 0]
    assert np.abs(thesis.qd[0]).max() < 1e-12 and np.abs(thesis.qd[-1]).max() < 1e-12  # 0.3 s ramps
    assert P[0, 0] - P[-1, 0] == pytest.approx(0.4 / 60 * (0.6 - 0.3), abs=1e-9)
    assert F[-1, 0] - F[0, 0] == pytest.approx(0.4 / 60 * 0.6, abs=1e-9)  # no ramps
    assert np.ptp(front.q[:, 0]) < 1e-15 and np.ptp(thesis.q[:, 0]) > 1e-5
