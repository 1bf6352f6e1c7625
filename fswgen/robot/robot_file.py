"""Read and validate robot files (``robots/*.yaml``) into :class:`~fswgen.robot.description.Robot`.

The format (README, "Robot file format") is modified Denavit–Hartenberg in the
Khalil–Kleinfinger convention (thesis §2.3, Table 2.1) with SYMORO standard inertial parameters
(thesis §2.4). Every problem found is reported as a :class:`~fswgen.errors.RobotFileError`
naming the file, the location (``frames[3].theta``, ``inertia.4.XY``, ``limits.qd[2]``) and what
is wrong. Physically inconsistent inertia is a warning, kept in :attr:`Robot.warnings`.
"""

from __future__ import annotations

import hashlib
import math
import re
from dataclasses import replace
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import sympy as sp

from fswgen.errors import ExpressionError, RobotFileError
from fswgen.io.yaml_file import YamlError, as_number, parse_yaml
from fswgen.robot.description import (
    BodyInertia,
    CorrectionPath,
    Drives,
    Frame,
    Friction,
    Limits,
    Robot,
    cascade_poles,
)
from fswgen.robot.expressions import RESERVED, closest, parse_expression
from fswgen.robot.mdh_frames import NEAR_ANGLE, nearest_multiple
from fswgen.robot.payload import Payload, lump_payloads

INERTIA_KEYS = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M")
FRAME_REQUIRED = ("j", "ant", "sigma", "mu", "alpha", "d", "theta", "r")
FRAME_OPTIONAL = ("gamma", "b")
TOP_REQUIRED = ("name", "gravity", "frames", "geometry", "inertia", "limits")
TOP_OPTIONAL = ("friction", "drives", "joint_torques", "base", "payload")
PAYLOAD_KEYS = ("frame", "mass", "com", "inertia")
BASE_KEYS = ("xyz", "rpy")
DRIVE_REQUIRED = ("ratio", "rotor_inertia", "stiffness", "torque_constant")
DRIVE_OPTIONAL = ("damping", "friction", "cascade_poles", "correction_path")
LIMIT_KEYS = ("q", "qd", "qdd")
_PARAMETER_NAME = re.compile(r"^(XX|XY|XZ|YY|YZ|ZZ|MX|MY|MZ|M|Ia|Fc|Fv|Fcm|Fvm)\d+R?$")
_JOINT_NAME = re.compile(r"^q\d+$")
_GRAVITY_NAME = re.compile(r"^G[123]$")
_IDENTIFIER = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")

# --------------------------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------------------------


def bundled_robot_path(name: str = "kr500_2mt") -> Path:
    """Path of a robot file shipped with the package (``robots/<name>.yaml``)."""
    return Path(str(resources.files("fswgen.robot").joinpath("bundled", f"{name}.yaml"))).resolve()


def bundled_robot_names() -> list[str]:
    folder = resources.files("fswgen.robot").joinpath("bundled")
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".yaml"))


def load_robot(path: str | Path, payload: str | Path | None = None) -> Robot:
    """Read and validate a robot file, with the payloads of the file ``payload`` (its ``payload``
    section: the robot file's format) added to the robot file's own. Raises RobotFileError with a
    one-line message naming the file."""
    robot = _load_robot_file(path)
    if payload is None:
        return robot
    raw = _read_bytes(payload)
    parser = _Parser(str(payload), robot.sha256)
    try:
        data = parse_yaml(raw.decode("utf-8"))
    except (YamlError, UnicodeDecodeError) as exc:
        raise RobotFileError(str(payload), None, f"not a payload file: {exc}") from None
    section = parser.mapping(data, "top level")
    parser.keys(section, "", ("payload",))
    extra = parser.payloads(section["payload"], robot.frames, "payload")
    digest = hashlib.sha256(robot.sha256.encode() + b"\0payload\0" + raw).hexdigest()
    return replace(
        robot,
        inertia=lump_payloads(robot.inertia, robot.frames, extra),
        payloads=robot.payloads + extra,
        sha256=digest,
        source=f"{robot.source} + {payload}",
        file=robot.robot_file,
    )


def _read_bytes(path: str | Path) -> bytes:
    shown, p = str(path), Path(path)
    if not p.exists():
        raise RobotFileError(shown, None, "no such file")
    if p.is_dir():
        raise RobotFileError(shown, None, "is a directory, not a file")
    try:
        return p.read_bytes()
    except OSError as exc:
        raise RobotFileError(shown, None, f"cannot read: {exc.strerror}") from None


def _load_robot_file(path: str | Path) -> Robot:
    shown = str(path)
    p = Path(path)
    if not p.exists():
        raise RobotFileError(shown, None, "no such file")
    if p.is_dir():
        raise RobotFileError(shown, None, "is a directory, not a robot file")
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise RobotFileError(shown, None, f"cannot read: {exc.strerror}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise RobotFileError(shown, None, "not UTF-8 text") from None
    return parse_robot(text, shown, sha256=hashlib.sha256(raw).hexdigest())


def parse_robot(text: str, source: str = "<string>", sha256: str | None = None) -> Robot:
    """Validate the YAML text of a robot description (see :func:`load_robot`)."""
    if sha256 is None:
        sha256 = hashlib.sha256(text.encode("utf-8")).hexdigest()
    try:
        data = parse_yaml(text)
    except YamlError as exc:
        line = None if exc.line is None else f"line {exc.line}"
        raise RobotFileError(source, line if line or "syntax" not in exc.problem else "YAML", exc.problem) from None
    if data is None:
        raise RobotFileError(source, None, "empty robot file")
    return _Parser(source, sha256).robot(data)


class _Parser:
    """Walks the YAML tree once, checking every field; raises on the first error."""

    def __init__(self, source: str, sha256: str) -> None:
        self.source = source
        self.sha256 = sha256
        self.warnings: list[str] = []
        self.rounded: list[tuple[str, float, float]] = []  # (location, angle, gap): near a multiple of pi/12

    # -- helpers ------------------------------------------------------------------------------

    def fail(self, location: str | None, problem: str) -> RobotFileError:
        return RobotFileError(self.source, location, problem)

    def mapping(self, value: Any, location: str) -> dict:
        if not isinstance(value, dict):
            raise self.fail(location, f"expected a mapping, got {_type_name(value)}")
        return value

    def keys(self, value: dict, location: str, required: tuple, optional: tuple = ()) -> None:
        valid = required + optional
        for key in value:
            if key not in valid:
                where = f"{location}.{key}" if location else str(key)
                raise self.fail(where, f"unknown key '{key}'{closest(str(key), valid)}")
        for key in required:
            if key not in value:
                raise self.fail(location or None, f"missing required key '{key}'")

    def real(self, value: Any, location: str) -> float:
        value = as_number(value)
        if isinstance(value, str):
            raise self.fail(location, f"expected a number, got the string {value!r}")
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(location, f"expected a number, got {_type_name(value)}")
        result = float(value)
        if not math.isfinite(result):
            raise self.fail(location, f"non-finite number {value!r}")
        return result

    def integer(self, value: Any, location: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(location, f"expected an integer, got {_type_name(value)}")
        return value

    def vector(self, value: Any, location: str, length: int) -> tuple[float, ...]:
        if not isinstance(value, list):
            raise self.fail(location, f"expected a list of {length} numbers, got {_type_name(value)}")
        if len(value) != length:
            raise self.fail(location, f"expected {length} numbers, got {len(value)}")
        return tuple(self.real(v, f"{location}[{i}]") for i, v in enumerate(value))

    def body_key(self, key: Any, location: str, n: int) -> int:
        if isinstance(key, str) and key.strip().isdigit():
            key = int(key)
        if isinstance(key, bool) or not isinstance(key, int):
            raise self.fail(f"{location}.{key}", f"expected a joint number 1..{n}")
        if not 1 <= key <= n:
            raise self.fail(f"{location}.{key}", f"{key} is not a moving body/joint (they are 1..{n})")
        return key

    def expression(self, value: Any, location: str, names: set[str]) -> sp.Expr:
        try:
            return parse_expression(value, names)
        except ExpressionError as exc:
            raise self.fail(location, str(exc)) from None

    def angle(self, value: Any, location: str, names: set[str], symbolic: bool = True) -> sp.Expr:
        """An angle expression whose decimal constants within 1e-12 of a multiple of pi/12 are
        read as that multiple (1.5707963267948966 is pi/2), with a note: a float pi/2 kept
        literally makes cos and sin irrational coefficients, a larger and slower model. Those within
        ``NEAR_ANGLE`` (1.5708) are kept, and a frame's (``symbolic``) named in one warning of the
        file (:meth:`rounded_warning`)."""
        expr = self.expression(value, location, names)
        snapped = {}
        for atom in expr.atoms(sp.Rational):
            if atom.is_Integer and abs(atom) <= 1:
                continue  # a slope or 0, not a written angle
            k, gap = nearest_multiple(float(atom))
            if k and gap <= 1e-12:
                snapped[atom] = sp.pi * sp.Rational(k, 12)
            elif k and gap <= NEAR_ANGLE and symbolic:  # a frame's angle: its cos, sin enter the model
                self.rounded.append((location, float(atom), gap))
        if snapped:
            expr = expr.xreplace(snapped)
            read = ", ".join(f"{float(a)!r} as {v}" for a, v in sorted(snapped.items(), key=lambda x: float(x[0])))
            self.warnings.append(f"{self.source}: {location}: note: read {read} (write it so to silence this note)")
        return expr

    # -- sections -----------------------------------------------------------------------------

    def robot(self, data: Any) -> Robot:
        top = self.mapping(data, "top level")
        self.keys(top, "", TOP_REQUIRED, TOP_OPTIONAL)
        name = top["name"]
        if not isinstance(name, str) or not _IDENTIFIER.match(name):
            raise self.fail("name", "expected an identifier (letters, digits, _), used as C prefix")
        world_gravity = self.vector(top["gravity"], "gravity", 3)
        base = self.base(top.get("base"))
        in_frame0 = base[:3, :3].T @ np.array(world_gravity)  # exact for the identity
        scale = float(np.abs(in_frame0).max(initial=0.0))
        gravity = tuple(0.0 if abs(g) <= 1e-14 * scale else float(g) + 0.0 for g in in_frame0)
        frame_list = top["frames"]
        if not isinstance(frame_list, list) or not frame_list:
            raise self.fail("frames", f"expected a non-empty list of frames, got {_type_name(frame_list)}")
        n = self.count_joints(frame_list)
        joint_names = {f"q{k}" for k in range(1, n + 1)}
        geometry_expr, geometry = self.geometry(top["geometry"], joint_names)
        frames = self.frames(frame_list, n, geometry_expr, geometry)
        inertia = self.inertia(top["inertia"], n)
        payloads = self.payloads(top.get("payload"), frames, "payload")
        inertia = lump_payloads(inertia, frames, payloads)
        friction = self.friction(top.get("friction"), "friction", n)
        limits = self.limits(top["limits"], n, frames)
        drives = self.drives(top["drives"], n) if "drives" in top else None
        joint_torques = self.joint_torques(top.get("joint_torques"), n, joint_names, geometry)
        return Robot(
            name=name,
            source=self.source,
            sha256=self.sha256,
            gravity=(gravity[0], gravity[1], gravity[2]),
            frames=frames,
            geometry=MappingProxyType(dict(geometry)),
            geometry_expressions=MappingProxyType(dict(geometry_expr)),
            inertia=inertia,
            friction=friction,
            limits=limits,
            drives=drives,
            joint_torques=MappingProxyType(joint_torques),
            warnings=tuple(self.warnings + self.rounded_warning()),
            base=tuple(tuple(float(x) for x in row) for row in base),
            payloads=payloads,
            file=self.source,
        )

    def rounded_warning(self) -> list[str]:
        """One warning naming the angles within ``NEAR_ANGLE`` of a multiple of π/12 (none if none)."""
        if not self.rounded:
            return []
        named = ", ".join(f"{where} {value!r}" for where, value, _ in self.rounded)
        return [
            f"{self.source}: {named}: up to {max(gap for *_, gap in self.rounded):.2g} rad from multiples of pi/12, "
            "kept as written, so the symbolic model carries their cos and sin (many times the terms); write the "
            "multiples (pi/2) if that is what they are"
        ]

    def payloads(self, raw: Any, frames: tuple[Frame, ...], where: str) -> tuple[Payload, ...]:
        """``payload``: one ``{frame, mass, com, inertia}`` mapping or a list of them."""
        if raw is None:
            return ()
        entries = raw if isinstance(raw, list) else [raw]
        numbers = {f.j for f in frames}
        out = []
        for i, entry in enumerate(entries):
            loc = f"{where}[{i}]" if isinstance(raw, list) else where
            item = self.mapping(entry, loc)
            self.keys(item, loc, ("frame", "mass"), ("com", "inertia"))
            frame = self.integer(item["frame"], f"{loc}.frame")
            if frame not in numbers:
                raise self.fail(f"{loc}.frame", f"no frame {frame} (frames are {min(numbers)}..{max(numbers)})")
            mass = self.real(item["mass"], f"{loc}.mass")
            if mass < 0:
                raise self.fail(f"{loc}.mass", f"a mass must not be negative, got {mass:g}")
            com = self.vector(item.get("com", [0, 0, 0]), f"{loc}.com", 3)
            inertia = self.vector(item.get("inertia", [0, 0, 0, 0, 0, 0]), f"{loc}.inertia", 6)
            payload = Payload(frame, mass, (com[0], com[1], com[2]), tuple(inertia), self.source)  # type: ignore[arg-type]
            if np.min(np.linalg.eigvalsh(payload.tensor())) < -1e-12 * max(1.0, float(np.abs(inertia).max())):
                raise self.fail(f"{loc}.inertia", "the inertia about the centre of mass is not positive semidefinite")
            out.append(payload)
        return tuple(out)

    def base(self, raw: Any) -> np.ndarray:
        """``base: {xyz: [x, y, z], rpy: [roll, pitch, yaw]}``, ʷT₀ = Trans(xyz) Rz(yaw) Ry(pitch) Rx(roll)
        (URDF's origin convention: roll, pitch, yaw about the fixed x, y, z axes; angles may be
        expressions such as pi/2, rounded as the frames' angles are). Absent: the identity."""
        T = np.eye(4)
        if raw is None:
            return T
        section = self.mapping(raw, "base")
        self.keys(section, "base", (), BASE_KEYS)
        xyz = self.vector(section.get("xyz", [0, 0, 0]), "base.xyz", 3)
        rpy_raw = section.get("rpy", [0, 0, 0])
        if not isinstance(rpy_raw, list) or len(rpy_raw) != 3:
            raise self.fail("base.rpy", "expected a list of 3 angles [roll, pitch, yaw]")
        roll, pitch, yaw = (
            float(self.angle(a, f"base.rpy[{i}]", set(), symbolic=False)) for i, a in enumerate(rpy_raw)
        )
        values = []
        for angle in (roll, pitch, yaw):
            c, s = math.cos(angle), math.sin(angle)
            values.append((0.0 if abs(c) < 1e-15 else c, 0.0 if abs(s) < 1e-15 else s))
        (cr, sr), (cp, sp_), (cy, sy) = values
        Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
        Ry = np.array([[cp, 0, sp_], [0, 1, 0], [-sp_, 0, cp]])
        Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
        T[:3, :3] = Rz @ Ry @ Rx
        T[:3, 3] = xyz
        return T

    def count_joints(self, frame_list: list) -> int:
        n = 0
        for i, raw in enumerate(frame_list):
            f = self.mapping(raw, f"frames[{i}]")
            sigma = f.get("sigma")
            if sigma in (0, 1) and not isinstance(sigma, bool):
                n += 1
        return n

    def geometry(self, raw: Any, joint_names: set[str]) -> tuple[dict[str, sp.Expr], dict[str, float]]:
        """Geometry names → expressions (possibly of other names) → numeric values."""
        geo = self.mapping(raw, "geometry")
        names: set[str] = set()
        for key in geo:
            loc = f"geometry.{key}"
            if not isinstance(key, str) or not _IDENTIFIER.match(key):
                raise self.fail(loc, "a geometry name must be an identifier")
            if key in RESERVED or key in joint_names or _JOINT_NAME.match(key):
                raise self.fail(loc, f"'{key}' is reserved (pi, sin, cos, sqrt, joint variables)")
            if _GRAVITY_NAME.match(key) or _PARAMETER_NAME.match(key):
                raise self.fail(loc, f"'{key}' is reserved for gravity or inertial parameter names")
            names.add(key)
        exprs = {k: self.expression(v, f"geometry.{k}", names - {k}) for k, v in geo.items()}
        values: dict[str, float] = {}
        visiting: set[str] = set()

        def resolve(key: str) -> float:
            if key in values:
                return values[key]
            if key in visiting:
                raise self.fail(f"geometry.{key}", "circular definition")
            visiting.add(key)
            expr = exprs[key]
            subs = {s: resolve(s.name) for s in expr.free_symbols}
            value = complex(sp.N(expr.subs(subs), 17))
            if abs(value.imag) > 0 or not math.isfinite(value.real):
                raise self.fail(f"geometry.{key}", f"value is not a finite real number ({value})")
            values[key] = value.real
            visiting.discard(key)
            return value.real

        for key in sorted(exprs):
            resolve(key)
        return exprs, values

    def frames(self, frame_list: list, n: int, geometry_expr: dict, geometry: dict[str, float]) -> tuple[Frame, ...]:
        joint_names = {f"q{k}" for k in range(1, n + 1)}
        names = set(geometry) | joint_names
        seen: dict[int, int] = {}
        frames: list[Frame] = []
        for i, raw in enumerate(frame_list):
            loc = f"frames[{i}]"
            f = self.mapping(raw, loc)
            self.keys(f, loc, FRAME_REQUIRED, FRAME_OPTIONAL)
            j = self.integer(f["j"], f"{loc}.j")
            if j in seen:
                raise self.fail(f"{loc}.j", f"duplicate j={j} (also frames[{seen[j]}])")
            seen[j] = i
            if j != i + 1:
                raise self.fail(f"{loc}.j", f"frames must be listed as j = 1, 2, 3, ...; expected j={i + 1}, got {j}")
            sigma = self.integer(f["sigma"], f"{loc}.sigma")
            if sigma not in (0, 1, 2):
                raise self.fail(f"{loc}.sigma", f"must be 0 (revolute), 1 (prismatic) or 2 (fixed), got {sigma}")
            if sigma != 2 and j > n:
                raise self.fail(f"{loc}.sigma", "moving frames (sigma 0/1) must come before fixed frames (sigma 2)")
            mu = self.integer(f["mu"], f"{loc}.mu")
            if mu not in (0, 1):
                raise self.fail(f"{loc}.mu", f"must be 0 or 1, got {mu}")
            if sigma == 2 and mu != 0:
                raise self.fail(f"{loc}.mu", "a fixed frame (sigma 2) cannot be actuated (mu must be 0)")
            ant = self.integer(f["ant"], f"{loc}.ant")
            if ant < 0 or ant >= j:
                raise self.fail(f"{loc}.ant", f"ant={ant} must name an earlier frame (0..{j - 1})")
            if sigma != 2 and ant != j - 1:
                raise self.fail(
                    f"{loc}.ant",
                    f"ant={ant}: only serial chains are supported (a moving frame hangs from frame {j - 1}); "
                    "tree and closed-loop structures are not supported yet",
                )
            slots = {}
            for key in ("gamma", "b", "alpha", "d", "theta", "r"):
                read = self.angle if key in ("gamma", "alpha", "theta") else self.expression
                slots[key] = read(f.get(key, 0), f"{loc}.{key}", names)
            slope = self.joint_slot(slots, loc, j, sigma, joint_names)
            numeric = {}
            q_zero = {sp.Symbol(q, real=True): sp.Integer(0) for q in joint_names}
            geo_subs = {sp.Symbol(k, real=True): v for k, v in geometry.items()}
            for key, expr in slots.items():
                numeric[key] = float(sp.N(expr.xreplace(q_zero).xreplace(geo_subs), 17))
                if not math.isfinite(numeric[key]):
                    raise self.fail(f"{loc}.{key}", "value is not finite")
            frames.append(
                Frame(
                    j=j,
                    ant=ant,
                    sigma=sigma,
                    mu=mu,
                    **slots,
                    gamma_value=numeric["gamma"],
                    b_value=numeric["b"],
                    alpha_value=numeric["alpha"],
                    d_value=numeric["d"],
                    theta_value=numeric["theta"],
                    r_value=numeric["r"],
                    slope=slope,
                )
            )
        if n == 0:
            raise self.fail("frames", "no moving frame (sigma 0 or 1): nothing to model")
        return tuple(frames)

    def joint_slot(self, slots: dict, loc: str, j: int, sigma: int, joint_names: set[str]) -> int:
        """Check that q_j appears only, affinely with slope ±1, in its own frame's joint slot."""
        own = sp.Symbol(f"q{j}", real=True)
        slot = {0: "theta", 1: "r"}.get(sigma)
        for key, expr in slots.items():
            qs = sorted(s.name for s in expr.free_symbols if s.name in joint_names)
            if not qs:
                continue
            if sigma == 2:
                raise self.fail(
                    f"{loc}.{key}", f"{qs[0]} in a fixed frame (sigma 2): fixed frames have no joint variable"
                )
            wrong = [q for q in qs if q != own.name]
            if wrong:
                raise self.fail(f"{loc}.{key}", f"{wrong[0]} belongs to frame {wrong[0][1:]}, not frame {j}")
            if key != slot:
                kind = "revolute" if sigma == 0 else "prismatic"
                raise self.fail(f"{loc}.{key}", f"{own} in '{key}': a {kind} joint variable goes in '{slot}'")
        if slot is None:
            return 0
        expr = slots[slot]
        if own not in expr.free_symbols:
            raise self.fail(f"{loc}.{slot}", f"the joint variable {own} must appear in '{slot}'")
        slope = sp.simplify(sp.diff(expr, own))
        if slope not in (1, -1):
            raise self.fail(f"{loc}.{slot}", f"'{expr}' is not affine in {own} with slope +1 or -1 (slope {slope})")
        return int(slope)

    def inertia(self, raw: Any, n: int) -> tuple[BodyInertia, ...]:
        section = self.mapping(raw, "inertia")
        bodies: dict[int, BodyInertia] = {}
        for key, value in section.items():
            j = self.body_key(key, "inertia", n)
            loc = f"inertia.{j}"
            params = self.mapping(value, loc)
            self.keys(params, loc, INERTIA_KEYS, ("Ia",))
            nums = {k: self.real(params[k], f"{loc}.{k}") for k in (*INERTIA_KEYS, "Ia") if k in params}
            if nums["M"] < 0:
                raise self.fail(f"{loc}.M", f"negative mass {nums['M']}")
            if nums.get("Ia", 0.0) < 0:
                raise self.fail(f"{loc}.Ia", f"negative rotor inertia {nums['Ia']}")
            body = BodyInertia(j=j, **nums)
            self.check_physical(body, loc)
            bodies[j] = body
        for j in range(1, n + 1):
            if j not in bodies:
                raise self.fail("inertia", f"missing body {j} (every body 1..{n} needs parameters)")
        return tuple(bodies[j] for j in range(1, n + 1))

    def check_physical(self, body: BodyInertia, loc: str) -> None:
        """Warn (not fail) when the inertia about the CoM is not physically realisable."""
        scale = max(np.abs(body.tensor()).max(), 1e-300)
        if body.M == 0:
            if np.any(body.first_moment() != 0):
                self.warnings.append(f"{self.source}: {loc}: first moment without mass (M = 0)")
            tensor = body.tensor()
        else:
            tensor = body.tensor_about_com()
        eig = np.linalg.eigvalsh(tensor)
        tol = 1e-9 * scale
        if eig[0] < -tol:
            self.warnings.append(
                f"{self.source}: {loc}: inertia about the centre of mass is not positive "
                f"semidefinite (eigenvalues {', '.join(f'{e:.6g}' for e in eig)})"
            )
        elif eig[0] + eig[1] < eig[2] - tol:
            self.warnings.append(
                f"{self.source}: {loc}: principal moments about the centre of mass break the "
                f"triangle inequality ({eig[0]:.6g} + {eig[1]:.6g} < {eig[2]:.6g})"
            )

    def friction(self, raw: Any, location: str, n: int) -> tuple[Friction, ...]:
        if raw is None:
            return tuple(Friction() for _ in range(n))
        section = self.mapping(raw, location)
        result = {j: Friction() for j in range(1, n + 1)}
        for key, value in section.items():
            j = self.body_key(key, location, n)
            loc = f"{location}.{j}"
            params = self.mapping(value, loc)
            self.keys(params, loc, (), ("Fc", "Fv"))
            nums = {k: self.real(v, f"{loc}.{k}") for k, v in params.items()}
            for k, v in nums.items():
                if v < 0:
                    raise self.fail(f"{loc}.{k}", f"negative friction coefficient {v}")
            result[j] = Friction(**nums)
        return tuple(result[j] for j in range(1, n + 1))

    def limits(self, raw: Any, n: int, frames: tuple[Frame, ...]) -> Limits:
        section = self.mapping(raw, "limits")
        self.keys(section, "limits", LIMIT_KEYS)
        boxes = {}
        for key in LIMIT_KEYS:
            loc = f"limits.{key}"
            value = section[key]
            if not isinstance(value, list):
                raise self.fail(loc, f"expected a list of {n} [lo, hi] pairs, got {_type_name(value)}")
            if len(value) != n:
                raise self.fail(loc, f"expected {n} [lo, hi] pairs (one per joint), got {len(value)}")
            pairs = []
            for i, pair in enumerate(value):
                lo, hi = self.vector(pair, f"{loc}[{i}]", 2)
                if lo >= hi:
                    raise self.fail(f"{loc}[{i}]", f"lo {lo} must be < hi {hi} (joint {i + 1})")
                pairs.append((lo, hi))
            boxes[key] = tuple(pairs)
        return Limits(**boxes)

    def drives(self, raw: Any, n: int) -> Drives:
        section = self.mapping(raw, "drives")
        self.keys(section, "drives", DRIVE_REQUIRED, DRIVE_OPTIONAL)
        ratio_raw = section["ratio"]
        if not isinstance(ratio_raw, list) or len(ratio_raw) != n:
            raise self.fail("drives.ratio", f"expected an {n}x{n} gear matrix (a list of {n} rows)")
        ratio = tuple(self.vector(row, f"drives.ratio[{i}]", n) for i, row in enumerate(ratio_raw))
        matrix = np.array(ratio)
        if not np.all(np.isfinite(matrix)) or np.linalg.matrix_rank(matrix) < n or np.linalg.cond(matrix) > 1e12:
            raise self.fail("drives.ratio", "the gear matrix N is singular (theta_l = N^-1 theta needs it invertible)")
        rotor = self.vector(section["rotor_inertia"], "drives.rotor_inertia", n)
        stiffness = self.vector(section["stiffness"], "drives.stiffness", n)
        damping = self.vector(section.get("damping", [0.0] * n), "drives.damping", n)
        kt = self.vector(section["torque_constant"], "drives.torque_constant", n)
        for name, values, strict in (
            ("rotor_inertia", rotor, False),
            ("stiffness", stiffness, True),
            ("damping", damping, False),
            ("torque_constant", kt, True),
        ):
            for i, v in enumerate(values):
                if v < 0 or (strict and v == 0):
                    what = "must be positive" if strict else "must not be negative"
                    raise self.fail(f"drives.{name}[{i}]", f"{what}, got {v} (joint {i + 1})")
        friction = self.friction(section.get("friction"), "drives.friction", n)
        raw_poles = section.get("cascade_poles", [-15.0, -50.0, -80.0])
        if not isinstance(raw_poles, list) or any(isinstance(p, bool) for p in raw_poles):
            raise self.fail("drives.cascade_poles", "expected a list of 3 poles (rad/s; a complex pair as -27+20j)")
        try:
            poles = cascade_poles(raw_poles)
        except ValueError as error:
            raise self.fail("drives.cascade_poles", str(error)) from None
        path = self.correction_path(section.get("correction_path"))
        return Drives(ratio, rotor, stiffness, damping, kt, friction, poles, path)

    def correction_path(self, raw: Any) -> CorrectionPath:
        """drives.correction_path: {delay_cycles, omega, xi, x: {omega, xi}, y: {omega, xi}} (all
        optional; none by default; x and y: low-passes of those directions of their own)."""
        if raw is None:
            return CorrectionPath()
        loc = "drives.correction_path"
        section = self.mapping(raw, loc)
        self.keys(section, loc, (), ("delay_cycles", "omega", "xi", "x", "y"))
        delay = self.integer(section.get("delay_cycles", 0), f"{loc}.delay_cycles")
        if not 0 <= delay <= 50:
            raise self.fail(f"{loc}.delay_cycles", f"expected 0..50 whole 12 ms cycles, got {delay}")
        omega, xi = self.low_pass(section, loc)
        own = {}
        for direction in ("x", "y"):
            if direction in section:
                where = f"{loc}.{direction}"
                part = self.mapping(section[direction], where)
                self.keys(part, where, ("omega",), ("xi",))
                own[direction] = self.low_pass(part, where)
        return CorrectionPath(delay, omega, xi, own.get("x"), own.get("y"))

    def low_pass(self, section: dict, loc: str) -> tuple[float, float]:
        """(omega, xi) of a correction path's low-pass (omega 0: none)."""
        omega = self.real(section.get("omega", 0.0), f"{loc}.omega")
        if omega < 0:
            raise self.fail(f"{loc}.omega", f"the low-pass's natural frequency must not be negative, got {omega}")
        xi = self.real(section.get("xi", 1.0), f"{loc}.xi")
        if xi <= 0:
            raise self.fail(f"{loc}.xi", f"the low-pass's damping ratio must be positive, got {xi}")
        if omega == 0 and "xi" in section:
            raise self.fail(f"{loc}.xi", "a damping ratio needs the low-pass's omega (rad/s)")
        return omega, xi

    def joint_torques(self, raw: Any, n: int, joint_names: set[str], geometry: dict[str, float]) -> dict[int, sp.Expr]:
        if raw is None:
            return {}
        section = self.mapping(raw, "joint_torques")
        result = {}
        for key, value in section.items():
            j = self.body_key(key, "joint_torques", n)
            result[j] = self.expression(value, f"joint_torques.{j}", joint_names | set(geometry))
        return dict(sorted(result.items()))


def _type_name(value: Any) -> str:
    if value is None:
        return "nothing (null)"
    return {
        dict: "a mapping",
        list: "a list",
        str: "a string",
        bool: "a boolean",
        int: "an integer",
        float: "a number",
    }.get(type(value), type(value).__name__)
