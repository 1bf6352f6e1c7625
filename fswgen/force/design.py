"""Design of the axial-force controller by frequency response (thesis §5.5, eq. 5.27–5.57, Table 5.4).

The loop: force error → G_FC(s) → Zd → G_R(s) → Zc → G_Pc(s) → Fz → G_filter(s) back, plus the
delay τd of the digital implementation (e^{−s τd}; half a 12 ms cycle for the zero-order hold by
default). The procedure, as the thesis follows it:

1. an integral action, G_FC(s) = K_FC G*(s)/s, K_FC = ωg / |P(0)| (the integrator alone would
   cross over at ωg on the static plant gain; P = G_R G_Pc = K_P Kdis at DC);
2. the crossover ωg from the required rise time: tr = 7 TR (slow), 5 TR (medium), 3 TR (fast)
   (Table 5.4), ωg first 2.2 / tr (the first-order closed loop's rule), then corrected until the
   designed 12 ms closed loop rises in tr (:func:`design`); the phase margin from the surface:
   55° soft, 60° medium stiff, 65° stiff. A force loop at least as fast as the position loop
   (ωg ≥ 1/TR) is refused, as is a
   crossover beyond a quarter of the Nyquist frequency of the 12 ms cycle;
3. the gain and phase shifts G* must give at ωg (eq. 5.34–5.36): Δgn = 1 / |L0(jωg)|,
   Δφ = −180° + mφ − ∠L0(jωg), with L0 the loop with G* = 1;
4. G*: a phase-lag stage (Δg < 0, Δφ < 0) or a phase-lead stage (Δg > 0, Δφ > 0),
   (1 + s T1)/(1 + s T2), T2 = x/ωg, T1 = a T2 with x = (Δgn cos Δφ − 1)/(Δgn sin Δφ) and
   a = (Δgn sin Δφ + x Δgn cos Δφ)/x (eq. 5.43–5.48, Appendix C, solved in complex form), or, when
   the signs differ, a lag stage for (Δg − Og, −Oφ) followed by a lead stage for (Og, Δφ + Oφ)
   (eq. 5.49–5.54), the offsets making both single stages feasible: by default Oφ = 5° beyond
   what cancels a negative Δφ and Og 1 dB above the least gain a lead of Δφ + Oφ needs
   (1/cos(Δφ + Oφ)); a lead that needs 89° or more is refused;
5. discretisation for the 12 ms cycle (Tustin, prewarped at ωg) and the check of the margins on
   the continuous loop (with the delay) and on the discrete loop (the plant by zero-order hold)
   with python-control.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import control
import numpy as np
from scipy import optimize

from fswgen.errors import FswgenError
from fswgen.force.plant import DisplacementModel, LumpedZ
from fswgen.kinematics.reference_trajectories import CYCLE

RISE_FACTORS = {"slow": 7.0, "medium": 5.0, "fast": 3.0}
THESIS_CROSSOVER = 1.8
"""ωg tr of the thesis' rule (eq. 5.27-5.33 are lost): the crossover at which eq. 5.56's lag stage
gives its plant 55° (docs/force-control.md)."""
THESIS_GAIN = 1.9
"""K_FC |P(0)| TR of the thesis' rule, reconstructed from eq. 5.56, the one controller it
publishes: 1.446e-5 m/(N s) × KP 1.4e6 N/m × Kdis 0.9876 × TR 0.0952 s = 1.90. The integral
action alone would cross over at 1.9 ωR (ωR = 1/TR, the position loop's); a fit to one point."""
PHASE_MARGINS = {"soft": 55.0, "medium": 60.0, "stiff": 65.0}


@dataclass(frozen=True)
class DesignSettings:
    performance: str = "medium"
    surface: str = "soft"
    filter_time: float = 0.01  # s, TF of the force filter 1/(1 + TF s) (16 Hz)
    delay: float = CYCLE / 2  # s, the digital implementation (zero-order hold)
    gain_offset: float | None = None  # dB, Og of the lead-lag design (default: automatic)
    phase_offset: float | None = None  # deg, Oφ
    period: float = CYCLE
    crossover_rule: str = "thesis"  # "thesis" (the default): ωg = 1.8/tr and K_FC = 1.9/(TR KP Kdis), as
    # reconstructed from eq. 5.56; "closed-loop": ωg corrected until the designed loop rises in tr
    gain: float | None = None  # K_FC given; None: the rule's (ωg/(KP Kdis), or the thesis' above)


@dataclass(frozen=True)
class ForceController:
    settings: DesignSettings
    rise_time: float
    crossover: float  # rad/s
    phase_margin: float  # deg, required
    structure: str  # "lag", "lead", "lead-lag", "integral"
    gain: float  # K_FC
    stages: tuple[tuple[float, float], ...]  # (T1, T2) per stage
    shifts: tuple[float, float]  # (Δg dB, Δφ deg)
    continuous: control.TransferFunction
    discrete: control.TransferFunction
    filter: control.TransferFunction
    filter_discrete: control.TransferFunction


def _stage(gain: float, phase_deg: float) -> tuple[float, float]:
    """(x, a) of (1 + j a x)/(1 + j x) = gain e^{j phase} (eq. 5.43–5.46)."""
    phi = math.radians(phase_deg)
    if abs(phase_deg) >= 89.0:
        raise FswgenError(f"force controller: one stage cannot shift the phase by {phase_deg:.1f}° (limit ±89°)")
    if abs(math.sin(phi)) < 1e-9:
        raise FswgenError("force controller: no phase shift needed: use the integral action alone")
    x = (gain * math.cos(phi) - 1.0) / (gain * math.sin(phi))
    a = (gain * math.sin(phi) + x * gain * math.cos(phi)) / x if x != 0 else -1.0
    if x <= 0 or a <= 0:
        raise FswgenError(
            f"force controller: a single stage cannot give {20 * math.log10(gain):+.1f} dB with {phase_deg:+.1f}° "
            "(x or a not positive in eq. 5.45-5.46)"
        )
    return x, a


def plant_system(plant: LumpedZ, robot: DisplacementModel) -> control.TransferFunction:
    """The thesis' plant from the force controller's output to the force: G_R G_Pc (eq. 5.26, 5.6)."""
    return robot.transfer_function() * plant.gpc()


def _with_filter(system, settings: DesignSettings):
    return _chain(system, control.tf([1.0], [settings.filter_time, 1.0]))


def _response(system, omega: float) -> complex:
    return complex(np.squeeze(system(1j * omega)))


def design(system, TR: float, settings: DesignSettings = DesignSettings()) -> ForceController:
    """The §5.5 procedure on ``system`` (controller output Zd → force: :func:`plant_system`, or the
    linearised cell of :mod:`fswgen.force.linearized`), TR the displacement model's; refuses
    requests the plant cannot meet.

    With ``crossover_rule="thesis"`` (the default) ωg = 1.8/tr and K_FC = 1.9/(TR |P(0)|), the rules
    that eq. 5.56 implies (eq. 5.27–5.33 are lost; docs/force-control.md), and K_FC may be given
    (``gain``). With ``"closed-loop"`` ωg starts at 2.2/tr and is then corrected until the
    designed loop's 12 ms closed-loop step
    response (reference → force, linear plant) rises in tr (10–90 %) within 0.5 %: the first-order
    rule is off by about 2× for these loops (a 55–65° margin with the lead–lag stages rises
    faster). Where a flat stretch of the 12 ms response at 10 or 90 % makes the rise time jump past
    tr as ωg grows, the closer side of the jump is kept if it is within 2 %."""
    if settings.performance not in RISE_FACTORS:
        raise FswgenError(f"--performance: '{settings.performance}' is not slow, medium or fast")
    if settings.surface not in PHASE_MARGINS:
        raise FswgenError(f"--surface: '{settings.surface}' is not soft, medium or stiff")
    rise = RISE_FACTORS[settings.performance] * TR
    if settings.crossover_rule == "thesis":
        if settings.gain is None:
            settings = dataclasses.replace(settings, gain=THESIS_GAIN / (TR * abs(_response(system, 0.0))))
        return _design_at(system, TR, settings, rise, THESIS_CROSSOVER / rise)
    if settings.crossover_rule != "closed-loop":
        raise FswgenError(f"--crossover-rule: '{settings.crossover_rule}' is not closed-loop or thesis")
    wg = 2.2 / rise
    tried: list[tuple[float, float, ForceController]] = []  # (wg, achieved rise time, controller)

    def attempt(w: float) -> float:
        controller = _design_at(system, TR, settings, rise, w)
        tried.append((w, closed_loop_rise_time(controller, system), controller))
        return tried[-1][1]

    for _ in range(30):  # the fixed point: the rise time falls as ωg grows
        achieved = attempt(wg)
        if abs(achieved - rise) <= 0.005 * rise:
            return tried[-1][2]
        wg *= (achieved / rise) ** 0.8
    # The 12 ms step response can have a flat stretch at 10 or 90 %, where the rise time jumps
    # by part of a sample as ωg crosses it: bisect for the jump and keep the closer side.
    slow = [x for x in tried if x[1] > rise]
    fast = [x for x in tried if x[1] < rise]
    if slow and fast:
        lo, hi = max(slow, key=lambda x: x[0]), min(fast, key=lambda x: x[0])
        for _ in range(40):
            if hi[0] - lo[0] <= 1e-9 * hi[0]:
                break
            attempt(float(np.sqrt(lo[0] * hi[0])))
            lo, hi = (tried[-1], hi) if tried[-1][1] > rise else (lo, tried[-1])
        best = min((lo, hi), key=lambda x: abs(x[1] - rise))
        if abs(best[1] - rise) <= 0.02 * rise:
            return best[2]
        achieved = best[1]
    raise FswgenError(f"force controller: no crossover gives the rise time {rise:.3f} s (closest {achieved:.3f} s)")


def _chain(*parts):
    """The product of transfer functions and state-space systems, in state space when any part is
    one: python-control's TF × SS is a TF, whose polynomial coefficients lose the linearised cell
    (30 states, poles from 1 to 40 000 rad/s) to round-off."""
    if any(isinstance(p, control.StateSpace) for p in parts):
        parts = tuple(control.ss(p) for p in parts)
    out = parts[0]
    for part in parts[1:]:
        out = out * part
    return out


def closed_loop(controller: ForceController, system):
    """The 12 ms closed loop, reference → force: G_FC(z) · ZOH[system] with G_filter(z) in the feedback."""
    held = control.sample_system(system, controller.settings.period, method="zoh")
    forward = _chain(held, controller.discrete)
    back = controller.filter_discrete
    if isinstance(forward, control.StateSpace):
        back = control.ss(back)
    return control.feedback(forward, back)


def closed_loop_step(controller: ForceController, system) -> tuple[np.ndarray, np.ndarray]:
    """(t, y): the 12 ms closed loop's unit step response, reference → force."""
    t = np.arange(0.0, max(2.0, 40 * controller.rise_time), controller.settings.period)
    y = np.asarray(np.squeeze(control.step_response(closed_loop(controller, system), t).outputs), dtype=float)
    return t, y


def closed_loop_rise_time(controller: ForceController, system) -> float:
    """10–90 % rise time of the 12 ms closed loop, reference → force, interpolated between samples."""
    t, y = closed_loop_step(controller, system)
    final = y[-1]

    def crossing(level: float) -> float:
        k = int(np.argmax(y >= level * final))
        if k == 0:
            return 0.0
        return float(t[k - 1] + (level * final - y[k - 1]) / (y[k] - y[k - 1]) * (t[k] - t[k - 1]))

    return crossing(0.9) - crossing(0.1)


def closed_loop_overshoot(controller: ForceController, system) -> float:
    """Overshoot of the 12 ms closed loop's step response, % of the step."""
    y = closed_loop_step(controller, system)[1]
    return float(100.0 * max(y.max() / y[-1] - 1.0, 0.0))


def implied_overshoot(phase_margin: float) -> float:
    """Overshoot (%) of the second-order loop ω²/(s(s + 2ζω)) with this phase margin:
    mφ = atan(2ζ / √(√(1 + 4ζ⁴) − 2ζ²)), Mp = exp(−πζ/√(1 − ζ²)) (the textbook relations)."""
    from scipy.optimize import brentq

    def margin(zeta: float) -> float:
        return math.degrees(math.atan(2 * zeta / math.sqrt(math.sqrt(1 + 4 * zeta**4) - 2 * zeta**2))) - phase_margin

    zeta = brentq(margin, 1e-6, 0.999)
    return 100.0 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta * zeta))


def _design_at(system, TR: float, settings: DesignSettings, rise: float, wg: float) -> ForceController:
    """Steps 1, 3–5 at a given crossover."""
    pm = PHASE_MARGINS[settings.surface]
    if wg >= 1.0 / TR:
        raise FswgenError(
            f"force controller: crossover {wg:.1f} rad/s is not below the position loop's 1/TR = "
            f"{1 / TR:.1f} rad/s (a force loop faster than the position loop is unstable)"
        )
    nyquist = math.pi / settings.period
    if wg > nyquist / 4:
        raise FswgenError(
            f"force controller: crossover {wg:.1f} rad/s is above a quarter of the {settings.period * 1000:.0f} ms "
            f"cycle's Nyquist frequency ({nyquist:.0f} rad/s)"
        )
    parts = _with_filter(system, settings)
    static = abs(_response(system, 0.0))
    gain = wg / static if settings.gain is None else settings.gain
    L0 = gain / (1j * wg) * _response(parts, wg) * np.exp(-1j * wg * settings.delay)
    dgn = 1.0 / abs(L0)
    dphi = (-180.0 + pm) - math.degrees(np.angle(L0))
    dphi = (dphi + 180.0) % 360.0 - 180.0
    dg = 20 * math.log10(dgn)
    s = control.tf("s")
    if abs(dphi) < 0.5:
        structure, stages = "integral", ()
        gain *= dgn
    elif (dg <= 0 and dphi < 0) or (dg >= 0 and dphi > 0 and dgn * math.cos(math.radians(dphi)) > 1.0):
        structure = "lag" if dphi < 0 else "lead"
        x, a = _stage(dgn, dphi)
        stages = ((a * x / wg, x / wg),)
    else:
        ophi = settings.phase_offset if settings.phase_offset is not None else max(-dphi, 0.0) + 5.0
        # the smallest lead gain that can give its phase (|G| > 1/cos φ), 1 dB above, and above Δg
        lead_floor = -20 * math.log10(math.cos(math.radians(min(dphi + ophi, 89.0))))
        og = settings.gain_offset if settings.gain_offset is not None else max(dg, lead_floor) + 1.0
        if not (dg - og < 0 and ophi > 0 and og > 0 and dphi + ophi > 0):
            raise FswgenError(
                f"force controller: offsets Og = {og} dB, Ophi = {ophi} deg do not make the lag stage (< 0, < 0) "
                f"and the lead stage (> 0, > 0) feasible for shifts {dg:+.1f} dB, {dphi:+.1f} deg (eq. 5.50-5.54)"
            )
        x1, a1 = _stage(10 ** ((dg - og) / 20), -ophi)
        x2, a2 = _stage(10 ** (og / 20), dphi + ophi)
        structure = "lead-lag"
        stages = ((a1 * x1 / wg, x1 / wg), (a2 * x2 / wg, x2 / wg))
    controller = gain / s
    for T1, T2 in stages:
        controller = controller * (1 + T1 * s) / (1 + T2 * s)
    controller = control.minreal(controller, verbose=False)
    filt = control.tf([1.0], [settings.filter_time, 1.0])
    discrete = control.sample_system(controller, settings.period, method="tustin", prewarp_frequency=wg)
    filt_d = control.sample_system(filt, settings.period, method="tustin")
    return ForceController(
        settings, rise, wg, pm, structure, gain, tuple(stages), (dg, dphi), controller, discrete, filt, filt_d
    )


@dataclass(frozen=True)
class Margins:
    crossover: float  # rad/s
    phase_margin: float  # deg
    gain_margin_db: float | None


def _margins(response: np.ndarray, w: np.ndarray) -> Margins:
    """Margins of the loop whose frequency response on the grid w is ``response``, by python-control
    (stability_margins on the frequency-response data, interpolated between the grid points).
    The response is evaluated on the state-space or transfer-function object itself: margin() on
    the object goes through polynomial coefficients, which lose the 30-state cell, and has no
    delay."""
    gm, pm, _, _, wc, _ = control.stability_margins(control.frd(response, w))
    if not np.isfinite(wc):
        raise FswgenError("force controller: the open loop has no gain crossover")
    return Margins(float(wc), float(pm), float(20 * np.log10(gm)) if np.isfinite(gm) else None)


def _frequency_response(system, points: np.ndarray) -> np.ndarray:
    return np.atleast_1d(np.squeeze(system(points)))


GRID_POINTS = 4000
"""Log-spaced frequencies of the margin computation: its spline then agrees with 20,000 points to
1e-8 deg on the lumped and the linearised-cell loops, robustness cases included; the crossover is
then solved on the loop itself (:func:`_refined`)."""


def _refined(margins: Margins, response: Callable[[float], complex], w: np.ndarray) -> Margins:
    """The gain crossover solved on the loop itself (|L(jω)| = 1 by Brent's method between the grid
    points around the interpolated one) and the phase margin from L there: a resonance near the
    crossover (an underdamped cascade) bends |L| between the grid points."""
    k = int(np.clip(np.searchsorted(w, margins.crossover), 1, w.size - 1))
    lo, hi = w[k - 1], w[k]

    def excess(x: float) -> float:
        return float(np.log(abs(response(x))))

    if excess(lo) * excess(hi) >= 0.0:
        return margins
    wc = optimize.brentq(excess, lo, hi, xtol=1e-14 * hi, rtol=4 * np.finfo(float).eps)
    pm = 180.0 + float(np.degrees(np.angle(response(wc))))
    pm += 360.0 * round((margins.phase_margin - pm) / 360.0)  # on python-control's branch of the phase
    return Margins(float(wc), pm, margins.gain_margin_db)


def continuous_margins(loop, delay: float) -> Margins:
    """Margins of loop(s) e^{−s delay}, ω from 1e−3 to 1e4 rad/s."""
    w = np.logspace(-3, 4, GRID_POINTS)

    def response(x):
        return complex(_frequency_response(loop, np.array([1j * x]))[0] * np.exp(-1j * x * delay))

    return _refined(_margins(_frequency_response(loop, 1j * w) * np.exp(-1j * w * delay), w), response, w)


def discrete_margins(loop, period: float) -> Margins:
    """Margins of the sampled loop L(z), z = e^{jωT}, up to the Nyquist frequency."""
    w = np.logspace(-3, math.log10(0.999 * math.pi / period), GRID_POINTS)

    def response(x):
        return complex(_frequency_response(loop, np.array([np.exp(1j * x * period)]))[0])

    return _refined(_margins(_frequency_response(loop, np.exp(1j * w * period)), w), response, w)


def loops(controller: ForceController, system):
    """(continuous open loop without the delay, discrete open loop with the held plant)."""
    continuous = _chain(_with_filter(system, controller.settings), controller.continuous)
    held = control.sample_system(system, controller.settings.period, method="zoh")
    discrete = _chain(held, controller.filter_discrete, controller.discrete)
    return continuous, discrete


def check_margins(controller: ForceController, system) -> tuple[Margins, Margins]:
    """Phase margins at the crossover of the continuous loop (with the delay) and the discrete loop."""
    continuous, discrete = loops(controller, system)
    return (
        continuous_margins(continuous, controller.settings.delay),
        discrete_margins(discrete, controller.settings.period),
    )


@dataclass(frozen=True)
class RobustnessCase:
    environment: float  # the factor on Ke, fe
    robot: float  # the factor on the joints' stiffness and damping
    pole_radius: float  # the largest |z| of the 12 ms closed loop's poles: < 1 is stable
    margins: Margins | None  # of the 12 ms loop (None when it does not cross over)

    @property
    def stable(self) -> bool:
        return self.pole_radius < 1.0


ROBUSTNESS_SCALES = (0.5, 2.0)
"""The issue's check (§5.5's robustness): Ke and the robot stiffness halved and doubled."""


def robustness(controller: ForceController, systems: dict[tuple[float, float], Any]) -> list[RobustnessCase]:
    """The designed controller on other plants, {(environment, robot): system}: closed-loop poles
    and the 12 ms loop's margins."""
    out = []
    for (environment, robot), system in sorted(systems.items()):
        radius = float(np.max(np.abs(control.poles(closed_loop(controller, system)))))
        try:
            margins = discrete_margins(loops(controller, system)[1], controller.settings.period)
        except FswgenError:
            margins = None
        out.append(RobustnessCase(environment, robot, radius, margins))
    return out


def difference_equation(tf: control.TransferFunction) -> tuple[list[float], list[float]]:
    """(b, a) of y[k] = Σ b_i u[k−i] − Σ_{i≥1} a_i y[k−i], a_0 = 1, from a discrete transfer function."""
    num, den = (np.atleast_1d(np.squeeze(v)) for v in control.tfdata(tf))
    num = np.concatenate([np.zeros(len(den) - len(num)), num])
    return [float(v / den[0]) for v in num], [float(v / den[0]) for v in den]


def _finite_or_none(value: float) -> float | None:
    """A number for JSON, None where there is none (a measured model carries no fit of ours)."""
    return float(value) if np.isfinite(value) else None


def controller_json(
    controller: ForceController,
    plant: LumpedZ,
    robots: dict[str, DisplacementModel],
    margins: tuple[Margins, Margins],
    source: dict[str, Any],
    cases: list[RobustnessCase] | None = None,
    overshoot: float | None = None,
) -> dict[str, Any]:
    """The ``fswgen-force-controller/1`` document (``fswgen design-force --json``)."""
    s = controller.settings
    num, den = (np.atleast_1d(np.squeeze(v)).tolist() for v in control.tfdata(controller.continuous))
    b, a = difference_equation(controller.discrete)
    bf, af = difference_equation(controller.filter_discrete)
    cont, disc = margins
    return {
        "format": "fswgen-force-controller/1",
        "source": source,
        "settings": {
            "performance": s.performance,
            "surface": s.surface,
            "filter_time": s.filter_time,
            "delay": s.delay,
            "period": s.period,
            "crossover_rule": s.crossover_rule,
        },
        "plant": {
            "lumped_z": {"KRz": plant.KRz, "fRz": plant.fRz, "MRz": plant.MRz, "Ke": plant.Ke, "fe": plant.fe},
            "standard_form": {k: float(v) for k, v in plant.standard_form().items()},
            "displacement": {
                d: {
                    "Kdis": m.Kdis,
                    "TR": m.TR,
                    "xi_R": m.xi,
                    "fit_percent": _finite_or_none(m.fit_percent),
                    "rms": _finite_or_none(m.rms),
                    "third_order": {"num": m.third_order[0], "den": m.third_order[1]},
                    "third_order_fit_percent": _finite_or_none(m.third_fit_percent),
                    "third_order_rms": _finite_or_none(m.third_rms),
                }
                for d, m in robots.items()
            },
        },
        "design": {
            "rise_time": controller.rise_time,
            "overshoot_percent": overshoot,
            "crossover": controller.crossover,
            "phase_margin": controller.phase_margin,
            "gain_shift_db": controller.shifts[0],
            "phase_shift_deg": controller.shifts[1],
            "structure": controller.structure,
            "K_FC": controller.gain,
            "stages": [{"T1": t1, "T2": t2} for t1, t2 in controller.stages],
        },
        "continuous": {"num": [float(v) for v in num], "den": [float(v) for v in den]},
        "discrete": {"controller": {"b": b, "a": a}, "filter": {"b": bf, "a": af}},
        "margins": {
            "continuous": {
                "crossover": cont.crossover,
                "phase_margin": cont.phase_margin,
                "gain_margin_db": cont.gain_margin_db,
            },
            "discrete": {
                "crossover": disc.crossover,
                "phase_margin": disc.phase_margin,
                "gain_margin_db": disc.gain_margin_db,
            },
        },
        "robustness": [
            {
                "environment": c.environment,
                "robot": c.robot,
                "stable": c.stable,
                "pole_radius": c.pole_radius,
                "phase_margin": c.margins.phase_margin if c.margins else None,
                "gain_margin_db": c.margins.gain_margin_db if c.margins else None,
            }
            for c in cases or []
        ],
    }
