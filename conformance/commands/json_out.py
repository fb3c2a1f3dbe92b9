"""JSON written to a stream piece by piece, numpy arrays a block of rows at a time.

``litmus shade`` on 10^7 vertices would otherwise build every colour as a Python float and the whole text in
memory (over 14 GB); written this way its output costs no more memory than its arrays. The layout is
``oracle.scene_json.json_text``'s (one key per line, each vector or vertex row on one line), or one line with
``compact``. Numbers that JSON has no token for (NaN, the infinities: a point probe's undrawn vertex, a
backend's bad colours) are written as null, so the output is always valid JSON.
"""

from __future__ import annotations

import json
import math
from typing import Any, TextIO

import numpy as np

ROWS_PER_BLOCK = 16384


def write_json(out: TextIO, value: Any, *, compact: bool = False) -> None:
    """Write ``value`` (dicts, lists, plain values and numpy arrays) as JSON text, then a newline."""
    _write(out, value, "", compact)
    out.write("\n")


def _is_nested(value: Any) -> bool:
    if isinstance(value, np.ndarray):
        return value.ndim > 1 and len(value) > 0
    return isinstance(value, list) and bool(value) and isinstance(value[0], (list, dict, np.ndarray))


def _write(out: TextIO, value: Any, indent: str, compact: bool) -> None:
    inner = indent + "  "
    if isinstance(value, dict):
        out.write("{" if compact else "{\n")
        for k, (key, item) in enumerate(value.items()):
            if k:
                out.write(", " if compact else ",\n")
            name = json.dumps(key if isinstance(key, str) else json.dumps(key))  # as json.dumps: 0 -> "0"
            out.write(f"{name}: " if compact else f"{inner}{name}: ")
            _write(out, item, inner, compact)
        out.write("}" if compact else "\n" + indent + "}")
    elif isinstance(value, np.ndarray) and value.ndim == 0:
        out.write(json.dumps(_finite(value.item())))
    elif isinstance(value, np.ndarray) and value.ndim > 2:
        _write(out, list(value), indent, compact)
    elif isinstance(value, np.ndarray):
        _write_array(out, value, indent, compact)
    elif _is_nested(value) and not compact:
        out.write("[\n")
        for k, item in enumerate(value):
            out.write(",\n" + inner if k else inner)
            _write(out, item, inner, compact)
        out.write("\n" + indent + "]")
    elif isinstance(value, list) and any(isinstance(x, (dict, np.ndarray)) for x in value):
        out.write("[")
        for k, item in enumerate(value):
            if k:
                out.write(", ")
            _write(out, item, inner, compact)
        out.write("]")
    else:
        out.write(json.dumps(_finite(value)))


def _finite(value: Any) -> Any:
    """The value with every non-finite float as None (JSON's null)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite(v) for v in value]
    if isinstance(value, np.generic):
        return _finite(value.item())
    return value


def _numbers(block: np.ndarray) -> str:
    """A block of an array as JSON without its outer brackets, NaN and the infinities as null."""
    text = json.dumps(block.tolist())[1:-1]
    if block.dtype.kind == "f" and not np.isfinite(block).all():
        text = text.replace("-Infinity", "null").replace("Infinity", "null").replace("NaN", "null")
    return text


def _write_array(out: TextIO, array: np.ndarray, indent: str, compact: bool) -> None:
    """Rows in blocks: json.dumps of each block of rows, split where the layout puts a row per line."""
    if not _is_nested(array) or compact:
        out.write("[")
        step = ROWS_PER_BLOCK if array.ndim > 1 else ROWS_PER_BLOCK * 4
        for start in range(0, len(array), step):
            if start:
                out.write(", ")
            out.write(_numbers(array[start:start + step]))
        out.write("]")
        return
    inner = indent + "  "
    out.write("[\n")
    for start in range(0, len(array), ROWS_PER_BLOCK):
        if start:
            out.write(",\n")
        block = _numbers(array[start:start + ROWS_PER_BLOCK])  # "[a, b], [c, d]"
        out.write(inner + block.replace("], [", "],\n" + inner + "["))
    out.write("\n" + indent + "]")
