"""Identification of the base parameters from a robot log: Gautier's IDIM with weighted least squares.

1. Positions through a zero-phase Butterworth low-pass (``cutoff``), rates and accelerations by
   central differences of the filtered signals. Torques: the log's measured ``tau<j>`` where it
   has them, unfiltered (the parallel decimation filters them as it filters W, so that a Coulomb
   step is seen alike on both sides); otherwise from the motor currents and the motor positions seen
   through the gears ``thetal<j>`` (θl = N⁻¹θ, what a KUKA cabinet gives),
   Γ = Nᵀ (kt I − Ia θ̈ − Ffm(θ̇)) − T_extra(q), θ = N θl, the currents through the same low-pass
   as θ̈ (thesis eq. 5.58; rotor inertia,
   motor-side friction and the extra joint torques of the robot file are taken as known). Link
   positions: the log's ``q<j>`` when asked (link encoders), otherwise θl less the joints'
   deflection Γs/Kr (eq. 2.56, the drives' stiffness), Γs the springs' torque, which carries the
   robot file's extra joint torques too (:func:`link_positions`).
2. The regressor W = Y(q, q̇, q̈) (base parameters, then Coulomb and viscous joint friction) and
   the torques are filtered and decimated in parallel (scipy.signal.decimate, zero phase), which
   removes what the model does not hold (ripple, resonances) from both sides alike.
3. Ordinary least squares per joint gives each joint's error variance σ_j²; the rows of joint j
   are weighted by 1/σ_j and the weighted least squares gives β̂, its covariance
   C = σ_w² (WᵀW)⁻¹_weighted and each parameter's σ, widened by √τ for the correlation of the
   filtered residuals (τ = 1 + 2 Σ ρ_k, as for the process models), and %σ = 100 σ/|β̂|. Rows
   where a joint, or a motor driving it, is slow are left out (the sign of Coulomb friction is
   uncertain there).
4. Essential parameters: the parameters a simplification found negligible are dropped; then,
   while any %σ exceeds ``max_relative_sigma``, one of those above it is dropped at a time, the
   one whose removal raises the weighted residual least (a backward selection: the largest %σ
   alone may be a needed parameter's, inflated by its collinearity with poorly excited ones); β̂
   is estimated again each time (the dropped ones are 0).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fswgen.dynamics.model import SymbolicModel
from fswgen.dynamics.numeric import NumericModel
from fswgen.errors import FswgenError
from fswgen.fsw.identification import correlation_time
from fswgen.io.tables import read_table, sampling_period


@dataclass(frozen=True)
class IdentificationSettings:
    cutoff: float = 5.0  # Hz, the zero-phase low-pass on q and on the currents
    order: int = 4  # Butterworth order (applied forward and backward)
    decimation: int = 4  # parallel decimation factor of W and the torques
    positions: str = "thetal"  # "thetal" (motor positions through the gears) or "q" (link encoders)
    max_relative_sigma: float | None = 30.0  # %, essential-parameter threshold (None: keep all)
    dropped: tuple[str, ...] = ()  # parameters left out (e.g. a simplification's negligible ones)
    filtered: bool = True  # False: plain OLS on unfiltered data (for comparison)
    weighted: bool = True
    offsets: bool = False  # a constant torque offset per joint, identified with the rest
    slow: float = 0.15  # rows of joint j left out where a motor driving it turns slower than this
    # fraction of its top speed (the sign of Coulomb friction is uncertain there)


@dataclass(frozen=True)
class IdentifiedParameters:
    names: tuple[str, ...]  # every regressor column, in order
    values: np.ndarray  # β̂, 0 for the dropped columns
    sigma: np.ndarray  # σ of each estimate (0 for dropped), for independent errors
    correlation: float  # τ = 1 + 2 Σ ρ_k of the residuals (the largest of the joints'): σ·√τ for correlated ones
    kept: np.ndarray  # bool per column
    dropped_reason: dict[str, str]
    condition: float  # cond of the (weighted) regressor of the kept columns
    joint_sigma: np.ndarray  # σ_j of each joint's torque error (N m or N)
    residual_rms: np.ndarray  # RMS of (measured − predicted) torque per joint on the log
    torque_rms: np.ndarray  # RMS of the measured torque per joint
    system: tuple[np.ndarray, np.ndarray, np.ndarray]  # (W, τ, weights) of the rows used, all columns
    t: np.ndarray  # the decimated samples' times
    measured: np.ndarray  # (P, n) decimated measured torques
    predicted: np.ndarray  # (P, n) W β̂ at those samples
    rows: int
    settings: IdentificationSettings = field(repr=False, default_factory=IdentificationSettings)

    @property
    def sigma_correlated(self) -> np.ndarray:
        """σ widened for the correlation of filtered residuals: σ·√τ."""
        return self.sigma * np.sqrt(self.correlation)

    @property
    def relative_sigma(self) -> np.ndarray:
        """%σ of each kept estimate, with the widened σ."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(self.kept, 100.0 * self.sigma_correlated / np.abs(self.values), np.nan)


@dataclass(frozen=True)
class IdentificationLog:
    path: str
    t: np.ndarray
    q: np.ndarray | None  # link positions q<j>, when asked
    theta_l: np.ndarray | None  # motor positions through the gears thetal<j>
    current: np.ndarray | None
    torque: np.ndarray | None


def read_identification_log(path: str | Path, n: int, positions: str = "thetal") -> IdentificationLog:
    """t, the joint positions (``thetal<j>``, or ``q<j>`` with ``positions="q"``), and the currents
    ``I<j>`` (with ``thetal<j>`` for the motors' motion) or the measured torques ``tau<j>``;
    one-line errors for a missing column, NaNs, too few rows, uneven sampling."""
    if positions not in ("thetal", "q"):
        raise FswgenError(f"--positions: '{positions}' is not thetal or q")
    header, _ = read_table(path)
    joints = range(1, n + 1)
    torque, current = [f"tau{j}" for j in joints], [f"I{j}" for j in joints]
    motors = [f"thetal{j}" for j in joints]
    links = [f"q{j}" for j in joints]
    effort = torque if all(c in header for c in torque) else current
    needed = ["t", *(links if positions == "q" else motors), *effort]
    if effort is current and positions == "q":
        needed += motors
    missing = [c for c in needed if c not in header]
    if missing:
        raise FswgenError(
            f"{path}: line 1: missing column {missing[0]} (identification needs t, thetal1..thetal{n} or "
            f"q1..q{n} with --positions q, and I1..I{n} or tau1..tau{n})"
        )
    header, table = read_table(path, finite=needed)
    if table.shape[0] < 50:
        raise FswgenError(f"{path}: {table.shape[0]} rows; identification needs at least 50")
    columns = {name: table[:, k] for k, name in enumerate(header)}
    sampling_period(columns["t"], path)

    def stack(names: list[str]) -> np.ndarray | None:
        return np.column_stack([columns[c] for c in names]) if all(c in needed for c in names) else None

    return IdentificationLog(str(path), columns["t"], stack(links), stack(motors), stack(current), stack(torque))


def _lowpass(x: np.ndarray, period: float, settings: IdentificationSettings) -> np.ndarray:
    from scipy.signal import butter, filtfilt

    nyquist = 0.5 / period
    if not 0 < settings.cutoff < nyquist:
        raise FswgenError(f"--cutoff: {settings.cutoff:g} Hz must be between 0 and the log's Nyquist {nyquist:g} Hz")
    b, a = butter(settings.order, settings.cutoff / nyquist)
    return filtfilt(b, a, x, axis=0)


def _derivative(x: np.ndarray, period: float) -> np.ndarray:
    return np.gradient(x, period, axis=0)


def joint_spring_torques(numeric: NumericModel, dtheta_l, ddtheta_l, current) -> np.ndarray:
    """The torque the joints' springs carry, Nᵀ (kt I − Ia θ̈ − Ffm(θ̇)), θ = N θl (eq. 2.55–2.56):
    the motors' torque less their rotors' inertia and friction."""
    drives = numeric.robot.drives
    N = drives.ratio_matrix()
    kt, Ia = np.asarray(drives.torque_constant), np.asarray(drives.rotor_inertia)
    Fc = np.array([f.Fc for f in drives.friction])
    Fv = np.array([f.Fv for f in drives.friction])
    dtheta, ddtheta = dtheta_l @ N.T, ddtheta_l @ N.T
    # below MOVING the motor is at rest: the sign of a rounding-level rate (a filtered constant's
    # differences, 1e-13 rad/s) would toggle the Coulomb torque at every row
    moving = np.where(np.abs(dtheta) >= MOVING, np.sign(dtheta), 0.0)
    motor = kt * current - Ia * ddtheta - (Fc * moving + Fv * dtheta)
    return motor @ N


def measured_torques(numeric: NumericModel, q, theta_l, dtheta_l, ddtheta_l, current) -> np.ndarray:
    """Γ = Nᵀ (kt I − Ia θ̈ − Ffm(θ̇)) − T_extra(q), θ = N θl (eq. 5.58): what M q̈ + H + Ffr must equal."""
    return joint_spring_torques(numeric, dtheta_l, ddtheta_l, current) - numeric.extra_torques(q)


def link_positions(numeric: NumericModel, theta_l, dtheta_l, ddtheta_l, current) -> np.ndarray:
    """q = θl − Kr⁻¹ Γs (eq. 2.56), Γs the joints' spring torque (:func:`joint_spring_torques`). The
    spring also carries the robot file's extra joint torques (the KR500's A2 compensator acts on
    the link beside it), so the deflection is not Kr⁻¹ of the model's torque M q̈ + H + Ffr."""
    spring = joint_spring_torques(numeric, dtheta_l, ddtheta_l, current)
    return theta_l - spring / np.asarray(numeric.robot.drives.stiffness)


MOVING = 1e-4
"""rad/s (m/s): slower than this a joint or motor does not move at all (a log at rest: its
differences are rounding noise, whose signs would feed the Coulomb columns)."""


def _fast_rows(model: SymbolicModel, qd: np.ndarray, settings: IdentificationSettings, rows: int) -> np.ndarray:
    """Mask of the stacked rows (sample, joint) kept: joint j's row is left out where joint j, or a
    motor whose friction reaches it (N_kj ≠ 0), is slower than ``settings.slow`` of its top speed."""
    n = model.n
    drives = model.robot.drives
    N = drives.ratio_matrix() if drives is not None else np.eye(n)
    step = settings.decimation if settings.filtered and settings.decimation > 1 else 1
    rates = qd[::step][:rows]
    speed = np.abs(rates @ N.T)  # motor speeds at the kept samples
    slow = speed < np.maximum(settings.slow * np.max(speed, axis=0), MOVING)
    slow_joint = np.abs(rates) < np.maximum(settings.slow * np.max(np.abs(rates), axis=0), MOVING)
    reaches = np.abs(N) > 0  # reaches[k, j]: motor k's friction acts on joint j
    mask = ~slow_joint
    for j in range(n):
        mask[:, j] &= ~np.any(slow[:, reaches[:, j]], axis=1)
    return mask.reshape(-1)


def _solve(W: np.ndarray, tau: np.ndarray, joint: np.ndarray, n: int, weighted: bool) -> tuple:
    """(β̂, σ of each, σ_j per joint, cond): OLS, then the rows of joint j weighted by 1/σ_j."""
    b = W.shape[1]
    beta, *_ = np.linalg.lstsq(W, tau, rcond=None)
    residual = tau - W @ beta
    dof = max(W.shape[0] - b, 1)
    counts = np.bincount(joint, minlength=n)
    joint_sigma = np.sqrt(np.bincount(joint, residual**2, minlength=n) / np.maximum(counts * dof / W.shape[0], 1e-12))
    weights = 1.0 / np.maximum(joint_sigma[joint], 1e-12) if weighted else np.ones(W.shape[0])
    Ww, tw = W * weights[:, None], tau * weights
    beta, *_ = np.linalg.lstsq(Ww, tw, rcond=None)
    s2 = float(np.sum((tw - Ww @ beta) ** 2) / dof)
    cov = s2 * np.linalg.inv(Ww.T @ Ww)
    return beta, np.sqrt(np.diag(cov)), joint_sigma, float(np.linalg.cond(Ww))


def _least_needed(W: np.ndarray, tau: np.ndarray, row_sigma: np.ndarray, candidates: np.ndarray) -> int:
    """The index into ``candidates`` (columns of W) whose removal raises the weighted residual
    least: a backward selection among the parameters above the %σ threshold. The largest %σ alone
    would drop a parameter whose σ is inflated by its collinearity with other poorly excited ones
    (a viscous friction next to a barely excited inertia), which the data do need."""
    Ww = W / np.maximum(row_sigma, 1e-12)[:, None]
    tw = tau / np.maximum(row_sigma, 1e-12)
    costs = []
    for k in candidates:
        rest = np.delete(Ww, k, axis=1)
        beta, *_ = np.linalg.lstsq(rest, tw, rcond=None)
        costs.append(float(np.sum((tw - rest @ beta) ** 2)))
    return int(np.argmin(costs))


def _not_identifiable(W: np.ndarray, names: list[str]) -> tuple[list[str], list[str]]:
    """(not excited, dependent): the columns that are zero, then those that a rank-revealing QR of
    the others finds combinations of the rest."""
    from scipy.linalg import qr

    if W.shape[0] == 0:  # every row left out: nothing moves
        return sorted(names), []
    norms = np.linalg.norm(W, axis=0)
    zero = norms <= 1e-10 * max(float(norms.max()), 1e-300)
    rest = np.flatnonzero(~zero)
    dependent: list[str] = []
    if rest.size:
        _, R, perm = qr(W[:, rest] / norms[rest], mode="economic", pivoting=True)
        diag = np.abs(np.diag(R))
        rank = int(np.sum(diag > 1e-10 * diag[0]))
        dependent = sorted(names[rest[k]] for k in perm[rank:])
    return sorted(names[k] for k in np.flatnonzero(zero)), dependent


def identify_parameters(
    model: SymbolicModel,
    log: IdentificationLog,
    Y_batch,
    names: tuple[str, ...],
    settings: IdentificationSettings = IdentificationSettings(),
    reference=None,
) -> IdentifiedParameters:
    """IDIM-WLS on a log (module docstring); ``Y_batch`` the compiled regressor of ``model``.
    ``reference``, the trajectory the robot was commanded to follow, gives the regressor its
    q, q̇, q̈ (its exact derivatives, interpolated at the log's times) instead of the measured
    positions and their differences; the torques still come from the log."""
    from scipy.signal import decimate

    numeric = NumericModel(model)
    n = model.n
    period = float(log.t[1] - log.t[0])

    def smooth(x: np.ndarray) -> np.ndarray:
        return _lowpass(x, period, settings) if settings.filtered else x

    if log.torque is not None:
        q = smooth(log.q if log.q is not None else log.theta_l)
        tau = log.torque
    else:
        drives = model.robot.drives
        if drives is None:
            raise FswgenError(
                f"{log.path}: the log has motor currents but robot {model.robot.name} has no 'drives' "
                "(gear ratios, torque constants) to turn them into torques; give tau1..taun columns"
            )
        theta_l = smooth(log.theta_l)
        dtheta_l = _derivative(theta_l, period)
        ddtheta_l = _derivative(dtheta_l, period)
        current = smooth(log.current)  # as θ̈ is: the rotor inertia term Ia θ̈ must see the same filter
        # the links lag the motors by the deflection (link encoders: the log's q)
        q = smooth(log.q) if log.q is not None else link_positions(numeric, theta_l, dtheta_l, ddtheta_l, current)
        tau = measured_torques(numeric, q, theta_l, dtheta_l, ddtheta_l, current)
    qd = _derivative(q, period)
    qdd = _derivative(qd, period)
    if reference is not None:
        if log.t[0] < reference.t[0] - 1e-9 or log.t[-1] > reference.t[-1] + 1e-9:
            raise FswgenError(
                f"{log.path}: the log spans {log.t[0]:g}-{log.t[-1]:g} s, beyond the trajectory's "
                f"{reference.t[0]:g}-{reference.t[-1]:g} s"
            )
        q_ref, qd_ref, qdd_ref = (
            np.column_stack([np.interp(log.t, reference.t, x[:, j]) for j in range(n)])
            for x in (reference.q, reference.qd, reference.qdd)
        )
        q, qd, qdd = q_ref, qd_ref, qdd_ref
    edge = 2 * settings.order * 3 if settings.filtered else 1  # the filters' start-up at both ends
    keep_rows = slice(edge, len(log.t) - edge)
    q, qd, qdd, tau, t = q[keep_rows], qd[keep_rows], qdd[keep_rows], tau[keep_rows], log.t[keep_rows]
    if reference is not None and settings.filtered:
        # the regressor from the exact reference, then through the filter the torques went
        # through: both sides filtered alike (a sharp Coulomb step against a smoothed one biases
        # the friction; joint 4 of the test's log lost 20 % of its torque that way)
        full = Y_batch(*(np.ascontiguousarray(x) for x in (q_ref, qd_ref, qdd_ref)))
        Y = smooth(full.reshape(full.shape[0], -1)).reshape(full.shape)[keep_rows]
    else:
        Y = Y_batch(np.ascontiguousarray(q), np.ascontiguousarray(qd), np.ascontiguousarray(qdd))
    if settings.filtered and settings.decimation > 1:
        Y = decimate(Y, settings.decimation, axis=0, zero_phase=True)
        tau = decimate(tau, settings.decimation, axis=0, zero_phase=True)
        t = t[:: settings.decimation][: tau.shape[0]]
    rows = tau.shape[0]
    W_all = Y.reshape(rows * n, -1)
    tau_all = tau.reshape(-1)
    used = _fast_rows(model, qd, settings, rows)
    joint = np.tile(np.arange(n), rows)[used]
    W_used, tau_used = W_all[used], tau_all[used]
    all_names = list(names)
    kept = np.array([x not in settings.dropped for x in all_names])
    reasons = {x: "negligible in the simplification" for x in all_names if x in settings.dropped}
    columns = np.flatnonzero(kept)
    zero, dependent = _not_identifiable(W_used[:, columns], [all_names[k] for k in columns])
    if zero or dependent:
        parts = [f"does not excite {', '.join(zero)}"] if zero else []
        if dependent:
            parts.append(f"cannot separate {', '.join(dependent)} from the other parameters")
        raise FswgenError(
            f"{log.path}: the trajectory {'; it '.join(parts)}: the regressor is rank-deficient (not identifiable "
            "from this log; use an excitation trajectory: fswgen trajectory excitation)"
        )
    while True:
        columns = np.flatnonzero(kept)
        beta, sigma, joint_sigma, cond = _solve(W_used[:, columns], tau_used, joint, n, settings.weighted)
        relative = 100.0 * sigma / np.maximum(np.abs(beta), 1e-300)
        if settings.max_relative_sigma is None or relative.max() <= settings.max_relative_sigma:
            break
        above = np.flatnonzero(relative > settings.max_relative_sigma)
        drop = above[_least_needed(W_used[:, columns], tau_used, joint_sigma[joint], above)]
        name = all_names[columns[drop]]
        kept[columns[drop]] = False
        reasons[name] = f"%sigma {relative[drop]:.0f} % > {settings.max_relative_sigma:g} %"
    values, sigmas = np.zeros(len(all_names)), np.zeros(len(all_names))
    values[columns], sigmas[columns] = beta, sigma
    predicted = (W_all @ values).reshape(rows, n)
    tau_c = max(correlation_time(tau[:, j] - predicted[:, j]) for j in range(n))
    weights = 1.0 / np.maximum(joint_sigma[joint], 1e-12) if settings.weighted else np.ones(joint.size)
    return IdentifiedParameters(
        tuple(all_names),
        values,
        sigmas,
        tau_c,
        kept,
        reasons,
        cond,
        joint_sigma,
        np.sqrt(np.mean((tau - predicted) ** 2, axis=0)),
        np.sqrt(np.mean(tau**2, axis=0)),
        (W_used, tau_used, weights),
        t,
        tau,
        predicted,
        rows,
        settings,
    )
