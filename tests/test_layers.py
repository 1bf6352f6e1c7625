"""The package's layer rule (docs/developing.md), checked on every import of every module:
io, errors <- robot <- kinematics <- dynamics <- simplify <- emit <- observer <- fsw <- sim <- identify <- force
<- plots <- cli <- __main__; no module imports another module's _private names."""

from __future__ import annotations

import ast
from pathlib import Path

import fswgen

PACKAGE = Path(fswgen.__file__).parent
ORDER = [
    ("io", "errors"),
    ("robot",),
    ("kinematics",),
    ("dynamics",),
    ("simplify",),
    ("emit",),
    ("observer",),
    ("fsw",),
    ("sim",),
    ("identify",),
    ("force",),
    ("plots",),
    ("cli",),
    ("__main__",),  # python -m fswgen: the command line
]
LAYER = {name: level for level, names in enumerate(ORDER) for name in names}


def _layer_of(module: str) -> int | None:
    """The layer of a module path ``fswgen.x.y``; None for the package's own ``__init__``."""
    parts = module.split(".")
    if parts[0] != "fswgen":
        raise ValueError(module)
    return LAYER[parts[1]] if len(parts) > 1 else None


def _imports(path: Path):
    """(line, imported module, imported names) of every import statement, nested ones included."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("fswgen"):
            yield node.lineno, node.module, [a.name for a in node.names]
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("fswgen"):
                    yield node.lineno, alias.name, []


def _modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        relative = path.relative_to(PACKAGE.parent).with_suffix("")
        parts = list(relative.parts)
        if parts[-1] == "__init__":
            parts.pop()
        yield path, ".".join(parts)


def test_every_top_level_module_has_a_layer():
    tops = {p.stem for p in PACKAGE.glob("*.py")} | {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").exists()}
    assert tops - {"__init__"} == set(LAYER)


def test_no_module_imports_a_higher_layer():
    broken = []
    for path, module in _modules():
        own = _layer_of(module)
        if own is None:  # fswgen/__init__.py: the public API, above every stage but the CLI
            own = LAYER["plots"]
        for line, target, _ in _imports(path):
            theirs = _layer_of(target)
            if theirs is not None and theirs > own:
                broken.append(f"{path.relative_to(PACKAGE.parent)}:{line}: {module} imports {target}")
    assert not broken, "\n".join(broken)


def test_no_module_imports_private_names_of_another():
    broken = []
    for path, module in _modules():
        for line, target, names in _imports(path):
            private = [n for n in names if n.startswith("_") and not n.startswith("__")]
            if private and target != module:
                broken.append(f"{path.relative_to(PACKAGE.parent)}:{line}: {', '.join(private)} from {target}")
    assert not broken, "\n".join(broken)


def test_the_rule_catches_an_upward_import(tmp_path):
    """The checker itself: an import of fswgen.cli from a dynamics module is reported."""
    fake = tmp_path / "bad.py"
    fake.write_text("def f():\n    from fswgen.cli.options import table\n")
    ((line, target, _),) = list(_imports(fake))
    assert line == 2 and _layer_of(target) > LAYER["dynamics"]


def test_the_command_line_starts_without_the_heavy_libraries():
    """``fswgen --help`` imports the CLI only: no sympy, numpy, scipy, numba, matplotlib or control
    (they are imported by the commands that use them; make bench times the start-up)."""
    import subprocess
    import sys

    heavy = ("sympy", "numpy", "scipy", "numba", "matplotlib", "control")
    code = f"import sys, fswgen.cli; print(','.join(m for m in {heavy!r} if m in sys.modules))"
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert loaded == ""
