"""Code emission (issue: embeddable C99 and numba for the exact and simplified models)."""
