"""Stage 0: the robot description (thesis §2.3–2.4).

:mod:`.description` holds the frozen dataclasses every stage reads; :mod:`.robot_file` reads and
validates ``robots/*.yaml`` into them; :mod:`.expressions` is the safe expression language of the
files; ``bundled/`` holds the robots shipped with fswgen.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from fswgen.io.lazy import lazy_exports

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


__getattr__ = lazy_exports(__name__, _SOURCES, globals())

if TYPE_CHECKING:
    from fswgen.robot.description import BodyInertia, Drives, Frame, Friction, Limits, Robot
    from fswgen.robot.robot_file import bundled_robot_names, bundled_robot_path, load_robot, parse_robot
