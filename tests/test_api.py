"""The library API of ``fswgen/__init__.py``: its example runs, and every name it exports exists."""

from __future__ import annotations

import doctest

import fswgen


def test_the_package_docstring_example_runs():
    result = doctest.testmod(fswgen, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 5 and result.failed == 0


def test_every_exported_name_is_defined():
    assert all(hasattr(fswgen, name) for name in fswgen.__all__)
    assert fswgen.__version__ == __import__("importlib.metadata").metadata.version("fswgen")
