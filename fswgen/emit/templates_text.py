"""The fixed text of every emitted file: ``templates/*.tmpl`` (``string.Template``, ``$name`` fields)."""

from __future__ import annotations

from importlib import resources
from string import Template


def template(name: str) -> Template:
    """The template ``templates/<name>`` shipped with the package."""
    return Template(resources.files("fswgen.emit").joinpath("templates", name).read_text(encoding="utf-8"))
