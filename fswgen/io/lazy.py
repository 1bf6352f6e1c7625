"""Re-exports imported on first use (PEP 562), so that ``fswgen --help`` loads no sympy or numpy."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any


def lazy_exports(package: str, sources: dict[str, str], namespace: dict[str, Any]) -> Callable[[str], Any]:
    """The ``__getattr__`` of ``package``: ``sources`` maps each exported name to the module that
    defines it (``"module:attribute"`` when the attribute has another name there); a name is
    imported when first used, then kept in ``namespace`` (the package's globals)."""

    def attribute_of_package(name: str) -> Any:
        if name not in sources:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module, _, attribute = sources[name].partition(":")
        value = getattr(importlib.import_module(module), attribute or name)
        namespace[name] = value
        return value

    return attribute_of_package
