"""``fswgen import urdf``: a URDF's serial chain as a robot file (MDH frames, SYMORO parameters).

The URDF is read by yourdfpy (a maintained parser on PyPI; meshes are not loaded); a xacro file
is expanded first by ROS's xacro (:mod:`fswgen.robot.xacro_files`: ``xacro_args``, packages found
without ROS). From the base link to the tip link:

- the moving joints (revolute, continuous, prismatic) become MDH joint frames by
  :func:`fswgen.robot.mdh_frames.frame_poses` on their axes at q = 0, z_j along the URDF axis, so
  the imported q_j is the URDF joint value; frame 0 coincides with frame 1 at q = 0 and its pose in
  the base link is the robot file's ``base``; gravity is [0, 0, −9.81] in the URDF's root link
  (as Pinocchio and ROS take it), written in the base link's frame: for a ``--base`` inside the
  tree, with the joints above it at 0 (a warning names the moving ones);
- fixed joints are merged: every link rigidly carried by moving body j (fixed joints, and
  side branches whose moving joints are locked at 0, with a warning) is lumped into body j's
  SYMORO standard parameters about O_j in frame j (the parallel-axis theorem on each inertial);
- the tool frame (``--tool-frame``, default the tip link) becomes a fixed frame (sigma 2), the
  last; so does every other link fixed to the last moving body (the tip's fixed frames: ``tool0``,
  a flange, a sensor), before it, each named in a comment, for ``fk --frame`` and payloads (a link
  whose frame is the last joint frame itself needs none);
- joint origins' angles (the rpy of ``<origin>``) within ``snap_angles`` rad of a multiple of π/12
  are read as that multiple: URDFs print π/2 as 1.5708, 3.7e-6 rad off, and such an angle, kept,
  puts its cos and sin into the symbolic model as constants (example-robot-data's xArm7: M and G
  expand to 372,000 terms where the multiples give 4,500). Without it, angles from 1e-9 to
  ``NEAR_ANGLE`` rad off a multiple get a warning that names the joints and the option;
- limits from ``<limit>`` (continuous joints: ±π), accelerations from ``qdd_limit``;
  ``<dynamics damping friction>`` become Fv and Fc. A joint whose ``<limit>`` gives no range
  (missing, or lower = upper: CAD exporters write ``lower="0" upper="0" velocity="0"``) or no
  velocity is refused unless ``q_limit`` or ``qd_limit`` is given, which then stands in for it,
  with a warning and a note in the robot file.

Refused, with the joint or link named: mimic, floating and planar joints on the chain, a tree whose
chain is ambiguous without ``--tip``, a moving body without inertial or mass (on its link or a link
fixed to it), negative masses. Zero-mass dummy links (``ee_link``, ``tool0``) are common and add
nothing.
"""

from __future__ import annotations

import io
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fswgen.errors import FswgenError
from fswgen.robot.chain_builder import JointSpec, Part, build_chain
from fswgen.robot.mdh_frames import NEAR_ANGLE, nearest_multiple
from fswgen.robot.robot_writer import ANGLE_SNAP, ChainDescription, identifier, rpy_angles

MOVING = ("revolute", "continuous", "prismatic")
DEFAULT_QDD_LIMIT = 10.0
"""rad/s² (m/s² for prismatic joints): URDF has no acceleration limits."""


class UrdfImportError(FswgenError):
    """A URDF that cannot become a robot file: names the file and the joint or link."""


@dataclass
class UrdfImport:
    """The imported chain, the link frames' constant offsets from the MDH frames (for checks:
    ʷT_link(q) = ʷT_j(q) · offsets[link][1], j = offsets[link][0]) and the warnings."""

    chain: ChainDescription
    offsets: dict[str, tuple[int, np.ndarray]] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    frames: dict[str, int] = field(default_factory=dict)  # link fixed to body n → the frame that is its frame


def _load(path: Path, xacro_args: dict[str, str] | None, package_dirs: Sequence[Path], warnings: list[str]):
    """The URDF at ``path`` read by yourdfpy; a xacro file is expanded first (xacro_files)."""
    import logging

    import yourdfpy

    from fswgen.robot.xacro_files import expand_xacro, is_xacro

    if not path.is_file():
        raise UrdfImportError(f"{path}: no such file")
    text = path.read_text(encoding="utf-8", errors="replace")
    source: Path | io.StringIO = path
    if is_xacro(text):
        expanded, messages = expand_xacro(path, xacro_args or {}, package_dirs)
        warnings.extend(messages)
        source = io.StringIO(expanded)
    elif xacro_args or package_dirs:
        option = "--xacro-arg" if xacro_args else "--package-dir"
        raise UrdfImportError(f"{path}: {option}: not a xacro file (a URDF takes no xacro arguments or packages)")
    log = logging.getLogger("yourdfpy")
    level, log.level = log.level, logging.CRITICAL  # its own messages would break the one-line error
    try:
        return yourdfpy.URDF.load(
            str(source) if isinstance(source, Path) else source,
            build_scene_graph=False,
            load_meshes=False,
            build_collision_scene_graph=False,
            load_collision_meshes=False,
        ).robot
    except Exception as exc:  # the parser's own errors: XML syntax, missing attributes
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise UrdfImportError(f"{path}: not a readable URDF: {message}") from None
    finally:
        log.setLevel(level)


def _number(value, default: float = 0.0) -> float:
    return default if value is None else float(value)


def _origins(urdf, snap_angles: float | None) -> tuple[dict[str, np.ndarray], dict[str, float], dict[str, float]]:
    """(origins, near, moved): each joint's ``<origin>`` as a 4×4 matrix, its roll, pitch, yaw
    within ``snap_angles`` of a multiple of π/12 read as that multiple; the joints with angles
    between ``ANGLE_SNAP`` and ``NEAR_ANGLE`` of one that were kept, and those that were read so,
    each with its largest gap."""
    from scipy.spatial.transform import Rotation

    out: dict[str, np.ndarray] = {}
    near: dict[str, float] = {}
    moved: dict[str, float] = {}
    for j in urdf.joints:
        origin = np.asarray(j.origin if j.origin is not None else np.eye(4), float)
        rpy = rpy_angles(origin[:3, :3])
        nearest = [nearest_multiple(angle) for angle in rpy]
        snap = [snap_angles is not None and gap <= snap_angles for _, gap in nearest]
        kept = [gap for (_, gap), s in zip(nearest, snap, strict=True) if ANGLE_SNAP < gap <= NEAR_ANGLE and not s]
        read = [gap for (_, gap), s in zip(nearest, snap, strict=True) if gap > ANGLE_SNAP and s]
        if read:
            multiples = [k * math.pi / 12 if s else a for (k, _), s, a in zip(nearest, snap, rpy, strict=True)]
            origin = origin.copy()
            origin[:3, :3] = Rotation.from_euler("xyz", multiples).as_matrix()  # R = Rz(y) Ry(p) Rx(r)
            moved[j.name] = max(read)
        if kept:
            near[j.name] = max(kept)
        out[j.name] = origin
    return out, near, moved


def _angle_warnings(
    path: Path, snap_angles: float | None, near: dict[str, float], moved: dict[str, float]
) -> list[str]:
    """The warnings of :func:`_origins`' findings (``near``: the chain's joints only, whose origins
    make the frames; the others only move inertial parameters)."""
    out = []
    if moved:
        names = ", ".join(f"'{name}'" for name in moved)
        out.append(
            f"{path.name}: --snap-angles {snap_angles:g}: the origin angles of joint(s) {names} read as multiples "
            f"of pi/12 (moved by up to {max(moved.values()):.2g} rad)"
        )
    if near:
        names = ", ".join(f"'{name}'" for name in near)
        gap = max(near.values())
        out.append(
            f"{path.name}: joint(s) {names}: origin angles up to {gap:.2g} rad from multiples of pi/12, kept as "
            "written, so the symbolic model carries their cos and sin (many times the terms); "
            f"--snap-angles {10.0 ** math.ceil(math.log10(gap)):g} reads them as the multiples"
        )
    return out


def import_urdf(
    path: str | Path,
    base: str | None = None,
    tip: str | None = None,
    tool_frame: str | None = None,
    qdd_limit: float = DEFAULT_QDD_LIMIT,
    name: str | None = None,
    q_limit: tuple[float, float] | None = None,
    qd_limit: float | None = None,
    xacro_args: dict[str, str] | None = None,
    package_dirs: Sequence[Path] = (),
    snap_angles: float | None = None,
) -> UrdfImport:
    """Read the URDF at ``path`` and convert the chain from ``base`` (default: the root link) to
    ``tip`` (default: the end of the only chain of moving joints) into a robot description;
    ``q_limit`` and ``qd_limit`` stand in for the position ranges and velocity limits the URDF
    leaves empty; ``xacro_args`` and ``package_dirs`` serve a xacro file's ``<xacro:arg>`` and
    ``$(find PKG)``; ``snap_angles`` (rad) reads joint origins' angles that close to a multiple of
    π/12 as that multiple."""
    path = Path(path)
    if snap_angles is not None and not 0.0 < snap_angles <= NEAR_ANGLE:
        raise UrdfImportError(
            f"{path}: --snap-angles: {snap_angles:g} rad is not in (0, {NEAR_ANGLE:g}]: it reads rounded angles "
            "(1.5708 for pi/2), it does not move designed ones"
        )
    warnings: list[str] = []
    urdf = _load(path, xacro_args, package_dirs, warnings)
    origins, near, moved = _origins(urdf, snap_angles)
    links = {link.name: link for link in urdf.links}
    parent_joint = {j.child: j for j in urdf.joints}
    children: dict[str, list] = {}
    for j in urdf.joints:
        children.setdefault(j.parent, []).append(j)
    roots = [name_ for name_ in links if name_ not in parent_joint]
    if len(roots) != 1:
        raise UrdfImportError(f"{path}: expected one root link, found {', '.join(roots) or 'none'}")
    base = base or roots[0]
    for option, link in (("--base", base), ("--tip", tip), ("--tool-frame", tool_frame)):
        if link is not None and link not in links:
            raise UrdfImportError(f"{path}: {option}: no link '{link}'")

    def path_to(end: str) -> list:
        out, link = [], end
        while link != base:
            if link not in parent_joint:
                raise UrdfImportError(f"{path}: link '{end}' does not descend from the base link '{base}'")
            joint = parent_joint[link]
            out.append(joint)
            link = joint.parent
        return out[::-1]

    if tip is None:
        tip = _default_tip(path, base, children, path_to)
    chain_joints = path_to(tip)
    for j in chain_joints:
        if j.type in ("floating", "planar"):
            raise UrdfImportError(f"{path}: joint '{j.name}': {j.type} joints are not supported on the chain")
        if j.mimic is not None and j.type in MOVING:
            raise UrdfImportError(
                f"{path}: joint '{j.name}': mimic joints (of '{j.mimic.joint}') are not supported on the chain"
            )
    moving = [j for j in chain_joints if j.type in MOVING]
    if not moving:
        raise UrdfImportError(f"{path}: no moving joint between '{base}' and '{tip}'")
    on_chain = {j.name for j in chain_joints}
    warnings += _angle_warnings(path, snap_angles, {k: v for k, v in near.items() if k in on_chain}, moved)

    # world (base link) poses at q = 0 of every link below the base
    pose = {base: np.eye(4)}
    order = [base]
    for link in order:
        for j in children.get(link, []):
            pose[j.child] = pose[link] @ origins[j.name]
            order.append(j.child)

    specs = []
    for j in moving:
        frame = pose[j.parent] @ origins[j.name]
        axis = np.asarray(j.axis if j.axis is not None else [1.0, 0.0, 0.0], float)
        if np.linalg.norm(axis) < 1e-12:
            raise UrdfImportError(f"{path}: joint '{j.name}': axis is zero")
        lower, upper, velocity = _limits(path, j, q_limit, qd_limit, warnings)
        friction = (
            _number(getattr(j.dynamics, "friction", None)) if j.dynamics else 0.0,
            _number(getattr(j.dynamics, "damping", None)) if j.dynamics else 0.0,
        )
        specs.append(
            JointSpec(
                frame[:3, 3],
                frame[:3, :3] @ (axis / np.linalg.norm(axis)),
                "prismatic" if j.type == "prismatic" else "revolute",
                (lower, upper),
                velocity,
                qdd_limit,
                friction,
                f"joint '{j.name}'",
            )
        )
    tool = tool_frame or tip
    if tool not in pose:
        raise UrdfImportError(f"{path}: --tool-frame: link '{tool}' does not descend from '{base}'")

    # which moving body carries each link: the last chain joint above it (side branches locked)
    chain_index = {j.name: k for k, j in enumerate(moving, start=1)}
    carrier = {base: 0}
    for link in order[1:]:
        j = parent_joint[link]
        carrier[link] = chain_index.get(j.name, carrier[j.parent])
        if j.type in MOVING and j.name not in chain_index:
            warnings.append(
                f"{path.name}: joint '{j.name}' is not on the chain to '{tip}': locked at 0 and lumped into "
                f"body {carrier[j.parent]}"
            )
    parts = []
    for link in order:
        inertial = links[link].inertial
        if carrier[link] == 0 or inertial is None:
            continue
        mass = _number(inertial.mass)
        if not mass >= 0 or not math.isfinite(mass):  # a zero-mass dummy link (ee_link, tool0) adds nothing
            raise UrdfImportError(f"{path}: link '{link}': inertial mass must not be negative, got {mass:g}")
        origin = np.asarray(inertial.origin if inertial.origin is not None else np.eye(4), float)
        parts.append(Part(carrier[link], mass, pose[link] @ origin, np.asarray(inertial.inertia, float), f"'{link}'"))
    # the tip's fixed frames: every link fixed to the last moving body (tool0, flange, sensors, the
    # tip itself), in the URDF's order, before the tool frame
    rigid = {moving[-1].child}
    for link in order:
        if link in parent_joint and parent_joint[link].type == "fixed" and parent_joint[link].parent in rigid:
            rigid.add(link)
    fixed = [link for link in order if link in rigid and link != tool]
    chain, F = build_chain(
        identifier(name or urdf.name),
        path.name,
        specs,
        parts,
        pose[tool],
        f"link '{tool}'",
        [(pose[link], f"link '{link}'") for link in fixed],
    )
    for k, body in enumerate(chain.bodies, start=1):
        if not body.mass > 0 and not np.any(body.tensor):
            raise UrdfImportError(
                f"{path}: link '{moving[k - 1].child}': a moving link needs an <inertial> with a positive mass "
                "(on it or on a link fixed to it)"
            )
    base_mass = sum(_number(links[link].inertial.mass) for link in order if carrier[link] == 0 and links[link].inertial)
    if base_mass:
        warnings.append(f"{path.name}: {base_mass:g} kg fixed to the base link does not move: left out")
    if base != roots[0]:
        chain.gravity = _gravity_in(base, parent_joint, origins, warnings, path)
    chain.notes = list(warnings)
    n = len(moving)
    frames: dict[str, int] = {}
    kept = []
    for (row, origin), link in zip(chain.fixed, fixed, strict=True):
        if np.allclose(row.transform(), np.eye(4), rtol=0.0, atol=1e-12):
            frames[link] = n  # the link's frame is frame n itself (the tip link of an exported URDF)
        else:
            frames[link] = n + 1 + len(kept)
            kept.append((row, origin))
    chain.fixed = kept
    frames[tool] = n + 1 + len(kept)
    result = UrdfImport(chain=chain, warnings=warnings, frames=frames)
    for link in order:
        k = carrier[link]
        result.offsets[link] = (k, np.linalg.inv(F[max(k, 1) - 1]) @ pose[link])
    return result


def _gravity_in(
    base: str, parent_joint: dict, origins: dict[str, np.ndarray], warnings: list[str], path: Path
) -> tuple[float, float, float]:
    """Gravity, [0, 0, −9.81] in the URDF's root link, in the frame of the inner link ``base``,
    the joints from the root to it at 0; a warning names those on which it depends (revolute
    joints whose axis is not vertical; floating and planar joints)."""
    above, link = [], base
    while link in parent_joint:
        above.append(parent_joint[link])
        link = parent_joint[link].parent
    rotation, depends = np.eye(3), []
    for joint in reversed(above):  # root to base
        rotation = rotation @ origins[joint.name][:3, :3]
        axis = rotation @ np.asarray(joint.axis if joint.axis is not None else [1.0, 0.0, 0.0], float)
        tilted = np.linalg.norm(np.cross(axis, [0.0, 0.0, 1.0])) > 1e-12 * np.linalg.norm(axis)
        if joint.type in ("floating", "planar") or (joint.type in ("revolute", "continuous") and tilted):
            depends.append(joint.name)
    if depends:
        names = ", ".join(f"'{name}'" for name in depends)
        warnings.append(f"{path.name}: gravity's direction in '{base}' is taken with joint(s) {names} above it at 0")
    g = rotation.T @ np.array([0.0, 0.0, -9.81])
    return (float(g[0]), float(g[1]), float(g[2]))


def _limits(
    path: Path, joint, q_limit: tuple[float, float] | None, qd_limit: float | None, warnings: list[str]
) -> tuple[float, float, float]:
    """The joint's position range and velocity limit: ``<limit>``'s, a full turn for a continuous
    joint, ``q_limit`` or ``qd_limit`` where the URDF leaves them empty (a warning says so)."""
    limit = joint.limit
    missing = limit is None or limit.lower is None or limit.upper is None
    if joint.type == "continuous":
        lower, upper = -math.pi, math.pi
    elif missing or float(limit.lower) == float(limit.upper):
        given = "no <limit lower upper>" if missing else f"an empty range (lower = upper = {float(limit.lower):g})"
        if q_limit is None:
            raise UrdfImportError(f"{path}: joint '{joint.name}': {given}: give --q-limit LOWER UPPER")
        lower, upper = q_limit
        warnings.append(f"{path.name}: joint '{joint.name}' has {given}: --q-limit [{lower:g}, {upper:g}] used")
    else:
        lower, upper = float(limit.lower), float(limit.upper)
        if not lower < upper:
            raise UrdfImportError(f"{path}: joint '{joint.name}': limit lower {lower:g} is not below upper {upper:g}")
    velocity = _number(limit.velocity if limit is not None else None)
    if velocity < 0 or not math.isfinite(velocity):
        raise UrdfImportError(f"{path}: joint '{joint.name}': <limit velocity> must be positive, got {velocity:g}")
    if velocity == 0:
        if qd_limit is None:
            raise UrdfImportError(f"{path}: joint '{joint.name}': no <limit velocity> (or 0): give --qd-limit")
        velocity = qd_limit
        warnings.append(f"{path.name}: joint '{joint.name}' has no velocity limit: --qd-limit {velocity:g} used")
    return lower, upper, velocity


def _default_tip(path: Path, base: str, children: dict, path_to) -> str:
    """The end of the chain: the leaf links with the most moving joints above them must share one
    set of moving joints (then the deepest link after them carried by fixed joints only is not
    needed: the last moving joint's child is the tip); otherwise ``--tip`` is needed."""
    leaves, stack = [], [base]
    while stack:
        link = stack.pop()
        below = children.get(link, [])
        if not below:
            leaves.append(link)
        stack.extend(j.child for j in below)
    chains = {leaf: tuple(j.name for j in path_to(leaf) if j.type in MOVING) for leaf in leaves}
    longest = max(len(c) for c in chains.values())
    ends = sorted({c for c in chains.values() if len(c) == longest})
    if len(ends) > 1 or longest == 0:
        candidates = sorted(leaf for leaf, c in chains.items() if len(c) == longest)
        raise UrdfImportError(
            f"{path}: the chain is ambiguous: give --tip (one of the link(s) {', '.join(candidates)})"
        )
    (end,) = ends
    for leaf in sorted(leaves):
        for j in path_to(leaf):
            if j.name == end[-1]:
                return j.child
    raise AssertionError("unreachable")


__all__ = ["DEFAULT_QDD_LIMIT", "UrdfImport", "UrdfImportError", "import_urdf"]
