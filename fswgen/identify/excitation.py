"""Optimised excitation trajectories for identification (Swevers et al., 1997; Gautier & Khalil).

Each joint follows a finite Fourier series of period T = 2π/ω_f,

    q_j(t) = q0_j + Σ_l [a_jl/(l ω_f) sin(l ω_f t) − b_jl/(l ω_f) cos(l ω_f t)],
    q̇_j(t) = Σ_l [a_jl cos(l ω_f t) + b_jl sin(l ω_f t)],
    q̈_j(t) = Σ_l l ω_f [−a_jl sin(l ω_f t) + b_jl cos(l ω_f t)],

so q, q̇, q̈ are linear in the coefficients x = (q0, a, b). Starting and ending at rest
(q̇(0) = Σ_l a_jl = 0, q̈(0) = Σ_l l b_jl = 0; the series is periodic, so t = T is the same) are
linear equalities; the limits are Swevers' amplitude bounds (Σ_l A_jl/(l ω_f), Σ_l A_jl and
Σ_l l ω_f A_jl, A_jl = √(a_jl² + b_jl²), within the room around q0_j, q̇max and q̈max). The
coefficients minimise the condition number of the regressor stacked over the period (or
maximise log det WᵀW) by scipy's SLSQP; each joint's harmonics are then scaled down, if needed,
until the series stays within its limits on a grid four times finer than the 12 ms cycle.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from fswgen.errors import FswgenError
from fswgen.kinematics.cycle import CYCLE
from fswgen.kinematics.trajectory import Trajectory
from fswgen.robot.description import Robot


@dataclass(frozen=True)
class ExcitationSettings:
    harmonics: int = 5
    period: float = 10.0  # s
    criterion: str = "cond"  # "cond" or "logdet"
    cost_points: int = 120  # samples of the period in the cost
    margin: float = 0.95  # fraction of each limit used
    iterations: int = 150
    seed: int = 0


@dataclass(frozen=True)
class Excitation:
    trajectory: Trajectory
    names: tuple[str, ...]  # the regressor's columns
    condition: float  # cond of the regressor stacked at the 12 ms samples
    start_condition: float  # the same for the starting point of the optimisation
    column_rms: np.ndarray  # RMS of each column over the samples
    sigma_per_unit_noise: np.ndarray  # sqrt(diag((WᵀW)⁻¹)): each estimate's σ for 1 (N m) of torque noise
    settings: ExcitationSettings
    iterations: int


def _bases(t: np.ndarray, n: int, L: int, wf: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(P, V, A): matrices (len(t), 1 + 2L) mapping one joint's (q0, a_1..L, b_1..L) to q, q̇, q̈."""
    ls = np.arange(1, L + 1)
    s, c = np.sin(np.outer(t, ls * wf)), np.cos(np.outer(t, ls * wf))
    ones, zeros = np.ones((t.size, 1)), np.zeros((t.size, 1))
    P = np.hstack([ones, s / (ls * wf), -c / (ls * wf)])
    V = np.hstack([zeros, c, s])
    A = np.hstack([zeros, -s * (ls * wf), c * (ls * wf)])
    return P, V, A


def _joint_values(x: np.ndarray, base: np.ndarray, n: int) -> np.ndarray:
    """(len(t), n) of one of q, q̇, q̈ for coefficients x, n blocks of (1 + 2L)."""
    return base @ x.reshape(n, -1).T


def _regressor_matrix(
    Y_batch: Callable, x: np.ndarray, bases: tuple, n: int, keep: np.ndarray | None = None
) -> np.ndarray:
    P, V, A = bases
    Q, QD, QDD = (_joint_values(x, B, n) for B in (P, V, A))
    Y = Y_batch(np.ascontiguousarray(Q), np.ascontiguousarray(QD), np.ascontiguousarray(QDD))
    W = Y.reshape(-1, Y.shape[2])
    return W if keep is None else W[:, keep]


def _criterion(W: np.ndarray, kind: str) -> float:
    s = np.linalg.svd(W, compute_uv=False)
    if s[-1] <= 1e-12 * s[0]:
        return 1e12
    return float(s[0] / s[-1]) if kind == "cond" else float(-2.0 * np.sum(np.log(s)))


def _within_limits(x, n, L, wf, period, lo_q, hi_q, vmax, amax) -> np.ndarray:
    """x with each joint's harmonics scaled down (about q0: the rest conditions are homogeneous)
    until q, q̇, q̈ stay within the limits on a grid four times finer than the 12 ms cycle; the
    optimiser's constraints bound the series' extremes, but it may stop slightly outside them."""
    t = np.linspace(0.0, period, 4 * round(period / CYCLE) + 1)
    P, V, A = _bases(t, n, L, wf)
    X = x.reshape(n, -1).copy()
    for j in range(n):
        q0 = X[j, 0]
        h = X[j].copy()
        h[0] = 0.0
        dq, v, a = P @ h, V @ h, A @ h
        room = min(hi_q[j] - q0, q0 - lo_q[j])
        if room <= 0:
            X[j, 0] = q0 = 0.5 * (lo_q[j] + hi_q[j])
            room = 0.5 * (hi_q[j] - lo_q[j])
        scale = min(
            1.0,
            room / max(np.abs(dq).max(), 1e-300),
            vmax[j] / max(np.abs(v).max(), 1e-300),
            amax[j] / max(np.abs(a).max(), 1e-300),
        )
        X[j, 1:] *= scale
    return X.ravel()


def optimise_excitation(
    robot: Robot,
    Y_batch: Callable,
    names: tuple[str, ...],
    settings: ExcitationSettings = ExcitationSettings(),
    keep: np.ndarray | None = None,
    step: Callable[[], None] | None = None,
) -> Excitation:
    """The optimised excitation; ``Y_batch(Q, QD, QDD)`` → (P, n, NY) regressor, ``keep`` the
    columns excited (None: all), ``step()`` after each optimiser iteration (a progress bar)."""
    from scipy.optimize import minimize

    if settings.criterion not in ("cond", "logdet"):
        raise FswgenError(f"--optimize: '{settings.criterion}' is not cond or logdet")
    if settings.harmonics < 1:
        raise FswgenError("--harmonics: at least 1")
    n, L = robot.n, settings.harmonics
    period = round(settings.period / CYCLE) * CYCLE  # a whole number of cycles: the last sample is at T
    if period <= 0:
        raise FswgenError(f"--period: {settings.period:g} s is shorter than the 12 ms cycle")
    wf = 2 * np.pi / period
    width = 1 + 2 * L
    cost_bases = _bases(np.linspace(0.0, period, settings.cost_points, endpoint=False), n, L, wf)
    P, V, A = _bases(np.linspace(0.0, period, 400, endpoint=False), n, L, wf)  # for the start
    lo_q, hi_q = (np.array([lim[k] for lim in robot.limits.q]) for k in (0, 1))
    vmax = np.array([min(abs(a), abs(b)) for a, b in robot.limits.qd]) * settings.margin
    amax = np.array([min(abs(a), abs(b)) for a, b in robot.limits.qdd]) * settings.margin
    centre, half = 0.5 * (lo_q + hi_q), 0.5 * (hi_q - lo_q) * settings.margin
    ls = np.arange(1, L + 1) * wf

    def amplitudes(x: np.ndarray) -> np.ndarray:
        """(n, L) amplitudes √(a² + b²) of every joint's harmonics."""
        X = x.reshape(n, width)
        return np.sqrt(X[:, 1 : 1 + L] ** 2 + X[:, 1 + L :] ** 2 + 1e-18)

    def slack(x: np.ndarray) -> np.ndarray:
        """≥ 0 when the bounds Σ amplitudes/(lω_f), Σ amplitudes, Σ lω_f amplitudes on |q − q0|, |q̇|
        and |q̈| keep every joint within its limits (eq.: Swevers' amplitude constraints)."""
        X = x.reshape(n, width)
        amp = amplitudes(x)
        room = half - np.abs(X[:, 0] - centre)
        return np.concatenate([room - (amp / ls).sum(1), vmax - amp.sum(1), amax - (amp * ls).sum(1)])

    def slack_jacobian(x: np.ndarray) -> np.ndarray:
        X = x.reshape(n, width)
        amp = amplitudes(x)
        da, db = X[:, 1 : 1 + L] / amp, X[:, 1 + L :] / amp
        out = np.zeros((3 * n, n * width))
        for j in range(n):
            cols = slice(j * width, (j + 1) * width)
            for k, weight in enumerate((1.0 / ls, np.ones(L), ls)):
                row = np.zeros(width)
                row[0] = -np.sign(X[j, 0] - centre[j]) if k == 0 else 0.0
                row[1 : 1 + L] = -weight * da[j]
                row[1 + L :] = -weight * db[j]
                out[k * n + j, cols] = row
        return out

    rest = np.zeros((2 * n, n * width))
    for j in range(n):  # at rest at t = 0 (and at t = T): Σ a_jl = 0, Σ l b_jl = 0
        rest[2 * j, j * width + 1 : j * width + 1 + L] = 1.0
        rest[2 * j + 1, j * width + 1 + L : (j + 1) * width] = np.arange(1, L + 1)
    constraints = [
        {"type": "eq", "fun": lambda x: rest @ x, "jac": lambda x: rest},
        {"type": "ineq", "fun": slack, "jac": slack_jacobian},
    ]

    rng = np.random.default_rng(settings.seed)
    x0 = np.zeros((n, width))
    x0[:, 0] = centre
    for j in range(n):
        a, b = rng.normal(size=L) / np.arange(1, L + 1), rng.normal(size=L) / np.arange(1, L + 1) ** 2
        a -= a.mean()  # Σ a = 0
        b -= np.arange(1, L + 1) * (np.arange(1, L + 1) @ b) / np.sum(np.arange(1, L + 1) ** 2)  # Σ l b = 0
        coeffs = np.concatenate([[0.0], a, b])
        scale = min(
            half[j] / max(np.abs(P @ coeffs).max(), 1e-12),
            vmax[j] / max(np.abs(V @ coeffs).max(), 1e-12),
            amax[j] / max(np.abs(A @ coeffs).max(), 1e-12),
        )
        x0[j, 1:] = 0.7 * scale * coeffs[1:]
    x0 = x0.ravel()

    def cost(x: np.ndarray) -> float:
        return _criterion(_regressor_matrix(Y_batch, x, cost_bases, n, keep), settings.criterion)

    count = [0]

    def progress(_x) -> None:
        count[0] += 1
        if step is not None:
            step()

    result = minimize(
        cost,
        x0,
        method="SLSQP",
        constraints=constraints,
        options={"maxiter": settings.iterations, "ftol": 1e-6},
        callback=progress,
    )
    x = _within_limits(result.x, n, L, wf, period, lo_q, hi_q, vmax, amax)
    t = np.arange(round(period / CYCLE) + 1) * CYCLE
    bases = _bases(t, n, L, wf)
    Q, QD, QDD = (_joint_values(x, B, n) for B in bases)
    traj = Trajectory("excitation", t, Q, QD, QDD)
    W = _regressor_matrix(Y_batch, x, bases, n, keep)
    W0 = _regressor_matrix(Y_batch, x0, bases, n, keep)
    kept = names if keep is None else tuple(names[i] for i in keep)
    cov = np.linalg.pinv(W.T @ W)
    return Excitation(
        traj,
        kept,
        float(np.linalg.cond(W)),
        float(np.linalg.cond(W0)),
        np.sqrt(np.mean(W**2, axis=0)),
        np.sqrt(np.clip(np.diag(cov), 0.0, None)),
        settings,
        count[0],
    )


def design_excitation(
    robot: Robot,
    settings: ExcitationSettings = ExcitationSettings(),
    model_dir=None,
    drop_negligible=None,
    progress: Callable[[str], None] | None = None,
    steps=None,
) -> Excitation:
    """``fswgen trajectory excitation``: the robot's model and compiled regressor, the columns to
    excite (all, or without the negligible parameters of the simplified model ``drop_negligible``),
    then :func:`optimise_excitation` (``steps(count, text)``: a progress bar over its iterations)."""
    from contextlib import nullcontext

    from fswgen.dynamics.cache import model_dir_for, model_for
    from fswgen.identify.regressor import compiled_regressor
    from fswgen.simplify.simplified_json import read_simplified

    model, _, _ = model_for(robot, model_dir, progress=progress)
    negligible: tuple[str, ...] = ()
    if drop_negligible is not None:
        negligible = tuple(read_simplified(drop_negligible, robot).get("negligible_parameters", []))
    module = compiled_regressor(model, model_dir_for(robot, model_dir), progress=progress)
    names = tuple(module.Y_NAMES)
    keep = np.array([i for i, x in enumerate(names) if x not in negligible]) if negligible else None
    text = (
        f"optimising the excitation ({settings.criterion} of the regressor, at most {settings.iterations} iterations)"
    )
    bar = steps(settings.iterations, text) if steps is not None else nullcontext()
    with bar as shown:
        return optimise_excitation(
            robot, module.Y_batch, names, settings, keep, (lambda: shown.update(1)) if steps is not None else None
        )


def excitation_json(excitation: Excitation) -> dict:
    """The report of ``trajectory excitation --json`` (format fswgen-excitation/1)."""
    s = excitation.settings
    return {
        "format": "fswgen-excitation/1",
        "settings": {
            "harmonics": s.harmonics,
            "period": float(excitation.trajectory.t[-1]),
            "criterion": s.criterion,
            "margin": s.margin,
            "iterations": s.iterations,
            "seed": s.seed,
        },
        "iterations": excitation.iterations,
        "condition_number": excitation.condition,
        "start_condition_number": excitation.start_condition,
        "columns": [
            {"name": name, "rms": float(rms), "sigma_per_unit_noise": float(sigma)}
            for name, rms, sigma in zip(
                excitation.names, excitation.column_rms, excitation.sigma_per_unit_noise, strict=True
            )
        ],
    }
