"""Stage 0: the robot description (thesis §2.3–2.4).

:mod:`.description` holds the frozen dataclasses every stage reads; :mod:`.robot_file` reads and
validates ``robots/*.yaml`` into them; :mod:`.expressions` is the safe expression language of the
files; ``bundled/`` holds the robots shipped with fswgen.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

_SOURCES = {
    "BodyInertia": "fswgen.robot.description",
    "Drives": "fswgen.robot.description",
    "Frame": "fswgen.robot.description",
    "Friction": "fswgen.robot.description",
    "Limits": "fswgen.robot.description",
    "Robot": "fswgen.robot.description",
    "bundled_robot_names": "fswgen.robot.robot_file",
    "bundled_robot_path": "fswgen.robot.robot_file",
    "load_robot": "fswgen.robot.robot_file",
    "parse_robot": "fswgen.robot.robot_file",
}

__all__ = [
    "BodyInertia",
    "Drives",
    "Frame",
    "Friction",
    "Limits",
    "Robot",
    "bundled_robot_names",
    "bundled_robot_path",
    "load_robot",
    "parse_robot",
]


def __getattr__(name: str) -> Any:
    """Imported on first use (PEP 562), so that ``fswgen --help`` loads neither sympy nor numpy."""
    if name in _SOURCES:
        value = getattr(importlib.import_module(_SOURCES[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


if TYPE_CHECKING:
    from fswgen.robot.description import BodyInertia, Drives, Frame, Friction, Limits, Robot
    from fswgen.robot.robot_file import bundled_robot_names, bundled_robot_path, load_robot, parse_robot
