"""`fswgen derive` and `fswgen info --base`: outputs, the cache, determinism."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from support import files_below

from fswgen.cli import main
from fswgen.errors import FswgenError
from fswgen.robot import load_robot
from fswgen.robot.robot_file import bundled_robot_path

SCARA = bundled_robot_path("scara_rrpr")


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """An empty working folder with a user model cache of its own (FSWGEN_CACHE=cache/)."""
    (tmp_path / "work").mkdir()
    monkeypatch.chdir(tmp_path / "work")
    monkeypatch.setenv("FSWGEN_CACHE", str(tmp_path / "cache"))
    return tmp_path / "work"


def cached_model(workdir: Path, robot_file: Path = SCARA) -> Path:
    """Where the commands keep the robot file's model.json by default."""
    digest = __import__("hashlib").sha256(robot_file.read_bytes()).hexdigest()[:12]
    return workdir.parent / "cache" / f"{load_robot(robot_file).name}-{digest}" / "model.json"


def test_derive_writes_model_json_and_reuses_it(workdir, capsys):
    code, out, _ = run(["derive", "-r", str(SCARA)], capsys)
    path = cached_model(workdir)
    assert code == 0 and "model derived" in out and path.exists()
    assert "total M: expanded" in out and "base parameters: 10" in out
    data = json.loads(path.read_text())
    assert data["format"] == "fswgen-model/1"
    assert data["robot"]["name"] == "scara_rrpr" and len(data["robot"]["sha256"]) == 64
    assert set(data["components"]) == {f"M{i}{j}" for i in range(1, 5) for j in range(1, i + 1)} | {
        f"{c}{i}" for c in "HG" for i in range(1, 5)
    }
    first = path.read_bytes()
    mtime = path.stat().st_mtime_ns
    code, out, _ = run(["derive", "-r", str(SCARA)], capsys)
    assert code == 0 and "read from cache" in out and path.stat().st_mtime_ns == mtime
    code, out, _ = run(["derive", "-r", str(SCARA), "--force", "--json", "copy.json"], capsys)
    assert code == 0 and "model derived" in out
    assert path.read_bytes() == first  # same input, same bytes
    assert (workdir / "copy.json").read_bytes() == first
    assert not [p for p in path.parent.iterdir() if p.name.startswith(".")]  # no temporary left
    assert oct(path.stat().st_mode & 0o777) == oct(0o666 & ~_umask())


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_a_changed_robot_file_is_derived_again(workdir, capsys):
    robot = workdir / "scara.yaml"
    robot.write_text(SCARA.read_text())
    run(["derive", "-r", str(robot), "--model-dir", "out"], capsys)
    robot.write_text(SCARA.read_text().replace("A2: 0.40", "A2: 0.42"))
    code, out, _ = run(["derive", "-r", str(robot), "--model-dir", "out"], capsys)
    assert code == 0 and "model derived" in out
    data = json.loads((workdir / "out" / "model.json").read_text())
    assert data["parameters"]["geometry"]["A2"] == 0.42


def test_a_corrupt_cache_is_replaced(workdir, capsys):
    path = cached_model(workdir)
    path.parent.mkdir(parents=True)
    path.write_text("{not json")
    code, out, _ = run(["derive", "-r", str(SCARA)], capsys)
    assert code == 0 and "model derived" in out
    json.loads(path.read_text())


def test_info_base_lists_expressions_and_values(workdir, capsys):
    code, out, _ = run(["info", "-r", str(SCARA), "--base"], capsys)
    assert code == 0
    assert "base parameters (10" in out
    line = next(line for line in out.splitlines() if line.startswith("ZZ2R"))
    assert "2*A2*MX3 + ZZ2 + ZZ3" in line and "1.39" in line
    code, out, _ = run(["info", "-r", str(SCARA), "--base", "--json"], capsys)
    names = [p["name"] for p in json.loads(out)["base_parameters"]]
    assert names[:3] == ["ZZ1R", "ZZ2R", "MX2R"]


def test_unwritable_output_is_a_one_line_error(workdir, capsys):
    blocker = workdir / "blocker"
    blocker.write_text("a file, not a folder")
    code, _, err = run(["derive", "-r", str(SCARA), "--model-dir", str(blocker / "sub")], capsys)
    assert code == 2 and err.startswith("fswgen: error: ") and len(err.strip().splitlines()) == 1
    assert Path(blocker).read_text() == "a file, not a folder"


def test_long_commands_say_what_they_do_unless_quiet(workdir, capsys):
    """Off a terminal, a long command writes one plain line per stage on stderr (no bar, no stray
    label); --quiet silences them; stdout keeps only the results."""
    code, out, err = run(["emit", "-r", str(SCARA), "--lang", "c", "--out", "o"], capsys)
    assert code == 0 and out.startswith("wrote ")
    stages = err.splitlines()
    assert stages[0].startswith("fswgen: deriving the symbolic model of scara_rrpr")
    assert stages[1:5] == [
        "fswgen: Newton-Euler at zero joint rates in the exact polynomial ring (4 joints): M and G",
        "fswgen: harmonic form of M and G: 14 components (54 expanded terms)",
        "fswgen: base parameters (exact elimination of the regressor's columns)",
        "fswgen: H = C(q, qd) qd + G by the Lagrange equations (Christoffel symbols of M)",
    ]
    assert stages[5] == "fswgen: simplifying over the joint limits (kt 0.05, kp 0.01)"
    assert stages[6] == "fswgen: emitting c" and len(stages) == 7
    code, out, err = run(["emit", "-r", str(SCARA), "--lang", "c", "--out", "o", "--quiet"], capsys)
    assert code == 0 and err == "" and out.startswith("wrote ")
    code, _, err = run(["simplify", "-r", str(SCARA), "--out", "o", "--points", "500"], capsys)
    assert code == 0 and err.splitlines() == ["fswgen: simplifying (steps 1-3), then the errors on 500 random states"]


def test_the_model_cache_is_the_users_not_the_working_folder(workdir, capsys):
    """Without --model-dir the model goes to the robot file's folder of the user cache (here the
    test's FSWGEN_CACHE), and the working folder gets only what the user asked for; the old
    --out spelling of derive, info and check still names the model folder, with a warning."""
    code, out, _ = run(["simplify", "-r", str(SCARA), "--points", "500", "--quiet"], capsys)
    assert code == 0 and files_below(workdir) == set()
    assert cached_model(workdir).is_file()
    code, out, _ = run(["simplify", "-r", str(SCARA), "--points", "500", "--quiet", "--out", "kept"], capsys)
    assert files_below(workdir) == {Path("kept/simplified.json")} and "simplified model: kept/simplified.json" in out
    code, out, err = run(["derive", "-r", str(SCARA), "--out", "old", "--quiet"], capsys)
    assert code == 0 and "deprecated" in err and (workdir / "old" / "model.json").is_file()


def test_json_is_one_convention_file_or_stdout(workdir, capsys):
    """``--json FILE`` writes the JSON and keeps the text on stdout; ``--json`` alone or ``--json -``
    puts only the JSON on stdout (the text goes to stderr), on every command that has one."""
    for args in (["fk", "--q", "0,0,0,0", "-r", str(SCARA)], ["info", "-r", str(SCARA)]):
        code, out, _ = run([*args, "--json", "pose.json"], capsys)
        assert code == 0 and "pose.json" in out and not out.lstrip().startswith("{")
        from_file = json.loads(Path("pose.json").read_text(encoding="utf-8"))
        for spelling in (["--json"], ["--json", "-"]):
            code, out, _ = run([*args, *spelling], capsys)
            assert code == 0 and json.loads(out) == from_file
    code, out, err = run(["simplify", "-r", str(SCARA), "--points", "200", "--json", "-"], capsys)
    assert code == 0
    report = json.loads(out)  # nothing but the JSON on stdout
    assert report["format"] == "fswgen-report/1" and "global" in err
    assert sorted(p.name for p in workdir.iterdir()) == ["pose.json"]


def test_derive_stops_with_a_message_over_max_terms(workdir, capsys):
    """A derivation whose M and H expand to more than --max-terms (the totals of derive's own
    table) stops before the harmonic form of H with one line and writes nothing. The KR500: its M
    and H are 7x its M and G, which pass the first check (a fifth of the limit)."""
    kr500 = bundled_robot_path("kr500_2mt")
    code, out, _ = run(["derive", "-r", str(kr500), "--model-dir", "kept"], capsys)
    totals = dict(re.findall(r"total ([MH]): expanded (\d+)", out))
    size = int(totals["M"]) + int(totals["H"])
    code, _, err = run(["derive", "-r", str(kr500), "--max-terms", str(size - 1)], capsys)
    assert code == 2 and err.strip().splitlines()[-1].startswith("fswgen: error: ")
    assert f"expands to {size} terms, over the limit of {size - 1}" in err
    assert "H = C(q, qd) qd + G" not in err and not cached_model(workdir, kr500).exists()
    code, _, err = run(["derive", "-r", str(kr500), "--max-terms", str(size)], capsys)
    assert code == 0 and cached_model(workdir, kr500).is_file()


def test_a_model_whose_m_and_g_are_too_large_stops_before_the_harmonic_stage():
    """M and G over a fifth of max_terms stop the derivation right after Newton-Euler, naming the
    constant angles that multiply the terms and the importer's option; at the limit it derives."""
    from fswgen.dynamics.model import INERTIA_SHARE, derive_model

    robot = load_robot(Path(__file__).parent / "data" / "oblique_arm.yaml")
    stages: list[str] = []
    model = derive_model(robot, progress=stages.append)
    size = int(stages[1].split("(")[1].split()[0])  # "harmonic form of M and G: … (N expanded terms)"
    assert size == sum(c.expanded for name, c in model.components.items() if name.startswith("M")) + sum(
        c.expanded for name, c in model.components.items() if name.startswith("G")
    )
    stages.clear()
    with pytest.raises(FswgenError) as exc:
        derive_model(robot, progress=stages.append, max_terms=INERTIA_SHARE * size - 1)
    text = str(exc.value)
    assert f"M and G alone expand to {size} terms, over 1/{INERTIA_SHARE} of the limit" in text
    assert "(alpha2, alpha3, theta2)" in text and "--snap-angles" in text and "\n" not in text
    assert len(stages) == 1 and stages[0].startswith("Newton-Euler")  # the harmonic stage not begun
    whole = sum(c.expanded for name, c in model.components.items() if not name.startswith("G"))  # M and H
    derive_model(robot, max_terms=max(INERTIA_SHARE * size, whole))


def test_a_derivation_counts_the_joints_of_h_as_steps(workdir, capsys):
    """The Lagrange stage, the longest for a 7-9 axis arm, is reported as one step per joint (a bar
    with an estimate of the time left on a terminal, one line otherwise)."""
    code, _, err = run(["derive", "-r", str(SCARA.parent / "kr500_2mt.yaml")], capsys)
    assert code == 0
    line = next(x for x in err.splitlines() if "Lagrange equations" in x)
    assert line.endswith("(6 steps)")


@pytest.mark.slow  # derives in fresh processes
@pytest.mark.parametrize("ground_types", ["gmpy", "python"])
def test_model_json_does_not_depend_on_sympys_rational_arithmetic(tmp_path, ground_types):
    """Same input, same bytes: the KR500's model.json derived in a fresh process with sympy's
    rationals from gmpy2 or from pure Python (sympy picks python-flint by itself when a user has it
    installed) equals the committed one byte for byte: no ordering or printing may follow the
    number type's hash or repr."""
    repo = Path(__file__).resolve().parents[1]
    env = {**os.environ, "SYMPY_GROUND_TYPES": ground_types, "FSWGEN_CACHE": str(tmp_path / "cache")}
    probe = "from sympy.external.gmpy import GROUND_TYPES; print(GROUND_TYPES)"
    used = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True)
    assert used.stdout.strip() == ground_types
    exe = Path(sys.executable).with_name("fswgen")
    subprocess.run(
        [str(exe), "derive", "--quiet", "--model-dir", str(tmp_path / "m")], env=env, check=True, capture_output=True
    )
    committed = repo / "generated" / "kr500_2mt" / "model.json"
    assert (tmp_path / "m" / "model.json").read_bytes() == committed.read_bytes()
