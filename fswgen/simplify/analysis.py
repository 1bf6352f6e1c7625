"""The simplification pipeline of ``fswgen simplify``, ``check`` and ``pareto``: simplify over a box,
then the error analysis on random states of the box and along trajectories (thesis §3.4.4)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from fswgen.dynamics.model import SymbolicModel
from fswgen.io.tables import table_text
from fswgen.kinematics.trajectory import Trajectory
from fswgen.simplify.accuracy import ErrorReport, ModelPair
from fswgen.simplify.box import Box
from fswgen.simplify.report import totals
from fswgen.simplify.steps import Settings, Simplification, simplify

Progress = Callable[[str], None]


@dataclass(frozen=True)
class Analysis:
    """A simplification with its RMS errors on random states and along each trajectory (by name)."""

    simplification: Simplification
    errors: ErrorReport
    trajectories: dict[str, ErrorReport]


def analysis_stages(trajectories: Sequence[Trajectory]) -> list[str]:
    """The names :func:`analyse` reports to its progress callback, in order."""
    return ["simplify", "errors"] + [f"trajectory {t.name}" for t in trajectories]


def analyse(
    model: SymbolicModel,
    box: Box,
    settings: Settings,
    points: int,
    seed: int,
    trajectories: Sequence[Trajectory] = (),
    progress: Progress | None = None,
) -> Analysis:
    """Simplify ``model`` over ``box`` (steps 1–3, kw), then its errors on ``points`` random states
    of the box (seeded) and along each trajectory; ``progress(stage)`` after each stage."""
    done = progress or (lambda stage: None)
    result = simplify(model, box, settings)
    pair = ModelPair(result)
    done("simplify")
    errors = pair.errors(*box.sample(points, seed))
    done("errors")
    along = {}
    for t in trajectories:
        along[t.name] = pair.errors(t.q, t.qd, t.qdd)
        done(f"trajectory {t.name}")
    return Analysis(result, errors, along)


PARETO_COLUMNS = ["kt", "kp", "terms_M", "terms_H", "rms_M", "rms_H", "rms_T"]


def pareto_sweep(
    model: SymbolicModel,
    box: Box,
    grid: Sequence[tuple[float, float]],
    kw: float,
    norm: str,
    states: tuple,
    progress: Progress | None = None,
) -> list[dict]:
    """Terms of M and H and global RMS errors of M, H, T for each (kt, kp) of ``grid`` (Fig. 3.12)."""
    rows = []
    for kt, kp in grid:
        result = simplify(model, box, Settings(kt, kp, kw, norm, "harmonic"))  # Fig. 3.12: the harmonic terms
        errors = ModelPair(result).errors(*states)
        t = totals(result)
        rows.append(
            {
                "kt": kt,
                "kp": kp,
                "terms_M": t["M"]["simplified"],
                "terms_H": t["H"]["simplified"],
                "rms_M": errors.global_rms["M"],
                "rms_H": errors.global_rms["H"],
                "rms_T": errors.global_rms["T"],
            }
        )
        if progress is not None:
            progress(f"kt {kt:g} kp {kp:g}")
    return rows


def pareto_csv(rows: list[dict]) -> str:
    """``pareto.csv``: one row per (kt, kp), 10 significant digits."""
    return table_text(PARETO_COLUMNS, [[r[h] for h in PARETO_COLUMNS] for r in rows], 10)


LARGE_ERROR = 0.10
"""A component whose own RMS error exceeds this fraction is warned about: the global figures can
hide it (e.g. a component whose dominant term a trajectory's box removed)."""
NEAR_ZERO = 1e-9
"""A component whose RMS is below this fraction of the largest of its kind (M, H or T) is near zero
over the states: its relative error says nothing, and it is reported as such."""


def component_warnings(analysis: Analysis, threshold: float = LARGE_ERROR) -> list[str]:
    """Warnings for the components whose own RMS error exceeds ``threshold``, on the random states
    and along each trajectory; a component that is near zero there is reported as such instead."""
    out = []
    sets = [("on random states of the box", analysis.errors)]
    sets += [(f"along {name}", report) for name, report in analysis.trajectories.items()]
    for where, report in sets:
        for kind in ("M", "H", "T"):
            names = [c for c in report.component_rms if c[0] == kind]
            largest = max((report.component_scale.get(c, 0.0) for c in names), default=0.0)
            for c in names:
                error = report.component_rms[c]
                if not error > threshold:
                    continue
                scale = report.component_scale.get(c, 0.0)
                if scale <= NEAR_ZERO * largest:
                    out.append(
                        f"{c} is near zero {where} (RMS {scale:.3g}, the largest {kind} {largest:.3g}): "
                        f"its relative error ({100 * error:.3g} %) is not meaningful"
                    )
                else:
                    out.append(
                        f"{c}: RMS error {100 * error:.3g} % of the component {where} (above {100 * threshold:g} %)"
                    )
    return out
