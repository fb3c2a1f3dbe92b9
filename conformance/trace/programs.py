"""Compile a small GLUT program and trace it with apitrace, windowless: Mesa's llvmpipe through GLX under Xvfb.

Every subprocess has a timeout, and every failure is a ``TraceToolError`` that names the missing tool (and the
Debian package that has it) or the failing command with the tail of what it wrote."""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Sequence
from pathlib import Path
from typing import Any

# the tools, and the Debian package each comes from (.ci/setup installs them)
PACKAGES = {"gcc": "gcc", "apitrace": "apitrace apitrace-tracers", "glretrace": "apitrace", "xvfb-run": "xvfb",
            "xauth": "xauth"}
XVFB = ("xvfb-run", "-a", "-s", "-screen 0 640x480x24")
LINK = ("-lglut", "-lGL", "-lm")
TIMEOUT_S = 120.0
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


def run_tool(cmd: Sequence[str], what: str, *, cwd: Path | None = None, timeout: float = TIMEOUT_S,
             env: dict[str, str] | None = None, text: bool = True) -> subprocess.CompletedProcess[Any]:
    """Run a command to completion (its output as str, or bytes with ``text=False``); TraceToolError on a
    timeout or a non-zero exit, with the tail of what it wrote."""
    try:
        done = subprocess.run(list(cmd), cwd=cwd, env=env, capture_output=True, text=text, timeout=timeout,
                              check=False)
    except subprocess.TimeoutExpired as exc:
        out = _text(exc.stderr) + _text(exc.stdout)
        raise TraceToolError(f"{what}: timed out after {timeout:g} s: {' '.join(cmd)}\n{_tail(out)}") from exc
    if done.returncode != 0:
        out = _text(done.stderr) + (_text(done.stdout) if text else "")
        raise TraceToolError(f"{what}: exit status {done.returncode}: {' '.join(cmd)}\n{_tail(out)}")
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


def build(source: Path, out_dir: Path) -> Path:
    """Compile one C program with gcc against freeglut and libGL; the executable's path."""
    require("gcc")
    source = Path(source).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    exe = out_dir.resolve() / source.stem
    try:
        run_tool(["gcc", "-std=c99", "-O1", "-Wall", "-Wextra", "-o", str(exe), str(source), *LINK],
                 f"building {source.name}")
    except TraceToolError as exc:
        if "GL/freeglut.h" in str(exc) or "cannot find -lglut" in str(exc):
            raise TraceToolError(f"{exc}\n(freeglut missing: install libglut-dev)") from exc
        raise
    return exe


def trace(exe: Path, out_dir: Path) -> Path:
    """Run the program under Xvfb with apitrace tracing its GL calls (llvmpipe through GLX); the trace's path."""
    require("apitrace")
    exe = Path(exe).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    out = out_dir.resolve() / f"{exe.name}.trace"
    out.unlink(missing_ok=True)  # so that a trace found afterwards is this run's
    done = under_xvfb(["apitrace", "trace", "--api", "gl", "-o", str(out), str(exe)], f"tracing {exe.name}",
                      cwd=out_dir)
    if not out.is_file() or out.stat().st_size == 0:
        raise TraceToolError(f"tracing {exe.name}: apitrace wrote no trace at {out}\n"
                             f"{_tail(done.stderr + done.stdout)}")
    return out
