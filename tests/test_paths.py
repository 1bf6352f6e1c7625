"""The thesis' test trajectories: consistent derivatives, the tool on its line / circle."""

from __future__ import annotations

import numpy as np
import pytest

from fswgen.kinematics.reference_trajectories import (
    TOOL_DOWN,
    SeamSettings,
    circular_seam,
    identification_trajectory,
    linear_seam,
)
from fswgen.kinematics.transforms import frame_transform

pytestmark = pytest.mark.slow  # the 20 s and 40 s seams through the IGM, point by point


@pytest.fixture(scope="module")
def seams(robots):
    kr = robots["kr500_2mt"]
    return {"linear": linear_seam(kr), "circular": circular_seam(kr), "identification": identification_trajectory(kr)}


@pytest.mark.parametrize("kind", ["linear", "circular", "identification"])
def test_derivatives_match_finite_differences(seams, kind):
    traj = seams[kind]
    dt = np.diff(traj.t)
    assert np.allclose(dt, 0.012)
    fd_qd = (traj.q[2:] - traj.q[:-2]) / (2 * 0.012)
    fd_qdd = (traj.qd[2:] - traj.qd[:-2]) / (2 * 0.012)
    scale_v = max(np.abs(traj.qd).max(), 1e-6)
    scale_a = max(np.abs(traj.qdd).max(), 1e-6)
    assert np.max(np.abs(fd_qd - traj.qd[1:-1])) <= 1e-3 * scale_v
    smooth = np.ones(traj.t.size - 2, bool)
    if kind == "linear":  # the jerk jumps where the cosine ramps meet the cruise: a central difference
        ramp, end = SeamSettings().ramp, traj.t[-1]  # of q̇ is only first-order accurate there
        middle = traj.t[1:-1]
        smooth = (np.abs(middle - ramp) > 0.013) & (np.abs(middle - (end - ramp)) > 0.013)
    assert np.max(np.abs(fd_qdd - traj.qdd[1:-1])[smooth]) <= 2e-3 * scale_a + 1e-9


def _cosine_ramp_travel(t: np.ndarray, V: float, Tr: float, D: float) -> np.ndarray:
    """The distance of a seam at speed V with cosine velocity ramps Tr at both ends of D."""
    w = np.pi / Tr

    def rise(x):
        x = np.clip(x, 0.0, Tr)
        return V * (x / 2 - np.sin(w * x) / (2 * w))

    total = 2 * rise(Tr) + V * (D - 2 * Tr)
    return np.where(t <= Tr, rise(t), np.where(t <= D - Tr, rise(Tr) + V * (t - Tr), total - rise(D - t)))


def test_linear_seam_follows_the_line(seams, robots):
    """IS1709J: along −x from (−0.14, −2.007, 0.942) m at 400 mm/min with 0.6 s cosine ramps."""
    kr = robots["kr500_2mt"]
    traj = seams["linear"]
    s = SeamSettings()
    T = frame_transform(kr, traj.q)
    travel = _cosine_ramp_travel(traj.t, 0.4 / 60, 0.6, traj.t[-1])
    expected = np.array([-0.14, -2.007, 0.942]) + np.outer(travel, [-1.0, 0.0, 0.0])
    assert np.max(np.linalg.norm(T[:, :3, 3] - expected, axis=1)) < 1e-5  # 0.01 mm
    np.testing.assert_allclose(T[:, :3, :3], np.broadcast_to(TOOL_DOWN, T[:, :3, :3].shape), atol=1e-9)
    assert traj.t[-1] == pytest.approx(20.0, abs=0.012) and s.ramp == 0.6
    assert expected[0, 0] - expected[-1, 0] == pytest.approx(0.4 / 60 * (traj.t[-1] - 0.6))  # 400 mm/min
    assert np.abs(traj.qd[0]).max() < 1e-12 and np.abs(traj.qd[-1]).max() < 1e-12  # at rest at both ends
    assert np.ptp(traj.q[:, 0]) > np.radians(3)  # the seam runs across A1's reach: q1 moves


def test_circular_seam_follows_the_circle(seams, robots):
    kr = robots["kr500_2mt"]
    traj = seams["circular"]
    s = SeamSettings()
    P = frame_transform(kr, traj.q)[:, :3, 3]
    radius = np.linalg.norm(P[:, :2] - np.array(s.centre[:2]), axis=1)
    assert np.max(np.abs(radius - s.radius)) < 1e-5 and np.max(np.abs(P[:, 2] - s.centre[2])) < 1e-5
    angle = np.unwrap(np.arctan2(P[:, 1] - s.centre[1], P[:, 0] - s.centre[0]))
    assert angle[-1] - angle[0] == pytest.approx(2 * np.pi * traj.t[-1] / 40.0, abs=1e-6)


def test_identification_trajectory_stays_inside_the_limits(seams, robots):
    kr = robots["kr500_2mt"]
    traj = seams["identification"]
    for key in ("q", "qd", "qdd"):
        limits = np.array(getattr(kr.limits, key))
        values = getattr(traj, key)
        assert np.all(values >= limits[:, 0]) and np.all(values <= limits[:, 1]), key
    span = traj.q.max(axis=0) - traj.q.min(axis=0)
    assert np.all(span > 0.2)  # every joint moves
