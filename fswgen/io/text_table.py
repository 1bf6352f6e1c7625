"""Plain-text tables for the console and the reports: left-aligned columns, a dashed rule."""

from __future__ import annotations


def text_table(headers: list[str], rows: list[list[str]]) -> list[str]:
    """The lines of a table: the header, a rule of dashes, one line per row; no trailing blanks."""
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h) for i, h in enumerate(headers)]
    lines = ["  ".join(h.ljust(w) for h, w in zip(headers, widths, strict=True)).rstrip()]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows]
    return lines
