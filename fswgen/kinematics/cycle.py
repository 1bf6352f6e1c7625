"""The robot controller's interpolation cycle (a module of its own, so that the command line can
use it without importing the kinematics)."""

CYCLE = 0.012  # s, the KUKA controller's interpolation cycle: trajectory points, logs, the force loop
