"""The FSW process in the simulator and the identification from its logs (issue: thesis §4.5–4.7).

Synthetic logs: `fswgen trajectory plunge` (the §4.5 excitation: 4000 → 9000 N, a 16.7 mm/s z pulse
for 72 ms at 4.1 s, v = 400 mm/min) and `fswgen simulate --process … --noise` with the nonlinear
model of eq. 4.52 (and a linear model) in the loop, Ω = 1100 rpm with the 1250 N spindle oscillation of §5.7.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from fswgen.cli import main
from fswgen.errors import FswgenError
from fswgen.fsw.analysis import contact_row, identify_dynamic
from fswgen.fsw.environment import load_process
from fswgen.fsw.filters import central_difference, filter_signal, spindle_frequency
from fswgen.fsw.identification import identify_linear, identify_nonlinear
from fswgen.fsw.plunge import CONTACT_ROWS, METHODS, plunge_depth
from fswgen.fsw.robot_log import read_robot_log
from fswgen.kinematics.transforms import frame_transform
from fswgen.sim.cell import ContactData, tool_chain
from fswgen.simplify.recursive_form import simplified_numeric

PROCESSES = Path(__file__).resolve().parents[1] / "robots" / "processes"


def _run(args: list[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(args)
    assert exc.value.code == 0


@pytest.fixture(scope="module")
def logs(tmp_path_factory, cell_dir, kr500_cell):
    """{kind: (log path, process)} of the two simulated identification runs, through the CLI."""
    folder = tmp_path_factory.mktemp("fsw")
    out = {}
    for kind in ("nonlinear", "linear"):
        process = PROCESSES / f"al6082_{kind}.yaml"
        trajectory, log = folder / f"plunge_{kind}.csv", folder / f"log_{kind}.csv"
        _run(["trajectory", "plunge", "--process", str(process), "--out", str(trajectory)])
        args = f"simulate --trajectory {trajectory} --process {process} --noise --observer none --out {log}"
        _run([*args.split(), "--model-dir", str(cell_dir)])
        out[kind] = (log, load_process(process))
    return out


@pytest.fixture(scope="module")
def simplified(kr500_simplification):
    return simplified_numeric(kr500_simplification)


def _truth(log_path):
    log = read_robot_log(log_path, 6)
    dp = log.columns["dp"]
    return log, dp, central_difference(dp, log.period)


def test_kernel_tool_pose_and_contact(models, kr500_cell):
    """The kernel's MDH chain equals fswgen.kinematics; the contact force is the model's at Z0 − Z."""
    robot = models["kr500_2mt"].robot
    chain = tool_chain(robot)
    rng = np.random.default_rng(5)
    q = rng.uniform(-1.5, 1.5, 6)
    np.testing.assert_allclose(
        kr500_cell.tool_pose(ContactData(0.0, np.zeros(3), np.zeros(3), np.zeros(3), chain, np.eye(4)), q),
        frame_transform(robot, q),
        atol=1e-12,
    )
    model = load_process(PROCESSES / "al6082_nonlinear.yaml").model
    z = frame_transform(robot, q)[2, 3]
    env = ContactData(
        2.0, np.array([model.A, model.alpha, model.beta]), np.array([z + 2e-3, 0, 0]), np.zeros(3), chain, np.eye(4)
    )
    fe, dp, fz = kr500_cell.contact(env, q, np.zeros(6), 0.0)
    assert dp == pytest.approx(2e-3, abs=1e-12)
    assert fz == pytest.approx(float(model.force(2e-3, 0.0)), rel=1e-12)
    R = frame_transform(robot, q)[:3, :3]
    np.testing.assert_allclose(R @ fe[:3], [0, 0, -fz], atol=1e-9)  # the tool pushes down on the workpiece
    _, dp, fz = kr500_cell.contact(env._replace(surface=np.array([z - 1e-3, 0, 0])), q, np.zeros(6), 0.0)
    assert dp < 0 and fz == 0.0  # out of contact


def test_the_simulated_force_follows_the_excitation(logs):
    log, dp, _ = _truth(logs["nonlinear"][0])
    t = log.t
    fz = filter_signal(log.fz, log.period)
    at = {s: float(np.interp(s, t, fz)) for s in (1.4, 3.9, 4.3)}
    assert at[1.4] == pytest.approx(4000, rel=0.15) and at[3.9] == pytest.approx(9000, rel=0.1)
    assert at[4.3] > at[3.9] + 800  # the z pulse
    assert dp.max() == pytest.approx(2.5e-3, rel=0.2)


def test_identification_with_the_true_plunge_depth_recovers_the_models(logs):
    """The filters and the least squares on the simulator's exact dp: within 3 σ (widened for the
    correlated residuals of filtered data) and within 5 % of the true parameters."""
    for kind, identify in (("nonlinear", identify_nonlinear), ("linear", identify_linear)):
        log_path, process = logs[kind]
        log, dp, rate = _truth(log_path)
        f = [filter_signal(x, log.period) for x in (dp, rate, log.fz)]
        result = identify(*f)
        true = process.params()
        deviation = np.abs(result.values - true)
        print(kind, dict(zip(result.names, result.values, strict=True)), "relative", deviation / np.abs(true))
        assert np.all(deviation <= 3 * result.std_correlated), (result.values, result.std_correlated)
        assert np.all(deviation <= 0.05 * np.abs(true)), result.values


def test_plunge_depth_methods_against_the_truth(logs, simplified):
    """RMS error of each method's dp; the observer (offline, 250 rad/s) and the motor currents reach
    ~10 µm, the flexibility model with the measured force ~30–70 µm (its θ̈ from differences of
    quantised encoders)."""
    errors = {}
    for kind in ("nonlinear", "linear"):
        log, dp, _ = _truth(logs[kind][0])
        c = contact_row(log.fz, log.period)
        assert 20 <= c <= 32  # the force rises from 0.3 s (row 25)
        for method in METHODS:
            est = plunge_depth(method, log, simplified, c)
            reference = np.mean(dp[max(c - CONTACT_ROWS, 0) : c + 1])  # as the methods take Z0
            e = est.dp[c:] - (dp[c:] - reference)
            errors[(kind, method)] = float(np.sqrt(np.mean(e**2)))
    print({k: f"{1e6 * v:.1f} um" for k, v in errors.items()})
    for kind in ("nonlinear", "linear"):
        assert errors[(kind, "observer")] < 20e-6
        assert errors[(kind, "currents")] < 20e-6
        assert errors[(kind, "flexibility")] < 120e-6
        assert errors[(kind, "observer")] <= 1.5 * errors[(kind, "currents")]


def test_identification_from_the_estimated_plunge_depth(logs, simplified):
    """End to end from the log (observer method). With the thesis' 8.3 Hz on every signal the noise
    that differentiation brings into ḋp biases the regression (errors in the variables): β 8 % low
    on the nonlinear run. With ḋp low-passed at 4 Hz (the excitation is slower) every parameter is
    within 3 widened deviations. How far that is depends on the noise: over the sensor-noise seeds
    0-5 (with the 1250 N spindle oscillation), A is 1.3-9.6 % off, α 0.3-2.0 %, β 3.6-15.8 % (low in
    every seed: the noise left in ḋp), Ke within 2.6 %, fe 0.4-9.3 %, the linear offset C 2.3-23 %,
    all within 2.1 widened deviations. The relative bounds hold for every one of them."""
    bounds = {"nonlinear": np.array([0.12, 0.03, 0.18]), "linear": np.array([0.04, 0.11, 0.26])}
    for kind in ("nonlinear", "linear"):
        log_path, process = logs[kind]
        log = read_robot_log(log_path, 6)
        true = process.params()
        thesis = identify_dynamic(log, kind, "observer", simplified)
        run = identify_dynamic(log, kind, "observer", simplified, rate_lowpass=4.0)
        relative = np.abs(run.result.values - true) / np.abs(true)
        print(
            kind,
            "observer method, relative errors at 8.3 Hz",
            np.abs(thesis.result.values - true) / np.abs(true),
            "with 4 Hz on the rate",
            relative,
            "in widened sigmas",
            np.abs(run.result.values - true) / run.result.std_correlated,
        )
        assert thesis.result.errors.rms_percent < 3.5 and run.result.errors.rms_percent < 3.5
        assert np.all(relative <= bounds[kind]), relative
        assert np.all(np.abs(run.result.values - true) <= 3 * run.result.std_correlated)


def test_filters_remove_the_spindle_frequency_of_the_simulated_force(logs):
    log, _, _ = _truth(logs["nonlinear"][0])
    keep = log.t >= 2.6  # the 9 kN plateau and the pulse
    raw, filtered = log.fz[keep], filter_signal(log.fz, log.period)[keep]
    freqs = np.fft.rfftfreq(raw.size, log.period)
    band = np.abs(freqs - spindle_frequency(1100)) < 0.5
    window = np.hanning(raw.size)
    before = np.abs(np.fft.rfft((raw - raw.mean()) * window))[band].max()
    after = np.abs(np.fft.rfft((filtered - filtered.mean()) * window))[band].max()
    assert before > 20 * after, (before, after)  # the 1250 N oscillation is there, then gone
    lag = np.argmax(np.correlate(filtered - filtered.mean(), raw - raw.mean(), "full")) - (raw.size - 1)
    assert lag == 0


def test_identify_and_filter_commands(logs, tmp_path, cell_dir, capsys):
    log_path, _ = logs["nonlinear"]
    report = tmp_path / "id.json"
    process = tmp_path / "identified.yaml"
    args = f"identify {log_path} --model nonlinear --plunge currents --json {report} --plots {tmp_path / 'p'}"
    _run([*args.split(), "--process-out", str(process), "--model-dir", str(cell_dir)])
    data = json.loads(report.read_text())
    # the process file carries the identified model exactly, for simulate/design-force --process
    identified = load_process(process).model
    for name in ("A", "alpha", "beta"):
        assert getattr(identified, name) == data["model"]["parameters"][name]["value"]
    assert data["plunge_method"] == "currents" and set(data["model"]["parameters"]) == {"A", "alpha", "beta"}
    assert data["model"]["normality"]["test"].startswith("Lilliefors")
    assert "two_step" in data["model"]
    assert all((tmp_path / "p" / f).read_bytes().startswith(b"\x89PNG") for f in ("fit.png", "histogram.png"))
    out = capsys.readouterr().out
    assert re.search(r"^beta +[0-9.e+-]+ +[0-9.e+-]+ +[0-9.]+ % +[0-9.e+-]+ +s/m$", out, re.M), out
    assert "fit: RMS error" in out and "Lilliefors p = " in out
    out = tmp_path / "filtered.csv"
    _run(["filter", str(log_path), "--out", str(out), "--columns", "Fzm,dp"])
    header = out.read_text().splitlines()[0].split(",")
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    original = np.loadtxt(log_path, delimiter=",", skiprows=1)
    fz = header.index("Fzm")
    expected = filter_signal(original[:, fz], 0.012)
    np.testing.assert_allclose(table[:, fz], expected, rtol=1e-10, atol=1e-6)
    np.testing.assert_array_equal(table[:, header.index("q1")], original[:, header.index("q1")])


def test_static_identification_command(tmp_path, capsys):
    from fswgen.fsw.process import StaticPowerModel

    dp, v, rpm = (a.ravel() for a in np.meshgrid([1.5, 2.0, 2.5], [4.0, 6.67, 10.0], [800, 1100, 1400]))
    fz = StaticPowerModel(0.131, 2.207, 0.097, -0.230).force(dp, v, rpm)
    cz = StaticPowerModel(2.0, 0.8, 0.0, -0.5).force(fz, 1.0, rpm)
    table = tmp_path / "tests.csv"
    rows = ["dp,v,rpm,Fz,Cz"] + [
        f"{a},{b},{c},{float(d)!r},{float(e)!r}" for a, b, c, d, e in zip(dp, v, rpm, fz, cz, strict=True)
    ]
    table.write_text("\n".join(rows) + "\n")
    report = tmp_path / "static.json"
    _run(["identify", str(table), "--model", "static", "--json", str(report)])
    models = json.loads(report.read_text())["models"]
    assert models["Fz"]["parameters"]["alpha"]["value"] == pytest.approx(2.207, rel=1e-9)
    assert models["Cz"]["parameters"]["lambda"]["value"] == pytest.approx(-0.5, rel=1e-9)
    assert set(models["Cz"]["parameters"]) == {"K", "alpha", "lambda"}  # eq. 4.5: no speed term


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("model: quadratic\n", "model: 'quadratic' is not"),
        ("model: nonlinear\nA: 1e6\nalpha: 0.9\n", "beta: missing"),
        ("model: linear\nKe: -3\nfe: 0\n", "Ke: -3 must be > 0"),
        ("model: linear\nKe: 3e6\nfe: 0\nspindle: {rpm: abc}\n", "spindle.rpm: 'abc' is not a number"),
        ("model: linear\nKe: 3e6\nfe: 0\ncolour: red\n", "colour: unknown field"),
    ],
)
def test_bad_process_files(tmp_path, text, words):
    path = tmp_path / "p.yaml"
    path.write_text(text)
    with pytest.raises(FswgenError, match=words):
        load_process(path)


def test_bad_robot_log(tmp_path, capsys):
    path = tmp_path / "log.csv"
    path.write_text("t,thetal1\n0,1\n")
    with pytest.raises(SystemExit) as exc:
        main(["identify", str(path), "--model", "linear"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "log.csv" in err and "missing column thetal2" in err and "Traceback" not in err
