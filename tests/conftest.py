"""Shared fixtures: the bundled robots and their Pinocchio references."""

from __future__ import annotations

import pytest
from support import ROBOTS

from fswgen.dynamics.model import SymbolicModel, derive_model
from fswgen.robot.description import Robot
from fswgen.robot.robot_file import bundled_robot_names, bundled_robot_path, load_robot

CELL_FIXTURES = {"cell_dir", "kr500_cell", "kr500_simplified_cell", "cell_plant"}
"""Tests that use these compile (once per run) and run the simulated cell: they are marked slow."""


@pytest.fixture(scope="session", autouse=True)
def model_cache(tmp_path_factory):
    """The user model cache of the commands (FSWGEN_CACHE) in the session's temporary folder:
    nothing is read from or written to the real ~/.cache by the tests."""
    import os

    folder = tmp_path_factory.mktemp("fswgen-cache")
    previous = os.environ.get("FSWGEN_CACHE")
    os.environ["FSWGEN_CACHE"] = str(folder)
    yield folder
    if previous is None:
        del os.environ["FSWGEN_CACHE"]
    else:
        os.environ["FSWGEN_CACHE"] = previous


@pytest.fixture(autouse=True)
def checked_figures(monkeypatch):
    """Every figure a test makes through ``fswgen.plots`` is checked (tests/figure_checks.py)
    before it becomes a PNG: no clipped labels, units on every axis."""
    from figure_checks import figure_problems

    from fswgen import plots

    original = plots.png_bytes

    def checked(fig):
        problems = figure_problems(fig)
        assert not problems, "; ".join(problems)
        return original(fig)

    monkeypatch.setattr(plots, "png_bytes", checked)


@pytest.hookimpl(tryfirst=True)  # before -m selects on the markers
def pytest_collection_modifyitems(items):
    for item in items:
        if CELL_FIXTURES & set(getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.slow)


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


@pytest.fixture(scope="session")
def bare_kr500_model(robots) -> SymbolicModel:
    """The KR500 without its FSW spindle (kr500_2mt_bare.yaml), for the figures published for the
    arm alone (the source's gravity torques, the thesis' simplification counts)."""
    return derive_model(robots["kr500_2mt_bare"])


@pytest.fixture(scope="session")
def cell_dir(tmp_path_factory):
    """One folder for the compiled cell modules of the session, shared by the xdist workers: numba
    compiles each module once and the other worker loads it from numba's cache (the module files
    are written atomically with the same text, numba's cache files by rename)."""
    import os

    if os.environ.get("PYTEST_XDIST_WORKER"):
        folder = tmp_path_factory.getbasetemp().parent / "cells"
        folder.mkdir(exist_ok=True)
        return folder
    return tmp_path_factory.mktemp("cells")


@pytest.fixture(scope="session")
def kr500_simplification(models):
    from fswgen.simplify.steps import default_simplification

    return default_simplification(models["kr500_2mt"])  # the one the simulated cell's observer runs on


@pytest.fixture(scope="session")
def kr500_cell(models, cell_dir):
    """The KR500's cell module without simplification: the emitted numba exact model (M, H, JtF,
    Textra, the observer on M, H) and the simulation kernel, what ``fswgen simulate`` runs."""
    from fswgen.sim.cell import load_cell

    return load_cell(models["kr500_2mt"], None, cell_dir, "kr500_2mt_cell")


@pytest.fixture(scope="session")
def kr500_simplified_cell(models, cell_dir, kr500_simplification):
    """The cell module with the default simplification (kt 5 %, kp 1 %): its observer runs on Ms, Hs."""
    from fswgen.sim.cell import load_cell

    return load_cell(models["kr500_2mt"], kr500_simplification, cell_dir, "kr500_2mt_cell_simplified")
