"""Zero-phase filtering of FSW measurements before identification (thesis §4.5, Fig. 4.12).

Band-stops at the spindle frequency fr = Ω/60 (eq. 4.28; 18.3 Hz at 1100 rpm) and its first
harmonic 2fr, a median filter (removes sudden variations), a 5-point moving average and a
fifth-order Butterworth low-pass at 8.3 Hz. All are zero-phase: the median and the average are
centred windows, the band-stops and the low-pass run forward and backward (scipy.signal
``sosfiltfilt``), so the filtered signals keep their timing, which the identification of the
damping term needs. A band-stop whose centre is at or above the Nyquist frequency is skipped
(at the 12 ms cycle the Nyquist frequency is 41.7 Hz).

Order: the thesis lists the median first; here the band-stops come first. A 5-point median on
a signal that still carries the spindle oscillation, whose period (4.5 samples at 1100 rpm) is
about the window, is not zero-phase in effect: on a 0.5 Hz, 800 N force with a 400 N spindle
component it shifts the result by up to 110 N. With the oscillation removed first, the median
removes spikes (a narrow band-stop leaves a spike a spike) and distorts nothing.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import ndimage, signal

from fswgen.errors import FswgenError


@dataclass(frozen=True)
class FilterSettings:
    median: int = 5  # samples (odd); 1 = off
    average: int = 5  # samples (odd); 1 = off
    spindle_rpm: float = 1100.0  # Ω; 0 = no band-stops
    harmonics: int = 2  # band-stops at fr, 2 fr, …, harmonics·fr
    bandstop_width: float = 2.0  # Hz, full width of each band-stop
    lowpass: float = 8.3  # Hz; 0 = off
    order: int = 5  # Butterworth order of the low-pass

    def check(self) -> None:
        for name in ("median", "average"):
            value = getattr(self, name)
            if value < 1 or value % 2 == 0:
                raise FswgenError(f"filter: {name}: {value} must be an odd number of samples >= 1")
        if self.spindle_rpm < 0 or self.lowpass < 0 or self.bandstop_width <= 0 or self.order < 1:
            raise FswgenError("filter: spindle_rpm and lowpass must be >= 0, bandstop_width and order > 0")


DEFAULT_FILTERS = FilterSettings()


def spindle_frequency(rpm: float) -> float:
    """fr = Ω/60 in Hz (eq. 4.28)."""
    return rpm / 60.0


def filter_signal(values: np.ndarray, period: float, settings: FilterSettings = DEFAULT_FILTERS) -> np.ndarray:
    """The zero-phase filter chain on a uniformly sampled signal (or the columns of a 2-D array)."""
    settings.check()
    x = np.asarray(values, dtype=float)
    if x.shape[0] < 3 * max(settings.median, settings.average, 2 * settings.order + 1):
        raise FswgenError(f"filter: {x.shape[0]} samples are too few for these filters")
    fs = 1.0 / period
    nyquist = fs / 2.0
    if settings.spindle_rpm > 0:
        fr = spindle_frequency(settings.spindle_rpm)
        for k in range(1, settings.harmonics + 1):
            low, high = k * fr - settings.bandstop_width / 2, k * fr + settings.bandstop_width / 2
            if high >= nyquist or low <= 0:
                continue
            sos = signal.butter(2, [low, high], btype="bandstop", fs=fs, output="sos")
            x = signal.sosfiltfilt(sos, x, axis=0)
    if settings.median > 1:
        x = ndimage.median_filter(x, size=(settings.median,) + (1,) * (x.ndim - 1), mode="nearest")
    if settings.average > 1:
        x = ndimage.uniform_filter1d(x, settings.average, axis=0, mode="nearest")
    if settings.lowpass > 0:
        if settings.lowpass >= nyquist:
            raise FswgenError(f"filter: lowpass {settings.lowpass} Hz is not below the Nyquist frequency {nyquist} Hz")
        sos = signal.butter(settings.order, settings.lowpass, btype="lowpass", fs=fs, output="sos")
        x = signal.sosfiltfilt(sos, x, axis=0)
    return x


def central_difference(values: np.ndarray, period: float) -> np.ndarray:
    """d/dt by central differences (eq. 4.26): (x(i+1) − x(i−1)) / 2Ts; one-sided at the ends."""
    return np.gradient(np.asarray(values, dtype=float), period, axis=0)


def filter_log(
    path: str | Path, columns: list[str] | None, settings: FilterSettings
) -> tuple[list[str], np.ndarray, list[str]]:
    """(header, table, filtered columns): the log at ``path`` with ``columns`` (default all but t)
    filtered zero-phase by :func:`filter_signal` (§4.5)."""
    from fswgen.io.tables import read_table, sampling_period

    header, table = read_table(path)
    if "t" not in header:
        raise FswgenError(f"{path}: line 1: missing column t")
    t = table[:, header.index("t")]
    period = sampling_period(t, path)
    chosen = [c for c in header if c != "t"] if columns is None else columns
    for c in chosen:
        if c not in header or c == "t":
            raise FswgenError(f"--columns: '{c}' is not a column of {path} (other than t)")
    index = [header.index(c) for c in chosen]
    out = table.copy()
    out[:, index] = filter_signal(table[:, index], period, settings)
    return header, out, chosen
