"""FSW force models, filters and least-squares identification on data with known parameters."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from fswgen.errors import FswgenError
from fswgen.fsw.filters import FilterSettings, central_difference, filter_signal, spindle_frequency
from fswgen.fsw.identification import (
    force_errors,
    identify_linear,
    identify_nonlinear,
    identify_static,
    least_squares,
    normality,
)
from fswgen.fsw.process import THESIS_NONLINEAR, LinearAxialModel, SpindleOscillation, StaticPowerModel

PERIOD = 0.012


def _plunge_profile(t: np.ndarray) -> np.ndarray:
    """dp rising from 4 kN-like to 9 kN-like depths, then a 1.2 mm pulse at 4.1 s (smoothed)."""
    d4, d9 = THESIS_NONLINEAR.depth_for(4000.0), THESIS_NONLINEAR.depth_for(9000.0)
    ramp = d4 + (d9 - d4) * np.clip((t - 1.0) / 1.5, 0, 1)
    pulse = 0.0167 * np.clip(t - 4.1, 0, 0.072)
    return ramp + pulse * np.exp(-np.clip(t - 4.172, 0, None) / 0.8)


def test_the_thesis_nonlinear_model_in_si_units():
    """Eq. 4.52 with dp in metres: Fz ≈ 9 kN at dp ≈ 2.3 mm (the issue's reading of the units)."""
    assert THESIS_NONLINEAR.depth_for(9000.0) == pytest.approx(2.3e-3, abs=0.1e-3)
    assert float(THESIS_NONLINEAR.force(2.3e-3, 0.0)) == pytest.approx(9000.0, rel=0.05)
    assert float(THESIS_NONLINEAR.force(-1e-4, 0.0)) == 0.0  # out of contact
    # the thesis' static Fz model (eq. 4.3) in its own units stays a power law: doubling dp multiplies by 2^2.207
    static = StaticPowerModel(0.131, 2.207, 0.097, -0.230)
    ratio = static.force(4.0, 6.67, 1100) / static.force(2.0, 6.67, 1100)
    assert float(ratio) == pytest.approx(2**2.207)


def test_spindle_oscillation_frequency():
    osc = SpindleOscillation(300.0, 1100.0)
    assert osc.omega == pytest.approx(2 * np.pi * 1100 / 60)
    assert spindle_frequency(1100) == pytest.approx(18.333, abs=1e-3)  # eq. 4.28
    t = np.arange(0, 1, 1e-4)
    assert np.max(osc.force(t)) == pytest.approx(300.0, rel=1e-3)


def test_least_squares_statistics_match_a_monte_carlo():
    """The reported parameter deviations (eq. 4.39) equal the spread over repeated noisy fits."""
    rng = np.random.default_rng(0)
    t = np.arange(0, 7, PERIOD)
    dp = _plunge_profile(t)
    rate = central_difference(dp, PERIOD)
    true = LinearAxialModel(3.0e6, 4.0e5, 1500.0)
    X = np.column_stack([dp, rate, np.ones_like(dp)])
    estimates = [
        least_squares(X, true.force(dp, rate) + rng.normal(0, 50.0, t.size), ("Ke", "fe", "C")).values
        for _ in range(300)
    ]
    reported = identify_linear(dp, rate, true.force(dp, rate) + rng.normal(0, 50.0, t.size))
    spread = np.std(estimates, axis=0)
    np.testing.assert_allclose(reported.std, spread, rtol=0.15)
    np.testing.assert_allclose(np.mean(estimates, axis=0), [true.Ke, true.fe, true.C], rtol=0.01)
    assert reported.sigma2 == pytest.approx(50.0**2, rel=0.15)
    assert np.all(np.abs(reported.bias) <= 1e-6 * np.abs(reported.values))  # eq. 4.37: unbiased
    assert reported.normality.normal


def test_nonlinear_identification_recovers_the_thesis_model():
    rng = np.random.default_rng(1)
    t = np.arange(0, 7, PERIOD)
    dp = _plunge_profile(t)
    rate = central_difference(dp, PERIOD)
    fz = THESIS_NONLINEAR.force(dp, rate) + rng.normal(0, 40.0, t.size)
    result = identify_nonlinear(dp, rate, fz)
    true = np.array([THESIS_NONLINEAR.A, THESIS_NONLINEAR.alpha, THESIS_NONLINEAR.beta])
    assert np.all(np.abs(result.values - true) <= 3 * result.std), (result.values, result.std)
    np.testing.assert_allclose(result.values, true, rtol=0.05)
    assert result.errors.rms_percent < 1.0
    assert result.normality.normal


def test_static_identification_by_log_linear_least_squares():
    """Tests over a grid of (dp, v, Ω) generated from eq. 4.3's Fz law, 1 % multiplicative noise."""
    rng = np.random.default_rng(2)
    dp, v, rpm = (a.ravel() for a in np.meshgrid([1.5, 2.0, 2.5, 3.0], [4.0, 6.67, 10.0], [800, 1100, 1400]))
    true = StaticPowerModel(0.131, 2.207, 0.097, -0.230)
    force = true.force(dp, v, rpm) * np.exp(rng.normal(0, 0.01, dp.size))
    result = identify_static(dp, v, rpm, force)
    values = np.array([true.K, true.alpha, true.beta, true.lam])
    assert np.all(np.abs(result.values - values) <= 3 * result.std)
    exact = identify_static(dp, v, rpm, true.force(dp, v, rpm))
    np.testing.assert_allclose(exact.values, values, rtol=1e-9)


def test_a_regressor_without_excitation_is_refused():
    dp = np.full(100, 2e-3)
    with pytest.raises(FswgenError, match="rank-deficient"):
        identify_linear(dp, np.zeros(100), np.full(100, 9000.0))
    with pytest.raises(FswgenError, match="samples for"):
        least_squares(np.ones((2, 3)), np.ones(2), ("a", "b", "c"))


def test_force_errors_by_hand():
    errors = force_errors(np.array([100.0, 200.0, 300.0]), np.array([110.0, 190.0, 300.0]))
    assert errors.rms_percent == pytest.approx(100 * np.sqrt(200 / 3) / np.sqrt(140000 / 3))
    assert errors.max == 10.0 and errors.mean == 0.0


def test_lilliefors_test():
    rng = np.random.default_rng(3)
    gaussian = rng.normal(5.0, 2.0, 400)
    result = normality(gaussian)
    # the statistic is KS against the normal law with the sample's own mean and deviation
    expected = stats.kstest(gaussian, "norm", args=(gaussian.mean(), gaussian.std(ddof=1))).statistic
    assert result.statistic == pytest.approx(expected, rel=0.01)
    assert result.normal
    assert not normality(rng.exponential(1.0, 400)).normal
    assert not normality(rng.uniform(-1, 1, 400)).normal


def test_filters_remove_the_spindle_frequency_without_phase_shift():
    t = np.arange(0, 20, PERIOD)
    slow = 9000 + 800 * np.sin(2 * np.pi * 0.5 * t)
    spindle = 400 * np.sin(2 * np.pi * spindle_frequency(1100) * t + 0.3)
    harmonic = 150 * np.sin(2 * np.pi * 2 * spindle_frequency(1100) * t)
    out = filter_signal(slow + spindle + harmonic, PERIOD)
    core = slice(200, -200)  # away from the ends
    for f, amplitude in ((spindle_frequency(1100), 400), (2 * spindle_frequency(1100), 150)):
        # the component left at f: least-squares sine/cosine fit of the filtered signal over the core
        basis = np.column_stack(
            [np.sin(2 * np.pi * f * t[core]), np.cos(2 * np.pi * f * t[core]), np.ones(t[core].size)]
        )
        coeff = np.linalg.lstsq(basis, out[core] - slow[core], rcond=None)[0]
        assert np.hypot(*coeff[:2]) < 1e-3 * amplitude  # > 60 dB down
        spectrum = np.abs(np.fft.rfft(out - out.mean()))
        k = int(np.argmin(np.abs(np.fft.rfftfreq(t.size, PERIOD) - f)))
        assert spectrum[k - 1 : k + 2].max() < 1e-2 * np.abs(np.fft.rfft(spindle + harmonic))[k - 1 : k + 2].max()
    np.testing.assert_allclose(out[core], slow[core], atol=0.01 * 800)
    lag = np.argmax(np.correlate(out[core] - 9000, slow[core] - 9000, "full")) - (out[core].size - 1)
    assert lag == 0  # zero phase


def test_filter_settings_are_checked():
    with pytest.raises(FswgenError, match="odd"):
        filter_signal(np.zeros(100), PERIOD, FilterSettings(median=4))
    with pytest.raises(FswgenError, match="Nyquist"):
        filter_signal(np.zeros(100), PERIOD, FilterSettings(lowpass=50.0))


def test_the_median_stage_removes_spikes():
    t = np.arange(0, 10, PERIOD)
    clean = 9000 + 800 * np.sin(2 * np.pi * 0.5 * t) + 400 * np.sin(2 * np.pi * spindle_frequency(1100) * t)
    spiky = clean.copy()
    spiky[[150, 333, 512, 700]] += 2000.0
    gap = np.abs(filter_signal(spiky, PERIOD) - filter_signal(clean, PERIOD)).max()
    without_median = np.abs(
        filter_signal(spiky, PERIOD, FilterSettings(median=1)) - filter_signal(clean, PERIOD, FilterSettings(median=1))
    ).max()
    assert gap < 0.05 * 2000 and gap < 0.5 * without_median, (gap, without_median)


def test_spectrum_command_finds_a_known_sinusoid(tmp_path, capsys):
    from fswgen.cli import main

    t = np.arange(0, 10, PERIOD)
    fz = 9000 + 1300 * np.sin(2 * np.pi * spindle_frequency(1100) * t) + 200 * np.sin(2 * np.pi * 3.0 * t)
    path = tmp_path / "log.csv"
    path.write_text("t,Fz\n" + "\n".join(f"{a!r},{b!r}" for a, b in zip(t.tolist(), fz.tolist(), strict=True)) + "\n")
    with pytest.raises(SystemExit) as exc:
        main(["spectrum", str(path), "--column", "Fz", "--peaks", "2", "--plots", str(tmp_path)])
    assert exc.value.code == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[-1] == f"plots: {tmp_path / 'spectrum.png'}"
    first, second = (line.split() for line in lines if line.startswith("peak"))
    assert float(first[1]) == pytest.approx(1100 / 60, abs=0.02) and float(first[4]) == pytest.approx(1300, rel=0.02)
    assert float(second[1]) == pytest.approx(3.0, abs=0.02) and float(second[4]) == pytest.approx(200, rel=0.02)
    assert (tmp_path / "spectrum.png").read_bytes().startswith(b"\x89PNG")


def test_spectrum_peaks_ignore_a_ramp_and_the_plot_shows_the_printed_amplitudes(monkeypatch):
    """A force ramp (4 kN over the log) under a 1300 N spindle oscillation: the linear trend is
    removed, so the top peak is the spindle's, not a low-frequency leak of the ramp; the plotted
    curve is the flat-top spectrum whose peak values are the printed amplitudes."""
    from fswgen import plots
    from fswgen.fsw.spectrum import amplitude_spectrum

    t = np.arange(0, 10, PERIOD)
    fz = 5000 + 400 * t + 1300 * np.sin(2 * np.pi * spindle_frequency(1100) * t)
    result = amplitude_spectrum(fz, PERIOD, 3)
    (f0, a0), *_ = result.peaks
    assert f0 == pytest.approx(1100 / 60, abs=0.02) and a0 == pytest.approx(1300, rel=0.01)
    assert all(a < 0.05 * 1300 for f, a in result.peaks[1:])  # no ramp leakage left near 0 Hz
    monkeypatch.setattr(plots, "png_bytes", lambda fig: fig)
    fig = plots.spectrum_figure(result, "Fz")
    curve = fig.axes[0].lines[0]
    assert np.array_equal(curve.get_ydata(), result.flat_top)
    assert max(curve.get_ydata()) == pytest.approx(a0, rel=1e-12)
