"""A robot description as plain data (``fswgen info --json``): frames, parameters, limits, drives."""

from __future__ import annotations

from typing import Any

from sympy.printing.str import StrPrinter

from fswgen.robot.description import Robot


class _DecimalPrinter(StrPrinter):
    """sympy's text of an expression with its non-integer rationals as decimals: a robot file's
    0.0823 reads back exactly as 823/10000, which is how it should print, not as the fraction."""

    def _print_Rational(self, expr) -> str:
        return str(expr.p) if expr.q == 1 else repr(float(expr))


def expression_text(expr) -> str:
    """An MDH entry as text (names and multiples of pi as written, numbers as decimals)."""
    return _DecimalPrinter().doprint(expr)


def robot_summary(robot: Robot) -> dict[str, Any]:
    """Every field of the description as JSON-ready values; expressions as text."""
    bodies = []
    for body in robot.inertia:
        com = body.center_of_mass()
        bodies.append(
            {
                "j": body.j,
                "M": body.M,
                "com": None if com is None else [float(c) for c in com],
                "parameters": {
                    k: getattr(body, k) for k in ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M", "Ia")
                },
            }
        )
    summary: dict[str, Any] = {
        "name": robot.name,
        "source": robot.source,
        "sha256": robot.sha256,
        "joints": robot.n,
        "tool_frame": robot.tool_frame,
        "gravity": list(robot.gravity),
        "world_gravity": [float(g) for g in robot.world_gravity],
        "base": [list(row) for row in robot.base],
        "frames": [
            {
                "j": f.j,
                "ant": f.ant,
                "sigma": f.sigma,
                "mu": f.mu,
                **{k: expression_text(getattr(f, k)) for k in ("gamma", "b", "alpha", "d", "theta", "r")},
            }
            for f in robot.frames
        ],
        "geometry": dict(sorted(robot.geometry.items())),
        "bodies": bodies,
        "total_mass": sum(b.M for b in robot.inertia),
        "payloads": [
            {"frame": p.frame, "mass": p.mass, "com": list(p.com), "inertia": list(p.inertia), "source": p.source}
            for p in robot.payloads
        ],
        "friction": [{"Fc": f.Fc, "Fv": f.Fv} for f in robot.friction],
        "limits": {"q": robot.limits.q, "qd": robot.limits.qd, "qdd": robot.limits.qdd},
        "joint_torques": {str(j): str(e) for j, e in robot.joint_torques.items()},
        "warnings": list(robot.warnings),
    }
    if robot.drives is not None:
        d = robot.drives
        summary["drives"] = {
            "ratio": d.ratio,
            "rotor_inertia": d.rotor_inertia,
            "stiffness": d.stiffness,
            "damping": d.damping,
            "torque_constant": d.torque_constant,
            "friction": [{"Fc": f.Fc, "Fv": f.Fv} for f in d.friction],
        }
    return summary
