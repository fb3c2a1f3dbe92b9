"""Compile a small GLUT program and trace it with apitrace, windowless: Mesa's llvmpipe through GLX under Xvfb.

Every subprocess has a timeout, and every failure is a ``TraceToolError`` that names the missing tool (and the
Debian package that has it) or the failing command with the tail of what it wrote."""

from __future__ import annotations

import contextlib
import os
import resource
import shutil
import signal
import subprocess
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

# the tools, and the Debian package each comes from (.ci/setup installs them)
PACKAGES = {"gcc": "gcc", "apitrace": "apitrace apitrace-tracers", "glretrace": "apitrace", "xvfb-run": "xvfb",
            "xauth": "xauth"}
XVFB = ("xvfb-run", "-a", "-s", "-screen 0 640x480x24")
LINK = ("-lglut", "-lGL", "-lm")
GLU = "-lGLU"  # linked where libGLU is installed (libglu1-mesa-dev): most classic programs call gluPerspective
# the C dialect classic programs are written in: C99 with the POSIX and BSD names glibc hides under -std=c99
# (M_PI in math.h)
DIALECT = ("-std=gnu99",)
TIMEOUT_S = 120.0  # seconds any one tool may run (gcc, apitrace dump / pickle / replay, a traced program)
TOOL_MEMORY = 4 << 30  # bytes of address space apitrace dump / pickle may take (a corrupted trace can ask for more)
STOP_GRACE_S = 5.0  # seconds a stopped process group has to end on SIGTERM before SIGKILL
XVFB_TRIES = 3  # xvfb-run -a picks a free display by looking; two at once can pick the same one


class TraceToolError(RuntimeError):
    """A tool is missing, or a build, trace, dump or replay failed: what, and the tail of its output."""


def require(*tools: str) -> None:
    """Raise TraceToolError naming the first tool not on PATH and the package that has it."""
    for tool in tools:
        if shutil.which(tool) is None:
            raise TraceToolError(f"{tool} not found on PATH: install the Debian package "
                                 f"{PACKAGES.get(tool, tool)} (.ci/setup lists it)")


def software_env() -> dict[str, str]:
    """The environment the programs and glretrace run in: Mesa's software rasteriser (llvmpipe)."""
    return {**os.environ, "LIBGL_ALWAYS_SOFTWARE": "1"}


def _tail(text: str, lines: int = 25) -> str:
    return "\n".join(text.strip().splitlines()[-lines:])


def _text(out: str | bytes | None) -> str:
    return out.decode(errors="replace") if isinstance(out, bytes) else (out or "")


class ToolTimeout(TraceToolError):
    """A command that ran past its time limit: it and every process it started were stopped."""

    def __init__(self, message: str, seconds: float):
        super().__init__(message)
        self.seconds = seconds


class ToolFailed(TraceToolError):
    """A command that ended with a non-zero status (``returncode``: negative for a signal, as subprocess says)."""

    def __init__(self, message: str, returncode: int, output: str, stderr: str = ""):
        super().__init__(message)
        self.returncode = returncode
        self.output = output  # what it wrote to stderr, then stdout
        self.stderr = stderr


def _limit_memory(limit: int | None) -> Any:
    """A preexec_fn that caps the child's address space at ``limit`` bytes (None: no cap)."""
    if limit is None:
        return None

    def apply() -> None:  # lower the soft limit only: never above a limit the caller already set
        soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        capped = limit if soft == resource.RLIM_INFINITY else min(soft, limit)
        resource.setrlimit(resource.RLIMIT_AS, (capped if hard == resource.RLIM_INFINITY else min(capped, hard), hard))

    return apply


def _group_alive(proc: subprocess.Popen[Any]) -> bool:
    """Whether any process of ``proc``'s group is left (its leader reaped first: a zombie still counts)."""
    proc.poll()
    try:
        os.killpg(proc.pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # a member that changed its user: alive, and not ours to signal
        return True
    return True


def _wait_group(proc: subprocess.Popen[Any], seconds: float) -> bool:
    """Wait up to ``seconds`` for the group to empty; whether it did."""
    deadline = time.monotonic() + seconds
    while _group_alive(proc):
        if time.monotonic() >= deadline:
            return False
        time.sleep(0.02)
    return True


def _signal_group(proc: subprocess.Popen[Any], signum: int) -> None:
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signum)


def stop_group(proc: subprocess.Popen[Any], grace: float = STOP_GRACE_S, *, linger: float = 0.0) -> None:
    """End ``proc`` and everything in its process group (xvfb-run's Xvfb and xkbcomp, apitrace's traced program),
    leaving nothing behind: after ``linger`` seconds for them to end by themselves (xvfb-run's own clean-up
    signals Xvfb but does not wait for it), SIGTERM, so that xvfb-run and Xvfb clean up (Xvfb removes its
    /tmp/.X<n>-lock), then SIGKILL for whatever is left after ``grace`` seconds."""
    if linger and _wait_group(proc, linger):
        proc.wait()
        return
    _signal_group(proc, signal.SIGTERM)
    if not _wait_group(proc, grace):
        _signal_group(proc, signal.SIGKILL)  # members that ignore SIGTERM
        _wait_group(proc, grace)
    proc.wait()


def run_tool(cmd: Sequence[str], what: str, *, cwd: Path | None = None, timeout: float = TIMEOUT_S,
             env: dict[str, str] | None = None, text: bool = True,
             memory: int | None = None) -> subprocess.CompletedProcess[Any]:
    """Run a command to completion (its output as str, or bytes with ``text=False``) in a process group of its
    own; ToolTimeout when it runs past ``timeout`` seconds (the whole group is then stopped, stop_group),
    ToolFailed on a non-zero exit, each with the tail of what it wrote. ``memory``: a cap on its address space
    in bytes (apitrace reading a corrupted trace can ask for gigabytes)."""
    proc = subprocess.Popen(list(cmd), cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            start_new_session=True, preexec_fn=_limit_memory(memory))
    try:
        stdout, stderr = proc.communicate(timeout=timeout)
        stop_group(proc, linger=STOP_GRACE_S)  # what the command started and left running (a dying Xvfb)
    except subprocess.TimeoutExpired:
        stop_group(proc)
        stdout, stderr = proc.communicate()
        out = _text(stderr) + _text(stdout)
        raise ToolTimeout(f"{what}: timed out after {timeout:g} s: {' '.join(cmd)}\n{_tail(out)}", timeout) from None
    except BaseException:  # Ctrl-C, SIGTERM (signals.py raises in this thread): nothing of the group outlives us
        stop_group(proc, grace=1.0)
        raise
    if text:
        stdout, stderr = _text(stdout), _text(stderr)
    done = subprocess.CompletedProcess(list(cmd), proc.returncode, stdout, stderr)
    if done.returncode != 0:
        out = _text(stderr) + (_text(stdout) if text else "")
        raise ToolFailed(f"{what}: exit status {done.returncode}: {' '.join(cmd)}\n{_tail(out)}", done.returncode,
                         out, _text(stderr))
    return done


def under_xvfb(cmd: Sequence[str], what: str, *, cwd: Path | None = None,
               timeout: float = TIMEOUT_S) -> subprocess.CompletedProcess[Any]:
    """Run a command on a fresh Xvfb server (xvfb-run) with llvmpipe, trying again if the server did not start."""
    require("xvfb-run", "xauth")
    for attempt in range(XVFB_TRIES):
        try:
            return run_tool([*XVFB, *cmd], what, cwd=cwd, timeout=timeout, env=software_env())
        except TraceToolError as exc:
            if "Xvfb failed to start" not in str(exc) or attempt == XVFB_TRIES - 1:
                raise
    raise AssertionError("unreachable")


def glu_installed() -> bool:
    """Whether gcc finds libGLU to link against (it names the library's path; a bare name means it did not)."""
    try:
        found = subprocess.run(["gcc", "-print-file-name=libGLU.so"], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return os.path.isabs(found.stdout.strip())


def build_command(source: Path, exe: Path) -> list[str]:
    """The gcc command line that builds one program against freeglut, libGL and (where installed) libGLU."""
    link = [*LINK, GLU] if glu_installed() else list(LINK)
    return ["gcc", *DIALECT, "-O1", "-Wall", "-Wextra", "-o", str(exe), str(source), *link]


def build(source: Path, out_dir: Path) -> Path:
    """Compile one C program with gcc (``build_command``); the executable's path. A failed build is a
    TraceToolError whose first line says what failed with gcc's first error, and whose second gives the commands
    that build and trace the program by hand."""
    require("gcc")
    source = Path(source).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    exe = out_dir.resolve() / source.stem
    cmd = build_command(source, exe)
    try:
        run_tool(cmd, f"building {source.name}")
    except ToolFailed as exc:
        hint = " (freeglut missing: install libglut-dev)" if "GL/freeglut.h" in exc.output or \
            "cannot find -lglut" in exc.output else ""
        by_hand = " ".join(build_command(source, Path(source.stem)))
        raise TraceToolError(f"building {source.name}: exit status {exc.returncode}: {_first_error(exc.output)}{hint}"
                             f"\nby hand: {by_hand} && apitrace trace --api gl -o {source.stem}.trace ./{source.stem}"
                             ) from None
    return exe


def _first_error(output: str) -> str:
    """gcc's first error line (else its first line), cut short."""
    lines = [ln.strip() for ln in output.splitlines() if ln.strip()]
    chosen = next((ln for ln in lines if "error" in ln), lines[0] if lines else "no output")
    return chosen[:300]


def _signal_name(number: int) -> str:
    try:
        return f"{signal.Signals(number).name} (signal {number})"
    except ValueError:
        return f"signal {number}"


def unreadable(exc: TraceToolError, tool: str) -> TraceToolError:
    """A failure of an apitrace tool reading a trace as one line: it did not finish in time, or exited (with
    the last line it wrote), or was killed by a signal (a corrupted trace can crash apitrace)."""
    if isinstance(exc, ToolTimeout):
        return TraceToolError(f"{tool} did not finish reading it within {exc.seconds:g} s")
    if isinstance(exc, ToolFailed):
        code = exc.returncode
        how = f"was killed by {_signal_name(-code)}" if code < 0 else f"exited with status {code}"
        said = _last_line(exc.stderr)  # its complaint, not the last call it wrote out
        return TraceToolError(f"{tool} cannot read it: it {how}" + (f" ({said!r})" if said else ""))
    return exc


def _last_line(output: str) -> str:
    """The program's last line of output that is not apitrace's own, cut short: what it said before it ended."""
    lines = [ln.strip() for ln in output.splitlines() if ln.strip() and not ln.startswith("apitrace:")]
    return lines[-1][:200] if lines else ""


def trace(exe: Path, out_dir: Path, timeout: float = TIMEOUT_S) -> Path:
    """Run the program under Xvfb with apitrace tracing its GL calls (llvmpipe through GLX); the trace's path.

    The program must end by itself, with status 0, within ``timeout`` seconds. Otherwise the error is one line:
    a program still running then is stopped with its X server (stop_group) and said to hang; one that a signal
    ended (apitrace and xvfb-run pass on 128 + N) is said to have crashed with the signal's name; another status
    is quoted with the program's last line of output."""
    require("apitrace")
    exe = Path(exe).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    out = out_dir.resolve() / f"{exe.name}.trace"
    out.unlink(missing_ok=True)  # so that a trace found afterwards is this run's
    what = f"tracing {exe.name}"
    try:
        done = under_xvfb(["apitrace", "trace", "--api", "gl", "-o", str(out), str(exe)], what, cwd=out_dir,
                          timeout=timeout)
    except ToolTimeout:
        raise TraceToolError(f"{what}: the program did not end within {timeout:g} s (does it hang?), so it was "
                             "stopped with its X server; a traced program must end by itself after its last frame "
                             "(glutLeaveMainLoop() after the last glutSwapBuffers()), --trace-timeout S allows "
                             "longer") from None
    except ToolFailed as exc:
        code = exc.returncode
        number = -code if code < 0 else code - 128 if code > 128 else 0
        if number:
            raise TraceToolError(f"{what}: the program crashed: {_signal_name(number)} before it ended; litmus "
                                 "judges only a program that runs to its end") from None
        said = _last_line(exc.output)
        raise TraceToolError(f"{what}: the program exited with status {code}"
                             + (f" (its last words: {said!r})" if said else "")
                             + "; litmus judges only a program that ends with status 0") from None
    if not out.is_file() or out.stat().st_size == 0:
        said = _last_line(done.stderr + done.stdout)
        raise TraceToolError(f"{what}: apitrace wrote no trace at {out}" + (f" ({said!r})" if said else ""))
    return out
