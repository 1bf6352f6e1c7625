"""`fswgen derive` and `fswgen info --base`: outputs, the cache, determinism."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from fswgen.cli import main
from fswgen.robot.robot_file import bundled_robot_path

SCARA = bundled_robot_path("scara_rrpr")


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_derive_writes_model_json_and_reuses_it(workdir, capsys):
    code, out, _ = run(["derive", "-r", str(SCARA)], capsys)
    path = workdir / "generated" / "scara_rrpr" / "model.json"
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
    run(["derive", "-r", str(robot), "--out", "out"], capsys)
    robot.write_text(SCARA.read_text().replace("A2: 0.40", "A2: 0.42"))
    code, out, _ = run(["derive", "-r", str(robot), "--out", "out"], capsys)
    assert code == 0 and "model derived" in out
    data = json.loads((workdir / "out" / "model.json").read_text())
    assert data["parameters"]["geometry"]["A2"] == 0.42


def test_a_corrupt_cache_is_replaced(workdir, capsys):
    out_dir = workdir / "generated" / "scara_rrpr"
    out_dir.mkdir(parents=True)
    (out_dir / "model.json").write_text("{not json")
    code, out, _ = run(["derive", "-r", str(SCARA)], capsys)
    assert code == 0 and "model derived" in out
    json.loads((out_dir / "model.json").read_text())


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
    code, _, err = run(["derive", "-r", str(SCARA), "--out", str(blocker / "sub")], capsys)
    assert code == 2 and err.startswith("fswgen: error: ") and len(err.strip().splitlines()) == 1
    assert Path(blocker).read_text() == "a file, not a folder"


def test_long_commands_say_what_they_do_unless_quiet(workdir, capsys):
    """Off a terminal, a long command writes one plain line per stage on stderr (no bar, no stray
    label); --quiet silences them; stdout keeps only the results."""
    code, out, err = run(["emit", "-r", str(SCARA), "--lang", "c", "--out", "o"], capsys)
    assert code == 0 and out.startswith("wrote ")
    stages = err.splitlines()
    assert stages[0].startswith("fswgen: deriving the symbolic model of scara_rrpr")
    assert stages[1] == "fswgen: simplifying over the joint limits (kt 0.05, kp 0.01)"
    assert stages[2] == "fswgen: emitting c" and len(stages) == 3
    code, out, err = run(["emit", "-r", str(SCARA), "--lang", "c", "--out", "o", "--quiet"], capsys)
    assert code == 0 and err == "" and out.startswith("wrote ")
    code, _, err = run(["simplify", "-r", str(SCARA), "--out", "o", "--points", "500"], capsys)
    assert code == 0 and err.splitlines() == [
        "fswgen: simplifying (steps 1-3), then the errors on 500 random states (2 steps)"
    ]
