"""Stage 0: the robot description (thesis §2.3–2.4).

:mod:`.description` holds the frozen dataclasses every stage reads; :mod:`.robot_file` reads and
validates ``robots/*.yaml`` into them; :mod:`.expressions` is the safe expression language of the
files; ``bundled/`` holds the robots shipped with fswgen.
"""

from fswgen.robot.description import BodyInertia, Drives, Frame, Friction, Limits, Robot
from fswgen.robot.robot_file import bundled_robot_names, bundled_robot_path, load_robot, parse_robot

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
