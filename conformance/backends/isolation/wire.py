"""Messages between litmus and a backend worker: a JSON header followed by raw .npy arrays.

Frame: 4-byte big-endian header length, the JSON header, then for each name in header["arrays"] (in order)
an 8-byte length and the array in .npy format. Arrays are read with ``allow_pickle=False`` and must be
numeric, so nothing a misbehaving GL process writes can make the parent execute code.
"""

from __future__ import annotations

import io
import json
import os
import select
import struct
import time
from dataclasses import fields, replace
from typing import Any

import numpy as np

from conformance.backends.base import ARRAY_FIELDS, INDEX_FIELDS, ProbeResult
from conformance.backends.probes import ProbeStream
from oracle.calls import Call, CallStream, point_loop_at, stream_to_json
from oracle.scene import Scene, Vertices
from oracle.scene_json import scene_from_json, scene_to_json

MAX_HEADER = 64 << 20
MAX_ARRAY = 4 << 30


class WireError(RuntimeError):
    """The other side closed the pipe, sent something malformed, or did not answer in time."""


class WireTimeout(WireError):
    pass


def _npy(a: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, np.ascontiguousarray(a), allow_pickle=False)
    return buf.getvalue()


def write_message(fd: int, header: dict[str, Any], arrays: dict[str, np.ndarray] | None = None) -> None:
    arrays = arrays or {}
    head = json.dumps({**header, "arrays": list(arrays)}).encode()
    parts = [struct.pack(">I", len(head)), head]
    for a in arrays.values():
        blob = _npy(a)
        parts += [struct.pack(">Q", len(blob)), blob]
    data = b"".join(parts)
    view = memoryview(data)
    while view:
        written = os.write(fd, view)
        view = view[written:]


def _read_exact(fd: int, n: int, deadline: float | None) -> bytes:
    chunks, got = [], 0
    while got < n:
        if deadline is not None:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([fd], [], [], left)[0]:
                raise WireTimeout("no answer in time")
        chunk = os.read(fd, min(n - got, 1 << 20))
        if not chunk:
            raise WireError("pipe closed")
        chunks.append(chunk)
        got += len(chunk)
    return b"".join(chunks)


def read_message(fd: int, deadline: float | None = None) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    (size,) = struct.unpack(">I", _read_exact(fd, 4, deadline))
    if size > MAX_HEADER:
        raise WireError(f"header of {size} bytes")
    try:
        header = json.loads(_read_exact(fd, size, deadline))
    except (ValueError, UnicodeDecodeError) as exc:
        raise WireError(f"malformed header: {exc}") from None
    if not isinstance(header, dict):
        raise WireError("header is not a JSON object")
    arrays: dict[str, np.ndarray] = {}
    for name in header.get("arrays", []):
        (length,) = struct.unpack(">Q", _read_exact(fd, 8, deadline))
        if length > MAX_ARRAY:
            raise WireError(f"array {name!r} of {length} bytes")
        try:
            a = np.load(io.BytesIO(_read_exact(fd, length, deadline)), allow_pickle=False)
        except ValueError as exc:
            raise WireError(f"array {name!r} is not a plain .npy array: {exc}") from None
        if a.dtype.kind not in "biuf":
            raise WireError(f"array {name!r} has dtype {a.dtype}, not numeric")
        arrays[str(name)] = a
    return header, arrays


# ----------------------------------------------------------------------------------------------------------
# Scenes, call streams and results


def encode_scene(scene: Scene, prefix: str) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The scene's JSON form without its vertices, and the vertex arrays (exact float64)."""
    v = scene.vertices
    head = scene_to_json(replace(scene, vertices=Vertices()))
    arrays = {f"{prefix}position": v.position, f"{prefix}normal": v.normal, f"{prefix}color": v.color}
    return head, arrays


def decode_scene(head: dict[str, Any], arrays: dict[str, np.ndarray], prefix: str) -> Scene:
    # gl_ranges=False: scenes with values GL rejects are sent as they are, for GL to reject
    scene = scene_from_json(head, gl_ranges=False)
    return replace(scene, vertices=Vertices(arrays[f"{prefix}position"], arrays[f"{prefix}normal"],
                                            arrays[f"{prefix}color"]))


def encode_stream(stream: CallStream) -> dict[str, Any]:
    """A call stream's JSON form (oracle/calls.py), client arrays and all."""
    return stream_to_json(stream)


def _stream_arg(a: Any) -> Any:
    if isinstance(a, list):
        return tuple(_stream_arg(x) for x in a)
    if a in ("inf", "-inf", "nan"):  # how stream_to_json writes the floats JSON has no literal for
        return float(a)
    return a


def decode_stream(data: dict[str, Any]) -> CallStream:
    """The stream exactly as sent, without stream_from_json's checks: a stream with calls GL must reject, or
    even malformed ones, reaches the backend as it is, for the backend to reject."""
    calls = tuple(Call(str(entry[0]), tuple(_stream_arg(a) for a in entry[1:])) for entry in data.get("calls", []))
    return CallStream(calls, name=str(data.get("name", "")), comment=str(data.get("comment", "")),
                      meta=dict(data.get("meta") or {}))


ARRAY_REF = "litmus.npy:"
"""An argument that names one of the message's .npy arrays: a client array's rows."""
POINT_LOOP = "litmus.point_loop"
"""A call standing for the point probe's loop: (load function, its matrices' array, the first vertex)."""
_PROBE_FIELDS = ("probe", "read", "vertices", "query_at", "lights", "size", "clear", "feedback_floats", "note",
                 "supported")


def _is_rows(a: Any) -> bool:
    return isinstance(a, tuple) and bool(a) and all(isinstance(r, tuple) and len(r) == len(a[0]) for r in a)


def encode_probe_stream(ps: ProbeStream, prefix: str) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """A probe's stream and read-back description: its calls as JSON, with every client array and the point
    loop's matrices lifted out as .npy arrays (exact float64; the loop as one call, ``POINT_LOOP``)."""
    arrays: dict[str, np.ndarray] = {}
    calls = ps.stream.calls
    out: list[Call] = []
    k = 0
    while k < len(calls):
        c = calls[k]
        pairs = point_loop_at(calls, k) if c.name in ("glLoadMatrixf", "glLoadMatrixx") else 0
        if pairs >= 2:
            name = f"{prefix}loop{k}"
            arrays[name] = np.asarray([calls[k + 2 * j].args[0] for j in range(pairs)], dtype=np.float64)
            out.append(Call(POINT_LOOP, (c.name, ARRAY_REF + name, int(calls[k + 1].args[1]))))
            k += 2 * pairs
            continue
        args = []
        for j, a in enumerate(c.args):
            if _is_rows(a):
                name = f"{prefix}a{k}.{j}"
                arrays[name] = np.asarray(a, dtype=np.float64)
                args.append(ARRAY_REF + name)
            else:
                args.append(a)
        out.append(Call(c.name, tuple(args)))
        k += 1
    head = {f: list(getattr(ps, f)) if isinstance(getattr(ps, f), tuple) else getattr(ps, f) for f in _PROBE_FIELDS}
    head["stream"] = stream_to_json(CallStream(tuple(out), name=ps.stream.name))
    return head, arrays


def decode_probe_stream(head: dict[str, Any], arrays: dict[str, np.ndarray]) -> ProbeStream:
    """The probe stream ``encode_probe_stream`` sent, its calls as they were."""
    def arg(a: Any) -> Any:
        if isinstance(a, str) and a.startswith(ARRAY_REF):
            return tuple(tuple(row) for row in arrays[a[len(ARRAY_REF):]].tolist())
        return a

    calls: list[Call] = []
    for c in decode_stream(head["stream"]).calls:
        if c.name == POINT_LOOP:
            load, ref, first = c.args
            for j, m in enumerate(arrays[str(ref)[len(ARRAY_REF):]].tolist()):
                calls += [Call(str(load), (tuple(m),)), Call("glDrawArrays", ("GL_POINTS", int(first) + j, 1))]
        else:
            calls.append(Call(c.name, tuple(arg(a) for a in c.args)))
    fields_ = {f: tuple(head[f]) if isinstance(head[f], list) else head[f] for f in _PROBE_FIELDS}
    return ProbeStream(stream=CallStream(tuple(calls), name=str(head["stream"].get("name", ""))), **fields_)


def _plain(x: Any) -> Any:
    if isinstance(x, dict):
        return {str(k): _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    return x


def encode_result(r: ProbeResult, prefix: str = "") -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    head: dict[str, Any] = {}
    arrays: dict[str, np.ndarray] = {}
    for f in fields(r):
        value = getattr(r, f.name)
        if f.name in ARRAY_FIELDS:
            if value is not None:
                arrays[prefix + f.name] = np.asarray(value)
        else:
            head[f.name] = _plain(value)
    return head, arrays


def decode_result(head: dict[str, Any], arrays: dict[str, np.ndarray], prefix: str = "") -> ProbeResult:
    known = {f.name for f in fields(ProbeResult)} - set(ARRAY_FIELDS)
    kwargs = {k: v for k, v in head.items() if k in known}
    state = kwargs.get("state") or {}
    if isinstance(state.get("lights"), dict):  # JSON turned the light indices into strings
        state["lights"] = {int(k): v for k, v in state["lights"].items()}
    for name in ARRAY_FIELDS:
        a = arrays.get(prefix + name)
        if a is not None:
            kwargs[name] = a.astype(np.int64 if name in INDEX_FIELDS else np.float64)
    return ProbeResult(**kwargs)
