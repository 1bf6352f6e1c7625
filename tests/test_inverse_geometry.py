"""Inverse geometric models: round trips DGM(IGM(X)) = X for every returned solution."""

from __future__ import annotations

import math

import numpy as np
import pytest
from support import random_states

from fswgen.errors import FswgenError, UnreachablePoseError
from fswgen.kinematics.inverse_geometry import closed_form_solutions, closed_form_structure, inverse_geometric_model
from fswgen.kinematics.transforms import direct_geometric_model, frame_transform, pose_matrix


def _angle_distance(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(np.remainder(a - b + np.pi, 2 * np.pi) - np.pi)))


def test_closed_form_applies_to_kr500_and_puma_only(robots):
    assert closed_form_structure(robots["kr500_2mt"]) is None
    assert closed_form_structure(robots["puma560"]) is None
    assert closed_form_structure(robots["scara_rrpr"]) is not None
    with pytest.raises(FswgenError, match="no closed-form IGM"):
        closed_form_solutions(robots["scara_rrpr"], np.eye(4))


def test_kr500_igm_round_trip_1000_random_poses(kr500):
    counts = []
    for q in random_states(kr500, 1000, seed=21):
        X = direct_geometric_model(kr500, q)
        target = pose_matrix(X)
        solutions = closed_form_solutions(kr500, target, q)
        counts.append(len(solutions))
        assert solutions, "a reachable pose must have a solution"
        for s in solutions:
            np.testing.assert_allclose(frame_transform(kr500, s), target, atol=1e-9)
            np.testing.assert_allclose(direct_geometric_model(kr500, s)[:3], X[:3], atol=1e-9)
        assert min(_angle_distance(s, q) for s in solutions) < 1e-7
        chosen, _ = inverse_geometric_model(kr500, X, near=q)
        np.testing.assert_allclose(chosen.q, q, atol=1e-7)
    assert max(counts) == 8 and min(counts) >= 2


def test_puma_shoulder_offset_closed_form_round_trip(robots):
    """The PUMA 560's shoulder offset (r3 = D3 ≠ 0): every solution reaches the pose, one of them is
    the q the pose came from, and q1 takes exactly Craig's two values (Introduction to Robotics,
    3rd ed., eq. 4.65: θ1 = atan2(py, px) − atan2(d3, ±√(px² + py² − d3²)), p the wrist centre).
    Craig's frames twist by α1 = −90° where this file has α2 = +90°: z2, and with it the offset
    d3 measured along it, point the other way, so Craig's d3 is −D3 here."""
    puma = robots["puma560"]
    assert puma.joint_frames[1].alpha_value == pytest.approx(math.pi / 2)
    d3 = -puma.joint_frames[2].r_value
    for q in random_states(puma, 300, seed=5):
        target = frame_transform(puma, q)
        solutions = closed_form_solutions(puma, target, q)
        assert len(solutions) == 8
        for s in solutions:
            np.testing.assert_allclose(frame_transform(puma, s), target, atol=1e-9)
        assert min(_angle_distance(s, q) for s in solutions) < 1e-7
        px, py = frame_transform(puma, q, 5)[:2, 3]
        root = math.sqrt(px**2 + py**2 - d3**2)
        craig = [math.atan2(py, px) - math.atan2(d3, sign * root) for sign in (1.0, -1.0)]
        for s in solutions:
            assert min(_angle_distance(np.array([s[0]]), np.array([c])) for c in craig) < 1e-9
        assert {round(math.remainder(s[0], 2 * math.pi), 6) for s in solutions} == {
            round(math.remainder(c, 2 * math.pi), 6) for c in craig
        }


def test_puma_wrist_centre_inside_the_offset_is_unreachable(robots):
    """A wrist centre closer to axis 1 than the 0.150 m shoulder offset has no solution."""
    puma = robots["puma560"]
    target = np.eye(4)
    target[:3, 3] = [0.05, 0.0, 0.8]
    assert closed_form_solutions(puma, target) == []


def test_kr500_eight_distinct_solutions_for_a_generic_pose(kr500):
    q = np.array([0.1, -1.2, 1.9, 0.5, 0.8, -0.3])  # forearm folded: wrist centre near axis 1
    target = frame_transform(kr500, q)
    solutions = closed_form_solutions(kr500, target)
    assert len(solutions) == 8
    for i in range(8):
        for k in range(i):
            assert _angle_distance(solutions[i], solutions[k]) > 1e-3


@pytest.mark.parametrize("q5", [0.0, 1e-12, 1e-7, -1e-5, math.pi - 1e-9])
def test_kr500_igm_near_singular_wrist(kr500, q5):
    q = np.array([0.4, -0.9, 0.7, 1.1, q5, -0.6])
    target = frame_transform(kr500, q)
    solutions = closed_form_solutions(kr500, target, q)
    assert solutions
    for s in solutions:
        np.testing.assert_allclose(frame_transform(kr500, s), target, atol=1e-8)


def test_kr500_igm_shoulder_singularity(kr500):
    """Wrist centre on axis 1: q1 is free and taken from the reference.

    The KR500 cannot reach it inside its A2 range (the 0.5 m A1-A2 offset); the closed form
    does not look at limits, so the test leans the upper arm back beyond them.
    """
    from scipy.optimize import brentq

    q = np.array([0.3, 0.0, 2.4, 0.2, 0.7, 0.1])

    def radial(q2: float) -> float:  # signed horizontal distance of the wrist centre from axis 1
        p = frame_transform(kr500, np.r_[q[0], q2, q[2:]], 5)[:3, 3]
        return p[0] * math.cos(q[0]) - p[1] * math.sin(q[0])

    q[1] = brentq(radial, -3.4, -2.26)
    assert np.hypot(*frame_transform(kr500, q, 5)[:2, 3]) < 1e-9
    target = frame_transform(kr500, q)
    solutions = closed_form_solutions(kr500, target, q)
    assert solutions
    for s in solutions:
        np.testing.assert_allclose(frame_transform(kr500, s), target, atol=1e-8)
    assert min(_angle_distance(s, q) for s in solutions) < 1e-7


def test_igm_choice_respects_limits_and_reference(kr500):
    q = np.array([0.2, -0.7, 0.4, 3.5, 0.6, -4.0])  # A4, A6 beyond pi: inside +-350 deg
    X = direct_geometric_model(kr500, q)
    chosen, solutions = inverse_geometric_model(kr500, X, near=q)
    np.testing.assert_allclose(chosen.q, q, atol=1e-8)
    assert all(s.within_limits for s in solutions if s is chosen)
    for s in solutions:
        if s.within_limits:
            for (lo, hi), v in zip(kr500.limits.q, s.q, strict=True):
                assert lo - 1e-9 <= v <= hi + 1e-9


def test_unreachable_pose_is_refused(kr500):
    with pytest.raises(UnreachablePoseError, match="not reachable"):
        inverse_geometric_model(kr500, np.array([10.0, 0, 1, 0, 0, 0]))


@pytest.mark.parametrize("name", ["scara_rrpr", "puma560", "kr500_2mt"])
def test_numeric_igm_round_trip(robots, name):
    robot = robots[name]
    for q in random_states(robot, 15, seed=31):
        X = direct_geometric_model(robot, q)
        start = q + 0.2
        chosen, _ = inverse_geometric_model(robot, X, near=start, method="numeric")
        np.testing.assert_allclose(frame_transform(robot, np.array(chosen.q)), pose_matrix(X), atol=1e-9)


def test_numeric_igm_from_every_start_finds_the_closed_form_solutions(robots):
    """ik --all with the numeric method: the distinct solutions of all its starts, each one of
    Paul's closed-form solutions (here all four of them), not just the first that converges."""
    from fswgen.kinematics.inverse_geometry import inverse_geometric_model
    from fswgen.kinematics.transforms import frame_transform

    kr = robots["kr500_2mt"]
    target = frame_transform(kr, np.radians([10, -70, 95, 20, 40, 30]))
    _, closed = inverse_geometric_model(kr, target, method="closed")
    _, first = inverse_geometric_model(kr, target, method="numeric")
    _, every = inverse_geometric_model(kr, target, method="numeric", every_start=True)
    assert len(first) == 1 and len(every) == len(closed) == 4
    for s in every:
        assert min(np.max(np.abs(np.array(s.q) - np.array(c.q))) for c in closed) < 1e-9
