"""Reading a scene file given on the command line, with every problem as a SceneError (exit 2)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from oracle.scene import Problem, Scene, SceneError
from oracle.scene_json import scene_from_json


def load_scene_file(path: str) -> Scene:
    """The scene in ``path`` ('-' for standard input); unreadable files and bad JSON are SceneErrors too."""
    try:
        text = sys.stdin.read() if path == "-" else Path(path).read_text()
    except OSError as exc:
        raise SceneError([Problem(path, "(file)", f"cannot be read: {exc.strerror}")]) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise SceneError([Problem(path, f"line {exc.lineno} column {exc.colno}", f"is not valid JSON: {exc.msg}")]) \
            from None
    return scene_from_json(data)
