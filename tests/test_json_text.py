"""fswgen's JSON printer against the standard library's: the same bytes as
``json.dumps(data, indent=…, sort_keys=True, ensure_ascii=False)`` on the model and report files
and on documents made to hit every kind of value and corner the printer treats itself."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from fswgen.io.files import dump_json
from fswgen.io.json_text import sorted_json_text

GENERATED = Path(__file__).resolve().parents[1] / "generated"

CORNERS = {
    "strings": ["", "plain", 'quote " and \\ backslash', "tab\tnewline\n\x00\x1f", "ünïcödé ∂/∂q", "🤖", "\u2028"],
    "numbers": [0, -0, 1, -17, 2**70, -(2**70), 0.0, -0.0, 1.5, 1e-300, 1e300, 0.1 + 0.2, math.pi],
    "specials": [float("nan"), float("inf"), float("-inf")],
    "constants": [True, False, None, [True, 1, False, 0]],
    "empty": {"dict": {}, "list": [], "tuple": (), "nested": [[], {}, [[]], [{}]]},
    "ints": [[0, 1, 2], (3, 4), [-1], [2**65, 0]],
    "mixed": [[1, 2.0], [1, "2"], [1, None], [{"b": 1, "a": [1, 2]}], ((1, 2), (3,))],
    "keys": {"b": 1, "a": 2, "B": 3, "": 4, "é": 5, "a b": 6, "10": 7, "9": 8},
    "deep": {"x": {"y": {"z": {"w": [{"v": [1, [2, [3, {"u": "t"}]]]}]}}}},
    "subclasses": {"numpy float": np.float64(0.25), "bool in list": [True], "int list with bool": [1, True]},
}


@pytest.mark.parametrize("indent", [0, 1, 2, 4])
def test_corner_documents_print_as_the_standard_library_prints_them(indent):
    assert sorted_json_text(CORNERS, indent) == json.dumps(CORNERS, indent=indent, sort_keys=True, ensure_ascii=False)


@pytest.mark.parametrize(
    "document", [{1: "a", 2: "b"}, {"a": {1: "x"}}, [{"k": {2.5: 1}}], {"s": {1, 2}}, {"x": np.int64(3)}]
)
def test_what_it_does_not_print_itself_is_the_standard_librarys_result_or_error(document):
    try:
        expected = json.dumps(document, indent=1, sort_keys=True, ensure_ascii=False)
    except TypeError as exc:
        with pytest.raises(TypeError, match=str(exc).split(" is ")[0].replace("(", r"\(").replace(")", r"\)")):
            sorted_json_text(document, 1)
    else:
        assert sorted_json_text(document, 1) == expected


@pytest.mark.parametrize("path", sorted(GENERATED.glob("*/*.json")), ids=lambda p: f"{p.parent.name}/{p.name}")
def test_generated_json_files_are_their_own_reprint(path):
    """Each committed JSON file read and printed again gives its bytes (they were printed by the
    standard library before this printer existed)."""
    text = path.read_text(encoding="utf-8")
    data = json.loads(text)
    indent = 1 if text.startswith('{\n "') else 2
    expected = json.dumps(data, indent=indent, sort_keys=True, ensure_ascii=False) + "\n"
    assert sorted_json_text(data, indent) + "\n" == expected
    if indent == 1:
        assert dump_json(data) == text
