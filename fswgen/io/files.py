"""Atomic writes and deterministic JSON.

Stages compute in memory; the CLI and the pipelines write through these, so that a file is either
whole or absent.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from fswgen.errors import FswgenError
from fswgen.io.json_text import sorted_json_text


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
    """Deterministic JSON text (sorted keys, fixed indentation, trailing newline): the bytes of
    ``json.dumps(data, indent=1, sort_keys=True, ensure_ascii=False)``, built faster."""
    return sorted_json_text(data, indent=1) + "\n"


def read_text(path: str | Path, what: str, encoding: str = "utf-8") -> str:
    """The text of the file ``path`` (``what`` names its kind in the messages), with one-line errors
    for a missing file, a folder, an unreadable file and bytes that are not ``encoding``."""
    shown = str(path)
    try:
        raw = Path(path).read_bytes()
    except FileNotFoundError:
        raise FswgenError(f"{shown}: no such file") from None
    except IsADirectoryError:
        raise FswgenError(f"{shown}: is a directory, not a {what}") from None
    except OSError as exc:
        raise FswgenError(f"{shown}: cannot read: {exc.strerror}") from None
    try:
        return raw.decode(encoding)
    except UnicodeDecodeError as exc:
        raise FswgenError(f"{shown}: not UTF-8 text (byte {exc.start})") from None
