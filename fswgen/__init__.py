"""fswgen — a model compiler for model-based force control of industrial robots.

Pipeline (see README): robot description → kinematics → symbolic dynamics → interval
simplification → error analysis → C99 / numba emission, plus the FSW application layer.
"""

__version__ = "0.2.0"
