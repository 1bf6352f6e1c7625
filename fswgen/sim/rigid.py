"""The rigid arm under computed-torque control: ``fswgen simulate --rigid``, for every robot file,
drives or not.

The plant is the exact forward dynamics q̈ = M⁻¹(τ − H − Ffr − T_extra + Jᵀ W) (eq. 2.52 with rigid
joints, W the wrench on the tool), emitted as numba (``FD``) and integrated by RK4. The controller
runs every ``period`` with the torque held in between:

    τ_k = T̂(q, q̇_d, a) + T_extra(q),   a = q̈_d + Kv (q̇_d − q̇) + Kp (q_d − q)      (eq. 3.45)

with T̂ the exact T or the simplified Ts (kt, kp over the joint-limit box), its velocity terms
(Coriolis, centrifugal, friction) on the desired velocity: a friction feed-forward on the measured
velocity, held over a period, chatters at every velocity reversal. With the exact model and
q̇ ≈ q̇_d the error obeys ë + Kv ė + Kp e = 0 (up to the torque hold), Kp = ω², Kv = 2ζω; with the
simplified one the remaining error is what the simplification costs in closed loop.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fswgen.dynamics.cache import model_dir_for, model_for
from fswgen.emit.templates_text import template
from fswgen.errors import FswgenError
from fswgen.kinematics.cycle import CYCLE
from fswgen.kinematics.trajectory import Trajectory
from fswgen.kinematics.transforms import frame_transform
from fswgen.robot.description import Robot
from fswgen.sim.cell import load_compiled_module
from fswgen.sim.simulator import hermite
from fswgen.simplify.box import box_from_limits
from fswgen.simplify.steps import Settings, simplify

CONTROLLER_MODELS = ("exact", "simplified")
RK4_STEP = 2.0
"""The largest h·λ the RK4 steps take on the plant's fastest friction mode (RK4 is stable on the
negative real axis up to h·λ = 2.79)."""
STIFFNESS_SAMPLES = 20
"""States of the trajectory at which that mode is evaluated (the inertia varies with q)."""


def friction_rate(robot: Robot, M: np.ndarray) -> float:
    """The plant's fastest viscous-friction mode (1/s) over the inertia matrices ``M`` (P, n, n):
    the largest λ of Fv v = λ M v, the rate at which Fv q̇ stops a joint against its inertia.
    URDF damping can make it stiff: example-robot-data's xArm7 has Fv 5-10 N·m·s/rad on a wrist
    of 1e-4 kg·m², λ ≈ 4e4 1/s, where the default 0.25 ms RK4 step diverges."""
    from scipy.linalg import eigh

    damping = np.diag([f.Fv for f in robot.friction])
    if not np.any(damping):
        return 0.0
    return float(max(eigh(damping, m, eigvals_only=True)[-1] for m in M))


@dataclass(frozen=True)
class RigidSettings:
    """Computed-torque gains (Kp = ω², Kv = 2ζω), the control period, RK4 substeps per period, the
    controller's model and, for ``simplified``, the simplification's settings."""

    bandwidth: float = 30.0  # ω, rad/s
    damping: float = 1.0  # ζ
    period: float = 0.001  # s; a divisor of the 12 ms cycle
    substeps: int = 4
    controller: str = "exact"
    simplification: Settings = field(default_factory=Settings)

    def check(self) -> None:
        if self.controller not in CONTROLLER_MODELS:
            raise FswgenError(f"controller model '{self.controller}' is not one of {', '.join(CONTROLLER_MODELS)}")
        for name in ("bandwidth", "damping", "period"):
            value = getattr(self, name)
            if not np.isfinite(value) or value <= 0:
                raise FswgenError(f"--{name}: must be a positive number, got {value}")
        ratio = CYCLE / self.period
        if abs(ratio - round(ratio)) > 1e-9:
            raise FswgenError(f"--period: {self.period:g} s does not divide the 12 ms cycle (e.g. 0.001, 0.002, 0.004)")
        if self.bandwidth * self.period > 0.5:
            raise FswgenError(
                f"--bandwidth: {self.bandwidth:g} rad/s is too fast for a {self.period * 1000:g} ms control period "
                f"(keep bandwidth x period <= 0.5)"
            )

    @property
    def gains(self) -> np.ndarray:
        return np.array([self.bandwidth**2, 2.0 * self.damping * self.bandwidth])


@dataclass(frozen=True)
class RigidLog:
    """Every control tick: ``t`` (K + 1,), the states ``q``, ``qd`` (K + 1, n), the desired ``q_d``,
    ``qd_d`` (K + 1, n) and the held torques ``tau`` (K, n); ``wrench`` on the tool (K, 6)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    q_d: np.ndarray
    qd_d: np.ndarray
    tau: np.ndarray
    wrench: np.ndarray
    tool: np.ndarray  # (K + 1, 3) true tool position
    tool_desired: np.ndarray

    def rows(self) -> np.ndarray:
        """The indices of the 12 ms log rows."""
        step = round(CYCLE / float(self.t[1] - self.t[0]))
        return np.arange(0, self.t.size, step)

    def table(self) -> tuple[list[str], np.ndarray]:
        """(column names, rows) of the rigid log CSV, one row per 12 ms: t, q, qd, q_d, the torques
        held from that tick on (the last row repeats the last torque), the tool positions."""
        n = self.q.shape[1]
        joints = range(1, n + 1)
        keep = self.rows()
        tau = np.vstack([self.tau, self.tau[-1:]])[keep]
        names = (
            ["t"]
            + [f"q{j}" for j in joints]
            + [f"qd{j}" for j in joints]
            + [f"qdes{j}" for j in joints]
            + [f"tau{j}" for j in joints]
            + ["Pxd", "Pyd", "Pzd", "Px", "Py", "Pz"]
        )
        columns = [self.t[keep, None], self.q[keep], self.qd[keep], self.q_d[keep], tau]
        columns += [self.tool_desired[keep], self.tool[keep]]
        return names, np.hstack(columns)

    def joint_errors(self) -> np.ndarray:
        """q_d − q at every tick (K + 1, n)."""
        return self.q_d - self.q

    def tool_errors(self) -> np.ndarray:
        """|P_d − P| of the tool at every tick (m)."""
        return np.linalg.norm(self.tool_desired - self.tool, axis=1)


def rigid_text(model, simplification) -> str:
    """Source of the rigid module: the emitted numba model, then the kernel template."""
    from fswgen.emit.program import emit_model, numba_file

    (text,) = numba_file(model, simplification, emit_model(model, simplification)).values()
    kernel = template("rigid.py.tmpl").substitute(controller="Ts" if simplification is not None else "T")
    return text.rstrip("\n") + "\n\n\n" + kernel


def load_rigid(model, simplification, folder: Path, name: str, progress: Callable[[str], None] | None = None):
    """The rigid-arm module, by :func:`fswgen.sim.cell.load_compiled_module`."""
    return load_compiled_module(rigid_text(model, simplification), folder, name, "rigid-arm module", progress)


def simulate_rigid(
    robot: Robot,
    traj: Trajectory,
    settings: RigidSettings = RigidSettings(),
    model_dir: Path | None = None,
    on_tool: Callable[[float], np.ndarray] | None = None,
    progress: Callable[[str], None] | None = None,
    initial: np.ndarray | None = None,
) -> RigidLog:
    """Simulate the rigid arm along ``traj`` under computed-torque control, from ``initial`` = (q, q̇)
    (default: the trajectory's first state); ``on_tool(t)`` the wrench on the tool (tool frame).
    The model and the compiled module ``<robot>_rigid[_simplified].py`` are cached in ``model_dir``."""
    settings.check()
    say = progress or (lambda message: None)
    model = model_for(robot, model_dir, progress=progress)[0]
    simplification = None
    if settings.controller == "simplified":
        s = settings.simplification
        say(f"simplifying the controller's model (kt {s.kt:g}, kp {s.kp:g}, over the joint limits)")
        simplification = simplify(model, box_from_limits(robot), s)
    name = f"{robot.name}_rigid" + ("_simplified" if simplification is not None else "")
    module = load_rigid(model, simplification, model_dir_for(robot, model_dir), name, progress)
    ticks = round((traj.t[-1] - traj.t[0]) / settings.period)
    t = traj.t[0] + settings.period * np.arange(ticks + 1)
    q_d, qd_d, qdd_d = hermite(traj, t)
    wrench = np.zeros((ticks, 6)) if on_tool is None else np.array([on_tool(tk) for tk in t[:-1]], dtype=float)
    x0 = np.concatenate([traj.q[0], traj.qd[0]]) if initial is None else np.asarray(initial, dtype=float)
    if x0.shape != (2 * robot.n,):
        raise FswgenError(f"the initial state must have {2 * robot.n} values (q, qd), got shape {x0.shape}")
    desired = np.ascontiguousarray(np.hstack([q_d, qd_d, qdd_d])[:-1])
    rate = friction_rate(robot, module.M_batch(np.ascontiguousarray(q_d[:: max(1, ticks // STIFFNESS_SAMPLES)])))
    substeps = max(settings.substeps, math.ceil(settings.period * rate / RK4_STEP))
    say(
        f"simulating {t[-1] - t[0]:.3f} s ({ticks} control periods of {settings.period * 1000:g} ms, "
        f"{substeps} RK4 steps each)"
    )
    diverged = FswgenError("the rigid simulation diverged: lower --bandwidth or --period")
    try:
        states, torques = module.rigid_run(
            x0, desired, np.ascontiguousarray(-wrench), settings.gains, settings.period, substeps
        )
    except np.linalg.LinAlgError:  # the kernel's solve met a non-finite M: the state had diverged
        raise diverged from None
    n = robot.n
    if not np.all(np.isfinite(states)):
        raise diverged
    q = states[:, :n]
    return RigidLog(
        t=t,
        q=q,
        qd=states[:, n:],
        q_d=q_d,
        qd_d=qd_d,
        tau=torques,
        wrench=wrench,
        tool=frame_transform(robot, q)[:, :3, 3],
        tool_desired=frame_transform(robot, q_d)[:, :3, 3],
    )
