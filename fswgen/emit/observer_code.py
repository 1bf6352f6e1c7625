"""C99 and numba code of the deflection/force observer (fswgen/observer.py), emitted with the model.

C: a state struct and ``<p>_observer_init`` / ``<p>_observer_step`` (one Euler step of period
Ts with the measurements θl, θ̇l, I at its start; no allocation; a Cholesky solve for M⁻¹), on the
emitted simplified ``<p>_Ms`` / ``<p>_Hs`` (or ``<p>_M`` / ``<p>_H`` without simplification).
numba: ``observer_init(theta_l, bandwidth, period)`` → state array [z1, z2, z3, l1, l2, l3, Ts],
``observer_step(state, theta_l, dtheta_l, current)`` in place. The fixed text is in
``templates/observer.{h,c,py}.tmpl``; this module fills in the robot's constants.
"""

from __future__ import annotations

from fswgen.dynamics.model import SymbolicModel
from fswgen.emit.printers import literal
from fswgen.emit.templates_text import template


def _array(values) -> str:
    return "{" + ", ".join(literal(float(v)) for v in values) + "}"


def _fields(model: SymbolicModel, simplified: bool, prefix: str, array) -> dict:
    """The template fields: sizes, the M and H functions the observer calls, the drive constants."""
    robot = model.robot
    d = robot.drives
    if d is None:
        raise ValueError(f"{robot.source}: the observer needs the drives section")
    n = robot.n
    m_fn, h_fn = ("Ms", "Hs") if simplified else ("M", "H")
    return {
        "prefix": prefix,
        "n": n,
        "nn": n * n,
        "n2": 2 * n,
        "n3": 3 * n,
        "n3_1": 3 * n + 1,
        "n3_2": 3 * n + 2,
        "n3_3": 3 * n + 3,
        "nstate": 3 * n + 4,
        "m_fn": f"{prefix}_{m_fn}" if prefix else m_fn,
        "h_fn": f"{prefix}_{h_fn}" if prefix else h_fn,
        "gear": array(d.ratio_matrix().ravel()),
        "stiffness": array(d.stiffness),
        "kt": array(d.torque_constant),
        "fcm": array([f.Fc for f in d.friction]),
        "fvm": array([f.Fv for f in d.friction]),
        "fc": array([f.Fc for f in robot.friction]),
        "fv": array([f.Fv for f in robot.friction]),
    }


def observer_c(model: SymbolicModel, prefix: str, simplified: bool) -> tuple[str, str]:
    """(header declarations, source) of the C observer."""
    fields = _fields(model, simplified, prefix, _array)
    return (
        template("observer.h.tmpl").substitute(fields).rstrip("\n"),
        template("observer.c.tmpl").substitute(fields).rstrip("\n"),
    )


def observer_numba(model: SymbolicModel, simplified: bool) -> str:
    """The numba observer (``observer_init``, ``observer_step``) on the module's own M, H."""
    return template("observer.py.tmpl").substitute(_fields(model, simplified, "", lambda v: [float(x) for x in v]))
