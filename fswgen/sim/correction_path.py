"""The path of an external correction into the cabinet's position loop (KUKA RSI, thesis §5.4).

A correction sent every 12 ms (a tool-position shift, or the deflection compensation) does not
reach the joint set-points at once: the cabinet adds it to the interpolated path after a dead
time and through its own smoothing. The thesis measures the whole path, position loop included,
as the second-order displacement model G_R(s) = Kdis / (1 + 2 ξR TR s + TR² s²) (eq. 5.26,
Table 5.2: TR 0.095 s, ξR 0.68 on the KR500), which the simulated P–PI cascade alone cannot
reproduce: with real gains its error poles (eq. 5.80) leave the step overdamped and four times
faster (TR 0.023 s).

fswgen models the path, whose structure the thesis does not publish, as a dead time of
``delay_cycles`` whole 12 ms cycles and a second-order low-pass

    Gpath(s) = e^{−s d T} ω² / (s² + 2 ξ ω s + ω²),    T = 12 ms, d = delay_cycles,

applied per joint to the correction's joint offset once per cycle, the input held over the cycle
(the exact zero-order-hold discretisation), the output of the cycle's end held over the next
cycle. ``omega = 0`` is no filter. A path whose x or y low-pass differs from z's acts on the
Cartesian correction instead, as an RSI filter object acts on each correction signal: the joint
offset o is mapped to the twist J(q) o, each of its six components passes through its own
direction's low-pass (the rotations through z's), and the result back through J(q)⁻¹
(:class:`CartesianPathState`; at a fixed pose the same as filtering the joint offsets when the
low-passes are all equal). ``fswgen tune-cell`` chooses ω and ξ (and the dead time,
and optionally the cascade's speed) so that the simulated step matches a measured displacement
model; the bundled robots have no path (d = 0, no filter): a correction acts in the cycle it is
sent, as before.
"""

from __future__ import annotations

from collections import deque

import control
import numpy as np
from scipy import linalg

from fswgen.kinematics.cycle import CYCLE  # the 12 ms RSI exchange period (§5.4)
from fswgen.kinematics.jacobians import joint_offset
from fswgen.robot.description import CorrectionPath


def discrete(path: CorrectionPath) -> tuple[np.ndarray, np.ndarray]:
    """(Φ, Γ) of z's low-pass (the joint path's): see :func:`discrete_low_pass`."""
    return discrete_low_pass(path.omega, path.xi)


def discrete_low_pass(w: float, xi: float) -> tuple[np.ndarray, np.ndarray]:
    """(Φ, Γ) of the low-pass's state x = (y, ẏ) over one cycle with the input held:
    x⁺ = Φ x + Γ u, Φ = e^{A T}, Γ = ∫₀ᵀ e^{A s} ds B (the zero-order-hold equivalent)."""
    A = np.array([[0.0, 1.0], [-w * w, -2.0 * xi * w]])
    B = np.array([0.0, w * w])
    big = np.zeros((3, 3))  # the augmented exponential gives both at once (Van Loan)
    big[:2, :2], big[:2, 2] = A * CYCLE, B * CYCLE
    E = linalg.expm(big)
    return E[:2, :2], E[:2, 2]


def transfer_function(path: CorrectionPath, pade_order: int = 4) -> control.TransferFunction:
    """Gpath(s), the dead time by a Padé approximant (the force design on the cell)."""
    tf = control.tf([1.0], [1.0])
    if path.omega > 0.0:
        w = path.omega
        tf = tf * control.tf([w * w], [1.0, 2.0 * path.xi * w, w * w])
    if path.delay_cycles > 0:
        tf = tf * control.tf(*control.pade(path.delay_cycles * CYCLE, pade_order))
    return tf


class PathState:
    """The path's state for n joint offsets: ``step(offset)`` once per 12 ms cycle returns the
    offset the position loop holds over the next cycle."""

    def __init__(self, path: CorrectionPath, n: int) -> None:
        self.path = path
        self.queue: deque[np.ndarray] = deque([np.zeros(n)] * path.delay_cycles)
        self.state = np.zeros((2, n))
        if path.omega > 0.0:
            self.Phi, self.Gamma = discrete(path)

    def step(self, offset: np.ndarray) -> np.ndarray:
        offset = np.asarray(offset, dtype=float)
        if self.path.delay_cycles > 0:
            self.queue.append(offset.copy())
            offset = self.queue.popleft()
        if self.path.omega <= 0.0:
            return offset
        self.state = self.Phi @ self.state + np.outer(self.Gamma, offset)
        return self.state[0].copy()


CARTESIAN = ("x", "y", "z", "z", "z", "z")
"""The low-pass of each component of the twist (vx, vy, vz, ωx, ωy, ωz): the rotations take z's."""


class CartesianPathState:
    """The path acting on the Cartesian correction (a path with x or y low-passes of their own):
    ``step(offset, J)`` once per 12 ms cycle maps the joint offset to the twist J offset, delays it,
    filters each component by its direction's low-pass and returns J⁻¹ of the result
    (:func:`fswgen.kinematics.jacobians.joint_offset`)."""

    def __init__(self, path: CorrectionPath) -> None:
        self.path = path
        self.queue: deque[np.ndarray] = deque([np.zeros(6)] * path.delay_cycles)
        self.state = np.zeros((2, 6))
        passes = [path.low_pass(direction) for direction in CARTESIAN]
        self.filtered = np.array([w > 0.0 for w, _ in passes])
        pairs = [discrete_low_pass(w, xi) if w > 0.0 else (np.eye(2), np.zeros(2)) for w, xi in passes]
        self.Phi = np.array([phi for phi, _ in pairs])  # (6, 2, 2)
        self.Gamma = np.array([gamma for _, gamma in pairs]).T  # (2, 6)

    def step(self, offset: np.ndarray, J: np.ndarray) -> np.ndarray:
        twist = J @ np.asarray(offset, dtype=float)
        if self.path.delay_cycles > 0:
            self.queue.append(twist.copy())
            twist = self.queue.popleft()
        self.state = np.einsum("cij,jc->ic", self.Phi, self.state) + self.Gamma * twist
        held = np.where(self.filtered, self.state[0], twist)
        return joint_offset(J, held)
