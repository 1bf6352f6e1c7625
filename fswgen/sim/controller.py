"""The KUKA-style cascaded joint controller of the simulator (thesis §5.6, eq. 5.58–5.81, Fig. 5.16–5.18).

Per joint, on the motor-side measurements θl, θ̇l:
    εv = Kp (qd − θl)                                 every 2 ms   (eq. 5.76)
    εa = Kv (εv + q̇d − θ̇l) + Ki ∫ (εv + q̇d − θ̇l) dt    every 0.5 ms (eq. 5.77)
    Γm = kt Ic,  Ic = Is + Iref,  Is = Ka εa,  Ka = kt⁻¹ N⁻ᵀ Me(qd)       (eq. 5.66–5.74)
    kt Iref = Γref = N⁻ᵀ [Me(qd) q̈d + H(qd, q̇d) + Ffe(q̇d)]               (eq. 5.64–5.65)
so that Γm = N⁻ᵀ [Me(qd)(q̈d + εa) + H(qd, q̇d) + Ffe(q̇d)] (eq. 5.84), plus the robot file's
joint_torques at qd (the KR500's compensator is part of its rigid model). With a rigid robot the
error obeys s³ + Kv s² + (Ki + Kv Kp) s + Ki Kp = 0 (eq. 5.80): :func:`gains_from_poles` places
its three roots.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fswgen.dynamics.numeric import NumericModel
from fswgen.errors import FswgenError
from fswgen.robot.description import CorrectionPath, Pole, Robot, cascade_poles, pole_list
from fswgen.sim.cell import ControllerData

DEFAULT_POLES = (-15.0, -50.0, -80.0)
"""rad/s: well below the bare KR500's lowest joint–motor mode (≈ 100 rad/s) and the 2 ms position loop."""


def inertia_ratio(model: NumericModel, q: np.ndarray) -> np.ndarray:
    """λ(q), the largest eigenvalue of (NᵀIaN)⁻¹ Me(q), Me = M + NᵀIaN (eq. 5.62), per row of q.

    The velocity loop feeds its error back through Me(qd) (Ka of eq. 5.74), but far above the
    joint modes a motor accelerates only its rotor: at the loop's Nyquist frequency the sampled
    loop of period T is a proportional loop on NᵀIaN, whose pole 1 − Kv T λ leaves the unit circle
    when Kv T λ > 2. λ is the arm's inertia over the rotors' as the velocity loop sees it. The
    bound is approximate: the KR500 with its FSW spindle diverged where Kv T λ passed ≈ 2.1 along
    the identification trajectory and at a hold pose holds at 1.7 and diverges at 3
    (tests/test_simulator.py), where the bare arm still holds at 3 (docs/simulator.md).
    """
    drives = model.robot.drives
    assert drives is not None
    N = np.asarray(drives.ratio, dtype=float)
    rotors = N.T @ np.diag(drives.rotor_inertia) @ N
    lower = np.linalg.cholesky(rotors)
    inv = np.linalg.inv(lower)
    q = np.atleast_2d(q)
    scaled = inv @ np.asarray(model.inertia_matrix(q)) @ inv.T
    return 1.0 + np.linalg.eigvalsh(scaled)[:, -1]


def gains_from_poles(poles: tuple[Pole, Pole, Pole]) -> tuple[float, float, float]:
    """(Kp, Kv, Ki) whose closed loop s³ + Kv s² + (Ki + Kv Kp) s + Ki Kp has these roots (eq. 5.80).

    With c(s) = s³ + c2 s² + c1 s + c0: Kv = c2 and Kp is a root of c2 Kp² − c1 Kp + c0 = 0
    (the larger, the stiffer position loop), Ki = c0 / Kp. The poles may hold a complex-conjugate
    pair (an underdamped position loop). Refuses poles that no real gains give.
    """
    roots = np.array(poles, dtype=complex)
    coeffs = np.poly(roots)
    if np.any(roots.real >= 0) or np.max(np.abs(coeffs.imag)) > 1e-9 * np.max(np.abs(coeffs)):
        raise FswgenError(
            f"controller poles {pole_list(poles)}: they must all be in the left half-plane, "
            "a complex one with its conjugate"
        )
    c2, c1, c0 = coeffs.real[1], coeffs.real[2], coeffs.real[3]
    disc = c1 * c1 - 4 * c2 * c0
    if disc < 0:
        raise FswgenError(
            f"controller poles {pole_list(poles)}: no real gains place them (c1² < 4 c2 c0 in eq. 5.80); "
            "spread them further apart"
        )
    kp = (c1 + np.sqrt(disc)) / (2 * c2)
    return float(kp), float(c2), float(c0 / kp)


def with_cascade_poles(robot: Robot, poles) -> Robot:
    """The robot with other cascade poles (``--poles``): the model is the same, so nothing is
    derived or compiled again; the poles are checked for real gains here (eq. 5.80)."""
    import dataclasses

    if robot.drives is None:
        raise FswgenError(f"{robot.source}: drives: --poles needs the flexible joints and motors")
    try:
        poles = cascade_poles(poles)
    except ValueError as error:
        raise FswgenError(f"--poles: three negative poles (rad/s; a complex pair as -27+20j): {error}") from None
    gains_from_poles(poles)
    return dataclasses.replace(robot, drives=dataclasses.replace(robot.drives, cascade_poles=poles))


@dataclass(frozen=True)
class CascadeController:
    """The discrete cascade of Fig. 5.18 for all joints: its poles, periods and gains. The loop
    itself runs compiled in the cell kernel (:mod:`fswgen.sim.cell`, ``run_cycle``)."""

    model: NumericModel
    poles: tuple[Pole, Pole, Pole] | None = None  # None: the robot file's drives.cascade_poles
    path: CorrectionPath | None = None  # None: the robot file's drives.correction_path
    position_period: float = 0.002
    velocity_period: float = 0.0005

    def __post_init__(self) -> None:
        if self.model.robot.drives is None:
            raise FswgenError(f"{self.model.robot.source}: drives: the controller needs the gear matrix and motors")
        if self.poles is None:
            object.__setattr__(self, "poles", tuple(self.model.robot.drives.cascade_poles))
        if self.path is None:
            object.__setattr__(self, "path", self.model.robot.drives.correction_path)
        ratio = self.position_period / self.velocity_period
        if self.velocity_period <= 0 or abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise FswgenError(
                f"controller periods: the position period ({self.position_period} s) must be a whole multiple "
                f"of the velocity period ({self.velocity_period} s)"
            )

    @property
    def gains(self) -> tuple[float, float, float]:
        """(Kp, Kv, Ki) of eq. 5.80 for the poles."""
        assert self.poles is not None  # set in __post_init__
        return gains_from_poles(self.poles)

    def velocity_loop_gain(self, q: np.ndarray) -> np.ndarray:
        """Kv T λ(q) per row of q: near 2 and above the velocity loop diverges (:func:`inertia_ratio`)."""
        return self.gains[1] * self.velocity_period * inertia_ratio(self.model, q)

    def data(self) -> ControllerData:
        return ControllerData(
            np.array(self.gains),
            np.asarray(self.model.robot.drives.torque_constant, dtype=float),
            np.array([self.velocity_period, round(self.position_period / self.velocity_period)], dtype=float),
        )
