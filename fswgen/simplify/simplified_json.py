"""``simplified.json``: the simplified model in the model.json format plus the settings, the box,
the kw removals and the negligible parameters; written by ``fswgen simplify``, read back by
``fswgen emit --from``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from fswgen.dynamics.model import SymbolicModel
from fswgen.dynamics.model_json import FORMAT, model_from_json, model_to_json
from fswgen.dynamics.recursive_graph import recursive_function
from fswgen.errors import FswgenError
from fswgen.robot.description import Robot
from fswgen.simplify.box import Box
from fswgen.simplify.recursive_form import KEYS, PrunedGraph
from fswgen.simplify.steps import Settings, Simplification


def simplified_json(result: Simplification) -> dict:
    """``simplified.json``: the simplified model in the model.json format plus the settings."""
    doc = model_to_json(result.simplified)
    for name, comp in doc["components"].items():
        s = result.steps.get(name)
        if s is not None:
            comp["counts"] = {
                "symbolic": s.symbolic,
                "compressed": s.compressed,
                "pruned": s.pruned,
                "simplified": s.simplified,
            }
        else:
            comp["counts"] = {"simplified": result.simplified.components[name].compressed}
    doc["settings"] = {**result.settings.to_json(), "box": result.box.to_json(), "box_source": result.box.source}
    doc["kw_removed"] = {f"W{k + 1}": [f"M{k + 1}{i + 1}" for i in cols] for k, cols in result.kw_removed.items()}
    doc["negligible_parameters"] = list(result.negligible)
    doc["recursive_forms"] = {key: graph.to_json() for key, graph in result.recursive.items()}
    return doc


def read_simplified(path: Path, robot: Robot) -> dict:
    """The data of a ``simplified.json`` made from ``robot``'s file, checked before any work."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise FswgenError(f"{path}: no such file") from None
    except (OSError, ValueError) as exc:
        raise FswgenError(f"{path}: not a readable JSON file ({exc})") from None
    if not isinstance(data, dict) or "settings" not in data or data.get("format") != FORMAT:
        raise FswgenError(f"{path}: not a simplified model (fswgen simplify writes simplified.json)")
    if data.get("robot", {}).get("sha256") != robot.sha256:
        raise FswgenError(f"{path}: robot.sha256: made from another robot file than {robot.source}")
    return data


def simplification_from(data: dict, model: SymbolicModel, path: Path) -> Simplification:
    """The :class:`Simplification` of the data of :func:`read_simplified`, on the exact ``model``."""
    try:
        simplified = model_from_json(data, model.robot)
        st = data["settings"]
        settings = Settings(
            float(st["kt"]), float(st["kp"]), float(st["kw"]), str(st["norm"]), str(st.get("form", "harmonic"))
        )
        q, qd, qdd = (np.array(st["box"][k], dtype=float) for k in ("q", "qd", "qdd"))
        box = Box(q, qd, qdd, st.get("box_source", "file"))
        kw_removed = {int(k[1:]) - 1: tuple(int(m[2:]) - 1 for m in v) for k, v in data.get("kw_removed", {}).items()}
        recursive = {
            key: PrunedGraph(key, int(g["ops"]), tuple((int(i), float(c)) for i, c in g["fixed"]))
            for key, g in data.get("recursive_forms", {}).items()
        }
    except (KeyError, ValueError, TypeError) as exc:
        raise FswgenError(f"{path}: malformed simplified model ({exc})") from None
    for key, graph in recursive.items():
        ops = len(recursive_function(model, key).ops) if key in KEYS else -1
        if graph.ops != ops:
            raise FswgenError(
                f"{path}: recursive_forms.{key}: made on another graph ({graph.ops} ops, this fswgen's has {ops}); "
                "run fswgen simplify again"
            )
    return Simplification(
        model, simplified, settings, box, {}, tuple(data.get("negligible_parameters", [])), (), kw_removed, recursive
    )


def load_simplification(path: Path, model: SymbolicModel) -> Simplification:
    """Read a ``simplified.json`` made from the same robot file as ``model`` (one-line errors)."""
    return simplification_from(read_simplified(path, model.robot), model, path)
