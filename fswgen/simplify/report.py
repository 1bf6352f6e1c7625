"""Reports of a simplification: the JSON report, the console table and the Markdown report.

Pure functions from results to data or text; the CLI writes them.
"""

from __future__ import annotations

from fswgen import __version__
from fswgen.io.text_table import text_table
from fswgen.simplify.accuracy import ErrorReport
from fswgen.simplify.steps import Simplification

REPORT_FORMAT = "fswgen-report/1"
THESIS_REMOVED = {"M": 0.61, "H": 0.76}  # thesis Tables 3.7-3.8, kt 5 %, kp 1 %, its own parameters
THESIS_ROBOTS = {"kr500_2mt_bare": "thesis", "kr500_2mt": "thesis, arm without its tool"}
"""The bundled robots the thesis' tables are of (the arm without its tool) or near to (with the
spindle), with the label its figures get beside theirs: the reports compare with them only for
these robots at its settings (for any other robot or setting they are a number of another model)."""


def thesis_label(result: Simplification) -> str | None:
    """The label of the thesis' removed fractions (``THESIS_REMOVED``, Tables 3.7–3.8) beside
    ``result``'s when it is their case, a KR500 at kt 5 %, kp 1 %, kw 0 and the max norm; None
    otherwise."""
    s = result.settings
    same = (s.kt, s.kp, s.kw, s.norm) == (0.05, 0.01, 0.0, "max")
    return THESIS_ROBOTS.get(result.original.robot.name) if same else None


def totals(result: Simplification) -> dict[str, dict[str, float]]:
    out = {}
    for key in ("M", "H"):
        rows = [s for name, s in result.steps.items() if name.startswith(key)]
        compressed = sum(s.compressed for s in rows)
        simplified = sum(s.simplified for s in rows)
        out[key] = {
            "symbolic": sum(s.symbolic for s in rows),
            "compressed": compressed,
            "pruned": sum(s.pruned for s in rows),
            "simplified": simplified,
            "removed_fraction": 0.0 if compressed == 0 else 1.0 - simplified / compressed,
        }
    return out


def report_json(
    result: Simplification, errors: ErrorReport, points: int, seed: int, trajectories: dict[str, ErrorReport]
) -> dict:
    """The ``fswgen-report/1`` document (README, "simplify report")."""
    robot = result.original.robot
    components = {}
    for name, s in result.steps.items():
        components[name] = {
            "terms": {
                "symbolic": s.symbolic,
                "compressed": s.compressed,
                "pruned": s.pruned,
                "simplified": s.simplified,
            },
            "interval": {k: [v[0], v[1]] for k, v in s.intervals.items()},
            "rms_error": errors.component_rms[name],
            "max_error": errors.component_max[name],
        }
    for i in range(1, robot.n + 1):
        components[f"T{i}"] = {"rms_error": errors.component_rms[f"T{i}"], "max_error": errors.component_max[f"T{i}"]}
    return {
        "format": REPORT_FORMAT,
        "generator": f"fswgen {__version__}",
        "robot": {"name": robot.name, "sha256": robot.sha256},
        "settings": {
            **result.settings.to_json(),
            "points": points,
            "seed": seed,
            "box": result.box.to_json(),
            "box_source": result.box.source,
        },
        "components": components,
        "totals": totals(result),
        "global_rms_error": errors.global_rms,
        "trajectories": {
            name: {
                "points": e.points,
                "global_rms_error": e.global_rms,
                "components": {
                    c: {"rms_error": v, "max_error": e.component_max[c]} for c, v in e.component_rms.items()
                },
            }
            for name, e in trajectories.items()
        },
        "code_forms": {
            f"{key}s": {"form": "recursive", "nodes_fixed": len(result.recursive[key].fixed)}
            if key in result.recursive
            else {"form": "harmonic"}
            for key in ("M", "H", "T")
        },
        "negligible_parameters": list(result.negligible),
        "zero_valued_parameters": list(result.zero_valued),
        "kw_removed": {f"W{k + 1}": [f"M{k + 1}{i + 1}" for i in cols] for k, cols in result.kw_removed.items()},
    }


def code_forms(result: Simplification) -> str:
    """The form each of Ms, Hs, Ts is emitted (and evaluated by the error analysis) in, as one phrase."""
    parts = []
    for key in ("M", "H", "T"):
        graph = result.recursive.get(key)
        form = f"the exact recursion with {len(graph.fixed)} nodes fixed" if graph is not None else "harmonic sums"
        parts.append(f"{key}s {form}")
    return ", ".join(parts)


def _pct(x: float) -> str:
    return "inf" if x == float("inf") else f"{100 * x:.3g} %"


def _interval(v) -> str:
    return f"[{v[0]:.5g}, {v[1]:.5g}]"


def console_table(result: Simplification, errors: ErrorReport, trajectories: dict[str, ErrorReport]) -> str:
    s = result.settings
    lines = [
        f"{result.original.robot.name}: kt {s.kt:g}, kp {s.kp:g}, kw {s.kw:g}, norm {s.norm}; "
        f"box: {result.box.source}; {errors.points} random states"
    ]
    rows = []
    for name, st in result.steps.items():
        if name.startswith("G"):
            continue
        rows.append(
            [
                name,
                f"{st.symbolic}",
                f"{st.compressed} -> {st.pruned} -> {st.simplified}",
                _interval(st.intervals["compressed"]),
                _interval(st.intervals["simplified"]),
                _pct(errors.component_rms[name]),
            ]
        )
    lines += text_table(
        ["component", "symbolic", "terms (step 1 -> 2 -> 3)", "interval step 1", "interval simplified", "RMS error"],
        rows,
    )
    thesis = thesis_label(result)
    for key, t in totals(result).items():
        lines.append(
            f"total {key}: {t['compressed']} non-zero terms (symbolic {t['symbolic']}) -> {t['simplified']}, "
            f"{100 * t['removed_fraction']:.1f} % removed"
            + (f" ({thesis}: {100 * THESIS_REMOVED[key]:.0f} %)" if thesis else "")
        )
    lines.append(f"code forms (step 4; the errors are theirs): {code_forms(result)}")
    lines.append("global RMS error: " + ", ".join(f"{k} {_pct(v)}" for k, v in errors.global_rms.items()))
    for name, e in trajectories.items():
        lines.append(
            f"along {name} ({e.points} states): " + ", ".join(f"{k} {_pct(v)}" for k, v in e.global_rms.items())
        )
    lines.append("negligible parameters: " + (", ".join(result.negligible) or "none"))
    lines.append("zero for these values (dropped in step 1): " + (", ".join(result.zero_valued) or "none"))
    if result.kw_removed:
        lines.append(
            "kw removed from T: "
            + "; ".join(
                f"W{k + 1}: " + ", ".join(f"M{k + 1}{i + 1} qdd{i + 1}" for i in cols)
                for k, cols in result.kw_removed.items()
            )
        )
    return "\n".join(lines)


def markdown_report(result: Simplification, errors: ErrorReport, trajectories: dict[str, ErrorReport]) -> str:
    s = result.settings
    robot = result.original.robot
    out = [
        f"# Simplification of {robot.name}",
        "",
        f"fswgen {__version__}; robot file sha256 `{robot.sha256}`",
        "",
        f"Settings: kt = {s.kt:g}, kp = {s.kp:g}, kw = {s.kw:g}, norm = {s.norm}; box: {result.box.source}; "
        f"errors on {errors.points} random states.",
        "",
        f"Code forms (step 4; the errors are theirs): {code_forms(result)}.",
        "",
        "## Terms and RMS errors (Tables 3.7, 3.8, 3.10)",
        "",
        "| component | symbolic | step 1 | step 2 | step 3 | interval step 1 | interval simplified | RMS error |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, st in result.steps.items():
        if name.startswith("G"):
            continue
        out.append(
            f"| {name} | {st.symbolic} | {st.compressed} | {st.pruned} | {st.simplified} | "
            f"{_interval(st.intervals['compressed'])} | {_interval(st.intervals['simplified'])} | "
            f"{_pct(errors.component_rms[name])} |"
        )
    thesis = thesis_label(result)
    columns = ["", "non-zero terms", "simplified", "removed"] + ([thesis] if thesis else [])
    out += ["", "| " + " | ".join(columns).strip() + " |", "|---" * len(columns) + "|"]
    for key, t in totals(result).items():
        out.append(
            f"| {key} | {t['compressed']} | {t['simplified']} | {100 * t['removed_fraction']:.1f} % |"
            + (f" {100 * THESIS_REMOVED[key]:.0f} % |" if thesis else "")
        )
    out += [
        "",
        "## Global RMS errors (eq. 3.43-3.44)",
        "",
        "| states | M | H | T |",
        "|---|---|---|---|",
        f"| {errors.points} random | " + " | ".join(_pct(errors.global_rms[k]) for k in "MHT") + " |",
    ]
    for name, e in trajectories.items():
        out.append(f"| {name} | " + " | ".join(_pct(e.global_rms[k]) for k in "MHT") + " |")
    out += [
        "",
        "## Negligible inertial parameters (Table 3.9)",
        "",
        ", ".join(result.negligible) or "none",
        "",
        "Zero for these parameter values (dropped in step 1): " + (", ".join(result.zero_valued) or "none"),
        "",
    ]
    return "\n".join(out)
