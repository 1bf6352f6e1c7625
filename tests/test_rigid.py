"""``simulate --rigid``: the rigid arm under computed torque, for robots without drives.

Checked against a closed form (the critically damped error decay of an exactly linearised loop),
against Pinocchio's articulated-body algorithm integrated by scipy on the same held torques, and
through the command line on the PUMA 560 (which has no drives)."""

from __future__ import annotations

import re

import numpy as np
import pinocchio as pin
import pytest
from pinocchio_reference import pinocchio_model
from scipy.integrate import solve_ivp

from fswgen.cli import main
from fswgen.kinematics.reference_trajectories import identification_trajectory
from fswgen.kinematics.trajectory import Trajectory, read_trajectory
from fswgen.robot import parse_robot
from fswgen.robot.robot_file import bundled_robot_path
from fswgen.sim.rigid import RigidSettings, simulate_rigid

SCARA = bundled_robot_path("scara_rrpr")
PUMA = str(bundled_robot_path("puma560"))


@pytest.fixture(scope="module")
def frictionless_scara():
    text = SCARA.read_text(encoding="utf-8")
    return parse_robot(re.sub(r"\nfriction:.*?\nlimits:", "\nlimits:", text, flags=re.S), "frictionless_scara.yaml")


def test_error_decays_as_the_critically_damped_closed_form(frictionless_scara):
    """Holding a pose from a 10 mrad / 5 mm offset: with the exact model the loop is linear,
    ë + 2ω ė + ω² e = 0, so e(t) = e0 (1 + ωt) e^(−ωt), to within the 1 ms torque hold."""
    robot = frictionless_scara
    q0 = np.array([0.4, -0.8, -0.1, 0.3])
    t = np.arange(0, 126) * 0.012
    hold = Trajectory("hold", t, np.tile(q0, (t.size, 1)), np.zeros((t.size, 4)), np.zeros((t.size, 4)))
    e0 = np.array([0.01, -0.01, 0.005, 0.01])
    settings = RigidSettings(bandwidth=20.0)
    log = simulate_rigid(robot, hold, settings, initial=np.concatenate([q0 - e0, np.zeros(4)]))
    w = settings.bandwidth
    expected = np.outer((1 + w * log.t) * np.exp(-w * log.t), e0)
    assert np.max(np.abs(log.joint_errors() - expected)) < 0.01 * np.abs(e0).max()
    assert np.max(np.abs(log.joint_errors()[-1])) < 1e-6  # settled after 1.5 s


def test_plant_is_pinocchio_aba_under_the_held_torques(frictionless_scara):
    """Re-integrate the logged torques with scipy (DOP853, tight tolerances) on Pinocchio's ABA:
    the same states at every tick. (Without friction: a Coulomb sign makes the ODE discontinuous,
    which an adaptive integrator cannot step across; the emitted FD's friction is checked against
    Pinocchio in test_emit.)"""
    robot = frictionless_scara
    traj = identification_trajectory(robot, 0.6)
    log = simulate_rigid(robot, traj, RigidSettings(bandwidth=30.0, period=0.002))
    model, _ = pinocchio_model(robot)
    data = model.createData()
    n = robot.n
    worst = 0.0
    for k in range(log.tau.shape[0]):

        def derivative(_t, state, tau=log.tau[k]):
            q, qd = state[:n], state[n:]
            return np.concatenate([qd, pin.aba(model, data, q, qd, tau)])

        x = np.concatenate([log.q[k], log.qd[k]])  # each period from the logged state
        step = solve_ivp(derivative, (0.0, 0.002), x, rtol=1e-11, atol=1e-12, method="DOP853")
        worst = max(worst, float(np.max(np.abs(step.y[:n, -1] - log.q[k + 1]))))
    assert worst < 1e-9


def test_stiff_viscous_friction_takes_the_rk4_steps_it_needs():
    """URDF damping can be stiff (example-robot-data's xArm7: Fv 5-10 N m s/rad on a 1e-4 kg m^2
    wrist; the default 0.25 ms RK4 step diverged, with a traceback from the kernel's solve). The
    SCARA with Fv4 = 500 N m s/rad and no other friction: the fastest friction mode is
    Fv4 (M^-1)_44 (a rank-one damping, closed form; M from Pinocchio's crba), the simulation takes
    the RK4 steps that mode needs, and its states equal scipy's DOP853 on Pinocchio's ABA with the
    same friction under the logged torques."""
    from fswgen.sim.rigid import friction_rate

    text = SCARA.read_text(encoding="utf-8")
    stiff = "\nfriction:\n" + "".join(f"  {j}: {{Fc: 0.0, Fv: {500.0 if j == 4 else 0.0}}}\n" for j in range(1, 5))
    robot = parse_robot(re.sub(r"\nfriction:.*?\nlimits:", stiff + "limits:", text, flags=re.S), "stiff_scara.yaml")
    model, _ = pinocchio_model(robot)
    data = model.createData()
    Q = np.random.default_rng(3).uniform(*np.array(robot.limits.q).T, size=(5, 4))
    M = np.array([pin.crba(model, data, q) for q in Q])
    M = np.triu(M) + np.transpose(np.triu(M, 1), (0, 2, 1))
    expected = max(500.0 * np.linalg.inv(m)[3, 3] for m in M)
    assert friction_rate(robot, M) == pytest.approx(expected, rel=1e-10)
    period = 0.002
    assert period * expected / RigidSettings().substeps > 2.79  # the old fixed steps: beyond RK4's stability
    traj = identification_trajectory(robot, 0.3)
    log = simulate_rigid(robot, traj, RigidSettings(bandwidth=30.0, period=period))
    n = robot.n
    worst = 0.0
    for k in range(log.tau.shape[0]):

        def derivative(_t, state, tau=log.tau[k]):
            q, qd = state[:n], state[n:]
            return np.concatenate([qd, pin.aba(model, data, q, qd, tau - np.array([0, 0, 0, 500.0]) * qd)])

        x = np.concatenate([log.q[k], log.qd[k]])
        step = solve_ivp(derivative, (0.0, period), x, rtol=1e-11, atol=1e-12, method="DOP853")
        worst = max(worst, float(np.max(np.abs(step.y[:n, -1] - log.q[k + 1]))))
    assert np.all(np.isfinite(log.q)) and worst < 1e-8


def test_simulate_rigid_on_the_puma_from_the_command_line(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit):
        main(["trajectory", "identification", "-r", PUMA, "--duration", "1.2", "--out", "p.csv", "--quiet"])
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "--rigid", "-r", PUMA, "--trajectory", "p.csv", "--out", "log.csv", "--plots", "plots"])
    out = capsys.readouterr().out
    assert exc.value.code == 0
    assert "max |q_d - q| [rad or m]" in out and "tool position error" in out
    header = (tmp_path / "log.csv").read_text(encoding="utf-8").splitlines()[0].split(",")
    assert header[:2] == ["t", "q1"] and "tau6" in header and header[-1] == "Pz"
    rows = np.loadtxt(tmp_path / "log.csv", delimiter=",", skiprows=1)
    traj = read_trajectory(tmp_path / "p.csv", 6)
    np.testing.assert_allclose(rows[:, 0], traj.t, atol=1e-12)  # one row per 12 ms
    assert np.max(np.abs(rows[:, 1:7] - traj.q)) < 1e-3  # the exact model tracks within 1 mrad
    assert (tmp_path / "plots" / "rigid_tracking.png").stat().st_size > 10_000


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--rigid", "--observer", "none"], "simulate --rigid: --observer applies to the FSW cell"),
        (["--rigid", "--fz", "8000", "--noise"], "--fz, --noise apply to the FSW cell"),
        (["--controller", "simplified"], "simulate: --controller applies only with --rigid"),
        (["--rigid", "--period", "0.005"], "does not divide the 12 ms cycle"),
        (["--rigid", "--bandwidth", "900"], "too fast for a 1 ms control period"),
    ],
)
def test_rigid_option_errors_before_any_work(tmp_path, capsys, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "p.csv").write_text(
        "t,q1,q2,q3,q4,qd1,qd2,qd3,qd4,qdd1,qdd2,qdd3,qdd4\n0,0,0,0,0,0,0,0,0,0,0,0,0\n0.012,0,0,0,0,0,0,0,0,0,0,0,0\n",
        encoding="utf-8",
    )
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "-r", str(SCARA), "--trajectory", "p.csv", "--out", "log.csv", *args])
    err = capsys.readouterr().err.strip().splitlines()
    assert exc.value.code == 2 and len(err) == 1 and words in err[0], err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.csv"]
