"""The derivation cache: ``model.json`` in the model folder, reused only when it matches.

A cached model is reused only when it was made from a robot file with the same sha256 by the same
model revision (:data:`fswgen.dynamics.model.MODEL_REVISION`).
"""

from __future__ import annotations

import json
from pathlib import Path

from fswgen.dynamics.model import MODEL_REVISION, SymbolicModel, derive_model
from fswgen.dynamics.model_json import FORMAT, model_from_json, model_to_json
from fswgen.io.files import atomic_write_text, dump_json, output_dir
from fswgen.robot.description import Robot


def load_cached_model(robot: Robot, path: Path) -> SymbolicModel | None:
    """The model in ``path`` if it matches the robot file and :data:`MODEL_REVISION`, else None."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if (
        not isinstance(data, dict)
        or data.get("format") != FORMAT
        or data.get("model_revision") != MODEL_REVISION
        or data.get("robot", {}).get("sha256") != robot.sha256
        or data.get("robot", {}).get("name") != robot.name
    ):
        return None
    try:
        return model_from_json(data, robot)
    except (KeyError, ValueError, TypeError):
        return None


def model_for(robot: Robot, out: Path | None = None, force: bool = False) -> tuple[SymbolicModel, bool, Path]:
    """(model, from_cache, path of model.json): read the cache or derive and write it."""
    path = output_dir(robot, out) / "model.json"
    if not force:
        cached = load_cached_model(robot, path)
        if cached is not None:
            return cached, True, path
    model = derive_model(robot)
    atomic_write_text(path, dump_json(model_to_json(model)))
    return model, False, path
