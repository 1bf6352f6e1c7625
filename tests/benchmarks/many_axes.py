"""`make bench`: the symbolic core on 7–9 axes, as ratios against the KR500 derived in the same run.

Each robot is derived, simplified (kt 5 %, kp 1 %, over its joint limits) and emitted in a fresh
process, whose CPU time and peak resident memory are reported (the derivation's time: the least of
REPEATS fresh runs):

- the Panda (7 axes), imported from example-robot-data's URDF by ``fswgen import urdf``;
- the KR500 on a linear track (7 axes: a prismatic carriage along x0, then the KR500);
- a 9-axis chain: the track, the KR500 and a 2-axis tilting head after its flange.

Beside the derivation: model.json's writing (what ``fswgen derive`` adds to it) and reading (what
every later command pays instead of deriving again). The derivation's output, H's harmonic form,
is printed beside each: the Panda's is 18x the KR500's,
which bounds its time ratio (docs/method.md, "Cost"); so is the derivation's CPU time per monomial
of its output's coefficients, which says how it scales with that size.

The track and head robots are composed here with fswgen's chain builder from the KR500's joint
axes and bodies at q = 0 (the carriage: 800 kg; the head: two 40 kg links, chosen).
"""

from __future__ import annotations

import importlib.metadata
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
GOAL_TIME_RATIO, GOAL_RSS_MB = 3.0, 1024.0
"""Issue: a 7-axis arm derives in at most 3x the KR500's time and 1 GB peak memory."""
REPEATS = 3
"""Derivations of each robot, each in a fresh process; the least CPU time is the one reported (on a
shared machine one run moves by up to a third)."""

CHILD = r"""
import json, resource, sys, time
from fswgen.robot import load_robot
from fswgen.dynamics.model import derive_model
from fswgen.simplify.box import box_from_limits
from fswgen.simplify.steps import Settings, simplify
from fswgen.emit.program import emit_model
from fswgen.dynamics.allocation import fewer_collections
from fswgen.dynamics.model import Component, Term
@fewer_collections()
def output_floor(model):
    # CPU-s to build the derived model's objects again from its own: the least any derivation
    # producing this IR spends, whatever its algorithm (each polynomial copied, no arithmetic).
    start = cpu()
    for name, c in model.components.items():
        terms = tuple(Term(t.k, t.qp, t.qd, t.cos.new(t.cos), t.sin.new(t.sin)) for t in c.terms)
        form = c.expanded_form.new(c.expanded_form) if c.expanded_form is not None else None
        Component(name, terms, c.expanded, c.compressed, form)
    return cpu() - start
def cpu():  # this process and its finished workers (the harmonic stage forks a pool)
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime
robot = load_robot(sys.argv[1])
out = {"n": robot.n, "stages": []}
marks = []
start, wall = cpu(), time.perf_counter()
model = derive_model(robot, progress=lambda text: marks.append((text, cpu())))
end = cpu()
out["derive_s"] = end - start
out["derive_wall_s"] = time.perf_counter() - wall
out["stages"] = [(text, later - at) for (text, at), later in zip(marks, [m[1] for m in marks[1:]] + [end], strict=True)]
out["output_s"] = output_floor(model)
out["terms_H"] = sum(c.expanded for name, c in model.components.items() if name.startswith("H"))
out["harmonic_H"] = sum(c.compressed for name, c in model.components.items() if name.startswith("H"))
out["monomials"] = sum(len(t.cos) + len(t.sin) for c in model.components.values() for t in c.terms)
if sys.argv[2] == "all":
    start = cpu()
    result = simplify(model, box_from_limits(robot), Settings())
    out["simplify_s"] = cpu() - start
    start = cpu()
    emit_model(model, result)
    out["emit_s"] = cpu() - start
def peak_mb():
    # this program's own high-water mark: Linux carries ru_maxrss over exec, so it would include
    # the memory of whatever process started this one (make bench's, after its other benchmarks)
    try:
        with open("/proc/self/status") as status:
            return next(int(line.split()[1]) for line in status if line.startswith("VmHWM:")) / 1024
    except (OSError, StopIteration):
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
out["rss_mb"] = peak_mb()
out["worker_rss_mb"] = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
if sys.argv[2] == "all":  # after the peak: the text and a second model are not the pipeline's
    # what `fswgen derive` adds to the derivation (model.json written) and what every later command
    # pays instead of it (model.json read back from the cache)
    from fswgen.dynamics.model_json import model_from_json, model_to_json
    from fswgen.io.files import dump_json
    start = cpu()
    text = dump_json(model_to_json(model))
    out["write_s"] = cpu() - start
    out["model_json_mb"] = len(text.encode("utf-8")) / 1e6
    start = cpu()
    model_from_json(json.loads(text), robot)
    out["read_s"] = cpu() - start
    del text
print(json.dumps(out))
"""


def _measure(robot_file: Path, stages: str) -> dict:
    result = subprocess.run(
        [sys.executable, "-c", CHILD, str(robot_file), stages], capture_output=True, text=True, check=False
    )
    if result.returncode != 0:
        return {"error": (result.stderr.strip().splitlines() or ["killed"])[-1]}
    return json.loads(result.stdout.strip().splitlines()[-1])


def _least_derivation(robot_file: Path, first: dict) -> dict:
    """``first`` (a whole run) with the derivation's time and stages of the fastest of REPEATS runs."""
    if "error" in first:
        return first
    runs = [first] + [_measure(robot_file, "derive") for _ in range(REPEATS - 1)]
    best = min((r for r in runs if "error" not in r), key=lambda r: r["derive_s"])
    return {**first, **{key: best[key] for key in ("derive_s", "derive_wall_s", "stages", "output_s")}}


def _per_monomial(got: dict) -> str:
    """The derivation's CPU time per monomial of its output's coefficients (its size)."""
    return f"{got['monomials']} coefficient monomials, {1e6 * got['derive_s'] / got['monomials']:.1f} us each"


def _model_json(got: dict, reference: dict | None = None) -> str:
    """model.json's size and the CPU time to write it and to read it back (the model cache)."""
    text = (
        f"model.json {got['model_json_mb']:.1f} MB: written in {got['write_s']:.2f} CPU-s, read back in "
        f"{got['read_s']:.2f} CPU-s"
    )
    if reference is None:
        return text
    derive_and_write = (got["derive_s"] + got["write_s"]) / (reference["derive_s"] + reference["write_s"])
    return f"{text} ({got['read_s'] / reference['read_s']:.1f}x the KR500's); derive + write {derive_and_write:.1f}x"


def _composed(folder: Path) -> dict[str, Path]:
    """The KR500 on a track (7 axes) and with a 2-axis head too (9 axes), as robot files."""
    from fswgen.kinematics.transforms import frame_transforms
    from fswgen.robot import load_robot
    from fswgen.robot.chain_builder import JointSpec, Part, build_chain
    from fswgen.robot.robot_writer import robot_yaml

    kr = load_robot(REPO / "robots" / "kr500_2mt.yaml")
    T = frame_transforms(kr, np.zeros(kr.n))
    out = {}
    for name, head in (("kr500_track", False), ("kr500_track_head", True)):
        joints = [JointSpec(np.zeros(3), np.array([1.0, 0, 0]), "prismatic", (0.0, 6.0), 1.0, 2.0, (0, 0), "track")]
        parts = [Part(1, 800.0, np.eye(4), np.diag([80.0, 120.0, 150.0]), "carriage")]
        for k, f in enumerate(kr.joint_frames):
            pose = T[f.j]
            joints.append(
                JointSpec(pose[:3, 3], f.slope * pose[:3, 2], "revolute", kr.limits.q[k], 1.0, 2.0, (0, 0), f"A{f.j}")
            )
            body = kr.inertia[k]
            com = body.center_of_mass() if body.M > 0 else np.zeros(3)
            at_com = pose.copy()
            at_com[:3, 3] = pose[:3, :3] @ com + pose[:3, 3]
            about = body.tensor_about_com() if body.M > 0 else body.tensor()
            parts.append(Part(k + 2, body.M, at_com, about, f"KR500 body {f.j}"))
        tool = T[kr.tool_frame]
        if head:
            for extra, axis in ((8, tool[:3, 0]), (9, tool[:3, 1])):
                joints.append(JointSpec(tool[:3, 3], axis, "revolute", (-1.5, 1.5), 1.0, 2.0, (0, 0), f"head {extra}"))
                parts.append(Part(extra, 40.0, tool, np.diag([0.8, 0.8, 0.4]), f"head link {extra}"))
        chain, _ = build_chain(name, "KR500", joints, parts, tool, "the KR500 tool frame")
        path = folder / f"{name}.yaml"
        path.write_text(robot_yaml(chain), encoding="utf-8")
        out[name] = path
    return out


def _panda(folder: Path) -> Path:
    from fswgen.robot.robot_writer import robot_yaml
    from fswgen.robot.urdf_import import import_urdf

    root = Path(str(importlib.metadata.distribution("example-robot-data").locate_file("cmeel.prefix")))
    urdf = root / "share/example-robot-data/robots/panda_description/urdf/panda.urdf"
    path = folder / "panda.yaml"
    path.write_text(robot_yaml(import_urdf(urdf, tip="panda_hand").chain), encoding="utf-8")
    return path


STAGES = {
    "Newton-Euler": "Newton-Euler",
    "harmonic": "harmonic M, G",
    "base": "base parameters, expanded H",
    "H": "Lagrange H, components",
}
"""Short names of derive_model's progress messages, by their first word."""


def _stages(got: dict, reference: dict) -> str:
    ref = {text.split()[0]: t for text, t in reference["stages"]}
    parts = []
    for text, t in got["stages"]:
        key = text.split()[0]
        ratio = f" ({t / ref[key]:.0f}x)" if ref.get(key) else ""
        parts.append(f"{STAGES.get(key, key)} {t:.2f}{ratio}")
    return ", ".join(parts)


def bench_many_axes() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        kr500 = REPO / "robots" / "kr500_2mt.yaml"
        reference = _least_derivation(kr500, _measure(kr500, "all"))
        print(
            f"KR500 (6 axes), the reference: derive {reference['derive_s']:.1f} CPU-s "
            f"({reference['derive_wall_s']:.1f} s wall), simplify {reference['simplify_s']:.1f} s, emit "
            f"{reference['emit_s']:.1f} s, peak {reference['rss_mb']:.0f} MB (largest worker "
            f"{reference['worker_rss_mb']:.0f} MB); H {reference['harmonic_H']} harmonic terms"
        )
        print(
            "  by stage, CPU-s: "
            + ", ".join(f"{STAGES.get(text.split()[0], text)} {t:.2f}" for text, t in reference["stages"])
            + f"; building its output objects alone takes {reference['output_s']:.2f} s; "
            + _per_monomial(reference)
        )
        print(f"  {_model_json(reference)}")
        robots = {"panda": _panda(folder), **_composed(folder)}
        for name, path in robots.items():
            got = _least_derivation(path, _measure(path, "all"))
            if "error" in got:
                print(f"{name}: failed: {got['error']}")
                continue
            ratio = got["derive_s"] / reference["derive_s"]
            goal = ""
            if name == "panda":
                met = ratio <= GOAL_TIME_RATIO and max(got["rss_mb"], got["worker_rss_mb"]) <= GOAL_RSS_MB
                goal = f"; goal <= {GOAL_TIME_RATIO:g}x and <= {GOAL_RSS_MB:.0f} MB: {'met' if met else 'NOT met'}"
            print(
                f"{name} ({got['n']} axes, H {got['terms_H']} expanded terms, {got['harmonic_H']} harmonic: "
                f"{got['harmonic_H'] / reference['harmonic_H']:.1f}x the KR500's): derive {got['derive_s']:.1f} CPU-s, "
                f"{got['derive_wall_s']:.1f} s wall (ratio to the KR500 {ratio:.1f}), simplify "
                f"{got['simplify_s']:.1f} s, emit {got['emit_s']:.1f} s, peak {got['rss_mb']:.0f} MB "
                f"(largest worker {got['worker_rss_mb']:.0f} MB){goal}"
            )
            print(
                f"  {name}'s derivation by stage, CPU-s (ratio to the KR500's): {_stages(got, reference)}; "
                f"building its output objects alone (copies of its polynomials, no arithmetic) takes "
                f"{got['output_s']:.2f} s = {got['output_s'] / reference['derive_s']:.1f}x the KR500's derivation; "
                + _per_monomial(got)
            )
            print(f"  {_model_json(got, reference)}")


if __name__ == "__main__":
    sys.path.insert(0, str(REPO))
    bench_many_axes()
