"""GL backends: drive real GL implementations in isolated workers, read vertex colours and pixels.

``open_backend(name)`` gives a Backend (base.py) for a built-in name, a ``litmus.backends`` entry point or a
``package.module:Class`` spec; ``list_backends()`` says which ones run on this machine. See docs/backends.md.
"""

from __future__ import annotations

from typing import Any

from conformance.backends.base import Backend, BackendUnavailable, ProbeResult, run_probe
from conformance.backends.registry import BUILTINS, all_specs, resolve
from conformance.vocabulary import DEFAULT_BACKEND

__all__ = ["BUILTINS", "DEFAULT_BACKEND", "Backend", "BackendUnavailable", "ProbeResult", "list_backends",
           "open_backend", "run_probe"]


def open_backend(name_or_spec: str = DEFAULT_BACKEND, *, timeout_s: float = 60.0,
                 isolated: bool | None = None) -> Backend:
    """Start a backend. GL backends (and ``package.module:Class`` specs) run in a worker process, each
    scene limited to ``timeout_s``; the oracle runs in this process. ``isolated`` overrides that choice
    for specs that need no environment of their own.

    Raises BackendUnavailable (with the reason: which library, which call failed) or ValueError for an
    unknown name.
    """
    spec = resolve(name_or_spec)
    if isolated if isolated is not None else spec.isolated:
        from conformance.backends.isolation.worker import WorkerBackend

        return WorkerBackend(spec, timeout_s=timeout_s)
    if spec.env:
        raise ValueError(f"backend {spec.name!r} needs its own environment ({', '.join(spec.env)}): "
                         "it can only run in a worker")
    from conformance.backends.isolation.worker import build

    return build(spec.target, spec.name, spec.options)


def list_backends(timeout_s: float = 30.0) -> list[dict[str, Any]]:
    """Every known backend: name, description, available, reason (why not), info (describe())."""
    out = []
    for spec in all_specs():
        entry: dict[str, Any] = {"name": spec.name, "description": spec.description, "available": False,
                                 "reason": "", "info": {}}
        try:
            backend = open_backend(spec.name, timeout_s=timeout_s)
            try:
                entry["info"] = backend.describe()
                entry["available"] = True
            finally:
                backend.close()
        except BackendUnavailable as exc:
            entry["reason"] = exc.reason
        out.append(entry)
    return out
