"""Errors a user can cause. The CLI prints them as one line and exits with code 2."""

from __future__ import annotations


class FswgenError(Exception):
    """Base class of every error caused by user input; its text is a complete one-line message."""


class RobotFileError(FswgenError):
    """A robot description is missing, unreadable or invalid.

    The message names the file, the location inside it (e.g. ``frames[3].theta``) and what is
    wrong.
    """

    def __init__(self, path: str, location: str | None, problem: str) -> None:
        self.path = path
        self.location = location
        self.problem = problem
        where = f"{path}: {location}: " if location else f"{path}: "
        super().__init__(where + problem)


class ExpressionError(FswgenError):
    """An expression in a robot file uses something the expression language does not allow."""


class SingularConfigurationError(FswgenError):
    """A kinematic model was asked for at a singular configuration (J not invertible)."""


class UnreachablePoseError(FswgenError):
    """No joint configuration reaches the requested tool pose."""
