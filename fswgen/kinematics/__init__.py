"""Stage 1: kinematics in modified Denavit–Hartenberg (thesis §2.3).

:mod:`.transforms` (MDH transforms, DGM, X-Y-Z fixed angles), :mod:`.jacobians` (J, J̇q̇, the
inverse kinematic models), :mod:`.inverse_geometry` (IGM), :mod:`.trajectory` (joint
trajectories and their CSV) and :mod:`.reference_trajectories` (the thesis' test trajectories).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from fswgen.io.lazy import lazy_exports

_SOURCES = {
    "SINGULAR_BETA": "fswgen.kinematics.transforms",
    "SINGULAR_RATIO": "fswgen.kinematics.transforms",
    "analytic_jacobian": "fswgen.kinematics.jacobians",
    "angle_rate_matrix": "fswgen.kinematics.jacobians",
    "chain": "fswgen.kinematics.transforms",
    "direct_geometric_model": "fswgen.kinematics.transforms",
    "frame_transform": "fswgen.kinematics.transforms",
    "frame_transforms": "fswgen.kinematics.transforms",
    "inverse_kinematic_acceleration": "fswgen.kinematics.jacobians",
    "inverse_kinematic_velocity": "fswgen.kinematics.jacobians",
    "jacobian": "fswgen.kinematics.jacobians",
    "jacobian_dot_qd": "fswgen.kinematics.jacobians",
    "pose_matrix": "fswgen.kinematics.transforms",
    "pose_vector": "fswgen.kinematics.transforms",
    "rotation_xyz_fixed": "fswgen.kinematics.transforms",
    "symbolic_local_transform": "fswgen.kinematics.transforms",
    "symbolic_transforms": "fswgen.kinematics.transforms",
    "xyz_fixed_angles": "fswgen.kinematics.transforms",
}

__all__ = [
    "SINGULAR_BETA",
    "SINGULAR_RATIO",
    "analytic_jacobian",
    "angle_rate_matrix",
    "chain",
    "direct_geometric_model",
    "frame_transform",
    "frame_transforms",
    "inverse_kinematic_acceleration",
    "inverse_kinematic_velocity",
    "jacobian",
    "jacobian_dot_qd",
    "pose_matrix",
    "pose_vector",
    "rotation_xyz_fixed",
    "symbolic_local_transform",
    "symbolic_transforms",
    "xyz_fixed_angles",
]


__getattr__ = lazy_exports(__name__, _SOURCES, globals())

if TYPE_CHECKING:
    from fswgen.kinematics.jacobians import (
        analytic_jacobian,
        angle_rate_matrix,
        inverse_kinematic_acceleration,
        inverse_kinematic_velocity,
        jacobian,
        jacobian_dot_qd,
    )
    from fswgen.kinematics.transforms import (
        SINGULAR_BETA,
        SINGULAR_RATIO,
        chain,
        direct_geometric_model,
        frame_transform,
        frame_transforms,
        pose_matrix,
        pose_vector,
        rotation_xyz_fixed,
        symbolic_local_transform,
        symbolic_transforms,
        xyz_fixed_angles,
    )
