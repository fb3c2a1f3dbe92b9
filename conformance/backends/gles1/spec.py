"""Backend specs for any OpenGL ES 1.1 implementation: ``egl-gles1[:field=value,...]``, no Python needed.

Fields (each at most once):

- ``egl=PATH``: the implementation's EGL library (ANGLE's libEGL.so, the emulator's libEGL_translator.so);
  default: the system's libEGL.so.1.
- ``gles=PATH``: its GLES 1 library (ANGLE's libGLESv1_CM.so, gl4es's libGL.so.1 built as GLES 1 front
  end...); default: the system's libGLESv1_CM.so.1.
- ``calls=float|fixed``: the entry points lighting state goes through: glLightfv & co., or the 16.16 ``x``
  forms (glLightxv & co.); default float.
- ``platform=NAME``: EGL_PLATFORM (default surfaceless).
- ``driver=NAME``: GALLIUM_DRIVER, for Mesa (llvmpipe, softpipe).
- ``env=NAME=VALUE;NAME=VALUE``: more environment for the worker (an implementation's own switches).

A malformed spec is a ValueError whose one line names the field and what it allows.
"""

from __future__ import annotations

import os

from conformance.backends.gles1.context import EGL_ENV, GLES_ENV

PREFIX = "egl-gles1"
TARGET = "conformance.backends.gles1.run:GLES1Backend"
FIELDS = ("egl", "gles", "calls", "platform", "driver", "env")
CALL_STYLES = ("float", "fixed")


def is_gles1_spec(text: str) -> bool:
    return text == PREFIX or text.startswith(PREFIX + ":")


def _problem(spec: str, field: str, message: str) -> ValueError:
    return ValueError(f"backend {spec!r}: field {field!r} {message}")


def _extra_env(spec: str, value: str) -> dict[str, str]:
    out = {}
    for item in value.split(";"):
        name, eq, v = item.partition("=")
        if not eq or not name.isidentifier():
            raise _problem(spec, "env", f"= {value!r}: must be NAME=VALUE pairs separated by ';'")
        out[name] = v
    return out


def parse_spec(spec: str) -> tuple[dict[str, str], str, dict[str, str]]:
    """``egl-gles1[:field=value,...]`` -> the worker's environment, a description, and the keyword arguments
    of TARGET's constructor (``calls``); ValueError naming the field that is wrong."""
    _, _, rest = spec.partition(":")
    fields: dict[str, str] = {}
    for item in rest.split(",") if rest else ():
        key, eq, value = item.partition("=")
        if key not in FIELDS:
            raise _problem(spec, key, f"is not a field: use {', '.join(FIELDS)} (field=value, comma-separated)")
        if not eq or not value:
            raise _problem(spec, key, "needs a value (field=value)")
        if key in fields:
            raise _problem(spec, key, "is given twice")
        fields[key] = value
    env = {"PYOPENGL_PLATFORM": "egl", "EGL_PLATFORM": fields.get("platform", "surfaceless")}
    for key, var in (("egl", EGL_ENV), ("gles", GLES_ENV)):
        if key in fields:
            if not os.path.isfile(fields[key]):
                raise _problem(spec, key, f"= {fields[key]!r}: must be the path of an existing library file")
            env[var] = os.path.abspath(fields[key])
    calls = fields.get("calls", "float")
    if calls not in CALL_STYLES:
        raise _problem(spec, "calls", f"= {calls!r}: must be one of {', '.join(CALL_STYLES)}")
    if "driver" in fields:
        env["GALLIUM_DRIVER"] = fields["driver"]
    env.update(_extra_env(spec, fields["env"]) if "env" in fields else {})
    libs = ", ".join(f"{k} {fields[k]}" for k in ("egl", "gles") if k in fields) or "the system's EGL and GLES 1"
    return env, f"OpenGL ES 1.1 through EGL: {libs}; {calls} entry points", {"calls": calls}
