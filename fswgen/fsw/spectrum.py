"""Amplitude spectrum of a logged signal and its peaks (thesis Fig. 5.28): ``fswgen spectrum``.

Single-sided amplitude spectrum of the mean-removed signal with a Hann window, scaled so that a
sinusoid of amplitude a reads a at its frequency (2/Σw); peaks by scipy.signal.find_peaks, their
frequency refined by parabolic interpolation of the log-magnitude around the peak bin, their
amplitude read on a flat-top-window spectrum (the Hann window's scalloping loses up to 15 %
between bins, the flat top < 0.1 %).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal

from fswgen.errors import FswgenError


@dataclass(frozen=True)
class Spectrum:
    frequency: np.ndarray  # Hz
    amplitude: np.ndarray
    peaks: tuple[tuple[float, float], ...]  # (Hz, amplitude), largest first


def amplitude_spectrum(values: np.ndarray, period: float, count: int = 5) -> Spectrum:
    x = np.asarray(values, dtype=float)
    if x.size < 16:
        raise FswgenError(f"spectrum: {x.size} samples are too few")
    window = np.hanning(x.size)
    spectrum = np.abs(np.fft.rfft((x - x.mean()) * window)) * 2.0 / window.sum()
    freqs = np.fft.rfftfreq(x.size, period)
    flat_window = signal.windows.flattop(x.size, sym=False)
    flat = np.abs(np.fft.rfft((x - x.mean()) * flat_window)) * 2.0 / flat_window.sum()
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
    return Spectrum(freqs, spectrum, tuple(peaks))
