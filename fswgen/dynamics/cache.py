"""The derivation cache: ``model.json`` (and the compiled cell modules) in the model folder.

The folder is ``--model-dir`` when given, else one per robot file in the user's cache:
``$FSWGEN_CACHE``, or ``$XDG_CACHE_HOME/fswgen``, or ``~/.cache/fswgen``, then
``<robot name>-<first 12 hex digits of the robot file's sha256>``. A cached model is reused only
when it was made from a robot file with the same sha256 by the same model revision
(:data:`fswgen.dynamics.model.MODEL_REVISION`).
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path

from fswgen.dynamics.model import MAX_TERMS, MODEL_REVISION, SymbolicModel, derive_model
from fswgen.dynamics.model_json import FORMAT, model_from_json, model_to_json
from fswgen.errors import FswgenError
from fswgen.io.files import atomic_write_text, dump_json
from fswgen.robot.description import Robot


def default_model_dir(robot: Robot) -> Path:
    """The robot file's folder in the user's cache (see the module docstring)."""
    root = os.environ.get("FSWGEN_CACHE")
    if not root:
        base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
        root = str(Path(base) / "fswgen")
    return Path(root) / f"{robot.name}-{robot.sha256[:12]}"


def model_dir_for(robot: Robot, model_dir: Path | None) -> Path:
    """``model_dir``, or the robot file's folder in the user's cache."""
    return Path(model_dir) if model_dir is not None else default_model_dir(robot)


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


def model_for(
    robot: Robot,
    model_dir: Path | None = None,
    force: bool = False,
    progress: Callable[[str], None] | None = None,
    max_terms: int = MAX_TERMS,
    steps=None,
) -> tuple[SymbolicModel, bool, Path]:
    """(model, from_cache, path of model.json) in ``model_dir`` (default: the user's cache): read
    the cache or derive and write it; ``progress(message)`` before a derivation and at each of its
    stages; ``max_terms``, ``steps``: see :func:`fswgen.dynamics.model.derive_model`."""
    path = model_dir_for(robot, model_dir) / "model.json"
    if not force:
        cached = load_cached_model(robot, path)
        if cached is not None:
            return cached, True, path
    try:  # a folder it cannot write is found before the derivation, not after
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise FswgenError(f"{path}: cannot write: {exc.strerror}") from None
    if progress is not None:
        progress(f"deriving the symbolic model of {robot.name} (no current model.json in {path.parent})")
    model = derive_model(robot, progress, max_terms, steps)
    atomic_write_text(path, dump_json(model_to_json(model)))
    return model, False, path
