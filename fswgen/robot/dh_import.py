"""``fswgen import dh``: a datasheet's or textbook's DH table as a robot file.

Two conventions, one row per joint:

- ``standard`` (Denavit–Hartenberg as in Spong and Corke): link i's frame is
  ``T_{i-1,i} = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i)``; joint i moves about (or along) z_{i-1};
- ``modified`` (Craig, Khalil): ``T_{i-1,i} = Rx(α_{i-1}) Tx(a_{i-1}) Rz(θ_i) Tz(d_i)``, the row
  of joint i holding α_{i-1}, a_{i-1}, θ_i, d_i; joint i moves about z_i.

θ (revolute) or d (prismatic) is the joint's offset: the joint value q_i is added to it, so the
imported q equals the table's. Optional per-link mass ``m``, centre of mass ``com`` and inertia
``inertia`` = [Ixx, Iyy, Izz, Ixy, Iyz, Ixz] (tensor entries about the centre of mass), both in
that convention's link frame i (Corke's ``r`` and ``I``); they are carried to SYMORO's frames
exactly (the link frame and the MDH frame j differ by a constant transform). The result goes
through the same frame construction as ``import urdf`` (Khalil's common normals).

The table is YAML (``convention``, ``name``, ``joints: [{type, a, alpha, d, theta, q, qd, qdd, m,
com, inertia, Fc, Fv}]``, optional ``tool: {a, alpha, d, theta}``; angles may be expressions such
as ``pi/2``) or CSV (columns ``sigma,a,alpha,d,theta,qmin,qmax`` and optionally ``qd,qdd,m,cx,cy,
cz,Ixx,Iyy,Izz,Ixy,Iyz,Ixz,Fc,Fv``; numbers, angles in rad).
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
ROW_KEYS = ("type", "a", "alpha", "d", "theta", "q", "qd", "qdd", "m", "com", "inertia", "Fc", "Fv")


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


def _yaml_rows(path: Path, rows: _Rows) -> tuple[dict, list[dict]]:
    try:
        data = parse_yaml(read_text(path, "DH table"))
    except YamlError as exc:
        raise rows.fail("yaml", str(exc)) from None
    if not isinstance(data, dict) or not isinstance(data.get("joints"), list) or not data["joints"]:
        raise rows.fail("joints", "expected a mapping with a non-empty list 'joints'")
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
        row = {"type": kind}
        for key in ("a", "alpha", "d", "theta"):
            row[key] = rows.number(raw.get(key, 0), f"{where}.{key}")
        if "q" not in raw:
            raise rows.fail(f"{where}.q", "the joint's limits [lower, upper] are needed")
        row["q"] = rows.vector(raw["q"], f"{where}.q", 2)
        row["qd"] = rows.number(raw.get("qd", 3.0), f"{where}.qd")
        row["qdd"] = rows.number(raw.get("qdd", 10.0), f"{where}.qdd")
        row["m"] = rows.number(raw.get("m", 0.0), f"{where}.m")
        row["com"] = rows.vector(raw.get("com", [0, 0, 0]), f"{where}.com", 3)
        row["inertia"] = rows.vector(raw.get("inertia", [0, 0, 0, 0, 0, 0]), f"{where}.inertia", 6)
        row["Fc"], row["Fv"] = (rows.number(raw.get(k, 0.0), f"{where}.{k}") for k in ("Fc", "Fv"))
        out.append(row)
    return data, out


def _csv_rows(path: Path, rows: _Rows) -> list[dict]:
    header, table = read_table(path)
    for name in ("sigma", "a", "alpha", "d", "theta", "qmin", "qmax"):
        if name not in header:
            raise rows.fail("line 1", f"missing column {name}")
    col = {name: header.index(name) for name in header}

    def get(values, name, default):
        return float(values[col[name]]) if name in col else default

    out = []
    for i, values in enumerate(table):
        sigma = get(values, "sigma", 0)
        if sigma not in (0.0, 1.0):
            raise rows.fail(f"line {i + 2}", "column sigma: 0 (revolute) or 1 (prismatic)")
        out.append(
            {
                "type": "revolute" if sigma == 0 else "prismatic",
                **{k: get(values, k, 0.0) for k in ("a", "alpha", "d", "theta")},
                "q": [get(values, "qmin", 0), get(values, "qmax", 0)],
                "qd": get(values, "qd", 3.0),
                "qdd": get(values, "qdd", 10.0),
                "m": get(values, "m", 0.0),
                "com": [get(values, k, 0.0) for k in ("cx", "cy", "cz")],
                "inertia": [get(values, k, 0.0) for k in ("Ixx", "Iyy", "Izz", "Ixy", "Iyz", "Ixz")],
                "Fc": get(values, "Fc", 0.0),
                "Fv": get(values, "Fv", 0.0),
            }
        )
    return out


def import_dh(
    path: str | Path, convention: str | None = None, name: str | None = None
) -> tuple[ChainDescription, list[np.ndarray]]:
    """(description, link frames): the robot description of the DH table at ``path`` and the link
    frames' poses at q = 0 (in the table's base frame, for checks)."""
    path = Path(path)
    rows = _Rows(path)
    data: dict = {}
    if path.suffix.lower() == ".csv":
        table = _csv_rows(path, rows)
    else:
        data, table = _yaml_rows(path, rows)
    convention = convention or data.get("convention")
    if convention not in CONVENTIONS:
        raise rows.fail("convention", f"give --convention standard or modified (got {convention!r})")
    joints, parts, links = [], [], []
    T = np.eye(4)
    for i, row in enumerate(table):
        lower, upper = row["q"]
        if not lower < upper:
            raise rows.fail(f"joints[{i}].q", f"lower {lower:g} is not below upper {upper:g}")
        if row["m"] < 0:
            raise rows.fail(f"joints[{i}].m", f"a mass must not be negative, got {row['m']:g}")
        if row["qd"] <= 0 or row["qdd"] <= 0:
            raise rows.fail(f"joints[{i}].qd", "velocity and acceleration limits must be positive")
        axis_frame = T if convention == "standard" else T @ link_transform(convention, row["a"], row["alpha"], 0, 0)
        T = T @ link_transform(convention, row["a"], row["alpha"], row["d"], row["theta"])
        links.append(T)
        joints.append(
            JointSpec(
                axis_frame[:3, 3] if convention == "standard" else T[:3, 3],
                axis_frame[:3, 2],
                row["type"],
                (lower, upper),
                row["qd"],
                row["qdd"],
                (row["Fc"], row["Fv"]),
                f"row {i + 1}",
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
        if not isinstance(raw, dict):
            raise rows.fail("tool", "expected a mapping {a, alpha, d, theta}")
        values = [rows.number(raw.get(k, 0), f"tool.{k}") for k in ("a", "alpha", "d", "theta")]
        tool = T @ link_transform(convention, *values)
    robot_name = identifier(name or str(data.get("name", path.stem)))
    chain, _ = build_chain(
        robot_name, path.name, joints, parts, tool, "the last link" if "tool" not in data else "tool"
    )
    if "gravity" in data:
        chain.gravity = tuple(rows.vector(data["gravity"], "gravity", 3))
    for k, body in enumerate(chain.bodies, start=1):
        if not body.mass > 0 and not np.any(body.tensor):
            raise rows.fail(f"joints[{k - 1}].m", "every moving link needs a mass or an inertia")
    return chain, links
