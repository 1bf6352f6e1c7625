"""``fswgen import dh``: a datasheet's or textbook's DH table as a robot file.

Two conventions, one row per joint:

- ``standard`` (Denavit–Hartenberg as in Spong and Corke): link i's frame is
  ``T_{i-1,i} = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)``; joint i moves about (or along) z_{i-1};
- ``modified`` (Craig, Khalil): ``T_{i-1,i} = Rx(α_{i-1}) Tx(a_{i-1}) Rz(θ_i) Tz(d_i)``, the row
  of joint i holding α_{i-1}, a_{i-1}, θ_i, d_i; joint i moves about z_i.

θ (revolute) or d (prismatic) is the joint's offset: ``sign`` · q_i is added to it (``sign`` 1 by
default; −1 for a joint whose positive direction is about −z, the Robotics Toolbox's ``flip``), so
the imported q equals the table's. Optional per-link mass ``m``, centre of mass ``com`` and inertia
``inertia`` = [Ixx, Iyy, Izz, Ixy, Iyz, Ixz] (tensor entries about the centre of mass), both in
that convention's link frame i (Corke's ``r`` and ``I``); they are carried to SYMORO's frames
exactly (the link frame and the MDH frame j differ by a constant transform). The result goes
through the same frame construction as ``import urdf`` (Khalil's common normals).

Datasheets give lengths in mm and angles in degrees: ``units: {length: m|mm, angle: rad|deg,
mass: kg|g, inertia: kg*m^2|kg*mm^2|g*mm^2}`` (or the command's ``--length-unit`` …) says in which
the table is; everything is converted to SI exactly once, on reading (limits follow their joint's
kind: angle or length per s and s²; friction Fc, Fv stays in SI).

The table is YAML (``convention``, ``name``, ``units``, ``gravity``, ``joints: [{type, sign, a,
alpha, d, theta, q, qd, qdd, m, com, inertia, Fc, Fv}]``, optional ``tool: {a, alpha, d, theta}``;
angles may be expressions such as ``pi/2`` when they are in rad) or CSV (columns
``sigma,a,alpha,d,theta,qmin,qmax`` and optionally ``sign,qd,qdd,m,cx,cy,cz,Ixx,Iyy,Izz,Ixy,Iyz,
Ixz,Fc,Fv``, whose empty cells are values not given; numbers, in the units the command's options
give).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from fswgen.errors import ExpressionError, FswgenError
from fswgen.io.files import read_text
from fswgen.io.tables import read_table
from fswgen.io.yaml_file import YamlError, parse_yaml
from fswgen.robot.chain_builder import JointSpec, Part, build_chain
from fswgen.robot.expressions import parse_expression
from fswgen.robot.mdh_frames import rot_x, rot_z, translation
from fswgen.robot.robot_writer import ChainDescription, identifier

CONVENTIONS = ("standard", "modified")
ROW_KEYS = ("type", "sign", "a", "alpha", "d", "theta", "q", "qd", "qdd", "m", "com", "inertia", "Fc", "Fv")
TABLE_KEYS = ("name", "convention", "units", "gravity", "joints", "tool")
UNITS: dict[str, dict[str, float]] = {
    "length": {"m": 1.0, "mm": 1e-3},
    "angle": {"rad": 1.0, "deg": math.pi / 180},
    "mass": {"kg": 1.0, "g": 1e-3},
    "inertia": {"kg*m^2": 1.0, "kg*mm^2": 1e-6, "g*mm^2": 1e-9},
}
"""The units a table may be in, each as its factor to SI (the first of each kind)."""
SI_UNITS = {kind: next(iter(choices)) for kind, choices in UNITS.items()}
"""A table's units when it names none: the first of each kind."""
CSV_REQUIRED = ("sigma", "a", "alpha", "d", "theta", "qmin", "qmax")
CSV_OPTIONAL = ("sign", "qd", "qdd", "m", "cx", "cy", "cz", "Ixx", "Iyy", "Izz", "Ixy", "Iyz", "Ixz", "Fc", "Fv")
DEFAULT_QD, DEFAULT_QDD = 3.0, 10.0
"""Velocity and acceleration limits of rows that give none (rad/s, rad/s²; m/s, m/s²), chosen."""


class DhImportError(FswgenError):
    """A DH table that cannot become a robot file: names the file, the row and the field."""


def link_transform(convention: str, a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """T_{i-1,i} of one row (standard: Rz θ Tz d Tx a Rx α; modified: Rx α Tx a Rz θ Tz d)."""
    if convention == "standard":
        return rot_z(theta) @ translation(0, 0, d) @ translation(a, 0, 0) @ rot_x(alpha)
    return rot_x(alpha) @ translation(a, 0, 0) @ rot_z(theta) @ translation(0, 0, d)


class _Rows:
    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, where: str, problem: str) -> DhImportError:
        return DhImportError(f"{self.path}: {where}: {problem}")

    def number(self, value, where: str) -> float:
        try:
            result = float(parse_expression(value, ()))
        except (ExpressionError, TypeError) as exc:
            raise self.fail(where, str(exc)) from None
        if not math.isfinite(result):
            raise self.fail(where, f"{value!r} is not finite")
        return result

    def vector(self, value, where: str, length: int) -> list[float]:
        if not isinstance(value, list) or len(value) != length:
            raise self.fail(where, f"expected a list of {length} numbers")
        return [self.number(v, f"{where}[{i}]") for i, v in enumerate(value)]


def table_units(data: dict, overrides: dict[str, str] | None, rows: _Rows) -> dict[str, str]:
    """The table's units: SI, then its ``units`` mapping, then the command's options."""
    units = dict(SI_UNITS)
    given = data.get("units", {})
    if not isinstance(given, dict):
        raise rows.fail("units", "expected a mapping {length, angle, mass, inertia}")
    for kind, unit in {**given, **(overrides or {})}.items():
        if kind not in UNITS:
            raise rows.fail(f"units.{kind}", f"unknown quantity (quantities: {', '.join(UNITS)})")
        if unit not in UNITS[kind]:
            raise rows.fail(f"units.{kind}", f"unknown unit {unit!r} (units: {', '.join(UNITS[kind])})")
        units[kind] = unit
    return units


def _angle(value, where: str, rows: _Rows, units: dict[str, str]) -> float:
    """An angle in the table's unit; ``pi`` in an expression only where angles are in rad."""
    if units["angle"] != "rad" and isinstance(value, str) and "pi" in value:
        raise rows.fail(where, f"{value!r}: angles are in {units['angle']} here, so write the number (e.g. 90)")
    return rows.number(value, where)


def _yaml_rows(path: Path, rows: _Rows, overrides: dict[str, str] | None) -> tuple[dict, list[dict], dict]:
    """(the table's mapping, its rows in its own units, its units)."""
    try:
        data = parse_yaml(read_text(path, "DH table"))
    except YamlError as exc:
        raise rows.fail("yaml", str(exc)) from None
    if not isinstance(data, dict) or not isinstance(data.get("joints"), list) or not data["joints"]:
        raise rows.fail("joints", "expected a mapping with a non-empty list 'joints'")
    unknown = sorted(set(data) - set(TABLE_KEYS))
    if unknown:
        raise rows.fail(str(unknown[0]), f"unknown key (keys: {', '.join(TABLE_KEYS)})")
    units = table_units(data, overrides, rows)
    out = []
    for i, raw in enumerate(data["joints"]):
        where = f"joints[{i}]"
        if not isinstance(raw, dict):
            raise rows.fail(where, "expected a mapping")
        unknown = sorted(set(raw) - set(ROW_KEYS))
        if unknown:
            raise rows.fail(where, f"unknown key '{unknown[0]}' (keys: {', '.join(ROW_KEYS)})")
        kind = raw.get("type", "revolute")
        kind = {"R": "revolute", "P": "prismatic"}.get(kind, kind)
        if kind not in ("revolute", "prismatic"):
            raise rows.fail(f"{where}.type", f"'{kind}' is not revolute or prismatic")
        row = {"type": kind, "sign": rows.number(raw.get("sign", 1), f"{where}.sign")}
        for key in ("a", "d"):
            row[key] = rows.number(raw.get(key, 0), f"{where}.{key}")
        for key in ("alpha", "theta"):
            row[key] = _angle(raw.get(key, 0), f"{where}.{key}", rows, units)
        if "q" not in raw:
            raise rows.fail(f"{where}.q", "the joint's limits [lower, upper] are needed")
        row["q"] = rows.vector(raw["q"], f"{where}.q", 2)
        if kind == "revolute":  # an angle: `pi` only where angles are in rad
            row["q"] = [_angle(v, f"{where}.q[{k}]", rows, units) for k, v in enumerate(raw["q"])]
        for key in ("qd", "qdd"):
            row[key] = rows.number(raw[key], f"{where}.{key}") if key in raw else None
        row["m"] = rows.number(raw.get("m", 0.0), f"{where}.m")
        row["com"] = rows.vector(raw.get("com", [0, 0, 0]), f"{where}.com", 3)
        row["inertia"] = rows.vector(raw.get("inertia", [0, 0, 0, 0, 0, 0]), f"{where}.inertia", 6)
        row["Fc"], row["Fv"] = (rows.number(raw.get(k, 0.0), f"{where}.{k}") for k in ("Fc", "Fv"))
        out.append(row)
    if "tool" in data:
        raw = data["tool"]
        if not isinstance(raw, dict) or set(raw) - {"a", "alpha", "d", "theta"}:
            raise rows.fail("tool", "expected a mapping {a, alpha, d, theta}")
        data = {
            **data,
            "tool": {
                **{k: rows.number(raw.get(k, 0), f"tool.{k}") for k in ("a", "d")},
                **{k: _angle(raw.get(k, 0), f"tool.{k}", rows, units) for k in ("alpha", "theta")},
            },
        }
    return data, out, units


def _csv_rows(path: Path, rows: _Rows) -> list[dict]:
    """The rows of a CSV table, in its own units."""
    header, table = read_table(path, blank=CSV_OPTIONAL)
    for name in CSV_REQUIRED:
        if name not in header:
            raise rows.fail("line 1", f"missing column {name}")
    unknown = sorted(set(header) - set(CSV_REQUIRED) - set(CSV_OPTIONAL))
    if unknown:
        raise rows.fail("line 1", f"unknown column {unknown[0]} (optional: {','.join(CSV_OPTIONAL)})")
    col = {name: header.index(name) for name in header}

    def get(values, name, default):
        """The cell, or ``default`` when the column is absent or the cell empty."""
        value = float(values[col[name]]) if name in col else math.nan
        return default if math.isnan(value) else value

    out = []
    for i, values in enumerate(table):
        sigma = get(values, "sigma", 0)
        if sigma not in (0.0, 1.0):
            raise rows.fail(f"line {i + 2}", "column sigma: 0 (revolute) or 1 (prismatic)")
        out.append(
            {
                "type": "revolute" if sigma == 0 else "prismatic",
                "sign": get(values, "sign", 1.0),
                **{k: get(values, k, 0.0) for k in ("a", "alpha", "d", "theta")},
                "q": [get(values, "qmin", 0), get(values, "qmax", 0)],
                "qd": get(values, "qd", None),
                "qdd": get(values, "qdd", None),
                "m": get(values, "m", 0.0),
                "com": [get(values, k, 0.0) for k in ("cx", "cy", "cz")],
                "inertia": [get(values, k, 0.0) for k in ("Ixx", "Iyy", "Izz", "Ixy", "Iyz", "Ixz")],
                "Fc": get(values, "Fc", 0.0),
                "Fv": get(values, "Fv", 0.0),
            }
        )
    return out


def in_si(row: dict, units: dict[str, str]) -> dict:
    """A row in SI from the table's units: a, d and com by the length unit, α and θ by the angle
    unit, the limits by their joint's (angle for revolute, length for prismatic), m and the
    inertia by theirs; missing velocity and acceleration limits get DEFAULT_QD, DEFAULT_QDD."""
    length, angle = UNITS["length"][units["length"]], UNITS["angle"][units["angle"]]
    motion = angle if row["type"] == "revolute" else length
    return {
        **row,
        "a": row["a"] * length,
        "d": row["d"] * length,
        "alpha": row["alpha"] * angle,
        "theta": row["theta"] * angle,
        "q": [v * motion for v in row["q"]],
        "qd": DEFAULT_QD if row["qd"] is None else row["qd"] * motion,
        "qdd": DEFAULT_QDD if row["qdd"] is None else row["qdd"] * motion,
        "m": row["m"] * UNITS["mass"][units["mass"]],
        "com": [v * length for v in row["com"]],
        "inertia": [v * UNITS["inertia"][units["inertia"]] for v in row["inertia"]],
    }


def import_dh(
    path: str | Path, convention: str | None = None, name: str | None = None, units: dict[str, str] | None = None
) -> tuple[ChainDescription, list[np.ndarray]]:
    """(description, link frames): the robot description of the DH table at ``path`` and the link
    frames' poses at q = 0 (in the table's base frame, in m, for checks). ``units`` ({quantity:
    unit} of UNITS) overrides the table's own ``units``."""
    path = Path(path)
    rows = _Rows(path)
    data: dict = {}
    if path.suffix.lower() == ".csv":
        table, unit_names = _csv_rows(path, rows), table_units({}, units, rows)
    else:
        data, table, unit_names = _yaml_rows(path, rows, units)
    convention = convention or data.get("convention")
    if convention not in CONVENTIONS:
        raise rows.fail("convention", f"give --convention standard or modified (got {convention!r})")
    joints, parts, links = [], [], []
    T = np.eye(4)
    places = [f"line {i + 2}" if path.suffix.lower() == ".csv" else f"joints[{i}]" for i in range(len(table))]
    for i, given in enumerate(table):
        where = places[i]
        lower, upper = given["q"]
        if not lower < upper:
            raise rows.fail(f"{where}.q", f"lower {lower:g} is not below upper {upper:g}")
        if given["m"] < 0:
            raise rows.fail(f"{where}.m", f"a mass must not be negative, got {given['m']:g}")
        if given["sign"] not in (1.0, -1.0):
            raise rows.fail(f"{where}.sign", f"1 or -1 (the joint's direction about z), got {given['sign']:g}")
        for key in ("qd", "qdd"):
            if given[key] is not None and not given[key] > 0:
                raise rows.fail(f"{where}.{key}", f"a limit must be positive, got {given[key]:g}")
        row = in_si(given, unit_names)
        axis_frame = T if convention == "standard" else T @ link_transform(convention, row["a"], row["alpha"], 0, 0)
        T = T @ link_transform(convention, row["a"], row["alpha"], row["d"], row["theta"])
        links.append(T)
        joints.append(
            JointSpec(
                axis_frame[:3, 3] if convention == "standard" else T[:3, 3],
                row["sign"] * axis_frame[:3, 2],
                row["type"],
                (row["q"][0], row["q"][1]),
                row["qd"],
                row["qdd"],
                (row["Fc"], row["Fv"]),
                f"row {i + 1}" + (", sign -1" if row["sign"] < 0 else ""),
            )
        )
        Ixx, Iyy, Izz, Ixy, Iyz, Ixz = row["inertia"]
        inertia = np.array([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]])
        if row["m"] > 0 or np.any(inertia):
            pose = T @ translation(*row["com"])
            parts.append(Part(i + 1, row["m"], pose, inertia, f"row {i + 1}"))
    tool = T
    if "tool" in data:
        raw = data["tool"]
        length, angle = UNITS["length"][unit_names["length"]], UNITS["angle"][unit_names["angle"]]
        tool = T @ link_transform(
            convention, raw["a"] * length, raw["alpha"] * angle, raw["d"] * length, raw["theta"] * angle
        )
    robot_name = identifier(name or str(data.get("name", path.stem)))
    chain, _ = build_chain(
        robot_name, path.name, joints, parts, tool, "the last link" if "tool" not in data else "tool"
    )
    if unit_names != SI_UNITS:
        chain.notes.append(
            f"{path.name}: in " + ", ".join(f"{kind} {unit}" for kind, unit in unit_names.items()) + "; converted to SI"
        )
    if "gravity" in data:
        chain.gravity = tuple(rows.vector(data["gravity"], "gravity", 3))
    for k, body in enumerate(chain.bodies, start=1):
        if not body.mass > 0 and not np.any(body.tensor):
            raise rows.fail(f"{places[k - 1]}.m", "every moving link needs a mass or an inertia")
    return chain, links
