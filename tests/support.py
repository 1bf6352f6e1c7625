"""Helpers shared by the tests (imported as ``support``; the fixtures are in conftest.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from fswgen.robot import Robot

ROBOTS = ("kr500_2mt", "puma560", "scara_rrpr")


def random_states(robot: Robot, count: int, seed: int = 0) -> np.ndarray:
    """Configurations uniform in limits.q."""
    rng = np.random.default_rng(seed)
    lo = np.array([a for a, _ in robot.limits.q])
    hi = np.array([b for _, b in robot.limits.q])
    return rng.uniform(lo, hi, size=(count, robot.n))


def random_rates(robot: Robot, count: int, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lo = np.array([a for a, _ in robot.limits.qd])
    hi = np.array([b for _, b in robot.limits.qd])
    return rng.uniform(lo, hi, size=(count, robot.n))


def files_below(folder: Path) -> set[Path]:
    """Every file below ``folder``, relative to it (what a command wrote)."""
    return {p.relative_to(folder) for p in Path(folder).rglob("*") if p.is_file()}


def panda_robot(folder: Path) -> Robot:
    """The Franka Panda (7 axes), imported from example-robot-data's URDF up to its hand by
    ``import urdf`` and loaded from the robot file written into ``folder``."""
    import importlib.metadata

    from fswgen.robot import load_robot
    from fswgen.robot.robot_writer import robot_yaml
    from fswgen.robot.urdf_import import import_urdf

    root = Path(str(importlib.metadata.distribution("example-robot-data").locate_file("cmeel.prefix")))
    urdf = root / "share/example-robot-data/robots/panda_description/urdf/panda.urdf"
    path = Path(folder) / "panda.yaml"
    path.write_text(robot_yaml(import_urdf(urdf, tip="panda_hand").chain), encoding="utf-8")
    return load_robot(path)
