"""RMS error budgets for CI: ``fswgen check --budget BUDGET.yaml``.

Format (fractions, 0.05 = 5 %)::

    global: {M: 0.05, H: 0.05, T: 0.05}
    components: {M41: 0.15, H2: 0.1}
    trajectories: {path/to/linear.csv: {global: {T: 0.03}, components: {T1: 0.05}}}
    settings: {kt: 0.05, kp: 0.01, kw: 0.0, norm: max, form: auto}     # optional

Every budget is listed with its figure; exit 1 when any is violated, 0 when none, 2 on bad input.
Trajectory paths are relative to the budget file's folder; the errors along them are extra
evaluations of the simplification (its box stays that of the command line). M is symmetric, so a
component of its upper triangle (M14) stands for the lower one (M41).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fswgen.errors import FswgenError
from fswgen.io.yaml_file import as_number, read_yaml
from fswgen.robot.expressions import closest
from fswgen.simplify.accuracy import ErrorReport

GLOBAL_KEYS = ("M", "H", "T")
SETTING_KEYS = ("kt", "kp", "kw", "norm", "form")


@dataclass(frozen=True)
class Budget:
    path: str
    global_limits: dict[str, float] = field(default_factory=dict)
    components: dict[str, float] = field(default_factory=dict)
    trajectories: dict[str, dict[str, dict[str, float]]] = field(default_factory=dict)
    settings: dict[str, Any] = field(default_factory=dict)
    trajectory_paths: dict[str, Path] = field(default_factory=dict)  # name as written -> file


@dataclass(frozen=True)
class BudgetCheck:
    """One budget and its figure."""

    where: str
    value: float  # the RMS error, a fraction
    limit: float

    @property
    def holds(self) -> bool:
        return self.value <= self.limit

    def line(self) -> str:
        sign = "<=" if self.holds else ">"
        return f"{self.where}: RMS error {100 * self.value:.4g} % {sign} budget {100 * self.limit:.4g} %"


def _fail(path: str, where: str, what: str) -> FswgenError:
    return FswgenError(f"{path}: {where}: {what}")


def _limit(path: str, where: str, value: Any) -> float:
    value = as_number(value)
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value) or value < 0:
        raise _fail(path, where, f"expected a non-negative number (a fraction: 0.05 = 5 %), got {value!r}")
    if value > 1:
        raise _fail(path, where, f"{value!r} is more than 100 %: budgets are fractions (0.05 = 5 %), not percent")
    return float(value)


def _mapping(path: str, where: str, value: Any) -> dict:
    if not isinstance(value, dict):
        raise _fail(path, where, "expected a mapping")
    return value


def _symmetric(key: str) -> str:
    """M_ij of the upper triangle as M_ji (M is symmetric; the model names the lower triangle)."""
    m = re.fullmatch(r"M(\d)(\d)", key)
    return f"M{m.group(2)}{m.group(1)}" if m and m.group(1) < m.group(2) else key


def _limits(path: str, where: str, raw: Any, valid: list[str]) -> dict[str, float]:
    out = {}
    for raw_key, value in _mapping(path, where, raw).items():
        key = _symmetric(str(raw_key))
        if str(key) not in valid:
            raise _fail(
                path,
                f"{where}.{key}",
                f"unknown {'quantity' if where.endswith('global') else 'component'} '{key}'{closest(str(key), valid)}",
            )
        out[str(key)] = _limit(path, f"{where}.{raw_key}", value)
    return out


def load_budget(path: str | Path, component_names: list[str]) -> Budget:
    shown = str(path)
    data = read_yaml(path, "budget file")
    data = _mapping(shown, "top level", data)
    valid_top = ["global", "components", "trajectories", "settings"]
    for key in data:
        if key not in valid_top:
            raise _fail(shown, str(key), f"unknown key '{key}'{closest(str(key), valid_top)}")
    globals_ = _limits(shown, "global", data.get("global", {}), list(GLOBAL_KEYS))
    components = _limits(shown, "components", data.get("components", {}), component_names)
    trajectories = {}
    for name, entry in _mapping(shown, "trajectories", data.get("trajectories", {})).items():
        where = f"trajectories.{name}"
        entry = _mapping(shown, where, entry)
        for key in entry:
            if key not in ("global", "components"):
                raise _fail(
                    shown, f"{where}.{key}", f"unknown key '{key}'{closest(str(key), ['global', 'components'])}"
                )
        trajectories[str(name)] = {
            "global": _limits(shown, f"{where}.global", entry.get("global", {}), list(GLOBAL_KEYS)),
            "components": _limits(shown, f"{where}.components", entry.get("components", {}), component_names),
        }
    settings = {}
    for key, value in _mapping(shown, "settings", data.get("settings", {})).items():
        if key not in SETTING_KEYS:
            raise _fail(shown, f"settings.{key}", f"unknown setting '{key}'{closest(str(key), list(SETTING_KEYS))}")
        if key == "norm":
            if value not in ("max", "sum", "rms"):
                raise _fail(shown, "settings.norm", f"must be max, sum or rms, got {value!r}")
            settings[key] = value
        elif key == "form":
            if value not in ("auto", "harmonic"):
                raise _fail(shown, "settings.form", f"must be auto or harmonic, got {value!r}")
            settings[key] = value
        else:
            settings[key] = _limit(shown, f"settings.{key}", value)
    folder = Path(path).parent
    paths = {name: folder / name for name in trajectories}
    return Budget(shown, globals_, components, trajectories, settings, paths)


def check_budget(budget: Budget, errors: ErrorReport, trajectories: dict[str, ErrorReport]) -> list[BudgetCheck]:
    """Every budget with its figure: the global and per-component RMS errors on the random states,
    and along each trajectory of the budget (``trajectories``: by the budget's name for it)."""
    out = [BudgetCheck(f"global {key}", errors.global_rms[key], limit) for key, limit in budget.global_limits.items()]
    out += [BudgetCheck(key, errors.component_rms[key], limit) for key, limit in budget.components.items()]
    for name, entry in budget.trajectories.items():
        report = trajectories[name]
        out += [BudgetCheck(f"{name}: global {k}", report.global_rms[k], v) for k, v in entry["global"].items()]
        out += [BudgetCheck(f"{name}: {k}", report.component_rms[k], v) for k, v in entry["components"].items()]
    return out
