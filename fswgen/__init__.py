"""fswgen — a model compiler for model-based force control of industrial robots.

The pipeline (README, "How it works"): robot description → kinematics → symbolic dynamics →
interval simplification → error analysis → C99 / numba emission, plus the FSW application layer
(observer, process models, simulator, force control). The names below are the library API that
the command line calls; every stage is also importable from its own package.

>>> import fswgen
>>> robot = fswgen.load_robot(fswgen.bundled_robot_path("scara_rrpr"))
>>> model = fswgen.derive_model(robot)
>>> result = fswgen.simplify_model(model, fswgen.box_from_limits(robot), fswgen.Settings(kt=0.05, kp=0.01))
>>> files = fswgen.emitted_files(model, result, ["c"])
>>> sorted(files)
['scara_rrpr_model.c', 'scara_rrpr_model.h']
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from fswgen.io.lazy import lazy_exports

__version__ = "0.2.0"

_SOURCES = {
    "Analysis": "fswgen.simplify.analysis",
    "Box": "fswgen.simplify.box",
    "NumericModel": "fswgen.dynamics.numeric",
    "Robot": "fswgen.robot.description",
    "Settings": "fswgen.simplify.steps",
    "Simplification": "fswgen.simplify.steps",
    "SymbolicModel": "fswgen.dynamics.model",
    "analyse": "fswgen.simplify.analysis",
    "box_from_limits": "fswgen.simplify.box",
    "box_from_trajectories": "fswgen.simplify.box",
    "bundled_robot_names": "fswgen.robot.robot_file",
    "bundled_robot_path": "fswgen.robot.robot_file",
    "c_files": "fswgen.emit.program",
    "derive_model": "fswgen.dynamics.model",
    "emit_model": "fswgen.emit.program",
    "emitted_files": "fswgen.emit.program",
    "load_robot": "fswgen.robot.robot_file",
    "model_for": "fswgen.dynamics.cache",
    "numba_file": "fswgen.emit.program",
    "simplify_model": "fswgen.simplify.steps:simplify",
}

__all__ = [
    "Analysis",
    "Box",
    "NumericModel",
    "Robot",
    "Settings",
    "Simplification",
    "SymbolicModel",
    "__version__",
    "analyse",
    "box_from_limits",
    "box_from_trajectories",
    "bundled_robot_names",
    "bundled_robot_path",
    "c_files",
    "derive_model",
    "emit_model",
    "emitted_files",
    "load_robot",
    "model_for",
    "numba_file",
    "simplify_model",
]


__getattr__ = lazy_exports(__name__, _SOURCES, globals())

if TYPE_CHECKING:
    from fswgen.dynamics.cache import model_for
    from fswgen.dynamics.model import SymbolicModel, derive_model
    from fswgen.dynamics.numeric import NumericModel
    from fswgen.emit.program import c_files, emit_model, emitted_files, numba_file
    from fswgen.robot.description import Robot
    from fswgen.robot.robot_file import bundled_robot_names, bundled_robot_path, load_robot
    from fswgen.simplify.analysis import Analysis, analyse
    from fswgen.simplify.box import Box, box_from_limits, box_from_trajectories
    from fswgen.simplify.steps import Settings, Simplification
    from fswgen.simplify.steps import simplify as simplify_model
