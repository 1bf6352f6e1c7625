"""Python's cyclic garbage collector during the symbolic stages.

A derivation or an emission allocates millions of small objects (polynomial terms, graph
operations) that form no reference cycles of their own. At Python's default thresholds (a
collection every 700 net allocations, a full one every 100 of those) the full collections scan
every live object again and again: measured on a 2-core machine, a third of the Panda's
derivation (5.5 → 4.3 CPU-s), a 9-axis chain's 14.6 → 10.8 s and a quarter of the Panda's
emission, with the same peak memory.
"""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager

THRESHOLDS = (100_000, 50, 1000)
"""The collector's thresholds inside :func:`fewer_collections` (generation 0, 1, 2)."""


@contextmanager
def fewer_collections() -> Iterator[None]:
    """Run the body with the collector's :data:`THRESHOLDS`, then restore the caller's."""
    before = gc.get_threshold()
    gc.set_threshold(*THRESHOLDS)
    try:
        yield
    finally:
        gc.set_threshold(*before)
