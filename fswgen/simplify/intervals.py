"""Vectorised, outward-rounded interval arithmetic (thesis §3.2, eq. 3.18–3.22).

An interval array is a pair (lo, hi) of float arrays. Every operation rounds outward by one ulp
(IEEE +, −, × are correctly rounded, so the exact result lies inside); cos and sin, whose
library results may be off by about an ulp, are widened by four and clipped to [−1, 1]. cos and
sin give the exact range over intervals of any width: ±1 wherever the interval contains an
extremum, the endpoint values otherwise. Norm |[a, b]| = max(|a|, |b|).
"""

from __future__ import annotations

import numpy as np

TWO_PI = 2.0 * np.pi
Interval = tuple[np.ndarray, np.ndarray]


def _down(x: np.ndarray, ulps: int = 1) -> np.ndarray:
    for _ in range(ulps):
        x = np.nextafter(x, -np.inf)
    return x


def _up(x: np.ndarray, ulps: int = 1) -> np.ndarray:
    for _ in range(ulps):
        x = np.nextafter(x, np.inf)
    return x


def interval(lo, hi) -> Interval:
    lo = np.asarray(lo, dtype=float)
    hi = np.asarray(hi, dtype=float)
    if np.any(lo > hi):
        raise ValueError("interval with lo > hi")
    return lo, hi


def add(x: Interval, y: Interval) -> Interval:
    return _down(x[0] + y[0]), _up(x[1] + y[1])


def sub(x: Interval, y: Interval) -> Interval:
    return _down(x[0] - y[1]), _up(x[1] - y[0])


def scale(x: Interval, c) -> Interval:
    """c·[x] for a real (array) c."""
    c = np.asarray(c, dtype=float)
    a, b = c * x[0], c * x[1]
    return _down(np.minimum(a, b)), _up(np.maximum(a, b))


def mul(x: Interval, y: Interval) -> Interval:
    p = np.stack([x[0] * y[0], x[0] * y[1], x[1] * y[0], x[1] * y[1]])
    return _down(p.min(axis=0)), _up(p.max(axis=0))


def power(x: Interval, e) -> Interval:
    """[x]^e for integer e ≥ 0: the exact range (even powers of an interval around 0 start at 0)."""
    e = np.asarray(e)
    lo, hi = x
    a, b = lo**e, hi**e
    even = e % 2 == 0
    out_lo = np.where(even & (lo <= 0) & (hi >= 0), 0.0, np.minimum(a, b))
    out_hi = np.maximum(a, b)
    out_lo, out_hi = _down(out_lo, 2), _up(out_hi, 2)
    out_lo = np.where(even, np.maximum(out_lo, 0.0), out_lo)
    zero = e == 0
    return np.where(zero, 1.0, out_lo), np.where(zero, 1.0, out_hi)


def cos(x: Interval) -> Interval:
    """The exact range of cos over [lo, hi] (any width), outward rounded."""
    lo, hi = x
    wide = (hi - lo) >= TWO_PI
    # does [lo, hi] contain 2πm (max) or π + 2πm (min)? Decided on slightly widened bounds.
    lo_w, hi_w = lo - 4e-16 * (1 + np.abs(lo)), hi + 4e-16 * (1 + np.abs(hi))
    has_max = np.ceil(lo_w / TWO_PI) <= np.floor(hi_w / TWO_PI)
    has_min = np.ceil((lo_w - np.pi) / TWO_PI) <= np.floor((hi_w - np.pi) / TWO_PI)
    ca, cb = np.cos(lo), np.cos(hi)
    out_lo = np.where(wide | has_min, -1.0, np.maximum(_down(np.minimum(ca, cb), 4), -1.0))
    out_hi = np.where(wide | has_max, 1.0, np.minimum(_up(np.maximum(ca, cb), 4), 1.0))
    return out_lo, out_hi


def sin(x: Interval) -> Interval:
    """sin x = cos(x − π/2)."""
    half = np.pi / 2
    return cos((_down(x[0] - half), _up(x[1] - half)))


def norm(x: Interval) -> np.ndarray:
    """|[a, b]| = max(|a|, |b|)."""
    return np.maximum(np.abs(x[0]), np.abs(x[1]))


def contains(x: Interval, values: np.ndarray) -> np.ndarray:
    return (x[0] <= values) & (values <= x[1])
