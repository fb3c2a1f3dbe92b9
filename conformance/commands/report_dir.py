"""A run's report directory, claimed for that run alone: never two runs into one folder, never an earlier run
replaced without being asked.

``claim`` makes the directory, proves it writable, and takes an exclusive lock on ``DIR/.litmus-run.lock``
(flock: the kernel drops it when every process holding it has ended, so a killed run leaves no stale lock).
A directory that already holds a run (``run.json`` or ``results*.jsonl``) is refused unless ``replace``,
which first deletes everything the earlier run wrote there, so no stale feature page or scene is left behind.
Output files (``--junit``) are proved writable the same way before a run starts.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import shutil
import time
from pathlib import Path

LOCK_NAME = ".litmus-run.lock"
RUN_FILES = ("run.json", "results.json", "index.html")
RUN_GLOBS = ("results*.jsonl", ".*.tmp")
RUN_FOLDERS = ("features", "scenes", "streams", "images", "heat", "pixels", "charts", "static", "traces")
"""What a run writes into its report directory (``bench/``, written by ``litmus bench --report``, is kept)."""


class ReportDirError(Exception):
    """A report directory or output file this run cannot use; the message says which and why."""


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc)


def holds_run(folder: Path) -> bool:
    return (folder / "run.json").exists() or any(folder.glob("results*.jsonl"))


def _earlier(folder: Path) -> str:
    """A few words on the run already in the folder: when it started and how it ended."""
    try:
        meta = json.loads((folder / "run.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return "results of an earlier run"
    started = meta.get("started")
    when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(started)) if isinstance(started, (int, float)) else "?"
    return f"an earlier run of {meta.get('backend', '?')} started {when} ({meta.get('state') or 'finished'})"


def clear_run(folder: Path) -> None:
    """Delete what an earlier run wrote into ``folder``."""
    for name in RUN_FILES:
        with contextlib.suppress(FileNotFoundError):
            (folder / name).unlink()
    for pattern in RUN_GLOBS:
        for path in folder.glob(pattern):
            path.unlink()
    for name in RUN_FOLDERS:
        if (folder / name).is_dir():
            shutil.rmtree(folder / name)


def claim(folder: Path, *, replace: bool = False) -> int:
    """Make ``folder``, lock it for this run and return the lock's file descriptor (keep it open for the run;
    a process that inherits it holds the lock too). Raises ReportDirError: not creatable, not writable, in use
    by another run, or holding an earlier run without ``replace``."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ReportDirError(f"--report {folder}: cannot create the directory: {_reason(exc)}") from None
    if not folder.is_dir():
        raise ReportDirError(f"--report {folder}: not a directory")
    try:
        fd = os.open(folder / LOCK_NAME, os.O_RDWR | os.O_CREAT, 0o644)
    except OSError as exc:
        raise ReportDirError(f"--report {folder}: cannot write there: {_reason(exc)}") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        holder = os.pread(fd, 64, 0).decode(errors="replace").strip() or "?"
        os.close(fd)
        raise ReportDirError(f"--report {folder}: another litmus run (pid {holder}) is writing its report there; "
                             "give this run another directory") from None
    try:
        if holds_run(folder):
            if not replace:
                raise ReportDirError(f"--report {folder}: holds {_earlier(folder)}; give another directory, or "
                                     "--replace to delete that run first")
            clear_run(folder)
        os.ftruncate(fd, 0)
        os.pwrite(fd, str(os.getpid()).encode(), 0)
    except OSError as exc:
        os.close(fd)
        raise ReportDirError(f"--report {folder}: cannot write there: {_reason(exc)}") from None
    except ReportDirError:
        os.close(fd)
        raise
    return fd


def check_writable_file(option: str, path: Path) -> None:
    """Raise ReportDirError unless ``path`` can be written (tried, not guessed: root passes every permission
    check yet cannot create a file in /proc). A file that did not exist is removed again."""
    if path.is_dir():
        raise ReportDirError(f"{option} {path}: is a directory, a file name is needed")
    existed = path.exists()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)  # e.g. --junit inside the --report folder, made by the run
        with path.open("a", encoding="utf-8"):
            pass
    except OSError as exc:
        raise ReportDirError(f"{option} {path}: cannot be written: {_reason(exc)}") from None
    if not existed:
        with contextlib.suppress(OSError):
            path.unlink()
