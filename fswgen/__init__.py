"""fswgen — a model compiler for model-based force control of industrial robots.

The pipeline (README, "How it works"): robot description → kinematics → symbolic dynamics →
interval simplification → error analysis → C99 / numba emission, plus the FSW application layer
(observer, process models, simulator, force control). The names below are the library API that
the command line calls; every stage is also importable from its own package.

>>> import fswgen
>>> robot = fswgen.load_robot(fswgen.bundled_robot_path("scara_rrpr"))
>>> model = fswgen.derive_model(robot)
>>> result = fswgen.simplify(model, fswgen.box_from_limits(robot), fswgen.Settings(kt=0.05, kp=0.01))
>>> files = fswgen.emitted_files(model, result, ["c"])
>>> sorted(files)
['scara_rrpr_model.c', 'scara_rrpr_model.h']
"""

__version__ = "0.2.0"

from fswgen.dynamics.cache import model_for
from fswgen.dynamics.model import SymbolicModel, derive_model
from fswgen.dynamics.numeric import NumericModel
from fswgen.emit.program import c_files, emit_model, emitted_files, numba_file
from fswgen.robot import Robot, bundled_robot_names, bundled_robot_path, load_robot
from fswgen.simplify.analysis import Analysis, analyse
from fswgen.simplify.box import Box, box_from_limits, box_from_trajectories
from fswgen.simplify.steps import Settings, Simplification, simplify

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
    "simplify",
]
