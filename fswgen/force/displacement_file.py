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
    unknown = sorted(set(data) - {"format", "source", "x", "y", "z", "fit"})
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
        fit = (data.get("fit") or {}).get(direction, {}) if isinstance(data.get("fit"), dict) else {}
        values = {}
        for key in ("Kdis", "TR", "xi"):
            value = raw[key]
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value) or value <= 0:
                raise FswgenError(f"{shown}: {direction}.{key}: must be a positive number, got {value!r}")
            values[key] = float(value)
        models[direction] = DisplacementModel(
            direction,
            values["Kdis"],
            values["TR"],
            values["xi"],
            float(fit.get("fit_percent", math.nan)),
            float(fit.get("rms", math.nan)),
            ([], []),
            math.nan,
            math.nan,
        )
    return models


STEP_COLUMNS = {"x": ("Xd", "Xc"), "y": ("Yd", "Yc"), "z": ("Zd", "Zc")}


def identify_displacement(path: str | Path) -> dict[str, tuple[DisplacementModel, dict[str, float]]]:
    """Fit eq. 5.26 (and the third-order model) to measured step responses (thesis §5.4, Tables
    5.1–5.3): a CSV with ``t`` and, per direction, the desired correction and the commanded (or
    measured) tool position, both relative to the start (m): ``Xd, Xc``, ``Yd, Yc``, ``Zd, Zc``.
    Returns {direction: (model, standard deviations of Kdis, TR, xi)}; the deviations are the
    least-squares ones, σ²(JᵀJ)⁻¹ with σ² the residual variance."""
    import numpy as np
    from scipy import optimize

    from fswgen.force.plant import fit_displacement, forced_response
    from fswgen.io.tables import read_table

    header, table = read_table(path)
    if "t" not in header:
        raise FswgenError(f"{path}: line 1: missing column t")
    t = table[:, header.index("t")]
    found = {d: cols for d, cols in STEP_COLUMNS.items() if all(c in header for c in cols)}
    if not found:
        raise FswgenError(f"{path}: line 1: no step columns (Xd,Xc / Yd,Yc / Zd,Zc)")
    out = {}
    for direction, (desired, commanded) in found.items():
        u, y = table[:, header.index(desired)], table[:, header.index(commanded)]
        model = fit_displacement(direction, t - t[0], u, y)

        def residual(p, u=u, y=y):
            K, T, xi = p
            return forced_response([K], [T * T, 2 * xi * T, 1.0], t - t[0], u) - y

        jac = optimize.approx_fprime([model.Kdis, model.TR, model.xi], lambda p: residual(p), 1e-7)
        res = residual([model.Kdis, model.TR, model.xi])
        dof = max(len(y) - 3, 1)
        cov = float(res @ res) / dof * np.linalg.pinv(jac.T @ jac)
        std = dict(zip(("Kdis", "TR", "xi"), map(float, np.sqrt(np.abs(np.diag(cov)))), strict=True))
        out[direction] = (model, std)
    return out


def displacement_text(identified: dict[str, tuple[DisplacementModel, dict[str, float]]], source: str) -> str:
    """The ``fswgen-displacement/1`` file of identified models, with their fits and deviations."""
    lines = [
        "# Displacement models Zd -> Zc identified by fswgen identify-displacement (eq. 5.26, thesis §5.4)",
        f"format: {FORMAT}",
        f"source: {source}",
    ]
    for direction in ("x", "y", "z"):
        if direction in identified:
            m, std = identified[direction]
            lines.append(
                f"{direction}: {{Kdis: {m.Kdis:.6g}, TR: {m.TR:.6g}, xi: {m.xi:.6g}}}   # std "
                f"{std['Kdis']:.2g}, {std['TR']:.2g} s, {std['xi']:.2g}"
            )
    lines.append("fit:   # of the second-order model: fit %, RMS error (m)")
    for direction in ("x", "y", "z"):
        if direction in identified:
            m, _ = identified[direction]
            lines.append(f"  {direction}: {{fit_percent: {m.fit_percent:.4g}, rms: {m.rms:.4g}}}")
    return "\n".join(lines) + "\n"
