"""A robot on a pedestal with a tilted base (the robot file's ``base``): poses, Jacobians, M, G,
the emitted DGM/J and the closed-form IGM against Pinocchio, whose base is built from URDF's own
roll-pitch-yaw convention (``pin.rpy.rpyToMatrix``), not from fswgen's parser."""

from __future__ import annotations

import ctypes
import math
import subprocess

import numpy as np
import pinocchio as pin
import pytest
from pinocchio_reference import pinocchio_model
from support import random_states

from fswgen.dynamics.model import derive_model
from fswgen.dynamics.numeric import NumericModel
from fswgen.emit.program import c_files, emit_model
from fswgen.errors import RobotFileError
from fswgen.kinematics.inverse_geometry import closed_form_solutions
from fswgen.kinematics.jacobians import jacobian
from fswgen.kinematics.transforms import frame_transforms
from fswgen.robot import parse_robot
from fswgen.robot.robot_file import bundled_robot_path

XYZ = [0.4, -0.25, 1.1]
RPY = [0.3, -0.5, 0.8]  # roll, pitch, yaw (rad)


def _on_base(name: str, base: str) -> str:
    text = bundled_robot_path(name).read_text(encoding="utf-8")
    return text.replace("\nframes:", f"\nbase: {base}\nframes:", 1)


@pytest.fixture(scope="module")
def tilted_scara():
    return parse_robot(_on_base("scara_rrpr", f"{{xyz: {XYZ}, rpy: {RPY}}}"), "tilted_scara.yaml")


def test_base_is_urdf_rpy_and_gravity_moves_into_frame_0(tilted_scara):
    reference = pin.SE3(pin.rpy.rpyToMatrix(*RPY), np.array(XYZ)).homogeneous
    np.testing.assert_allclose(tilted_scara.base_transform, reference, atol=1e-15)
    np.testing.assert_allclose(tilted_scara.world_gravity, [0.0, 0.0, -9.81], atol=1e-14)
    np.testing.assert_allclose(tilted_scara.gravity, reference[:3, :3].T @ [0.0, 0.0, -9.81], atol=1e-14)


def test_world_poses_and_jacobians_match_pinocchio(tilted_scara):
    model, ids = pinocchio_model(tilted_scara)
    data = model.createData()
    Q = random_states(tilted_scara, 50, seed=3)
    T, J = frame_transforms(tilted_scara, Q), jacobian(tilted_scara, Q)
    for k, q in enumerate(Q):
        pin.framesForwardKinematics(model, data, q)
        for j, fid in ids.items():
            np.testing.assert_allclose(T[k, j], data.oMf[fid].homogeneous, atol=1e-12)
        tool = ids[tilted_scara.tool_frame]
        ref = pin.computeFrameJacobian(model, data, q, tool, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(J[k], ref, atol=1e-12)


@pytest.fixture(scope="module")
def tilted_model(tilted_scara):
    return derive_model(tilted_scara)


def test_inertia_and_gravity_torques_match_pinocchio(tilted_scara, tilted_model):
    """The tilted base turns gravity across the SCARA's vertical axes: G is no longer zero on
    joints 1, 2 and 4, and equals Pinocchio's with gravity in the world frame."""
    numeric = NumericModel(tilted_model)
    model, _ = pinocchio_model(tilted_scara)
    data = model.createData()
    Q = random_states(tilted_scara, 200, seed=4)
    M, G = numeric.inertia_matrix(Q), numeric.gravity(Q)
    assert np.abs(G[:, [0, 1, 3]]).max() > 1.0
    for k, q in enumerate(Q):
        Mp = pin.crba(model, data, q)
        np.testing.assert_allclose(M[k], np.triu(Mp) + np.triu(Mp, 1).T, atol=1e-11)
        np.testing.assert_allclose(G[k], pin.computeGeneralizedGravity(model, data, q), atol=1e-11)


def test_emitted_dgm_and_jacobian_are_in_the_world(tilted_scara, tilted_model, tmp_path):
    code = emit_model(tilted_model, None)
    for name, text in c_files(tilted_model, None, code).items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    lib = tmp_path / "libtilted.so"
    subprocess.run(
        ["gcc", "-std=c99", "-O1", "-fPIC", "-shared", "-o", str(lib), str(tmp_path / "scara_rrpr_model.c"), "-lm"],
        check=True,
        capture_output=True,
    )
    c = ctypes.CDLL(str(lib))
    model, ids = pinocchio_model(tilted_scara)
    data = model.createData()
    pointer = ctypes.POINTER(ctypes.c_double)
    for q in random_states(tilted_scara, 20, seed=5):
        T, J = np.zeros(16), np.zeros(6 * tilted_scara.n)
        c.scara_rrpr_DGM(np.ascontiguousarray(q).ctypes.data_as(pointer), T.ctypes.data_as(pointer))
        c.scara_rrpr_J(np.ascontiguousarray(q).ctypes.data_as(pointer), J.ctypes.data_as(pointer))
        pin.framesForwardKinematics(model, data, q)
        tool = ids[tilted_scara.tool_frame]
        np.testing.assert_allclose(T.reshape(4, 4), data.oMf[tool].homogeneous, atol=1e-12)
        ref = pin.computeFrameJacobian(model, data, q, tool, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(J.reshape(6, -1), ref, atol=1e-12)


def test_closed_form_igm_takes_world_targets():
    """A PUMA hanging from the ceiling (rpy = pi, 0, 0; 2.5 m up): world targets come back to the q."""
    puma = parse_robot(_on_base("puma560", "{xyz: [0, 0, 2.5], rpy: [pi, 0, 0]}"), "hanging_puma.yaml")
    assert puma.gravity == (0.0, 0.0, 9.81)  # exactly: pi snapped, cos and sin rounded
    T = frame_transforms(puma, random_states(puma, 100, seed=6))[:, puma.tool_frame]
    for k, q in enumerate(random_states(puma, 100, seed=6)):
        solutions = closed_form_solutions(puma, T[k], q)
        assert (
            min(float(np.max(np.abs(np.remainder(s - q + math.pi, 2 * math.pi) - math.pi))) for s in solutions) < 1e-7
        )


@pytest.mark.parametrize(
    ("base", "words"),
    [
        ("{xyz: [0, 0]}", "base.xyz: expected 3"),
        ("{rpy: [0, 0]}", "base.rpy: expected a list of 3 angles"),
        ("{xyz: [0, 0, 1], spin: 3}", "base"),
        ("[1, 2, 3]", "base"),
        ("{rpy: [0, nan, 0]}", "base.rpy[1]"),
    ],
)
def test_bad_base_is_one_error_naming_the_field(base, words):
    with pytest.raises(RobotFileError, match=words.replace("[", r"\[").replace("]", r"\]")):
        parse_robot(_on_base("scara_rrpr", base), "bad.yaml")
