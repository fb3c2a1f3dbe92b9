"""``litmus backends`` (which GL implementations run here) and ``litmus probe`` (one probe on one scene)."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from conformance.backends.base import run_probe
from conformance.vocabulary import DEFAULT_BACKEND, PROBES

MAX_IMAGE_SIDE = 2048
"""The largest image the image probe takes (pixels on a side): 2048 x 2048 costs about 1 GB between the GL's
image, its float image and the oracle's; 30000 x 30000 would ask for 27 GiB."""
MAX_TIMEOUT_S = 24 * 3600.0


def positive_seconds(text: str) -> float:
    """argparse type: a number of seconds, more than 0 (a timeout of 0 or less would make every scene hang)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
    if not 0.0 < value <= MAX_TIMEOUT_S:
        raise argparse.ArgumentTypeError(f"{text} s: must be more than 0 and at most {MAX_TIMEOUT_S:g} (a day)")
    return value


def image_side(text: str) -> int:
    """argparse type: an image width or height, 1 to MAX_IMAGE_SIDE pixels."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number of pixels") from None
    if not 1 <= value <= MAX_IMAGE_SIDE:
        raise argparse.ArgumentTypeError(f"{value}: must be 1 to {MAX_IMAGE_SIDE} pixels")
    return value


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
    p.add_argument("--size", type=image_side, nargs=2, metavar=("W", "H"),
                   help=f"image size, 1 to {MAX_IMAGE_SIDE} on a side (default: the viewport's)")
    p.add_argument("--timeout", type=positive_seconds, default=60.0,
                   help="seconds per scene before a hang is a verdict (more than 0; default 60)")
    p.add_argument("--c", action="store_true", help="also print the probe's GL calls as C")
    from conformance.commands.expectation_options import add_expectation_choice

    add_expectation_choice(p)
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
        print(f"{entry['name']:<18} {mark}  {entry['description']}")
        info = entry["info"]
        if entry["available"]:
            api = info.get("api") or "OpenGL 2.1"
            print(f"{'':<23}{api}: {info.get('vendor', '')} | {info.get('renderer', '')} | {info.get('version', '')}"
                  f" | GL_MAX_LIGHTS {info.get('max_lights')}")
            for ext in info.get("extensions", []):
                print(f"{'':<23}{ext}")
        else:
            print(f"{'':<23}not available: {entry['reason']}")
    return 0


def _cmd_probe(args: argparse.Namespace) -> int:
    from conformance.backends.probes import image_size, probe_stream, read_back_text
    from conformance.backends.software.oracle import OracleBackend
    from conformance.commands.json_out import write_json
    from conformance.commands.scene_input import load_input_file
    from conformance.vocabulary import Status
    from oracle.calls import CallStream, to_c
    from oracle.gl_ranges import gl_range_problems

    scene = load_input_file(args.scene, gl_ranges=False)  # a gl_errors case is out of GL's ranges on purpose
    if isinstance(scene, CallStream):
        return _probe_stream(scene, args)
    size = tuple(args.size) if args.size else None
    if args.probe == "image":
        width, height = image_size(scene, size)
        if max(width, height) > MAX_IMAGE_SIDE:
            print(f"litmus probe: the image would be {width} x {height} pixels (the scene's viewport): at most "
                  f"{MAX_IMAGE_SIDE} on a side; pass --size W H", file=sys.stderr)
            return 2
    opened = _session(args)
    if opened is None:
        return 2
    session, guarded = opened
    opts = {"size": size} if args.probe == "image" else {}
    known: tuple[str, ...] = ()
    sent = scene
    try:
        if gl_range_problems(scene):  # sent as it is: GL must reject the calls out of its ranges
            result = session.run_probe(args.probe, scene, **opts)
            verdict, why = out_of_range_verdict(scene, args.probe, result)
        else:
            judgement, result, sent = session.scene_verdict(scene, args.probe, **opts)
            verdict, why, known = judgement.status, _words(judgement), judgement.known
    except Exception as exc:  # a result of the wrong shape: the judge's own checks did not catch it
        result = guarded.last or _nothing_sent(args.probe, "")
        verdict, why = Status.FAIL, f"the backend's result cannot be judged: {type(exc).__name__}: {str(exc)[:300]}"
    finally:
        session.close()
    if result is None:  # the backend's API cannot run this probe on this scene: nothing was sent
        result = _nothing_sent(args.probe, why)
    expected = run_probe(OracleBackend(), args.probe, [sent], **opts)[0]

    out: dict[str, Any] = {"backend": args.backend, "probe": args.probe, "status": result.status,
                           "verdict": verdict.label, "detail": why or result.detail, "gl_errors": result.gl_errors}
    if known:
        out["known"] = list(known)
    if args.probe == "image":
        out["image"], out["oracle"] = result.image, expected.image
    else:
        out["colors"], out["oracle"] = result.colors, expected.colors
    if args.probe == "feedback":
        out["vertex_index"], out["window"] = result.vertex_index, result.window
        out["oracle_vertex_index"] = expected.vertex_index
    if expected.gl_errors:
        out["oracle_gl_errors"] = expected.gl_errors
    out["state"] = result.state
    if args.c:
        ps = probe_stream(args.probe, sent, size=size)
        out["c"] = to_c(CallStream(ps.stream.calls, comment=read_back_text(ps)), f"litmus_{args.probe}_probe")
    write_json(sys.stdout, out)
    return 0 if verdict < Status.FAIL else 1


class _Guarded:
    """A backend as ``litmus probe`` runs it: whatever a probe method returns other than one ProbeResult per item
    (no list, [], not a ProbeResult), or raises, becomes an "error" result that says what came back, as the worker
    makes of a backend in it; ``last``: the last result a probe method gave."""

    def __init__(self, backend: Any):
        self._backend = backend
        self.last: Any = None

    def __getattr__(self, name: str) -> Any:
        from conformance.backends.base import PROBE_METHODS, ProbeResult
        from conformance.backends.isolation.worker import checked_results

        method = getattr(self._backend, name)
        probe = next((p for p, m in PROBE_METHODS.items() if m == name), None)
        if probe is None or not callable(method):
            return method

        def guarded(items: list[Any], **opts: Any) -> list[Any]:
            try:
                results = checked_results(self._backend.name, probe, method(items, **opts), len(items))
            except Exception as exc:  # an in-process backend's own failure is a verdict, as in the worker
                results = [ProbeResult("error", probe, detail=f"{type(exc).__name__}: {str(exc)[:500]}")
                           for _ in items]
            self.last = results[-1] if results else None
            return results

        return guarded


def _session(args: argparse.Namespace) -> tuple[Any, _Guarded] | None:
    """The suite's Session on the backend (in this process, guarded) with the expectations ``litmus run`` would
    use (the built-in file for the backend's name, or as the options say), or None after saying why it cannot
    start (exit 2)."""
    from conformance.backends import BackendUnavailable, open_backend
    from conformance.commands.expectation_options import expectations_of_args
    from conformance.harness import Session

    expectations, problem = expectations_of_args(args)
    if expectations is None:
        print(f"litmus probe: {problem}", file=sys.stderr)
        return None
    try:
        backend = open_backend(args.backend, timeout_s=args.timeout)
    except (BackendUnavailable, ValueError) as exc:
        print(f"litmus: {exc}", file=sys.stderr)
        return None
    guarded = _Guarded(backend)
    return Session(args.backend, PROBES, None, expectations=expectations, backend=guarded), guarded


def _nothing_sent(probe: str, why: str) -> Any:
    from conformance.backends.base import ProbeResult

    return ProbeResult("unsupported", probe, detail=why)


def _words(judgement: Any) -> str:
    """What is wrong with a case, if anything: the judgement's own detail, else the count beyond the tolerance."""
    from conformance.vocabulary import Status

    if judgement.detail or judgement.status < Status.FAIL:
        return judgement.detail
    return (f"{judgement.failed} of {judgement.vertices} values beyond the tolerance (worst error / tolerance "
            f"{judgement.worst_ratio:.4g})")


def out_of_range_verdict(scene: Any, probe: str, result: Any) -> tuple[Any, str]:
    """The verdict on a scene outside GL's ranges (the gl_errors feature's), and what is wrong, if anything: it
    must raise exactly the errors GL 2.1 requires (the oracle's state machine's) and then light as the scene
    with those calls rejected (``scene_as_drawn``), judged as ``litmus run`` judges a scene."""
    from dataclasses import replace

    from conformance.backends.software.oracle import OracleBackend, scene_as_drawn
    from conformance.verdict.check import check_scene
    from conformance.vocabulary import Status

    expected = run_probe(OracleBackend(), probe, [scene])[0]
    want = sorted((e.get("error"), e.get("call")) for e in expected.gl_errors)
    got = sorted((e.get("error"), e.get("call")) for e in result.gl_errors)
    if result.status in ("ok", "gl-error") and got != want:
        return Status.FAIL, f"GL errors {got or 'none'}; GL 2.1 requires {want or 'none'}"
    judged = scene_as_drawn(scene)
    if result.status == "gl-error":
        result = replace(result, status="ok")
    judgement = check_scene(judged, result)
    return judgement.status, _words(judgement)


def _probe_stream(stream: Any, args: argparse.Namespace) -> int:
    """The calls probe on the backend, judged as ``litmus run`` judges a stream (the state machine with the
    backend's limits, the same expectations): exit 1 on a failure."""
    from conformance.commands.json_out import write_json
    from conformance.vocabulary import STREAM_PROBE, Status
    from oracle.calls import to_c

    opened = _session(args)
    if opened is None:
        return 2
    session, _ = opened
    try:
        judgement, result = session.stream_verdict(stream, size=tuple(args.size) if args.size else None)
    finally:
        session.close()
    if result is None:
        result = _nothing_sent(STREAM_PROBE, judgement.detail)
    out: dict[str, Any] = {"backend": args.backend, "probe": STREAM_PROBE, "status": result.status,
                           "verdict": judgement.status.label, "detail": judgement.detail,
                           **{k: v for k, v in judgement.as_dict().items() if k in ("draws", "queries", "errors",
                                                                                     "problems", "pixels", "known")},
                           "gl_errors": result.gl_errors}
    if args.c:
        out["c"] = to_c(stream)
    write_json(sys.stdout, out)
    return 0 if judgement.status < Status.FAIL else 1
