"""Amplitude spectrum of a logged signal and its peaks (thesis Fig. 5.28): ``fswgen spectrum``.

Single-sided amplitude spectra of the signal without its linear trend (a force ramp or a drift
would otherwise lead the peaks), scaled so that a sinusoid of amplitude a reads a at its frequency
(2/Σw). Peaks are found on the Hann-window spectrum (scipy.signal.find_peaks), their frequency
refined by parabolic interpolation of its log-magnitude around the peak bin; their amplitude is
read on the flat-top-window spectrum (the Hann window's scalloping loses up to 15 % between bins,
the flat top < 0.1 %), which is also the one plotted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

from fswgen.errors import FswgenError


@dataclass(frozen=True)
class Spectrum:
    frequency: np.ndarray  # Hz
    amplitude: np.ndarray  # Hann window: where the peaks are
    peaks: tuple[tuple[float, float], ...]  # (Hz, amplitude), largest first
    flat_top: np.ndarray  # flat-top window: the amplitudes (printed and plotted)


def amplitude_spectrum(values: np.ndarray, period: float, count: int = 5) -> Spectrum:
    x = np.asarray(values, dtype=float)
    if x.size < 16:
        raise FswgenError(f"spectrum: {x.size} samples are too few")
    x = signal.detrend(x, type="linear")
    window = np.hanning(x.size)
    spectrum = np.abs(np.fft.rfft(x * window)) * 2.0 / window.sum()
    freqs = np.fft.rfftfreq(x.size, period)
    flat_window = signal.windows.flattop(x.size, sym=False)
    flat = np.abs(np.fft.rfft(x * flat_window)) * 2.0 / flat_window.sum()
    index, _ = signal.find_peaks(spectrum)
    index = index[np.argsort(spectrum[index])[::-1][:count]]
    peaks = []
    for k in index:
        if 0 < k < spectrum.size - 1:
            a, b, c = np.log(spectrum[k - 1 : k + 2] + 1e-300)
            shift = 0.5 * (a - c) / (a - 2 * b + c) if a - 2 * b + c != 0 else 0.0
            peaks.append((float(freqs[k] + shift * (freqs[1] - freqs[0])), float(flat[max(k - 2, 0) : k + 3].max())))
        else:
            peaks.append((float(freqs[k]), float(flat[max(k - 2, 0) : k + 3].max())))
    return Spectrum(freqs, spectrum, tuple(peaks), flat)
