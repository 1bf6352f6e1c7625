"""Interval simplification: interval arithmetic, soundness, the steps, error analysis, budgets."""

from __future__ import annotations

import json

import mpmath
import numpy as np
import pytest
import sympy as sp
import yaml

from fswgen.cli import main
from fswgen.dynamics.numeric import NumericModel, arrays_of_terms, generator_values
from fswgen.kinematics.trajectory import Trajectory, read_trajectory, trajectory_csv
from fswgen.simplify import intervals as iv
from fswgen.simplify.accuracy import ModelPair
from fswgen.simplify.box import box_from_limits, box_from_trajectories
from fswgen.simplify.steps import Settings, UnitIntervals, _units_of, simplify, units_interval

# ---- intervals against mpmath.iv ------------------------------------------------------------


def _random_intervals(count: int, seed: int):
    rng = np.random.default_rng(seed)
    centre = rng.uniform(-20, 20, count)
    width = np.concatenate([rng.uniform(0, 0.5, count // 2), rng.uniform(0, 8, count - count // 2)])
    return centre - width / 2, centre + width / 2


@pytest.mark.parametrize("function", ["cos", "sin"])
def test_trig_ranges_enclose_and_match_mpmath(function):
    lo, hi = _random_intervals(400, 1)
    ours = getattr(iv, function)((lo, hi))
    for a, b, olo, ohi in zip(lo, hi, ours[0], ours[1], strict=True):
        ref = getattr(mpmath.iv, function)(mpmath.iv.mpf([a, b]))
        assert olo <= float(ref.a) + 1e-15 and ohi >= float(ref.b) - 1e-15  # encloses the true range
        assert olo >= float(ref.a) - 1e-14 and ohi <= float(ref.b) + 1e-14  # and is tight


def test_trig_range_of_wide_and_degenerate_intervals():
    lo, hi = iv.cos((np.array([0.0, 1.0, -10.0]), np.array([2 * np.pi, 1.0, 10.0])))
    assert lo[0] == -1 and hi[0] == 1 and lo[2] == -1 and hi[2] == 1
    assert lo[1] <= np.cos(1.0) <= hi[1] and hi[1] - lo[1] < 1e-15


def test_power_and_mul_enclose_mpmath():
    lo, hi = _random_intervals(200, 2)
    lo2, hi2 = _random_intervals(200, 3)
    for e in (0, 1, 2, 3, 4):
        p = iv.power((lo / 10, hi / 10), np.full(lo.size, e))
        for a, b, plo, phi in zip(lo / 10, hi / 10, p[0], p[1], strict=True):
            ref = mpmath.iv.mpf([a, b]) ** e
            assert plo <= float(ref.a) and phi >= float(ref.b)
            assert plo >= float(ref.a) - 1e-12 * (1 + abs(float(ref.a))) and phi <= float(ref.b) + 1e-12 * (
                1 + abs(float(ref.b))
            )
    m = iv.mul((lo, hi), (lo2, hi2))
    for i in range(lo.size):
        ref = mpmath.iv.mpf([lo[i], hi[i]]) * mpmath.iv.mpf([lo2[i], hi2[i]])
        assert m[0][i] <= float(ref.a) and m[1][i] >= float(ref.b)


def test_even_powers_are_exact_not_dependent():
    lo, hi = iv.power((np.array([-2.0]), np.array([1.0])), np.array([2]))
    assert lo[0] == 0.0 and 4.0 <= hi[0] < 4.0 + 1e-14  # [x]·[x] would give [-2, 4]


# ---- soundness of the intervals of terms and components ------------------------------------


@pytest.fixture(scope="module")
def kr500_result(models):
    model = models["kr500_2mt"]
    return simplify(model, box_from_limits(model.robot), Settings(0.05, 0.01, 0.0, "max"))


def test_every_term_and_component_lies_in_its_interval(models, kr500_result):
    model = models["kr500_2mt"]
    box = kr500_result.box
    Q, QD, _ = box.sample(3000, 7)
    values = generator_values(model)
    box_iv = UnitIntervals(box)
    numeric = NumericModel(model)
    M, H = numeric.inertia_matrix(Q), numeric.bias(Q, QD)
    for name, comp in model.components.items():
        if name.startswith("G"):
            continue
        units = _units_of(comp)
        lo, hi = units_interval(units, box_iv, values, model.n)
        terms = arrays_of_terms([[t] for t in comp.terms], model.n, model).evaluate(Q[:600], QD[:600])
        assert np.all(terms >= lo) and np.all(terms <= hi), name
        i = int(name[1]) - 1
        value = M[:, i, int(name[2]) - 1] if name[0] == "M" else H[:, i]
        for stage in ("expanded", "compressed"):
            low, high = kr500_result.steps[name].intervals[stage]
            assert np.all(value >= low) and np.all(value <= high), (name, stage)
    simplified = NumericModel(kr500_result.simplified)
    Ms, Hs = simplified.inertia_matrix(Q), simplified.bias(Q, QD)
    for name, s in kr500_result.steps.items():
        if name.startswith("G"):
            continue
        i = int(name[1]) - 1
        value = Ms[:, i, int(name[2]) - 1] if name[0] == "M" else Hs[:, i]
        low, high = s.intervals["simplified"]
        assert np.all(value >= low) and np.all(value <= high), name


def test_step_1_compresses_the_interval_of_m44(kr500_result):
    s = kr500_result.steps["M44"]
    e, c = s.intervals["expanded"], s.intervals["compressed"]
    assert e[0] < c[0] and c[1] < e[1]  # thesis: [-8.858, 306.27] -> [76.007, 195.34] for its parameters


# ---- the steps -------------------------------------------------------------------------------


def test_kt_kp_zero_gives_zero_error_and_step_1_changes_no_value(models):
    model = models["kr500_2mt"]
    box = box_from_limits(model.robot)
    result = simplify(model, box, Settings(0.0, 0.0, 0.0, "max"))
    errors = ModelPair(result).errors(*box.sample(5000, 3))
    assert max(errors.global_rms.values()) < 1e-13
    assert max(errors.component_max.values()) < 1e-9
    for name, s in result.steps.items():
        assert s.compressed == s.pruned == s.simplified, name


@pytest.mark.parametrize("name", ["kr500_2mt", "puma560", "scara_rrpr"])
def test_larger_kt_never_keeps_more_terms(models, name):
    model = models[name]
    box = box_from_limits(model.robot)
    previous = None
    for kt in (0.0, 0.01, 0.03, 0.05, 0.1, 0.15):
        result = simplify(model, box, Settings(kt, 0.01, 0.0, "max", "harmonic"))  # step 2 counts
        pruned = {c: s.pruned for c, s in result.steps.items()}
        if previous is not None:
            assert all(pruned[c] <= previous[c] for c in pruned), kt
        previous = pruned


def test_norms_order_the_thresholds(models):
    """g = sum ≥ max ≥ rms of the norms, so step 2 keeps the fewest terms with sum, the most with rms."""
    model = models["puma560"]
    box = box_from_limits(model.robot)
    kept = {
        norm: simplify(model, box, Settings(0.05, 0.01, 0.0, norm, "harmonic")).steps for norm in ("max", "sum", "rms")
    }
    for name in kept["max"]:
        assert kept["sum"][name].pruned <= kept["max"][name].pruned <= kept["rms"][name].pruned, name
    total = {norm: sum(s.pruned for s in steps.values()) for norm, steps in kept.items()}
    assert total["sum"] < total["max"] < total["rms"]


def test_kr500_targets_at_kt_5_kp_1(bare_kr500_model):
    """The arm alone, as the thesis' §3.4 figures are for the model without its tool: global RMS
    errors within 5 % and at least what step 2 alone removes from M (the thesis: 61 % of M)."""
    from fswgen.simplify.report import totals

    result = simplify(bare_kr500_model, box_from_limits(bare_kr500_model.robot), Settings(0.05, 0.01, 0.0, "max"))
    errors = ModelPair(result).errors(*result.box.sample(20000, 0))
    assert errors.global_rms["M"] <= 0.05 and errors.global_rms["H"] <= 0.05
    t = totals(result)
    assert t["M"]["removed_fraction"] >= 0.56  # at least what step 2 alone does on M
    assert t["M"]["compressed"] == 269 and t["M"]["symbolic"] == 988


def test_the_thesis_figures_appear_only_beside_its_own_case(models, kr500_result):
    """The reports put the thesis' removed fractions (Tables 3.7-3.8: 61 % of M, 76 % of H, the
    arm without its tool at kt 5 %, kp 1 %) beside the KR500's own, labelled for the arm with its
    spindle; never beside another robot's or another setting's."""
    from fswgen.simplify.report import console_table, markdown_report

    def texts(result):
        errors = ModelPair(result).errors(*result.box.sample(50, 0))
        return console_table(result, errors, {}), markdown_report(result, errors, {})

    console, markdown = texts(kr500_result)
    assert (
        "% removed (thesis, arm without its tool: 61 %)" in console
        and "(thesis, arm without its tool: 76 %)" in console
    )
    assert "| removed | thesis, arm without its tool |" in markdown and "| 61 % |" in markdown
    scara = models["scara_rrpr"]
    for result in (
        simplify(scara, box_from_limits(scara.robot), Settings()),
        simplify(kr500_result.original, kr500_result.box, Settings(kt=0.1)),
    ):
        console, markdown = texts(result)
        assert "% removed" in console and "thesis" not in console and "thesis" not in markdown


def test_the_spindle_keeps_more_of_the_model_and_makes_more_parameters_negligible(kr500_result):
    """With its 390 kg spindle the wrist terms dominate: fewer terms fall below kt (M 43 % removed,
    the bare arm 58 %), the small inertia products of bodies 3 and 4 fall below kp, and the errors
    at kt 5 %, kp 1 % are those docs/simplification.md reports (M 3.9 %, H 5.2 %, T 4.5 %)."""
    from fswgen.simplify.report import totals

    errors = ModelPair(kr500_result).errors(*kr500_result.box.sample(20000, 0))
    assert errors.global_rms["M"] <= 0.045 and errors.global_rms["H"] <= 0.06 and errors.global_rms["T"] <= 0.05
    t = totals(kr500_result)
    assert 0.40 <= t["M"]["removed_fraction"] < 0.56 and t["H"]["removed_fraction"] >= 0.75
    assert t["M"]["compressed"] == 269 and t["M"]["symbolic"] == 988  # the same symbolic model
    assert {"YZ2", "XZ3", "YZ3", "XY4", "YZ4"} <= set(kr500_result.negligible)


def test_kw_removes_small_products_from_the_torque_only(models):
    model = models["kr500_2mt"]
    box = box_from_limits(model.robot)
    result = simplify(model, box, Settings(0.05, 0.01, 0.05, "max", "harmonic"))
    assert result.kw_removed  # some M_ki qdd_i are below 5 % of their row's largest
    pair = ModelPair(result)
    plain = ModelPair(simplify(model, box, Settings(0.05, 0.01, 0.0, "max", "harmonic")))
    states = box.sample(2000, 1)
    with_kw, without = pair.errors(*states), plain.errors(*states)
    assert with_kw.global_rms["M"] == without.global_rms["M"]
    assert with_kw.global_rms["T"] != without.global_rms["T"]


def test_negligible_parameters_cost_no_more_than_reported(models, kr500_result):
    model = models["kr500_2mt"]
    assert kr500_result.negligible
    errors = ModelPair(kr500_result).errors(*kr500_result.box.sample(20000, 0))
    values = generator_values(model)
    for name in kr500_result.negligible:
        symbol = next(p.symbol for p in model.base.parameters if p.name == name)
        values[model.table.index(symbol)] = 0.0
    full, zeroed = NumericModel(model), NumericModel(model, values)
    Q, QD, _ = kr500_result.box.sample(20000, 0)
    for key, f, z in (
        ("M", full.inertia_matrix(Q), zeroed.inertia_matrix(Q)),
        ("H", full.bias(Q, QD), zeroed.bias(Q, QD)),
    ):
        rms_diff = np.sqrt(np.mean((z - f) ** 2, axis=0))
        rms_full = np.sqrt(np.mean(f**2, axis=0))
        change = np.sqrt(np.mean(rms_diff**2)) / np.sqrt(np.mean(rms_full**2))
        assert change <= errors.global_rms[key] + 1e-12


# ---- reports, recomputed from the files ------------------------------------------------------


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def _evaluate_component_strings(doc, name, Q, QD, names_values):
    comp = doc["components"][name]
    total = np.zeros(Q.shape[0])
    for t in comp["terms"]:
        a = float(sp.sympify(t["cos"]).xreplace(names_values))
        b = float(sp.sympify(t["sin"]).xreplace(names_values))
        phase = Q @ np.array(t["k"], dtype=float)
        total += (a * np.cos(phase) + b * np.sin(phase)) * np.prod(QD ** np.array(t["qd"]), axis=1)
    return total


def test_reported_rms_equals_a_recomputation_from_the_files(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, _ = run(
        [
            "simplify",
            "-r",
            str(_scara()),
            "--points",
            "3000",
            "--seed",
            "5",
            "--json",
            "report.json",
            "--quiet",
            "--model-dir",
            "m",
            "--out",
            "m",
        ],
        capsys,
    )
    assert code == 0, out
    report = json.loads((tmp_path / "report.json").read_text())
    model = json.loads((tmp_path / "m/model.json").read_text())
    simplified = json.loads((tmp_path / "m/simplified.json").read_text())
    assert report["format"] == "fswgen-report/1" and simplified["settings"]["kt"] == 0.05
    values = {sp.Symbol(k): v["value"] for k, v in model["parameters"]["base"].items()}
    values.update({sp.Symbol(k): v for k, v in model["parameters"]["geometry"].items()})
    values.update({sp.Symbol(k): v for k, v in model["parameters"]["gravity"].items()})
    box = report["settings"]["box"]
    rng = np.random.default_rng(5)  # documented sampling: q, then qd, then qdd, uniform in the box
    Q = rng.uniform([b[0] for b in box["q"]], [b[1] for b in box["q"]], size=(3000, 4))
    QD = rng.uniform([b[0] for b in box["qd"]], [b[1] for b in box["qd"]], size=(3000, 4))
    diffs, fulls = [], []
    for i in range(1, 5):
        for j in range(1, 5):
            name = f"M{max(i, j)}{min(i, j)}"
            f = _evaluate_component_strings(model, name, Q, QD, values)
            s = _evaluate_component_strings(simplified, name, Q, QD, values)
            diffs.append(np.sqrt(np.mean((s - f) ** 2)))
            fulls.append(np.sqrt(np.mean(f**2)))
            if i >= j:
                expected = 0.0 if fulls[-1] == 0 else diffs[-1] / fulls[-1]
                assert report["components"][name]["rms_error"] == pytest.approx(expected, rel=1e-9, abs=1e-12)
    global_m = np.sqrt(np.mean(np.square(diffs))) / np.sqrt(np.mean(np.square(fulls)))
    assert report["global_rms_error"]["M"] == pytest.approx(global_m, rel=1e-9, abs=1e-12)
    h_diff, h_full = [], []
    for i in range(1, 5):
        f = _evaluate_component_strings(model, f"H{i}", Q, QD, values)
        s = _evaluate_component_strings(simplified, f"H{i}", Q, QD, values)
        h_diff.append(np.sqrt(np.mean((s - f) ** 2)))
        h_full.append(np.sqrt(np.mean(f**2)))
    global_h = np.sqrt(np.mean(np.square(h_diff))) / np.sqrt(np.mean(np.square(h_full)))
    assert report["global_rms_error"]["H"] == pytest.approx(global_h, rel=1e-9, abs=1e-12)


def _scara():
    from fswgen.robot.robot_file import bundled_robot_path

    return bundled_robot_path("scara_rrpr")


def test_simplify_outputs_are_deterministic(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    outputs = []
    for _ in range(2):
        run(
            [
                "simplify",
                "-r",
                str(_scara()),
                "--points",
                "2000",
                "--json",
                "r.json",
                "--markdown",
                "r.md",
                "--quiet",
                "--out",
                "s",
            ],
            capsys,
        )
        outputs.append([(tmp_path / f).read_bytes() for f in ("r.json", "r.md", "s/simplified.json")])
    assert outputs[0] == outputs[1]


# ---- budgets ---------------------------------------------------------------------------------


def test_budget_exit_codes(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    good = tmp_path / "good.yaml"
    good.write_text(yaml.safe_dump({"global": {"M": 0.5, "H": 0.5, "T": 0.5}, "components": {"M21": 0.9}}))
    code, out, _ = run(["check", "-r", str(_scara()), "--budget", str(good), "--points", "2000", "--quiet"], capsys)
    assert code == 0 and "all budgets hold" in out
    tight = tmp_path / "tight.yaml"
    tight.write_text(yaml.safe_dump({"global": {"H": 1e-9, "T": 1e-9}, "settings": {"kt": 0.2}}))
    code, out, _ = run(["check", "-r", str(_scara()), "--budget", str(tight), "--points", "2000", "--quiet"], capsys)
    assert code == 1
    assert "VIOLATION global H" in out and "VIOLATION global T" in out and "kt 0.2" in out
    for text, words in [
        ("global: {X: 0.1}", "unknown quantity 'X'"),
        ("components: {M77: 0.1}", "unknown component"),
        ("global: {M: -1}", "non-negative"),
        ("settingz: {}", "did you mean 'settings'"),
        ("global: [", "YAML syntax error"),
    ]:
        bad = tmp_path / "bad.yaml"
        bad.write_text(text)
        code, _, err = run(["check", "-r", str(_scara()), "--budget", str(bad), "--quiet"], capsys)
        assert code == 2 and words in err and len(err.strip().splitlines()) == 1, text


def test_budget_along_a_trajectory(tmp_path, capsys, monkeypatch, robots):
    monkeypatch.chdir(tmp_path)
    robot = robots["scara_rrpr"]
    t = np.linspace(0, 2, 101)
    q = np.column_stack([np.sin(t), 0.5 * np.cos(t), -0.1 - 0.05 * np.sin(2 * t), t])
    qd = np.column_stack([np.cos(t), -0.5 * np.sin(t), -0.1 * np.cos(2 * t), np.ones_like(t)])
    qdd = np.column_stack([-np.sin(t), -0.5 * np.cos(t), 0.2 * np.sin(2 * t), np.zeros_like(t)])
    (tmp_path / "traj.csv").write_text(trajectory_csv(Trajectory("traj", t, q, qd, qdd)))
    budget = tmp_path / "b.yaml"
    budget.write_text(yaml.safe_dump({"trajectories": {"traj.csv": {"global": {"T": 0.5}}}}))
    code, out, _ = run(["check", "-r", str(_scara()), "--budget", str(budget), "--points", "1000", "--quiet"], capsys)
    assert code == 0, out
    read = read_trajectory(tmp_path / "traj.csv", 4)
    np.testing.assert_array_equal(read.q, q)
    box = box_from_trajectories(robot, [read], margin=0.1)
    width = q.max(axis=0) - q.min(axis=0)
    np.testing.assert_allclose(box.q[:, 0], q.min(axis=0) - 0.1 * width)


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("t,q1\n0,1\n", "bad header"),
        (
            "t,q1,q2,q3,q4,qd1,qd2,qd3,qd4,qdd1,qdd2,qdd3,qdd4\n0,1,2,3,4,5,6,7,8,9,10,11,x\n1" + ",0" * 12 + "\n",
            "line 2",
        ),
        (
            "t,q1,q2,q3,q4,qd1,qd2,qd3,qd4,qdd1,qdd2,qdd3,qdd4\n0" + ",0" * 12 + "\n0" + ",0" * 12 + "\n",
            "time must increase",
        ),
    ],
)
def test_bad_trajectory_files(tmp_path, text, words):
    path = tmp_path / "t.csv"
    path.write_text(text)
    from fswgen.errors import FswgenError

    with pytest.raises(FswgenError, match=words):
        read_trajectory(path, 4)


def test_check_lists_every_budget_with_its_figure_and_reads_m_symmetrically(tmp_path, capsys, monkeypatch):
    """Budgets that hold are shown with their figures too; M14 is M41 (M is symmetric); a budget
    written in percent is refused with the hint."""
    monkeypatch.chdir(tmp_path)
    budget = tmp_path / "b.yaml"
    budget.write_text(yaml.safe_dump({"global": {"M": 0.5}, "components": {"M12": 0.9}}))
    code, out, _ = run(["check", "-r", str(_scara()), "--budget", str(budget), "--points", "2000", "--quiet"], capsys)
    lines = out.splitlines()
    assert code == 0 and any(line.startswith("ok ") and "global M: RMS error" in line for line in lines)
    assert any(line.startswith("ok ") and line.split()[1] == "M21:" and "<= budget 90 %" in line for line in lines)
    budget.write_text(yaml.safe_dump({"global": {"M": 5}}))
    code, _, err = run(["check", "-r", str(_scara()), "--budget", str(budget), "--quiet"], capsys)
    assert code == 2 and "global.M: 5 is more than 100 %" in err and "not percent" in err


def test_budget_trajectories_are_extra_evaluations_relative_to_the_budget_file(tmp_path, capsys, monkeypatch):
    """A trajectory named in the budget is read beside the budget file and evaluated along, but does
    not become the simplification's box: the global errors equal those of a check without it."""
    robot_dir, work = tmp_path / "ci", tmp_path / "elsewhere"
    robot_dir.mkdir()
    work.mkdir()
    t = np.linspace(0, 2, 101)
    q = np.column_stack([np.sin(t), 0.5 * np.cos(t), -0.1 - 0.05 * np.sin(2 * t), t])
    qd = np.column_stack([np.cos(t), -0.5 * np.sin(t), -0.1 * np.cos(2 * t), np.ones_like(t)])
    qdd = np.column_stack([-np.sin(t), -0.5 * np.cos(t), 0.2 * np.sin(2 * t), np.zeros_like(t)])
    (robot_dir / "traj.csv").write_text(trajectory_csv(Trajectory("traj", t, q, qd, qdd)))
    with_trajectory, without = robot_dir / "with.yaml", robot_dir / "without.yaml"
    with_trajectory.write_text(
        yaml.safe_dump({"global": {"M": 0.5}, "trajectories": {"traj.csv": {"global": {"T": 0.5}}}})
    )
    without.write_text(yaml.safe_dump({"global": {"M": 0.5}}))
    monkeypatch.chdir(work)  # the budget's path is relative to its own folder, not to here
    args = ["check", "-r", str(_scara()), "--points", "2000", "--quiet", "--budget"]
    code_a, out_a, _ = run([*args, str(with_trajectory)], capsys)
    code_b, out_b, _ = run([*args, str(without)], capsys)
    assert code_a == 0 and code_b == 0, out_a
    assert out_a.splitlines()[0] == out_b.splitlines()[0]  # same box, same settings, same global errors
    assert any(line.startswith("ok ") and "traj.csv: global T" in line for line in out_a.splitlines())


def test_component_warnings_name_large_errors_and_near_zero_components():
    """A component over the threshold is named with its figure; one that is near zero over the
    states is reported as near zero (its relative error means nothing); the others are silent."""
    from fswgen.simplify.accuracy import ErrorReport
    from fswgen.simplify.analysis import Analysis, component_warnings

    rms = {"M11": 0.01, "M21": 0.5, "M22": 1.0, "H1": 0.2, "H2": 0.05, "T1": 0.0, "T2": 0.0}
    scale = {"M11": 3.0, "M21": 1.0, "M22": 1e-12, "H1": 10.0, "H2": 4.0, "T1": 9.0, "T2": 8.0}
    report = ErrorReport(100, rms, dict.fromkeys(rms, 0.0), {"M": 0.1, "H": 0.1, "T": 0.0}, scale)
    warnings = component_warnings(Analysis(None, report, {"seam.csv": report}), threshold=0.1)
    assert len(warnings) == 6  # M21, M22, H1, twice
    assert warnings[0] == "M21: RMS error 50 % of the component on random states of the box (above 10 %)"
    assert warnings[1].startswith("M22 is near zero on random states of the box (RMS 1e-12, the largest M 3)")
    assert warnings[2].startswith("H1: RMS error 20 %") and warnings[5].startswith(
        "H1: RMS error 20 % of the component along seam.csv"
    )


def test_global_rms_error_closed_forms():
    """Eq. 3.43–3.44: an approximation off by the same fraction e in every component has the
    global error e; a component that is zero and stays zero counts 0, one that is not, inf."""
    from fswgen.simplify.error_measures import global_rms, ratio

    rng = np.random.default_rng(5)
    exact = rng.normal(size=(400, 3)) * np.array([1.0, 50.0, 0.01])
    assert global_rms(exact, exact * 1.03) == pytest.approx(0.03, rel=1e-12)
    # one column off by d: sqrt(mean of RMS(diff)^2) / sqrt(mean of RMS(full)^2)
    off = exact.copy()
    off[:, 0] += 0.5
    expected = np.sqrt(0.25 / 3) / np.sqrt(np.mean(np.mean(exact**2, axis=0)))
    assert global_rms(exact, off) == pytest.approx(expected, rel=1e-12)
    assert ratio(0.0, 0.0) == 0.0 and ratio(1.0, 0.0) == float("inf")
