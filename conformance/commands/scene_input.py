"""Reading a scene or call-stream file given on the command line, every problem a SceneError (exit 2)."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from oracle.calls import CallStream, StreamFormatError, is_stream_json, stream_from_json
from oracle.scene import Problem, Scene, SceneError
from oracle.scene_json import scene_from_json


def _read_json(path: str) -> Any:
    try:
        text = sys.stdin.read() if path == "-" else Path(path).read_text()
    except OSError as exc:
        raise SceneError([Problem(path, "(file)", f"cannot be read: {exc.strerror}")]) from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise SceneError([Problem(path, f"line {exc.lineno} column {exc.colno}", f"is not valid JSON: {exc.msg}")]) \
            from None


def load_scene_file(path: str) -> Scene:
    """The scene in ``path`` ('-' for standard input); unreadable files and bad JSON are SceneErrors too."""
    return scene_from_json(_read_json(path))


def load_input_file(path: str) -> Scene | CallStream:
    """A scene, or a call stream (JSON with ``"format": "litmus-calls"``, docs/call-streams.md)."""
    data = _read_json(path)
    if not is_stream_json(data):
        return scene_from_json(data)
    try:
        return stream_from_json(data)
    except StreamFormatError as exc:
        raise StreamFormatError(f"invalid call stream {path}: {exc}") from None
