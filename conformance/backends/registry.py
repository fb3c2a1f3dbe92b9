"""Backends by name: the built-ins, the ``litmus.backends`` entry points, and ``package.module:Class`` specs."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from importlib.metadata import entry_points

ENTRY_POINT_GROUP = "litmus.backends"
_MESA_EGL_VENDOR = "/usr/share/glvnd/egl_vendor.d/50_mesa.json"


@dataclass(frozen=True)
class BackendSpec:
    """How to start a backend: the class the worker builds (a Backend, or a GL context it wraps in
    GLBackend), the environment it needs before OpenGL is imported, whether it runs in a worker, and the
    keyword arguments its constructor takes besides ``name`` (``options``: strings, e.g. GLES1Backend's
    ``calls``)."""

    name: str
    target: str  # "package.module:Class"
    env: dict[str, str] = field(default_factory=dict)
    description: str = ""
    isolated: bool = True
    options: dict[str, str] = field(default_factory=dict)


def _mesa_egl(driver: str) -> dict[str, str]:
    env = {"PYOPENGL_PLATFORM": "egl", "EGL_PLATFORM": "surfaceless", "GALLIUM_DRIVER": driver,
           "LIBGL_ALWAYS_SOFTWARE": "1"}
    if os.path.exists(_MESA_EGL_VENDOR):  # with a vendor driver installed too, glvnd must pick Mesa
        env["__EGL_VENDOR_LIBRARY_FILENAMES"] = _MESA_EGL_VENDOR
    return env


BUILTINS: dict[str, BackendSpec] = {
    "osmesa-llvmpipe": BackendSpec("osmesa-llvmpipe", "conformance.backends.desktop.osmesa:OSMesaContext",
                                   {"PYOPENGL_PLATFORM": "osmesa", "GALLIUM_DRIVER": "llvmpipe"},
                                   "Mesa OSMesa, llvmpipe (LLVM JIT) driver; the default"),
    "osmesa-softpipe": BackendSpec("osmesa-softpipe", "conformance.backends.desktop.osmesa:OSMesaContext",
                                   {"PYOPENGL_PLATFORM": "osmesa", "GALLIUM_DRIVER": "softpipe"},
                                   "Mesa OSMesa, softpipe (interpreted reference) driver"),
    "egl-llvmpipe": BackendSpec("egl-llvmpipe", "conformance.backends.desktop.egl:EGLContext", _mesa_egl("llvmpipe"),
                                "EGL surfaceless pbuffer, Mesa llvmpipe"),
    "egl-softpipe": BackendSpec("egl-softpipe", "conformance.backends.desktop.egl:EGLContext", _mesa_egl("softpipe"),
                                "EGL surfaceless pbuffer, Mesa softpipe"),
    "egl": BackendSpec("egl", "conformance.backends.desktop.egl:EGLContext",
                       {"PYOPENGL_PLATFORM": "egl", "EGL_PLATFORM": "surfaceless"},
                       "EGL's default device: a vendor driver where one is installed, else Mesa"),
    "egl-gles1-llvmpipe": BackendSpec("egl-gles1-llvmpipe", "conformance.backends.gles1.run:GLES1Backend",
                                      _mesa_egl("llvmpipe"), "OpenGL ES 1.1 (EGL surfaceless), Mesa llvmpipe"),
    "egl-gles1-softpipe": BackendSpec("egl-gles1-softpipe", "conformance.backends.gles1.run:GLES1Backend",
                                      _mesa_egl("softpipe"), "OpenGL ES 1.1 (EGL surfaceless), Mesa softpipe"),
    "oracle": BackendSpec("oracle", "conformance.backends.software.oracle:OracleBackend", {},
                          "litmus's own float64 oracle as a backend (the suite's sanity check)", isolated=False),
}


def entry_point_specs() -> dict[str, BackendSpec]:
    """Third-party backends registered under the ``litmus.backends`` entry-point group."""
    out = {}
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        out[ep.name] = BackendSpec(ep.name, ep.value, {}, f"entry point from {ep.dist.name if ep.dist else '?'}")
    return out


def resolve(name_or_spec: str) -> BackendSpec:
    """A built-in name, an entry-point name, or ``package.module:Class``."""
    if name_or_spec in BUILTINS:
        return BUILTINS[name_or_spec]
    eps = entry_point_specs()
    if name_or_spec in eps:
        return eps[name_or_spec]
    from conformance.backends.gles1.spec import TARGET, is_gles1_spec, parse_spec

    if is_gles1_spec(name_or_spec):  # any GLES 1.1 implementation's own libraries: egl-gles1:egl=...,gles=...
        env, description, options = parse_spec(name_or_spec)
        return BackendSpec(name_or_spec, TARGET, env, description, options=options)
    if ":" in name_or_spec:
        module, _, cls = name_or_spec.partition(":")
        if module and cls.isidentifier():
            return BackendSpec(name_or_spec, name_or_spec)
    known = ", ".join([*BUILTINS, *eps])
    raise ValueError(f"unknown backend {name_or_spec!r}: use one of {known}, egl-gles1:egl=PATH,gles=PATH, or "
                     "package.module:Class")


def all_specs() -> list[BackendSpec]:
    return [*BUILTINS.values(), *entry_point_specs().values()]
