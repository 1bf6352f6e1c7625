"""The README and the docs against the code: the command table lists exactly the CLI's commands,
the Python example runs and prints what the README says, every relative link resolves, and
nothing points outside the repository."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from fswgen.cli import cli

REPO = Path(__file__).resolve().parents[1]
README = (REPO / "README.md").read_text(encoding="utf-8")
PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]


def _section(text: str, title: str) -> str:
    start = text.index(f"\n## {title}\n")
    end = text.find("\n## ", start + 1)
    return text[start : end if end > 0 else None]


def test_the_command_table_lists_exactly_the_cli_commands():
    rows = [line for line in _section(README, "Commands").splitlines() if line.startswith("| `")]
    listed = [re.match(r"\| `([a-z-]+)` \|", row).group(1) for row in rows]
    assert sorted(listed) == sorted(cli.commands)
    assert len(listed) == len(set(listed))


def test_the_command_table_renders_as_one_table():
    """A blank line inside a Markdown table ends it: every row must follow the header directly."""
    lines = _section(README, "Commands").splitlines()
    header = lines.index("| command | what it does |")
    rows = [i for i, line in enumerate(lines) if line.startswith("| `")]
    assert rows == list(range(header + 2, header + 2 + len(rows)))


def test_no_file_of_the_repository_points_outside_it():
    """A user's clone has only the repository: no reference to the developers' shared folders."""
    import subprocess

    files = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True).stdout.split()
    offenders = []
    for name in files:
        path = REPO / name
        if name == "tests/test_readme.py" or path.suffix not in {".py", ".md", ".yaml", ".tmpl", ".toml", ""}:
            continue
        if path.is_file() and ("../shared" in path.read_text(encoding="utf-8", errors="replace")):
            offenders.append(name)
    assert not offenders


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_links_resolve_inside_the_repository(page):
    text = page.read_text(encoding="utf-8")
    assert "../shared" not in text and ".library" not in text
    for target in re.findall(r"\]\(([\w./-]+\.(?:md|png|csv|yaml|json|py|c|h))\)", text):
        assert (page.parent / target).resolve().exists(), f"{page.name}: broken link {target}"
        assert REPO in (page.parent / target).resolve().parents, f"{page.name}: {target} is outside the repository"


@pytest.mark.slow
def test_the_python_example_runs_and_gives_the_published_errors():
    block = re.search(r"```python\n(.*?)```", _section(README, "How it works"), re.S).group(1)
    scope: dict = {}
    exec(compile(block, "README.md", "exec"), scope)
    rms = scope["analysis"].errors.global_rms
    printed = re.search(r"\{'M': ([0-9.]+)…, 'H': ([0-9.]+)…, 'T': ([0-9.]+)…\}", block).groups()
    for key, shown in zip("MHT", printed, strict=True):
        assert f"{rms[key]:.8f}".startswith(shown), (key, rms[key], shown)
    table = _section(README, "Results on the bundled KR500")
    assert f"| {100 * rms['M']:.2f} % |" in table and f"| {100 * rms['H']:.2f} % |" in table
    assert {"kr500_2mt_model.c", "kr500_2mt_model.h", "kr500_2mt_model.py"} == set(scope["files"])
