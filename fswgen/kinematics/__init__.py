"""Stage 1: kinematics in modified Denavit–Hartenberg (thesis §2.3).

:mod:`.transforms` (MDH transforms, DGM, X-Y-Z fixed angles), :mod:`.jacobians` (J, J̇q̇, the
inverse kinematic models), :mod:`.inverse_geometry` (IGM), :mod:`.trajectory` (joint
trajectories and their CSV) and :mod:`.reference_trajectories` (the thesis' test trajectories).
"""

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
