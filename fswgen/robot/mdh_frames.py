"""Khalil's modified Denavit–Hartenberg frames of a serial chain given by its joint axes.

Given the joint axes at q = 0 as lines (a point and a unit direction in one common frame), the
frames follow Khalil & Kleinfinger (thesis §2.3, Table 2.1; W. Khalil, E. Dombre, *Modeling,
Identification and Control of Robots*, 2002, §3.2):

- z_j along axis j (in the axis' own direction, so q_j turns or slides positively about it);
- x_j along the common normal from axis j to axis j + 1, O_j its foot on axis j; for
  intersecting axes x_j = z_j × z_j+1 and O_j the intersection; for parallel axes the normal
  through the point of axis j closest to O_j−1; for collinear axes x_j keeps x_j−1's direction;
- frame 0 coincides with frame 1 at q = 0 (its pose in the caller's frame is the robot file's
  ``base``), so that row 1 is only the joint variable;
- any constant transform from a frame is written ``Rot(z, γ) Trans(z, b) Rot(x, α) Trans(x, d)
  Rot(z, θ) Trans(z, r)`` (:func:`decompose`): always possible, with γ = b = 0 whenever the
  parent's x is along the common normal.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

LINEAR = 1e-12
"""Lengths (m) and sines below this are zero."""


NEAR_ANGLE = 1e-3
"""rad: a frame angle this close to a multiple of π/12 (and not within round-off of it) is a
rounded one, as 1.5708 for π/2, rather than a designed one: the importers and the robot file's
reader name it, since it enters the symbolic model as constants cos, sin (many times the terms)."""


def nearest_multiple(angle: float) -> tuple[int, float]:
    """(k, gap): the multiple kπ/12 nearest ``angle`` and |angle − kπ/12| (rad)."""
    k = round(angle / (math.pi / 12))
    return k, abs(angle - k * math.pi / 12)


@dataclass(frozen=True)
class MdhRow:
    """``ant T j = Rot(z,γ) Trans(z,b) Rot(x,α) Trans(x,d) Rot(z,θ) Trans(z,r)`` (θ, r at q = 0)."""

    gamma: float
    b: float
    alpha: float
    d: float
    theta: float
    r: float

    def transform(self) -> np.ndarray:
        return (
            rot_z(self.gamma)
            @ translation(0, 0, self.b)
            @ rot_x(self.alpha)
            @ translation(self.d, 0, 0)
            @ rot_z(self.theta)
            @ translation(0, 0, self.r)
        )


def rot_z(a: float) -> np.ndarray:
    """Rot(z, a) as a 4 × 4 homogeneous transform."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def rot_x(a: float) -> np.ndarray:
    """Rot(x, a) as a 4 × 4 homogeneous transform."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def translation(x: float, y: float, z: float) -> np.ndarray:
    """Trans(x, y, z) as a 4 × 4 homogeneous transform."""
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def _wrap(a: float) -> float:
    return math.remainder(a, 2 * math.pi)


def decompose(A: np.ndarray) -> MdhRow:
    """The MDH row of a rigid transform ``A`` (4 × 4), γ and b zero when ``A``'s parent x-axis is
    along the common normal of the two z-axes, γ as small as the freedom allows otherwise.

    R = Rz(γ) Rx(α) Rz(θ) (z-x-z Euler angles of the rotation); p = b z + d Rz(γ) x + r z'.
    Equivalent rows (γ + π, −α, θ + π, −d) are reduced to the one with |γ| ≤ π/2.
    """
    R, p = A[:3, :3], A[:3, 3]
    z = R[:, 2]
    s_alpha = math.hypot(z[0], z[1])
    if s_alpha > 1e-12:
        gamma = math.atan2(z[0], -z[1])
        alpha = math.atan2(s_alpha, z[2])
        u = np.array([math.cos(gamma), math.sin(gamma), 0.0])
        b, d, r = np.linalg.solve(np.column_stack([[0.0, 0.0, 1.0], u, z]), p)
    else:  # parallel z axes: the normal is along the horizontal part of p
        alpha = 0.0 if z[2] > 0 else math.pi
        h = math.hypot(p[0], p[1])
        gamma, d = (math.atan2(p[1], p[0]), h) if h > LINEAR else (0.0, 0.0)
        b, r = 0.0, p[2] / math.cos(alpha)
    if abs(gamma) > math.pi / 2 + 1e-12:
        gamma, alpha, d = _wrap(gamma - math.pi), -alpha, -d
    M = (rot_x(alpha)[:3, :3]).T @ (rot_z(gamma)[:3, :3]).T @ R
    theta = math.atan2(M[1, 0], M[0, 0])
    row = MdhRow(*(0.0 if abs(v) < LINEAR else float(v) for v in (gamma, b, alpha, d, theta, r)))
    residual = float(np.max(np.abs(row.transform() - A)))
    if residual > 1e-9 * max(1.0, float(np.max(np.abs(p)))):
        raise ArithmeticError(f"MDH decomposition residual {residual:.3g}")  # a bug, not a user error
    return row


def _closest_on_line(point: np.ndarray, origin: np.ndarray, direction: np.ndarray) -> np.ndarray:
    return origin + float(np.dot(point - origin, direction)) * direction


def _perpendicular(direction: np.ndarray, hint: np.ndarray) -> np.ndarray:
    """A unit vector ⟂ ``direction``, ``hint``'s component if it has one."""
    v = hint - np.dot(hint, direction) * direction
    if np.linalg.norm(v) < 1e-9:
        for axis in np.eye(3):
            v = axis - np.dot(axis, direction) * direction
            if np.linalg.norm(v) > 0.5:
                break
    return v / np.linalg.norm(v)


def frame_poses(points: list[np.ndarray], directions: list[np.ndarray], last_hint: np.ndarray) -> list[np.ndarray]:
    """The poses F_1 … F_n (4 × 4, in the axes' frame, at q = 0) of the MDH joint frames of the
    axes (``points[j]``, unit ``directions[j]``); ``last_hint``: a point near which O_n is placed
    (the tool); x_n keeps x_n−1's direction as far as it can."""
    n = len(points)
    poses: list[np.ndarray] = []
    previous_origin = points[0].copy()
    previous_x = _perpendicular(directions[0], np.array([1.0, 0.0, 0.0]))
    for j in range(n):
        p, z = np.asarray(points[j], float), np.asarray(directions[j], float)
        z = z / np.linalg.norm(z)
        if j + 1 < n:
            q, w = np.asarray(points[j + 1], float), np.asarray(directions[j + 1], float)
            w = w / np.linalg.norm(w)
            cross = np.cross(z, w)
            if np.linalg.norm(cross) > 1e-9:  # skew or intersecting: the unique common normal
                delta = q - p
                matrix = np.array([[1.0, -np.dot(z, w)], [np.dot(z, w), -1.0]])
                s, t = np.linalg.solve(matrix, [np.dot(delta, z), np.dot(delta, w)])
                foot, other = p + s * z, q + t * w
                gap = other - foot
                if np.linalg.norm(gap) > LINEAR:
                    x = gap / np.linalg.norm(gap)
                else:  # intersecting: x = ±z_j × z_j+1, the sign that keeps x_j−1's direction
                    x = cross / np.linalg.norm(cross)
                    x = -x if np.dot(x, previous_x) < 0 else x
                origin = foot
            else:  # parallel or collinear
                origin = _closest_on_line(previous_origin, p, z)
                gap = q - p - np.dot(q - p, z) * z
                x = gap / np.linalg.norm(gap) if np.linalg.norm(gap) > LINEAR else _perpendicular(z, previous_x)
        else:
            origin = _closest_on_line(np.asarray(last_hint, float), p, z)
            x = _perpendicular(z, previous_x)
        F = np.eye(4)
        F[:3, 0], F[:3, 1], F[:3, 2], F[:3, 3] = x, np.cross(z, x), z, origin
        poses.append(F)
        previous_origin, previous_x = origin, x
    return poses
