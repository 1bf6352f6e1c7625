"""xacro files for ``import urdf``: expanded by ROS's own xacro (PyPI ``xacro``), no ROS needed.

Vendors' robot descriptions (ROS-Industrial's, Universal Robots') are xacro macros that include
each other by ``$(find PACKAGE)``. Without ROS, a package is found as a folder whose
``package.xml`` gives that name: the file's own package and the packages beside it (its
workspace), then each ``--package-dir`` folder and the folders below it (three levels, in sorted
order); then ROS's own package index, where ROS is installed. ``<xacro:arg>`` values come from
``--xacro-arg NAME:=VALUE``, as on xacro's command line.
"""

from __future__ import annotations

import contextlib
import io
import re
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Sequence
from pathlib import Path

from fswgen.errors import FswgenError

_COMMENT = re.compile(r"<!--.*?-->", re.DOTALL)
SEARCH_DEPTH = 3
"""Folder levels below a ``--package-dir`` searched for a package."""


def is_xacro(text: str) -> bool:
    """A xacro file is one with ``<xacro:`` elements or ``${…}``, ``$(…)`` substitutions outside
    comments (xacro's own output keeps the namespace and commented-out macros, and is a URDF)."""
    live = _COMMENT.sub("", text)
    return "<xacro:" in live or "${" in live or "$(" in live


def _package_name(folder: Path) -> str | None:
    """The ``<name>`` of ``folder/package.xml``, if it has one."""
    manifest = folder / "package.xml"
    if not manifest.is_file():
        return None
    try:
        name = ET.parse(manifest).getroot().findtext("name")
    except ET.ParseError:
        return None
    return name.strip() if name else None


def _below(root: Path, depth: int) -> Iterator[Path]:
    """``root`` and its folders down to ``depth`` levels, in sorted order (deterministic)."""
    yield root
    if depth == 0:
        return
    try:
        children = sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith("."))
    except OSError:
        return
    for child in children:
        yield from _below(child, depth - 1)


def find_package(name: str, source: Path, package_dirs: Sequence[Path]) -> Path | None:
    """The folder of ROS package ``name``: the source file's own package or one beside it, then
    one in (or below) a ``package_dirs`` folder."""
    own = [p for p in Path(source).resolve().parents if _package_name(p) is not None]
    for folder in own:
        if _package_name(folder) == name:
            return folder
    roots = [(folder.parent, 2) for folder in own] + [(Path(d), SEARCH_DEPTH) for d in package_dirs]
    for root, depth in roots:
        for folder in _below(root, depth):
            if _package_name(folder) == name:
                return folder
    return None


@contextlib.contextmanager
def _finding_packages(source: Path, package_dirs: Sequence[Path]) -> Iterator[None]:
    """xacro's ``$(find PKG)`` (and ``find()`` in expressions) by :func:`find_package` while the
    file is expanded, then by xacro's own lookup, which needs ROS's package index."""
    import xacro.substitution_args as substitution

    saved = substitution._eval_find, substitution._eval_dict["find"]

    def find(name: str) -> str:
        folder = find_package(name, source, package_dirs)
        if folder is not None:
            return str(folder)
        try:  # a ROS installation's package index, where there is one
            return str(saved[0](name))
        except Exception:
            raise FswgenError(f"{source}: $(find {name}): no package '{name}' found (give --package-dir DIR)") from None

    substitution._eval_find = substitution._eval_dict["find"] = find
    try:
        yield
    finally:
        substitution._eval_find, substitution._eval_dict["find"] = saved


def expand_xacro(path: Path, arguments: dict[str, str], package_dirs: Sequence[Path]) -> tuple[str, list[str]]:
    """(URDF text, xacro's warnings) of the xacro file at ``path`` with ``arguments`` for its
    ``<xacro:arg>``; a one-line error naming the file for anything xacro refuses."""
    import xacro

    messages = io.StringIO()
    try:
        with _finding_packages(path, package_dirs), contextlib.redirect_stderr(messages):
            document = xacro.process_file(str(path), mappings=dict(arguments))
    except FswgenError:
        raise
    except Exception as exc:  # xacro's own errors: undefined arguments, macros, properties, XML
        text = " ".join(str(exc).split()) or type(exc).__name__
        undefined = re.fullmatch(r"Undefined substitution argument (\S+)", text)
        if undefined:
            text = f"undefined argument {undefined[1]} (give --xacro-arg {undefined[1]}:=VALUE)"
        raise FswgenError(f"{path}: xacro: {text}") from None
    warnings = [f"{path.name}: xacro: {line.strip()}" for line in messages.getvalue().splitlines() if line.strip()]
    return document.toxml(), warnings


def xacro_arguments(texts: Sequence[str]) -> dict[str, str]:
    """{name: value} of ``NAME:=VALUE`` texts (xacro's command-line form)."""
    out = {}
    for text in texts:
        name, sep, value = text.partition(":=")
        if not sep or not name.strip():
            raise FswgenError(f"--xacro-arg: '{text}' is not NAME:=VALUE")
        out[name.strip()] = value
    return out
