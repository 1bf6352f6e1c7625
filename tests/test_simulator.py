"""The closed-loop cell: interpolation and tracking of the identification trajectory."""

from __future__ import annotations

import numpy as np
import pytest

from fswgen.dynamics.numeric import NumericModel
from fswgen.errors import FswgenError
from fswgen.kinematics.reference_trajectories import identification_trajectory
from fswgen.kinematics.trajectory import Trajectory
from fswgen.sim.controller import CascadeController, gains_from_poles
from fswgen.sim.plant import Plant
from fswgen.sim.simulator import SimSettings, hermite, simulate, static_link_position


@pytest.fixture(scope="module")
def cell(models, kr500_cell):
    return NumericModel(models["kr500_2mt"]), kr500_cell


def test_hermite_interpolation_hits_the_samples_and_is_smooth(robots):
    traj = identification_trajectory(robots["kr500_2mt"], duration=3.0)
    for k in (0, 10, 100):
        q, qd, qdd = hermite(traj, traj.t[k])
        np.testing.assert_allclose(q, traj.q[k], atol=1e-14)
        np.testing.assert_allclose(qd, traj.qd[k], atol=1e-12)
        np.testing.assert_allclose(qdd, traj.qdd[k], atol=1e-12)
    q, _, _ = hermite(traj, traj.t[20] + 0.006)  # mid-interval: close to the sampled curve
    assert np.max(np.abs(q - 0.5 * (traj.q[20] + traj.q[21]))) < 1e-3


def test_tracking_of_the_identification_trajectory(robots, cell):
    """Without force: joint tracking error of the motor side and of the link (documented bound)."""
    numeric, module = cell
    traj = identification_trajectory(robots["kr500_2mt"], duration=15.0)
    plant = Plant(numeric, module)
    log = simulate(plant, CascadeController(numeric), traj, settings=SimSettings())
    desired = hermite(traj, log.t)[0]
    motor_error = np.max(np.abs(log.theta_l - desired))
    static = np.array([static_link_position(plant, d) for d in desired])  # Kr (θl − q) = G(q) + T_extra
    deflection = np.max(np.abs(static - desired))
    link_error = np.max(np.abs(log.q - static))
    # measured on the 15 s trajectory: motor side 0.46 mrad (axis 5); the static deflection under
    # the arm's and spindle's weight 9.8 mrad (axis 5: G5 ≈ 2 kN m on K5 = 0.2 MN m/rad); the link
    # beyond it 4.7 mrad (axis 5: the spindle's inertia on that soft joint)
    assert motor_error < 1e-3, motor_error  # rad: the cascade with the model feed-forward
    assert deflection < 0.011, deflection
    assert link_error < 6e-3, link_error  # the dynamic deflection under inertia
    assert log.t.size == round(15.0 / 0.012) + 1
    tool_error = np.max(np.linalg.norm(log.tool - log.tool_desired, axis=1))
    assert tool_error < 0.02  # m (17.4 mm measured: the deflection the motor-side loop cannot see)


def test_measurements_are_quantised_and_noisy(robots, cell):
    numeric, module = cell
    traj = identification_trajectory(robots["kr500_2mt"], duration=15.0).until(0.12)
    plant = Plant(numeric, module)
    settings = SimSettings(encoder_resolution=1e-5, current_noise=0.05, force_noise=20.0, seed=3)
    log = simulate(plant, CascadeController(numeric), traj, lambda t: np.array([0, 0, -9000.0, 0, 0, 0]), settings)
    steps = log.theta_l / 1e-5
    np.testing.assert_allclose(steps, np.round(steps), atol=1e-6)
    assert np.std(log.fz_measured - 9000.0) == pytest.approx(20.0, rel=0.6)


def test_simulate_command_writes_the_log(tmp_path, capsys, monkeypatch, robots, cell_dir, kr500_simplified_cell):
    """The command on the session's compiled cell (``--model-dir``): same text, numba's cache reused."""
    import csv

    from fswgen.cli import main
    from fswgen.kinematics.reference_trajectories import SeamSettings, linear_seam
    from fswgen.kinematics.trajectory import trajectory_csv

    monkeypatch.chdir(tmp_path)
    short = linear_seam(robots["kr500_2mt"], SeamSettings(duration=0.3, ramp=0.0)).until(0.2)  # 0.2 s at full speed
    (tmp_path / "seam.csv").write_text(trajectory_csv(short))
    with pytest.raises(SystemExit) as exc:
        args = "simulate --trajectory seam.csv --wrench Fz=9000@0.1 --out log.csv --plots p --model-dir"
        main([*args.split(), str(cell_dir)])
    assert exc.value.code == 0, capsys.readouterr().err
    rows = list(csv.DictReader((tmp_path / "log.csv").open()))
    assert len(rows) == short.t.size
    assert all((tmp_path / "p" / f).read_bytes().startswith(b"\x89PNG") for f in ("force.png", "tool_path.png"))
    header = list(rows[0])
    base = header.index("Pz")
    assert [h for h in header if h.startswith(("thetal", "dthetal"))] == [f"thetal{j}" for j in range(1, 7)] + [
        f"dthetal{j}" for j in range(1, 7)
    ]
    assert header[:3] == ["t", "q1", "q2"] and header[base - 5 : base + 1] == ["Pxd", "Pyd", "Pzd", "Px", "Py", "Pz"]
    assert header[base + 1 :] == (
        [f"qhat{j}" for j in range(1, 7)]
        + [f"{c}_hat" for c in ("Fx", "Fy", "Fz", "Cx", "Cy", "Cz")]
        + ["Px_hat", "Py_hat", "Pz_hat"]
    )  # the default simplified observer
    fz = [float(r["Fz"]) for r in rows]
    assert fz[0] == 0.0 and fz[-1] == 9000.0 and float(rows[-1]["Fzm"]) == 9000.0
    # the tool is pushed back (up, along +z0) by the 9 kN reaction: the true path leaves the desired one
    assert float(rows[-1]["Pz"]) > float(rows[-1]["Pzd"])
    # the summary splits the tool-path error into its parts across and along the tool axis z7
    import re

    from fswgen.kinematics.transforms import frame_transform

    captured = capsys.readouterr()
    out = captured.out
    assert "fswgen: simplifying the model for the observer" in captured.err
    assert "the cell module kr500_2mt_cell_simplified" in captured.err  # compiling it or loading it
    assert "fswgen: simulating 0.192 s (17 points of 12 ms)" in captured.err
    printed = re.search(r"across the tool axis RMS ([0-9.]+) mm.*along it RMS ([0-9.]+) mm", out)
    table = np.array([[float(r[c]) for c in ("Px", "Py", "Pz", "Pxd", "Pyd", "Pzd")] for r in rows])
    q = np.array([[float(r[f"q{j}"]) for j in range(1, 7)] for r in rows])
    error, axis = table[:, :3] - table[:, 3:], frame_transform(robots["kr500_2mt"], q)[:, :3, 2]
    along = np.sum(error * axis, axis=1)
    across = np.linalg.norm(np.cross(error, axis), axis=1)  # |e x z7|: the distance from the axis
    assert float(printed.group(1)) == pytest.approx(1000 * np.sqrt(np.mean(across**2)), abs=2e-3)
    assert float(printed.group(2)) == pytest.approx(1000 * np.sqrt(np.mean(along**2)), abs=2e-3)


@pytest.mark.parametrize(
    ("spec", "words"), [("Fq=1", "not COMPONENT=VALUE"), ("Fz=abc", "not a number"), ("missing.csv", "no such file")]
)
def test_bad_wrench_specifications(spec, words):
    from fswgen.errors import FswgenError
    from fswgen.sim.wrench import parse_wrench

    with pytest.raises(FswgenError, match=words):
        parse_wrench(spec)


def test_a_diverging_cell_is_a_one_line_error(tmp_path, capsys, monkeypatch, robots, cell_dir, kr500_cell):
    """A cascade far too fast for the 0.5 ms velocity loop (poles at -600, -2000, -4000 rad/s) makes
    the cell's state blow up: simulate stops with one line naming the robot file, the field, the
    time and the velocity loop's Kv T λ with the pole scale that would hold, exit code 2, no
    traceback and no log written."""
    from fswgen.cli import main
    from fswgen.kinematics.reference_trajectories import SeamSettings, linear_seam
    from fswgen.kinematics.trajectory import trajectory_csv

    monkeypatch.chdir(tmp_path)
    short = linear_seam(robots["kr500_2mt"], SeamSettings(duration=0.3, ramp=0.0)).until(0.2)
    (tmp_path / "seam.csv").write_text(trajectory_csv(short))
    with pytest.raises(SystemExit) as exc:
        args = (
            "simulate --trajectory seam.csv --observer none --poles=-600,-2000,-4000 --out log.csv --quiet --model-dir"
        )
        main([*args.split(), str(cell_dir)])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert "kr500_2mt.yaml: drives: the simulated cell diverged at t = " in err
    assert "velocity loop reaches Kv T λ = " in err and "the poles (-600, -2000, -4000) scaled by 0.0" in err
    assert not (tmp_path / "log.csv").exists()


def test_the_velocity_loop_gain_bounds_the_cascade(cell):
    """Kv T λ (λ the largest eigenvalue of (NᵀIaN)⁻¹Me) is the sampled velocity loop's gain at its
    Nyquist frequency: poles that give the KR500 with its spindle at a hold pose 1 or 1.7 hold it, at
    3 the motor currents blow up within a period (the bare arm still holds at 3: the rotor-only
    bound of 2 is approximate)."""
    from fswgen.sim.controller import inertia_ratio

    numeric, module = cell
    plant = Plant(numeric, module)
    q0 = np.radians([0.0, -60.0, 100.0, 0.0, 50.0, 0.0])
    lam = float(inertia_ratio(numeric, q0)[0])
    t = np.arange(0.0, 0.2 + 1e-9, 0.012)
    hold = Trajectory("hold", t, np.tile(q0, (t.size, 1)), np.zeros((t.size, 6)), np.zeros((t.size, 6)))
    # from the static deflection with the motors turning at 1e-4 rad/s: a seed for any unstable mode
    x0 = np.concatenate([static_link_position(plant, q0), np.zeros(6), q0, np.full(6, 1e-4)])
    kv = gains_from_poles((-15.0, -50.0, -80.0))[1]
    for target in (1.0, 1.7, 3.0):
        scale = target / (kv * 0.0005 * lam)
        controller = CascadeController(numeric, poles=(-15.0 * scale, -50.0 * scale, -80.0 * scale))
        np.testing.assert_allclose(controller.velocity_loop_gain(q0), target, rtol=1e-12)
        if target < 2:
            log = simulate(plant, controller, hold, initial_state=x0)
            held = np.abs(log.current[-1]).max()  # the currents that hold the arm and its spindle
            assert np.abs(log.dtheta_l[-1]).max() < 1e-3 and np.abs(log.current).max() < 1.1 * held
        else:
            with pytest.raises(FswgenError, match=r"diverged at t = 0\.0.* Kv T λ = 3\.00 .* scaled by 0\.33"):
                simulate(plant, controller, hold, initial_state=x0)


def test_a_divergence_of_an_outer_loop_is_not_put_down_to_the_cascade(robots, cell):
    """A correction loop that runs away (here one that multiplies its command by 1e6 every 12 ms) diverges the
    cell while the velocity loop stays far from its limit (Kv T λ ≤ 0.82 on the bare arm): the error
    names the correction as the loop to suspect, not the cascade's poles."""
    numeric, module = cell
    traj = identification_trajectory(robots["kr500_2mt"], duration=3.0).until(1.0)
    shift = [np.array([1e-3, 0.0, 0.0])]

    def runaway(t, theta_l, fz):
        shift[0] = 1e6 * shift[0]
        return shift[0]

    with pytest.raises(FswgenError) as exc:
        simulate(Plant(numeric, module), CascadeController(numeric), traj, correction=runaway)
    message = str(exc.value)
    assert "diverged at t = " in message and "the RSI correction" in message and "\n" not in message
    assert "does not hold this robot" not in message


def test_a_trajectory_that_starts_in_motion_starts_in_steady_motion(cell):
    """At constant joint rates the link's steady state has Kr (θl − q) = H(q, q̇) + Ffr(q̇) + T_extra:
    the cell started there (and the cabinet's integrator holding what the feed-forward does not)
    moves on along that steady deflected path, q̇ = d/dt q_steady(θl(t)), without a start-up
    transient, the link friction's step included (started on the static deflection instead, A5's
    rate is off by 0.016 rad/s; along the path the spindle's changing weight torque on A5 makes q̇5
    differ from θ̇l5 by 4e-4 rad/s)."""
    numeric, module = cell
    plant = Plant(numeric, module)
    q0 = np.radians([0.0, -60.0, 100.0, 0.0, 50.0, 0.0])
    rate = np.array([0.05, 0.04, -0.03, 0.05, 0.03, 0.05])
    t = np.arange(0.0, 0.3 + 1e-9, 0.012)
    steady = Trajectory("steady", t, q0 + np.outer(t, rate), np.tile(rate, (t.size, 1)), np.zeros((t.size, 6)))
    log = simulate(plant, CascadeController(numeric), steady)
    h = 1e-3  # s: the steady path's rate by central differences (its error is O(h²))
    path_rate = np.array(
        [
            (
                static_link_position(plant, q0 + (s + h) * rate, qd=rate)
                - static_link_position(plant, q0 + (s - h) * rate, qd=rate)
            )
            / (2 * h)
            for s in log.t
        ]
    )
    error = np.abs(log.qd - path_rate).max()
    assert error < 1.5e-4, error  # rad/s (measured 7.4e-5)


def test_a_static_deflection_that_does_not_converge_is_a_one_line_error(cell):
    """Joints 10⁴ times softer than the KR500's cannot carry its weight near the motors' pose: the
    fixed point diverges, and the error says so rather than returning its last pass."""
    numeric, module = cell
    soft = Plant(numeric, module).with_stiffness(1e-4)
    with pytest.raises(FswgenError, match=r"drives\.stiffness: the static deflection does not converge") as exc:
        static_link_position(soft, np.radians([0.0, -60.0, 100.0, 0.0, 50.0, 0.0]))
    assert "\n" not in str(exc.value)
