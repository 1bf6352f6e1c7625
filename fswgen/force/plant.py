"""Plant models of the axial-force loop (thesis §5.3–5.4, eq. 5.1–5.26).

- The lumped robot–environment model in z (eq. 5.1–5.15): the robot's joint stiffness, joint
  damping and inertia seen at the tool in base-frame z, KRz = (J⁻ᵀ Kr J⁻¹)₃₃, fRz = (J⁻ᵀ D J⁻¹)₃₃,
  MRz = (J⁻ᵀ M(q0) J⁻¹)₃₃ (Abele's and Dumas' Cartesian transformations, eq. 5.8–5.11, at the
  initial configuration), with the environment's Ke, fe from an identified process model:

      GPc(s) = (Ke + fe s)(KRz + fRz s) / (MRz s² + (fRz + fe) s + KRz + Ke)       (eq. 5.6)
      GP0(s) = −(Ke + fe s)(MRz s² + fRz s + KRz) / (MRz s² + (fRz + fe) s + KRz + Ke)  (eq. 5.7)

  Fz = GPc Zc + GP0 Z0: Zc the commanded tool height, Z0 the zero-force height (the surface).
  With the force on the tool positive when it presses, Fz = Ke (Z0 − Z) + fe (Ż0 − Ż), and GPc,
  GP0 change sign relative to eq. 5.2's convention; the design works with |GPc|'s phase.
- The rigid-robot displacement model Zd → Zc (eq. 5.16, 5.26): 2 mm step responses of the
  simulated cell (motor-side tool position DGM(θl)), fitted as a second-order process model
  Kdis/(1 + 2ξR TR s + TR² s²) and a third-order transfer function (scipy least squares on the
  simulated responses), with the fit % (100 (1 − ‖y − ŷ‖/‖y − ȳ‖), Matlab's) and RMS error.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
from scipy import optimize, signal

from fswgen.errors import FswgenError


@dataclass(frozen=True)
class LumpedZ:
    """The lumped mass model in z and the environment (eq. 5.1)."""

    KRz: float  # N/m
    fRz: float  # N s/m
    MRz: float  # kg
    Ke: float  # N/m
    fe: float  # N s/m

    def gpc(self) -> control.TransferFunction:
        """Fz / Zc (eq. 5.6), with Fz the force on the tool when the command goes down (−Zc)."""
        num = np.polymul([self.fe, self.Ke], [self.fRz, self.KRz])
        return control.tf(num, self.denominator())

    def gp0(self) -> control.TransferFunction:
        """Fz / Z0 (eq. 5.7): the force that a rise of the surface adds."""
        num = np.polymul([self.fe, self.Ke], [self.MRz, self.fRz, self.KRz])
        return control.tf(num, self.denominator())

    def denominator(self) -> list[float]:
        return [self.MRz, self.fRz + self.fe, self.KRz + self.Ke]

    def standard_form(self) -> dict[str, float]:
        """GPc = KP (1 + τe s)(1 + τRz s) / (1 + 2 ξP TP s + TP² s²) (eq. 5.12–5.15)."""
        k = self.KRz + self.Ke
        return {
            "KP": self.Ke * self.KRz / k,
            "tau_e": self.fe / self.Ke,
            "tau_Rz": self.fRz / self.KRz,
            "TP": float(np.sqrt(self.MRz / k)),
            "xi_P": (self.fRz + self.fe) / (2.0 * np.sqrt(self.MRz * k)),
            "omega_D": float(np.sqrt(self.KRz / self.MRz)),
            "xi_D": self.fRz / (2.0 * np.sqrt(self.MRz * self.KRz)),
        }

    def scaled(self, environment: float = 1.0, robot: float = 1.0) -> LumpedZ:
        """Ke, fe scaled by ``environment``; KRz, fRz by ``robot`` (robustness checks)."""
        return LumpedZ(self.KRz * robot, self.fRz * robot, self.MRz, self.Ke * environment, self.fe * environment)


def cartesian_matrix(J: np.ndarray, A: np.ndarray) -> np.ndarray:
    """The joint-space matrix A (stiffness, damping, inertia) seen at the tool: (J A⁻¹ Jᵀ)⁻¹,
    J⁻ᵀ A J⁻¹ (eq. 5.11) for a square J, and for a redundant arm the operational-space form
    (Khatib's inertia for A = M: the tool's motion with the null space free)."""
    return np.linalg.inv(J @ np.linalg.solve(A, J.T))


def lumped_z(robot, model, q0: np.ndarray, Ke: float, fe: float) -> LumpedZ:
    """KRz, fRz, MRz at q0 from Kr, the joint damping D and M(q0) (eq. 5.8–5.11): the Cartesian
    matrices J⁻ᵀ A J⁻¹ along the tool's axis z7 at q0, eᵀ J⁻ᵀ A J⁻¹ e with e = [z7; 0] (the
    direction the force loop acts in; the (3, 3) entry of eq. 5.11 for a vertical tool), computed
    as :func:`cartesian_matrix`, (J A⁻¹ Jᵀ)⁻¹, which also holds for a redundant arm (n > 6)."""
    from fswgen.kinematics.jacobians import jacobian
    from fswgen.kinematics.transforms import frame_transform

    J = jacobian(robot, q0)
    d = robot.drives
    e = np.concatenate([frame_transform(robot, q0)[:3, 2], np.zeros(3)])
    cart = lambda A: float(e @ cartesian_matrix(J, A) @ e)  # noqa: E731
    return LumpedZ(
        cart(np.diag(d.stiffness)), cart(np.diag(d.damping)), cart(model.inertia_matrix(q0)), float(Ke), float(fe)
    )


def lumped_along(robot, model, q: np.ndarray, Ke: float, fe: float) -> dict[str, np.ndarray]:
    """KRz, fRz, MRz and the standard form of GPc (eq. 5.8–5.15) at every configuration of ``q``
    (P, n), e.g. along a seam (Fig. 5.3): {name: (P,) array}."""
    rows = [lumped_z(robot, model, qk, Ke, fe) for qk in np.asarray(q, dtype=float)]
    out = {name: np.array([getattr(r, name) for r in rows]) for name in ("KRz", "fRz", "MRz")}
    forms = [r.standard_form() for r in rows]
    out.update({name: np.array([f[name] for f in forms]) for name in forms[0]})
    return out


@dataclass(frozen=True)
class DisplacementModel:
    """Kdis / (1 + 2 ξR TR s + TR² s²) (eq. 5.26) and the 3rd-order fit, with their fit quality."""

    direction: str
    Kdis: float
    TR: float
    xi: float
    fit_percent: float
    rms: float  # m
    third_order: tuple[list[float], list[float]]  # (num, den) of the 3rd-order TF
    third_fit_percent: float
    third_rms: float

    def transfer_function(self) -> control.TransferFunction:
        return control.tf([self.Kdis], [self.TR**2, 2 * self.xi * self.TR, 1.0])


def fit_percent(y: np.ndarray, fitted: np.ndarray) -> float:
    """100 (1 − ‖y − ŷ‖ / ‖y − mean y‖), the normalised fit of system identification."""
    return float(100.0 * (1.0 - np.linalg.norm(y - fitted) / np.linalg.norm(y - np.mean(y))))


def forced_response(num, den, t, u) -> np.ndarray:
    """The response of num/den to the input u(t) (scipy lsim), its scaling warnings silenced."""
    import warnings

    with warnings.catch_warnings():  # lsim warns of badly scaled coefficients on some trial points
        warnings.simplefilter("ignore", signal.BadCoefficients)
        return signal.lsim((num, den), u, t)[1]


def fit_displacement(direction: str, t: np.ndarray, u: np.ndarray, y: np.ndarray) -> DisplacementModel:
    """Fit eq. 5.26 and a third-order model (one zero, three poles) to a step response."""
    if np.ptp(u) <= 0:
        raise FswgenError(f"displacement model {direction}: the input does not move")

    def second(p):
        K, T, xi = p
        return forced_response([K], [T * T, 2 * xi * T, 1.0], t, u) - y

    res = optimize.least_squares(second, [1.0, 0.05, 0.7], bounds=([0.5, 1e-3, 0.05], [1.5, 2.0, 5.0]))
    K, T, xi = map(float, res.x)
    fitted = y + res.fun

    def third_tf(p):
        K3, T3, xi3, tau, b = p
        return [K3 * b, K3], list(np.polymul([T3 * T3, 2 * xi3 * T3, 1.0], [tau, 1.0]))

    def third(p):
        return forced_response(*third_tf(p), t, u) - y

    # K (1 + b s) / ((T² s² + 2 ξ T s + 1)(τ s + 1)): stable by construction, from the 2nd-order fit
    res3 = optimize.least_squares(
        third, [K, T, xi, T / 5, 0.0], bounds=([0.5, 1e-4, 0.05, 1e-5, -1.0], [1.5, 2.0, 5.0, 1.0, 1.0])
    )
    num3, den3 = third_tf(res3.x)
    num3 = [float(v) / den3[0] for v in num3]
    den3 = [float(v) / den3[0] for v in den3]
    fitted3 = y + res3.fun
    return DisplacementModel(
        direction,
        K,
        T,
        xi,
        fit_percent(y, fitted),
        float(np.sqrt(np.mean(res.fun**2))),
        (num3, den3),
        fit_percent(y, fitted3),
        float(np.sqrt(np.mean(res3.fun**2))),
    )


STEP = 2e-3  # m, the thesis' step (§5.4)


def displacement_steps(
    plant, controller, seam_start, near, duration: float = 1.0, t_step: float = 0.1, directions: str = "xyz"
):
    """{direction: (t, u, y)}: 2 mm steps of the tool position correction in x, y, z at ``t_step``
    sent every 12 ms as an external computer does (§5.4), u the desired displacement, y the
    commanded one, DGM(θl) − DGM(θl(0)) (eq. 5.16), from the simulated cell without contact."""
    from fswgen.kinematics.inverse_geometry import inverse_geometric_model
    from fswgen.kinematics.reference_trajectories import TOOL_DOWN, sample_times
    from fswgen.kinematics.trajectory import Trajectory
    from fswgen.kinematics.transforms import frame_transform
    from fswgen.sim.simulator import simulate

    robot = plant.model.robot
    t = sample_times(duration)
    T = np.eye(4)
    T[:3, :3] = TOOL_DOWN
    T[:3, 3] = np.array(seam_start)
    q0 = np.array(inverse_geometric_model(robot, T, near=np.array(near))[0].q)
    hold = Trajectory("hold", t, np.tile(q0, (t.size, 1)), np.zeros((t.size, robot.n)), np.zeros((t.size, robot.n)))
    out = {}
    for axis, name in enumerate("xyz"):
        if name not in directions:
            continue
        unit = np.eye(3)[axis]
        log = simulate(plant, controller, hold, correction=lambda tk, *_, u=unit: STEP * u * (tk >= t_step))
        y = frame_transform(robot, log.theta_l)[:, axis, 3]
        # the correction sent at t_k acts from t_k on: the desired displacement steps at t_step
        out[name] = (log.t, STEP * (log.t >= t_step), y - y[0])
    return out
