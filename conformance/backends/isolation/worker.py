"""Backends in child processes: a crash, a hang or a lost context is a verdict on one scene, not on litmus.

Parent side: ``WorkerBackend`` starts ``python -m conformance.backends.isolation.worker`` with the backend's
environment (PYOPENGL_PLATFORM, GALLIUM_DRIVER, EGL_PLATFORM, ...) already set, so the child imports OpenGL
under it. Requests and results travel over two pipes (wire.py: JSON headers + .npy arrays); the child's
stdout and stderr go to a file whose tail is quoted when it dies.

A batch goes over in one message and the child answers scene by scene, so when it dies or stops answering
(``timeout_s`` without a result) the first unanswered scene is the suspect. It is then run alone in a fresh
worker: if it fails again, the verdict is its own. If it passes alone, the earlier scenes of the batch left
the context in a state that made it fail: the batch is bisected for the nearest earlier scene that, run
just before it, makes it fail again, and the verdict says so. Then a fresh worker goes on with the next scene.

No worker outlives litmus: on Linux each asks the kernel for SIGKILL when its parent dies (PR_SET_PDEATHSIG),
however the parent ends (SIGKILL included), and exits at once if the parent was gone before it asked.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import inspect
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from typing import Any

from conformance.backends.base import PROBE_METHODS, BackendUnavailable, ProbeResult, run_probe, takes_probe_streams
from conformance.backends.isolation.wire import (
    WireError,
    WireTimeout,
    decode_probe_stream,
    decode_result,
    decode_scene,
    decode_stream,
    encode_probe_stream,
    encode_result,
    encode_scene,
    encode_stream,
    read_message,
    write_message,
)
from conformance.backends.probes import ProbeStream, probe_stream
from conformance.backends.registry import BackendSpec
from conformance.vocabulary import STREAM_PROBE
from oracle.calls import CallStream
from oracle.scene import Scene

STDERR_TAIL = 2000
START_TIMEOUT_S = 60.0
"""How long a worker may take to import its GL library and build the backend before it is a failure to start."""
PR_SET_PDEATHSIG = 1  # linux/prctl.h
Item = Scene | CallStream | ProbeStream
"""What one request holds a batch of: scenes for the scene probes (their probe streams, where the worker's
backend runs those), call streams for the calls probe."""


class _Failure(Exception):
    def __init__(self, status: str, detail: str):
        super().__init__(detail)
        self.status = status
        self.detail = detail


class WorkerBackend:
    """A Backend whose implementation runs in a child process that owns the GL context."""

    def __init__(self, spec: BackendSpec, timeout_s: float = 60.0, start_timeout_s: float = START_TIMEOUT_S):
        self.spec = spec
        self.name = spec.name
        self.timeout_s = timeout_s
        self.start_timeout_s = start_timeout_s
        self.restarts = 0
        self.takes_probe_streams = False  # what the worker's backend said at its start
        self._busy = False  # a request was sent and its answer not yet read to the end
        self._proc: subprocess.Popen | None = None
        self._info: dict[str, Any] | None = None
        self._start()

    # -- process management ------------------------------------------------------------------------------

    def _start(self) -> None:
        self._busy = False
        to_child_r, to_child_w = os.pipe()
        from_child_r, from_child_w = os.pipe()
        self._log = tempfile.TemporaryFile()  # noqa: SIM115 - lives as long as the worker
        env = {**os.environ, **self.spec.env}
        cmd = [sys.executable, "-m", "conformance.backends.isolation.worker", "--target", self.spec.target,
               "--name", self.spec.name, "--fds", f"{to_child_r},{from_child_w}", "--parent", str(os.getpid())]
        if self.spec.options:
            cmd += ["--options", json.dumps(self.spec.options)]
        self._proc = subprocess.Popen(cmd, env=env, pass_fds=(to_child_r, from_child_w), stdin=subprocess.DEVNULL,
                                      stdout=self._log, stderr=self._log, start_new_session=True)
        os.close(to_child_r)
        os.close(from_child_w)
        self._out, self._in = to_child_w, from_child_r
        try:
            head, _ = read_message(self._in, time.monotonic() + self.start_timeout_s)
        except WireError as exc:
            failure = self._died(exc, self.start_timeout_s, "the start timeout")
            self._kill()
            raise BackendUnavailable(self.name, f"the worker did not start: {failure.detail}") from None
        if head.get("type") == "unavailable":
            self._kill()
            raise BackendUnavailable(self.name, str(head.get("reason")))
        if head.get("type") != "ready":
            self._kill()
            raise BackendUnavailable(self.name, f"the worker said {head!r} instead of 'ready'")
        self.takes_probe_streams = bool(head.get("probe_streams"))

    def _stderr_tail(self) -> str:
        try:
            self._log.seek(0, os.SEEK_END)
            size = self._log.tell()
            self._log.seek(max(0, size - STDERR_TAIL))
            return self._log.read().decode(errors="replace").strip()
        except (OSError, ValueError):
            return ""

    def _died(self, exc: Exception, waited_s: float | None = None, limit: str = "") -> _Failure:
        """What happened to a worker that stopped answering: timeout (killed here) or crash (its exit).
        ``waited_s``: the limit that ran out, where it is not the per-scene timeout (``limit`` names it)."""
        proc = self._proc
        assert proc is not None
        if isinstance(exc, WireTimeout) and proc.poll() is None:
            self._kill()
            waited = self.timeout_s if waited_s is None else waited_s
            status, what = "timeout", f"no answer within {waited:g} s{f' ({limit})' if limit else ''}; worker killed"
        else:
            try:
                rc = proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self._kill()
                rc = proc.returncode
            if rc is not None and rc < 0:
                what = f"worker killed by {signal.Signals(-rc).name}"
            elif isinstance(exc, WireError) and str(exc) != "pipe closed":
                what = f"worker sent malformed data ({exc}); exit status {rc}"
            else:
                what = f"worker exited with status {rc}"
            status = "crash"
        tail = self._stderr_tail()
        return _Failure(status, what + (f"; stderr: {tail[-600:]}" if tail else ""))

    def _kill(self) -> None:
        proc = self._proc
        if proc is not None and proc.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGKILL)  # its own session: the worker and anything it started
            proc.wait()
        for fd in (getattr(self, "_out", None), getattr(self, "_in", None)):
            if fd is not None:
                with contextlib.suppress(OSError):
                    os.close(fd)
        self._out = self._in = None
        with contextlib.suppress(Exception):
            self._log.close()

    def _ensure(self) -> None:
        if self._proc is None or self._proc.poll() is not None or self._out is None:
            self._kill()
            self.restarts += 1
            self._start()

    def close(self) -> None:
        """Ask the worker to close its backend and exit; kill it if it does not within 5 s, or at once if it is
        still busy with a request (closing after Ctrl-C or SIGTERM interrupted the wait for an answer)."""
        if self._proc is not None and self._proc.poll() is None and self._out is not None and not self._busy:
            with contextlib.suppress(OSError):
                write_message(self._out, {"op": "close"})
            with contextlib.suppress(subprocess.TimeoutExpired):
                self._proc.wait(timeout=5)
        self._kill()
        self._proc = None

    def __enter__(self) -> WorkerBackend:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:
        # at interpreter exit module globals (contextlib, os) may already be None, and a constructor that failed
        # early leaves no _proc: neither may raise from here
        if getattr(self, "_proc", None) is None:
            return
        try:  # noqa: SIM105 - contextlib itself may be gone at interpreter exit
            self._kill()
        except Exception:
            pass  # nothing is left to report a failure to

    # -- requests ---------------------------------------------------------------------------------------

    def describe(self) -> dict[str, Any]:
        if self._info is None:
            self._ensure()
            write_message(self._out, {"op": "describe"})
            try:
                head, _ = read_message(self._in, time.monotonic() + self.timeout_s)
            except WireError as exc:
                raise BackendUnavailable(self.name, f"describe failed: {self._died(exc).detail}") from None
            self._info = head.get("info", {})
        return dict(self._info)

    def _round(self, probe: str, scenes: Sequence[Item], opts: dict[str, Any]) -> tuple[list[ProbeResult],
                                                                                          _Failure | None]:
        """Send one batch; the results that came back, and how the worker failed, if it did."""
        self._ensure()
        heads, arrays = [], {}
        for k, item in enumerate(scenes):
            if isinstance(item, CallStream):
                heads.append(encode_stream(item))
                continue
            head, arr = encode_probe_stream(item, f"s{k}.") if isinstance(item, ProbeStream) else \
                encode_scene(item, f"s{k}.")
            heads.append(head)
            arrays.update(arr)
        key = "streams" if probe == STREAM_PROBE else \
            "probe_streams" if scenes and isinstance(scenes[0], ProbeStream) else "scenes"
        results: list[ProbeResult] = []
        self._busy = True  # until the answer is read whole or the worker is given up: left set by an interrupt
        try:
            write_message(self._out, {"op": "probe", "probe": probe, "opts": opts, key: heads}, arrays)
            while True:
                head, arr = read_message(self._in, time.monotonic() + self.timeout_s)
                kind = head.get("type")
                if kind == "done" and len(results) == len(scenes):
                    break
                if kind == "lost":  # sent after the result of the scene that lost it: that scene is guilty
                    self._died(WireError("pipe closed"))
                    return results[:-1], _Failure("crash", f"context lost: {head.get('reason')}")
                if kind != "result" or head.get("k") != len(results) or len(results) >= len(scenes):
                    raise WireError(f"unexpected message {str(head)[:200]}")
                results.append(decode_result(head["result"], arr))
        except (WireError, BrokenPipeError, ValueError, TypeError) as exc:
            if not isinstance(exc, WireError):
                exc = WireError(f"{type(exc).__name__}: {exc}")
            self._busy = False
            return results, self._died(exc)
        self._busy = False
        return results, None

    def _fails(self, probe: str, scenes: Sequence[Item], opts: dict[str, Any]) -> _Failure | None:
        got, failure = self._round(probe, scenes, opts)
        return failure if failure is not None and len(got) == len(scenes) - 1 else None

    def _attribute(self, probe: str, batch: Sequence[Item], k: int, opts: dict[str, Any],
                   failure: _Failure, offset: int = 0) -> ProbeResult:
        """The verdict for batch[k], the first scene without an answer when the worker failed (``offset``:
        batch[0]'s index among the scenes the caller passed, for the message)."""
        again = self._fails(probe, [batch[k]], opts)
        if again is not None:
            return ProbeResult(again.status, probe, detail=f"{again.detail} (reproduced alone in a fresh worker)")
        lo, hi = 0, k  # batch[lo..k] fails, batch[hi..k] (k alone) passes
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if self._fails(probe, batch[mid:k + 1], opts) is not None:
                lo = mid
            else:
                hi = mid
        what = "stream" if probe == STREAM_PROBE else "scene"
        return ProbeResult(failure.status, probe,
                           detail=f"{failure.detail} (alone it passes; it fails when {what} {offset + lo} ran "
                                  "before it in the same context)")

    def _run(self, probe: str, scenes: Sequence[Item], opts: dict[str, Any]) -> list[ProbeResult]:
        scenes = list(scenes)
        results: list[ProbeResult] = []
        while len(results) < len(scenes):
            start = len(results)
            try:
                got, failure = self._round(probe, scenes[start:], opts)
                results += got
                if failure is not None:
                    k = len(results)
                    results.append(self._attribute(probe, scenes[start:], k - start, opts, failure, start))
            except BackendUnavailable as exc:  # it will not even restart: every scene left says why
                results += [ProbeResult("error", probe, detail=f"worker could not be restarted: {exc.reason}")
                            for _ in scenes[len(results):]]
        return results

    def _items(self, probe: str, scenes: Sequence[Scene], **opts: Any) -> list[Item]:
        """The scenes, or each scene's probe stream where the worker's backend runs those."""
        if not self.takes_probe_streams:
            return list(scenes)
        return [probe_stream(probe, s, **opts) for s in scenes]

    def feedback(self, scenes: Sequence[Scene], **opts: Any) -> list[ProbeResult]:
        return self._run("feedback", self._items("feedback", scenes), opts)

    def point_probe(self, scenes: Sequence[Scene]) -> list[ProbeResult]:
        return self._run("point", self._items("point", scenes), {})

    def image(self, scenes: Sequence[Scene], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        return self._run("image", self._items("image", scenes, size=size), {"size": list(size) if size else None})

    def calls(self, streams: Sequence[CallStream], size: tuple[int, int] | None = None) -> list[ProbeResult]:
        """The call-stream probe; a worker whose backend has no ``calls`` answers "unsupported"."""
        return self._run(STREAM_PROBE, streams, {"size": list(size) if size else None})


def checked_results(name: str, probe: str, results: Any, count: int) -> list[ProbeResult]:
    """A backend's answer to ``count`` items as ``count`` ProbeResults; anything else it returned (not a list,
    too few or too many, something that is not a ProbeResult) becomes "error" results that say what came."""
    if isinstance(results, (list, tuple)) and len(results) == count and \
            all(isinstance(r, ProbeResult) for r in results):
        return list(results)
    if not isinstance(results, (list, tuple)):
        what = f"{type(results).__name__} {str(results)[:80]!r}"
    elif len(results) != count:
        what = f"a list of {len(results)} item(s) for {count} {'stream' if probe == STREAM_PROBE else 'scene'}(s)"
    else:
        bad = next(r for r in results if not isinstance(r, ProbeResult))
        what = f"a list holding {type(bad).__name__} {str(bad)[:80]!r}"
    detail = f"backend {name!r} returned {what} from its {probe} probe, not one ProbeResult per item"
    return [ProbeResult("error", probe, detail=detail) for _ in range(count)]


# ----------------------------------------------------------------------------------------------------------
# Child side


def die_with_parent(parent: int) -> None:
    """Ask the kernel to SIGKILL this process when its parent dies (Linux), and exit if it already has."""
    if sys.platform.startswith("linux"):
        import ctypes

        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if parent and os.getppid() != parent:  # the parent died before the request: nothing would kill this one
        os._exit(1)


def build(target: str, name: str, options: dict[str, Any] | None = None) -> Any:
    """Import ``module:Class`` and build it (with ``options`` as keyword arguments); a GL context class (no
    ``feedback``) is wrapped in GLBackend."""
    module_name, _, cls_name = target.partition(":")
    try:
        module = importlib.import_module(module_name)
        cls = getattr(module, cls_name)
    except (ImportError, AttributeError) as exc:
        raise BackendUnavailable(name, f"cannot import {target}: {exc}") from None
    params = inspect.signature(cls).parameters
    obj = cls(name=name, **(options or {})) if "name" in params else cls(**(options or {}))
    if hasattr(obj, "feedback"):
        return obj
    from conformance.backends.desktop.glrun import GLBackend  # only now: the context has loaded its platform

    return GLBackend(obj, name)


def _serve(backend: Any, fd_in: int, fd_out: int) -> None:
    while True:
        try:
            head, arrays = read_message(fd_in)
        except WireError:
            return
        op = head.get("op")
        if op == "close":
            backend.close()
            return
        if op == "describe":
            write_message(fd_out, {"type": "describe", "info": backend.describe()})
            continue
        probe = head.get("probe")
        opts = head.get("opts") or {}
        if opts.get("size") is not None:
            opts["size"] = tuple(opts["size"])
        streams = probe == STREAM_PROBE
        key = "streams" if streams else "probe_streams" if "probe_streams" in head else "scenes"
        for k, item_head in enumerate(head.get(key, [])):
            try:
                item = decode_stream(item_head) if streams else decode_probe_stream(item_head, arrays) \
                    if key == "probe_streams" else decode_scene(item_head, arrays, f"s{k}.")
                if probe not in PROBE_METHODS:
                    result = ProbeResult("unsupported", "feedback", detail=f"unknown probe {probe!r}")
                else:
                    result = checked_results(getattr(backend, "name", "?"), probe,
                                             run_probe(backend, probe, [item], **opts), 1)[0]
            except Exception as exc:  # the backend's own failure is a verdict on this scene
                result = ProbeResult("error", probe, detail=f"{type(exc).__name__}: {exc}")
            try:
                rh, ra = encode_result(result)
            except Exception as exc:  # arrays that are not numbers: said, not a dead worker
                rh, ra = encode_result(ProbeResult("error", probe, detail=f"the backend's {probe} result cannot be "
                                                   f"sent: {type(exc).__name__}: {str(exc)[:200]}"))
            write_message(fd_out, {"type": "result", "k": k, "result": rh}, ra)
            lost = getattr(backend, "context_lost", None)
            reason = lost() if callable(lost) else None
            if reason:
                write_message(fd_out, {"type": "lost", "reason": reason})
                return
        write_message(fd_out, {"type": "done"})


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="litmus backend worker (started by litmus, not by hand)")
    parser.add_argument("--target", required=True)
    parser.add_argument("--name", required=True)
    parser.add_argument("--fds", required=True)
    parser.add_argument("--parent", type=int, default=0, help="the pid whose death ends this worker")
    parser.add_argument("--options", default="{}", help="the backend constructor's keyword arguments (JSON)")
    args = parser.parse_args(argv)
    die_with_parent(args.parent)
    fd_in, fd_out = (int(x) for x in args.fds.split(","))
    os.dup2(2, 1)  # whatever a GL library prints goes to the log, never into litmus's pipe
    try:
        backend = build(args.target, args.name, json.loads(args.options))
    except BackendUnavailable as exc:
        write_message(fd_out, {"type": "unavailable", "reason": exc.reason})
        return 0
    except Exception as exc:
        write_message(fd_out, {"type": "unavailable", "reason": f"{type(exc).__name__}: {exc}"})
        return 0
    write_message(fd_out, {"type": "ready", "probe_streams": takes_probe_streams(backend)})
    _serve(backend, fd_in, fd_out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
