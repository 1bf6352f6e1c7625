"""Shared fixtures: the bundled robots and their Pinocchio references."""

from __future__ import annotations

import numpy as np
import pytest

from fswgen.model import SymbolicModel, derive_model
from fswgen.robot import Robot, bundled_robot_names, bundled_robot_path, load_robot

ROBOTS = ("kr500_2mt", "puma560", "scara_rrpr")


@pytest.fixture(scope="session")
def robots() -> dict[str, Robot]:
    return {name: load_robot(bundled_robot_path(name)) for name in bundled_robot_names()}


@pytest.fixture(scope="session")
def models(robots) -> dict[str, SymbolicModel]:
    """The derived models of the bundled robots (a few seconds each, once per session)."""
    return {name: derive_model(robots[name]) for name in ROBOTS}


@pytest.fixture(scope="session")
def kr500(robots) -> Robot:
    return robots["kr500_2mt"]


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


def import_file(path, name: str):
    """Import a generated module under its own file name (numba's cache keys on it)."""
    import importlib.util
    import sys

    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def kr500_exact_numba(models, tmp_path_factory):
    """The emitted numba module of the exact KR500 model (M, H, JtF, …): what the simulator runs."""
    from fswgen.emit.program import emit_model, numba_file

    model = models["kr500_2mt"]
    folder = tmp_path_factory.mktemp("exact_numba")
    (text,) = numba_file(model, None, emit_model(model, None)).values()
    path = folder / "kr500_2mt_exact_model.py"
    path.write_text(text)
    return import_file(path, "kr500_2mt_exact_model")
