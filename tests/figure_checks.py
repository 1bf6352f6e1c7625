"""What every figure fswgen draws must satisfy, checked on each one the tests make (conftest wraps
``fswgen.plots.png_bytes``): no text clipped by the figure's edge, a label with a unit on every
axis that shows tick labels."""

from __future__ import annotations

import re

UNIT = re.compile(r"\[[^\]]+\]")
"""A unit in a label, in brackets: [mm], [rad/s], [%], [-] for a ratio, [count] for a count."""


def figure_problems(fig) -> list[str]:
    """Each way ``fig`` breaks the rules, in words (empty when it is fine)."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    drawn, page = fig.get_tightbbox(renderer), fig.bbox_inches  # what is drawn, and the page (inches)
    tolerance = 1.0 / fig.dpi  # one pixel
    problems = []
    if (
        drawn.x0 < page.x0 - tolerance
        or drawn.y0 < page.y0 - tolerance
        or drawn.x1 > page.x1 + tolerance
        or drawn.y1 > page.y1 + tolerance
    ):
        problems.append(f"something is clipped by the figure edge (drawn {drawn.bounds}, page {page.bounds})")
    for ax in fig.axes:
        if not ax.get_visible() or not ax.axison:
            continue
        for axis, label in (("x", ax.get_xlabel()), ("y", ax.get_ylabel())):
            ticks = getattr(ax, f"get_{axis}ticklabels")()
            if not any(t.get_text() for t in ticks):
                continue  # a shared axis whose labels show on another panel
            if not label.strip():
                problems.append(f"an {axis} axis without a label (title {ax.get_title()!r})")
            elif not UNIT.search(label):
                problems.append(f"the {axis} label {label!r} has no unit")
    return problems
