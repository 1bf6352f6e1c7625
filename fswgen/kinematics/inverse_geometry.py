"""Inverse geometric models (thesis §2.3, eq. 2.24–2.42).

- :func:`closed_form_solutions`: Paul's method for 6R arms with the KR500's structure (Table
  2.1: axis 1 parallel to z0, axes 2–3 parallel, an offset elbow, a spherical wrist whose centre
  is O4 = O5): q1 from the wrist centre (eq. 2.29–2.31), q3 from the elbow distance (eq.
  2.32–2.35), q2 from the planar position (eq. 2.36–2.39), q4, q5, q6 from ³R₆ (eq. 2.40–2.42).
  Up to 8 solutions (2 shoulder × 2 elbow × 2 wrist). A shoulder offset along the parallel axes
  2–3 (r2 + r3 ≠ 0, the PUMA 560's D3) is the textbook case too: the arm's plane then lies at
  that distance from axis 1, and q1 solves −s1·Px + c1·Py = e, Paul's type-2 equation
  X sin θ + Y cos θ = Z (Khalil & Dombre, *Modeling, Identification and Control of Robots*,
  2002, §4.5; Craig, *Introduction to Robotics*, 3rd ed., §4.7, the PUMA 560 solution).
- :func:`numeric_solution`: damped least squares on the pose error, for any robot.
- :func:`inverse_geometric_model`: the solution inside the limits closest to a given q.

At the wrist singularity (sin q5 = 0) only q4 ± q6 is defined: q4 is taken from the reference
configuration and q6 solved; at the shoulder singularity (wrist centre on axis 1) q1 likewise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fswgen.errors import FswgenError, UnreachablePoseError
from fswgen.kinematics.jacobians import jacobian
from fswgen.kinematics.transforms import chain, frame_transform, pose_matrix
from fswgen.robot.description import Frame, Robot

POSITION_TOLERANCE = 1e-9
"""Residual (m, rad) below which a solution is accepted."""


@dataclass(frozen=True)
class IkSolution:
    """One joint configuration reaching the pose; ``within_limits`` against ``limits.q``."""

    q: tuple[float, ...]
    within_limits: bool
    residual: float


def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _rz(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _homogeneous(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


def _fixed_part(frame: Frame) -> np.ndarray:
    """Rot(z,γ) Trans(z,b) Rot(x,α) Trans(x,d): the part of ``ant T j`` before the joint."""
    pre = _homogeneous(_rz(frame.gamma_value), np.array([0.0, 0.0, frame.b_value]))
    return pre @ _homogeneous(_rx(frame.alpha_value), np.array([frame.d_value, 0.0, 0.0]))


def _close(value: float, target: float, tol: float = 1e-12) -> bool:
    return abs(math.remainder(value - target, 2 * math.pi)) < tol


def closed_form_structure(robot: Robot) -> str | None:
    """None when the closed form applies to ``robot``, else the reason it does not."""
    joints = robot.joint_frames
    if robot.n != 6 or any(f.sigma != 0 for f in joints):
        return "the closed form is for 6 revolute joints"
    f1, f2, f3, f4, f5, f6 = joints
    half = math.pi / 2
    checks = [
        (any(f.gamma_value != 0 or f.b_value != 0 for f in joints), "gamma and b must be 0"),
        (not (_close(f1.alpha_value, 0) or _close(f1.alpha_value, math.pi)), "axis 1 must be parallel to z0"),
        (not _close(abs(f2.alpha_value), half), "axis 2 must be perpendicular to axis 1 (alpha2 = +-pi/2)"),
        (
            not (_close(f3.alpha_value, 0) and f3.d_value != 0),
            "axis 3 must be parallel to axis 2 (alpha3 = 0, d3 != 0)",
        ),
        (not _close(abs(f4.alpha_value), half), "alpha4 must be +-pi/2"),
        (
            not (_close(abs(f5.alpha_value), half) and f5.d_value == 0 and f5.r_value == 0),
            "frames 4 and 5 must share their origin (spherical wrist)",
        ),
        (not (_close(abs(f6.alpha_value), half) and f6.d_value == 0), "axis 6 must pass through the wrist centre"),
    ]
    for failed, reason in checks:
        if failed:
            return reason
    if robot.tool_frame != 6 and any(f.is_joint for f in chain(robot, robot.tool_frame)[6:]):
        return "the tool frame must hang from frame 6"
    return None


def _tool_offset(robot: Robot) -> np.ndarray:
    """``6 T tool`` (constant)."""
    T = np.eye(4)
    for f in chain(robot, robot.tool_frame)[6:]:
        local = _fixed_part(f) @ _homogeneous(_rz(f.theta_value), np.array([0, 0, f.r_value]))
        T = T @ local
    return T


def closed_form_solutions(robot: Robot, target: np.ndarray, reference: np.ndarray | None = None) -> list[np.ndarray]:
    """All joint solutions (θ offsets and slopes applied: these are q) of the 4×4 tool pose.

    ``reference`` (default 0) resolves the shoulder and wrist singularities.
    """
    reason = closed_form_structure(robot)
    if reason is not None:
        raise FswgenError(f"no closed-form IGM for {robot.name}: {reason}; use --method numeric")
    ref = np.zeros(6) if reference is None else np.asarray(reference, dtype=float)
    frames = robot.joint_frames
    ref_theta = [f.theta_value + f.slope * ref[i] for i, f in enumerate(frames)]
    world_to_0 = np.linalg.inv(robot.base_transform)
    T06 = world_to_0 @ np.asarray(target, dtype=float) @ np.linalg.inv(_tool_offset(robot))
    f1, f2, f3, f4, f5, f6 = frames
    wrist = T06[:3, 3] - f6.r_value * T06[:3, 2]  # O5 = O6 − r6 z6 (d6 = 0)
    A1 = _fixed_part(f1)
    v = np.linalg.solve(A1, np.append(wrist, 1.0))[:3]
    # The wrist centre lies at e from the plane of axes 1 and 2 (the shoulder offset r2 + r3 along
    # the parallel axes 2-3): −s1·vx + c1·vy = e, with (vx, vy) = ρ (cos φ, sin φ) → ρ sin(φ − θ1) = e.
    e = -(f2.r_value + f3.r_value) / math.sin(f2.alpha_value)
    reach = math.hypot(v[0], v[1])
    if reach < 1e-12 and abs(e) < 1e-12:
        shoulders = [ref_theta[0]]  # wrist centre on axis 1: q1 free
    elif abs(e) > reach * (1 + 1e-12):
        shoulders = []  # the wrist centre is closer to axis 1 than the shoulder offset
    else:
        phi, lean = math.atan2(v[1], v[0]), math.asin(max(-1.0, min(1.0, e / reach)))
        shoulders = [phi - lean, phi - math.pi + lean]
    a4, b4 = f4.d_value, -math.sin(f4.alpha_value) * f4.r_value
    rho, psi, d3 = math.hypot(a4, b4), math.atan2(b4, a4), f3.d_value
    s5a, s6a = math.sin(f5.alpha_value), math.sin(f6.alpha_value)
    solutions: list[np.ndarray] = []
    for t1 in shoulders:
        T01 = A1 @ _homogeneous(_rz(t1), np.array([0, 0, f1.r_value]))
        u = np.linalg.solve(T01 @ _fixed_part(f2), np.append(wrist, 1.0))[:3]
        k = (u[0] ** 2 + u[1] ** 2 - d3**2 - rho**2) / (2 * d3 * rho)
        if k > 1 + 1e-12 or k < -1 - 1e-12:
            continue
        elbow = math.acos(max(-1.0, min(1.0, k)))
        for t3 in sorted({elbow - psi, -elbow - psi}):
            w = (d3 + a4 * math.cos(t3) - b4 * math.sin(t3), a4 * math.sin(t3) + b4 * math.cos(t3))
            t2 = math.atan2(u[1], u[0]) - math.atan2(w[1], w[0])
            R03 = T01[:3, :3] @ _fixed_part(f2)[:3, :3] @ _rz(t2) @ _fixed_part(f3)[:3, :3] @ _rz(t3)
            W = _rx(f4.alpha_value).T @ R03.T @ T06[:3, :3]
            c5 = -s5a * s6a * W[2, 2]
            s5 = math.hypot(W[0, 2], W[1, 2])
            # W[:, 2] = (σ6 c4 s5, σ6 s4 s5, −σ5σ6 c5): q5 and q4 (eq. 2.40–2.41). q6 from
            # the remaining rotation Rz(θ6) (eq. 2.42), which stays exact near sin q5 = 0.
            if s5 < 1e-10:
                wrist_angles = [(ref_theta[3], math.atan2(0.0, c5))]
            else:
                wrist_angles = [
                    (math.atan2(eps * s6a * W[1, 2], eps * s6a * W[0, 2]), math.atan2(eps * s5, c5))
                    for eps in (1.0, -1.0)
                ]
            for t4, t5 in wrist_angles:
                rest = (_rz(t4) @ _rx(f5.alpha_value) @ _rz(t5) @ _rx(f6.alpha_value)).T @ W
                t6 = math.atan2(rest[1, 0], rest[0, 0])
                theta = np.array([t1, t2, t3, t4, t5, t6])
                offsets = np.array([f.theta_value for f in frames])
                slopes = np.array([f.slope for f in frames], dtype=float)
                q = (theta - offsets) * slopes
                solutions.append(np.array([math.remainder(x, 2 * math.pi) for x in q]))
    return solutions


def pose_error(robot: Robot, q: np.ndarray, target: np.ndarray) -> np.ndarray:
    """[P_target − P(q); rotation vector of R_target R(q)ᵀ], in the base frame; for q of shape
    (n,) a 6-vector, for (P, n) one row per configuration."""
    from scipy.spatial.transform import Rotation  # local: scipy is slow to import for the CLI

    T = frame_transform(robot, q)
    rot = Rotation.from_matrix(target[:3, :3] @ np.swapaxes(T[..., :3, :3], -1, -2)).as_rotvec()
    return np.concatenate([target[:3, 3] - T[..., :3, 3], rot], axis=-1)


def numeric_solution(
    robot: Robot,
    target: np.ndarray,
    start: np.ndarray,
    iterations: int = 300,
    damping: float = 1e-3,
) -> tuple[np.ndarray, float]:
    """Damped least squares: q ← q + Jᵀ(JJᵀ + λ²1)⁻¹ e, e the pose error (eq. 2.48 iterated).

    Returns (q, residual norm). λ shrinks while the error falls and grows when a step fails.
    """
    q = np.asarray(start, dtype=float).copy()
    error = pose_error(robot, q, target)
    norm = float(np.linalg.norm(error))
    lam = damping
    for _ in range(iterations):
        if norm < POSITION_TOLERANCE * 1e-2:
            break
        J = jacobian(robot, q)
        step = J.T @ np.linalg.solve(J @ J.T + lam**2 * np.eye(6), error)
        trial = q + step
        trial_error = pose_error(robot, trial, target)
        trial_norm = float(np.linalg.norm(trial_error))
        if trial_norm < norm:
            q, error, norm = trial, trial_error, trial_norm
            lam = max(lam / 3.0, 1e-9)
        else:
            lam *= 4.0
            if lam > 1e6:
                break
    return q, norm


def _wrap_into_limits(robot: Robot, q: np.ndarray, near: np.ndarray) -> tuple[np.ndarray, bool]:
    """Shift revolute joints by 2πk to lie inside limits.q, as close to ``near`` as possible."""
    out = q.copy()
    inside = True
    for i, f in enumerate(robot.joint_frames):
        lo, hi = robot.limits.q[i]
        if f.sigma != 0:
            inside &= lo - 1e-12 <= out[i] <= hi + 1e-12
            continue
        candidates = [out[i] + 2 * math.pi * k for k in range(-3, 4)]
        valid = [c for c in candidates if lo - 1e-12 <= c <= hi + 1e-12]
        if valid:
            out[i] = min(valid, key=lambda c: abs(c - near[i]))
        else:
            inside = False
            out[i] = math.remainder(out[i], 2 * math.pi)
    return out, inside


def inverse_geometric_model(
    robot: Robot,
    pose: np.ndarray,
    near: np.ndarray | None = None,
    method: str = "auto",
    seed: int = 0,
    every_start: bool = False,
) -> tuple[IkSolution, list[IkSolution]]:
    """IGM of the tool pose (X = [P, γ, β, α] or a 4×4 transform).

    Returns (chosen, all): all distinct solutions found, each wrapped into the joint limits when
    possible; chosen = the one inside the limits closest to ``near`` (default: the middle of the
    limits). Raises UnreachablePoseError when none reaches the pose, or none is inside the limits.
    The numeric method stops at the first start that converges, unless ``every_start``: then the
    distinct solutions from all 25 starts (``near`` and 24 seeded ones inside the limits) are kept.
    """
    pose = np.asarray(pose, dtype=float)
    target = pose if pose.shape == (4, 4) else pose_matrix(pose)
    if target.shape != (4, 4):
        raise FswgenError(f"a pose is 6 values [x, y, z, gamma, beta, alpha], got shape {pose.shape}")
    middle = np.array([(lo + hi) / 2 for lo, hi in robot.limits.q])
    ref = middle if near is None else np.asarray(near, dtype=float)
    if ref.shape != (robot.n,):
        raise FswgenError(f"--near needs {robot.n} joint values, got {ref.size}")
    if method not in ("auto", "closed", "numeric"):
        raise FswgenError(f"unknown IGM method '{method}' (auto, closed, numeric)")
    use_closed = method == "closed" or (method == "auto" and closed_form_structure(robot) is None)
    raw: list[np.ndarray] = []
    if use_closed:
        raw = closed_form_solutions(robot, target, ref)
    else:
        rng = np.random.default_rng(seed)
        lows = np.array([lo for lo, _ in robot.limits.q])
        highs = np.array([hi for _, hi in robot.limits.q])
        starts = [ref] + [rng.uniform(lows, highs) for _ in range(24)]
        for start in starts:
            q, residual = numeric_solution(robot, target, start)
            if residual < POSITION_TOLERANCE:
                raw.append(q)
                if not every_start:
                    break
    solutions: list[IkSolution] = []
    wraps = [_wrap_into_limits(robot, q, ref) for q in raw]
    residuals = np.linalg.norm(pose_error(robot, np.array([w for w, _ in wraps]), target), axis=-1) if raw else []
    for (wrapped, inside), residual in zip(wraps, residuals, strict=True):
        inside = bool(inside)
        residual = float(residual)
        if residual > 1e-6:
            continue
        if any(np.allclose(wrapped, s.q, atol=1e-9) for s in solutions):
            continue
        solutions.append(IkSolution(tuple(float(x) for x in wrapped), inside, residual))
    if not solutions:
        raise UnreachablePoseError("the pose is not reachable (no joint solution)")
    feasible = [s for s in solutions if s.within_limits]
    if not feasible:
        raise UnreachablePoseError(
            f"the pose is reachable only outside the joint limits ({len(solutions)} "
            f"solution{'' if len(solutions) == 1 else 's'}, none inside)"
        )
    chosen = min(feasible, key=lambda s: float(np.linalg.norm(np.array(s.q) - ref)))
    return chosen, solutions
