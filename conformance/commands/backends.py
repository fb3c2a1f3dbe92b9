"""``litmus backends`` (which GL implementations run here) and ``litmus probe`` (one probe on one scene)."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from conformance.vocabulary import DEFAULT_BACKEND, PROBES


def add_subcommand(subparsers: Any) -> None:
    p = subparsers.add_parser("backends", help="list GL backends, whether each runs here (and why not), GL strings")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    p.add_argument("--extensions", action="store_true", help="also print each backend's extension list")
    p.set_defaults(func=_cmd_backends)

    p = subparsers.add_parser("probe", help="run one probe on a scene, or a call stream on the backend; print "
                              "its colours and the oracle's as JSON")
    p.add_argument("scene", help="scene or call-stream JSON file ('-' for standard input); a call stream always "
                   "takes the calls probe")
    p.add_argument("--backend", default=DEFAULT_BACKEND,
                   help="built-in name, litmus.backends entry point or package.module:Class "
                   f"(default {DEFAULT_BACKEND})")
    p.add_argument("--probe", choices=PROBES, default="point")
    p.add_argument("--size", type=int, nargs=2, metavar=("W", "H"), help="image size (default: the viewport's)")
    p.add_argument("--timeout", type=float, default=60.0, help="seconds per scene before a hang is a verdict")
    p.add_argument("--c", action="store_true", help="also print the probe's GL calls as C")
    p.set_defaults(func=_cmd_probe)


def _cmd_backends(args: argparse.Namespace) -> int:
    from conformance.backends import list_backends

    listed = list_backends()
    if not args.extensions:
        for entry in listed:
            entry["info"].pop("extensions", None)
    if args.json:
        json.dump(listed, sys.stdout, indent=1)
        sys.stdout.write("\n")
        return 0
    for entry in listed:
        mark = "yes" if entry["available"] else "no "
        print(f"{entry['name']:<16} {mark}  {entry['description']}")
        info = entry["info"]
        if entry["available"]:
            print(f"{'':<21}{info.get('vendor', '')} | {info.get('renderer', '')} | {info.get('version', '')}"
                  f" | GL_MAX_LIGHTS {info.get('max_lights')}")
            for ext in info.get("extensions", []):
                print(f"{'':<23}{ext}")
        else:
            print(f"{'':<21}not available: {entry['reason']}")
    return 0


def _cmd_probe(args: argparse.Namespace) -> int:
    import numpy as np

    from conformance.backends import BackendUnavailable, open_backend, run_probe
    from conformance.backends.oracle_backend import OracleBackend
    from conformance.backends.probes import feedback_calls, image_calls, point_calls
    from conformance.commands.scene_input import load_input_file
    from conformance.glcalls import to_c
    from oracle.calls import CallStream

    scene = load_input_file(args.scene)
    if isinstance(scene, CallStream):
        return _probe_stream(scene, args)
    try:
        backend = open_backend(args.backend, timeout_s=args.timeout)
    except (BackendUnavailable, ValueError) as exc:
        print(f"litmus: {exc}", file=sys.stderr)
        return 2
    size = tuple(args.size) if args.size else None
    opts = {"size": size} if args.probe == "image" else {}
    try:
        result = run_probe(backend, args.probe, [scene], **opts)[0]
    finally:
        backend.close()
    expected = run_probe(OracleBackend(), args.probe, [scene], **opts)[0]

    def plain(a: np.ndarray | None) -> Any:
        return None if a is None else np.asarray(a).tolist()

    out: dict[str, Any] = {"backend": args.backend, "probe": args.probe, "status": result.status,
                           "detail": result.detail, "gl_errors": result.gl_errors}
    if args.probe == "image":
        out["image"], out["oracle"] = plain(result.image), plain(expected.image)
    else:
        out["colors"], out["oracle"] = plain(result.colors), plain(expected.colors)
    if args.probe == "feedback":
        out["vertex_index"], out["window"] = plain(result.vertex_index), plain(result.window)
        out["oracle_vertex_index"] = plain(expected.vertex_index)
    out["state"] = result.state
    if args.c:
        calls = {"feedback": lambda: feedback_calls(scene)[0], "point": lambda: point_calls(scene),
                 "image": lambda: image_calls(scene, size)}[args.probe]()
        out["c"] = to_c(calls, f"litmus_{args.probe}_probe")
    json.dump(out, sys.stdout, indent=1)
    sys.stdout.write("\n")
    return 0 if result.status in ("ok", "gl-error") else 1


def _probe_stream(stream: Any, args: argparse.Namespace) -> int:
    """The calls probe on the backend, judged against the oracle's state machine (exit 1 on a failure)."""
    from conformance.backends import BackendUnavailable, open_backend, run_probe
    from conformance.harness import stream_image_size
    from conformance.stream_judge import judge_stream
    from conformance.vocabulary import STREAM_PROBE, Status
    from oracle.calls import to_c
    from oracle.glstate import execute

    execution = execute(stream)
    try:
        backend = open_backend(args.backend, timeout_s=args.timeout)
    except (BackendUnavailable, ValueError) as exc:
        print(f"litmus: {exc}", file=sys.stderr)
        return 2
    size = tuple(args.size) if args.size else stream_image_size(execution)
    try:
        result = run_probe(backend, STREAM_PROBE, [stream], size=size)[0]
    finally:
        backend.close()
    judgement = judge_stream(stream, execution, result)
    out: dict[str, Any] = {"backend": args.backend, "probe": STREAM_PROBE, "status": result.status,
                           "verdict": judgement.status.label, "detail": judgement.detail,
                           **{k: v for k, v in judgement.as_dict().items() if k in ("draws", "queries", "errors",
                                                                                     "problems", "pixels")},
                           "gl_errors": result.gl_errors}
    if args.c:
        out["c"] = to_c(stream)
    json.dump(out, sys.stdout, indent=1, default=float)
    sys.stdout.write("\n")
    return 0 if judgement.status < Status.FAIL else 1
