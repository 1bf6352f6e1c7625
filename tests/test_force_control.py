"""The axial-force controller: plant models, the §5.5 design, its emitted code, the closed loop."""

from __future__ import annotations

import ctypes
import dataclasses
import json
import subprocess
from pathlib import Path

import control
import numpy as np
import pytest

from fswgen.cli import main
from fswgen.dynamics.numeric import NumericModel
from fswgen.emit.modules import import_generated
from fswgen.errors import FswgenError
from fswgen.force.design import DesignSettings, check_margins, design, difference_equation, plant_system
from fswgen.force.loop import DifferenceEquation
from fswgen.force.plant import DisplacementModel, fit_displacement, lumped_z
from fswgen.kinematics.reference_trajectories import CYCLE, SeamSettings, linear_seam, seam_start_posture

PROCESS = Path(__file__).resolve().parents[1] / "robots" / "processes" / "al6082_nonlinear.yaml"


@pytest.fixture(scope="module")
def plant(models):
    model = models["kr500_2mt"]
    q0 = seam_start_posture(model.robot)  # the seam's start pose
    dp = 2.3e-3  # the bundled nonlinear model linearised near 9 kN
    return lumped_z(model.robot, NumericModel(model), q0, 0.87 * 9000 / dp, 9000 * 423.1)


@pytest.fixture(scope="module")
def cell_plant(models, kr500_cell):
    """The KR500 cell pressing with 9 kN at the seam's start, linearised: Zd → Fz."""
    from fswgen.force.linearized import linear_cell
    from fswgen.fsw.environment import load_process
    from fswgen.sim.controller import CascadeController
    from fswgen.sim.plant import Plant

    model = models["kr500_2mt"]
    numeric = NumericModel(model)
    q0 = seam_start_posture(model.robot)  # the seam's start pose
    process = load_process(PROCESS)

    def system(environment: float = 1.0, robot: float = 1.0):
        cell = linear_cell(
            Plant(numeric, kr500_cell), CascadeController(numeric), q0, 9000.0, process, environment, robot
        )
        return cell.command_system()

    return system


def _without_spindle(text: str) -> str:
    """The process file with its spindle oscillation switched off (Az = 0)."""
    import re

    return re.sub(r"(\n  amplitude: )[0-9.]+( *# N)", r"\g<1>0.0\2", text)


ROBOT_Z = DisplacementModel("z", 0.998, 0.0234, 1.18, 96.0, 0.0, ([1.0], [1.0]), 96.0, 0.0)


def test_lumped_model_transfer_functions(plant):
    """GPc and GP0 (eq. 5.6–5.7) against the lumped mass equations solved directly (eq. 5.1–5.2)."""
    for w in (0.5, 5.0, 50.0, 500.0):
        s = 1j * w
        # M s² Z + (fR + fe) s Z + (KR + Ke) Z = (KR + fR s) Zc + (Ke + fe s) Z0; F = (Ke + fe s)(Z0 − Z)·(−1)
        z_per_zc = (plant.KRz + plant.fRz * s) / (plant.MRz * s * s + (plant.fRz + plant.fe) * s + plant.KRz + plant.Ke)
        force_per_zc = (plant.Ke + plant.fe * s) * z_per_zc  # the force as the tool goes into the work
        assert complex(plant.gpc()(s)) == pytest.approx(force_per_zc, rel=1e-12)
        z_per_z0 = (plant.Ke + plant.fe * s) / (plant.MRz * s * s + (plant.fRz + plant.fe) * s + plant.KRz + plant.Ke)
        assert complex(plant.gp0()(s)) == pytest.approx((plant.Ke + plant.fe * s) * (1 - z_per_z0), rel=1e-12)
    sf = plant.standard_form()
    assert sf["KP"] == pytest.approx(plant.Ke * plant.KRz / (plant.Ke + plant.KRz))
    assert complex(plant.gpc()(0)) == pytest.approx(sf["KP"])


def test_displacement_model_fit_recovers_a_known_system():
    t = np.arange(0, 1, 0.012)
    u = 2e-3 * (t >= 0.1)
    from scipy import signal

    y = signal.lsim(([0.99], [0.095**2, 2 * 0.68 * 0.095, 1.0]), u, t)[1]  # the thesis' z model (Table 5.2)
    m = fit_displacement("z", t, u, y)
    assert (m.Kdis, m.TR, m.xi) == pytest.approx((0.99, 0.095, 0.68), rel=1e-4)
    assert m.fit_percent > 99.9 and m.third_fit_percent > 99.9


@pytest.mark.parametrize("performance", ["slow", "medium", "fast"])
@pytest.mark.parametrize("surface", ["soft", "medium", "stiff"])
@pytest.mark.parametrize("kind", ["lumped", "cell"])
@pytest.mark.parametrize("rule", ["thesis", "closed-loop"])
def test_designed_loops_meet_their_phase_margin(plant, cell_plant, kind, performance, surface, rule):
    """Within 1° at the designed crossover, on the continuous loop (with the delay) and the 12 ms
    one. The thesis' rules (the default): ωg = 1.8/tr and K_FC = 1.9/(TR |P(0)|) exactly, P(0) the
    plant's DC gain from python-control; the closed-loop rule: the 12 ms linear closed loop rises
    in the designed time."""
    from fswgen.force.design import closed_loop_rise_time

    system = plant_system(plant, ROBOT_Z) if kind == "lumped" else cell_plant()
    settings = DesignSettings(performance=performance, surface=surface)
    assert settings.crossover_rule == "thesis"
    c = design(system, ROBOT_Z.TR, dataclasses.replace(settings, crossover_rule=rule))
    continuous, discrete = check_margins(c, system)
    assert continuous.crossover == pytest.approx(c.crossover, rel=1e-6)
    assert abs(continuous.phase_margin - c.phase_margin) < 1.0
    assert abs(discrete.phase_margin - c.phase_margin) < 1.0
    assert discrete.crossover == pytest.approx(c.crossover, rel=0.02)
    assert c.rise_time == pytest.approx({"slow": 7, "medium": 5, "fast": 3}[performance] * ROBOT_Z.TR)
    if rule == "closed-loop":
        assert closed_loop_rise_time(c, system) == pytest.approx(c.rise_time, rel=0.02)  # 0.5 % but at a jump
    else:
        assert c.crossover == pytest.approx(1.8 / c.rise_time, rel=1e-12)
        dc = float(np.real(control.dcgain(system)))
        assert c.gain == pytest.approx(1.9 / (ROBOT_Z.TR * abs(dc)), rel=1e-9)


@pytest.mark.parametrize("performance", ["slow", "medium", "fast"])
@pytest.mark.parametrize("surface", ["soft", "medium", "stiff"])
@pytest.mark.parametrize("rule", ["thesis", "closed-loop"])
def test_shifts_are_the_thesis_closed_forms(plant, performance, surface, rule):
    """On the lumped plant the gain and phase shifts at ωg are eq. 5.34–5.36 (with K_FC = 1.9/(TR
    KP Kdis) under the thesis' rules, ωg/(KP Kdis) under the closed-loop one), the digital delay
    adding ωg τd to the phase shift."""
    settings = DesignSettings(performance=performance, surface=surface, crossover_rule=rule)
    c = design(plant_system(plant, ROBOT_Z), ROBOT_Z.TR, settings)
    sf, w = plant.standard_form(), c.crossover
    TF, TR, xR, TP, xP = c.settings.filter_time, ROBOT_Z.TR, ROBOT_Z.xi, sf["TP"], sf["xi_P"]
    k_fc = (w if rule == "closed-loop" else 1.9 / TR) / (sf["KP"] * ROBOT_Z.Kdis)
    gain = (
        k_fc
        * sf["KP"]
        * ROBOT_Z.Kdis
        * np.sqrt(1 + (sf["tau_e"] * w) ** 2)
        * np.sqrt(1 + (sf["tau_Rz"] * w) ** 2)
        / (
            w
            * np.sqrt(1 + (w * TF) ** 2)
            * np.sqrt((1 - (w * TR) ** 2) ** 2 + 4 * (xR * w * TR) ** 2)
            * np.sqrt((1 - (w * TP) ** 2) ** 2 + 4 * (xP * w * TP) ** 2)
        )
    )
    dg = 20 * np.log10(1 / gain)  # eq. 5.34-5.35
    dphi = (
        (-180 + c.phase_margin)
        + 90
        - np.degrees(
            np.arctan2(-w * TF, 1)
            + np.arctan2(-2 * xR * w * TR, 1 - (w * TR) ** 2)
            + np.arctan2(w * sf["tau_Rz"], 1)
            + np.arctan2(-2 * xP * w * TP, 1 - (w * TP) ** 2)
            + np.arctan2(w * sf["tau_e"], 1)
        )
    )  # eq. 5.36
    dphi += np.degrees(w * c.settings.delay)
    assert c.shifts[0] == pytest.approx(dg, abs=1e-9)
    assert c.shifts[1] == pytest.approx((dphi + 180) % 360 - 180, abs=1e-9)


def test_tangent_process_linearises_like_the_process(models, kr500_cell):
    """The robustness cases scale Ke, fe on the tangent linear process; at scale 1 the cell
    linearised on it equals the cell linearised on the nonlinear process (same slopes, same force);
    scaled, its Ke and fe are the nonlinear model's slopes at the force times the factor."""
    from fswgen.force.linearized import linear_cell, tangent_process
    from fswgen.fsw.environment import load_process
    from fswgen.fsw.process import rates_at
    from fswgen.sim.controller import CascadeController
    from fswgen.sim.plant import Plant

    model = models["kr500_2mt"]
    numeric = NumericModel(model)
    cell, cascade = Plant(numeric, kr500_cell), CascadeController(numeric)
    q0 = seam_start_posture(model.robot)  # the seam's start pose
    process = load_process(PROCESS)
    exact = linear_cell(cell, cascade, q0, 9000.0, process)
    tangent = linear_cell(cell, cascade, q0, 9000.0, tangent_process(process, 9000.0))
    np.testing.assert_allclose(tangent.A, exact.A, rtol=1e-6, atol=1e-6 * np.abs(exact.A).max())
    w = np.array([1.0, 10.0, 115.19])
    np.testing.assert_allclose(tangent.surface_response(w), exact.surface_response(w), rtol=1e-6)
    doubled = tangent_process(process, 9000.0, 2.0).model
    Ke, fe = rates_at(process.model, 9000.0)
    assert (doubled.Ke, doubled.fe) == pytest.approx((2 * Ke, 2 * fe), rel=1e-12)


def test_margins_against_closed_forms():
    """The margins (python-control on the sampled frequency response, the delay in the phase) on
    L = 5/(s(1 + s)(1 + s/10)): crossover from |L(jω)| = 1, i.e. ω²(1 + ω²)(1 + ω²/100) = 25,
    phase margin 90° − atan ω − atan(ω/10) − ω τ, gain margin 11/5 at ω = √10 (no delay); the
    12 ms loop against python-control's polynomial method on the held third-order system."""
    from fswgen.force.design import continuous_margins, discrete_margins

    loop = control.tf([5.0], np.polymul([1.0, 0.0], np.polymul([1.0, 1.0], [0.1, 1.0])))
    roots = np.roots([0.01, 1.01, 1.0, -25.0])  # in ω²
    wc = float(np.sqrt(roots[np.isreal(roots) & (roots.real > 0)].real[0]))
    for delay in (0.0, 0.05):
        m = continuous_margins(loop, delay)
        assert m.crossover == pytest.approx(wc, rel=1e-7)
        pm = 90.0 - np.degrees(np.arctan(wc) + np.arctan(wc / 10) + wc * delay)
        assert m.phase_margin == pytest.approx(pm, abs=1e-6)
    assert continuous_margins(loop, 0.0).gain_margin_db == pytest.approx(20 * np.log10(11 / 5), abs=1e-6)
    held = control.sample_system(loop, 0.012, "zoh")
    gm, pm, _, _, wc_d, _ = control.stability_margins(held, method="poly")  # from the polynomials
    mine = discrete_margins(held, 0.012)
    assert (mine.crossover, mine.phase_margin) == pytest.approx((wc_d, pm), rel=1e-5)
    assert mine.gain_margin_db == pytest.approx(20 * np.log10(gm), abs=1e-4)


def test_margins_at_a_resonance_near_the_crossover():
    """L = k ω0²/(s (s² + 2ζω0 s + ω0²)), ζ = 0.2, ω0 = 10, k = 5: |L| crosses 1 on the steep flank
    of the resonance, where interpolating the 4000-point grid misplaces the crossover by about 1e-5
    (an underdamped cascade, e.g. poles −20, −19 ± 51j, puts such a flank near the force loop's
    crossover). Closed forms: ω²((ω0² − ω²)² + 4ζ²ω0²ω²) = k²ω0⁴, a cubic in ω², and the phase
    margin 90° − atan2(2ζω0ω, ω0² − ω²)."""
    from fswgen.force.design import continuous_margins

    k, zeta, w0 = 5.0, 0.2, 10.0
    loop = control.tf([k * w0**2], [1.0, 2 * zeta * w0, w0**2, 0.0])
    roots = np.roots([1.0, 4 * zeta**2 * w0**2 - 2 * w0**2, w0**4, -(k**2) * w0**4])  # in x = ω²
    (x,) = roots[np.isreal(roots) & (roots.real > 0)].real
    wc = float(np.sqrt(x))
    m = continuous_margins(loop, 0.0)
    assert m.crossover == pytest.approx(wc, rel=1e-10)
    assert m.phase_margin == pytest.approx(90.0 - np.degrees(np.arctan2(2 * zeta * w0 * wc, w0**2 - wc**2)), abs=1e-8)


@pytest.mark.parametrize("kind", ["lumped", "cell"])
def test_designs_stay_stable_with_the_stiffnesses_halved_and_doubled(plant, cell_plant, kind):
    """Every controller, on the plant with Ke, fe and the joints' stiffness and damping scaled by 0.5
    and 2: the 12 ms closed loop's poles inside the unit circle, a margin of at least 10° left."""
    from fswgen.force.design import ROBUSTNESS_SCALES, robustness

    def system(environment: float = 1.0, robot: float = 1.0):
        if kind == "lumped":
            return plant_system(plant.scaled(environment=environment, robot=robot), ROBOT_Z)
        return cell_plant(environment, robot)

    scaled = {(e, r): system(e, r) for e in ROBUSTNESS_SCALES for r in ROBUSTNESS_SCALES}
    for performance in ("slow", "medium", "fast"):
        c = design(system(), ROBOT_Z.TR, DesignSettings(performance=performance))
        cases = robustness(c, scaled)
        assert len(cases) == 4
        for case in cases:
            # the closed loop's poles, independently of robustness()'s own computation
            closed = control.feedback(
                control.ss(c.discrete) * control.sample_system(scaled[case.environment, case.robot], 0.012, "zoh"),
                control.ss(c.filter_discrete),
            )
            assert np.all(np.abs(control.poles(closed)) < 1.0), (performance, case)
            assert case.stable and case.margins is not None
            # the margin shrinks most with a stiffer robot (GPc ≈ KRz at crossover)
            assert case.margins.phase_margin > 10.0, (performance, case)


def test_requests_the_plant_cannot_meet_are_refused(plant):
    quick = DisplacementModel("z", 1.0, 0.002, 0.7, 90, 0, ([1.0], [1.0]), 90, 0)
    with pytest.raises(FswgenError, match=r"position loop|Nyquist"):
        design(plant_system(plant, quick), quick.TR, DesignSettings("fast"))
    with pytest.raises(FswgenError, match="not slow, medium or fast"):
        design(plant_system(plant, ROBOT_Z), ROBOT_Z.TR, DesignSettings(performance="rapid"))


def test_difference_equation_equals_python_control(plant):
    c = design(plant_system(plant, ROBOT_Z), ROBOT_Z.TR, DesignSettings(performance="medium"))
    b, a = difference_equation(c.discrete)
    rng = np.random.default_rng(0)
    u = rng.normal(size=200)
    eq = DifferenceEquation(b, a)
    ours = np.array([eq.step(x) for x in u])
    ref = control.forced_response(c.discrete, T=np.arange(200) * 0.012, U=u).outputs
    np.testing.assert_allclose(ours, ref, rtol=1e-9, atol=1e-12 * np.abs(ref).max())


def test_design_command_and_emitted_controller(tmp_path, cell_dir, kr500_cell, capsys):
    """`fswgen design-force` end to end; the emitted C and numba steps equal the difference equations.
    By default it applies the thesis' rules, and warns that their loop misses Table 5.4's rise time
    on this plant."""
    out = tmp_path / "fast.json"
    with pytest.raises(SystemExit) as exc:
        args = f"design-force --performance fast --surface soft --json {out} --out {tmp_path} --plots {tmp_path}"
        main([*args.split(), "--model-dir", str(cell_dir)])
    assert exc.value.code == 0
    data = json.loads(out.read_text())
    design_data, err = data["design"], capsys.readouterr().err
    assert data["settings"]["crossover_rule"] == "thesis"
    assert design_data["crossover"] == pytest.approx(1.8 / design_data["rise_time"], rel=1e-9)
    assert design_data["achieved_rise_time"] < 0.8 * design_data["rise_time"]
    assert f"rises in {design_data['achieved_rise_time']:.3f} s" in err and "--crossover-rule closed-loop" in err
    assert abs(data["margins"]["discrete"]["phase_margin"] - 55.0) < 1.0
    assert data["plant"]["displacement"]["z"]["fit_percent"] > 90.0
    assert set(data["plant"]["displacement"]) == {"x", "y", "z"}
    assert all((tmp_path / f).read_bytes().startswith(b"\x89PNG") for f in ("bode.png", "nichols.png"))
    lib = tmp_path / "libforce.so"
    flags = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-fPIC", "-shared"]
    subprocess.run(["gcc", *flags, "-o", str(lib), str(tmp_path / "kr500_2mt_force.c")], check=True)
    c_lib = ctypes.CDLL(str(lib))
    c_lib.kr500_2mt_force_step.restype = ctypes.c_double
    state = (ctypes.c_double * 16)()
    c_lib.kr500_2mt_force_init(state, ctypes.c_double(2000.0))
    module = import_generated(tmp_path / "kr500_2mt_force.py", "kr500_2mt_force")
    nb_state = module.force_init(2000.0)
    d = data["discrete"]
    controller = DifferenceEquation(d["controller"]["b"], d["controller"]["a"])
    filt = DifferenceEquation(d["filter"]["b"], d["filter"]["a"])
    filt.reset(2000.0, 2000.0)
    rng = np.random.default_rng(1)
    for fz in 2000 + 3000 * rng.random(60):
        expected = controller.step(9000.0 - filt.step(fz))
        assert c_lib.kr500_2mt_force_step(state, ctypes.c_double(9000.0), ctypes.c_double(fz)) == pytest.approx(
            expected, rel=1e-12, abs=1e-15
        )
        assert module.force_step(nb_state, 9000.0, fz) == pytest.approx(expected, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("surface", ["soft", "stiff"])
def test_force_controlled_seam_rise_times(tmp_path, cell_dir, kr500_cell, plant, cell_plant, surface):
    """Closed loop on the nonlinear process (eq. 4.52), 2000 → 9000 N, controllers designed on the
    linearised cell (``design-force``'s default plant): each rise time within 25 % of its target
    (7, 5, 3 TR), ordered as designed; the overshoot no more than the designed margin gives the
    12 ms linear loop, and for the soft surface (55°) no more than a second-order loop with that
    margin (13.3 %; for 65° the linear loops themselves overshoot 6.7–7.6 % against the
    second-order 4.7 %: the cell is not second order); the force settles on 9 kN. The spindle
    oscillation is off: it is a disturbance, not the response (Az = 1250 N would add ±14 %)."""
    from fswgen.force.design import closed_loop_overshoot, controller_json, implied_overshoot

    seam = tmp_path / "seam.csv"
    with pytest.raises(SystemExit):
        main(["trajectory", "linear", "--duration", "2.0", "--out", str(seam)])
    process = tmp_path / "flat.yaml"
    process.write_text(_without_spindle(PROCESS.read_text()))
    system = cell_plant()
    rises = {}
    for performance in ("slow", "medium", "fast"):
        spec = tmp_path / f"{performance}.json"
        c = design(
            system, ROBOT_Z.TR, DesignSettings(performance=performance, surface=surface, crossover_rule="closed-loop")
        )
        spec.write_text(json.dumps(controller_json(c, plant, {"z": ROBOT_Z}, check_margins(c, system), {})))
        log = tmp_path / f"{performance}.csv"
        with pytest.raises(SystemExit) as exc:
            args = (
                f"simulate --trajectory {seam} --process {process} --force-control {spec} --observer none --out {log}"
            )
            main([*args.split(), "--model-dir", str(cell_dir)])
        assert exc.value.code == 0
        table = np.genfromtxt(log, delimiter=",", names=True)
        t, fz = table["t"], table["Fz"]
        after = t >= 0.2
        t10 = t[after][np.argmax(fz[after] >= 2700.0)]
        t90 = t[after][np.argmax(fz[after] >= 8300.0)]
        rises[performance] = t90 - t10
        overshoot = 100 * (fz.max() - 9000.0) / 7000.0
        linear = closed_loop_overshoot(c, system)
        print(
            f"{performance}/{surface}: rise {rises[performance]:.3f} s (target {c.rise_time:.3f} s), overshoot "
            f"{overshoot:.1f} % (linear loop {linear:.1f} %, second order {implied_overshoot(c.phase_margin):.1f} %)"
        )
        assert rises[performance] == pytest.approx(c.rise_time, rel=0.25), (performance, rises, c.rise_time)
        assert overshoot <= linear + 0.5
        if surface == "soft":
            assert overshoot <= implied_overshoot(c.phase_margin)
        assert np.mean(fz[t >= 1.4]) == pytest.approx(9000.0, rel=0.01)  # the last 0.6 s
    assert rises["slow"] > rises["medium"] > rises["fast"]


def test_compensation_together_with_force_control(tmp_path, cell_dir, kr500_simplified_cell, plant, cell_plant):
    """Hybrid control (force in z, position in x, y) with the observer-based compensation on x, y:
    the tool-path error in x, y shrinks ≥ 10× while the force stays as well controlled."""
    from fswgen.force.design import controller_json

    seam = tmp_path / "seam.csv"
    with pytest.raises(SystemExit):
        main(["trajectory", "linear", "--duration", "2.0", "--out", str(seam)])
    system = cell_plant()
    c = design(system, ROBOT_Z.TR, DesignSettings(performance="medium", crossover_rule="closed-loop"))
    spec = tmp_path / "medium.json"
    spec.write_text(json.dumps(controller_json(c, plant, {"z": ROBOT_Z}, check_margins(c, system), {})))
    runs = {}
    for flag in ([], ["--compensate"]):
        log = tmp_path / f"log{len(flag)}.csv"
        with pytest.raises(SystemExit) as exc:
            args = f"simulate --trajectory {seam} --process {PROCESS} --force-control {spec} --noise --out {log}"
            main([*args.split(), *flag, "--model-dir", str(cell_dir)])
        assert exc.value.code == 0
        table = np.genfromtxt(log, delimiter=",", names=True)
        keep = table["t"] >= 1.4  # the last 0.6 s
        xy = np.hypot(table["Px"] - table["Pxd"], table["Py"] - table["Pyd"])[keep]
        runs[len(flag)] = (np.sqrt(np.mean(xy**2)), np.mean(table["Fz"][keep]), np.std(table["Fz"][keep]))
    (plain, _, s0), (compensated, f1, s1) = runs[0], runs[1]
    print(f"x-y tool path RMS {1000 * plain:.3f} mm without, {1000 * compensated:.3f} mm with compensation")
    assert compensated * 10 <= plain
    assert f1 == pytest.approx(9000.0, rel=0.01) and s1 <= 1.3 * s0 + 10.0


def test_disturbance_oscillation_matches_the_linear_prediction(models, kr500_cell, tmp_path):
    """The zero-force-position disturbance Z0 = Zcon + dΦ sin(ωΦ t), dΦ = 0.14 mm, ωΦ = 115.19 rad/s
    (eq. 5.97–5.100) under force control: the force oscillation equals |S(jωΦ) GP0(jωΦ)| dΦ within
    15 %, GP0 from the linearised cell (fswgen.force.linearized), S from the 12 ms loop of the fast
    controller designed on it (the thesis' Fig. 5.33);
    its spectrum peak sits at Ω/60 = 18.33 Hz. Coulomb friction off: its stiction at the tiny joint
    rates of the oscillation adds ~30 % that no linear model has (measured: 382 N vs 296 N)."""
    import dataclasses

    from fswgen.force.design import loops
    from fswgen.force.linearized import linear_cell
    from fswgen.force.loop import ForceLoop
    from fswgen.fsw.environment import load_process
    from fswgen.fsw.spectrum import amplitude_spectrum
    from fswgen.robot.description import Drives, Friction
    from fswgen.sim.controller import CascadeController
    from fswgen.sim.plant import Plant
    from fswgen.sim.simulator import simulate

    model = models["kr500_2mt"]
    d = model.robot.drives
    viscous = tuple(Friction(0.0, f.Fv) for f in d.friction)
    drives = Drives(d.ratio, d.rotor_inertia, d.stiffness, d.damping, d.torque_constant, viscous)
    robot = dataclasses.replace(
        model.robot, friction=tuple(Friction(0.0, f.Fv) for f in model.robot.friction), drives=drives
    )
    numeric = NumericModel(dataclasses.replace(model, robot=robot))
    cell = Plant(numeric, kr500_cell)
    cascade = CascadeController(numeric)
    process_file = tmp_path / "disturbed.yaml"
    process_file.write_text(
        _without_spindle(PROCESS.read_text())
        .replace("amplitude: 0.0    # m", "amplitude: 1.4e-4")
        .replace("omega: 0.0        # rad/s", "omega: 115.19")
    )
    process = load_process(process_file)
    assert process.amplitude == 1.4e-4 and process.spindle.amplitude == 0.0
    seam = linear_seam(robot, SeamSettings(duration=3.0, ramp=0.0))
    linear = linear_cell(cell, cascade, seam.q[0], 9000.0, process)
    system = linear.command_system()
    c = design(
        system, ROBOT_Z.TR, DesignSettings(performance="fast", crossover_rule="closed-loop")
    )  # the thesis' Fig. 5.33
    b, a = difference_equation(c.discrete)
    bf, af = difference_equation(c.filter_discrete)
    loop = ForceLoop(DifferenceEquation(b, a), DifferenceEquation(bf, af), lambda t: 9000.0)
    loop.start(9000.0)
    log = simulate(cell, cascade, seam, process=process, correction=loop, initial_force=9000.0)
    w = 115.19
    keep = log.t >= 1.0
    t, fz = log.t[keep], log.fz_measured[keep]
    basis = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t), t])
    amplitude = float(np.hypot(*np.linalg.lstsq(basis, fz, rcond=None)[0][:2]))
    gp0 = linear.surface_response(np.array([w]))[0]
    sensitivity = 1.0 / (1.0 + complex(loops(c, system)[1](np.exp(1j * w * 0.012))))
    predicted = abs(sensitivity * gp0) * 1.4e-4
    print(f"force oscillation {amplitude:.0f} N, linear prediction {predicted:.0f} N (|S| = {abs(sensitivity):.3f})")
    assert amplitude == pytest.approx(predicted, rel=0.15)
    peak = amplitude_spectrum(fz, 0.012, 1).peaks[0][0]
    assert peak == pytest.approx(1100 / 60, abs=0.1)


def test_force_control_acts_along_a_tilted_tool(models, kr500_cell, cell_plant):
    """A tool tilted by 5° (FSW's tilt angle) holding still on the workpiece, 2000 → 9000 N: the
    force loop moves the tool along its own axis −z7 (force control in z of the tool frame), not
    along the tool axis, and the sensor's axial force settles on the reference."""
    from fswgen.force.loop import ForceLoop, pressing_direction
    from fswgen.fsw.environment import load_process
    from fswgen.kinematics.inverse_geometry import inverse_geometric_model
    from fswgen.kinematics.reference_trajectories import TOOL_DOWN
    from fswgen.kinematics.trajectory import Trajectory
    from fswgen.kinematics.transforms import frame_transform
    from fswgen.sim.controller import CascadeController
    from fswgen.sim.plant import Plant
    from fswgen.sim.simulator import simulate

    model = models["kr500_2mt"]
    robot, numeric = model.robot, NumericModel(model)
    tilt = np.radians(5.0)
    rotation = np.array([[np.cos(tilt), 0, np.sin(tilt)], [0, 1, 0], [-np.sin(tilt), 0, np.cos(tilt)]])
    pose = np.eye(4)
    pose[:3, :3] = rotation @ TOOL_DOWN
    pose[:3, 3] = SeamSettings().start
    q0 = np.array(inverse_geometric_model(robot, pose, near=SeamSettings().near_for(robot, pose[:3, 3]))[0].q)
    t = np.arange(round(2.5 / CYCLE) + 1) * CYCLE
    hold = Trajectory("hold", t, np.tile(q0, (t.size, 1)), np.zeros((t.size, 6)), np.zeros((t.size, 6)))
    c = design(cell_plant(), ROBOT_Z.TR, DesignSettings(performance="medium", crossover_rule="closed-loop"))
    b, a = difference_equation(c.discrete)
    bf, af = difference_equation(c.filter_discrete)
    direction = pressing_direction(robot, hold)
    reference = lambda t: 9000.0 if t >= 0.2 else 2000.0  # noqa: E731
    loop = ForceLoop(DifferenceEquation(b, a), DifferenceEquation(bf, af), reference, direction)
    loop.start(2000.0)
    process = load_process(PROCESS)
    log = simulate(
        Plant(numeric, kr500_cell),
        CascadeController(numeric),
        hold,
        process=process,
        correction=loop,
        initial_force=2000.0,
    )
    axis = direction(0.0)
    assert np.degrees(np.arccos(-axis[2])) == pytest.approx(5.0, abs=1e-6)
    moved = frame_transform(robot, log.theta_l[-1])[:3, 3] - frame_transform(robot, log.theta_l[0])[:3, 3]
    angle = np.degrees(np.arccos(moved @ axis / np.linalg.norm(moved)))
    print(f"moved {1000 * np.linalg.norm(moved):.2f} mm at {angle:.3f} deg from the tool axis")
    assert angle < 0.5
    assert np.mean(log.fz_measured[log.t >= 2.0]) == pytest.approx(9000.0, rel=0.01)


MEASURED = Path(__file__).resolve().parents[1] / "robots" / "displacements" / "kr500_2mt.yaml"
TABLE_5_2_Z = (0.9876, 0.0952, 0.6811)  # Kdis, TR, xi_R (thesis Table 5.2)


def _phase_margin_by_hand(controller_tf, filter_time: float, delay: float, plant_z) -> float:
    """180° + arg L(jω_c) − ω_c τ at |L(jω_c)| = 1, L = G_FC G_filter G_R G_Pc with G_R written
    from Table 5.2 (not from the file) and evaluated with numpy, the crossover by brentq."""
    from scipy.optimize import brentq

    Kdis, TR, xi = TABLE_5_2_Z
    num, den = (np.atleast_1d(np.squeeze(v)) for v in control.tfdata(controller_tf))
    gpc_num, gpc_den = (np.atleast_1d(np.squeeze(v)) for v in control.tfdata(plant_z.gpc()))

    def loop(w: float) -> complex:
        s = 1j * w
        return (
            np.polyval(num, s)
            / np.polyval(den, s)
            / (1 + filter_time * s)
            * Kdis
            / (1 + 2 * xi * TR * s + TR**2 * s**2)
            * np.polyval(gpc_num, s)
            / np.polyval(gpc_den, s)
        )

    wc = brentq(lambda w: abs(loop(w)) - 1.0, 1e-3, 1e3)
    return 180.0 + np.degrees(np.angle(loop(wc))) - np.degrees(wc * delay)


@pytest.mark.parametrize("performance", ["slow", "medium", "fast"])
def test_designs_on_the_measured_displacement_model_meet_their_margin(models, kr500_cell, cell_dir, performance):
    """design-force --displacement (Table 5.2): the rise time follows the measured TR (Table 5.4:
    7, 5, 3 x 0.0952 s) and the margin, recomputed by hand on the measured plant, is the soft
    surface's 55 deg; the margins on the simulated cell are reported too."""
    from fswgen.force.cell_design import design_force_controller
    from fswgen.force.design import DesignSettings

    settings = DesignSettings(performance=performance, surface="soft", crossover_rule="closed-loop")
    result = design_force_controller(
        models["kr500_2mt"].robot, settings, PROCESS, 9000.0, "measured", cell_dir, None, MEASURED
    )
    factor = {"slow": 7, "medium": 5, "fast": 3}[performance]
    assert result.controller.rise_time == pytest.approx(factor * TABLE_5_2_Z[1], rel=1e-9)
    by_hand = _phase_margin_by_hand(result.controller.continuous, settings.filter_time, settings.delay, result.lumped)
    assert by_hand == pytest.approx(55.0, abs=0.2)
    assert result.margins[0].phase_margin == pytest.approx(by_hand, abs=0.05)
    assert set(result.other_margins) == {"cell"} and not result.warnings
    assert result.data["source"]["displacement"] == str(MEASURED)


def test_a_cell_design_is_checked_on_the_measured_model(tmp_path, cell_dir, kr500_cell, capsys):
    """Designed on the simulated cell (four times faster than the real position loop), the fast
    soft controller has a negative margin on the measured model: design-force says so."""
    with pytest.raises(SystemExit) as exc:
        main(
            [
                *f"design-force --performance fast --surface soft --plant cell --displacement {MEASURED}".split(),
                *["--model-dir", str(cell_dir), "--quiet"],
            ]
        )
    out, err = capsys.readouterr()
    assert exc.value.code == 0
    assert "warning: designed on the linearised cell in contact while a measured displacement model" in err
    line = next(x for x in out.splitlines() if x.startswith("the same controller on the measured plant"))
    assert float(line.split("phase margin ")[1].split(" deg")[0]) < -20.0 and line.endswith("UNSTABLE")


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("format: fswgen-displacement/1\nx: {Kdis: 1, TR: 0.1, xi: 0.7}", "z: the axial direction's model is required"),
        ("format: fswgen-displacement/1\nz: {Kdis: 1, TR: -0.1, xi: 0.7}", "z.TR: must be a positive number"),
        ("format: fswgen-displacement/1\nz: {Kdis: 1, TR: 0.1}", "z: expected {Kdis, TR, xi}"),
        ("z: {Kdis: 1, TR: 0.1, xi: 0.7}", "format: expected fswgen-displacement/1"),
    ],
)
def test_bad_displacement_files(tmp_path, text, words):
    from fswgen.errors import FswgenError
    from fswgen.force.displacement_file import load_displacement

    path = tmp_path / "d.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(FswgenError, match=words.replace("{", r"\{").replace("}", r"\}")):
        load_displacement(path)


def test_identify_displacement_recovers_a_known_loop_and_feeds_the_design(tmp_path, capsys):
    """Steps of 2 mm through the thesis' z model (Table 5.2) sampled at 12 ms with 10 um noise:
    identify-displacement recovers Kdis, TR, xi within 3 of its standard deviations, and writes a
    file that design-force --displacement reads."""
    from fswgen.force.displacement_file import load_displacement

    Kdis, TR, xi = TABLE_5_2_Z
    t = np.arange(0, 84) * 0.012
    u = np.where(t >= 0.1, 2e-3, 0.0)
    y = control.forced_response(control.tf([Kdis], [TR**2, 2 * xi * TR, 1.0]), t, u).outputs
    y = y + np.random.default_rng(4).normal(0.0, 1e-5, t.size)
    path = tmp_path / "steps.csv"
    path.write_text(
        "t,Zd,Zc\n" + "".join(f"{float(a)!r},{float(b)!r},{float(c)!r}\n" for a, b, c in zip(t, u, y, strict=True))
    )
    with pytest.raises(SystemExit) as exc:
        main(["identify-displacement", str(path), "--out", str(tmp_path / "d.yaml")])
    assert exc.value.code == 0 and "fit [%]" in capsys.readouterr().out
    from fswgen.force.displacement_file import identify_displacement

    model, std = identify_displacement(path)["z"]
    for value, true, name in ((model.Kdis, Kdis, "Kdis"), (model.TR, TR, "TR"), (model.xi, xi, "xi")):
        assert abs(value - true) <= 3 * std[name] and std[name] < 0.05 * true
    loaded = load_displacement(tmp_path / "d.yaml")["z"]
    assert loaded.fit_percent > 95.0
    assert abs(loaded.TR - model.TR) < 1e-5 * model.TR


def test_lumped_parameters_along_a_seam_equal_pinocchios(tmp_path, cell_dir, kr500_cell, robots, capsys):
    """design-force --along (Fig. 5.3): KRz, fRz, MRz = eᵀ J⁻ᵀ A J⁻¹ e (eq. 5.8–5.11) at every
    sample, recomputed with Pinocchio's Jacobian and inertia matrix, in the report's intervals."""
    import pinocchio as pin
    from pinocchio_reference import pinocchio_model

    from fswgen.kinematics.trajectory import read_trajectory

    seam = tmp_path / "seam.csv"
    with pytest.raises(SystemExit):
        main(["trajectory", "linear", "--duration", "1.2", "--out", str(seam), "--quiet"])
    report = tmp_path / "c.json"
    with pytest.raises(SystemExit) as exc:
        main(["design-force", "--along", str(seam), "--json", str(report), "--model-dir", str(cell_dir), "--quiet"])
    assert exc.value.code == 0 and "lumped model along" in capsys.readouterr().out
    intervals = json.loads(report.read_text())["along"]["intervals"]
    robot = robots["kr500_2mt"]
    model, ids = pinocchio_model(robot)
    data = model.createData()
    values = {"KRz": [], "fRz": [], "MRz": []}
    for q in read_trajectory(seam, 6).q:
        pin.framesForwardKinematics(model, data, q)
        tool = ids[robot.tool_frame]
        J = pin.computeFrameJacobian(model, data, q, tool, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        e = np.concatenate([data.oMf[tool].rotation[:, 2], np.zeros(3)])
        w = np.linalg.solve(J, e)  # J⁻¹ e
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T - np.diag(model.armature)  # M(q) without rotor inertia
        for name, A in (("KRz", np.diag(robot.drives.stiffness)), ("fRz", np.diag(robot.drives.damping)), ("MRz", M)):
            values[name].append(float(w @ A @ w))
    for name, v in values.items():
        assert intervals[name] == pytest.approx([min(v), max(v)], rel=1e-9)


def test_the_thesis_medium_controller_eq_5_56(tmp_path):
    """Eq. 5.56, G_med = 1.446e-5 (1 + 1.1898 s) / (s (1 + 6.3242 s)), on the thesis' plant as its
    text supports it (docs/force-control.md): G_R from Table 5.2 (z), the lumped model of Fig. 5.3
    (KP 1.4e6 N/m, MRz 1550 kg, ωP 64 rad/s, ξP 1.8, whence KRz + Ke = MRz ωP², Ke KRz = KP (KRz +
    Ke), fRz + fe = 2 ξP √(MRz (KRz + Ke)); the larger root is Ke). With the crossover rule
    ωg = 1.8/tr and the published K_FC (its rule is lost), the medium/soft design is a lag stage
    whose T1 and T2 are within 10 % of eq. 5.56 and whose margin is 55°."""
    import dataclasses
    import math

    from fswgen.force.displacement_file import load_displacement
    from fswgen.force.plant import LumpedZ

    measured = load_displacement(Path(__file__).resolve().parents[1] / "robots" / "displacements" / "kr500_2mt.yaml")
    MRz, wP, KP, xiP = 1550.0, 64.0, 1.4e6, 1.8
    total = MRz * wP**2
    root = math.sqrt(total**2 - 4 * KP * total)
    Ke, KRz = (total + root) / 2, (total - root) / 2
    fRz = 1354.0  # the bundled KR500's, N s/m: small beside fe
    plant = LumpedZ(KRz, fRz, MRz, Ke, 2 * xiP * math.sqrt(MRz * total) - fRz)
    assert plant.standard_form()["KP"] == pytest.approx(KP, rel=1e-9)
    settings = DesignSettings(performance="medium", surface="soft", gain=1.446e-5, filter_time=0.0)
    c = design(plant_system(plant, measured["z"]), measured["z"].TR, settings)
    assert c.structure == "lag" and c.gain == 1.446e-5
    ((T1, T2),) = c.stages
    assert pytest.approx(1.1898, rel=0.10) == T1 and pytest.approx(6.3242, rel=0.10) == T2
    continuous, _ = check_margins(c, plant_system(plant, measured["z"]))
    assert continuous.phase_margin == pytest.approx(55.0, abs=0.5)
    print(f"eq. 5.56 reproduced: T1 {T1:.4f} (1.1898), T2 {T2:.4f} (6.3242), crossover {c.crossover:.3f} rad/s")
    # the whole thesis rule, K_FC = 1.9/(TR KP Kdis) reconstructed from this one controller: all
    # three of eq. 5.56's parameters within 10 %, and the margin
    rule = design(plant_system(plant, measured["z"]), measured["z"].TR, dataclasses.replace(settings, gain=None))
    ((T1, T2),) = rule.stages
    assert pytest.approx(1.446e-5, rel=0.10) == rule.gain
    assert pytest.approx(1.1898, rel=0.10) == T1 and pytest.approx(6.3242, rel=0.10) == T2
    assert check_margins(rule, plant_system(plant, measured["z"]))[0].phase_margin == pytest.approx(55.0, abs=0.5)


def test_the_cartesian_matrix_of_a_redundant_arm_is_its_least_kinetic_energy(tmp_path):
    """cartesian_matrix(J, A) = (J A⁻¹ Jᵀ)⁻¹, the form lumped_z uses for n > 6: on the Panda (7 axes,
    Pinocchio's J and crba M at random q) ẋᵀ Λ ẋ is the least q̇ᵀ M q̇ over the joint rates with
    J q̇ = ẋ (Gauss's principle, solved here through M's Cholesky factor and a pseudo-inverse), and
    on the KR500 (square J) it equals eq. 5.11's J⁻ᵀ A J⁻¹ for M, Kr and D."""
    import pinocchio as pin
    from pinocchio_reference import pinocchio_model
    from support import panda_robot

    from fswgen.force.plant import cartesian_matrix
    from fswgen.robot import load_robot
    from fswgen.robot.robot_file import bundled_robot_path

    rng = np.random.default_rng(8)
    for robot in (load_robot(bundled_robot_path("kr500_2mt")), panda_robot(tmp_path)):
        model, ids = pinocchio_model(robot)
        data = model.createData()
        tool = ids[robot.tool_frame]
        for _ in range(10):
            q = np.array([rng.uniform(lo, hi) for lo, hi in robot.limits.q])
            M = pin.crba(model, data, q)
            M = np.triu(M) + np.triu(M, 1).T
            pin.framesForwardKinematics(model, data, q)
            J = pin.computeFrameJacobian(model, data, q, tool, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            if robot.n == 6:
                Ji = np.linalg.inv(J)
                for A in (M, np.diag(robot.drives.stiffness), np.diag(robot.drives.damping)):
                    expected = Ji.T @ A @ Ji
                    np.testing.assert_allclose(cartesian_matrix(J, A), expected, atol=1e-7 * np.abs(expected).max())
                continue
            Lam = cartesian_matrix(J, M)
            L = np.linalg.cholesky(M)  # q̇ᵀ M q̇ = |Lᵀ q̇|²: the least-norm u = Lᵀ q̇ with J L⁻ᵀ u = ẋ
            for _ in range(3):
                xd = rng.normal(size=6)
                u = np.linalg.pinv(J @ np.linalg.inv(L.T)) @ xd
                assert float(u @ u) == pytest.approx(float(xd @ Lam @ xd), rel=1e-8)


def test_a_design_pose_out_of_reach_is_a_one_line_error(tmp_path, capsys):
    """design-force and tune-cell make the cell's steps at the seam's start: one the robot cannot
    reach within its limits is a one-line error naming the point and --start, exit code 2, and no
    file is written (before the model or the cell is built)."""
    measured = Path(__file__).resolve().parents[1] / "robots" / "displacements" / "kr500_2mt.yaml"
    for command in (
        ["design-force", "--json", str(tmp_path / "c.json")],
        ["tune-cell", "--displacement", str(measured), "--out", str(tmp_path / "t.yaml")],
    ):
        with pytest.raises(SystemExit) as exc:
            main([*command, "--start", "10,0,0", "--quiet"])
        err = capsys.readouterr().err.strip()
        assert exc.value.code == 2 and len(err.splitlines()) == 1, err
        assert "the design pose, the tool down at the seam start (10, 0, 0) m" in err and "--start x,y,z" in err
    assert not list(tmp_path.iterdir())
