"""Write a robot file (``robots/*.yaml``, the format of :mod:`fswgen.robot.robot_file`) from a
neutral description of a serial chain: the output of the URDF and DH importers.

Lengths become geometry names (``D<j>``, ``R<j>``, ``B<j>``) rounded to 1e-12 m; angles within
1e-9 rad of a multiple of π/12 are written as that multiple (URDF files print π/2 as 1.5707963 or
1.57079632679) with a comment, other angles as decimals; inertial parameters with 15 significant
digits. Every section says where its values came from.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from fswgen.robot.mdh_frames import MdhRow, nearest_multiple

ANGLE_SNAP = 1e-9
"""rad: angles this close to a multiple of π/12 are written as that multiple."""


@dataclass
class JointRow:
    """One moving joint: its MDH row at q = 0 relative to the previous joint frame (frame 0 for the
    first), limits and friction (Fc, Fv), and where it came from."""

    kind: str  # "revolute" | "prismatic"
    row: MdhRow
    limits: tuple[float, float]
    velocity: float
    acceleration: float
    friction: tuple[float, float] = (0.0, 0.0)
    origin: str = ""


@dataclass
class Body:
    """SYMORO standard parameters about O_j in frame j, accumulated link by link."""

    origin: str = ""
    mass: float = 0.0
    first_moment: np.ndarray = field(default_factory=lambda: np.zeros(3))
    tensor: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))

    def add(self, mass: float, com: np.ndarray, inertia_about_com: np.ndarray) -> None:
        """A rigid part of ``mass`` at ``com`` (frame j) with ``inertia_about_com`` (frame j axes):
        J_O += I_c + m (|c|² 1 − c cᵀ) (parallel-axis theorem), MS += m c, M += m."""
        c = np.asarray(com, float)
        self.mass += mass
        self.first_moment = self.first_moment + mass * c
        self.tensor = self.tensor + 0.5 * (inertia_about_com + inertia_about_com.T)
        self.tensor = self.tensor + mass * (np.dot(c, c) * np.eye(3) - np.outer(c, c))


@dataclass
class ChainDescription:
    name: str
    source: str
    base: np.ndarray = field(default_factory=lambda: np.eye(4))
    joints: list[JointRow] = field(default_factory=list)
    tool: MdhRow | None = None
    tool_origin: str = ""
    fixed: list[tuple[MdhRow, str]] = field(default_factory=list)  # other frames on body n, before the tool
    bodies: list[Body] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    gravity: tuple[float, float, float] = (0.0, 0.0, -9.81)
    command: str = ""


def identifier(name: str) -> str:
    """A robot name usable as a C prefix: other characters become _, a leading digit gets robot_."""
    text = re.sub(r"[^A-Za-z0-9_]", "_", name or "robot")
    return text if re.match(r"^[A-Za-z_]", text) else f"robot_{text}"


def angle_text(value: float) -> tuple[str, bool]:
    """(text, snapped): a multiple of π/12 as an expression, else the decimal."""
    k, gap = nearest_multiple(value)
    if gap <= ANGLE_SNAP:
        if k == 0:
            return "0", abs(value) > 0
        g = math.gcd(abs(k), 12)
        num, den = k // g, 12 // g
        head = "-" if num < 0 else ""
        body = "pi" if abs(num) == 1 else f"{abs(num)}*pi"
        text = head + body + ("" if den == 1 else f"/{den}")
        return text, gap > 0
    return repr(float(value)), False


def _length(value: float) -> float:
    rounded = round(float(value), 12)
    return 0.0 if rounded == 0 else rounded


def _plain_length(value: float) -> str:
    """A length as a number in the frames table, rounded as geometry names are (0 for zero)."""
    v = _length(value)
    return "0" if v == 0 else repr(v)


def _number(value: float) -> str:
    v = float(f"{float(value):.15g}")
    return "0.0" if v == 0 else repr(v)


def rpy_angles(R: np.ndarray) -> tuple[float, float, float]:
    """URDF's roll, pitch, yaw of R = Rz(yaw) Ry(pitch) Rx(roll)."""
    pitch = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    if abs(math.cos(pitch)) > 1e-12:
        return math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])
    return 0.0, pitch, math.atan2(-R[0, 1], R[1, 1])


def robot_yaml(chain: ChainDescription) -> str:
    """The robot file's text."""
    n = len(chain.joints)
    geometry: dict[str, float] = {}
    snapped: list[str] = []

    def length(name: str, value: float) -> str:
        v = _length(value)
        if v == 0:
            return "0"
        geometry[name] = v
        return name

    def angle(where: str, value: float) -> str:
        text, was_snapped = angle_text(value)
        if was_snapped:
            snapped.append(f"{where} {value!r} as {text}")
        return text

    lines = [
        f"# {chain.name}: imported by fswgen from {chain.source}" + (f" ({chain.command})" if chain.command else ""),
        "# Modified DH (Khalil-Kleinfinger): z_j along joint j's axis, x_j along the common normal to",
        "# axis j+1; frame 0 coincides with frame 1 at q = 0 and sits at `base` in the source's base",
        "# frame, where gravity is given. q_j equals the source's joint value. Inertial parameters are",
        "# SYMORO standard parameters about O_j in frame j, every rigidly attached link lumped in.",
    ]
    frames = []
    for j, joint in enumerate(chain.joints, start=1):
        row = joint.row
        gamma, b = angle(f"frames[{j - 1}].gamma", row.gamma), length(f"B{j}", row.b)
        alpha, d = angle(f"frames[{j - 1}].alpha", row.alpha), length(f"D{j}", row.d)
        if joint.kind == "revolute":
            offset = angle(f"frames[{j - 1}].theta", row.theta)
            theta = (
                f"q{j}"
                if offset == "0"
                else f"q{j} + {offset}"
                if not offset.startswith("-")
                else f"q{j} - {offset[1:]}"
            )
            r = length(f"R{j}", row.r)
            sigma = 0
        else:
            theta = angle(f"frames[{j - 1}].theta", row.theta)
            offset_name = length(f"R{j}", row.r)
            r = f"q{j}" if offset_name == "0" else f"{offset_name} + q{j}"
            sigma = 1
        extra = "" if gamma == "0" and b == "0" else f", gamma: {_quote(gamma)}, b: {b}"
        frames.append(
            f"  - {{j: {j}, ant: {j - 1}, sigma: {sigma}, mu: 1, alpha: {_quote(alpha)}, d: {d}, "
            f"theta: {_quote(theta)}, r: {_quote(r)}{extra}}}   # {joint.origin}"
        )

    def fixed_frame(j: int, t: MdhRow, lengths, comment: str) -> str:
        """The robot file's line of fixed frame j (sigma 2) on the last body; ``lengths(name,
        value)`` writes its b, d and r."""
        at = f"frames[{j - 1}]"
        gamma, b = angle(f"{at}.gamma", t.gamma), lengths(f"B{j}", t.b)
        extra = "" if gamma == "0" and b == "0" else f", gamma: {_quote(gamma)}, b: {b}"
        return (
            f"  - {{j: {j}, ant: {n}, sigma: 2, mu: 0, alpha: {_quote(angle(f'{at}.alpha', t.alpha))}, "
            f"d: {lengths(f'D{j}', t.d)}, theta: {_quote(angle(f'{at}.theta', t.theta))}, "
            f"r: {lengths(f'R{j}', t.r)}{extra}}}   # {comment}"
        )

    # the other fixed frames' lengths as numbers: geometry names become generators of the
    # derivation's ring, and only the tool frame enters a model
    for k, (row, origin) in enumerate(chain.fixed):
        frames.append(fixed_frame(n + 1 + k, row, lambda _, v: _plain_length(v), f"fixed frame: {origin}"))
    if chain.tool is not None:
        frames.append(fixed_frame(n + 1 + len(chain.fixed), chain.tool, length, f"tool frame: {chain.tool_origin}"))
    base = np.asarray(chain.base, float)
    xyz = [_length(v) for v in base[:3, 3]]
    rpy = [angle("base.rpy", a) for a in rpy_angles(base[:3, :3])]
    lines.append(f"name: {chain.name}")
    lines.append(f"gravity: [{', '.join(_number(g) for g in chain.gravity)}]   # in the source's base frame")
    if any(xyz) or any(a != "0" for a in rpy):
        lines.append(f"base: {{xyz: [{', '.join(repr(v) for v in xyz)}], rpy: [{', '.join(_quote(a) for a in rpy)}]}}")
    lines.append("frames:")
    lines.extend(frames)
    lines.append("geometry: {" + ", ".join(f"{k}: {v!r}" for k, v in geometry.items()) + "}   # m, rounded to 1e-12")
    lines.append("inertia:       # per body j: standard parameters about O_j, in frame j")
    for j, body in enumerate(chain.bodies, start=1):
        J, MS = body.tensor, body.first_moment
        values = {
            "XX": J[0, 0],
            "XY": J[0, 1],
            "XZ": J[0, 2],
            "YY": J[1, 1],
            "YZ": J[1, 2],
            "ZZ": J[2, 2],
            "MX": MS[0],
            "MY": MS[1],
            "MZ": MS[2],
            "M": body.mass,
        }
        scale = max(abs(v) for v in values.values())
        text = ", ".join(f"{k}: {_number(0.0 if abs(v) < 1e-14 * scale else v)}" for k, v in values.items())
        lines.append(f"  {j}: {{{text}}}   # {body.origin}")
    if any(any(joint.friction) for joint in chain.joints):
        lines.append("friction:      # Ffr = Fc sign(qd) + Fv qd, from the source's joint friction and damping")
        for j, joint in enumerate(chain.joints, start=1):
            lines.append(f"  {j}: {{Fc: {_number(joint.friction[0])}, Fv: {_number(joint.friction[1])}}}")
    lines.append("limits:")
    lines.append(
        "  q: [" + ", ".join(f"[{_number(a)}, {_number(b)}]" for a, b in (j.limits for j in chain.joints)) + "]"
    )
    lines.append("  qd: [" + ", ".join(f"[{_number(-j.velocity)}, {_number(j.velocity)}]" for j in chain.joints) + "]")
    acceleration = sorted({j.acceleration for j in chain.joints})
    lines.append(
        "  qdd: ["
        + ", ".join(f"[{_number(-j.acceleration)}, {_number(j.acceleration)}]" for j in chain.joints)
        + "]   # not in the source: "
        + ", ".join(f"{a:g}" for a in acceleration)
        + " rad/s^2 (m/s^2 prismatic), chosen"
    )
    if snapped or chain.notes:
        lines.append("# notes:")
        lines.extend(f"#   read {s}" for s in snapped)
        lines.extend(f"#   {note}" for note in chain.notes)
    return "\n".join(lines) + "\n"


def _quote(text: str) -> str:
    """A YAML scalar: expressions with spaces or signs quoted."""
    return text if text.replace(".", "").replace("-", "").replace("e", "").isdigit() else f'"{text}"'
