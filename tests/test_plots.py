"""The figures show what the commands report: checked on the matplotlib figures themselves."""

from __future__ import annotations

import pytest


def test_pareto_figure_draws_one_line_per_kp(monkeypatch):
    """Points of the same kp are joined in kt order; different kp are different lines."""
    from fswgen import plots

    monkeypatch.setattr(plots, "png_bytes", lambda fig: fig)
    rows = [
        {
            "kt": kt,
            "kp": kp,
            "terms_M": 10 - k,
            "terms_H": 20 - k,
            "rms_M": 0.01 * k,
            "rms_H": 0.02 * k,
            "rms_T": 0.01 * k,
        }
        for kp in (0.01, 0.05)
        for kt, k in ((0.1, 2), (0.0, 0), (0.05, 1))  # not in kt order: the figure sorts
    ]
    fig = plots.pareto_figure(rows)
    lines = fig.axes[0].lines
    assert len(lines) == 6  # (M, H, T) x two kp
    for line in lines:
        assert list(line.get_ydata()) == [30, 28, 26]  # kt 0, 0.05, 0.1 of one kp: no jump to the other kp


def test_bode_figure_marks_the_phase_margin_at_the_crossover(monkeypatch):
    """The Bode figure of design-force marks the margin it reports: a bar from -180 deg up to the
    loop's phase at the crossover, which python-control's margins agree with."""
    import control

    from fswgen import plots
    from fswgen.force.design import continuous_margins

    monkeypatch.setattr(plots, "png_bytes", lambda fig: fig)
    loop = control.tf([40.0], [1.0, 2.0, 0.0])
    margins = continuous_margins(loop, 0.0)
    figures = plots.force_design_figures(control.tf([1.0], [1.0, 0.0]), loop, 0.0, margins)
    bars = [line for line in figures["bode.png"].axes[1].lines if line.get_label().startswith("phase margin")]
    assert len(bars) == 1
    assert list(bars[0].get_xdata()) == [margins.crossover] * 2
    _, pm, _, _, wc, _ = control.stability_margins(loop)  # on the transfer function itself
    assert margins.crossover == pytest.approx(wc, rel=1e-6)
    assert list(bars[0].get_ydata()) == pytest.approx([-180.0, pm - 180.0], abs=1e-4)


def test_simulation_force_figure_shows_the_desired_force_under_force_control(monkeypatch):
    from types import SimpleNamespace

    import numpy as np

    from fswgen import plots

    monkeypatch.setattr(plots, "png_bytes", lambda fig: fig)
    t = np.linspace(0.0, 1.0, 11)
    log = SimpleNamespace(
        t=t, wrench=np.zeros((11, 6)), fz_measured=np.zeros(11), tool=np.zeros((11, 3)), tool_desired=np.zeros((11, 3))
    )
    reference = np.where(t >= 0.2, 9000.0, 2000.0)
    lines = plots.simulation_figures(log, None, reference)["force.png"].axes[0].lines
    desired = [line for line in lines if line.get_label() == "Fz desired"]
    assert len(desired) == 1 and np.array_equal(desired[0].get_ydata(), reference)
    assert not [
        line for line in plots.simulation_figures(log, None)["force.png"].axes[0].lines if "desired" in line.get_label()
    ]


@pytest.mark.slow  # simplifies the KR500
def test_torque_panels_leave_out_the_coulomb_friction_and_carry_units(models, kr500_simplification, monkeypatch):
    """The T panels of simplify --plots: T - Fc sign(qd), with the full model's torque (NumericModel.torque
    minus the Coulomb part and Textra) as the original curve; units on every axis."""
    import numpy as np

    from fswgen import plots
    from fswgen.dynamics.numeric import NumericModel
    from fswgen.kinematics.trajectory import Trajectory
    from fswgen.simplify.accuracy import ModelPair

    monkeypatch.setattr(plots, "png_bytes", lambda fig: fig)
    t = np.linspace(0.0, 1.0, 21)
    q = np.column_stack([0.2 * np.sin(3 * t + j) for j in range(6)])
    qd = np.column_stack([0.6 * np.cos(3 * t + j) for j in range(6)])
    qdd = np.column_stack([-1.8 * np.sin(3 * t + j) for j in range(6)])
    traj = Trajectory("wave", t, q, qd, qdd)
    fig = plots.components_along(ModelPair(kr500_simplification), traj, ["M11", "T2"])
    numeric = NumericModel(models["kr500_2mt"])
    coulomb = np.array([f.Fc for f in numeric.robot.friction]) * np.sign(qd)
    expected = numeric.torque(q, qd, qdd) - coulomb - numeric.extra_torques(q)
    original = fig.axes[1].lines[0].get_ydata()
    np.testing.assert_allclose(original, expected[:, 1], rtol=1e-9, atol=1e-9 * np.abs(expected[:, 1]).max())
    assert fig.axes[0].get_ylabel() == "M11 [kg m^2]" and fig.axes[1].get_ylabel() == "T2 - Fc sign(qd) [N m]"
