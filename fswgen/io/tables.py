"""Numeric CSV tables with a header row (trajectories, robot logs, test tables): read with one-line
errors that name the file, the line and the column."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from fswgen.errors import FswgenError
from fswgen.io.files import read_text


def read_table(
    path: str | Path, finite: Iterable[str] | None = None, blank: Iterable[str] = ()
) -> tuple[list[str], np.ndarray]:
    """(header, rows) of a numeric CSV; one-line errors naming the file, the line and the column.

    Every value must be finite, or only those of the ``finite`` columns (the others may hold NaN
    or inf, e.g. columns the reader ignores). An empty cell of a ``blank`` column reads as NaN
    (a value not given)."""
    path = Path(path)
    text = read_text(path, "CSV table", "utf-8-sig")  # -sig: a BOM as Excel writes
    rows = list(csv.reader(io.StringIO(text, newline="")))
    if not rows:
        raise FswgenError(f"{path}: empty file")
    header = [h.strip() for h in rows[0]]
    if len(set(header)) != len(header):
        raise FswgenError(f"{path}: line 1: duplicate column names")
    blanks = set(blank)
    checked = (set(header) if finite is None else set(finite)) - blanks
    data = []
    for i, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        if len(row) != len(header):
            raise FswgenError(f"{path}: line {i}: expected {len(header)} values, got {len(row)}")
        values = []
        for name, cell in zip(header, row, strict=True):
            if name in blanks and not cell.strip():
                values.append(math.nan)
                continue
            try:
                value = float(cell)
            except ValueError:
                raise FswgenError(f"{path}: line {i}: column {name}: '{cell.strip()}' is not a number") from None
            if name in checked and not math.isfinite(value):
                raise FswgenError(f"{path}: line {i}: column {name}: non-finite value")
            values.append(value)
        data.append(values)
    return header, np.array(data, dtype=float).reshape(len(data), len(header))


def sampling_period(t: np.ndarray, path: str | Path) -> float:
    """The period of an increasing, uniformly sampled time column (steps within 0.1 % of their mean)."""
    steps = np.diff(np.asarray(t, dtype=float))
    if steps.size < 2:
        raise FswgenError(f"{path}: column t: {steps.size + 1} rows are too few")
    if np.any(steps <= 0):
        raise FswgenError(f"{path}: line {int(np.argmax(steps <= 0)) + 3}: column t: time must increase")
    if np.max(np.abs(steps - steps.mean())) > 1e-3 * steps.mean():
        raise FswgenError(f"{path}: column t: the log must be uniformly sampled (steps {steps.min()}..{steps.max()} s)")
    return float(steps.mean())


def table_text(header: list[str], rows, digits: int = 12) -> str:
    """CSV text of a numeric table: the header, then one line per row with ``digits`` significant
    digits (``%.{digits}g``), each line ending in a newline."""
    lines = [",".join(header)] + [",".join(f"{v:.{digits}g}" for v in row) for row in rows]
    return "\n".join(lines) + "\n"
