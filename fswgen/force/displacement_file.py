"""Displacement-model files (``fswgen-displacement/1``): the measured Zd -> Zc models of a real
robot's position loop, G_R(s) = Kdis / (1 + 2 ξR TR s + TR² s²) per direction (thesis eq. 5.26,
Table 5.2), the plant ``design-force --displacement`` designs on.

    format: fswgen-displacement/1
    source: where the values come from
    z: {Kdis: 0.9876, TR: 0.0952, xi: 0.6811}     # z is required; x and y optional
"""

from __future__ import annotations

import math
from pathlib import Path

from fswgen.errors import FswgenError
from fswgen.force.plant import DisplacementModel
from fswgen.io.files import read_text
from fswgen.io.yaml_file import YamlError, parse_yaml

FORMAT = "fswgen-displacement/1"


def load_displacement(path: str | Path) -> dict[str, DisplacementModel]:
    """The models of the file, by direction; one-line errors naming the file and the field."""
    shown = str(path)
    try:
        data = parse_yaml(read_text(path, "displacement-model file"))
    except YamlError as exc:
        raise FswgenError(f"{shown}: {exc}") from None
    if not isinstance(data, dict):
        raise FswgenError(f"{shown}: expected a mapping with format {FORMAT} and a z model")
    if data.get("format") != FORMAT:
        raise FswgenError(f"{shown}: format: expected {FORMAT}, got {data.get('format')!r}")
    unknown = sorted(set(data) - {"format", "source", "x", "y", "z"})
    if unknown:
        raise FswgenError(f"{shown}: unknown key '{unknown[0]}' (keys: format, source, x, y, z)")
    if "z" not in data:
        raise FswgenError(f"{shown}: z: the axial direction's model is required")
    models = {}
    for direction in ("x", "y", "z"):
        if direction not in data:
            continue
        raw = data[direction]
        if not isinstance(raw, dict) or set(raw) != {"Kdis", "TR", "xi"}:
            raise FswgenError(f"{shown}: {direction}: expected {{Kdis, TR, xi}}")
        values = {}
        for key in ("Kdis", "TR", "xi"):
            value = raw[key]
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value) or value <= 0:
                raise FswgenError(f"{shown}: {direction}.{key}: must be a positive number, got {value!r}")
            values[key] = float(value)
        models[direction] = DisplacementModel(
            direction, values["Kdis"], values["TR"], values["xi"], math.nan, math.nan, ([], []), math.nan, math.nan
        )
    return models
