"""The identified robot file: one set of standard parameters that realises the identified base
parameters, so that every command takes it unchanged."""

from __future__ import annotations

import yaml

from fswgen.dynamics.model import SymbolicModel
from fswgen.dynamics.symbols import INERTIAL_NAMES, parameter_kind
from fswgen.identify.idim import IdentifiedParameters
from fswgen.io.yaml_file import read_yaml


def realised_standard_parameters(model: SymbolicModel, identified: IdentifiedParameters) -> dict[int, dict]:
    """{body j: {XX … M, Ia}}: each base parameter's value on the standard parameter that stands for
    it (its coefficient there is 1 in the regrouping), every other standard parameter 0. Base
    parameters dropped from the estimate are 0 too."""
    value_of = dict(zip(identified.names, identified.values, strict=True))
    bodies = {b.j: dict.fromkeys((*INERTIAL_NAMES, "Ia"), 0.0) for b in model.robot.inertia}
    for p in model.base.parameters:
        kind, j = parameter_kind(p.symbol)
        bodies[j][kind] = float(value_of.get(p.name, 0.0))
    return bodies


def identified_robot_text(
    source: str, model: SymbolicModel, identified: IdentifiedParameters, log: str, consistent=None
) -> str:
    """The robot file ``source`` with its ``inertia`` and ``friction`` replaced by the identified
    ones (and its ``payload`` removed: the estimate already holds it); with ``consistent`` (a
    :class:`fswgen.identify.consistent.ConsistentEstimate`) its physically consistent bodies."""
    data = read_yaml(source, "robot file")
    if consistent is None:
        bodies = realised_standard_parameters(model, identified)
        value_of = dict(zip(identified.names, identified.values, strict=True))
    else:
        rotor = {b.j: b.Ia for b in model.robot.inertia}
        bodies = {j: {**values, "Ia": rotor[j]} for j, values in consistent.standard.items()}
        value_of = dict(zip(identified.names, consistent.values, strict=True))
    data["inertia"] = {j: {k: _number(v) for k, v in values.items()} for j, values in bodies.items()}
    data["friction"] = {
        j: {"Fc": _number(value_of.get(f"Fc{j}", 0.0)), "Fv": _number(value_of.get(f"Fv{j}", 0.0))}
        for j in range(1, model.n + 1)
    }
    data.pop("payload", None)
    offsets = [float(value_of[f"Off{j}"]) for j in range(1, model.n + 1) if f"Off{j}" in value_of]
    header = [
        f"# {model.robot.name}: parameters identified by fswgen identify-robot from {log}",
        f"# (geometry, limits and drives from {source}). Inertia: each identified base parameter on the",
        "# standard parameter that stands for it, every other one 0 (one realisation of the base",
        "# parameters: the dynamic model is the same). Friction: link side, as identified.",
    ]
    if consistent is not None:
        header[2:4] = [
            "# physically consistent estimate: every body's pseudo-inertia positive definite (positive",
            "# mass, inertia about the centre of mass positive definite, triangle inequalities).",
        ]
    if offsets:
        header.append("# Identified torque offsets (not part of the model): " + ", ".join(f"{x:.6g}" for x in offsets))
    body = yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=120, allow_unicode=True)
    return "\n".join(header) + "\n" + body


def _number(value: float) -> float:
    return float(f"{float(value):.12g}")
