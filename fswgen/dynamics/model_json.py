"""The model IR's text form: exact coefficient strings and ``model.json`` (format fswgen-model/1).

:func:`model_to_json` / :func:`model_from_json` write and read ``model.json``;
coefficients are printed by :func:`format_polynomial` and read back exactly by
:func:`parse_polynomial`.
"""

from __future__ import annotations

import re
from itertools import compress
from typing import Any

import sympy as sp
from sympy.polys.domains import QQ
from sympy.polys.rings import PolyElement

from fswgen import __version__
from fswgen.dynamics.allocation import fewer_collections
from fswgen.dynamics.base_parameters import (
    BaseParameter,
    BaseParameters,
)
from fswgen.dynamics.model import MODEL_REVISION, Component, SymbolicModel, Term, component_names
from fswgen.dynamics.symbols import build_symbol_table
from fswgen.robot.description import Robot

# --------------------------------------------------------------------------------------------
# Coefficient strings
# --------------------------------------------------------------------------------------------

FORMAT = "fswgen-model/1"
_RANGE = range(1 << 16)
"""Positions of a monomial's exponents (compress() stops at the shorter: the monomial)."""


def coefficient_symbols(model: SymbolicModel) -> list[str]:
    """Printed name of every ring generator (base-parameter names for inertial symbols)."""
    rename = model.base.rename()
    return [rename.get(str(s), str(s)) for s in model.table.ring.symbols]


def format_polynomial(poly: PolyElement, names: list[str], bodies: dict[tuple, str] | None = None) -> str:
    """A deterministic, sympy-parsable string: '-L5*MX6/2 - XZ6/2'. Terms in the order of their
    monomials' text (factors sorted by name), the constant last; ``bodies`` caches each monomial's
    text across calls with the same ``names`` (a model repeats its monomials many times)."""
    if not poly:
        return "0"
    if bodies is None:
        bodies = {}
    pieces = []
    for monom, coeff in poly.items():
        body = bodies.get(monom)
        if body is None:
            factors = [names[i] if monom[i] == 1 else f"{names[i]}**{monom[i]}" for i in compress(_RANGE, monom)]
            body = bodies[monom] = "*".join(sorted(factors))
        pieces.append((body, coeff))
    pieces.sort()  # a polynomial's bodies differ: the coefficients are never compared
    if not pieces[0][0]:  # the constant goes last
        pieces.append(pieces.pop(0))
    out: list[str] = []
    for body, coeff in pieces:
        # QQ's elements (gmpy2's mpq, sympy's PythonMPQ, flint's fmpq) are in lowest terms with a
        # positive denominator; their integers print as Python's do
        num, den = coeff.numerator, coeff.denominator
        text = (body if num in (1, -1) else f"{abs(num)}*{body}") if body else str(abs(num))
        if den != 1:
            text += f"/{den}"
        if out:
            out.append((" - " if num < 0 else " + ") + text)
        else:
            out.append(("-" if num < 0 else "") + text)
    return "".join(out)


_TERM = re.compile(r"\s*([+-])\s*")


class ParseCache:
    """What :func:`parse_polynomial` learns from one model's texts, for the next: each text's terms
    (the Panda's 231,000 coefficient texts are 4,800 distinct ones) and each signed term's
    monomial and coefficient."""

    def __init__(self) -> None:
        self.texts: dict[str, dict[tuple, Any]] = {}
        self.pieces: dict[str, tuple[tuple, Any]] = {}


def parse_polynomial(text: str, ring, index: dict[str, int], cache: ParseCache | None = None) -> PolyElement:
    """Inverse of :func:`format_polynomial` (its output only; no general expressions); ``cache``
    is shared by calls with the same ring and ``index``. Each call returns a new polynomial."""
    if cache is None:
        cache = ParseCache()
    terms = cache.texts.get(text)
    if terms is None:
        terms = cache.texts[text] = _parse_terms(text, len(ring.symbols), index, cache.pieces)
    return ring.dtype(terms)  # a copy of the terms; the coefficients are the ring's domain's already


def _parse_terms(text: str, width: int, index: dict[str, int], pieces: dict) -> dict[tuple, Any]:
    text = text.strip()
    if text == "0":
        return {}
    if not text.startswith("-"):
        text = "+" + text
    parts = _TERM.split(text)
    terms: dict[tuple, Any] = {}
    merged = False
    for i in range(1, len(parts), 2):
        piece = parts[i] + parts[i + 1]
        known = pieces.get(piece)
        if known is None:
            known = pieces[piece] = _parse_piece(parts[i], parts[i + 1], width, index)
        key, value = known
        if key in terms:  # format_polynomial writes each monomial once; a hand-edited text may not
            value, merged = terms[key] + value, True
        terms[key] = value
    return {k: v for k, v in terms.items() if v} if merged else terms


def _parse_piece(sign: str, body: str, width: int, index: dict[str, int]) -> tuple[tuple, Any]:
    """(monomial, coefficient in QQ) of one signed term ``3*L5*MX6**2/2``."""
    den = 1
    if "/" in body:
        body, den_text = body.rsplit("/", 1)
        den = int(den_text)
    num = 1
    exps = [0] * width
    for factor in body.split("*") if "**" not in body else _split_factors(body):
        if not factor:
            continue
        name, _, power = factor.partition("^")
        if name.isdigit():
            num *= int(name)
        else:
            exps[index[name]] += int(power) if power else 1
    return tuple(exps), QQ(-num if sign == "-" else num, den)


def _split_factors(body: str) -> list[str]:
    return body.replace("**", "^").split("*")


# --------------------------------------------------------------------------------------------
# JSON
# --------------------------------------------------------------------------------------------


@fewer_collections()
def model_to_json(model: SymbolicModel) -> dict:
    """The ``fswgen-model/1`` document (README, "model.json"); sorted and deterministic."""
    names = coefficient_symbols(model)
    bodies: dict[tuple, str] = {}
    robot = model.robot
    has_prismatic = bool(model.table.prismatic)
    components = {}
    for name, comp in model.components.items():
        terms = []
        for t in comp.terms:
            entry: dict[str, list[int] | str] = {"k": list(t.k), "qd": list(t.qd)}
            if has_prismatic:
                entry["q"] = list(t.qp)
            entry["cos"] = format_polynomial(t.cos, names, bodies)
            entry["sin"] = format_polynomial(t.sin, names, bodies)
            terms.append(entry)
        components[name] = {"counts": {"expanded": comp.expanded, "compressed": comp.compressed}, "terms": terms}
        if comp.expanded_form is not None:
            components[name]["expanded"] = format_polynomial(comp.expanded_form, names, bodies)
    geometry = {k: model.table.values[k] for k in model.table.geometry}
    return {
        "format": FORMAT,
        "generator": f"fswgen {__version__}",
        "model_revision": MODEL_REVISION,
        "robot": {"name": robot.name, "sha256": robot.sha256},
        "joints": list(robot.joint_names),
        "joint_types": [f.kind for f in robot.joint_frames],
        "parameters": {
            "base": {p.name: {"expression": str(p.expression), "value": p.value} for p in model.base.parameters},
            "eliminated": list(model.base.eliminated),
            "geometry": geometry,
            "gravity": {f"G{i + 1}": robot.gravity[i] for i in range(3)},
        },
        "components": components,
    }


@fewer_collections()
def model_from_json(data: dict, robot: Robot) -> SymbolicModel:
    """Rebuild the IR from ``model_to_json`` output for the same robot (the derivation cache)."""
    table, _ = build_symbol_table(robot)
    rename_back = {}
    params = []
    for name, entry in data["parameters"]["base"].items():
        symbol = name[:-1] if name.endswith("R") and name[:-1] in table.inertial else name
        rename_back[name] = symbol
        params.append(BaseParameter(name, symbol, sp.sympify(entry["expression"]), float(entry["value"])))
    order = {name: i for i, name in enumerate(table.inertial)}
    params.sort(key=lambda p: order[p.symbol])
    base = BaseParameters(tuple(params), tuple(data["parameters"]["eliminated"]))
    index = {str(s): i for i, s in enumerate(table.ring.symbols)}
    for printed, symbol in rename_back.items():
        index[printed] = index[symbol]
    n = robot.n
    cache = ParseCache()
    components = {}
    for name, entry in data["components"].items():
        terms = []
        for t in entry["terms"]:
            qp = tuple(t.get("q", [0] * n))
            terms.append(
                Term(
                    tuple(t["k"]),
                    qp,
                    tuple(t["qd"]),
                    parse_polynomial(t["cos"], table.ring, index, cache),
                    parse_polynomial(t["sin"], table.ring, index, cache),
                )
            )
        counts = entry["counts"]
        form = parse_polynomial(entry["expanded"], table.ring, index, cache) if "expanded" in entry else None
        components[name] = Component(
            name, tuple(terms), counts.get("expanded", 0), counts.get("compressed", len(terms)), form
        )
    ordered = {name: components[name] for name in component_names(n) if name in components}
    return SymbolicModel(robot, table, base, ordered)
