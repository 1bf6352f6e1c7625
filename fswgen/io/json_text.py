"""Indented, key-sorted JSON text, byte for byte ``json.dumps(data, indent=…, sort_keys=True,
ensure_ascii=False)``, several times faster on large documents.

With ``indent`` set, the standard library falls back from its C encoder to a pure-Python
generator that yields every bracket, separator and number separately: a 7-axis arm's
``model.json`` (30 MB, four million values) took longer to print than to derive. This encoder
builds the same text from whole lines: lists of integers (the harmonic orders k and the velocity
exponents of every term) are joined in one call, strings go through the standard library's C
string encoder. Anything else than dicts with string keys, lists, tuples, strings, integers,
floats, booleans and None is handed to ``json.dumps`` itself, so errors and corner cases are its.
"""

from __future__ import annotations

import json
from json.encoder import encode_basestring  # the C string encoder when available (ensure_ascii=False)

_SPECIAL_FLOATS = {float("inf"): "Infinity", float("-inf"): "-Infinity"}


class _UnsupportedError(Exception):
    """A value this encoder leaves to ``json.dumps``."""


def _float_text(value: float) -> str:
    if value != value:
        return "NaN"
    return _SPECIAL_FLOATS.get(value) or float.__repr__(value)


def _int_list(value, level: int, indent: int) -> str | None:
    """A non-empty list of integers on its lines, or None if it is not one."""
    for item in value:
        if type(item) is not int:
            return None
    pad = "\n" + " " * (indent * (level + 1))
    return "[" + pad + ("," + pad).join(map(int.__repr__, value)) + "\n" + " " * (indent * level) + "]"


def _encode(value, level: int, indent: int, out: list[str]) -> None:
    """Append value's text at nesting ``level``; strings and integer lists inside containers are
    written in place (most of a model's values), everything else recursively."""
    kind = type(value)
    if kind is str:
        out.append(encode_basestring(value))
    elif kind is dict:
        if not value:
            out.append("{}")
            return
        pad = "\n" + " " * (indent * (level + 1))
        keys = sorted(value)
        for key in keys:
            if type(key) is not str:
                raise _UnsupportedError
        out.append("{")
        separator = pad
        for key in keys:
            item = value[key]
            item_kind = type(item)
            head = separator + encode_basestring(key) + ": "
            separator = "," + pad
            if item_kind is str:
                out.append(head + encode_basestring(item))
                continue
            if (item_kind is list or item_kind is tuple) and item:
                text = _int_list(item, level + 1, indent)
                if text is not None:
                    out.append(head + text)
                    continue
            out.append(head)
            _encode(item, level + 1, indent, out)
        out.append("\n" + " " * (indent * level) + "}")
    elif kind is list or kind is tuple:
        if not value:
            out.append("[]")
            return
        text = _int_list(value, level, indent)
        if text is not None:
            out.append(text)
            return
        pad = "\n" + " " * (indent * (level + 1))
        out.append("[")
        separator = pad
        for item in value:
            out.append(separator)
            separator = "," + pad
            _encode(item, level + 1, indent, out)
        out.append("\n" + " " * (indent * level) + "]")
    elif value is None:
        out.append("null")
    elif value is True:
        out.append("true")
    elif value is False:
        out.append("false")
    elif isinstance(value, int):
        out.append(int.__repr__(value))
    elif isinstance(value, float):
        out.append(_float_text(value))
    else:
        raise _UnsupportedError


def sorted_json_text(data, indent: int) -> str:
    """``json.dumps(data, indent=indent, sort_keys=True, ensure_ascii=False)``, built faster."""
    out: list[str] = []
    try:
        _encode(data, 0, indent, out)
    except (_UnsupportedError, RecursionError):
        return json.dumps(data, indent=indent, sort_keys=True, ensure_ascii=False)
    return "".join(out)
