"""simplify / pareto / trajectory commands: files written, deterministic bytes, bad input."""

from __future__ import annotations

import csv

import pytest

from fswgen.cli import main
from fswgen.robot.robot_file import bundled_robot_path

SCARA = str(bundled_robot_path("scara_rrpr"))


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_trajectory_then_simplify_with_plots(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, _ = run(["trajectory", "identification", "-r", SCARA, "--out", "ident.csv", "--duration", "3"], capsys)
    assert code == 0 and "251 samples" in out
    rows = list(csv.reader((tmp_path / "ident.csv").open()))
    assert rows[0][:2] == ["t", "q1"] and len(rows) == 252
    args = [
        "simplify",
        "-r",
        SCARA,
        "--trajectory",
        "ident.csv",
        "--points",
        "1000",
        "--plots",
        "plots",
        "--quiet",
        "--histogram",
        "M11",
    ]
    code, out, _ = run(args, capsys)
    assert code == 0 and "along ident.csv" in out
    first = {p.name: p.read_bytes() for p in (tmp_path / "plots").iterdir()}
    assert set(first) == {"histogram_M11.png", "ident_M.png", "ident_T.png"}
    assert all(data.startswith(b"\x89PNG") for data in first.values())
    run(args, capsys)
    assert {p.name: p.read_bytes() for p in (tmp_path / "plots").iterdir()} == first


def test_pareto_writes_csv_and_png(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _out, _ = run(
        ["pareto", "-r", SCARA, "--kt", "0,0.05,0.2", "--kp", "0", "--points", "1000", "--out", "par", "--quiet"],
        capsys,
    )
    assert code == 0
    rows = list(csv.DictReader((tmp_path / "par" / "pareto.csv").open()))
    assert [float(r["kt"]) for r in rows] == [0.0, 0.05, 0.2]
    terms = [int(r["terms_M"]) + int(r["terms_H"]) for r in rows]
    assert terms == sorted(terms, reverse=True)
    assert float(rows[0]["rms_M"]) < 1e-12
    assert (tmp_path / "par" / "pareto.png").read_bytes().startswith(b"\x89PNG")


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["simplify", "-r", SCARA, "--kt", "-1"], "--kt: must be a non-negative number"),
        (["simplify", "-r", SCARA, "--trajectory", "missing.csv"], "missing.csv: no such file"),
        (
            ["simplify", "-r", SCARA, "--histogram", "M99", "--plots", "p", "--points", "10"],
            "--histogram: no component",
        ),
        (["pareto", "-r", SCARA, "--kt", "0,x", "--out", "p"], "--kt: 'x' is not a number"),
        (["trajectory", "linear", "-r", SCARA, "--out", "x.csv", "--start", "1,2"], "--start: expected 3 values"),
    ],
)
def test_bad_input_is_one_line(tmp_path, capsys, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    code, _, err = run([*args, "--quiet"] if args[0] != "trajectory" else args, capsys)
    assert code == 2 and words in err and len(err.strip().splitlines()) == 1, err


def test_form_harmonic_and_a_foreign_recursive_form(tmp_path, capsys, monkeypatch):
    """--form harmonic: the report names the harmonic sums and its errors are theirs (step 4's
    differ); a simplified.json whose recursive form was made on another graph is a
    one-line error naming the field."""
    import json

    from fswgen.dynamics.cache import model_for
    from fswgen.robot import load_robot
    from fswgen.simplify.accuracy import ModelPair
    from fswgen.simplify.box import box_from_limits
    from fswgen.simplify.steps import Settings, simplify

    monkeypatch.chdir(tmp_path)
    puma = SCARA
    reports = {}
    for form in ("auto", "harmonic"):
        args = ["simplify", "-r", puma, "--form", form, "--points", "2000", "--json", f"{form}.json"]
        code, _, _ = run([*args, "--out", form, "--quiet", "--model-dir", "m"], capsys)
        assert code == 0
        reports[form] = json.loads((tmp_path / f"{form}.json").read_text())
    assert reports["harmonic"]["code_forms"] == {key: {"form": "harmonic"} for key in ("Ms", "Hs", "Ts")}
    recursive = [k[0] for k, v in reports["auto"]["code_forms"].items() if v["form"] == "recursive"]
    assert recursive  # step 4 chose at least one form on the SCARA
    model = model_for(load_robot(puma), tmp_path / "m")[0]
    states = box_from_limits(model.robot).sample(2000, 0)
    harmonic = ModelPair(simplify(model, box_from_limits(model.robot), Settings(form="harmonic"))).errors(*states)
    assert reports["harmonic"]["global_rms_error"] == pytest.approx(harmonic.global_rms, rel=1e-12)
    key = recursive[0]
    assert reports["auto"]["global_rms_error"][key] != pytest.approx(harmonic.global_rms[key], rel=1e-6)
    data = json.loads((tmp_path / "auto" / "simplified.json").read_text())
    data["recursive_forms"][key]["ops"] += 1
    (tmp_path / "foreign.json").write_text(json.dumps(data))
    code, _, err = run(["emit", "-r", puma, "--from", "foreign.json", "--out", "code", "--model-dir", "m"], capsys)
    assert code == 2 and err.count("\n") == 1
    assert f"foreign.json: recursive_forms.{key}: made on another graph" in err
