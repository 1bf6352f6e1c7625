"""The library API of ``fswgen/__init__.py``: its example runs, and every name it exports exists."""

from __future__ import annotations

import doctest

import fswgen


def test_the_package_docstring_example_runs(tmp_path, monkeypatch):
    import contextlib
    import io

    monkeypatch.chdir(tmp_path)
    report = io.StringIO()
    with contextlib.redirect_stdout(report):
        result = doctest.testmod(fswgen, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 5 and result.failed == 0, report.getvalue()


def test_every_exported_name_is_defined():
    assert all(hasattr(fswgen, name) for name in fswgen.__all__)
    assert fswgen.__version__ == __import__("importlib.metadata").metadata.version("fswgen")


def test_simplify_model_survives_the_import_of_the_simplify_package():
    """``fswgen.simplify`` is the package; the API's function is ``simplify_model``."""
    import fswgen.simplify.steps

    assert fswgen.simplify_model is fswgen.simplify.steps.simplify
