"""Robot descriptions: the frozen dataclasses every stage reads (parsed by :mod:`.robot_file`).

The format (README, "Robot file format") is modified Denavit–Hartenberg in the
Khalil–Kleinfinger convention (thesis §2.3, Table 2.1) with SYMORO standard inertial parameters
(thesis §2.4). Every problem found is reported as a :class:`~fswgen.errors.RobotFileError`
naming the file, the location (``frames[3].theta``, ``inertia.4.XY``, ``limits.qd[2]``) and what
is wrong. Physically inconsistent inertia is a warning, kept in :attr:`Robot.warnings`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np
import sympy as sp


@dataclass(frozen=True)
class Frame:
    """One MDH frame j, placed relative to frame ``ant`` (eq. 2.12).

    ``ant T j = Rot(z, gamma) Trans(z, b) Rot(x, alpha) Trans(x, d) Rot(z, theta) Trans(z, r)``.
    Symbolic fields keep geometry names and the joint variable; ``*_value`` fields are numeric
    with the joint variable at zero. The joint slot (theta for sigma 0, r for sigma 1) equals
    ``offset + slope * q_j``.
    """

    j: int
    ant: int
    sigma: int
    mu: int
    gamma: sp.Expr
    b: sp.Expr
    alpha: sp.Expr
    d: sp.Expr
    theta: sp.Expr
    r: sp.Expr
    gamma_value: float
    b_value: float
    alpha_value: float
    d_value: float
    theta_value: float
    r_value: float
    slope: int

    @property
    def is_joint(self) -> bool:
        """True for revolute (sigma 0) and prismatic (sigma 1) frames."""
        return self.sigma in (0, 1)

    @property
    def kind(self) -> str:
        return ("revolute", "prismatic", "fixed")[self.sigma]


@dataclass(frozen=True)
class BodyInertia:
    """SYMORO standard inertial parameters of body j, about O_j, in frame j."""

    j: int
    XX: float
    XY: float
    XZ: float
    YY: float
    YZ: float
    ZZ: float
    MX: float
    MY: float
    MZ: float
    M: float
    Ia: float = 0.0

    def tensor(self) -> np.ndarray:
        """Inertia tensor about O_j, [[XX, XY, XZ], [XY, YY, YZ], [XZ, YZ, ZZ]]."""
        return np.array([[self.XX, self.XY, self.XZ], [self.XY, self.YY, self.YZ], [self.XZ, self.YZ, self.ZZ]])

    def first_moment(self) -> np.ndarray:
        """M · (centre of mass), [MX, MY, MZ]."""
        return np.array([self.MX, self.MY, self.MZ])

    def center_of_mass(self) -> np.ndarray | None:
        """Centre of mass in frame j, or None for a massless body."""
        return self.first_moment() / self.M if self.M > 0 else None

    def tensor_about_com(self) -> np.ndarray | None:
        """I_C = J_O − M(|c|² 1 − c cᵀ), or None for a massless body."""
        c = self.center_of_mass()
        if c is None:
            return None
        return self.tensor() - self.M * (float(c @ c) * np.eye(3) - np.outer(c, c))


@dataclass(frozen=True)
class Friction:
    """Ffr = Fc·sign(q̇) + Fv·q̇ (eq. 3.45)."""

    Fc: float = 0.0
    Fv: float = 0.0


@dataclass(frozen=True)
class Limits:
    """The interval box of the simplifier: one (lo, hi) per joint for q, q̇ and q̈."""

    q: tuple[tuple[float, float], ...]
    qd: tuple[tuple[float, float], ...]
    qdd: tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class CorrectionPath:
    """The path of an external (RSI) correction into the position loop: a dead time of
    ``delay_cycles`` 12 ms cycles and the low-pass ω² / (s² + 2 ξ ω s + ω²), ``omega`` 0 for
    none (:mod:`fswgen.sim.correction_path`). ``x`` and ``y``: (ω, ξ) of the low-pass of the
    correction's x and y components where they differ from z's (``omega``, ``xi``, which also
    hold for its rotations); with either given, the low-passes act on the Cartesian correction."""

    delay_cycles: int = 0
    omega: float = 0.0  # rad/s
    xi: float = 1.0
    x: tuple[float, float] | None = None
    y: tuple[float, float] | None = None

    def low_pass(self, direction: str) -> tuple[float, float]:
        """(ω, ξ) of the low-pass of a component of the correction: x, y, z or a rotation."""
        own = {"x": self.x, "y": self.y}.get(direction)
        return own if own is not None else (self.omega, self.xi)

    @property
    def per_direction(self) -> bool:
        """Whether the correction's components have low-passes of their own (the Cartesian path)."""
        return self.x is not None or self.y is not None


Pole = float | complex
"""A cascade pole (rad/s): a real one, or one of a complex-conjugate pair."""


def cascade_poles(values) -> tuple[Pole, Pole, Pole]:
    """Three poles of eq. 5.80 from numbers or texts such as ``-27+20j``: a real pole as a float,
    a complex one as a complex; every real part negative, a complex pole with its conjugate.
    Raises ValueError with what is wrong."""
    values = list(values)
    if len(values) != 3:
        raise ValueError(f"expected 3 poles, got {len(values)}")
    poles: list[Pole] = []
    for value in values:
        try:
            pole = complex(str(value).replace(" ", "")) if isinstance(value, str) else complex(value)
        except (TypeError, ValueError):
            raise ValueError(f"'{value}' is not a pole (a number, or a complex one as -27+20j)") from None
        if not (np.isfinite(pole.real) and np.isfinite(pole.imag)):
            raise ValueError(f"'{value}' is not finite")
        poles.append(pole.real if pole.imag == 0 else pole)
    if any(complex(p).real >= 0 for p in poles):
        raise ValueError(f"the poles must be negative (their real parts, rad/s), got {pole_list(poles)}")
    pairs = [p for p in poles if isinstance(p, complex)]
    if pairs and (len(pairs) != 2 or pairs[0] != pairs[1].conjugate()):
        raise ValueError(f"a complex pole needs its conjugate, got {pole_list(poles)}")
    return poles[0], poles[1], poles[2]


def pole_text(pole: Pole) -> str:
    """-15 or -27+20j: how robot files, --poles and reports write a pole."""
    if isinstance(pole, complex):
        return f"{pole.real:.6g}{pole.imag:+.6g}j"
    return f"{pole:.6g}"


def pole_list(poles: Iterable[Pole]) -> str:
    """[-4, -27+20j, -27-20j]: the poles as a robot file's list."""
    return "[" + ", ".join(pole_text(p) for p in poles) + "]"


@dataclass(frozen=True)
class Drives:
    """Flexible joints and motors (eq. 2.52–2.58): θ = N θl, Γ = Kr(θl − q)."""

    ratio: tuple[tuple[float, ...], ...]
    rotor_inertia: tuple[float, ...]
    stiffness: tuple[float, ...]
    damping: tuple[float, ...]
    torque_constant: tuple[float, ...]
    friction: tuple[Friction, ...]
    cascade_poles: tuple[Pole, Pole, Pole] = (-15.0, -50.0, -80.0)
    """The simulated cabinet's joint-loop poles (rad/s, eq. 5.80; a complex-conjugate pair allowed):
    the default, or tuned to a measured displacement model by ``fswgen tune-cell``."""
    correction_path: CorrectionPath = CorrectionPath()
    """How an RSI correction reaches the position loop (none by default; ``fswgen tune-cell``)."""

    def ratio_matrix(self) -> np.ndarray:
        return np.array(self.ratio, dtype=float)


@dataclass(frozen=True)
class Robot:
    """A validated robot description. Immutable; every later stage reads it."""

    name: str
    source: str
    sha256: str
    gravity: tuple[float, float, float]  # in frame 0
    frames: tuple[Frame, ...]
    geometry: Mapping[str, float] = field(hash=False)
    geometry_expressions: Mapping[str, sp.Expr] = field(hash=False)
    inertia: tuple[BodyInertia, ...] = ()
    friction: tuple[Friction, ...] = ()
    limits: Limits | None = None
    drives: Drives | None = None
    joint_torques: Mapping[int, sp.Expr] = field(default_factory=dict, hash=False)
    warnings: tuple[str, ...] = ()
    payloads: tuple = ()
    """The payloads lumped into ``inertia`` (:class:`fswgen.robot.payload.Payload`), for reports."""

    file: str = ""
    """The robot file itself (``source`` also names a ``--payload`` file after it); empty: ``source``."""

    @property
    def robot_file(self) -> str:
        """The robot file the description was read from, without the ``--payload`` file."""
        return self.file or self.source

    base: tuple[tuple[float, ...], ...] = (
        (1.0, 0.0, 0.0, 0.0),
        (0.0, 1.0, 0.0, 0.0),
        (0.0, 0.0, 1.0, 0.0),
        (0.0, 0.0, 0.0, 1.0),
    )
    """ʷT₀: where frame 0 sits in the world (a pedestal, a rotated or hanging base; Khalil's Z
    matrix). Poses, Jacobians and trajectories are in the world frame; the dynamics in frame 0,
    with ``gravity`` already expressed there."""

    @property
    def base_transform(self) -> np.ndarray:
        return np.array(self.base, dtype=float)

    @property
    def world_gravity(self) -> np.ndarray:
        """The gravity vector in the world frame, as the robot file gives it (``gravity`` is in frame 0)."""
        return self.base_transform[:3, :3] @ np.array(self.gravity)

    @property
    def has_base(self) -> bool:
        return bool(np.any(self.base_transform != np.eye(4)))

    @property
    def joint_frames(self) -> tuple[Frame, ...]:
        return tuple(f for f in self.frames if f.is_joint)

    @property
    def n(self) -> int:
        """Number of joints (moving bodies)."""
        return len(self.joint_frames)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(f"q{j}" for j in range(1, self.n + 1))

    @property
    def tool_frame(self) -> int:
        """The tool frame: the last fixed frame, or the last body when there is none."""
        fixed = [f.j for f in self.frames if f.sigma == 2]
        return fixed[-1] if fixed else self.n

    def frame(self, j: int) -> Frame:
        for f in self.frames:
            if f.j == j:
                return f
        raise KeyError(j)
