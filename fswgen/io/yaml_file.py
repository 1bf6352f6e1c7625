"""The one YAML loader of every fswgen input file (robot, budget, process files).

Safe loading, with two departures from PyYAML's defaults: a mapping key written twice is an error
(PyYAML silently keeps the last value), and a YAML 1.1 number without a dot before its exponent
(``2.3e6``, which PyYAML reads as a string) is read as a number by :func:`as_number`.
"""

from __future__ import annotations

from typing import Any

import yaml

from fswgen.errors import FswgenError
from fswgen.io.files import read_text


class YamlError(FswgenError):
    """A YAML text that does not parse: ``line`` (1-based, None when unknown) and ``problem``."""

    def __init__(self, line: int | None, problem: str) -> None:
        self.line, self.problem = line, problem
        super().__init__(problem if line is None else f"line {line}: {problem}")


class _UniqueKeyLoader(yaml.SafeLoader):
    """A safe YAML loader that refuses duplicate mapping keys."""


def _construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode, deep: bool = False):
    loader.flatten_mapping(node)
    seen: dict[Any, int] = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None,
                None,
                f"duplicate key {key!r} (first at line {seen[key] + 1})",
                key_node.start_mark,
            )
        seen[key] = key_node.start_mark.line
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def parse_yaml(text: str) -> Any:
    """The data of a YAML text; :class:`YamlError` with the line when it does not parse."""
    try:
        return yaml.load(text, Loader=_UniqueKeyLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        problem = exc.problem or exc.context or "invalid YAML"
        raise YamlError(None if mark is None else mark.line + 1, f"YAML syntax error: {problem}") from None
    except yaml.YAMLError as exc:
        raise YamlError(None, f"YAML error: {exc}") from None


def read_yaml(path, what: str) -> Any:
    """The data of the YAML file ``path`` (``what`` names the kind of file in the messages):
    one-line errors naming the file for a missing, unreadable, non-UTF-8, invalid or empty file."""
    shown = str(path)
    text = read_text(path, what)
    try:
        data = parse_yaml(text)
    except YamlError as exc:
        raise FswgenError(f"{shown}: {exc}") from None
    if data is None:
        raise FswgenError(f"{shown}: empty {what}")
    return data


def as_number(value: Any) -> Any:
    """``value``, or the float a YAML 1.1 string such as ``'2.3e6'`` stands for; other strings unchanged."""
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value
