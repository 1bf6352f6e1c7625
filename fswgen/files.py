"""The CLI's file layer: atomic writes and the derivation cache in ``generated/<robot>/``.

Stages never touch files; the CLI calls these. A cached output is reused only when it was made
by the same generator version from a robot file with the same sha256.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

from fswgen import __version__
from fswgen.errors import FswgenError
from fswgen.model import FORMAT, SymbolicModel, derive_model, model_from_json, model_to_json
from fswgen.robot import Robot


def atomic_write_text(path: Path, text: str) -> None:
    """Write to a temporary file in the same folder, then rename: never a half-written file."""
    atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write to a temporary file in the same folder, then rename: never a half-written file."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    except OSError as exc:
        raise FswgenError(f"{path}: cannot write: {exc.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp creates 0600; give the file the usual mode
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise FswgenError(f"{path}: cannot write: {exc.strerror}") from None


def dump_json(data: dict) -> str:
    """Deterministic JSON text (sorted keys, fixed indentation, trailing newline)."""
    return json.dumps(data, indent=1, sort_keys=True, ensure_ascii=False) + "\n"


def output_dir(robot: Robot, out: Path | None) -> Path:
    return Path(out) if out is not None else Path("generated") / robot.name


def load_cached_model(robot: Robot, path: Path) -> SymbolicModel | None:
    """The model in ``path`` if it matches the robot file and this generator, else None."""
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if (
        not isinstance(data, dict)
        or data.get("format") != FORMAT
        or data.get("generator") != f"fswgen {__version__}"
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
